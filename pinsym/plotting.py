"""One matplotlib style for every figure, and a byte-stable ``savefig`` into ``figures/``.

Notebook ``notebooks/NN-topic.ipynb`` calls ``save(fig, "NN-topic")``, which writes
``figures/NN-topic.pdf`` and ``figures/NN-topic.png`` with fixed metadata (no dates, no
software versions), so that regenerating a figure on a clean checkout leaves
``git status`` clean.

=============================  ==============================================================
:func:`use_style`              apply :data:`STYLE` (and :data:`COLORS` name the paper's legend)
:func:`save`                   ``<stem>.pdf`` and ``<stem>.png`` with deterministic metadata
:func:`figure_path`            ``figures/<stem>.<suffix>``
:func:`show_saved`             the saved PNG, for a notebook to display what was saved
=============================  ==============================================================

:data:`FIGURES` comes from :mod:`pinsym._env`; this module imports no engine module.

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import matplotlib.pyplot as plt, tempfile, pathlib
>>> use_style()
>>> fig, ax = plt.subplots()
>>> _ = ax.plot([0, 1], [0, 1])
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> paths = save(fig, "00-example", directory=d)
>>> sorted(p.name for p in paths)
['00-example.pdf', '00-example.png']
>>> a = paths[1].read_bytes(); _ = save(fig, "00-example", directory=d); a == paths[1].read_bytes()
True
"""

from __future__ import annotations

from pathlib import Path

from ._env import FIGURES
from .errors import ParameterError

__all__ = ["FIGURES", "STYLE", "COLORS", "use_style", "save", "figure_path", "show_saved"]

#: Colours of the paper's legend: the estimate (blue +), simulation (red diamond), exact (black).
COLORS = {"estimate": "tab:blue", "simulation": "tab:red", "exact": "black", "bound": "tab:green",
          "limit": "tab:purple", "stable": "#cfe8cf", "unstable": "#f6d5d5"}

#: rcParams applied by :func:`use_style`.
STYLE = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "lines.linewidth": 1.5,
    "lines.markersize": 5,
    "svg.hashsalt": "pinsym",
    "pdf.fonttype": 42,
    "path.simplify": False,
}


def use_style():
    """Apply :data:`STYLE` to matplotlib's rcParams."""
    import matplotlib as mpl

    mpl.rcParams.update(STYLE)


def figure_path(stem, suffix, directory=None):
    """``figures/<stem>.<suffix>`` (or inside ``directory``)."""
    return Path(directory or FIGURES) / f"{stem}.{suffix}"


def save(fig, stem, directory=None):
    """Save ``fig`` as ``<stem>.pdf`` and ``<stem>.png`` with deterministic metadata.

    Returns
    -------
    list of pathlib.Path
        The PDF and PNG paths, in that order.
    """
    if not stem or "/" in str(stem) or "\\" in str(stem):
        raise ParameterError(f"stem: expected a file stem like '02-single-node-pinning', got {stem!r}")
    directory = Path(directory or FIGURES)
    directory.mkdir(parents=True, exist_ok=True)
    pdf, png = figure_path(stem, "pdf", directory), figure_path(stem, "png", directory)
    fig.savefig(pdf, metadata={"CreationDate": None, "ModDate": None, "Creator": None, "Producer": None})
    fig.savefig(png, metadata={"Software": None})
    return [pdf, png]


def show_saved(stem, directory=None):
    """The saved ``<stem>.png`` as an IPython image, so a notebook displays what was saved."""
    from IPython.display import Image

    path = figure_path(stem, "png", directory)
    if not path.exists():
        raise ParameterError(f"stem: no saved figure {path}")
    return Image(filename=str(path))
