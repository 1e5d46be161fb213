"""pytest configuration of ``notebooks/``: nbval collects the canonical notebooks only.

The list is :data:`pinsym.reproduce.CANONICAL`, the one that ``pinsym reproduce`` runs too: a
copy saved next to them (say ``02-single-node-pinning-c6.ipynb``) is not collected, so an
edited copy neither fails the test suite nor overwrites ``figures/``.  A notebook named on the
command line is still run, as pytest runs any file it is given.

Before nbval starts a notebook's kernel, ``$PINSYM_NOTEBOOK`` is set to that notebook's path
(and restored afterwards), so that :func:`pinsym.reproduce.output_dir` knows which file the
kernel runs: only the canonical notebooks write into ``figures/``.
"""

import os
from pathlib import Path

import pytest

from pinsym._env import NOTEBOOK_ENV
from pinsym.reproduce import CANONICAL

HERE = Path(__file__).resolve().parent


def is_collected(path):
    """Whether nbval collects ``path``: a notebook of this directory whose stem is canonical.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    bool
        ``False`` for a ``.ipynb`` file directly in ``notebooks/`` whose stem is not in
        :data:`pinsym.reproduce.CANONICAL`, ``True`` for anything else.
    """
    path = Path(path)
    if path.suffix != ".ipynb" or path.resolve().parent != HERE:
        return True
    return path.stem in CANONICAL


def pytest_ignore_collect(collection_path, config):
    """Ignore the notebooks of this directory that are not canonical (``None``: no opinion)."""
    if not is_collected(collection_path):
        return True
    return None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    """Run the setup of a notebook's cells (nbval starts its kernel there) with ``$PINSYM_NOTEBOOK`` set."""
    path = getattr(item.parent, "path", None)
    if path is None or Path(path).suffix != ".ipynb":
        yield
        return
    saved = os.environ.get(NOTEBOOK_ENV)
    os.environ[NOTEBOOK_ENV] = str(Path(path).resolve())
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop(NOTEBOOK_ENV, None)
        else:
            os.environ[NOTEBOOK_ENV] = saved
