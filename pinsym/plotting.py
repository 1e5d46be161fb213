"""One matplotlib style for every figure, a byte-stable ``savefig``, and the figure shown inline.

A notebook draws its figure and shows it with ``show(fig)`` (the very PNG :func:`save` would
write); only its final check cell, once every check has passed, saves it with
``save(fig, stem, directory=pinsym.reproduce.output_dir(stem, params))``, which writes
``<directory>/<stem>.pdf`` and ``<directory>/<stem>.png`` with fixed metadata (no dates, no
software versions), so that regenerating a figure on a clean checkout leaves ``git status``
clean.  The directory is the repository's ``figures/`` only for a canonical notebook run from
the repository with its canonical parameters (:func:`pinsym.reproduce.output_dir` decides);
``save`` without a directory never writes there: it writes to ``$PINSYM_FIGURES``, else to
``pinsym-figures/`` in the working directory (:func:`pinsym._env.local_figures`).

=============================  ==============================================================
:func:`use_style`              apply :data:`STYLE` (and :data:`COLORS` name the paper's legend)
:func:`show`                   the PNG that :func:`save` writes, as an image a notebook displays
:func:`save`                   ``<stem>.pdf`` and ``<stem>.png`` with deterministic metadata
:func:`figure_path`            ``figures/<stem>.<suffix>`` (or inside another directory)
:func:`show_saved`             a saved PNG, for a notebook to display what was saved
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
>>> png_bytes(fig) == a
True
"""

from __future__ import annotations

import io
from pathlib import Path

from ._env import FIGURES, local_figures, write_if_changed
from .errors import ParameterError

__all__ = ["FIGURES", "STYLE", "COLORS", "use_style", "save", "show", "png_bytes", "figure_path", "show_saved",
           "stability_chart", "root_plot", "pin_ranking"]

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

#: Metadata of the saved files: no dates, no software versions (byte-stable files).
PDF_METADATA = {"CreationDate": None, "ModDate": None, "Creator": None, "Producer": None}
PNG_METADATA = {"Software": None}


def use_style():
    """Apply :data:`STYLE` to matplotlib's rcParams."""
    import matplotlib as mpl

    mpl.rcParams.update(STYLE)


def figure_path(stem, suffix, directory=None):
    """``figures/<stem>.<suffix>`` (or inside ``directory``)."""
    return Path(directory or FIGURES) / f"{stem}.{suffix}"


def _check_stem(stem):
    if not isinstance(stem, str) or not stem or "/" in stem or "\\" in stem:
        raise ParameterError(f"stem: expected a file stem like '02-single-node-pinning', got {stem!r}")


