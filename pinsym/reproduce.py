"""``pinsym reproduce``: execute the canonical notebooks headless and regenerate ``figures/``.

The canonical notebooks are those of :data:`CANONICAL`, ``notebooks/NN-topic.ipynb``; this
tuple is the one list of them: ``pinsym reproduce`` runs these and no other notebook, and the
pytest hook of ``notebooks/conftest.py`` lets nbval collect these and no other (a copy such as
``notebooks/02-single-node-pinning-c6.ipynb`` is neither run nor tested).  They are executed
in place with nbclient (kernel of the current environment) and written back with volatile
metadata removed, so a clean checkout stays clean.  ``pinsym reproduce`` needs the
repository: installed from a wheel, without the notebooks, it stops with
:class:`NotACheckoutError` (exit code 2).

Each notebook starts with a *parameters cell* (a code cell tagged ``parameters``, as papermill
expects) holding the values a reader may change; :data:`CANONICAL_PARAMETERS` keeps the
canonical ones, and the next cell collects the cell's values with :func:`parameters`.  Every
title, printout, label and record key that names a parameter is built from these values.

Where a notebook writes
-----------------------
A notebook draws its figure and shows it (:func:`pinsym.plotting.show`) but writes nothing
until its final cell's checks have passed; then it writes its figure and record into
``output_dir(stem, params)``:

* the repository's ``figures/`` (:data:`FIGURES`) only for a *canonical run*: a stem of
  :data:`CANONICAL`, executed from the repository's ``notebooks/<stem>.ipynb``, with its
  parameters equal to :data:`CANONICAL_PARAMETERS` ``[stem]``;
* anything else (a copy, in ``notebooks/`` or elsewhere, an edited parameters cell, a
  non-editable install) writes into the ``directory`` argument if given, else into
  ``$PINSYM_FIGURES`` if that variable is set, else into ``pinsym-figures/`` next to the
  notebook (:func:`pinsym._env.local_figures`).

Which file a kernel executes is known from ``$PINSYM_NOTEBOOK`` (set by ``pinsym reproduce``
and by the nbval hook) or from Jupyter's ``$JPY_SESSION_NAME``; a client that says neither
(plain nbclient, papermill) counts as the canonical notebook only if its working directory is
the repository's ``notebooks/`` and the parameters are canonical -- then it computes exactly
what the canonical notebook computes.

Records
-------
The last cell of every notebook records its key numbers with one call,
``pinsym.reproduce.record("NN-topic", {...}, directory=out)``, into ``<out>/NN-topic.json``
(sorted keys, numbers rounded to :data:`RECORD_DIGITS` significant digits, no timestamps:
byte-stable).  ``pinsym reproduce`` ends with the table ``quantity | paper | this run | note``
built from the records in ``figures/`` and the paper's printed values,
:data:`pinsym.paper.REPRODUCED`; quantities marked ``(instance)`` there are numbers of the
paper's own random network, which the paper does not give: the table marks them
(:data:`INSTANCE_NOTE`), since a different draw is not expected to match them.  The record of
the claims audit (:data:`AUDIT_STEM`, one row per claim: verdict, evidence, key numbers) is not
part of that table; ``pinsym reproduce`` prints it after it as its own table (:func:`audit_table`).

=======================================  ====================================================
:data:`CANONICAL`,                       the canonical notebooks' stems and the canonical
:data:`CANONICAL_PARAMETERS`             values of their parameters cells
:func:`run_notebooks`                    execute the canonical notebooks (all or some), print
                                         the table
:func:`execute`                          execute one notebook file in place (any file)
:func:`notebook_stems`                   the canonical stems whose notebook is present
:func:`parameters`, :func:`is_canonical` a notebook's parameters; are they the canonical ones
:func:`output_dir`, :func:`display_path` where a notebook writes; that place, printably
:func:`record`, :func:`read_record`      write / read ``<directory>/<stem>.json``
:func:`summary_rows`                     rows ``(stem, quantity, paper, this run)``
:func:`format_table`                     those rows as the text table
:func:`audit_table`                      the table of notebook 07's record, the audit of the
                                         paper's claims (:mod:`pinsym.paper.audit`)
=======================================  ====================================================

The paths (:data:`ROOT`, :data:`NOTEBOOKS`, :data:`FIGURES`) and the environment of the
kernels (:data:`DETERMINISTIC_ENV`, :func:`deterministic_environment`) live in
:mod:`pinsym._env` and are re-exported here.

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> record("05-large-pinning-strength", {"pinned nodes m": 30, "mu*_1": -0.349996750001}, directory=d)
{'mu*_1': -0.349997, 'pinned nodes m': 30}
>>> rows = summary_rows(["05-large-pinning-strength"], directory=d)
>>> [r for r in rows if r[1] in ("pinned nodes m", "mu*_1")]
[('05-large-pinning-strength', 'pinned nodes m', 30, 30), ('05-large-pinning-strength', 'mu*_1', None, -0.349997)]
>>> params = dict(CANONICAL_PARAMETERS["02-single-node-pinning"], C_STAR=3.0)
>>> is_canonical("02-single-node-pinning", params)
False
>>> output_dir("02-single-node-pinning", params, directory=d) == d
True
"""

