"""The computations behind notebook ``06-exact-stability-charts``: the paper's bounds in the
plane of an exact stability chart, the gap between bound and exact boundary, the runs of
unstable-root counts along a line of a chart, and a directed weighted network to chart.

=============================  ==========================================================
:func:`chart_bounds`           Proposition 1's ``tau_p^*`` (and, for one pinned node at
                               ``tau_r = 0``, ``tau_p^M`` of Proposition single_pin_thm1)
                               as curves in a chart's window, for
                               :func:`pinsym.plotting.stability_chart`
:func:`bound_gaps`,            the exact first crossing in ``tau_p`` along ``c`` against
:class:`BoundGaps`             ``tau_p^*`` and ``tau_p^M``: the ratios exact / bound
:func:`switches`,              the runs of equal root counts along a vertical line of a
:func:`regained`               :class:`pinsym.StabilityChart`; those of them where stability
                               is regained (a run of count 0 after a non-zero one: a
                               stability switch)
:func:`directed_network`       a seeded, weighted, strongly connected digraph with its
                               strongest broadcasters pinned
=============================  ==========================================================

Proposition 1 of [1]_ says that the network is stable *for every* ``tau_r >= 0`` when
``tau_p < tau_p^*(c)``; ``tau_p^*`` does not depend on ``tau_r``.  In a chart of the plane
``(c, tau_p)`` it is a curve; in ``(tau_r, tau_p)`` a horizontal line at ``tau_p^*(c)``; in
``(c, tau_r)`` a vertical line at the ``c`` where ``tau_p^*(c)`` falls to the network's
``tau_p`` (left of it, where ``tau_p^*`` is larger, every ``tau_r`` is stable): each is the edge
of the region the proposition guarantees, which the exact stable region must contain.

Examples
--------
One pinned node alone, ``y' = -c y(t - tau_p)``: ``tau_p^* = tau_p^M = pi / (2 c)``, which is
also the exact first crossing, so both ratios are 1:

>>> import numpy as np
>>> from pinsym import PinnedNetwork
>>> gaps = bound_gaps(PinnedNetwork([[0.0]], pinned=[0], c=1.0), [1.0, 2.0])
>>> np.round(gaps.ratio_star, 9).tolist(), np.round(gaps.ratio_M, 9).tolist()
([1.0, 1.0], [1.0, 1.0])

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from .. import _validate as _v
from .._repr import short_repr
from ..boundaries import stability_boundary
from ..charts import PLANE_PARAMETERS, StabilityChart, _window
from ..criteria import single_pin_delay_curve, tau_p_star
from ..errors import AssumptionError, ParameterError
from ..model import PinnedNetwork

if TYPE_CHECKING:
    from collections.abc import Sequence
    from concurrent.futures import Executor

__all__ = ["LABEL_STAR", "LABEL_M", "chart_bounds", "BoundGaps", "bound_gaps", "switches", "regained",
           "directed_network"]

#: Legend label of Proposition 1's ``tau_p^*`` in :func:`chart_bounds`.
LABEL_STAR = r"$\tau_p^*$ (Prop. 1)"
#: Legend label of Proposition single_pin_thm1's ``tau_p^M`` (derived weights) in :func:`chart_bounds`.
LABEL_M = r"$\tau_p^M$ (Prop. single_pin_thm1)"


# ====================================================================================== bounds
def chart_bounds(net: PinnedNetwork, x: Sequence = ("c", 0.1, 10.0), y: Sequence = ("tau_p", 0.0, 5.0), *,
                 points: int = 25, xscale: str = "linear",
                 single_pin: bool | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The paper's delay bounds as curves in the window of a stability chart.

    Parameters
    ----------
    net : PinnedNetwork
        At least one pinned node, hypothesis (H); its values of the parameters that are not
        axes are the chart's fixed values.
    x, y : (str, float, float)
        The chart's window, ``(parameter, lo, hi)`` each, as given to
        :func:`pinsym.stability_chart` (``chart.x``, ``chart.y``): the planes ``(c, tau_p)``,
        ``(tau_r, tau_p)`` and ``(c, tau_r)``, in either order of the axes.
    points : int
        Values of ``c`` at which the curves of the plane ``(c, tau_p)`` are evaluated (and,
        in ``(c, tau_r)``, the grid on which the crossing ``tau_p^*(c) = tau_p`` is
        bracketed), at least 2.
    xscale : {"linear", "log"}
        Spacing of those values of ``c`` (``"log"``: denser at small ``c``, where
        ``tau_p^*`` bends most).
    single_pin : bool, optional
        Also give ``tau_p^M`` of Proposition single_pin_thm1 (derived weights).  ``None``
        (default): when it applies -- the plane ``(c, tau_p)``, one pinned node,
        ``tau_r = 0`` and the proposition's hypotheses; ``True``: required (an error if it
        does not apply); ``False``: never.

    Returns
    -------
    dict
        Label (:data:`LABEL_STAR`, :data:`LABEL_M`) -> ``(xs, ys)`` float arrays in the
        window's own axes, ready for ``pinsym.plotting.stability_chart(chart, bounds)``:

        * ``(c, tau_p)``: ``tau_p^*(c)`` (and ``tau_p^M(c)``) at ``points`` values of ``c``;
        * ``(tau_r, tau_p)``: the horizontal line ``tau_p = tau_p^*(net.c)`` across the window
          (Proposition 1 holds for every ``tau_r``);
        * ``(c, tau_r)``: the vertical line at the first ``c`` of the window where ``tau_p^*(c)``
          falls to ``net.tau_p`` (Brent's method between the grid values that bracket it;
          left of it every ``tau_r`` is stable by Proposition 1); no entry if
          ``tau_p^*(c) - net.tau_p`` keeps one sign on the grid (the whole window is
          guaranteed, or none of it).

    Raises
    ------
    ParameterError
        For a bad window (not one of the three planes, ``lo >= hi``, ``c`` lo not ``> 0``),
        ``points``, ``xscale`` or ``single_pin``, or ``net`` not a PinnedNetwork.
    AssumptionError
        If no node is pinned or (H) fails (Proposition 1), or ``single_pin=True`` where
        ``tau_p^M`` does not apply (the message names the hypothesis).

    See Also
    --------
    bound_gaps : the ratios exact / bound along ``c``.
    pinsym.tau_p_star, pinsym.single_pin_delay_curve : the bounds themselves.

    Examples
    --------
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=2.0, tau_p=0.5)      # tau_p^* = pi / (2 c)
    >>> b = chart_bounds(net, ("c", 1.0, 4.0), ("tau_p", 0.0, 2.0), points=4)
    >>> sorted(b) == sorted([LABEL_STAR, LABEL_M]), np.round(b[LABEL_STAR][1] * b[LABEL_STAR][0], 12).tolist()
    (True, [1.570796326795, 1.570796326795, 1.570796326795, 1.570796326795])
    >>> xs, ys = chart_bounds(net, ("c", 1.0, 4.0), ("tau_r", 0.0, 2.0))[LABEL_STAR]
    >>> np.round(xs, 10).tolist(), ys.tolist()                          # c tau_p = pi / 2 at c = pi
    ([3.1415926536, 3.1415926536], [0.0, 2.0])
    """
    xw, yw = _window("x", x), _window("y", y)
    plane = {xw[0], yw[0]}
    if xw[0] == yw[0] or plane not in ({"c", "tau_p"}, {"tau_r", "tau_p"}, {"c", "tau_r"}):
        raise ParameterError(f"x, y: expected the planes (c, tau_p), (tau_r, tau_p) or (c, tau_r), got "
                             f"({xw[0]!r}, {yw[0]!r})")
    points = _v.integer("points", points, minimum=2)
    xscale = _v.choice("xscale", xscale, ("linear", "log"))
    if single_pin is not None and not isinstance(single_pin, (bool, np.bool_)):
        raise ParameterError(f"single_pin: expected True, False or None, got {single_pin!r}")
    _check_net(net)
    swap = xw[0] == "tau_p" or (xw[0] == "tau_r" and yw[0] == "c")   # internal order: (c | tau_r, delay)
    a, b = (yw, xw) if swap else (xw, yw)
    out = {}
    if plane == {"c", "tau_p"}:
        cs = _grid(a, points, xscale)
        out[LABEL_STAR] = (cs, np.array([_star(net.replace(c=float(c))) for c in cs]))
        m = _single_pin_curve(net, cs, single_pin)
        if m is not None:
            out[LABEL_M] = (cs, m)
    else:
        if single_pin:
            raise AssumptionError(f"single_pin: tau_p^M of Proposition single_pin_thm1 is a curve in the plane "
                                  f"(c, tau_p) at tau_r = 0, not in ({xw[0]}, {yw[0]})")
        if plane == {"tau_r", "tau_p"}:
            t = _star(net)
            out[LABEL_STAR] = (np.array([a[1], a[2]]), np.array([t, t]))
        else:
            c0 = _first_star_crossing(net, _grid(a, points, xscale))
            if c0 is not None:
                out[LABEL_STAR] = (np.array([c0, c0]), np.array([b[1], b[2]]))
    if swap:
        out = {k: (v[1], v[0]) for k, v in out.items()}
    return out


