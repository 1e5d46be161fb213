"""``pinsym reproduce``: execute the notebooks headless and regenerate ``figures/``.

Each ``notebooks/NN-topic.ipynb`` writes ``figures/NN-topic.{pdf,png}``.  Notebooks are
executed in place with nbclient (kernel of the current environment) and written back
with volatile metadata removed, so a clean checkout stays clean.

The last cell of every notebook records its key numbers with one call,
``pinsym.reproduce.record("NN-topic", {...})``, into ``figures/NN-topic.json`` (sorted keys,
numbers rounded to :data:`RECORD_DIGITS` significant digits, no timestamps: byte-stable).
``pinsym reproduce`` ends with the table ``quantity | paper | this run`` built from these
files and the paper's printed values, :data:`pinsym.paper.REPRODUCED`.

=======================================  ====================================================
:func:`run_notebooks`                    execute the notebooks (all or some), print the table
:func:`notebook_stems`                   the stems ``NN-topic`` of the notebooks present
:func:`record`, :func:`read_record`      write / read ``figures/<stem>.json``
:func:`summary_rows`                     rows ``(stem, quantity, paper, this run)``
:func:`format_table`                     those rows as the text table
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
"""

from __future__ import annotations

import json
import math
import numbers
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ._env import DETERMINISTIC_ENV, FIGURES, NOTEBOOKS, ROOT, deterministic_environment
from .errors import ParameterError

__all__ = ["ROOT", "NOTEBOOKS", "FIGURES", "RECORD_DIGITS", "DETERMINISTIC_ENV", "run_notebooks",
           "notebook_stems", "record", "read_record", "summary_rows", "format_table",
           "deterministic_environment"]

#: Significant digits of the numbers :func:`record` writes: far above the notebooks' checks,
#: far below the ~1e-13 relative spread of BLAS rounding, so the files are byte-stable.
RECORD_DIGITS = 6
#: Placeholder in the summary table where a value is missing.
MISSING = "\u2014"


def notebook_stems():
    """Stems of the notebooks present, sorted."""
    return sorted(p.stem for p in NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))


def _execute(path, timeout=900):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    t0 = time.perf_counter()
    NotebookClient(nb, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    _clean(nb)
    nbformat.write(nb, path)
    return time.perf_counter() - t0


def _clean(nb):
    nb.metadata.pop("widgets", None)
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata.get("language_info", {}).pop("version", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("ExecuteTime", None)


def record(stem, values, digits=RECORD_DIGITS, directory=None):
    """Write a notebook's key numbers to ``figures/<stem>.json``; return them as written.

    Parameters
    ----------
    stem : str
        The notebook's stem, ``"NN-topic"`` (a notebook ``notebooks/<stem>.ipynb`` must exist).
    values : dict
        Quantity name (str) -> value: a real number (rounded to ``digits`` significant
        digits; integers are kept), a bool or a short str (e.g. a verdict).
    digits : int
        Significant digits (default :data:`RECORD_DIGITS`).
    directory : path-like, optional
        Where to write (default :data:`FIGURES`).

    Returns
    -------
    dict
        The rounded values, sorted by name.

    Raises
    ------
    ParameterError
        For an unknown stem, a non-str name, a complex, NaN or infinite number or another
        type of value, or ``digits`` not in ``1..17``.
    """
    if not isinstance(stem, str) or stem not in notebook_stems():
        raise ParameterError(f"stem: no notebook {stem!r} in {NOTEBOOKS}; present: {notebook_stems()}")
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
    path = Path(FIGURES if directory is None else directory) / f"{stem}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"stem": stem, "significant_digits": int(digits), "values": rounded},
                      indent=1, sort_keys=True, ensure_ascii=False)
    path.write_text(text + "\n", encoding="utf-8")
    return rounded


def read_record(stem, directory=None):
    """The values :func:`record` wrote for ``stem`` (``None`` if there is no file)."""
    path = Path(FIGURES if directory is None else directory) / f"{stem}.json"
    if not path.exists():
        return None
    return json.loads(path.read_text(encoding="utf-8"))["values"]


def summary_rows(stems=None, directory=None, paper=None):
    """Rows ``(stem, quantity, paper value, this run)`` of the closing table of ``pinsym reproduce``.

    Parameters
    ----------
    stems : iterable of str, optional
        Notebook stems (default: all notebooks).  A stem without a record is skipped.
    directory : path-like, optional
        Where the records are (default :data:`FIGURES`).
    paper : dict, optional
        ``{stem: {quantity: value or None}}`` (default :data:`pinsym.paper.REPRODUCED`).

    Returns
    -------
    list of tuple
        Per stem, first the quantities of ``paper`` in its order, then the other recorded
        quantities sorted by name; a value that is missing on either side is ``None``.

    Raises
    ------
    ParameterError
        For an unknown stem.
    """
    if paper is None:
        from .paper import REPRODUCED as paper
    present = notebook_stems()
    stems = present if stems is None else list(stems)
    unknown = [s for s in stems if s not in present]
    if unknown:
        raise ParameterError(f"stems: no notebook {unknown[0]!r} in {NOTEBOOKS}; present: {present}")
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
    """The rows of :func:`summary_rows` as a text table ``quantity | paper | this run``."""
    cells = [(q, _show(p), _show(r)) for _stem, q, p, r in rows]
    wq = max([len("quantity")] + [len(c[0]) + 2 for c in cells])
    wp = max([len("paper")] + [len(c[1]) for c in cells])
    lines = [f"{'quantity':<{wq}} | {'paper':<{wp}} | this run", f"{'-' * wq}-+-{'-' * wp}-+-{'-' * 10}"]
    stem = None
    for (st, *_), (q, p, r) in zip(rows, cells):
        if st != stem:
            lines.append(st)
            stem = st
        lines.append(f"  {q:<{wq - 2}} | {p:<{wp}} | {r}")
    return "\n".join(lines)


def run_notebooks(only=None, jobs=1, out=print):
    """Execute the notebooks (all, or the stems in ``only``); return the exit code (0 = all ran)."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError(f"jobs: expected an integer >= 1, got {jobs!r}")
    stems = notebook_stems()
    if only:
        unknown = sorted(set(only) - set(stems))
        if unknown:
            raise ParameterError(f"only: no notebook {unknown[0]!r} in {NOTEBOOKS}; present: {stems}")
        stems = [s for s in stems if s in set(only)]
    if not stems:
        out(f"pinsym reproduce: no notebooks in {NOTEBOOKS} yet, so no figure was regenerated.")
        return 0
    FIGURES.mkdir(exist_ok=True)
    deterministic_environment()
    failures = []

    def one(stem):
        try:
            dt = _execute(NOTEBOOKS / f"{stem}.ipynb")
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
    rows = summary_rows(notebook_stems() if only else ran)
    if rows:
        out("")
        out(format_table(rows))
    if failures:
        out(f"failed: {', '.join(failures)}")
        return 1
    return 0


def _last_error(exc):
    """The line of a (cell) exception that names the error, without ANSI colour codes."""
    import re

    lines = [re.sub(r"\x1b\[[0-9;]*m", "", ln).strip() for ln in str(exc).splitlines()]
    lines = [ln for ln in lines if ln]
    named = [ln for ln in lines if re.match(r"^[A-Za-z_.]*(Error|Exception|Violation)\b", ln)]
    return (named or lines or [""])[-1][:300]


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
