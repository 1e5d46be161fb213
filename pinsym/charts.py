"""Exact stability charts in a parameter plane: every crossing curve, and the regions between
them with the number of characteristic roots in the open right half-plane.

=================================  ==========================================================
:func:`crossing_curves`            every curve of the window on which a root is purely
                                   imaginary, ``Delta(j omega; x, y) v = 0``, with the
                                   direction in which the root crosses at each point
:func:`stability_chart`            the regions of the window, each with its number of roots
                                   right of the axis (derived from the crossing directions and
                                   confirmed by a certified root count), optionally the decay
                                   rate on a grid
:class:`CrossingCurve`,            one curve in the window; all of them
:class:`CrossingCurves`
:class:`StabilityChart`            the result of :func:`stability_chart`
:data:`PLANE_PARAMETERS`           the parameters a chart can vary: ``c``, ``tau_r``, ``tau_p``
=================================  ==========================================================

The planes are ``(c, tau_p)``, ``(tau_r, tau_p)`` and ``(c, tau_r)``, in either order of the
axes.  One axis is always a delay ``y``; the characteristic matrix depends on it only through
the phase ``theta = omega y`` of ``e^{-j omega y}``, so a curve is traced once in
``(omega, x, theta)`` and drawn in the window for every branch ``y = (theta + 2 pi k) / omega``
(the later crossings of the same root, with the same null vectors).

Algorithm
---------
1. *Seeds.*  On ``lines`` lines ``x = const`` across the window (its two edges included) a
   frequency sweep finds every frequency at which a root ``j omega`` exists for some delay
   ``y``: with the reduced matrix of :func:`pinsym.margins.crossing_delays` (``G(omega) =
   [M(omega)^{-1}]_PP`` for ``y = tau_p``, ``N(omega)^{-1} A`` for ``y = tau_r``) these are the
   sign changes of ``s |g(omega)| - 1`` over a log-spaced grid of the band
   ``omega^2 <= c^2 + 2 c max L_ii`` where crossings can occur, each refined by Brent's
   method.  For the plane ``(c, tau_p)`` ``G`` does not depend on ``c`` and is computed once.
2. *Continuation.*  From each seed not yet on a traced curve, the curve is followed both ways
   by pseudo-arclength continuation of the two real equations ``w^H Delta(u) v = 0`` in the
   three unknowns ``u = (omega, x, theta)`` (``v``, ``w`` the right and left null vectors,
   updated by one step of inverse iteration per Newton step).  The step is measured in the
   window's own units (a step moves every branch by at most ``step`` of the window's width
   and height), grows after easy corrections and is halved after hard ones or a turn of the
   tangent by more than about 18 degrees or a jump of the null vector (Newton landing on a
   neighbouring curve).  A curve ends where it leaves the window in ``x`` (the end point
   solved exactly on the edge), where it goes out of sight (its frequency so low that every
   branch ``y`` lies above the window; any part that comes back into sight is traced from
   the seed lines it crosses there), or where it closes on itself.
3. *Branches.*  Each branch ``k`` of a traced curve is clipped to the window in ``y`` (the
   points on the edges solved exactly).  At every point the root's derivatives
   ``d lam/dx``, ``d lam/dy`` come from the null vectors,
   ``d lam/dp = -(w^H Delta_p v) / (w^H Delta'(lam) v)``: the root moves into the right
   half-plane where the parameter grows if ``Re d lam/dp > 0``.
4. *Regions* (:func:`stability_chart`).  On a grid of the window, crossing a branch between
   two neighbouring cells changes the number of roots right of the axis by
   ``2 m sign(Re d lam/dp)`` (a conjugate pair of multiplicity ``m``; ``p`` the axis along
   which the cells neighbour).  These jumps give every cell's count relative to one cell;
   they must agree around every cycle of the grid (else :class:`ChartInconsistency`), and
   one count certified by :func:`pinsym.count_roots_right_of` at the most interior cell of
   the largest curve-bounded area fixes them all.  A *region* is a connected set of cells of
   equal count; in every region of at least ``min_cells`` cells the count is certified
   again at its most interior cell, and any disagreement raises
   :class:`ChartInconsistency`: a chart is never returned silently wrong.

What the chart does not see: a closed curve that lies between two seed lines (lower than
their spacing in ``x``), and a region smaller than a grid cell.  Raise ``lines`` and
``resolution`` to see finer detail.

Examples
--------
One pinned node alone, ``y' = -c y(t - tau_p)``: the root ``j c`` crosses at
``c tau_p = pi/2 + 2 pi k``, always to the right:

>>> import numpy as np
>>> from pinsym import PinnedNetwork
>>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0)
>>> cc = crossing_curves(net, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 8.0))
>>> [round(float(np.median(b.x * b.y)) / np.pi, 12) for b in cc.curves]     # c tau_p / pi
[0.5, 2.5, 4.5, 6.5, 8.5]
>>> bool(all((b.dy > 0).all() for b in cc.curves))
True
>>> ch = stability_chart(net, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 1.0), resolution=(40, 40))
>>> ch.counts
(0, 2)

The deprecated names of this module's first release (``delay_margin``, ``stability_boundary``
and their classes, now in :mod:`pinsym.margins` and :mod:`pinsym.boundaries`) still resolve
here, with a :class:`DeprecationWarning`.
"""

from __future__ import annotations

import importlib
import math
import time
import warnings
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp

from . import _validate as _v
from ._crossing import check_net, kit_of
from .boundaries import _spec
from . import _run
from ._delta import LU, CharacteristicMatrix, _times
from ._sweep import _Reduced
from .errors import AssumptionError, ConvergenceError, ParameterError
from .model import PinnedNetwork
from .parallel import progress_map

__all__ = ["PLANE_PARAMETERS", "CrossingCurve", "CrossingCurves", "StabilityChart",
           "ChartInconsistency", "crossing_curves", "stability_chart", "LINES", "N_OMEGA", "STEP",
           "RESOLUTION", "MIN_CELLS", "RETRIES", "DENSE_MAX_N"]

#: The parameters a chart can vary.
PLANE_PARAMETERS = ("c", "tau_r", "tau_p")
_DELAYS = ("tau_r", "tau_p")
#: Default number of seed lines ``x = const`` (the window's two edges included).
LINES = 9
#: Default number of log-spaced frequencies of each seed line's sweep.
N_OMEGA = 800
#: Default largest continuation step, as a fraction of the window's width and height.
STEP = 0.025
#: Networks up to this size are continued with dense LU (LAPACK), larger sparse ones with
#: SuperLU: at n = 100 (the paper's network) a dense factorisation takes about a quarter of
#: a sparse one, whose symbolic set-up dominates at this size.
DENSE_MAX_N = 400
#: Default grid of :func:`stability_chart`, ``(nx, ny)`` cells.
RESOLUTION = (160, 120)
#: Default size (cells) from which a region's count is certified at its interior point.
MIN_CELLS = 8
#: Times :func:`stability_chart` traces the curves again, with twice the seed lines (every
#: old one kept) and twice the sweep's frequencies, when the counts derived from them
#: disagree with the certified ones (a curve missed between two seed lines or two
#: frequencies): 9 lines, then 17, then 33.
RETRIES = 2
#: Smallest step (window fraction) before the continuation gives up.
_MIN_STEP = 1e-9
#: Points of one traced curve before the continuation gives up.
_MAX_POINTS = 200_000
#: Weighted step below which a Newton correction has converged (the error after it is of the
#: order of its square: far below rounding).
_NEWTON_TOL = 1e-8
_NEWTON_MAXIT = 12
#: Backward error above which a traced point is refused.
_MAX_RESIDUAL = 1e-9
#: Smallest ``|v_old^H v_new|`` of the null vectors of two successive points of a curve of
#: simple roots: below it the corrector has jumped to a neighbouring curve (two modes whose
#: curves pass within rounding of the step), and the step is halved.
_SAME_MODE = 0.8
#: Relative tolerance on (omega, theta) for a seed to lie on a traced curve.
_SAME_SEED = 1e-7
_EPS = np.finfo(float).eps


class ChartInconsistency(ConvergenceError):
    """The counts of a chart's regions derived from its crossing curves disagree with the
    certified root counts (a curve was missed or mis-oriented); ``diagnostics`` lists them."""