def _first_star_crossing(net, cs):
    """The first ``c`` of the grid ``cs`` (ascending) where ``tau_p^*(c)`` falls to ``net.tau_p``,
    refined by Brent's method; ``None`` if ``tau_p^*(c) - net.tau_p`` keeps one sign on the grid."""
    import scipy.optimize as so

    tp = float(net.tau_p)

    def f(c):
        return _star(net.replace(c=float(c))) - tp

    vals = np.array([f(c) for c in cs])
    if vals[0] <= 0 or vals[-1] > 0:
        return None
    i = int(np.flatnonzero(vals <= 0)[0])           # vals[i - 1] > 0 >= vals[i]
    return float(cs[i]) if vals[i] == 0 else float(so.brentq(f, cs[i - 1], cs[i], xtol=1e-10, rtol=1e-10))


def _single_pin_curve(net, cs, single_pin):
    """``tau_p^M`` at ``cs`` (derived weights) when it applies, else ``None`` (``single_pin=None``)."""
    if single_pin is False:
        return None
    why = None
    if net.m != 1:
        why = f"Proposition single_pin_thm1 needs exactly one pinned node, got {net.m}"
    elif net.tau_r != 0:
        why = f"Proposition single_pin_thm1 needs tau_r = 0, got tau_r = {net.tau_r!r}"
    else:
        try:
            return np.asarray(single_pin_delay_curve(net, cs).tau_p, dtype=float)
        except AssumptionError as exc:
            if single_pin:
                raise
            why = str(exc)
    if single_pin:
        raise AssumptionError(f"single_pin: {why}")
    return None


