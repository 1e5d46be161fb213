"""Paths of the repository and the deterministic environment: the one module every layer may import.

=====================================  ======================================================
:data:`ROOT`, :data:`NOTEBOOKS`,       the repository root (pinsym is installed in editable
:data:`FIGURES`                        mode from it), its ``notebooks/`` and ``figures/``
:data:`DETERMINISTIC_ENV`              one BLAS/OpenMP thread, the Agg backend, a fixed hash
                                       seed: what the notebook kernels and the pool workers run
:func:`deterministic_environment`      set :data:`DETERMINISTIC_ENV` in ``os.environ`` for
                                       good (kernels started later inherit it)
:func:`_deterministic_environ`         the same for the duration of a ``with`` block only
                                       (while a process pool starts its workers)
:data:`FIGURES_ENV`,                   where a notebook that is not a canonical one writes its
:data:`LOCAL_FIGURES`,                 figure and record: ``$PINSYM_FIGURES``, else
:func:`local_figures`                  ``pinsym-figures/`` next to the notebook (never
                                       :data:`FIGURES`; see :mod:`pinsym.reproduce`)
:data:`NOTEBOOK_ENV`                   ``PINSYM_NOTEBOOK``: the path of the notebook a kernel
                                       runs, set by ``pinsym reproduce`` and the nbval hook
=====================================  ======================================================

This module imports nothing from pinsym, so that :mod:`pinsym.plotting`,
:mod:`pinsym.parallel` and :mod:`pinsym.reproduce` can share these names without importing
each other.

Examples
--------
>>> import os
>>> before = os.environ.get("OMP_NUM_THREADS")
>>> with _deterministic_environ():
...     os.environ["OMP_NUM_THREADS"]
'1'
>>> os.environ.get("OMP_NUM_THREADS") == before
True
>>> FIGURES.name, NOTEBOOKS.parent == ROOT
('figures', True)
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

__all__ = ["ROOT", "NOTEBOOKS", "FIGURES", "DETERMINISTIC_ENV", "deterministic_environment", "FIGURES_ENV",
           "NOTEBOOK_ENV", "LOCAL_FIGURES", "local_figures"]

#: Repository root (pinsym is installed in editable mode from it).
ROOT = Path(__file__).resolve().parents[1]
#: The notebooks, ``notebooks/NN-topic.ipynb``.
NOTEBOOKS = ROOT / "notebooks"
#: The figures and records the notebooks write, ``figures/NN-topic.{pdf,png,json}``.
FIGURES = ROOT / "figures"

#: Environment variable naming the directory where a notebook that is not a canonical one (a copy,
#: an edited copy, other parameters) writes its figure and record.
FIGURES_ENV = "PINSYM_FIGURES"
#: Environment variable holding the path of the notebook a kernel executes (``pinsym reproduce``
#: and the nbval hook of ``notebooks/conftest.py`` set it; Jupyter's own ``JPY_SESSION_NAME`` is
#: read too).
NOTEBOOK_ENV = "PINSYM_NOTEBOOK"
#: Default output directory of such a notebook, next to it (the kernel's working directory).
LOCAL_FIGURES = "pinsym-figures"

#: BLAS/OpenMP thread counts for the notebook kernels: one thread makes every rounding, and
#: hence every figure's pixels, independent of the machine's load and core count.
DETERMINISTIC_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                     "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}


def deterministic_environment():
    """Set :data:`DETERMINISTIC_ENV` in ``os.environ`` (inherited by the kernels started later).

    See Also
    --------
    _deterministic_environ : the same, undone at the end of a ``with`` block.
    """
    os.environ.update(DETERMINISTIC_ENV)


@contextlib.contextmanager
def _deterministic_environ():
    """``os.environ`` updated with :data:`DETERMINISTIC_ENV`, and restored on exit.

    Used while a process pool starts its workers: spawned processes inherit the environment
    of the moment they start, so they round exactly as a notebook kernel does.

    Yields
    ------
    None
    """
    saved = {k: os.environ.get(k) for k in DETERMINISTIC_ENV}
    os.environ.update(DETERMINISTIC_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def local_figures(notebook_dir=None):
    """Where a notebook that is not a canonical one writes: ``$PINSYM_FIGURES``, else ``pinsym-figures/``.

    Parameters
    ----------
    notebook_dir : path-like, optional
        The notebook's directory (default: the working directory, which is the notebook's
        directory in Jupyter, nbclient, ``pinsym reproduce`` and nbval).

    Returns
    -------
    pathlib.Path
        ``$PINSYM_FIGURES`` if that variable is set and not empty, else
        ``<notebook_dir>/pinsym-figures``; never created here.
    """
    env = os.environ.get(FIGURES_ENV, "").strip()
    if env:
        return Path(env).expanduser()
    return Path(notebook_dir if notebook_dir is not None else Path.cwd()) / LOCAL_FIGURES


def write_if_changed(path, data):
    """Write ``data`` (bytes) to ``path`` unless the file already holds exactly them.

    An unchanged file keeps its modification time (a figure regenerated byte for byte is not
    touched), and a changed one is replaced at once (written next to it, then renamed), so
    that a reader never sees half a file.

    Parameters
    ----------
    path : str or os.PathLike
    data : bytes

    Returns
    -------
    bool
        Whether the file was written.
    """
    import tempfile
    from pathlib import Path

    path = Path(path)
    try:
        if path.read_bytes() == data:
            return False
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return True