# ====================================================================================== results
@dataclass(frozen=True)
class CrossingCurve:
    """One curve of the window on which a characteristic root ``j omega`` sits on the axis.

    Attributes
    ----------
    x_name, y_name : str
        The parameters of the axes, as the window was given.
    x, y : ndarray
        The curve's points, in order along it.
    omega : ndarray
        The crossing frequency at each point (``> 0``).
    dx, dy : ndarray
        ``Re d lam / dx`` and ``Re d lam / dy`` of the crossing root at each point: where
        ``dx > 0`` the root moves into the right half-plane as ``x`` grows.
    multiplicity : int
        Number of roots on the axis at once along the curve (``> 1`` for twins: nodes with
        the same neighbours, pinning and degree).
    branch : int
        ``k`` of ``delay = (theta + 2 pi k) / omega``: the branches of one traced curve are
        the successive crossings of the same root.
    curve : int
        Index of the traced curve in ``(omega, x, theta)`` it is a branch of.
    ends : tuple of str
        How the curve ends at its first and last point: ``"x=lo"``, ``"x=hi"``, ``"y=lo"``,
        ``"y=hi"`` (on an edge of the window), ``"closed"`` (a loop), ``"out of sight"``
        (the frequency falls so low that every branch of the curve lies above the window:
        where it comes back into sight it is traced from the seed lines it crosses there).
    residual : float
        Largest backward error of its points.
    """

    x_name: str
    y_name: str
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    omega: np.ndarray = field(repr=False)
    dx: np.ndarray = field(repr=False)
    dy: np.ndarray = field(repr=False)
    multiplicity: int = 1
    branch: int = 0
    curve: int = 0
    ends: tuple = ("", "")
    residual: float = math.nan

    def __repr__(self):
        return (f"CrossingCurve({self.x_name} in [{self.x.min():.4g}, {self.x.max():.4g}], "
                f"{self.y_name} in [{self.y.min():.4g}, {self.y.max():.4g}], {self.x.size} points, "
                f"omega in [{self.omega.min():.4g}, {self.omega.max():.4g}], "
                f"multiplicity={self.multiplicity}, branch={self.branch}, ends={self.ends})")

    @property
    def closed(self):
        """Whether the curve is a loop inside the window."""
        return self.ends == ("closed", "closed")


@dataclass(frozen=True)
class CrossingCurves:
    """The result of :func:`crossing_curves`: every crossing curve of a window.

    Attributes
    ----------
    x, y : tuple
        The window, ``(name, lo, hi)`` each, as given.
    curves : tuple of CrossingCurve
        Sorted by the curve's smallest ``y``, then ``x``.
    traced : int
        Curves traced in ``(omega, x, theta)`` (each gives one or more branches).
    seeds : int
        Crossings found on the seed lines.
    lines : ndarray
        The seed lines' values of ``x``.
    evaluations : int
        Factorisations of ``Delta`` by the continuation.
    """

    x: tuple
    y: tuple
    curves: tuple
    traced: int
    seeds: int
    lines: np.ndarray = field(repr=False)
    evaluations: int = 0

    def __repr__(self):
        return (f"CrossingCurves(x={self.x}, y={self.y}, {len(self.curves)} curves from "
                f"{self.traced} traced, {self.seeds} seeds on {self.lines.size} lines)")

    def __len__(self):
        return len(self.curves)

    def __iter__(self):
        return iter(self.curves)


@dataclass(frozen=True)
class StabilityChart:
    """The result of :func:`stability_chart`.

    Attributes
    ----------
    x, y : tuple
        The window, ``(name, lo, hi)`` each.
    xs, ys : ndarray
        The grid's cell centres (``nx`` and ``ny``).
    region : ndarray of int, shape (ny, nx)
        The region of each cell (``region[i, j]`` at ``(xs[j], ys[i])``): a region is a
        connected set of cells with one number of roots right of the axis.
    counts : tuple of int
        Number of roots in the open right half-plane in each region, derived from the
        crossing curves' directions and one certified count.
    confirmed : tuple of bool
        Whether the region's count was also certified by :func:`pinsym.count_roots_right_of`
        at ``points[r]`` (every region of at least ``min_cells`` cells; a disagreement
        raises :class:`ChartInconsistency`).
    points : tuple of (float, float)
        The most interior point of each region (where its count was certified).
    curves : CrossingCurves
        The crossing curves that bound the regions.
    decay : ndarray or None, shape (ny_d, nx_d)
        ``Re`` of the certified dominant root on the grid ``decay_xs`` x ``decay_ys``
        (``decay[i, j]`` at ``(decay_xs[j], decay_ys[i])``), if asked for.
    decay_certified : ndarray of bool or None, shape (ny_d, nx_d)
        Whether each point of ``decay`` is certified (no root to its right: the engine's
        certificate next to the root); with ``decay_verify=False`` false wherever there is a
        delay.
    decay_xs, decay_ys : ndarray or None
    """

    x: tuple
    y: tuple
    xs: np.ndarray = field(repr=False)
    ys: np.ndarray = field(repr=False)
    region: np.ndarray = field(repr=False)
    counts: tuple = ()
    confirmed: tuple = ()
    points: tuple = field(default=(), repr=False)
    curves: CrossingCurves | None = field(default=None, repr=False)
    decay: np.ndarray | None = field(default=None, repr=False)
    decay_certified: np.ndarray | None = field(default=None, repr=False)
    decay_xs: np.ndarray | None = field(default=None, repr=False)
    decay_ys: np.ndarray | None = field(default=None, repr=False)

    def __repr__(self):
        shown = (f"counts={self.counts}" if len(self.counts) <= 12 else
                 f"counts {min(self.counts)}..{max(self.counts)}")
        return (f"StabilityChart(x={self.x}, y={self.y}, {len(self.counts)} regions "
                f"({sum(self.confirmed)} certified), {shown}, {len(self.curves or ())} curves, "
                f"grid {self.xs.size}x{self.ys.size}"
                + (f", decay {self.decay.shape[1]}x{self.decay.shape[0]}" if self.decay is not None else "")
                + ")")

    def count_at(self, x: float, y: float) -> int:
        """The number of roots right of the axis in the region of the grid cell containing ``(x, y)``.

        Parameters
        ----------
        x, y : float
            A point of the window.

        Returns
        -------
        int
        """
        j = int(np.argmin(np.abs(self.xs - x)))
        i = int(np.argmin(np.abs(self.ys - y)))
        return int(self.counts[self.region[i, j]])

    @property
    def stable(self) -> np.ndarray:
        """Boolean grid (``ny x nx``): the cells of the regions with no root right of the axis."""
        return np.asarray(self.counts)[self.region] == 0