def png_bytes(fig):
    """The bytes of the PNG that :func:`save` writes for ``fig``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (it may already be closed with ``plt.close``).

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata=PNG_METADATA)
    return buf.getvalue()


def show(fig):
    """``fig`` as an IPython image: the PNG :func:`save` writes, shown without writing a file.

    A notebook shows its figure where it draws it and saves it only after its checks have
    passed (``plt.close(fig)`` first keeps Jupyter's inline backend from showing it twice;
    a closed figure can still be shown and saved).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    IPython.display.Image
    """
    from IPython.display import Image

    return Image(data=png_bytes(fig), format="png")


def save(fig, stem, directory=None):
    """Save ``fig`` as ``<stem>.pdf`` and ``<stem>.png`` with deterministic metadata.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (it may already be closed with ``plt.close``).
    stem : str
        File stem, ``"NN-topic"``.
    directory : path-like, optional
        Where to write; a notebook passes ``pinsym.reproduce.output_dir(stem, params)``,
        which is the repository's ``figures/`` only for a canonical run.  Default:
        ``$PINSYM_FIGURES``, else ``pinsym-figures/`` in the working directory
        (:func:`pinsym._env.local_figures`), never the repository's ``figures/``.

    Returns
    -------
    list of pathlib.Path
        The PDF and PNG paths, in that order.

    Raises
    ------
    ParameterError
        For a stem that is not a plain file stem.
    """
    _check_stem(stem)
    directory = Path(directory) if directory is not None else local_figures()
    directory.mkdir(parents=True, exist_ok=True)
    pdf, png = figure_path(stem, "pdf", directory), figure_path(stem, "png", directory)
    for path, fmt, meta in ((pdf, "pdf", PDF_METADATA), (png, "png", PNG_METADATA)):
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, metadata=meta)
        write_if_changed(path, buf.getvalue())     # the same bytes: the file is not touched
    return [pdf, png]


def show_saved(stem, directory=None):
    """The saved ``<stem>.png`` (in ``directory``, default ``figures/``) as an IPython image."""
    from IPython.display import Image

    path = figure_path(stem, "png", directory)
    if not path.exists():
        raise ParameterError(f"stem: no saved figure {path}")
    return Image(filename=str(path))


# =============================================================================== plotters
# Plotters take results duck-typed (no engine module is imported here): a boundary is anything
# with ``x`` (or ``cs``), ``values`` and ``parameter``; a root anything with ``value`` (and
# ``multiplicity``) or a complex number.  Like matplotlib, numpy is imported where it is used,
# so that this module's imports stay those of ``save``.
__all__ += ["stability_chart", "root_plot"]

#: Axis labels of the delays.
DELAY_LABELS = {"tau_p": r"pinning delay $\tau_p$", "tau_r": r"transmission delay $\tau_r$"}
#: Styles of the bound curves of :func:`stability_chart`, in turn.
BOUND_STYLES = ({"ls": "--", "color": COLORS["estimate"], "lw": 1.5},
                {"ls": ":", "color": COLORS["bound"], "lw": 1.8},
                {"ls": "-.", "color": COLORS["limit"], "lw": 1.5},
                {"ls": (0, (5, 1, 1, 1)), "color": COLORS["simulation"], "lw": 1.5})


def stability_chart(boundary, bounds=None, ax=None, *, ylim=None, xscale="log", yscale="log",
                    xlabel="pinning strength $c$", ylabel=None, boundary_label=None,
                    region_labels=("stable (exact)", "unstable (exact)"), boundary_kw=None,
                    legend=True):
    """Draw the stable and unstable regions of a stability boundary or of an exact stability
    chart, with the boundary or crossing curves, and bounds.

    Parameters
    ----------
    boundary : StabilityBoundary or StabilityChart
        A :class:`pinsym.boundaries.StabilityBoundary` (or anything with ``x`` (or ``cs``),
        ``values`` (the margins ``tau*(x)``) and ``parameter``; in any order of ``x``, drawn
        sorted; ``values`` of ``inf`` (stable up to the largest delay examined) and ``0``
        (unstable at zero delay) are drawn as the edges of the plot).  Or a
        :class:`pinsym.charts.StabilityChart`: every region shaded and labelled by its number
        of roots in the right half-plane (certified counts in bold), the crossing curves in
        black with ticks on the side where roots enter the right half-plane, and the decay
        rate's contours if the chart has them; ``ylim``, ``xlabel``, ``ylabel``,
        ``boundary_label``, ``region_labels`` and ``boundary_kw`` do not apply, and the scales
        default to linear.
    bounds : dict, optional
        ``label -> (x, y)`` or ``label -> (x, y, style)`` curves drawn over the regions, e.g.
        Proposition 1's ``tau_p*`` or Proposition single_pin_thm1's ``tau_p^M``; ``style``
        (a dict of ``Axes.plot`` keywords) defaults to :data:`BOUND_STYLES` in turn.
    ax : matplotlib.axes.Axes, optional
        Default: a new figure's axes.
    ylim : (float, float), optional
        Default ``(0.5 min tau*, 2 max tau*)`` over the finite, positive margins.
    xscale, yscale : str
        Axis scales (default ``"log"``).
    xlabel, ylabel : str, optional
        ``ylabel`` defaults to the delay's name (:data:`DELAY_LABELS`).
    boundary_label : str, optional
        Default ``"exact boundary $\\tau_p^*(c)$ (engine)"`` (``tau_r`` likewise).
    region_labels : (str, str)
        Legend labels of the stable region (below the boundary: every delay below the margin
        is stable) and the unstable one (above it; stability may return at larger delays,
        which a margin does not show).
    boundary_kw : dict, optional
        ``Axes.plot`` keywords of the boundary (default black circles, ``ms=3.5``).
    legend : bool
        Draw a legend.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> x = np.geomspace(0.5, 8, 9)
    >>> b = SimpleNamespace(x=x, values=np.pi / (2 * x), parameter="tau_p")
    >>> ax = stability_chart(b, {r"$\\tau_p^*$": (x, 0.8 / x)})
    >>> len(ax.collections), [t.get_text() for t in ax.get_legend().get_texts()][:2]
    (2, ['stable (exact)', 'unstable (exact)'])
    """
    import matplotlib.pyplot as plt
    import numpy as np

    if hasattr(boundary, "region") and hasattr(boundary, "counts"):
        return _chart(boundary, bounds, ax, xscale=xscale if xscale != "log" else None,
                      yscale=yscale if yscale != "log" else None, legend=legend)
    x, tau, parameter = _boundary_arrays(boundary)
    if ax is None:
        _, ax = plt.subplots()
    finite = np.isfinite(tau) & (tau > 0)
    if ylim is None:
        ylim = (0.5 * tau[finite].min(), 2.0 * tau[finite].max()) if finite.any() else (0.1, 10.0)
    lo, hi = ylim
    edge = np.clip(np.where(np.isnan(tau), lo, tau), lo, hi)
    ax.fill_between(x, lo, edge, color=COLORS["stable"], lw=0, label=region_labels[0])
    ax.fill_between(x, edge, hi, color=COLORS["unstable"], lw=0, label=region_labels[1])
    name = {"tau_p": r"\tau_p", "tau_r": r"\tau_r"}.get(parameter, r"\tau")
    kw = {"ls": "none", "marker": "o", "color": COLORS["exact"], "ms": 3.5,
          "label": boundary_label or rf"exact boundary ${name}^*(c)$ (engine)"}
    kw.update(boundary_kw or {})
    ax.plot(x[finite], tau[finite], **kw)
    for j, (label, curve) in enumerate((bounds or {}).items()):
        bx, by = np.asarray(curve[0], dtype=float), np.asarray(curve[1], dtype=float)
        style = dict(curve[2]) if len(curve) > 2 else dict(BOUND_STYLES[j % len(BOUND_STYLES)])
        o = np.argsort(bx, kind="stable")
        ax.plot(bx[o], by[o], label=label, **style)
    ax.set_xscale(xscale)
    ax.set_yscale(yscale)
    ax.set_xlim(x.min(), x.max())
    ax.set_ylim(lo, hi)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel or DELAY_LABELS.get(parameter, parameter))
    if legend:
        ax.legend()
    return ax


#: Axis labels of the chart parameters.
PARAMETER_LABELS = {"c": "pinning strength $c$", "tau_r": r"transmission delay $\tau_r$",
                    "tau_p": r"pinning delay $\tau_p$"}


def _chart(chart, bounds, ax, *, xscale=None, yscale=None, legend=True, ticks=4):
    """The drawing of :func:`stability_chart` for a :class:`pinsym.charts.StabilityChart`."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import BoundaryNorm, ListedColormap

    if ax is None:
        _, ax = plt.subplots()
    (xn, x0, x1), (yn, y0, y1) = chart.x, chart.y
    xs, ys = np.asarray(chart.xs, float), np.asarray(chart.ys, float)
    counts = np.asarray(chart.counts, dtype=int)
    grid = counts[np.asarray(chart.region)]
    levels = np.unique(counts)
    shades = ["#ffffff"] + [plt.get_cmap("Reds")(0.15 + 0.6 * i / max(1, levels.size - 1))
                            for i in range(levels.size)]
    cmap = ListedColormap([COLORS["stable"] if lv == 0 else shades[i + 1] for i, lv in enumerate(levels)])
    bounds_c = np.concatenate([levels - 0.5, [levels[-1] + 0.5]])
    edges_x = _cell_edges(xs, x0, x1)
    edges_y = _cell_edges(ys, y0, y1)
    ax.pcolormesh(edges_x, edges_y, grid, cmap=cmap, norm=BoundaryNorm(bounds_c, cmap.N),
                  shading="flat", rasterized=True, zorder=0)
    sizes = np.bincount(np.asarray(chart.region).ravel(), minlength=counts.size)
    big = sizes >= max(1, 0.004 * grid.size)
    confirmed = tuple(getattr(chart, "confirmed", ())) or (True,) * counts.size
    for r, (px, py) in enumerate(chart.points):
        if big[r]:
            ax.text(px, py, str(counts[r]), ha="center", va="center", fontsize=8, zorder=4,
                    fontweight="bold" if confirmed[r] else "normal")
    sx, sy = (x1 - x0), (y1 - y0)
    for j, b in enumerate(getattr(chart.curves, "curves", ()) or ()):
        ax.plot(b.x, b.y, color=COLORS["exact"], lw=1.0, zorder=3,
                label="crossing curves (a root on the axis)" if j == 0 else None)
        for k in np.linspace(0, b.x.size - 1, ticks + 2)[1:-1].astype(int):
            gx, gy = b.dx[k] * sx, b.dy[k] * sy          # towards more roots on the right
            nrm = np.hypot(gx, gy)
            if nrm > 0:
                ax.plot([b.x[k], b.x[k] + 0.02 * gx / nrm * sx], [b.y[k], b.y[k] + 0.02 * gy / nrm * sy],
                        color=COLORS["exact"], lw=1.0, zorder=3)
    if getattr(chart, "decay", None) is not None:
        cs = ax.contour(chart.decay_xs, chart.decay_ys, chart.decay, colors="tab:blue",
                        linewidths=0.8, zorder=2)
        ax.clabel(cs, fontsize=7, fmt="%.2g")
    for j, (label, curve) in enumerate((bounds or {}).items()):
        bx, by = np.asarray(curve[0], dtype=float), np.asarray(curve[1], dtype=float)
        style = dict(curve[2]) if len(curve) > 2 else dict(BOUND_STYLES[j % len(BOUND_STYLES)])
        o = np.argsort(bx, kind="stable")
        ax.plot(bx[o], by[o], label=label, zorder=3, **style)
    if xscale:
        ax.set_xscale(xscale)
    if yscale:
        ax.set_yscale(yscale)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel(PARAMETER_LABELS.get(xn, xn))
    ax.set_ylabel(PARAMETER_LABELS.get(yn, yn))
    ax.grid(False)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8)
    return ax