from __future__ import annotations

import json
import math
import numbers
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ._env import (DETERMINISTIC_ENV, FIGURES, FIGURES_ENV, NOTEBOOK_ENV, NOTEBOOKS, ROOT,
                   deterministic_environment, local_figures, write_if_changed)
from .errors import ParameterError, PinsymError

__all__ = ["ROOT", "NOTEBOOKS", "FIGURES", "RECORD_DIGITS", "DETERMINISTIC_ENV", "CANONICAL", "AUDIT_STEM",
           "CANONICAL_PARAMETERS", "INSTANCE_TAG", "INSTANCE_NOTE", "NotACheckoutError", "run_notebooks",
           "execute", "notebook_stems", "parameters", "is_canonical", "current_notebook", "output_dir",
           "display_path", "record", "read_record", "summary_rows", "format_table", "audit_table", "is_instance",
           "deterministic_environment"]

#: Significant digits of the numbers :func:`record` writes: far above the notebooks' checks,
#: far below the ~1e-13 relative spread of BLAS rounding, so the files are byte-stable.
RECORD_DIGITS = 6
#: Placeholder in the summary table where a value is missing.
MISSING = "\u2014"

#: The canonical notebooks, ``notebooks/<stem>.ipynb``: the one list that ``pinsym reproduce``
#: runs and nbval collects (``notebooks/conftest.py``); only these write into ``figures/``.
CANONICAL = ("01-gershgorin-delay-bound", "02-single-node-pinning", "03-lambert-w-homogeneous",
             "04-small-pinning-strength", "05-large-pinning-strength", "06-exact-stability-charts",
             "07-claims-audit", "08-choosing-pinned-nodes", "09-ensembles")

#: The notebook whose record is the audit of the paper's claims: printed as its own table
#: (:func:`audit_table`), not in the quantity table of :func:`summary_rows`.
AUDIT_STEM = "07-claims-audit"