# ====================================================================================== gaps
@dataclass(frozen=True, repr=False)
class BoundGaps:
    """Result of :func:`bound_gaps`: the exact first crossing in ``tau_p`` against the bounds, along ``c``.

    Attributes
    ----------
    c : ndarray
        The pinning strengths, as given (from a chart: the centres of its grid columns).
    exact, omega : ndarray
        The exact delay margin ``tau_p`` (:func:`pinsym.stability_boundary`, every point
        checked by certified root counts on both sides, or read off a chart: ``source``) and
        its crossing frequency (``nan`` from a chart); ``inf`` where no root reached the axis
        up to the march's upper delay (or the chart's top), ``0`` where the network is
        unstable at ``tau_p = 0`` (``nan`` from a chart: see ``status``).
    status : tuple of str
        Each point's :attr:`pinsym.DelayMargin.status`; read off a chart: ``"crossing"``,
        ``"stable in window"`` (no crossing below the window's top: ``exact = inf``, the
        margin is above it) or ``"below the grid"`` (the lowest cell is already unstable:
        ``exact = nan``).
    tau_p_star, ratio_star : ndarray
        Proposition 1's bound and ``exact / tau_p_star`` (``>= 1`` wherever the proposition
        holds).
    tau_p_M, ratio_M : ndarray or None
        Proposition single_pin_thm1's ``tau_p^M`` (derived weights) and ``exact / tau_p_M``,
        for one pinned node at ``tau_r = 0``; ``None`` where it does not apply.
    pinned : tuple of int
    tau_r : float
    source : str
        ``"boundary"`` (:func:`pinsym.stability_boundary`, Newton on the crossing, each point
        certified) or ``"chart"`` (read off a chart's crossing curves, about ``1e-3``).
    """

    c: np.ndarray
    exact: np.ndarray
    omega: np.ndarray
    status: tuple
    tau_p_star: np.ndarray
    ratio_star: np.ndarray
    tau_p_M: np.ndarray | None
    ratio_M: np.ndarray | None
    pinned: tuple
    tau_r: float
    source: str = "boundary"

    __repr__ = short_repr

    def plot(self, ax=None, label="", color=None):
        """Draw the ratios exact / bound against ``c`` (log axes) with the line ratio = 1; returns ``ax``.

        ``label`` prefixes the legend entries (e.g. the network's name); ``color`` is that of
        both curves (default: the bound's colour of :data:`pinsym.plotting.BOUND_STYLES`).
        Points where the ratio is ``0`` or ``inf`` (no crossing found) are left out.
        """
        import matplotlib.pyplot as plt

        from ..plotting import BOUND_STYLES

        ax = plt.gca() if ax is None else ax
        ax.axhline(1.0, color="0.5", lw=0.8)
        curves = [(self.ratio_star, "o-", BOUND_STYLES[0]["color"], r"exact / $\tau_p^*$ (Prop. 1)")]
        if self.ratio_M is not None:
            curves.append((self.ratio_M, "s--", BOUND_STYLES[1]["color"],
                           r"exact / $\tau_p^M$ (Prop. single_pin_thm1)"))
        for ratio, fmt, colour, text in curves:
            ok = np.isfinite(ratio) & (ratio > 0)
            ax.plot(self.c[ok], ratio[ok], fmt, ms=4, mfc="none", color=color or colour, label=f"{label}{text}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("pinning strength $c$")
        ax.set_ylabel("exact margin / bound")
        return ax


def bound_gaps(net: PinnedNetwork, cs: Sequence[float], *, chart: StabilityChart | None = None,
               single_pin: bool | None = None, executor: Executor | str | None = None) -> BoundGaps:
    """How far the paper's bounds are from the exact boundary: exact first crossing / bound along ``c``.

    Parameters
    ----------
    net : PinnedNetwork
        At least one pinned node, hypothesis (H); ``net.c`` and ``net.tau_p`` are not used.
    cs : sequence of float
        Pinning strengths, each ``> 0``, in any order.
    chart : StabilityChart, optional
        A chart of ``net`` in the plane ``(c, tau_p)`` (``c`` the abscissa, ``tau_p`` from 0
        up): read the exact first crossing off its crossing curves instead (:func:`switches`:
        the top of the first run along the line, if its count is 0), at the chart's grid
        column nearest each value of ``cs`` (``c`` is then those columns' centres, repeats
        removed) -- accurate to the curves' interpolation, about ``1e-3`` relative, and nearly
        free, where :func:`pinsym.stability_boundary` costs certified root counts at every
        point.
    single_pin : bool, optional
        Also compare with ``tau_p^M`` of Proposition single_pin_thm1, as in
        :func:`chart_bounds` (``None``: when it applies).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        For the certified checks of :func:`pinsym.stability_boundary`; the result does not
        depend on it.

    Returns
    -------
    BoundGaps

    Raises
    ------
    ParameterError
        If ``cs`` is not a non-empty 1-D sequence of finite numbers ``> 0`` (inside the
        chart's window, with ``chart``), or ``chart`` is not a chart of the plane
        ``(c, tau_p)`` starting at ``tau_p = 0``.
    AssumptionError
        If no node is pinned or (H) fails, or ``single_pin=True`` where ``tau_p^M`` does not
        apply.
    ConvergenceError
        As in :func:`pinsym.stability_boundary`.

    See Also
    --------
    chart_bounds : the same bounds as curves over a chart.
    pinsym.stability_boundary : the exact boundary.

    Notes
    -----
    The exact margin is continued from the largest ``c`` (``start="high"``: there it is
    smallest, so the first march is cheapest).  For one pinned node of an undirected graph at
    ``tau_r = 0`` the derived ``tau_p^M`` *is* the first crossing (eq. (eqnx2) has one root),
    so ``ratio_M`` is 1 to the boundary's Newton tolerance.
    """
    if single_pin is not None and not isinstance(single_pin, (bool, np.bool_)):
        raise ParameterError(f"single_pin: expected True, False or None, got {single_pin!r}")
    _check_net(net)
    try:
        c = np.array(cs, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"cs: expected a 1-D sequence of numbers > 0, got {cs!r}") from None
    if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)) or not np.all(c > 0):
        raise ParameterError(f"cs: expected a non-empty 1-D sequence of finite numbers > 0, got {cs!r}")
    if chart is None:
        boundary = stability_boundary(lambda v: net.replace(c=float(v)), c, start="high", executor=executor)
        exact = np.asarray(boundary.values, dtype=float)
        omega = np.asarray(boundary.omegas, dtype=float)
        status = tuple(p.status for p in boundary.points)
        source = "boundary"
    else:
        c, exact, status = _chart_margins(chart, c)
        omega = np.full(c.size, np.nan)
        source = "chart"
    star = np.array([_star(net.replace(c=float(v))) for v in c])
    M = _single_pin_curve(net, c, single_pin)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio_M = None if M is None else exact / M
        ratio_star = exact / star
    return BoundGaps(c=c, exact=exact, omega=omega, status=status, tau_p_star=star, ratio_star=ratio_star,
                     tau_p_M=M, ratio_M=ratio_M, pinned=tuple(int(i) for i in net.pinned), tau_r=float(net.tau_r),
                     source=source)