def _cell_edges(centres, lo, hi):
    """The edges of grid cells with the given centres inside ``[lo, hi]``."""
    import numpy as np

    mid = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[lo], mid, [hi]])


def root_plot(roots, ax=None, *, label=None, annotate=True, axis_kw=None, **kw):
    """Draw characteristic roots in the complex plane, with the imaginary axis marked.

    Parameters
    ----------
    roots : iterable
        :class:`pinsym.spectrum.Root` (anything with ``value`` and ``multiplicity``) or
        complex numbers.
    ax : matplotlib.axes.Axes, optional
        Default: a new figure's axes.
    label : str, optional
        Legend label of the roots.
    annotate : bool
        Write the multiplicity next to every root of multiplicity > 1 (``"x2"``).
    axis_kw : dict, optional
        ``Axes.axvline`` keywords of the imaginary axis (default grey, dashed).
    **kw
        ``Axes.scatter`` keywords (default: crosses, black left of the axis and red on or
        right of it; marker area growing with the multiplicity).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from types import SimpleNamespace
    >>> roots = [SimpleNamespace(value=-1 + 2j, multiplicity=2), -0.5, 0.1 - 1j]
    >>> ax = root_plot(roots)
    >>> len(ax.collections[0].get_offsets()), [t.get_text() for t in ax.texts]
    (3, ['x2'])
    """
    import matplotlib.pyplot as plt
    import numpy as np

    z = np.array([complex(getattr(r, "value", r)) for r in roots], dtype=complex)
    mult = np.array([int(getattr(r, "multiplicity", 1)) for r in roots], dtype=int)
    if ax is None:
        _, ax = plt.subplots()
    ax.axvline(0.0, **({"color": "0.4", "ls": "--", "lw": 1.0, "zorder": 1} | (axis_kw or {})))
    style = {"marker": "x", "s": 30.0 * mult, "zorder": 3,
             "c": [COLORS["simulation"] if v.real >= 0 else COLORS["exact"] for v in z]}
    style.update(kw)
    ax.scatter(z.real, z.imag, label=label, **style)
    if annotate:
        for v, m in zip(z, mult):
            if m > 1:
                ax.annotate(f"x{m}", (v.real, v.imag), textcoords="offset points", xytext=(5, 4),
                            fontsize=8)
    ax.set_xlabel(r"$\mathrm{Re}\,\lambda$")
    ax.set_ylabel(r"$\mathrm{Im}\,\lambda$")
    return ax