#: The canonical values of each notebook's parameters cell (name -> value, as in the cell;
#: tuples and lists compare equal).  A run with other values writes outside ``figures/``.
CANONICAL_PARAMETERS = {
    "01-gershgorin-delay-bound": {
        "L_FIXED": 5, "C_FIXED": 1.0, "C_RANGE": (0.05, 50.0, 41), "L_MAX": 30,
        "C_MARKS": [0.1, 1.0, 10.0, 50.0], "L_MARKS": [1, 3, 10, 20],
        "FAMILIES": [("star", 0.0), ("star", 0.1), ("star", 1.0), ("complete", 0.1), ("complete", 1.0)],
        "SKIP": [("complete", 20, 1.0)],
    },
    "02-single-node-pinning": {
        "PINNED": 0, "C_STAR": 4.48, "OFFSET": 0.1, "C_RANGE": (0.2, 20.0, 40), "N": 100, "P_EDGE": 0.03,
        "GRAPH_SEED": 0, "S": 1.0, "T_END": 400.0, "HISTORY_SEED": 2,
    },
    "03-lambert-w-homogeneous": {
        "N": 20, "PINNED_SETS": [[0], ("every", 5), ("every", 2), ("random", 0.3, 0)],
        "CASES": [(1.0, 0.5), (5.0, 0.3), (1.0, 2.0), (5.0, 0.5)],
        "EXTRA_PANELS": [(5.0, 0.5, 0), (1.0, 2.0, 2)], "BRANCHES": (-3, 3), "K_ENGINE": 16,
    },
    "04-small-pinning-strength": {
        "N": 100, "P_EDGE": 0.03, "GRAPH_SEED": 0, "PIN_SEED": 0,
        "FIXED": {"tau_p": 0.1, "c": 0.1, "f": 0.3, "tau_r": 0.1},
        "SWEEPS": {"c": [0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1.0], "f": [0.1, 0.2, 0.3, 0.5, 0.7],
                   "mean_degree": [3.0, 3.4, 4.5, 6.0, 10.0], "tau_r": [0.0, 0.1, 0.2, 0.5, 1.0]},
        "C_SMALL": 0.2,
    },
    "05-large-pinning-strength": {
        "N": 100, "P_EDGE": 0.03, "F": 0.3, "TAU_R": 0.1, "GRAPH_SEED": 0, "PIN_SEED": 0, "TAU_PC": 1.0,
        "C_TEXT": [1.0, 3.0, 10.0, 30.0, 100.0, 1000.0], "LE_MAX_C": 100.0, "TAU_P_CAPTION": 0.1,
        "C_CAPTION": [5.0, 10.0, 15.0, 16.0, 20.0], "C_FIT": 10.0,
    },
    "06-exact-stability-charts": {
        "N": 100, "P_EDGE": 0.03, "F": 0.3, "GRAPH_SEED": 0, "PIN_SEED": 0, "TAU_R": 0.1, "SINGLE_PIN": 0,
        "GAP_C": [1.0, 1.5, 2.0, 3.0, 4.48, 6.0, 8.0, 10.0], "C_FIXED": 2.0, "TAU_P_FIXED": 0.9, "SWITCH_C": 2.0,
        "DIRECTED": {"n": 20, "chords": 20, "pins": 3, "seed": 0, "c": 3.6, "tau_r": 0.5, "tau_p": 0.5},
        "SWITCH_C_DIRECTED": 3.4,
        "CHARTS": {
            "a": {"x": ("c", 0.1, 10.0), "y": ("tau_p", 0.0, 0.4), "min_cells": 100},
            "b": {"x": ("c", 1.0, 10.0), "y": ("tau_p", 0.0, 3.0)},
            "d": {"x": ("tau_r", 0.0, 2.0), "y": ("tau_p", 0.0, 1.0), "lines": 5, "n_omega": 300},
            "e": {"x": ("c", 0.5, 2.4), "y": ("tau_r", 0.0, 2.0), "lines": 3, "n_omega": 300},
            "g": {"x": ("c", 0.1, 10.0), "y": ("tau_p", 0.0, 2.0)},
            "h": {"x": ("tau_r", 0.0, 3.0), "y": ("tau_p", 0.0, 1.0), "lines": 5, "n_omega": 300},
            "i": {"x": ("c", 2.0, 6.0), "y": ("tau_r", 0.0, 3.0), "lines": 25, "n_omega": 400},
        },
        "RESOLUTION": (100, 75), "MIN_CELLS": 60, "BOUND_POINTS": 16,
    },
    "07-claims-audit": {"ENSEMBLE_SIZE": 12, "SEED": 0},
    "08-choosing-pinned-nodes": {
        "N": 100, "P_EDGE": 0.03, "GRAPH_SEED": 0, "C_PAPER": 4.0, "KARATE_WEIGHTED": False, "C_KARATE": 1.5,
        "TOP": 5, "REGRET_C": [0.5, 1.0, 2.0, 4.0, 8.0], "M_MAX": 5, "EXHAUSTIVE_MAX": 2, "N_RANDOM": 1000,
        "SEED": 0, "SMALL_C": {"c": 0.05, "tau_r": 0.1, "tau_p": 0.1},
    },
    "09-ensembles": {
        "N": 24, "C": 0.1, "TAU_P": 0.1, "BASE": {"m": 7, "tau_r": 0.1, "mean_degree": 3.4}, "PINNED": [2, 7],
        "TAU_R": [0.0, 0.1], "MEAN_DEGREE": [3.4, 8.0], "DEGREE_TAU_R": [0.0, 0.1], "SIZE": 200, "SEED": 0,
        "EXECUTOR": None,
    },
}