# ====================================================================================== the plane
class _Plane:
    """``Delta(j omega; x, theta)`` of one network in one plane: ``x`` the parameter of the
    abscissa, ``y`` the delay whose phase ``theta = omega y`` is the third unknown."""

    def __init__(self, net, xname, yname):
        kit = kit_of(net.replace(c=1.0))            # c enters through the pinning exponential
        if kit.sparse and kit.n <= DENSE_MAX_N:     # LAPACK beats SuperLU's set-up at this size
            kit = CharacteristicMatrix(kit.k, kit.A_dense(), kit.d, 1.0, kit.tau_r, kit.tau_p,
                                       sparse=False)
        self.kit = kit
        self.n = net.n
        self.fixed = {"c": float(net.c), "tau_r": float(net.tau_r), "tau_p": float(net.tau_p)}
        self.xname, self.yname = xname, yname
        self.evaluations = 0
        self.kmax = float(kit.k.max()) if kit.n else 0.0
        self.normA = float(kit.normA)
        self.dmax = float(kit.d.max()) if kit.n else 0.0

    def params(self, x):
        p = dict(self.fixed)
        p[self.xname] = float(x)
        return p

    def _exps(self, u):
        om, x, th = u
        p = self.params(x)
        er = np.exp(-1j * th) if self.yname == "tau_r" else np.exp(-1j * om * p["tau_r"])
        eu = np.exp(-1j * th) if self.yname == "tau_p" else np.exp(-1j * om * p["tau_p"])
        return p, er, eu

    def matrix(self, u):
        p, er, eu = self._exps(u)
        return self.kit.matrix(1j * u[0], er=er, ep=p["c"] * eu)

    def partials(self, u, v):
        """``(Delta_omega v, Delta_x v, Delta_theta v)`` at ``u`` (``theta`` held in
        ``Delta_omega``)."""
        om, x, th = u
        p, er, eu = self._exps(u)
        c = p["c"]
        Av = _times(self.kit.A, v)
        Dv = self.kit.d * v
        d_om = 1j * v
        if self.yname != "tau_r":
            d_om = d_om + (1j * p["tau_r"] * er) * Av
        if self.yname != "tau_p":
            d_om = d_om - (1j * c * p["tau_p"] * eu) * Dv
        d_th = (-1j * c * eu) * Dv if self.yname == "tau_p" else (1j * er) * Av
        if self.xname == "c":
            d_x = eu * Dv
        elif self.xname == "tau_r":
            d_x = (1j * om * er) * Av
        else:
            d_x = (-1j * om * c * eu) * Dv
        return d_om, d_x, d_th

    def residual(self, u, M, v):
        p, er, eu = self._exps(u)
        scale = abs(u[0]) + self.kmax + self.normA + p["c"] * self.dmax
        return float(np.abs(M @ v).max() / max(np.abs(v).max(), 1e-300) / max(scale, 1e-300))

    def correct(self, u, v, w, a, b, maxit=_NEWTON_MAXIT, weights=None):
        """Newton's method on ``w^H Delta(u) v = 0``, ``a . u = b`` from ``u``; returns
        ``(u, v, w, g, iterations, residual)`` with ``g`` the gradients ``w^H Delta_i v`` at the
        last step, or ``None`` if it does not converge."""
        u = np.array(u, dtype=float)
        for it in range(1, maxit + 1):
            if not (u[0] > 0 and np.all(np.isfinite(u))):
                return None
            M = self.matrix(u)
            F = LU(M)
            self.evaluations += 1
            if F.singular:              # exactly on a root: inverse iteration a rounding away
                shift = 1e-13 * (abs(u[0]) + self.kmax + self.normA + self.dmax + 1.0)
                F = LU(M + shift * (sp.identity(self.n, format="csc") if sp.issparse(M)
                                    else np.eye(self.n)))
                if F.singular:
                    return None
            x = F.solve(v)
            y = F.solve_H(w)
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                return None
            v, w = x / np.linalg.norm(x), y / np.linalg.norm(y)
            r = np.vdot(w, M @ v)
            g = np.array([np.vdot(w, z) for z in self.partials(u, v)])
            J = np.array([g.real, g.imag, a])
            try:
                du = np.linalg.solve(J, np.array([-r.real, -r.imag, b - a @ u]))
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(du)):
                return None
            u = u + du
            size = np.abs(du * (weights if weights is not None else 1.0 / np.maximum(np.abs(u), 1.0))).max()
            if size <= _NEWTON_TOL:
                # the backward error of the new point with the last vector v (an upper bound
                # of its own); above the bound, one more iteration refreshes v
                res = self.residual(u, self.matrix(u), v)
                if res <= _MAX_RESIDUAL:
                    return u, v, w, g, it, res
        return None


def _tangent(g, weights, prev=None):
    """Unit (weighted) tangent of the curve: the null vector of the 2 x 3 real Jacobian."""
    t = np.cross(g.real, g.imag)
    nrm = np.linalg.norm(t * weights)
    if not nrm > 0 or not np.isfinite(nrm):
        return None
    t = t / nrm
    if prev is not None and np.dot(t * weights, prev * weights) < 0:
        t = -t
    return t


# ====================================================================================== tracing
class _Tracer:
    def __init__(self, plane, xwin, ywin, step):
        self.p = plane
        self.xlo, self.xhi = xwin
        self.ylo, self.yhi = ywin
        self.X = self.xhi - self.xlo
        self.Y = self.yhi - self.ylo
        self.step = step
        c_hi = self.xhi if plane.xname == "c" else plane.fixed["c"]
        self.om_max = math.sqrt(c_hi * c_hi + 2 * c_hi * plane.kmax) * (1 + 1e-9) + 1e-12

    def weights(self, u):
        """Weights of a step ``du``: ``|du * weights| <= step`` moves every branch in sight by
        at most ``step`` of the window's width and height, and ``omega`` by at most ``step``
        of the band."""
        om = max(u[0], 1e-300)
        w_th = 1.0 / (om * self.Y)
        w_om = max((self.yhi + 0.25 * self.Y) / (om * self.Y), 1.0 / self.om_max)
        return np.array([w_om, 1.0 / self.X, w_th])

    def visible(self, u):
        """Whether some branch ``(theta + 2 pi k) / omega`` of the point lies in the window or
        less than a quarter of its height above it (a point farther from every branch in the
        window is traced coarsely)."""
        om, _, th = u
        first = np.mod(th - om * self.ylo, 2 * np.pi) / om + self.ylo    # smallest y >= ylo
        return first <= self.yhi + 0.25 * self.Y

    def seed_point(self, om, x, th, v, w):
        """A seed refined on its line ``x = const``."""
        a = np.array([0.0, 1.0, 0.0])
        return self.p.correct([om, x, th], v, w, a, x)

    def trace(self, start, multiplicity=1):
        """Both halves of the curve through ``start`` joined: arrays of points, gradients,
        residuals, and its two ends."""
        u0, v0, w0, g0, _, res0 = start
        self.simple = multiplicity == 1
        wt = self.weights(u0)
        t0 = _tangent(g0, wt)
        if t0 is None:
            raise ConvergenceError("crossing_curves: a seed is a singular point of its curve "
                                   "(a double root, or a cusp)", {"omega": u0[0], "x": u0[1]})
        fwd = self._half(start, t0)
        if fwd["end"] == "closed":
            pts = fwd
            return (np.array(pts["u"]), np.array(pts["g"]), np.array(pts["res"]), ("closed", "closed"),
                    pts["lines"], pts["edges"])
        bwd = self._half(start, -t0)
        L = len(bwd["u"])
        u = bwd["u"][::-1] + fwd["u"][1:]
        g = bwd["g"][::-1] + fwd["g"][1:]
        res = bwd["res"][::-1] + fwd["res"][1:]
        # a crossing between points i - 1 and i of a half lies just before point L - i (bwd)
        # or L - 1 + i (fwd) of the joined curve
        edges = {(k, L - i): e for (k, i), e in bwd["edges"].items()}
        edges.update({(k, L - 1 + i): e for (k, i), e in fwd["edges"].items()})
        return (np.array(u), np.array(g), np.array(res), (bwd["end"], fwd["end"]),
                bwd["lines"] + fwd["lines"], edges)

    def _half(self, start, t):
        u, v, w, g, _, res = start
        u0 = np.array(u)
        pts = {"u": [np.array(u)], "g": [g], "res": [res], "end": "", "lines": [], "edges": {}}
        h = self.step
        far = 0.0                       # the farthest the curve has gone from u0 (fine weights)
        t_start = t
        while True:
            if len(pts["u"]) > _MAX_POINTS:
                raise ConvergenceError(f"crossing_curves: a curve has more than {_MAX_POINTS} points",
                                       {"omega": u[0], "x": u[1], "theta": u[2]})
            wt = self.weights(u)
            pred = u + h * t
            a = t * wt * wt
            out = self.p.correct(pred, v, w, a, a @ pred, weights=wt)
            t_new = None
            if out is not None:
                t_new = _tangent(out[3], self.weights(out[0]), t)
                if t_new is None or np.dot(t_new * wt, t * wt) < 0.95:
                    out = None
                elif self.simple and abs(np.vdot(v, out[1])) < _SAME_MODE:
                    out = None          # the null vector jumped: Newton landed on another curve
            if out is None or out[4] > 6:
                h *= 0.5
                if h < _MIN_STEP:
                    raise ConvergenceError("crossing_curves: the continuation stalled (a singular "
                                           "point of the curve?)",
                                           {"omega": u[0], "x": u[1], "theta": u[2]})
                continue
            un, vn, wn, gn, its, rn = out
            if not self.xlo <= un[1] <= self.xhi:
                edge = self.xlo if un[1] < self.xlo else self.xhi
                e = self.p.correct(u + (edge - u[1]) / (un[1] - u[1]) * (un - u), v, w,
                                   np.array([0.0, 1.0, 0.0]), edge)
                if e is None:           # the edge point from the inner point instead
                    e = self.p.correct(u, v, w, np.array([0.0, 1.0, 0.0]), edge)
                if e is not None:
                    e[0][1] = edge          # exactly on the edge (Newton leaves it within rounding)
                    self._hits(u, e[0], e[1], e[2], len(pts["u"]), pts)
                    pts["u"].append(e[0])
                    pts["g"].append(e[3])
                    pts["res"].append(e[5])
                pts["end"] = "x=lo" if edge == self.xlo else "x=hi"
                return pts
            self._hits(u, un, vn, wn, len(pts["u"]), pts)
            pts["u"].append(un)
            pts["g"].append(gn)
            pts["res"].append(rn)
            if not self.visible(un):
                pts["end"] = "out of sight"
                return pts
            # closed: back at the start (theta up to a multiple of 2 pi), heading the same way
            wf = self.weights(un)
            d = un - u0
            d[2] = (d[2] + np.pi) % (2 * np.pi) - np.pi
            dist = np.linalg.norm(d * wf)
            last = np.linalg.norm((un - u) * wf)
            far = max(far, dist)
            aligned = np.dot(t_new * wf, t_start * wf) > 0.9 * (np.linalg.norm(t_new * wf)
                                                                 * np.linalg.norm(t_start * wf))
            if far > 3 * last and dist < 1.5 * last and aligned:
                q = np.round((un[2] - u0[2]) / (2 * np.pi))
                pts["u"].append(u0 + np.array([0.0, 0.0, 2 * np.pi * q]))
                pts["g"].append(pts["g"][0])
                pts["res"].append(pts["res"][0])
                pts["end"] = "closed"
                return pts
            u, v, w, t = un, vn, wn, t_new
            if its <= 3:
                h = min(1.5 * h, self.step)

    def _hits(self, u, un, v, w, i, pts):
        """Solve, with the null vectors ``v``, ``w`` of ``un``, the points of the step
        ``u -> un`` (before point ``i``) on the seed lines (``pts["lines"]``) and those where a
        branch ``k`` meets the window's lower or upper edge (``pts["edges"][(k, i)]``)."""
        xa, xb = u[1], un[1]
        for li, xv in enumerate(self.lines):
            if min(xa, xb) < xv <= max(xa, xb) or xb == xv:
                f = (xv - xa) / (xb - xa) if xb != xa else 1.0
                e = self.p.correct(u + f * (un - u), v, w, np.array([0.0, 1.0, 0.0]), xv)
                if e is not None:
                    pts["lines"].append((li, e[0]))
        for edge in (self.ylo, self.yhi):
            qa = (edge * u[0] - u[2]) / (2 * np.pi)
            qb = (edge * un[0] - un[2]) / (2 * np.pi)
            for k in range(int(np.floor(min(qa, qb))) + 1, int(np.floor(max(qa, qb))) + 1):
                e = self.edge_y(u, un, k, edge, v, w)
                if e is not None:
                    e[0][2] = edge * e[0][0] - 2 * np.pi * k     # exactly on the edge
                    pts["edges"][(k, i)] = (edge, e)

    def edge_y(self, ua, ub, k, edge, v, w):
        """The point between ``ua`` and ``ub`` on which branch ``k`` has ``y = edge``."""
        ya = (ua[2] + 2 * np.pi * k) / ua[0]
        yb = (ub[2] + 2 * np.pi * k) / ub[0]
        s = (edge - ya) / (yb - ya) if yb != ya else 0.5
        a = np.array([-edge, 0.0, 1.0])
        return self.p.correct(ua + s * (ub - ua), v, w, a, -2 * np.pi * k)