def _chart_margins(chart, cs):
    """``(c, first crossing, status)`` at the grid columns of a ``(c, tau_p)`` chart nearest ``cs``."""
    if not isinstance(chart, StabilityChart):
        raise ParameterError(f"chart: expected a StabilityChart (pinsym.stability_chart), got {type(chart).__name__}")
    if chart.x[0] != "c" or chart.y[0] != "tau_p":
        raise ParameterError(f"chart: expected a chart of the plane (c, tau_p), got ({chart.x[0]!r}, {chart.y[0]!r})")
    if chart.y[1] != 0:
        raise ParameterError(f"chart: its window must start at tau_p = 0 for the first crossing to be read off it, "
                             f"got tau_p from {chart.y[1]!r}")
    _, lo, hi = chart.x
    if np.any(cs < lo) or np.any(cs > hi):
        raise ParameterError(f"cs: expected values inside the chart's window [{lo!r}, {hi!r}], got {cs.tolist()}")
    xs = np.asarray(chart.xs, dtype=float)
    cols = list(dict.fromkeys(int(np.argmin(np.abs(xs - v))) for v in cs))
    exact, status = [], []
    for j in cols:
        runs = switches(chart, float(xs[j]))
        if runs[0][2] != 0:             # a crossing below the lowest cell centre: not resolved
            exact.append(math.nan)
            status.append("below the grid")
        elif len(runs) == 1:
            exact.append(math.inf)
            status.append("stable in window")
        else:
            exact.append(runs[0][1])
            status.append("crossing")
    return xs[cols].copy(), np.array(exact, dtype=float), tuple(status)