#: The mark of :data:`pinsym.paper.REPRODUCED` for a number of the paper's own random network.
INSTANCE_TAG = "(instance)"
#: The footnote of the summary table for the rows it marks ``instance``.
INSTANCE_NOTE = ("instance: a number of the paper's own random network, which the paper does not give; "
                 "this run uses another draw (pinsym.paper.network), so the two columns are not expected "
                 "to agree (compare orders of magnitude only)")


class NotACheckoutError(PinsymError):
    """``pinsym reproduce`` without the repository's notebooks (pinsym not installed from a checkout)."""


def notebook_stems():
    """The stems of :data:`CANONICAL` whose notebook is present in :data:`NOTEBOOKS`, in order.

    Returns
    -------
    list of str
        Empty when the notebooks directory is missing (pinsym installed without the repository).
    """
    return [s for s in CANONICAL if (NOTEBOOKS / f"{s}.ipynb").is_file()]


def _check_checkout():
    """Raise :class:`NotACheckoutError` unless every canonical notebook is in :data:`NOTEBOOKS`."""
    if not NOTEBOOKS.is_dir():
        raise NotACheckoutError(
            f"pinsym reproduce needs the notebooks of a checkout of the pinsym repository, and there is "
            f"no directory {NOTEBOOKS} next to the installed package: clone the repository and install it "
            f"with `pip install -e .` (editable, so that pinsym.reproduce.NOTEBOOKS is its notebooks/), "
            f"then run `pinsym reproduce` again")
    missing = [s for s in CANONICAL if not (NOTEBOOKS / f"{s}.ipynb").is_file()]
    if missing:
        raise NotACheckoutError(
            f"pinsym reproduce: canonical notebook(s) missing from {NOTEBOOKS}: "
            f"{', '.join(m + '.ipynb' for m in missing)}; it needs a complete checkout of the repository "
            f"installed with `pip install -e .`")