# ====================================================================================== windows
def _window(name, spec):
    try:
        pname, lo, hi = spec
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected (parameter, lo, hi), e.g. ('c', 0.1, 10), got {spec!r}") from None
    pname = _v.choice(f"{name}[0]", pname, PLANE_PARAMETERS)
    lo = _v.real(f"{name} ({pname}) lo", lo, minimum=0.0, strict=(pname == "c"))
    hi = _v.real(f"{name} ({pname}) hi", hi)
    if not hi > lo:
        raise ParameterError(f"{name}: expected lo < hi, got ({pname!r}, {lo!r}, {hi!r})")
    return pname, lo, hi


def _setup(net, x, y):
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    xw, yw = _window("x", x), _window("y", y)
    if xw[0] == yw[0]:
        raise ParameterError(f"x, y: the two axes must be different parameters, got {xw[0]!r} twice")
    if xw[0] not in _DELAYS and yw[0] not in _DELAYS:
        raise ParameterError("x, y: one axis must be a delay (tau_r or tau_p)")
    if net.m == 0:
        raise AssumptionError("crossing_curves needs at least one pinned node (hypothesis (H) and "
                              "c > 0 keep lam = 0 from being a root); got pinned = ()")
    check_net(net.replace(c=max(net.c, 1.0)))        # (H); c is the window's when it is an axis
    swap = yw[0] not in _DELAYS                       # the delay is the internal y
    ix, iy = (yw, xw) if swap else (xw, yw)
    return xw, yw, ix, iy, swap


# ====================================================================================== seeding
def _seeds(net, plane, tracer, lines, n_omega):
    """The crossings on every seed line, as brackets to refine on demand:
    ``[(line index, omega_a, omega_b, theta_a, theta_b, refine)]`` where ``refine()`` gives
    ``(omega, theta)`` to rounding (Brent's method on the eigenvalue's modulus)."""
    xname, yname = plane.xname, plane.yname
    kmax = plane.kmax
    out = []
    shared = None
    for li, xv in enumerate(lines):
        p = plane.params(xv)
        c = p["c"]
        w_max = math.sqrt(c * c + 2 * c * kmax) * (1 + 1e-9) + 1e-12
        if xname == "c" and yname == "tau_p":       # G(omega) does not depend on c
            w_max = tracer.om_max
        w_min = w_max * 1e-7
        grid = [np.geomspace(w_min, w_max, n_omega)]
        fixed = p["tau_r"] if yname == "tau_p" else p["tau_p"]
        if fixed > 0:
            grid.append(np.linspace(w_min, w_max, int(np.ceil(w_max * fixed / (2 * np.pi) * 24)) + 2))
        ws = np.unique(np.concatenate(grid))
        if xname == "c" and yname == "tau_p" and shared is not None:
            red, vals = shared
        else:
            red = _Reduced(kit_of(net.replace(**p)), yname, net.pinned)
            # tau_r: every eigenvalue of N^{-1} A has modulus <= max_i k_i / |N_ii| (Gershgorin);
            # where that is below 1 no crossing can occur and no eigenvalue is computed
            skip = _below_one(red, ws) if yname == "tau_r" else np.zeros(ws.size, dtype=bool)
            vals = np.zeros((ws.size, len(net.pinned) if yname == "tau_p" else net.n), dtype=complex)
            for q in np.flatnonzero(~skip):
                vals[q] = _sorted_eigenvalues(red, ws[q])
            if xname == "c" and yname == "tau_p":
                shared = (red, vals)
        s = c if yname == "tau_p" else 1.0
        sigma = red.sigma
        mods = np.abs(vals)
        for j in range(mods.shape[1]):
            f = s * mods[:, j] - 1
            for i in np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1])):
                for q in (i, i + 1):
                    if not vals[q].any():           # skipped: needed at a bracket's end
                        vals[q] = _sorted_eigenvalues(red, ws[q])
                ta, tb = (float(np.mod(-np.angle(-1 / (sigma * s * vals[q, j])), 2 * np.pi))
                          for q in (i, i + 1))
                out.append((li, float(ws[i]), float(ws[i + 1]), ta, tb,
                            _refiner(red, s, sigma, j, ws[i], ws[i + 1])))
    return out