# ====================================================================================== switches
def switches(chart: StabilityChart, x: float) -> tuple[tuple[float, float, int], ...]:
    """The runs of equal unstable-root counts along the vertical line of a chart at ``x``.

    Parameters
    ----------
    chart : StabilityChart
        A result of :func:`pinsym.stability_chart`.
    x : float
        An abscissa of the chart's window.  The line is the grid column whose centre is
        nearest ``x``, at ``chart.xs[j]`` (the lower one of two equally near).

    Returns
    -------
    tuple of (float, float, int)
        ``(y_lo, y_hi, count)`` from the bottom of the window to its top: the column's cells
        grouped into runs of one count (the chart's region counts, certified where
        ``chart.confirmed`` says so).  The first run starts at the window's lower edge, the
        last ends at its upper one; between two runs the end is where a crossing curve of
        the chart meets the line between the two cells (linear interpolation along the
        curve's points, which lie within ``step`` of the window apart: about ``1e-3``
        relative) -- the lowest one if several do (the run below ends exactly there; a
        sliver thinner than a cell between them goes to the run above) -- or the cells'
        common edge if none does.  A *stability switch* is a run of count 0 after one with
        a non-zero count (:func:`regained`).

    Raises
    ------
    ParameterError
        If ``chart`` is not a :class:`pinsym.StabilityChart` or ``x`` is not a number inside
        its window.

    Examples
    --------
    One pinned node alone: the roots cross at ``c tau_p = pi/2 + 2 pi k``, always to the right:

    >>> from pinsym import PinnedNetwork, stability_chart
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0)
    >>> ch = stability_chart(net, x=("c", 0.5, 1.5), y=("tau_p", 0.0, 9.0), resolution=(5, 90))
    >>> float(ch.xs[2]), [(round(lo, 3), round(hi, 3), k) for lo, hi, k in switches(ch, 1.0)]
    (1.0, [(0.0, 1.571, 0), (1.571, 7.854, 2), (7.854, 9.0, 4)])
    """
    if not isinstance(chart, StabilityChart):
        raise ParameterError(f"chart: expected a StabilityChart (pinsym.stability_chart), got "
                             f"{type(chart).__name__}")
    (_, x0, x1), (_, y0, y1) = chart.x, chart.y
    x = _v.real("x", x)
    if not x0 <= x <= x1:
        raise ParameterError(f"x: expected a value in the chart's window [{x0!r}, {x1!r}], got {x!r}")
    xs, ys = np.asarray(chart.xs, float), np.asarray(chart.ys, float)
    j = int(np.argmin(np.abs(xs - x)))
    col = np.asarray(chart.counts, dtype=int)[np.asarray(chart.region)[:, j]]
    hits = _line_hits(chart.curves, xs[j])
    changes = np.flatnonzero(col[1:] != col[:-1])
    ends = []
    for i in changes:
        inside = [h for h in hits if ys[i] < h <= ys[i + 1]]      # sorted
        ends.append(inside[0] if inside else 0.5 * (ys[i] + ys[i + 1]))
    los = [float(y0)] + [float(e) for e in ends]
    his = [float(e) for e in ends] + [float(y1)]
    counts = [int(col[0])] + [int(col[i + 1]) for i in changes]
    return tuple(zip(los, his, counts))