def pin_ranking(ranking, ax=None, *, against="degree", bounds=True, label_top=3, logy=None, **kw):
    """Each node's exact score as the single pinned node against a heuristic, bounds beside.

    Parameters
    ----------
    ranking : PinRanking
        From :func:`pinsym.rank_pins` (anything with ``score``, ``node``, ``certified``,
        ``objective`` and the heuristic and bound columns).
    ax : matplotlib.axes.Axes, optional
        Default: a new figure's axes.
    against : str
        The heuristic column on the horizontal axis: ``"degree"`` (default),
        ``"eigenvector"``, ``"pagerank"``, ``"psi"`` or ``"small_c"``.
    bounds : bool
        For a delay margin, also draw the paper's bounds of every node (``tau_p_M``: open
        circles, ``tau_p_star``: dots) where they are finite.
    label_top : int
        Write the labels of the best ``label_top`` nodes.
    logy : bool, optional
        Logarithmic score axis (default: when the finite scores span more than a factor 20).
    **kw
        ``Axes.scatter`` keywords of the exact scores.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> r = SimpleNamespace(objective="delay_margin", node=(2, 1, 0), score=np.array([3.0, 2.0, 1.0]),
    ...                     certified=np.array([True, True, False]), degree=np.array([2.0, 1.0, 1.0]),
    ...                     tau_p_M=np.array([3.0, 2.0, 1.0]), tau_p_star=np.array([0.5, 0.6, 0.6]))
    >>> ax = pin_ranking(r)
    >>> [t.get_text() for t in ax.texts], ax.get_xlabel()
    (['2', '1', '0'], 'degree')
    """
    import matplotlib.pyplot as plt
    import numpy as np

    if against not in ("degree", "eigenvector", "pagerank", "psi", "small_c"):
        raise ParameterError(f"against: expected degree, eigenvector, pagerank, psi or small_c, got {against!r}")
    x = np.asarray(getattr(ranking, against), dtype=float)
    y = np.asarray(ranking.score, dtype=float)
    cert = np.asarray(ranking.certified, dtype=bool)
    if ax is None:
        _, ax = plt.subplots()
    margin = ranking.objective == "delay_margin"
    name = "exact delay margin $\\tau_p$" if margin else "decay rate $-\\mathrm{Re}\\,\\lambda_1$"
    style = {"marker": "o", "s": 22, "c": COLORS["exact"], "zorder": 3, "label": name + " (certified)"}
    style.update(kw)
    ok = np.isfinite(y)
    if (ok & cert).any():
        ax.scatter(x[ok & cert], y[ok & cert], **style)
    if (ok & ~cert).any():
        ax.scatter(x[ok & ~cert], y[ok & ~cert], marker="x", s=26, c=COLORS["simulation"], zorder=3,
                   label=name + " (not certified)")
    if margin and bounds:
        for col, mk, lab, face in (("tau_p_M", "o", "$\\tau_p^M$ (Prop. single_pin_thm1)", "none"),
                                   ("tau_p_star", ".", "$\\tau_p^*$ (Prop. 1)", COLORS["bound"])):
            b = np.asarray(getattr(ranking, col, np.full(len(y), np.nan)), dtype=float)
            fin = np.isfinite(b)
            if fin.any():
                ax.scatter(x[fin], b[fin], marker=mk, s=40 if mk == "o" else 30, facecolors=face,
                           edgecolors=COLORS["bound"], zorder=2, label=lab)
    for i in range(min(int(label_top), len(y))):
        if np.isfinite(y[i]):
            ax.annotate(str(ranking.node[i]), (x[i], y[i]), textcoords="offset points", xytext=(4, 4), fontsize=8)
    fin = y[ok & (y > 0)]
    if logy is None:
        logy = fin.size > 0 and fin.max() / fin.min() > 20
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(against.replace("_", " "))
    ax.set_ylabel(name)
    ax.legend(loc="best", fontsize=8)
    return ax


def _boundary_arrays(boundary):
    """``(x, values, parameter)`` of a boundary, sorted by ``x``."""
    import numpy as np

    x = getattr(boundary, "x", None)
    x = boundary.cs if x is None else x
    x = np.asarray(x, dtype=float)
    tau = np.asarray(boundary.values, dtype=float)
    if x.ndim != 1 or x.shape != tau.shape or x.size == 0:
        raise ParameterError(f"boundary: expected 1-D x and values of one length, got shapes "
                             f"{x.shape} and {tau.shape}")
    o = np.argsort(x, kind="stable")
    return x[o], tau[o], str(getattr(boundary, "parameter", "tau_p"))