def _sorted_eigenvalues(red, om):
    g = red.eigenvalues(om)
    return g[np.argsort(-np.abs(g), kind="stable")]


def _below_one(red, ws):
    """Frequencies at which every eigenvalue of the ``tau_r`` reduced matrix ``N^{-1} A``
    (``N`` diagonal) has modulus below one, by Gershgorin's theorem on its rows."""
    kit = red.kit
    rows = np.asarray(abs(kit.A).sum(axis=1)).ravel() if hasattr(kit.A, "toarray") else np.abs(kit.A).sum(axis=1)
    lam = 1j * ws[:, None]
    diag = np.abs(lam + kit.k[None, :] + kit.c * kit.d[None, :] * np.exp(-lam * kit.tau_p))
    return (rows[None, :] < diag * (1 - 1e-12)).all(axis=1)


def _refiner(red, s, sigma, j, wa, wb):
    def refine():
        om = so.brentq(lambda q: s * red.moduli(q)[j] - 1, wa, wb, xtol=1e-15, rtol=1e-14)
        # the j-th eigenvalue by modulus, the one whose column changed sign: eigenvalues of equal
        # modulus and other phases (a ring's +-2 / delta) seed one curve each (the nearest to the
        # circle alone picked one of a tie by rounding, twice)
        gk = _sorted_eigenvalues(red, om)[j]
        return float(om), float(np.mod(-np.angle(-1 / (sigma * s * gk)), 2 * np.pi))
    return refine


def _covered(seed, done, brackets):
    """Whether the traced curves already cross the seed's line within its bracket at the
    bracket's phase, at least as often as the sweep found crossings in that bracket."""
    li, wa, wb, ta, tb, _ = seed
    spread = abs((ta - tb + np.pi) % (2 * np.pi) - np.pi) + 0.05
    hits = []                           # distinct points (a curve's start is also its edge point)
    for l2, q in done:
        if l2 == li and wa <= q[0] <= wb:
            d = min(abs((q[2] - t + np.pi) % (2 * np.pi) - np.pi) for t in (ta, tb))
            if d <= spread and not any(_same(q, h) for h in hits):
                hits.append(q)
    return len(hits) >= brackets[(li, wa, wb)]


def _same(a, b):
    d_om = abs(a[0] - b[0]) / max(abs(a[0]), abs(b[0]))
    d_th = abs((a[2] - b[2] + np.pi) % (2 * np.pi) - np.pi)
    return d_om <= _SAME_SEED and d_th <= _SAME_SEED * (1 + abs(a[2]))


# ====================================================================================== branches
def _branches(tracer, u, g, res, ends, edges, ci, mult, xw, yw, swap):
    """The window's branches ``y = (theta + 2 pi k) / omega`` of one traced curve; ``edges``
    the points solved on the window's lower and upper edges, ``(k, i) -> (edge, point)`` for a
    crossing of branch ``k`` just before point ``i``."""
    ylo, yhi = tracer.ylo, tracer.yhi
    om, th = u[:, 0], u[:, 2]
    kmin = int(np.ceil(np.min((ylo * om - th) / (2 * np.pi)) - 1e-12))
    kmax = int(np.floor(np.max((yhi * om - th) / (2 * np.pi)) + 1e-12))
    out = []
    closed = ends == ("closed", "closed")
    for k in range(kmin, kmax + 1):
        y = (th + 2 * np.pi * k) / om
        inside = (y >= ylo) & (y <= yhi)
        if not inside.any():
            continue
        if closed and inside.all():
            out.append(_curve(u, g, y, k, ci, mult, ("closed", "closed"), res.max(), xw, yw, swap))
            continue
        idx = np.flatnonzero(inside)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        for run in runs:
            i0, i1 = run[0], run[-1]
            pu, pg, pr = list(u[i0:i1 + 1]), list(g[i0:i1 + 1]), list(res[i0:i1 + 1])
            e0 = ends[0] if i0 == 0 else ""
            e1 = ends[1] if i1 == len(y) - 1 else ""
            if i0 > 0:
                edge, pt = _edge_point(tracer, edges, k, i0, u[i0 - 1], u[i0], y[i0 - 1])
                if pt is not None:
                    pu.insert(0, pt[0])
                    pg.insert(0, pt[3])
                    pr.append(pt[5])
                e0 = "y=lo" if edge == ylo else "y=hi"
            if i1 < len(y) - 1:
                edge, pt = _edge_point(tracer, edges, k, i1 + 1, u[i1], u[i1 + 1], y[i1 + 1])
                if pt is not None:
                    pu.append(pt[0])
                    pg.append(pt[3])
                    pr.append(pt[5])
                e1 = "y=lo" if edge == ylo else "y=hi"
            pu = np.array(pu)
            yy = (pu[:, 2] + 2 * np.pi * k) / pu[:, 0]
            out.append(_curve(pu, np.array(pg), yy, k, ci, mult, (e0, e1), max(pr), xw, yw, swap))
    return out


def _edge_point(tracer, edges, k, i, ua, ub, y_out):
    """The solved point of branch ``k`` on the window's edge between points ``i - 1`` and
    ``i`` (``y_out`` the branch's value at the point outside); solved again from a generic
    starting vector if the trace did not solve it."""
    edge = tracer.ylo if y_out < tracer.ylo else tracer.yhi
    hit = edges.get((k, i))
    if hit is not None and hit[0] == edge:
        return edge, hit[1]
    pt = tracer.edge_y(ua, ub, k, edge, tracer._guess, tracer._guess)
    if pt is not None:
        pt[0][2] = edge * pt[0][0] - 2 * np.pi * k
    return edge, pt


def _unit_guess(tracer):
    return tracer._guess


def _curve(u, g, y, k, ci, mult, ends, res, xw, yw, swap):
    """A :class:`CrossingCurve` in the window's own orientation."""
    om, x = u[:, 0], u[:, 1]
    den = (g[:, 0] + y * g[:, 2]) / 1j          # w^H Delta'(lam) v on this branch
    dx = (-g[:, 1] / den).real
    dy = (-om * g[:, 2] / den).real
    ends = tuple(_swap_end(e) for e in ends) if swap else tuple(ends)
    if swap:
        x, y, dx, dy = y, x, dy, dx
    return CrossingCurve(x_name=xw[0], y_name=yw[0], x=np.asarray(x, float), y=np.asarray(y, float),
                         omega=np.asarray(om, float), dx=np.asarray(dx, float), dy=np.asarray(dy, float),
                         multiplicity=int(mult), branch=int(k), curve=int(ci), ends=ends,
                         residual=float(res))


def _swap_end(e):
    return {"x=lo": "y=lo", "x=hi": "y=hi", "y=lo": "x=lo", "y=hi": "x=hi"}.get(e, e)


def _multiplicity(plane, u):
    """Number of singular values of ``Delta`` at a traced point at rounding level."""
    if plane.n > 1500:
        return 1
    M = plane.matrix(u)
    M = M.toarray() if sp.issparse(M) else M
    s = np.linalg.svd(M, compute_uv=False)
    return max(1, int(np.count_nonzero(s <= 1e-9 * s[0])))


