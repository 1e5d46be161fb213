"""Stability charts: exact delay margins and stability boundaries.

=================================  ==========================================================
:func:`delay_margin`               the smallest delay (``tau_p`` or ``tau_r``) at which the
                                   network stops being asymptotically stable, with the
                                   crossing frequency
:func:`stability_boundary`         the curve ``tau*(c)`` of :func:`delay_margin` over many
                                   networks, by continuation, optionally over an Executor
:func:`solve_crossing`             Newton on ``(omega, tau)`` for ``det Delta(j omega; tau) = 0``
=================================  ==========================================================

Nothing here uses :mod:`pinsym.criteria`: a margin is found by marching the delay from 0
with the certified root count of :mod:`pinsym.spectrum` until the network is unstable, then
the crossing ``Delta(j omega; tau) v = 0`` is solved by Newton's method seeded from the
engine's dominant root, and the result is checked by the engine on both sides.  The
propositions of [1]_ can therefore be tested against it (see ``tests/test_charts.py``).

Examples
--------
One pinned node alone is ``y' = -c y(t - tau_p)``, which is stable iff ``c tau_p < pi/2``:

>>> import math
>>> from pinsym import PinnedNetwork
>>> m = delay_margin(PinnedNetwork([[0.0]], pinned=[0], c=2.0))
>>> round(m.value / (math.pi / 4), 12), round(m.omega, 12), m.status
(1.0, 2.0, 'crossing')

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import math
import numbers
import sys
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import ConvergenceError, ParameterError
from .model import PinnedNetwork
from .spectrum import count_roots_right_of, dominant_root, root_bound
from .parallel import map_tasks

__all__ = ["PARAMETERS", "Crossing", "DelayMargin", "StabilityBoundary", "solve_crossing",
           "delay_margin", "stability_boundary"]

#: The delays a margin can be taken in.
PARAMETERS = ("tau_p", "tau_r")
#: Relative offset of the two checks on either side of a crossing: ``tau (1 -+ VERIFY_DELTA)``.
VERIFY_DELTA = 1e-6
#: Largest offset tried when the root moves too slowly for the root count to separate it
#: from the imaginary axis at ``VERIFY_DELTA`` (very slow crossings, large delays).
MAX_VERIFY_DELTA = 1e-3
#: The root count needs the crossing root this far from the axis (relative to ``R``).
_AXIS_SEPARATION = 1e-8
#: Ratio by which the march multiplies the delay while the network is stable.
GROWTH = 2.0
#: The stable/unstable bracket is narrowed by bisection to this ratio before Newton is seeded.
BRACKET_RATIO = 1.05
#: Default ``upper`` is ``UPPER_SCALE / R`` with ``R`` the root bound at zero delay.
UPPER_SCALE = 1e4
#: Engine calls allowed to one :func:`delay_margin`.
MAX_EVALUATIONS = 80
#: Newton iterations allowed to :func:`solve_crossing`.
NEWTON_MAXIT = 60

_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Crossing:
    """A purely imaginary root ``j omega`` of ``det Delta(lam; tau) = 0``.

    Attributes
    ----------
    omega : float
        Crossing frequency, ``>= 0``.
    tau : float
        Delay (``tau_p`` or ``tau_r``, see ``parameter``) at which ``j omega`` is a root.
    speed : float
        ``d Re(lam) / d tau`` of the crossing root: ``> 0`` when it moves into the right
        half-plane as the delay grows (a transversal crossing).
    residual : float
        Normwise backward error of ``Delta(j omega; tau) v = 0`` (infinity norms), of order
        machine epsilon when converged.
    iterations : int
        Newton iterations.
    parameter : str
        ``"tau_p"`` or ``"tau_r"``.
    v, w : ndarray
        Right and left null vectors (unit 2-norm), reusable as starting vectors.
    """

    omega: float
    tau: float
    speed: float
    residual: float
    iterations: int
    parameter: str
    v: np.ndarray
    w: np.ndarray


@dataclass(frozen=True)
class DelayMargin:
    """An exact delay margin: the result of :func:`delay_margin` (march + Newton) and of
    :func:`pinsym.margins.exact_delay_margin` (frequency sweep + root counts).

    Attributes
    ----------
    value : float
        The margin ``tau*``: the network is asymptotically stable for delays just below it
        and has a root ``j omega`` at it.  ``0.0`` if unstable already at zero delay,
        ``inf`` if no loss of stability was found up to ``upper`` (see ``status``).
    omega : float
        Crossing frequency (``nan`` unless ``status == "crossing"``).
    bracket : tuple of float
        ``(lo, hi)`` at which the engine's certified root count found no root with
        ``Re > 0`` (``lo``) and at least one (``hi``); ``(value (1 - d), value (1 + d))``
        for a crossing, ``(upper, inf)`` when stable up to ``upper``, ``(0, 0)`` when
        unstable at zero.
    evaluations : int
        Engine calls (root counts and dominant roots).
    method : str
        ``"march+newton"`` (marching from 0), ``"continuation+newton"`` (seeded from a
        neighbouring point of :func:`stability_boundary`), ``"engine"`` (decided by the
        engine alone: unstable at zero or stable up to ``upper``), ``"sweep+count"``
        (:func:`pinsym.margins.exact_delay_margin`).
    status : str
        ``"crossing"``, ``"unstable_at_zero"`` or ``"stable_up_to_upper"``.
    parameter : str
        ``"tau_p"`` or ``"tau_r"``.
    speed : float
        ``d Re(lam) / d tau`` of the crossing root (``nan`` without a crossing).
    residual : float
        Backward error of the crossing (``nan`` without a crossing).
    iterations : int
        Newton iterations of the final solve.
    upper : float
        The largest delay that was (or would have been) examined.
    """

    value: float
    omega: float
    bracket: tuple
    evaluations: int
    method: str
    status: str
    parameter: str
    speed: float = math.nan
    residual: float = math.nan
    iterations: int = 0
    upper: float = math.inf

    @property
    def is_crossing(self):
        """Whether the margin is a crossing ``j omega`` (not 0 nor a lower bound)."""
        return self.status == "crossing"

    @property
    def gap(self):
        """Relative half-width of the certified bracket, ``(hi - lo) / (2 value)`` (NaN without
        a crossing): the engine counts no root right of the axis at ``value (1 - gap)`` and at
        least one at ``value (1 + gap)``."""
        if not self.is_crossing:
            return math.nan
        lo, hi = self.bracket
        return (hi - lo) / (2 * self.value)


@dataclass(frozen=True)
class StabilityBoundary:
    """Result of :func:`stability_boundary`.

    Attributes
    ----------
    cs : ndarray
        The abscissae, as given.
    values, omegas : ndarray
        ``tau*(c)`` and the crossing frequencies (``points[i].value`` and ``.omega``).
    points : tuple of DelayMargin
    parameter : str
    evaluations : int
        Engine calls in total.
    restarts : int
        Points where continuation failed its check (e.g. another root crossed first, a kink
        of the boundary) and the margin was recomputed by marching.
    """

    cs: np.ndarray
    values: np.ndarray
    omegas: np.ndarray
    points: tuple
    parameter: str
    evaluations: int
    restarts: int


# =============================================================================== public API
def solve_crossing(net, omega, tau, parameter="tau_p", *, v=None, w=None, maxit=NEWTON_MAXIT):
    """Newton's method on ``(omega, tau)`` for ``Delta(j omega; tau) v = 0``.

    Parameters
    ----------
    net : PinnedNetwork
        The network; its value of ``parameter`` is ignored (replaced by ``tau``).
    omega, tau : float
        Starting values (``tau > 0``).
    parameter : {"tau_p", "tau_r"}
        Which delay varies.
    v, w : array_like, optional
        Starting right and left vectors (default: fixed pseudo-random vectors).
    maxit : int
        Iteration limit.

    Returns
    -------
    Crossing

    Raises
    ------
    ParameterError
        For a bad ``parameter``, ``omega``, ``tau`` or ``maxit``.
    ConvergenceError
        If Newton does not converge, or leaves ``tau > 0``.

    Notes
    -----
    With ``lam = j omega``, ``M = Delta(lam; tau)``, ``M_lam = dDelta/dlam`` and
    ``M_tau = dDelta/dtau``, one step updates the null-vector estimates by a step of
    inverse iteration, ``v <- M^{-1} M_lam v``, ``w <- M^{-H} M_lam^H w`` (normalised), and
    then solves the two real equations of the linearised two-sided Rayleigh functional,
    ``w^H M v + d_omega w^H (j M_lam) v + d_tau w^H M_tau v = 0`` (real and imaginary
    parts), for the real steps ``d_omega, d_tau``.  This is nonlinear inverse iteration
    with the eigenvalue parameter confined to the imaginary axis and the delay freed; it
    converges quadratically to a simple crossing.  It stops when the relative step is
    below ``4 eps`` or stagnates at the rounding floor.  Only ``n x n`` LU factorisations of
    ``Delta`` are used (sparse when ``net.L`` is).

    Examples
    --------
    >>> import math
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0)        # y' = -y(t - tau)
    >>> x = solve_crossing(net, omega=0.8, tau=1.3)
    >>> round(x.omega, 14), round(x.tau - math.pi / 2, 14)
    (1.0, 0.0)
    >>> round(x.speed * (1 + math.pi ** 2 / 4), 12)     # Re dlam/dtau = Re 1 / (1 + j pi/2)
    1.0
    """
    _check_parameter(parameter)
    omega = _real("omega", omega)
    tau = _real("tau", tau, positive=True)
    if isinstance(maxit, bool) or not isinstance(maxit, numbers.Integral) or maxit < 1:
        raise ParameterError(f"maxit: expected an integer >= 1, got {maxit!r}")
    return _System(net, parameter).newton(omega, tau, v, w, int(maxit))


def delay_margin(net, parameter="tau_p", *, upper=None, start=None, delta=VERIFY_DELTA,
                 max_evaluations=MAX_EVALUATIONS):
    """The exact delay margin: the smallest delay at which ``net`` stops being asymptotically stable.

    The delay ``parameter`` (``tau_p`` by default, or ``tau_r``) varies from 0; the other
    parameters are those of ``net``.

    Parameters
    ----------
    net : PinnedNetwork
        With ``c > 0`` and hypothesis (H).  Its value of ``parameter`` is ignored.
    parameter : {"tau_p", "tau_r"}
    upper : float, optional
        Largest delay to examine.  Default ``UPPER_SCALE / R`` with ``R`` the a-priori root
        bound at zero delay (:func:`pinsym.spectrum.root_bound`); the root count at a delay
        ``tau`` costs ``O(R tau)`` factorisations.
    start : float, optional
        First delay of the march (default ``min(upper, 1 / (4 R))``).
    delta : float
        Relative offset of the final checks, ``tau* (1 -+ delta)`` (default 1e-6); increased
        tenfold, up to ``MAX_VERIFY_DELTA``, when the crossing root moves too slowly for the
        root count to tell it from the axis.
    max_evaluations : int
        Engine calls allowed before :class:`ConvergenceError`.

    Returns
    -------
    DelayMargin
        ``status`` is ``"crossing"`` (``value`` = the margin, ``omega`` = the crossing
        frequency), ``"unstable_at_zero"`` (``value = 0``) or ``"stable_up_to_upper"``
        (``value = inf``: no root reached the right half-plane on the march up to
        ``upper``; this is not a proof of stability for all delays).

    Raises
    ------
    ParameterError
        For a bad ``parameter``, ``upper``, ``start``, ``delta``, ``max_evaluations``, or
        ``c == 0``.
    HypothesisViolation
        If (H) fails: then ``lam = 0`` is a root for every delay.
    ConvergenceError
        If the crossing cannot be located within ``max_evaluations`` engine calls, or the
        final check fails (a root touching the axis without crossing).

    Notes
    -----
    *March.*  Stability at a delay is decided by the engine's certified root count,
    :func:`pinsym.spectrum.count_roots_right_of` (``0`` roots with ``Re > 0`` iff the
    dominant root has ``Re < 0``; a root on the axis raises and the delay is nudged).
    Starting at ``start`` the delay is multiplied by ``GROWTH = 2`` while the network is
    stable, which brackets the margin: ``lo`` stable, ``hi`` not.  Like any sampling of the
    delay axis, a window of instability narrower than a step could be stepped over.

    *Crossing.*  The bracket is bisected (geometric mean) to ``hi / lo <= BRACKET_RATIO``;
    the engine's dominant root ``lam_h`` at ``hi`` (in the right half-plane) seeds
    :func:`solve_crossing` through the first-order prediction ``tau_0 = hi - Re lam_h /
    Re(dlam/dtau)``.  A crossing in ``(lo, hi]`` is accepted after the certified count finds
    no root right of the axis at ``tau* (1 - delta)`` and at least one at
    ``tau* (1 + delta)``.  If another root is already unstable below it, ``hi`` moves to
    ``tau* (1 - delta)`` and the search repeats; if Newton fails or leaves the bracket, the
    bracket is bisected once more.  At ``lam = 0``, ``Delta = L + c D`` does not depend on the
    delays and is nonsingular under (H), so every crossing has ``omega > 0``.

    Examples
    --------
    >>> import math
    >>> from pinsym import PinnedNetwork
    >>> m = delay_margin(PinnedNetwork([[0.0]], pinned=[0], c=4.0))
    >>> abs(m.value - math.pi / 8) < 1e-14, m.bracket[0] < m.value < m.bracket[1]
    (True, True)

    With ``tau_p = 0``, Proposition 1's proof shows stability for every ``tau_r``:

    >>> import networkx as nx
    >>> net = PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0], c=1.0)
    >>> m = delay_margin(net, "tau_r", upper=50.0)
    >>> m.value, m.status, m.bracket
    (inf, 'stable_up_to_upper', (50.0, inf))
    """
    _check_net(net)
    _check_parameter(parameter)
    delta = _real("delta", delta, positive=True)
    if delta > MAX_VERIFY_DELTA:
        raise ParameterError(f"delta: expected a relative offset <= {MAX_VERIFY_DELTA}, got {delta!r}")
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, numbers.Integral) \
            or max_evaluations < 3:
        raise ParameterError(f"max_evaluations: expected an integer >= 3, got {max_evaluations!r}")
    net0 = net.replace(**{parameter: 0.0})
    R = root_bound(net0)
    if upper is None:
        upper = UPPER_SCALE / R
    upper = _real("upper", upper, positive=True)
    if start is None:
        start = min(upper, 0.25 / R)
    start = _real("start", start, positive=True)
    if start > upper:
        raise ParameterError(f"start: expected start <= upper = {upper!r}, got {start!r}")
    return _March(net, parameter, upper, delta, int(max_evaluations)).run(start)


def stability_boundary(make_net, cs, parameter="tau_p", executor=None, progress=False, *,
                       upper=None, delta=VERIFY_DELTA):
    """The exact stability boundary ``tau*(c)``: :func:`delay_margin` of ``make_net(c)`` for every ``c``.

    Parameters
    ----------
    make_net : callable
        ``make_net(c) -> PinnedNetwork``.  Called in this process only (it need not pickle).
    cs : array_like, 1-D
        Abscissae, finite, in the order of the continuation (sorted, preferably, and starting
        where the margin is cheap to find: where it is small).
    parameter : {"tau_p", "tau_r"}
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Runs the engine checks of the points (``map`` over plain data: the Laplacian, pinned
        set, ``c``, delays), through :func:`pinsym.sweeps.map_tasks`.  Default ``None``: a
        spawn-context process pool when the checks are enough work to pay for its start-up
        (:data:`pinsym.sweeps.POOL_STARTUP_SECONDS`), else this process; ``"serial"``: this
        process; ``"processes"``: the pool.  A process pool or
        ``dask.distributed.Client.get_executor()`` works too.  The result does not depend on
        the executor.
    progress : bool
        Print one line per round to ``sys.stderr``.
    upper, delta
        As in :func:`delay_margin`, for the points that are computed by marching.

    Returns
    -------
    StabilityBoundary

    Raises
    ------
    ParameterError
        If ``cs`` is not a non-empty 1-D array of finite numbers, ``make_net`` does not
        return a PinnedNetwork, or a point's parameters are invalid.
    HypothesisViolation, ConvergenceError
        As in :func:`delay_margin`.

    Notes
    -----
    The first point is computed by :func:`delay_margin`.  Each next point is found by
    :func:`solve_crossing` alone, seeded with the secant prediction (in ``log tau``,
    ``log omega``) from the previous two points and their null vectors: a few
    ``n x n`` factorisations.  Then every continued point is checked as in
    :func:`delay_margin` -- no root right of the axis at ``tau* (1 - delta)``, at least one at
    ``tau* (1 + delta)`` -- these checks are independent and go to ``executor``.  At the
    first point that fails (where another root crosses first: a kink of the boundary) the
    margin is recomputed by marching and the continuation restarts from it.  The result
    equals point-by-point :func:`delay_margin` to Newton's rounding floor.

    Examples
    --------
    >>> import numpy as np
    >>> from pinsym import PinnedNetwork
    >>> b = stability_boundary(lambda c: PinnedNetwork([[0.0]], pinned=[0], c=c), [1.0, 2.0, 4.0])
    >>> np.allclose(b.values, np.pi / (2 * b.cs), rtol=1e-13), b.restarts
    (True, 0)
    """
    if not callable(make_net):
        raise ParameterError(f"make_net: expected a callable c -> PinnedNetwork, got {make_net!r}")
    _check_parameter(parameter)
    try:
        xs = np.array(cs, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"cs: expected a 1-D array of numbers, got {cs!r}") from None
    if xs.ndim != 1 or xs.size == 0 or not np.all(np.isfinite(xs)):
        raise ParameterError(f"cs: expected a non-empty 1-D array of finite numbers, got {cs!r}")
    nets = []
    for x in xs:
        net = make_net(float(x))
        if not isinstance(net, PinnedNetwork):
            raise ParameterError(f"make_net: returned {type(net).__name__} for c = {x!r}, "
                                 "expected a PinnedNetwork")
        _check_net(net)
        nets.append(net)
    opts = {"upper": upper, "delta": delta}
    pts = [None] * len(nets)
    crossings = [None] * len(nets)
    evaluations, restarts, start = 0, 0, 0
    while start < len(nets):
        # point `start` by marching, then continuation to the end
        first, xfirst = _margin_with_crossing(nets[start], parameter, opts)
        pts[start], crossings[start] = first, xfirst
        evaluations += first.evaluations
        todo = []
        for i in range(start + 1, len(nets)):
            prev = crossings[i - 1]
            if prev is None:            # no crossing to continue from: march
                pts[i], crossings[i] = _margin_with_crossing(nets[i], parameter, opts)
                evaluations += pts[i].evaluations
                continue
            om, ta = _predict(xs, crossings, i)
            try:
                x = _System(nets[i], parameter).newton(om, ta, prev.v, prev.w, NEWTON_MAXIT)
            except ConvergenceError:
                x = None
            if x is None:
                pts[i], crossings[i] = _margin_with_crossing(nets[i], parameter, opts)
                evaluations += pts[i].evaluations
                continue
            crossings[i] = x
            pts[i] = None
            todo.append(i)
        checks = map_tasks(_verify_task, [(_spec(nets[i]), parameter, crossings[i].tau,
                                           crossings[i].speed, delta) for i in todo], executor)
        failed = None
        for i, (kb, ka, dl, ev) in zip(todo, checks):
            evaluations += ev
            if failed is None and (kb != 0 or ka == 0):
                failed = i
            if failed is None:
                x = crossings[i]
                pts[i] = DelayMargin(value=x.tau, omega=x.omega,
                                     bracket=(x.tau * (1 - dl), x.tau * (1 + dl)), evaluations=ev,
                                     method="continuation+newton", status="crossing",
                                     parameter=parameter, speed=x.speed, residual=x.residual,
                                     iterations=x.iterations, upper=first.upper)
        if progress:
            done = failed if failed is not None else len(nets)
            print(f"stability_boundary: points {start}..{done - 1} of {len(nets)} done"
                  + (f"; restart at c = {xs[failed]:.6g}" if failed is not None else ""),
                  file=sys.stderr, flush=True)
        if failed is None:
            break
        restarts += 1
        start = failed
    return StabilityBoundary(cs=xs, values=np.array([p.value for p in pts]),
                             omegas=np.array([p.omega for p in pts]), points=tuple(pts),
                             parameter=parameter, evaluations=int(evaluations),
                             restarts=restarts)


# =============================================================================== internals
class _System:
    """``Delta(lam; tau)`` and its derivatives for one network, ``tau`` the varying delay."""

    def __init__(self, net, parameter):
        self.parameter = parameter
        self.n = net.n
        self.k = np.asarray(net.degrees, dtype=float)
        self.d = np.asarray(net.pinned_mask, dtype=float)
        self.c = float(net.c)
        self.tau_r, self.tau_p = float(net.tau_r), float(net.tau_p)
        self.sparse = net.is_sparse
        if self.sparse:
            self.A = sp.csr_matrix(net.A, dtype=float)
            self.AT = self.A.T.tocsr()
            self.normA = float(abs(self.A).sum(axis=1).max()) if self.A.nnz else 0.0
        else:
            self.A = np.asarray(net.A, dtype=float)
            self.AT = self.A.T
            self.normA = float(np.abs(self.A).sum(axis=1).max())
        self.normK = float(self.k.max())

    def delays(self, tau):
        return (tau, self.tau_p) if self.parameter == "tau_r" else (self.tau_r, tau)

    def matrix(self, lam, tau):
        tr, tp = self.delays(tau)
        er, ep = np.exp(-lam * tr), np.exp(-lam * tp)
        diag = lam + self.k + self.c * self.d * ep
        if self.sparse:
            return (sp.diags(diag) - er * self.A).tocsc()
        M = (-er) * self.A.astype(complex)
        M[np.diag_indices(self.n)] += diag
        return M

    def factor(self, M):
        """LU of ``M``; ``None`` if exactly singular."""
        if self.sparse:
            try:
                f = spla.splu(M)
            except RuntimeError:
                return None
            return f.solve, lambda b: f.solve(b, trans="H")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")      # an exactly singular Delta is reported below
            lu, piv = sla.lu_factor(M, check_finite=False)
        if not np.all(np.diagonal(lu) != 0):
            return None
        return (lambda b: sla.lu_solve((lu, piv), b, check_finite=False),
                lambda b: sla.lu_solve((lu, piv), b, trans=2, check_finite=False))

    def d_lam(self, lam, tau, x, adjoint=False):
        """``M_lam x`` (or ``M_lam^H x``), ``M_lam = I + tau_r A e^{-lam tau_r} - c tau_p D e^{-lam tau_p}``."""
        tr, tp = self.delays(tau)
        er, ep = np.exp(-lam * tr), np.exp(-lam * tp)
        if adjoint:
            return x + np.conj(tr * er) * (self.AT @ x) - np.conj(self.c * tp * ep) * (self.d * x)
        return x + tr * er * (self.A @ x) - self.c * tp * ep * (self.d * x)

    def d_tau(self, lam, tau, x):
        """``M_tau x``: ``-c lam e^{-lam tau_p} D x`` (tau_p) or ``lam e^{-lam tau_r} A x`` (tau_r)."""
        tr, tp = self.delays(tau)
        if self.parameter == "tau_p":
            return -self.c * lam * np.exp(-lam * tp) * (self.d * x)
        return lam * np.exp(-lam * tr) * (self.A @ x)

    def residual(self, lam, tau, M, v):
        tr, tp = self.delays(tau)
        scale = (abs(lam) + self.normK + abs(np.exp(-lam * tr)) * self.normA
                 + self.c * abs(np.exp(-lam * tp)) * float(self.d.max(initial=0.0)))
        return float(np.abs(M @ v).max() / (scale * np.abs(v).max()))

    def null_vectors(self, lam, tau, iters=3):
        """Right and left null vectors of ``Delta(lam; tau)`` at (near) a root, by inverse iteration."""
        v, w = _start_vectors(self.n)
        M = self.matrix(lam, tau)
        F = self.factor(M)
        if F is None:
            return self._exact_null(M)
        solve, solve_h = F
        for _ in range(iters):
            v = _unit(solve(v))
            w = _unit(solve_h(w))
        return v, w

    def _exact_null(self, M):
        Md = M.toarray() if sp.issparse(M) else M
        v = sla.null_space(Md)[:, 0].astype(complex)
        w = sla.null_space(Md.conj().T)[:, 0].astype(complex)
        return v, w

    def speed(self, lam, tau, v, w):
        """``dlam/dtau = -(w^H M_tau v) / (w^H M_lam v)`` of a simple root."""
        den = np.vdot(w, self.d_lam(lam, tau, v))
        if den == 0:
            return complex(np.nan, np.nan)
        return complex(-np.vdot(w, self.d_tau(lam, tau, v)) / den)

    def newton(self, omega, tau, v, w, maxit):
        if v is None or w is None:
            v0, w0 = _start_vectors(self.n)
            v = v0 if v is None else v
            w = w0 if w is None else w
        v = _unit(np.asarray(v, dtype=complex))
        w = _unit(np.asarray(w, dtype=complex))
        if v.shape != (self.n,) or w.shape != (self.n,):
            raise ParameterError(f"v, w: expected vectors of length {self.n}")
        prev = np.inf
        small = 0
        for it in range(1, maxit + 1):
            lam = 1j * omega
            M = self.matrix(lam, tau)
            F = self.factor(M)
            if F is None:           # Delta exactly singular: on the root
                v, w = self._exact_null(M)
                break
            solve, solve_h = F
            x = solve(self.d_lam(lam, tau, v))
            y = solve_h(self.d_lam(lam, tau, w, adjoint=True))
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                break
            v, w = _unit(x), _unit(y)
            r = np.vdot(w, M @ v)
            g_om = np.vdot(w, 1j * self.d_lam(lam, tau, v))
            g_tau = np.vdot(w, self.d_tau(lam, tau, v))
            J = np.array([[g_om.real, g_tau.real], [g_om.imag, g_tau.imag]])
            rhs = -np.array([r.real, r.imag])
            det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
            if not np.isfinite(det) or abs(det) <= 1e3 * _EPS * (np.abs(J).max() ** 2):
                raise ConvergenceError("solve_crossing: singular Newton system (the root does not "
                                       "depend on the delay, or is multiple)",
                                       {"omega": omega, "tau": tau, "iteration": it})
            d_om, d_tau = np.linalg.solve(J, rhs)
            omega, tau = omega + d_om, tau + d_tau
            if not (np.isfinite(omega) and np.isfinite(tau)) or tau <= 0:
                raise ConvergenceError(f"solve_crossing: Newton left tau > 0 (tau = {tau!r})",
                                       {"omega": omega, "tau": tau, "iteration": it})
            step = max(abs(d_om) / max(1.0, abs(omega)), abs(d_tau) / max(1.0, tau))
            if step <= 4 * _EPS:
                break
            if step < 1e-9 and step > 0.5 * prev:      # stagnation at the rounding floor
                small += 1
                if small >= 2:
                    break
            prev = step
        else:
            raise ConvergenceError(f"solve_crossing: Newton did not converge in {maxit} iterations",
                                   {"omega": omega, "tau": tau, "last_step": prev})
        omega = abs(float(omega))
        lam = 1j * omega
        M = self.matrix(lam, tau)
        if omega != 0 and np.vdot(w, self.d_lam(lam, tau, v)) == 0:
            v, w = self.null_vectors(lam, tau)
        res = self.residual(lam, tau, M, v)
        sp_ = self.speed(lam, tau, v, w)
        if res > 1e-8:
            raise ConvergenceError(f"solve_crossing: converged to a point with backward error {res:.3g}",
                                   {"omega": omega, "tau": tau})
        return Crossing(omega=omega, tau=float(tau), speed=float(sp_.real), residual=res,
                        iterations=it, parameter=self.parameter, v=v, w=w)


class _March:
    """The search of :func:`delay_margin` for one network."""

    def __init__(self, net, parameter, upper, delta, max_evaluations):
        self.net, self.parameter = net, parameter
        self.upper, self.delta, self.max_ev = upper, delta, max_evaluations
        self.system = _System(net, parameter)
        self.R = root_bound(net.replace(**{parameter: 0.0}))
        self.evaluations = 0
        self.crossing = None

    def at(self, tau):
        return self.net.replace(**{self.parameter: float(tau)})

    def _spend(self, k=1):
        self.evaluations += k
        if self.evaluations > self.max_ev:
            raise ConvergenceError(f"delay_margin: no crossing located in {self.max_ev} engine calls",
                                   {"evaluations": self.evaluations, "parameter": self.parameter})

    def unstable(self, tau, nudge=True):
        """Whether some root has ``Re > 0`` at ``tau`` (certified count); nudges off the axis."""
        for attempt in range(4):
            self._spend()
            try:
                return count_roots_right_of(self.at(tau), 0.0) > 0
            except ConvergenceError:
                if not nudge:
                    raise
                tau = tau * (1 + 1e-7 * 10 ** attempt)
        raise ConvergenceError(f"delay_margin: a root stays on the imaginary axis near "
                               f"{self.parameter} = {tau!r}", {"tau": tau})

    def result(self, value, omega, bracket, method, status, x=None):
        return DelayMargin(value=float(value), omega=float(omega), bracket=tuple(map(float, bracket)),
                           evaluations=self.evaluations, method=method, status=status,
                           parameter=self.parameter,
                           speed=x.speed if x is not None else math.nan,
                           residual=x.residual if x is not None else math.nan,
                           iterations=x.iterations if x is not None else 0, upper=self.upper)

    def run(self, start):
        # zero delay: stable?
        self._spend()
        r0 = dominant_root(self.at(0.0))
        if r0.value.real >= -1e-12 * max(1.0, abs(r0.value)):
            return self.result(0.0, math.nan, (0.0, 0.0), "engine", "unstable_at_zero")
        lo, tau = 0.0, start
        while True:
            if self.unstable(tau):
                hi = tau
                break
            lo = tau
            if tau >= self.upper:
                return self.result(math.inf, math.nan, (self.upper, math.inf), "engine",
                                   "stable_up_to_upper")
            tau = min(self.upper, tau * GROWTH)
        force_bisect = False
        while True:
            if force_bisect or (lo == 0.0 and hi > 0) or hi / lo > BRACKET_RATIO:
                force_bisect = False
                mid = math.sqrt(lo * hi) if lo > 0 else 0.5 * hi
                if self.unstable(mid):
                    hi = mid
                else:
                    lo = mid
                if lo == 0.0 or hi / lo > BRACKET_RATIO:
                    continue
            x = self._newton_from(hi)
            if x is None or not (lo < x.tau <= hi * (1 + 1e-12)):
                force_bisect = True
                continue
            kb, ka, dl = self._verify(x)
            if kb == 0 and ka > 0:
                self.crossing = x
                return self.result(x.tau, x.omega, (x.tau * (1 - dl), x.tau * (1 + dl)),
                                   "march+newton", "crossing", x)
            if kb > 0:                  # another root is unstable already below this crossing
                hi = x.tau * (1 - dl)
                if hi <= lo:
                    raise ConvergenceError("delay_margin: inconsistent root counts",
                                           {"lo": lo, "hi": hi})
                continue
            raise ConvergenceError(f"delay_margin: the root j{x.omega:.6g} at {self.parameter} = "
                                   f"{x.tau:.10g} touches the axis without crossing",
                                   {"omega": x.omega, "tau": x.tau, "speed": x.speed})

    def _newton_from(self, hi):
        self._spend()
        r = dominant_root(self.at(hi))
        lam = complex(r.value.real, abs(r.value.imag))
        v, w = self.system.null_vectors(lam, hi)
        s = self.system.speed(lam, hi, v, w)
        tau0, om0 = hi, lam.imag
        if np.isfinite(s) and s.real > 0:
            tau0 = hi - lam.real / s.real
            om0 = lam.imag + s.imag * (tau0 - hi)
            if not (0 < tau0 <= hi):
                tau0, om0 = hi, lam.imag
        try:
            return self.system.newton(om0, tau0, v, w, NEWTON_MAXIT)
        except ConvergenceError:
            return None

    def _verify(self, x):
        kb, ka, dl, ev = _verify_counts(self.net, self.parameter, x.tau, x.speed, self.delta, self.R)
        self._spend(ev)
        return kb, ka, dl


def _verify_counts(net, parameter, tau, speed, delta, R):
    """Root counts right of the axis at ``tau (1 - d)`` and ``tau (1 + d)``; ``(kb, ka, d, calls)``.

    ``d`` starts at ``delta`` or at the offset that moves the crossing root
    ``_AXIS_SEPARATION * R`` off the axis (by its ``speed``), whichever is larger, and grows
    tenfold while the count cannot separate the root from the axis.
    """
    d = delta
    if np.isfinite(speed) and speed != 0:
        d = max(d, _AXIS_SEPARATION * R / (abs(speed) * tau))
    d = min(d, MAX_VERIFY_DELTA)
    calls = 0
    while True:
        try:
            calls += 1
            kb = count_roots_right_of(net.replace(**{parameter: tau * (1 - d)}), 0.0)
            calls += 1
            ka = count_roots_right_of(net.replace(**{parameter: tau * (1 + d)}), 0.0)
            return kb, ka, d, calls
        except ConvergenceError:
            if d >= MAX_VERIFY_DELTA:
                raise
            d = min(MAX_VERIFY_DELTA, 10 * d)


def _verify_task(args):
    """Executor task (plain data in and out): the checks of one continued point."""
    spec, parameter, tau, speed, delta = args
    net = _from_spec(spec)
    R = root_bound(net.replace(**{parameter: 0.0}))
    return _verify_counts(net, parameter, tau, speed, delta, R)


def _margin_with_crossing(net, parameter, opts):
    upper = opts["upper"]
    if upper is None:
        upper = UPPER_SCALE / root_bound(net.replace(**{parameter: 0.0}))
    upper = _real("upper", upper, positive=True)
    delta = _real("delta", opts["delta"], positive=True)
    R = root_bound(net.replace(**{parameter: 0.0}))
    m = _March(net, parameter, upper, delta, MAX_EVALUATIONS)
    res = m.run(min(upper, 0.25 / R))
    return res, m.crossing


def _predict(xs, crossings, i):
    """Secant prediction of ``(omega, tau)`` at ``xs[i]`` from the two previous crossings."""
    p1 = crossings[i - 1]
    p2 = crossings[i - 2] if i >= 2 else None
    if p2 is None or xs[i - 1] == xs[i - 2] or p1.omega <= 0 or p2.omega <= 0:
        return p1.omega, p1.tau
    t = (xs[i] - xs[i - 1]) / (xs[i - 1] - xs[i - 2])
    tau = math.exp(math.log(p1.tau) + t * (math.log(p1.tau) - math.log(p2.tau)))
    om = math.exp(math.log(p1.omega) + t * (math.log(p1.omega) - math.log(p2.omega)))
    return om, tau


def _spec(net):
    """Plain data of a network, for executor tasks."""
    L = net.L
    L = sp.csr_matrix(L) if net.is_sparse else np.array(L)
    return (L, tuple(int(i) for i in net.pinned), float(net.c), float(net.tau_r), float(net.tau_p))


def _from_spec(spec):
    L, pinned, c, tau_r, tau_p = spec
    return PinnedNetwork(L, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)


def _start_vectors(n):
    rng = np.random.default_rng(20240607)
    v = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    w = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    return _unit(v), _unit(w)


def _unit(x):
    nrm = np.linalg.norm(x)
    return x / nrm if nrm > 0 and np.isfinite(nrm) else x


def _check_parameter(parameter):
    if parameter not in PARAMETERS:
        raise ParameterError(f"parameter: expected one of {PARAMETERS}, got {parameter!r}")


def _check_net(net):
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    if net.c <= 0 and net.m > 0:
        raise ParameterError(f"c: the pinning strength must be > 0 for a delay margin, got {net.c!r}")
    net.check_H()


def _real(name, value, positive=False):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name}: expected a real number, got {value!r}")
    x = float(value)
    if math.isnan(x) or (positive and not (x > 0)) or (not positive and not math.isfinite(x)):
        raise ParameterError(f"{name}: expected a {'positive ' if positive else 'finite '}real number, "
                             f"got {value!r}")
    if positive and not math.isfinite(x):
        raise ParameterError(f"{name}: expected a finite positive real number, got {value!r}")
    return x
