"""``pinsym reproduce``: execute the notebooks headless and regenerate ``figures/``.

Each ``notebooks/NN-topic.ipynb`` writes ``figures/NN-topic.{pdf,png}``.  Notebooks are
executed in place with nbclient (kernel of the current environment) and written back
with volatile metadata removed, so a clean checkout stays clean.
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from .errors import ParameterError

__all__ = ["ROOT", "NOTEBOOKS", "FIGURES", "run_notebooks", "notebook_stems"]

#: Repository root (pinsym is installed in editable mode from it).
ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
FIGURES = ROOT / "figures"


def notebook_stems():
    """Stems of the notebooks present, sorted."""
    return sorted(p.stem for p in NOTEBOOKS.glob("[0-9][0-9]-*.ipynb"))


#: BLAS/OpenMP thread counts for the notebook kernels: one thread makes every rounding, and
#: hence every figure's pixels, independent of the machine's load and core count.
DETERMINISTIC_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                     "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}


def deterministic_environment():
    """Set :data:`DETERMINISTIC_ENV` in ``os.environ`` (inherited by the kernels started later)."""
    import os

    os.environ.update(DETERMINISTIC_ENV)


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
            out(f"  FAILED {stem}.ipynb: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}")
            return stem, None, exc

    t0 = time.perf_counter()
    out(f"pinsym reproduce: {len(stems)} notebook(s), {jobs} at a time")
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(one, stems))
    for stem, _dt, exc in results:
        if exc is not None:
            failures.append(stem)
    out(f"done in {time.perf_counter() - t0:.1f} s; figures in {FIGURES}")
    if failures:
        out(f"failed: {', '.join(failures)}")
        return 1
    return 0