# ====================================================================================== public
def crossing_curves(net: PinnedNetwork, x: Sequence = ("c", 0.1, 10.0), y: Sequence = ("tau_p", 0.0, 5.0), *,
                    lines: int = LINES, n_omega: int = N_OMEGA, step: float = STEP,
                    max_seconds: float | None = None, progress: bool = False) -> CrossingCurves:
    """Every curve in a window of a parameter plane on which a characteristic root is purely
    imaginary, traced to machine precision, with the direction of the crossing at each point.

    Parameters
    ----------
    net : PinnedNetwork
        At least one pinned node, hypothesis (H); its values of the two window parameters are
        not used.
    x, y : (str, float, float)
        The window: ``(parameter, lo, hi)`` for the abscissa and the ordinate, parameters of
        :data:`PLANE_PARAMETERS`, different, at least one a delay; ``lo >= 0`` (``> 0`` for
        ``c``).
    lines : int
        Seed lines across the window (at least 2: its edges); a closed curve lower than
        their spacing in the non-delay axis (or in ``x`` for two delays) may be missed.
    n_omega : int
        Log-spaced frequencies of each line's sweep (at least 16).
    step : float
        Largest continuation step, as a fraction of the window's width and height, in
        ``(0, 0.2]``.
    max_seconds : float, optional
        Time budget: past it, :class:`pinsym.BudgetExceeded` says how far the tracing got.
    progress : bool
        Show a progress bar (tqdm, on stderr) over the seeds.

    Returns
    -------
    CrossingCurves

    Raises
    ------
    ParameterError
        For a bad window, ``lines``, ``n_omega`` or ``step``.
    AssumptionError
        Without a pinned node.
    HypothesisViolation
        If (H) fails.
    ConvergenceError
        If a curve cannot be followed (a singular point: a multiple crossing or a cusp).

    See Also
    --------
    stability_chart : the regions between the curves, with their unstable-root counts.
    pinsym.margins.crossing_delays : the crossings on one line of a delay.
    pinsym.root_sensitivity : ``d lam / dp`` of any simple root.

    Notes
    -----
    The algorithm is in the module's docstring.  Every point satisfies
    ``Delta(j omega) v = 0`` with a backward error below ``1e-9`` (typically ``1e-16``,
    reported as ``residual``).

    Examples
    --------
    Two pinned nodes joined by an edge have the modes ``lam + c e^{-lam tau_p}`` and
    ``lam + 2 + c e^{-lam tau_p}``: crossing frequencies ``omega = c`` and, for ``c > 2``,
    ``sqrt(c^2 - 4)``:

    >>> import numpy as np
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[0, 1], c=1.0)
    >>> cc = crossing_curves(net, x=("c", 1.0, 4.0), y=("tau_p", 0.0, 3.0))
    >>> fast = [b for b in cc if np.allclose(b.omega, b.x, rtol=1e-12)]
    >>> slow = [b for b in cc if np.allclose(b.omega ** 2, b.x ** 2 - 4, rtol=1e-9)]
    >>> len(fast) + len(slow) == len(cc), len(fast) > 0, len(slow) > 0
    (True, True, True)
    """
    xw, yw, ix, iy, swap = _setup(net, x, y)
    lines = _v.integer("lines", lines, minimum=2)
    n_omega = _v.integer("n_omega", n_omega, minimum=16)
    step = _v.real("step", step, minimum=0.0, strict=True)
    if step > 0.2:
        raise ParameterError(f"step: expected a fraction of the window in (0, 0.2], got {step!r}")
    with _run.engine_call("crossing_curves", net.n, max_seconds=max_seconds):
        return _crossing_curves(net, xw, yw, ix, iy, swap, lines, n_omega, step, progress)


def _crossing_curves(net, xw, yw, ix, iy, swap, lines, n_omega, step, progress):
    plane = _Plane(net, ix[0], iy[0])
    tracer = _Tracer(plane, (ix[1], ix[2]), (iy[1], iy[2]), step)
    rng = np.random.default_rng(20261217)
    tracer._guess = _unit_vec(rng, net.n)
    xs = np.linspace(ix[1], ix[2], lines)
    tracer.lines = xs
    raw = _seeds(net, plane, tracer, xs, n_omega)
    done = []                       # traced points of every curve, to recognise seeds on them
    curves = []
    traced = 0
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(raw), desc="crossing_curves: seeds", unit=" seed", leave=False)
    brackets = {}
    for seed in raw:
        brackets[seed[:3]] = brackets.get(seed[:3], 0) + 1
    for seed in raw:
        if bar is not None:
            bar.update(1)
        li = seed[0]
        if not (tracer.visible((seed[1], xs[li], seed[3])) or tracer.visible((seed[2], xs[li], seed[4]))):
            continue                    # out of sight here: traced from where it is in sight
        if _covered(seed, done, brackets):
            continue
        om, th = seed[5]()
        if any(_same(q, (om, xs[li], th)) for l2, q in done if l2 == li):
            continue
        if not tracer.visible((om, xs[li], th)):
            continue
        v0, w0 = tracer._guess, _unit_vec(rng, net.n)
        start = tracer.seed_point(om, xs[li], th, v0, w0)
        if start is None:
            raise ConvergenceError("crossing_curves: Newton did not converge at a seed of the "
                                   "frequency sweep", {"omega": om, plane.xname: xs[li], "theta": th})
        if any(_same(q, start[0]) for l2, q in done if l2 == li):
            continue
        mult = _multiplicity(plane, start[0])
        u, g, res, ends, hits, edges = tracer.trace(start, mult)
        done += hits                # the exact points where this curve meets the seed lines
        done.append((li, start[0]))
        curves += _branches(tracer, u, g, res, ends, edges, traced, mult, xw, yw, swap)
        traced += 1
    if bar is not None:
        bar.close()
    curves.sort(key=lambda b: (float(np.min(b.y)), float(np.min(b.x))))
    return CrossingCurves(x=xw, y=yw, curves=tuple(curves), traced=traced, seeds=len(raw),
                          lines=xs, evaluations=plane.evaluations)


def _unit_vec(rng, n):
    z = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    return z / np.linalg.norm(z)