def _normal(value):
    """A comparable form of a parameter value: tuples as lists, numpy scalars as Python numbers."""
    if isinstance(value, dict):
        return {str(k): _normal(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, range)):
        return [_normal(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy scalars and arrays
        return _normal(value.tolist())
    return value


def parameters(stem, namespace):
    """The values of a notebook's parameters cell: the names of :data:`CANONICAL_PARAMETERS` ``[stem]``.

    Parameters
    ----------
    stem : str
        A stem of :data:`CANONICAL`.
    namespace : mapping
        Where the parameters cell assigned them (a notebook passes ``globals()``).

    Returns
    -------
    dict
        Name -> value, in the order of :data:`CANONICAL_PARAMETERS` ``[stem]``.

    Raises
    ------
    ParameterError
        For a stem not in :data:`CANONICAL`, or a parameter the namespace lacks.
    """
    if stem not in CANONICAL_PARAMETERS:
        raise ParameterError(f"stem: {stem!r} is not a canonical notebook; canonical: {list(CANONICAL)}")
    missing = [k for k in CANONICAL_PARAMETERS[stem] if k not in namespace]
    if missing:
        raise ParameterError(f"namespace: the parameters cell of {stem} must assign {', '.join(missing)} "
                             f"(its parameters are {', '.join(CANONICAL_PARAMETERS[stem])})")
    return {k: namespace[k] for k in CANONICAL_PARAMETERS[stem]}


def is_canonical(stem, params):
    """Whether ``params`` are the canonical parameters of notebook ``stem``.

    Parameters
    ----------
    stem : str
        A notebook stem (any: a stem outside :data:`CANONICAL` is never canonical).
    params : dict
        Name -> value, as returned by :func:`parameters`.

    Returns
    -------
    bool
        ``True`` iff ``stem`` is in :data:`CANONICAL` and ``params`` equals
        :data:`CANONICAL_PARAMETERS` ``[stem]`` (tuples and lists alike, numpy scalars as numbers).
    """
    ref = CANONICAL_PARAMETERS.get(stem)
    if ref is None or not isinstance(params, dict):
        return False
    return _normal(dict(params)) == _normal(ref)


def current_notebook():
    """The notebook file this kernel executes, if the client said which; else ``None``.

    Returns
    -------
    pathlib.Path or None
        ``$PINSYM_NOTEBOOK`` (``pinsym reproduce``, the nbval hook), else the file named by
        Jupyter's ``$JPY_SESSION_NAME`` in the working directory (the notebook's directory).
    """
    path = os.environ.get(NOTEBOOK_ENV, "").strip()
    if path:
        return Path(path).expanduser().absolute()
    session = os.environ.get("JPY_SESSION_NAME", "").strip()
    if session.endswith(".ipynb"):
        return Path.cwd() / Path(session).name
    return None


def _runs_from_repository(stem, notebook):
    target = NOTEBOOKS / f"{stem}.ipynb"
    if not target.is_file():
        return False
    if notebook is not None:
        return Path(notebook).resolve() == target.resolve()
    return Path.cwd().resolve() == NOTEBOOKS.resolve()


def output_dir(stem, params, directory=None, notebook=None):
    """Where notebook ``stem`` writes its figure and record: ``figures/`` only for a canonical run.

    Parameters
    ----------
    stem : str
        The notebook's stem, ``"NN-topic"``.
    params : dict
        Its parameters (:func:`parameters`).
    directory : path-like, optional
        Write here, whatever the run (an argument wins over everything below).
    notebook : path-like, optional
        The notebook file being run (default :func:`current_notebook`; when unknown, the working
        directory stands for it).

    Returns
    -------
    pathlib.Path
        ``directory`` if given; else :data:`FIGURES` for a canonical run (``stem`` in
        :data:`CANONICAL`, the file is the repository's ``notebooks/<stem>.ipynb`` and
        :func:`is_canonical`); else ``$PINSYM_FIGURES`` if set, else ``pinsym-figures/`` next
        to the notebook.  Not created here (:func:`pinsym.plotting.save` and :func:`record` do).

    Raises
    ------
    ParameterError
        For a stem that is not a plain file stem.
    """
    from .plotting import _check_stem

    _check_stem(stem)
    if stem.endswith(".ipynb"):
        raise ParameterError(f"stem: expected a notebook stem like '02-single-node-pinning', got {stem!r}")
    if directory is not None:
        return Path(directory)
    nb = Path(notebook) if notebook is not None else current_notebook()
    if stem in CANONICAL and is_canonical(stem, params) and _runs_from_repository(stem, nb):
        return FIGURES
    return local_figures(nb.parent if nb is not None else None)


def display_path(path):
    """``path`` for a printout: relative to the repository (``figures``) if inside it, else absolute.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    str
    """
    path = Path(path).absolute()
    try:
        return path.relative_to(ROOT).as_posix()
    except ValueError:
        return str(path)


def execute(path, timeout=900, env=None):
    """Execute the notebook file ``path`` in place with nbclient; return the seconds it took.

    The kernel runs in the notebook's directory with ``$PINSYM_NOTEBOOK`` set to ``path``, so
    :func:`output_dir` knows which file it runs: a file other than a canonical notebook of the
    repository never writes into ``figures/``.  The notebook is written back only if every cell
    ran, with volatile metadata removed.

    Parameters
    ----------
    path : path-like
        The ``.ipynb`` file.
    timeout : float
        Seconds per cell.
    env : dict, optional
        Environment of the kernel (default: ``os.environ``); ``$PINSYM_NOTEBOOK`` is added.

    Returns
    -------
    float

    Raises
    ------
    nbclient.exceptions.CellExecutionError
        When a cell fails (e.g. a check of the final cell); the file is left as it was.
    """
    import nbformat
    from nbclient import NotebookClient

    path = Path(path).absolute()
    nb = nbformat.read(path, as_version=4)
    kernel_env = dict(os.environ if env is None else env)
    kernel_env[NOTEBOOK_ENV] = str(path)
    t0 = time.perf_counter()
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute(env=kernel_env)
    _clean(nb)
    nbformat.write(nb, path)
    return time.perf_counter() - t0


def _clean(nb):
    nb.metadata.pop("widgets", None)
    nb.metadata.pop("papermill", None)
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata.get("language_info", {}).pop("version", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("ExecuteTime", None)


def record(stem, values, digits=RECORD_DIGITS, directory=None):
    """Write a notebook's key numbers to ``<directory>/<stem>.json``; return them as written.

    Parameters
    ----------
    stem : str
        The notebook's stem, one of :data:`CANONICAL`.
    values : dict
        Quantity name (str) -> value: a real number (rounded to ``digits`` significant
        digits; integers are kept), a bool or a short str (e.g. a verdict).
    digits : int
        Significant digits (default :data:`RECORD_DIGITS`).
    directory : path-like, optional
        Where to write: a notebook passes ``output_dir(stem, params)`` (:data:`FIGURES` for a
        canonical run only).  Default: ``$PINSYM_FIGURES``, else ``pinsym-figures/`` in the
        working directory -- never :data:`FIGURES`.

    Returns
    -------
    dict
        The rounded values, sorted by name.

    Raises
    ------
    ParameterError
        For a stem not in :data:`CANONICAL`, a non-str name, a complex, NaN or infinite number
        or another type of value, or ``digits`` not in ``1..17``.
    """
    if not isinstance(stem, str) or stem not in CANONICAL:
        raise ParameterError(f"stem: {stem!r} is not a canonical notebook stem; canonical: {list(CANONICAL)}")
    if isinstance(digits, bool) or not isinstance(digits, numbers.Integral) or not 1 <= digits <= 17:
        raise ParameterError(f"digits: expected an integer in 1..17, got {digits!r}")
    if not isinstance(values, dict):
        raise ParameterError(f"values: expected a dict of quantity name -> value, got {type(values).__name__}")
    rounded = {}
    for name, v in values.items():
        if not isinstance(name, str) or not name:
            raise ParameterError(f"values: quantity names must be non-empty str, got {name!r}")
        rounded[name] = _round(name, v, int(digits))
    rounded = dict(sorted(rounded.items()))
    path = Path(directory if directory is not None else local_figures()) / f"{stem}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"stem": stem, "significant_digits": int(digits), "values": rounded},
                      indent=1, sort_keys=True, ensure_ascii=False)
    write_if_changed(path, (text + "\n").encode("utf-8"))
    return rounded


def read_record(stem, directory=None):
    """The values :func:`record` wrote for ``stem`` in ``directory`` (default :data:`FIGURES`).

    Parameters
    ----------
    stem : str
    directory : path-like, optional

    Returns
    -------
    dict or None
        ``None`` if there is no file.
    """
    path = Path(FIGURES if directory is None else directory) / f"{stem}.json"
    if not path.exists():
        return None
    return json.loads(path.read_text(encoding="utf-8"))["values"]


def is_instance(quantity):
    """Whether ``quantity`` is a number of the paper's random network (marked ``(instance)``).

    Parameters
    ----------
    quantity : str
        A quantity name of a record or of :data:`pinsym.paper.REPRODUCED`.

    Returns
    -------
    bool
        ``True`` iff the name contains :data:`INSTANCE_TAG`.
    """
    return INSTANCE_TAG in quantity


def summary_rows(stems=None, directory=None, paper=None):
    """Rows ``(stem, quantity, paper value, this run)`` of the closing table of ``pinsym reproduce``.

    Parameters
    ----------
    stems : iterable of str, optional
        Notebook stems of :data:`CANONICAL` (default: all of them but :data:`AUDIT_STEM`, whose
        record is :func:`audit_table`'s).  A stem without a record is skipped.
    directory : path-like, optional
        Where the records are (default :data:`FIGURES`).
    paper : dict, optional
        ``{stem: {quantity: value or None}}`` (default :data:`pinsym.paper.REPRODUCED`).

    Returns
    -------
    list of tuple
        Per stem, first the quantities of ``paper`` in its order, then the other recorded
        quantities sorted by name; a value that is missing on either side is ``None``.
        :func:`is_instance` tells the rows that :func:`format_table` marks.

    Raises
    ------
    ParameterError
        For a stem not in :data:`CANONICAL`.
    """
    if paper is None:
        from .paper import REPRODUCED as paper
    stems = [s for s in CANONICAL if s != AUDIT_STEM] if stems is None else list(stems)
    unknown = [s for s in stems if s not in CANONICAL]
    if unknown:
        raise ParameterError(f"stems: {unknown[0]!r} is not a canonical notebook; canonical: {list(CANONICAL)}")
    rows = []
    for stem in stems:
        got = read_record(stem, directory)
        if got is None:
            continue
        ref = paper.get(stem, {})
        for q in list(ref) + sorted(set(got) - set(ref)):
            rows.append((stem, q, ref.get(q), got.get(q)))
    return rows


def format_table(rows):
    """The rows of :func:`summary_rows` as a text table ``quantity | paper | this run | note``.

    Rows of the paper's random instance (:func:`is_instance`) say ``instance *`` in the last
    column, and the table then ends with the footnote ``* ...`` (:data:`INSTANCE_NOTE`).

    Parameters
    ----------
    rows : list of tuple

    Returns
    -------
    str
    """
    cells = [(q, _show(p), _show(r), "instance *" if is_instance(q) else "") for _stem, q, p, r in rows]
    wq = max([len("quantity")] + [len(c[0]) + 2 for c in cells])
    wp = max([len("paper")] + [len(c[1]) for c in cells])
    wr = max([len("this run")] + [len(c[2]) for c in cells])
    lines = [f"{'quantity':<{wq}} | {'paper':<{wp}} | {'this run':<{wr}} | note",
             f"{'-' * wq}-+-{'-' * wp}-+-{'-' * wr}-+-{'-' * 10}"]
    stem = None
    for (st, *_), (q, p, r, note) in zip(rows, cells):
        if st != stem:
            lines.append(st)
            stem = st
        lines.append((f"  {q:<{wq - 2}} | {p:<{wp}} | {r:<{wr}}" + (f" | {note}" if note else "")).rstrip())
    if any(c[3] for c in cells):
        lines += ["", f"* {INSTANCE_NOTE}"]
    return "\n".join(lines)


def audit_table(directory=None):
    """The claims audit of notebook ``07-claims-audit`` as a text table, from its record.

    Parameters
    ----------
    directory : path-like, optional
        Where the record is (default :data:`FIGURES`).

    Returns
    -------
    str or None
        The heading and :func:`pinsym.paper.audit.format_audit` of the claims in
        ``<directory>/07-claims-audit.json``; ``None`` if there is no such record.

    Raises
    ------
    ParameterError
        If the record is not an audit record (:func:`pinsym.paper.audit.claims_from_record`).
    """
    values = read_record(AUDIT_STEM, directory)
    if values is None:
        return None
    from .paper.audit import claims_from_record, format_audit

    path = Path(FIGURES if directory is None else directory) / f"{AUDIT_STEM}.json"
    return (f"claims of the paper, audited (notebook {AUDIT_STEM}, {display_path(path)}):\n"
            + format_audit(claims_from_record(values)))


def run_notebooks(only=None, jobs=1, out=print):
    """Execute the canonical notebooks (all, or the stems in ``only``) and print the closing table.

    Parameters
    ----------
    only : iterable of str, optional
        Stems of :data:`CANONICAL` to run (default: all of them).
    jobs : int
        Notebooks executed at the same time.
    out : callable
        Where the lines of the report go.

    Returns
    -------
    int
        The exit code: 0 if every notebook ran (its checks passed), 1 otherwise.

    Raises
    ------
    NotACheckoutError
        Without the repository's notebooks (pinsym installed from a wheel, or not with
        ``pip install -e``), or with one of them missing.
    ParameterError
        For ``jobs`` not an integer >= 1, or a stem of ``only`` that is not canonical.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError(f"jobs: expected an integer >= 1, got {jobs!r}")
    stems = list(CANONICAL)
    if only:
        unknown = [s for s in only if s not in CANONICAL]
        if unknown:
            raise ParameterError(f"only: {unknown[0]!r} is not a canonical notebook (pinsym reproduce runs only "
                                 f"pinsym.reproduce.CANONICAL: {', '.join(CANONICAL)}); execute a copy with "
                                 f"Jupyter or pinsym.reproduce.execute, it then writes outside figures/")
        stems = [s for s in stems if s in set(only)]
    _check_checkout()
    FIGURES.mkdir(exist_ok=True)
    deterministic_environment()
    kernel_env = {k: v for k, v in os.environ.items() if k != FIGURES_ENV}
    failures = []

    def one(stem):
        try:
            dt = execute(NOTEBOOKS / f"{stem}.ipynb", env=kernel_env)
            out(f"  ran {stem}.ipynb in {dt:.1f} s")
            return stem, dt, None
        except Exception as exc:  # report and go on with the others
            out(f"  FAILED {stem}.ipynb: {type(exc).__name__}: {_last_error(exc)}")
            return stem, None, exc

    t0 = time.perf_counter()
    out(f"pinsym reproduce: {len(stems)} notebook(s), {jobs} at a time")
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(one, stems))
    for stem, _dt, exc in results:
        if exc is not None:
            failures.append(stem)
    out(f"done in {time.perf_counter() - t0:.1f} s; figures in {FIGURES}")
    ran = [stem for stem, _dt, exc in results if exc is None]
    rows = summary_rows([s for s in (CANONICAL if only else ran) if s != AUDIT_STEM])
    if rows:
        out("")
        out(format_table(rows))
    audit = audit_table() if (only or AUDIT_STEM in ran) else None
    if audit:
        out("")
        out(audit)
    if failures:
        out(f"failed: {', '.join(failures)}")
        return 1
    return 0


def _last_error(exc):
    """The line of a (cell) exception that names the error, without ANSI colour codes."""
    import re

    lines = [re.sub(r"\x1b\[[0-9;]*m", "", ln).strip() for ln in str(exc).splitlines()]
    lines = [ln for ln in lines if ln]
    named = [i for i, ln in enumerate(lines) if re.match(r"^[A-Za-z_.]*(Error|Exception|Violation)\b", ln)]
    if not named:
        return (lines or [""])[-1][:600]
    i = named[-1]
    text = lines[i]
    if text.endswith(":") and i + 1 < len(lines):  # a message that starts on the next line (numpy.testing)
        text = f"{text} {lines[i + 1]}"
    return text[:600]


def _round(name, v, digits):
    if isinstance(v, (bool, str)):
        return v
    import numpy as np

    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, numbers.Integral):
        return int(v)
    if isinstance(v, numbers.Real):
        x = float(v)
        if not math.isfinite(x):
            raise ParameterError(f"values: {name!r} is {x!r}; record finite numbers only")
        return float(f"{x:.{digits}g}")
    raise ParameterError(f"values: {name!r} must be a real number, bool or str, got {v!r} "
                         f"({type(v).__name__}); record real and imaginary parts separately")


def _show(v):
    if v is None:
        return MISSING
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{RECORD_DIGITS}g}"
    return str(v)
