"""Time integration of the pinned network and its largest Lyapunov exponent.

:func:`simulate` integrates eq. (pintransdelay) of the paper,

    x_i'(t) = sum_j A_ij (x_j(t - tau_r) - x_i(t)) - c d_i (x_i(t - tau_p) - s),

which in ``y = x - s`` is eq. (pintransdelayM), ``y' = -K y(t) + A y(t - tau_r) - c D y(t - tau_p)``,
by the classical fourth-order Runge--Kutta method of steps on a uniform grid, keeping only
the history window that the delays need.  :func:`lyapunov_exponent` estimates the largest
Lyapunov exponent by eq. (LE), which equals the real part of the dominant characteristic root.

Examples
--------
>>> import numpy as np
>>> from pinsym.model import PinnedNetwork
>>> one = PinnedNetwork(np.array([[0.0]]), pinned=[0], c=1.0, tau_p=1.0)   # y' = -y(t - 1)
>>> traj = simulate(one, t_end=2.0, dt=0.01, history=1.0)
>>> float(traj.x[-1, 0])              # closed form 1 - t + (t - 1)^2 / 2 at t = 2
-0.5
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ._repr import short_repr
from . import _validate as _v
from ._integrator import GRID_RTOL, History, Stepper
from .errors import ConvergenceError, ParameterError

__all__ = ["Trajectory", "LyapunovEstimate", "simulate", "lyapunov_exponent", "default_dt"]

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import ArrayLike

    from .model import PinnedNetwork


#: Largest number of output values (``len(t) * n``) that :func:`simulate` allocates.
MAX_OUTPUT_VALUES = 200_000_000

#: Largest number of steps that :func:`simulate` takes (checked before any work; at the
#: 6 10^4 steps per second measured for a 6-node ring this is about 6 minutes).
MAX_STEPS = 20_000_000


@dataclass(frozen=True, repr=False)
class Trajectory:
    """A simulated solution in the original coordinates.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Output times ``k * dt`` for the stored steps ``k`` (``t[0] == 0``).
    x : ndarray, shape (T, n)
        States ``x(t)``; the target value is ``s``, so ``x - s`` solves eq. (pintransdelayM).
    dt : float
        The step that was used.
    s : float
        The target value.
    """

    t: np.ndarray
    x: np.ndarray
    dt: float
    s: float

    @property
    def y(self):
        """The deviation ``x - s`` from the target (a new array)."""
        return self.x - self.s

    def norm(self):
        """Euclidean norm ``||x(t) - s||`` at every output time, shape (T,)."""
        return np.linalg.norm(self.x - self.s, axis=1)


@dataclass(frozen=True, repr=False)
class LyapunovEstimate:
    """The largest Lyapunov exponent of the model, eq. (LE).

    Attributes
    ----------
    value : float
        Estimate of ``Re lambda_1``: the mean log growth per unit time over the segments
        after the transient.
    stderr : float
        Standard error of ``value`` from batch means of the per-segment log growth.
    running : ndarray, shape (segments,)
        The running estimate of eq. (LE), ``sum_{k<=N} log(|eta_k| / |eta_{k-1}|) / (N tau_m)``.
    segments : int
        Number of segments integrated.
    converged : bool
        Whether ``stderr`` and ``drift`` are both at most ``atol + rtol * |value|``.
    segment_length : float
        Length of one segment, ``M * dt`` with ``M = round(tau_m / dt)``.
    dt : float
        The integration step.
    t_end : float
        Total simulated time, ``segments * segment_length``.
    transient : int
        Number of leading segments left out of ``value`` and ``stderr``.
    drift : float
        Difference of the mean growth rates of the last two quarters of the segments, a check
        that the transient is over.
    log_growth : ndarray, shape (segments,)
        ``log(|eta_k| / |eta_{k-1}|)`` for each segment.
    """

    value: float
    stderr: float
    running: np.ndarray
    segments: int
    converged: bool
    segment_length: float
    dt: float
    t_end: float
    transient: int
    drift: float
    log_growth: np.ndarray


# ---------------------------------------------------------------------- public functions
def default_dt(net: PinnedNetwork) -> float:
    """The default step of :func:`simulate` and :func:`lyapunov_exponent`.

    Parameters
    ----------
    net : PinnedNetwork

    Returns
    -------
    float
        ``h0 = min(0.1 / (max_i L_ii + c), tau_min / 10)``, with ``tau_min`` the smallest
        positive delay (terms that are absent are left out; ``h0 = 0.1`` if none is left),
        then decreased to the largest ``g / N`` (``N`` integer) below ``h0`` where ``g``
        is a common divisor of the positive delays, so that every delay is a whole number
        of steps.  If the two delays have no common divisor ``g >= h0 / 4`` (ratio not a
        fraction with denominator <= 1000), only ``tau_min`` is divided exactly.

    Raises
    ------
    ParameterError
        If ``net`` is not a :class:`~pinsym.model.PinnedNetwork`.

    Notes
    -----
    ``0.1 / (max L_ii + c)`` keeps ``h |lambda| <= 0.2`` for the instantaneous rates (the
    eigenvalues of ``K`` and of ``L + cD`` when delays vanish have modulus at most
    ``2 max L_ii + c``), well inside the RK4 stability interval (2.78) and with a local
    error ~ ``(h lambda)^5 / 120 < 3e-6`` relative per step; ``tau_min / 10`` resolves
    the delay-induced oscillations, whose frequencies near a stability boundary are of
    order ``pi / (2 tau)``.  A step that divides the delays puts every breakpoint of the
    solution on the grid, which keeps the method fourth-order (see :func:`simulate`).

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.cycle_graph(5), pinned=[0], c=1.0, tau_r=0.3, tau_p=0.7)
    >>> default_dt(net)        # h0 = min(0.1 / (2 + 1), 0.3 / 10) = 0.03; g = 0.1 divides both: 0.1 / 4
    0.025
    """
    _check_net(net)
    taus = [t for t in (net.tau_r, net.tau_p) if t > 0]
    rate = float(np.max(net.degrees)) + (net.c if net.m else 0.0)
    bounds = []
    if rate > 0:
        bounds.append(0.1 / rate)
    if taus:
        bounds.append(min(taus) / 10.0)
    h0 = min(bounds) if bounds else 0.1
    if not taus:
        return h0
    tmin, tmax = min(taus), max(taus)
    base = tmin
    if tmax != tmin:
        frac = Fraction(tmax / tmin).limit_denominator(1000)
        if abs(frac - tmax / tmin) <= GRID_RTOL * (tmax / tmin):
            g = tmin / frac.denominator      # tmin = q g, tmax = p g
            if g >= h0 / 4:
                base = g
    return base / math.ceil(base / h0 * (1 - GRID_RTOL))


def simulate(net: PinnedNetwork, t_end: float, dt: float | None = None,
             history: float | ArrayLike | Callable | None = None, s: float = 0.0,
             store_every: int = 1) -> Trajectory:
    """Integrate the pinned network with delays from a given history.

    Parameters
    ----------
    net : PinnedNetwork
        The network; ``L`` dense or scipy.sparse (then every product is a sparse matvec).
    t_end : float
        Final time, ``> 0``.  The integration takes ``N = ceil(t_end / dt)`` steps, so the
        last time is ``N * dt``, within one step of ``t_end`` (equal if ``dt`` divides it).
    dt : float, optional
        Step, ``0 < dt <= min`` of the positive delays.  Default :func:`default_dt`.
    history : float, array_like of shape (n,) or callable, optional
        The initial function ``x(t)`` on ``[-max(tau_r, tau_p), 0]``: a constant (scalar or
        one value per node) or a callable ``phi(t) -> (n,)``.  Default: the constant
        ``s + 1`` (every agent one unit away from the target).
    s : float
        Target value of the pinning controllers.
    store_every : int
        Keep every ``store_every``-th step (and always the first and the last).

    Returns
    -------
    Trajectory
        ``t`` of shape (T,) and ``x`` of shape (T, n).

    Raises
    ------
    ParameterError
        If ``t_end``, ``dt``, ``s`` or ``store_every`` is invalid, if ``dt`` exceeds a positive
        delay, if ``history`` (or a value it returns) has the wrong shape or is not finite,
        or if the output would exceed :data:`MAX_OUTPUT_VALUES` values or the integration
        :data:`MAX_STEPS` steps (both checked before any memory or work is spent).

    Notes
    -----
    *Method.*  With ``M0`` the undelayed part (``K``, plus ``-A`` if ``tau_r = 0`` and ``cD``
    if ``tau_p = 0``) the model reads ``y' = -M0 y + g(t)``, where the forcing ``g`` collects
    the delayed terms.  A step is classical RK4; its stages need ``g`` at ``t_k``,
    ``t_k + dt/2`` and ``t_k + dt``, i.e. ``y`` at ``t - tau``, which for ``dt <= tau`` lies in
    the stored past.  Those values come from the cubic Hermite interpolant of the stored
    ``y_j`` and ``y'_j`` on the grid interval that contains them (exactly ``y_j`` on the grid),
    and from ``history`` itself before ``t = 0``.  Because ``g`` on the next
    ``floor(tau_min / dt)`` steps depends only on stored values, it is computed for a whole
    block of steps at once (one matrix product with ``A``); with ``M0`` diagonal a step
    is then ``y <- P * y + F_k`` with the RK4 polynomial ``P`` of ``-dt M0``.  For
    ``tau_r = 0`` and a dense ``L`` (``n <= 1000``) the matrices of the RK4 step are
    precomputed; otherwise each stage is a matvec.  Only the window of ``y`` and ``y'``
    that the delays reach back to is kept: a buffer of about ``2 (max(tau) / dt + block) + 20``
    rows, shifted back to its start when full (amortised O(1) per step, and every delayed
    lookup a contiguous slice), so memory does not grow with ``t_end``; output is kept every
    ``store_every`` steps.

    *Order.*  RK4 has local error ``O(dt^5)`` if the stage forcings are accurate to
    ``O(dt^4)``.  The Hermite interpolant has error ``dt^4 max|y''''| / 384`` plus the
    propagated ``O(dt^4)`` errors of the stored ``y_j, y'_j``, so the global error is
    ``O(dt^4)`` as long as ``y`` is smooth on every step and on every interpolation
    interval.  The solution of a DDE is not smooth at the breakpoints ``t = 0`` (``y'``
    jumps), ``t = tau`` (``y''`` jumps), ``t = 2 tau``, ...; when ``dt`` divides the delays they
    are grid points and the order is 4 (verified in the tests: fitted order 4.0).  When it
    does not, the step across ``t = tau`` integrates a forcing with a kink, and the global
    error becomes ``O(dt^2)`` with a small constant (about ``dt^2 / 100`` times the jump of the
    forcing's slope at ``t = tau``; ``8e-5`` at ``dt = 0.1`` for ``y' = -y(t - 1)``),
    unless the history joins the solution smoothly at ``t = 0``, e.g. an exponential
    solution (then order 4 again, also verified).  :func:`default_dt` therefore divides the
    delays whenever it can.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    >>> traj = simulate(net, t_end=50.0, history=3.0, s=1.0, store_every=100)
    >>> traj.dt, traj.x.shape, float(traj.t[-1])       # default dt = tau_r / 10
    (0.01, (51, 6), 50.0)
    >>> bool(abs(traj.x[-1] - 1.0).max() < abs(traj.x[0] - 1.0).max())   # converges to s
    True
    """
    _check_net(net)
    t_end = _v.real("t_end", t_end, minimum=0, strict=True)
    s = _v.real("s", s)
    store_every = _v.integer("store_every", store_every, minimum=1)
    dt = _check_dt(net, dt)
    hist = History(history, net.n, s, default=1.0)
    nsteps = max(1, math.ceil(t_end / dt * (1 - GRID_RTOL)))
    if nsteps > MAX_STEPS:
        raise ParameterError(f"t_end: {t_end!r} takes {nsteps:.3g} steps of dt = {dt:g}, more than "
                             f"pinsym.simulate.MAX_STEPS = {MAX_STEPS:.3g}; shorten t_end, raise dt, or raise "
                             "MAX_STEPS")
    kept = nsteps // store_every + 1 + (nsteps % store_every != 0)  # (checked before anything is allocated)
    if kept * net.n > MAX_OUTPUT_VALUES:
        raise ParameterError(f"store_every: {store_every} keeps {kept} x {net.n} values (t_end = {t_end!r}, "
                             f"dt = {dt:g}), more than pinsym.simulate.MAX_OUTPUT_VALUES = {MAX_OUTPUT_VALUES}; "
                             f"increase store_every to at least {-(-nsteps * net.n // MAX_OUTPUT_VALUES) + 1}")
    keep = np.arange(0, nsteps + 1, store_every)
    if keep[-1] != nsteps:
        keep = np.append(keep, nsteps)
    xs = np.empty((keep.size, net.n))
    stepper = Stepper(net, dt, hist)
    xs[0] = stepper.external(stepper.y) + s
    pos = 1
    k = 0
    while k < nsteps:
        b = min(stepper.block, nsteps - k)
        Y = stepper.step(b)
        # stored steps in (k, k + b]
        hi = np.searchsorted(keep, k + b, side="right")
        sel = keep[pos:hi]
        if sel.size:
            xs[pos:hi] = stepper.external(Y[sel - k - 1])
            xs[pos:hi] += s
            pos = hi
        k += b
    t = keep * dt
    t.setflags(write=False)
    xs.setflags(write=False)
    return Trajectory(t=t, x=xs, dt=dt, s=s)


def lyapunov_exponent(net: PinnedNetwork, t_end: float | None = None, dt: float | None = None, *,
                      seed: int | np.random.Generator = 0, rtol: float = 1e-3, atol: float = 1e-4,
                      discard: float = 0.5, batches: int = 16, t_max: float | None = None,
                      max_steps: int = 2_000_000, strict: bool = True) -> LyapunovEstimate:
    """Largest Lyapunov exponent of the model, eq. (LE) of the paper.

    Parameters
    ----------
    net : PinnedNetwork
    t_end : float, optional
        Fixed simulated time.  Default ``None``: adaptive, starting from 400 segments and
        doubling the time until converged (or ``t_max`` is reached).
    dt : float, optional
        Step; default :func:`default_dt`.
    seed : int or numpy.random.Generator
        Seed of the random initial history ``phi(t) = v0 + (t / tau_m) v1`` with ``v0, v1``
        standard normal vectors, which excites every mode with probability one.
    rtol, atol : float
        Convergence when ``stderr`` and ``drift`` are both ``<= atol + rtol * |value|``.
    discard : float
        Fraction ``0 <= discard < 1`` of the leading segments treated as transient.
    batches : int
        Number of batches ``>= 2`` for the batch-means standard error.
    t_max : float, optional
        Largest simulated time of the adaptive mode; default ``max_steps * dt``.
    max_steps : int
        Cap on the number of steps of the adaptive mode (2e6 steps of an ``n = 100``
        network take about 20 s).
    strict : bool
        Raise :class:`ConvergenceError` if the estimate has not converged (default);
        with ``False`` return it with ``converged=False``.

    Returns
    -------
    LyapunovEstimate

    Raises
    ------
    ParameterError
        For an invalid ``t_end``, ``dt``, ``rtol``, ``atol``, ``discard``, ``batches``,
        ``t_max`` or ``max_steps``.
    ConvergenceError
        If ``strict`` and the estimate did not converge; ``diagnostics`` holds the estimate.

    Notes
    -----
    Eq. (LE) of [1]_: with ``tau_m = max(tau_r, tau_p)`` and segments
    ``eta_k(theta) = y(k tau_m + theta)``, ``theta in [0, tau_m]``,
    ``Re lambda_1 = lim (1 / (N tau_m)) sum_{k=1}^N log(|eta_k| / |eta_{k-1}|)``.  The function
    norm ``|eta_k|`` is the Euclidean norm of the solution sampled at the ``M = round(tau_m / dt)``
    grid points of the segment (the paper's "finite-dimensional vector"); when ``dt`` does not
    divide ``tau_m`` the segment is ``M dt`` long (the limit does not depend on the length).
    After each segment the whole stored history window is divided by ``|eta_k|``; the model
    is linear, so this only rescales the future, and neither underflow (stable networks)
    nor overflow (unstable ones) can occur.  Without delays (an ODE) a segment is
    ``1 / (max L_ii + c)`` long, over which the solution grows at most by ``e^2``.

    The running estimate of eq. (LE) carries an ``O(1 / N)`` transient bias, so ``value``
    is the mean of the per-segment log growth over the segments after the first
    ``discard`` fraction, divided by the segment length; ``stderr`` is the standard error
    of the means of ``batches`` consecutive batches of them, and ``drift`` the difference
    between the rates of the last two quarters.  A complex dominant pair makes the
    per-segment growth oscillate; the batch means then give a conservative error.  ``stderr``
    is a statistical error: a transient that has not quite died out biases ``value`` by an
    amount of the order of ``drift``, which the convergence test bounds by the same tolerance.
    (Checked against independently computed rightmost roots: on the paper's network,
    ``n = 97``, ``c = 0.1``, ``tau_r = tau_p = 0.1``, the default run stops after 40 time
    units with an error of ``4e-6``, while the running estimate of eq. (LE) itself is still
    off by a factor 3.5 at that time and by 5 % after 2000 time units.)

    References
    ----------
    .. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
       transmission and pinning delays", IEEE Trans. Automat. Control.

    Examples
    --------
    One pinned node alone, ``y' = -c y(t - tau)``: the exponent is ``Re W_0(-c tau) / tau``.

    >>> import numpy as np
    >>> from scipy.special import lambertw
    >>> from pinsym.model import PinnedNetwork
    >>> one = PinnedNetwork(np.array([[0.0]]), pinned=[0], c=1.0, tau_p=1.0)
    >>> est = lyapunov_exponent(one)
    >>> exact = lambertw(-1.0).real
    >>> bool(abs(est.value - exact) < 1e-3), est.converged
    (True, True)
    """
    _check_net(net)
    dt = _check_dt(net, dt)
    rtol = _v.real("rtol", rtol, minimum=0)
    atol = _v.real("atol", atol, minimum=0)
    if rtol == 0 and atol == 0:
        raise ParameterError("atol: rtol and atol cannot both be 0")
    discard = _v.real("discard", discard, minimum=0)
    if discard >= 1:
        raise ParameterError(f"discard: expected a fraction in [0, 1), got {discard!r}")
    batches = _v.integer("batches", batches, minimum=1)
    if batches < 2:
        raise ParameterError(f"batches: expected an integer >= 2, got {batches!r}")
    max_steps = _v.integer("max_steps", max_steps, minimum=1)

    tau_m = net.max_delay
    if tau_m == 0:
        rate = float(np.max(net.degrees)) + (net.c if net.m else 0.0)
        tau_m = 1.0 / rate if rate > 0 else 1.0
        tau_m = max(tau_m, dt)
    M = max(1, round(tau_m / dt))
    seg_len = M * dt
    if t_end is not None:
        t_end = _v.real("t_end", t_end, minimum=0, strict=True)
        targets = [max(1, math.ceil(t_end / seg_len * (1 - GRID_RTOL)))]
    else:
        t_max = max_steps * dt if t_max is None else _v.real("t_max", t_max, minimum=0, strict=True)
        cap = max(1, min(int(t_max / seg_len), max_steps // M))
        targets = []
        N = min(400, cap)
        while True:
            targets.append(N)
            if N >= cap:
                break
            N = min(2 * N, cap)

    rng = np.random.default_rng(seed)
    v0 = rng.standard_normal(net.n)
    v1 = rng.standard_normal(net.n)
    scale_t = net.max_delay if net.max_delay > 0 else 1.0

    def phi(t):
        return v0 + (t / scale_t) * v1

    hist = History(phi if net.max_delay > 0 else v0, net.n, 0.0, default=1.0)
    stepper = Stepper(net, dt, hist)
    # |eta_0|: the history sampled at the M grid points of (-tau_m, 0]
    if net.max_delay > 0:
        past = np.array([hist(-j * dt) for j in range(M)])
    else:
        past = np.repeat(v0[None, :], M, axis=0)
    norm_prev = float(np.linalg.norm(past))
    stepper.scale(1.0 / norm_prev)

    logs = []
    est = None
    for N in targets:
        while len(logs) < N:
            ss = 0.0
            done = 0
            while done < M:
                b = min(stepper.block, M - done)
                Y = stepper.step(b)
                ss += float(np.einsum("ij,ij->", Y, Y))
                done += b
            r = math.sqrt(ss)
            if not (r > 0 and math.isfinite(r)):
                raise ConvergenceError(
                    f"lyapunov_exponent: segment {len(logs) + 1} has norm {r!r}; the solution "
                    f"vanished or overflowed within one segment of length {seg_len:g}",
                    {"segments": len(logs), "norm": r, "segment_length": seg_len, "dt": dt})
            logs.append(math.log(r))
            stepper.scale(1.0 / r)
        est = _summarise(np.array(logs), seg_len, dt, discard, batches, rtol, atol)
        if est.converged:
            break
    if strict and not est.converged:
        raise ConvergenceError(
            f"lyapunov_exponent: not converged after {est.segments} segments (t = {est.t_end:g}): "
            f"value {est.value:.6g}, stderr {est.stderr:.3g}, drift {est.drift:.3g}, tolerance "
            f"{atol + rtol * abs(est.value):.3g}; pass a larger t_end/t_max or strict=False",
            {"value": est.value, "stderr": est.stderr, "drift": est.drift,
             "segments": est.segments, "t_end": est.t_end, "estimate": est})
    return est


def _summarise(logs, seg_len, dt, discard, batches, rtol, atol):
    N = logs.size
    running = np.cumsum(logs) / (seg_len * np.arange(1, N + 1))
    start = min(int(discard * N), N - 1)
    tail = logs[start:] / seg_len
    value = float(tail.mean())
    nb = min(batches, tail.size)
    if nb >= 2:
        means = np.array([chunk.mean() for chunk in np.array_split(tail, nb)])
        stderr = float(means.std(ddof=1) / math.sqrt(nb))
        q = tail.size // 2
        drift = float(abs(tail[q: q + (tail.size - q) // 2].mean() - tail[q + (tail.size - q) // 2:].mean())) \
            if tail.size >= 4 else math.inf
    else:
        stderr = drift = math.inf
    tol = atol + rtol * abs(value)
    converged = bool(stderr <= tol and drift <= tol)
    running.setflags(write=False)
    logs = logs.copy()
    logs.setflags(write=False)
    return LyapunovEstimate(value=value, stderr=stderr, running=running, segments=int(N),
                            converged=converged, segment_length=seg_len, dt=dt,
                            t_end=N * seg_len, transient=int(start), drift=drift, log_growth=logs)


# ---------------------------------------------------------------------- validation
def _check_net(net):
    from .model import PinnedNetwork

    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")


def _check_dt(net, dt):
    if dt is None:
        return default_dt(net)
    dt = _v.real("dt", dt, minimum=0, strict=True)
    taus = [t for t in (net.tau_r, net.tau_p) if t > 0]
    if taus and dt > min(taus) * (1 + GRID_RTOL):
        raise ParameterError(f"dt: {dt!r} exceeds the smallest positive delay {min(taus)!r}; the method "
                             f"of steps needs dt <= min(tau_r, tau_p) over the positive delays")
    return dt


# results print short: arrays by shape and range (pinsym._repr)
for _cls in (Trajectory, LyapunovEstimate):
    _cls.__repr__ = short_repr
del _cls