# ====================================================================================== charts
def stability_chart(net: PinnedNetwork, x: Sequence = ("c", 0.1, 10.0), y: Sequence = ("tau_p", 0.0, 5.0), *,
                    resolution: Sequence[int] = RESOLUTION, xscale: str = "linear", yscale: str = "linear",
                    decay: Sequence[int] | None = None, decay_verify: bool = True,
                    curves: CrossingCurves | None = None,
                    lines: int = LINES, n_omega: int = N_OMEGA, step: float = STEP,
                    min_cells: int = MIN_CELLS, executor: Executor | str | None = None, max_seconds: float | None = None,
                    progress: bool = False) -> StabilityChart:
    """The exact stability chart of a window: its regions, each with the number of roots in
    the open right half-plane, certified.

    Parameters
    ----------
    net : PinnedNetwork
        As in :func:`crossing_curves`.
    x, y : (str, float, float)
        The window, as in :func:`crossing_curves`.
    resolution : (int, int)
        Grid cells ``(nx, ny)`` (each at least 4) on which the regions are told apart.
    xscale, yscale : {"linear", "log"}
        Spacing of the grid's cell centres (``"log"`` needs ``lo > 0``).
    decay : (int, int), optional
        Also compute ``Re`` of the certified dominant root on a grid of ``(nx_d, ny_d)``
        points (a contour of the decay rate; each point a :func:`pinsym.dominant_root` call).
    decay_verify : bool
        Certify each point of the decay grid (default), or take the engine's search alone
        (``False``: about 6 times faster on the paper's network with ``tau_r = 0.1``, 0.22 s
        against 1.31 s a point; a contour to look at, not a verdict; the regions' counts are
        certified either way).
    curves : CrossingCurves, optional
        The result of :func:`crossing_curves` on the same window, if already computed.
    lines, n_omega, step
        Passed to :func:`crossing_curves`.  Where the counts derived from the curves disagree
        with a certified count, the curves are traced again with ``2 lines - 1`` seed lines
        and ``2 n_omega`` frequencies, up to :data:`RETRIES` times (not when ``curves`` is
        given); ``chart.curves.lines`` gives the seed lines used.
    min_cells : int
        Regions of at least this many cells have their count certified at an interior point
        (``1``: every region); smaller ones (slivers where curves cross within a few cells)
        keep the derived count, marked in ``confirmed``.
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Runs the root counts (one per region) and the decay grid (one task per row) through
        :func:`pinsym.parallel.map_tasks`; the result does not depend on it.
    max_seconds : float, optional
        Time budget of the crossing curves and of the counts in this process.
    progress : bool
        Progress bars (tqdm, on stderr).

    Returns
    -------
    StabilityChart

    Raises
    ------
    ChartInconsistency
        If a region's count derived from the crossing directions differs from the certified
        count at its interior point (a missed curve: raise ``lines`` or ``resolution``)
        after the retries; ``diagnostics["tries"]`` lists the ``(lines, n_omega)`` tried.
    ParameterError, AssumptionError, HypothesisViolation, ConvergenceError
        As in :func:`crossing_curves`, and for a bad ``resolution``, ``lines``,
        ``n_omega``, scale or ``decay``.

    See Also
    --------
    crossing_curves : the curves alone.
    pinsym.plotting.stability_chart : draws the chart.
    pinsym.delay_margin : the first crossing on one line.

    Examples
    --------
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0)     # stable iff c tau_p < pi/2
    >>> ch = stability_chart(net, x=("c", 0.5, 4.0), y=("tau_p", 0.0, 2.5), resolution=(60, 40))
    >>> ch.counts, ch.count_at(1.0, 1.0), ch.count_at(1.0, 2.0)
    ((0, 2, 4), 0, 2)
    """
    xw, yw, ix, iy, swap = _setup(net, x, y)
    try:
        nx, ny = (int(q) for q in resolution)
    except (TypeError, ValueError):
        raise ParameterError(f"resolution: expected (nx, ny), got {resolution!r}") from None
    if nx < 4 or ny < 4 or nx * ny > 4_000_000:
        raise ParameterError(f"resolution: expected at least 4 x 4 and at most 4e6 cells, got {resolution!r}")
    xscale = _v.choice("xscale", xscale, ("linear", "log"))
    yscale = _v.choice("yscale", yscale, ("linear", "log"))
    for (name, lo, _), sc, label in ((xw, xscale, "xscale"), (yw, yscale, "yscale")):
        if sc == "log" and lo <= 0:
            raise ParameterError(f"{label}: 'log' needs {name} lo > 0, got {lo!r}")
    min_cells = _v.integer("min_cells", min_cells, minimum=1)
    lines = _v.integer("lines", lines, minimum=2)
    n_omega = _v.integer("n_omega", n_omega, minimum=16)
    given = curves is not None
    if given and (not isinstance(curves, CrossingCurves) or curves.x != xw or curves.y != yw):
        raise ParameterError("curves: expected the CrossingCurves of the same window")
    xs = _axis(xw, nx, xscale)
    ys = _axis(yw, ny, yscale)
    spec = _spec(net)
    tries = []
    t0 = time.monotonic()

    def left():
        return None if max_seconds is None else max(max_seconds - (time.monotonic() - t0), 0.0)

    for attempt in range(RETRIES + 1):
        if not given:
            curves = crossing_curves(net, x, y, lines=lines, n_omega=n_omega, step=step,
                                     max_seconds=left(), progress=progress)
        try:
            region, counts, found, points = _regions(net, curves, xs, ys, spec, min_cells,
                                                     executor, left(), progress)
            break
        except ChartInconsistency as exc:
            tries.append((lines, n_omega, str(exc)))
            if given or attempt == RETRIES:
                if len(tries) > 1:
                    exc.args = (f"{exc.args[0]} (also with lines = "
                                f"{', '.join(str(t[0]) for t in tries[:-1])} and n_omega = "
                                f"{', '.join(str(t[1]) for t in tries[:-1])} before)",) + exc.args[1:]
                    exc.diagnostics["tries"] = [t[:2] for t in tries]
                raise
            # a curve missed between the seed lines or between the sweep's frequencies: every
            # old seed line is kept and one added between each two, and the sweep is refined
            lines, n_omega = 2 * lines - 1, 2 * n_omega
    dgrid = dcert = dxs = dys = None
    if decay is not None:
        try:
            dnx, dny = (int(q) for q in decay)
        except (TypeError, ValueError):
            raise ParameterError(f"decay: expected (nx, ny), got {decay!r}") from None
        if dnx < 2 or dny < 2:
            raise ParameterError(f"decay: expected at least 2 x 2 points, got {decay!r}")
        dxs, dys = _axis(xw, dnx, xscale, edges=True), _axis(yw, dny, yscale, edges=True)
        if not isinstance(decay_verify, (bool, np.bool_)):
            raise ParameterError(f"decay_verify: expected True or False, got {decay_verify!r}")
        rows = _map(_decay_task, [(spec, xw[0], tuple(map(float, dxs)), yw[0], float(yv), bool(decay_verify))
                                  for yv in dys], executor, progress, "stability_chart: decay rows")
        dgrid = np.array([[re for re, _ in row] for row in rows], dtype=float)
        dcert = np.array([[ok for _, ok in row] for row in rows], dtype=bool)
    return StabilityChart(x=xw, y=yw, xs=xs, ys=ys, region=region, counts=counts,
                          confirmed=tuple(r in found for r in range(len(counts))),
                          points=tuple((float(a), float(b)) for a, b in points),
                          curves=curves, decay=dgrid, decay_certified=dcert, decay_xs=dxs,
                          decay_ys=dys)



def _regions(net, curves, xs, ys, spec, min_cells, executor, max_seconds, progress):
    """The regions of the grid ``xs`` x ``ys`` between ``curves``: ``(region, counts, found,
    points)``, each region's count certified where it has at least ``min_cells`` cells
    (``found``); :class:`ChartInconsistency` where the curves and the counts disagree."""
    xw, yw = curves.x, curves.y
    with _run.engine_call("stability_chart", net.n, max_seconds=max_seconds):
        rel, bounded = _relative_counts(curves, xs, ys)
        # one certified count at the most interior cell of the largest curve-bounded area
        ref = _interior_points(bounded, xs, ys, [int(np.argmax(np.bincount(bounded.ravel())))])[0]
        i0, j0 = int(np.argmin(np.abs(ys - ref[1]))), int(np.argmin(np.abs(xs - ref[0])))
        base = _count_task((spec, xw[0], float(ref[0]), yw[0], float(ref[1])))
        cells = rel - rel[i0, j0] + base
        if cells.min() < 0:
            raise ChartInconsistency("stability_chart: the crossing curves give a negative root "
                                     "count (a curve missed or mis-oriented: raise lines=)",
                                     {"point": ref, "count there": base})
        region, derived = _equal_regions(cells)
        nreg = len(derived)
        sizes = np.bincount(region.ravel(), minlength=nreg)
        todo = [r for r in range(nreg) if sizes[r] >= min_cells]
        points = _interior_points(region, xs, ys, range(nreg))
        tasks = [(spec, xw[0], float(points[r][0]), yw[0], float(points[r][1])) for r in todo]
        found = dict(zip(todo, _map(_count_task, tasks, executor, progress, "stability_chart: counts")))
    counts = tuple(int(found.get(r, derived[r])) for r in range(nreg))
    bad = [r for r in todo if found[r] != derived[r]]
    if bad:
        raise ChartInconsistency(
            f"stability_chart: the counts derived from the crossing curves disagree with the "
            f"certified counts in {len(bad)} of {len(todo)} regions (a curve was missed: raise "
            f"lines= or resolution=)",
            {"regions": [(points[r], derived[r], found[r]) for r in bad]})
    return region, counts, found, points


def _axis(w, n, scale, edges=False):
    _, lo, hi = w
    if edges:
        return np.geomspace(lo, hi, n) if scale == "log" else np.linspace(lo, hi, n)
    if scale == "log":
        e = np.geomspace(lo, hi, n + 1)
        return np.sqrt(e[1:] * e[:-1])
    e = np.linspace(lo, hi, n + 1)
    return 0.5 * (e[1:] + e[:-1])


def _cuts(curves, xs, ys):
    """The grid edges the curves cross, with the count's jump across each:
    ``hj[i, j]`` from cell ``(i, j)`` to ``(i, j + 1)``, ``vj[i, j]`` from ``(i, j)`` to
    ``(i + 1, j)``; ``hc``, ``vc`` whether the edge is crossed at all.

    A curve's side of more roots is the sign ``s`` of ``grad Re lam . N`` along it (``N`` the
    normal of its polyline), taken once per curve; a crossing of an edge then jumps by
    ``2 m s sign(N . e)``, ``e`` the edge's direction.  With the sign read off the polyline's
    own geometry the jumps around every grid cycle cancel exactly, as they do for the true
    curve, however coarse the polyline is against the grid."""
    ny, nx = ys.size, xs.size
    hj = np.zeros((ny, nx - 1), dtype=int)
    vj = np.zeros((ny - 1, nx), dtype=int)
    hc = np.zeros((ny, nx - 1), dtype=bool)
    vc = np.zeros((ny - 1, nx), dtype=bool)
    for b in curves:
        if b.x.size < 2:
            continue
        dX, dY = np.diff(b.x), np.diff(b.y)
        gx, gy = 0.5 * (b.dx[1:] + b.dx[:-1]), 0.5 * (b.dy[1:] + b.dy[:-1])
        side = 1 if np.sum(gx * -dY + gy * dX) >= 0 else -1
        jump = 2 * b.multiplicity * side
        # edges between columns: crossed where the polyline meets a row line y = ys[i];
        # moving +x crosses it with N . e_x = -dY
        _mark(b.x, b.y, xs, ys, hj, hc, jump, rows=True)
        # edges between rows: where it meets a column line x = xs[j]; N . e_y = dX
        _mark(b.y, b.x, ys, xs, vj, vc, jump, rows=False)
    return hj, vj, hc, vc