def _line_hits(curves, xv):
    """The ordinates at which the crossing curves' polylines meet the vertical line ``x = xv``."""
    out = []
    for b in (curves or ()):
        bx, by = np.asarray(b.x, float), np.asarray(b.y, float)
        for s in range(bx.size - 1):
            a0, a1 = bx[s], bx[s + 1]
            if a0 == a1:
                continue
            if min(a0, a1) < xv <= max(a0, a1):
                f = (xv - a0) / (a1 - a0)
                out.append(float(by[s] + f * (by[s + 1] - by[s])))
    return sorted(out)


def regained(runs: Sequence[tuple[float, float, int]]) -> tuple[tuple[float, float, int], ...]:
    """The runs of :func:`switches` where stability is regained: count 0 after a non-zero count.

    Parameters
    ----------
    runs : sequence of (float, float, int)
        ``(lo, hi, count)`` in order along a line, as :func:`switches` gives them.

    Returns
    -------
    tuple of (float, float, int)
        The runs of count 0 that follow some run with a positive count (stability switches
        back to stable); empty if stability, once lost, is never regained on the line.

    Raises
    ------
    ParameterError
        If a run is not ``(lo, hi, count)`` with ``lo <= hi`` and an integer ``count >= 0``.

    Examples
    --------
    >>> regained([(0.0, 1.0, 0), (1.0, 1.5, 2), (1.5, 2.0, 0), (2.0, 3.0, 2)])
    ((1.5, 2.0, 0),)
    >>> regained([(0.0, 1.0, 0), (1.0, 3.0, 2)])
    ()
    """
    checked = []
    for r in runs:
        try:
            lo, hi, k = r
        except (TypeError, ValueError):
            raise ParameterError(f"runs: expected (lo, hi, count) triples, got {r!r}") from None
        lo, hi = _v.real("runs lo", lo), _v.real("runs hi", hi)
        k = _v.integer("runs count", k, minimum=0)
        if hi < lo:
            raise ParameterError(f"runs: expected lo <= hi, got {r!r}")
        checked.append((lo, hi, k))
    return tuple(r for i, r in enumerate(checked) if r[2] == 0 and any(q[2] > 0 for q in checked[:i]))


# ====================================================================================== network
def directed_network(n: int = 20, chords: int = 20, pins: int = 3, seed: int = 0, *, c: float = 3.6,
                     tau_r: float = 0.5, tau_p: float = 0.5) -> PinnedNetwork:
    """A small directed weighted network: a ring with random chords, its strongest broadcasters pinned.

    Parameters
    ----------
    n : int
        Number of nodes, at least 3.
    chords : int
        Links added to the ring, each ``u -> v`` (``v`` receives from ``u``) with ``u != v``
        drawn uniformly among the pairs not yet linked; at most ``n (n - 2)``.
    pins : int
        Number of pinned nodes, ``1 .. n``: those of largest weighted out-degree (ties to the
        smaller index).
    seed : int
        Seed of :func:`numpy.random.default_rng`, which draws the chords and then the weights.
    c, tau_r, tau_p : float
        Pinning strength and delays (defaults: a point of the chart's planes where roots
        cross the axis in all three, see notebook ``06-exact-stability-charts``).

    Returns
    -------
    PinnedNetwork
        Nodes ``0 .. n - 1``.  The ring ``0 -> 1 -> ... -> n - 1 -> 0`` makes the graph
        strongly connected: its one source component is the whole graph, which holds the
        pinned nodes, so hypothesis (H) holds.  Every link has a weight uniform in
        ``[0.5, 2]``; in-degrees differ, so ``L`` is not symmetric and in general has complex
        eigenvalues.

    Raises
    ------
    ParameterError
        For ``n``, ``chords``, ``pins`` or ``seed`` out of range, or invalid ``c``, ``tau_r``,
        ``tau_p``.

    Examples
    --------
    >>> net = directed_network()
    >>> net.n, net.pinned, net.satisfies_H(), bool((net.L != net.L.T).any())
    (20, (1, 9, 12), True, True)
    """
    n = _v.integer("n", n, minimum=3)
    chords = _v.integer("chords", chords, minimum=0)
    if chords > n * (n - 2):
        raise ParameterError(f"chords: expected at most n (n - 2) = {n * (n - 2)} links besides the ring, got {chords}")
    pins = _v.integer("pins", pins, minimum=1)
    if pins > n:
        raise ParameterError(f"pins: expected at most n = {n} pinned nodes, got {pins}")
    seed = _v.integer("seed", seed, minimum=0)
    rng = np.random.default_rng(seed)
    G = nx.DiGraph()
    G.add_nodes_from(range(n))
    G.add_edges_from((i, (i + 1) % n) for i in range(n))
    left = chords
    while left:
        u, v = (int(q) for q in rng.integers(0, n, size=2))
        if u != v and not G.has_edge(u, v):
            G.add_edge(u, v)
            left -= 1
    for u, v in sorted(G.edges()):
        G[u][v]["weight"] = float(rng.uniform(0.5, 2.0))
    strength = np.array([G.out_degree(i, weight="weight") for i in range(n)])
    pinned = sorted(int(i) for i in np.argsort(-strength, kind="stable")[:pins])
    net = PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p, nodelist=range(n))
    net.check_H()
    return net


# ====================================================================================== helpers
def _star(net):
    """Proposition 1's ``tau_p^*`` as a float, from 15-digit arithmetic (a quarter of the time of
    the default 30 digits, and far more than a chart or a ratio needs)."""
    return float(tau_p_star(net, dps=15))


def _grid(w, points, scale):
    _, lo, hi = w
    return np.geomspace(lo, hi, points) if scale == "log" else np.linspace(lo, hi, points)


def _check_net(net):
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    if net.m == 0:
        raise AssumptionError("Proposition 1 needs at least one pinned node; got pinned = ()")
    if not net.satisfies_H():
        raise AssumptionError("Proposition 1 needs hypothesis (H): the source components "
                              f"{net.unpinned_source_components(labels=net.has_labels)} have no pinned node")