def _mark(a, t, a_grid, t_grid, J, C, jump, rows):
    """Mark the edges between cells ``(.., j)``, ``(.., j + 1)`` along axis ``a`` that the
    polyline ``(a, t)`` crosses on the lines ``t = t_grid[i]``."""
    for s in range(a.size - 1):
        t0, t1 = t[s], t[s + 1]
        if t0 == t1:
            continue
        lo, hi = min(t0, t1), max(t0, t1)
        # the lines lo < T <= hi: a vertex on a line is counted in one of its two segments
        i0 = np.searchsorted(t_grid, lo, side="right")
        i1 = np.searchsorted(t_grid, hi, side="right")
        sgn = (-1 if t1 > t0 else 1) if rows else (1 if t1 > t0 else -1)
        for i in range(i0, i1):
            f = (t_grid[i] - t0) / (t1 - t0)
            av = a[s] + f * (a[s + 1] - a[s])
            j = np.searchsorted(a_grid, av) - 1
            if 0 <= j < a_grid.size - 1:
                if rows:
                    J[i, j] += sgn * jump
                    C[i, j] = True
                else:
                    J[j, i] += sgn * jump
                    C[j, i] = True


def _relative_counts(curves, xs, ys):
    """Every cell's root count relative to cell ``(0, 0)``, from the jumps across the crossed
    edges, and the curve-bounded areas (connected cells with no curve between them)."""
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    ny, nx = ys.size, xs.size
    hj, vj, hc, vc = _cuts(curves, xs, ys)
    idx = np.arange(nx * ny).reshape(ny, nx)
    a = np.concatenate([idx[:, :-1].ravel(), idx[:-1, :].ravel()])
    b = np.concatenate([idx[:, 1:].ravel(), idx[1:, :].ravel()])
    jump = np.concatenate([hj.ravel(), vj.ravel()])
    crossed = np.concatenate([hc.ravel(), vc.ravel()])
    N = nx * ny
    G = sp.coo_matrix((np.ones(a.size), (a, b)), shape=(N, N)).tocsr()
    order, pred = breadth_first_order(G, 0, directed=False, return_predecessors=True)
    # the jump from pred to node along each tree edge (+ from a to b, - from b to a)
    J = sp.coo_matrix((np.concatenate([jump, -jump]).astype(float),
                       (np.concatenate([a, b]), np.concatenate([b, a]))), shape=(N, N)).tocsr()
    pot = np.zeros(N, dtype=int)
    nodes = order[1:]
    steps = np.asarray(J[pred[nodes], nodes]).ravel().astype(int)
    for node, p, st in zip(nodes.tolist(), pred[nodes].tolist(), steps.tolist()):
        pot[node] = pot[p] + st
    wrong = pot[b] - pot[a] != jump
    if wrong.any():
        k = int(np.flatnonzero(wrong)[0])
        i, j = divmod(int(a[k]), nx)
        raise ChartInconsistency(
            f"stability_chart: the crossing curves are inconsistent at {int(wrong.sum())} grid "
            f"edges (a curve ends inside the window, or crosses a cell edge nearly tangentially: "
            f"change resolution=)", {"first": (float(xs[j]), float(ys[i]))})
    free = ~crossed
    H = sp.coo_matrix((np.ones(int(free.sum())), (a[free], b[free])), shape=(N, N))
    _, lab = connected_components(H, directed=False)
    return pot.reshape(ny, nx), _first_order_labels(lab).reshape(ny, nx)


def _first_order_labels(lab):
    """Labels renumbered in order of first appearance (row-major from the bottom left)."""
    _, first = np.unique(lab, return_index=True)
    order = np.argsort(first)
    remap = np.empty_like(order)
    remap[order] = np.arange(order.size)
    return remap[lab]


def _equal_regions(cells):
    """Connected regions of cells with equal counts: labels and each region's count."""
    from scipy.sparse.csgraph import connected_components

    ny, nx = cells.shape
    idx = np.arange(nx * ny).reshape(ny, nx)
    a = np.concatenate([idx[:, :-1][cells[:, :-1] == cells[:, 1:]], idx[:-1, :][cells[:-1, :] == cells[1:, :]]])
    b = np.concatenate([idx[:, 1:][cells[:, :-1] == cells[:, 1:]], idx[1:, :][cells[:-1, :] == cells[1:, :]]])
    G = sp.coo_matrix((np.ones(a.size), (a, b)), shape=(nx * ny, nx * ny))
    _, lab = connected_components(G, directed=False)
    lab = _first_order_labels(lab)
    region = lab.reshape(ny, nx)
    counts = np.zeros(int(lab.max()) + 1, dtype=int)
    counts[lab] = cells.ravel()
    return region, tuple(int(c) for c in counts)


def _interior_points(region, xs, ys, which):
    """The centre of the most interior cell (farthest from the region's boundary) of each
    region in ``which``; a list indexed like ``which``."""
    from scipy.ndimage import distance_transform_edt

    pts = []
    for r in which:
        mask = region == r
        pad = np.pad(mask, 1, constant_values=False)
        dist = distance_transform_edt(pad)[1:-1, 1:-1]
        i, j = np.unravel_index(np.argmax(np.where(mask, dist, -1)), mask.shape)
        pts.append((xs[j], ys[i]))
    return pts


def _map(fn, tasks, executor, progress, what):
    """:func:`pinsym.parallel.progress_map` (one progress bar over the tasks, if asked)."""
    return progress_map(fn, tasks, executor, progress, what)


def _at(spec, xname, xv, yname, yv):
    L, pinned, c, tau_r, tau_p = spec
    p = {"c": c, "tau_r": tau_r, "tau_p": tau_p}
    p[xname] = xv
    p[yname] = yv
    return PinnedNetwork(L, pinned=pinned, **p)


def _count_task(task):
    """Executor task: the certified count right of the axis at one point."""
    from .spectrum import count_roots_right_of

    spec, xname, xv, yname, yv = task
    return int(count_roots_right_of(_at(spec, xname, xv, yname, yv), 0.0))


def _decay_task(task):
    """Executor task: ``(Re, certified)`` of the dominant root along one row of the decay
    grid.  The engine call at each point is independent of its neighbours: a warm start from
    the neighbour's root could save only the search, not the certificate next to the root,
    which is about 95 % of a certified dominant root on the paper's network (profiled at
    c = 4, tau_r = 0.1, tau_p = 0.35: 1.02 s of 1.09 s in the count's contour samples)."""
    from .spectrum import dominant_root

    spec, xname, xvs, yname, yv, verify = task
    out = []
    for xv in xvs:
        r = dominant_root(_at(spec, xname, xv, yname, yv), verify=None if verify else False)
        out.append((float(r.value.real), bool(r.certified)))
    return out


def __getattr__(name):
    home = MOVED.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(f"pinsym.charts.{name} is deprecated; use pinsym.{home}.{name}",
                  DeprecationWarning, stacklevel=2)
    return getattr(importlib.import_module(f"pinsym.{home}"), name)


#: Where each deprecated name of this module went.
MOVED = {name: "margins" for name in (
    "delay_margin", "solve_crossing", "Crossing", "DelayMargin", "PARAMETERS", "VERIFY_DELTA",
    "MAX_VERIFY_DELTA", "GROWTH", "BRACKET_RATIO", "UPPER_SCALE", "MAX_EVALUATIONS",
    "NEWTON_MAXIT")}
MOVED.update(stability_boundary="boundaries", StabilityBoundary="boundaries")
