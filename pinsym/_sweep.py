"""The frequency sweep of :func:`pinsym.margins.delay_margin` (``method="sweep"``) and
:func:`pinsym.margins.crossing_delays`: every delay at which a root sits on the imaginary axis,
from the eigenvalues of a reduced matrix along ``lam = j omega``, then root counts.

Private; see :func:`pinsym.margins.crossing_delays` for the algorithm.
"""

from __future__ import annotations

import numpy as np
import scipy.optimize as so

from . import _validate as _v
from ._crossing import Crossing, DelayMargin, kit_of, root_speed
from .errors import AssumptionError, ConvergenceError, ParameterError
from .spectrum import count_roots_right_of

__all__ = ["SWEEP_LOG", "SWEEP_PER_PERIOD", "CERTIFY_GAPS", "SWEEP_RTOL", "OPTIONS",
           "sweep_crossings", "sweep_margin", "frequency_grid"]

#: Points of the log-spaced part of the frequency sweep.
SWEEP_LOG = 1500
#: Points per period ``2 pi / tau`` of the linear part of the sweep (``tau`` the fixed delay > 0).
SWEEP_PER_PERIOD = 24
#: Relative distances from the margin at which stability / instability is certified (the
#: first at which the argument principle is not troubled by a root near the axis).
CERTIFY_GAPS = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
#: Default largest accepted relative half-width of the certified bracket.
SWEEP_RTOL = 1e-3
#: ``|scale * modulus - 1| <= ON_CIRCLE (1 + scale * largest modulus)``: a grid point on the
#: circle to rounding (an eigenvalue of the reduced matrix is accurate to about ``eps`` times its
#: norm); a sign change between two such points is taken as it is, not refined -- a modulus that
#: stays on ``1 / c`` over a band (two pins joined by a bridge at ``c = 2 / R``) gives hundreds.
ON_CIRCLE = 1e-13
#: Largest network whose transfer matrix :class:`Modes` takes from an eigen-decomposition.
MODES_MAX_N = 4000
#: Largest condition number of the eigenvector matrix :class:`Modes` accepts.
MODES_MAX_COND = 1e6
#: Complex entries of one chunk of :meth:`Modes.block` (bounds its memory to ~64 MB).
MODES_CHUNK = 4_000_000
#: The options of :func:`sweep_margin`.
OPTIONS = ("rtol", "n_log", "per_period")


def sweep_crossings(net, parameter="tau_p", n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """The crossings of :func:`pinsym.margins.crossing_delays` (arguments already checked)."""
    kit = kit_of(net)
    reduced = _Reduced(kit, parameter, net.pinned)
    ws = frequency_grid(kit, parameter, n_log, per_period)
    return reduced.crossings(ws, np.array([reduced.moduli(w) for w in ws]))


def frequency_grid(kit, parameter, n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """The frequencies of the sweep: ``n_log`` log-spaced up to the band edge
    ``sqrt(c**2 + 2 c max L_ii)`` (every crossing lies below it) and, when the other delay
    ``tau > 0``, ``per_period`` points per period ``2 pi / tau``."""
    c = float(kit.c)
    w_max = np.sqrt(c * c + 2 * c * kit.k.max()) * (1 + 1e-9) + 1e-12
    w_min = w_max * 1e-9
    fixed = kit.tau_r if parameter == "tau_p" else kit.tau_p
    grid = [np.geomspace(w_min, w_max, int(n_log))]
    if fixed > 0:
        grid.append(np.linspace(w_min, w_max, int(np.ceil(w_max * fixed / (2 * np.pi) * per_period)) + 2))
    return np.unique(np.concatenate(grid))


def sweep_margin(net, parameter, *, rtol=SWEEP_RTOL, n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """The first crossing of the sweep, confirmed by the engine's root counts (``net`` and
    ``parameter`` already checked)."""
    rtol = _v.real("rtol", rtol)
    if not 0 < rtol < 1e-2:
        raise ParameterError(f"rtol: expected a number in (0, 1e-2), got {rtol!r}")
    n_log = _v.integer("n_log", n_log, minimum=2)
    per_period = _v.integer("per_period", per_period, minimum=1)
    calls = [0]

    def stable(t):
        calls[0] += 1
        return count_roots_right_of(net.replace(**{parameter: float(t)}), 0.0) == 0

    if not stable(0.0):
        raise AssumptionError(f"delay_margin(method='sweep'): the network is not stable at "
                              f"{parameter} = 0 (hypothesis (H) fails?)")
    cands = sweep_crossings(net, parameter, n_log, per_period)
    if not cands:
        raise ConvergenceError("delay_margin(method='sweep'): the frequency sweep found no crossing", {})
    x = cands[0]
    if not stable(0.5 * x.tau):
        raise ConvergenceError("delay_margin(method='sweep'): the engine finds the network unstable "
                               "below the first crossing of the sweep",
                               {parameter: 0.5 * x.tau, "sweep_first_crossing": x.tau})
    for gap in CERTIFY_GAPS:
        try:
            ok = stable(x.tau * (1 - gap)) and not stable(x.tau * (1 + gap))
        except ConvergenceError:        # a root within rounding of the imaginary axis
            continue
        if ok:
            break
    else:
        raise ConvergenceError("delay_margin(method='sweep'): the engine does not confirm the "
                               "sweep's first crossing", {parameter: x.tau, "omega": x.omega})
    if gap > rtol:
        raise ConvergenceError(f"delay_margin(method='sweep'): the certified bracket has relative "
                               f"width {gap:.1e} > rtol = {rtol:.1e}",
                               {"bracket": (x.tau * (1 - gap), x.tau * (1 + gap))})
    return DelayMargin.from_crossing(x, gap, calls[0], "sweep+count")


class _Reduced:
    """The reduced matrix along ``lam = j omega``: ``j omega`` is a root at delay ``tau`` iff
    ``-1 / (sigma s g) = e^{-j omega tau}`` for an eigenvalue ``g`` of it.

    ``tau_p``: ``G = [M(w)^{-1}]_PP`` with ``M(w) = Delta(j w)`` without the pinning term
    (``s = c``, ``sigma = 1``); ``tau_r``: ``N(w)^{-1} A`` with ``N(w) = Delta(j w)`` without the
    transmission term, a diagonal (``s = 1``, ``sigma = -1``).
    """

    def __init__(self, kit, parameter, pinned, modes=None):
        self.kit, self.parameter = kit, parameter
        self.P = list(pinned)
        self.modes = modes if parameter == "tau_p" else None
        if parameter == "tau_p":
            self.scale, self.sigma = kit.c, 1
            self.E = np.zeros((kit.n, len(self.P)))
            self.E[self.P, np.arange(len(self.P))] = 1.0
        else:
            self.scale, self.sigma = 1.0, -1
            self.A = kit.A_dense()

    def matrix(self, w):
        lam = 1j * w
        if self.modes is not None:
            return self.modes.block_at(w, self.P)
        if self.parameter == "tau_p":
            return self.kit.factor(lam, ep=0.0).solve(self.E)[self.P, :]
        diag = lam + self.kit.k + self.kit.c * self.kit.d * np.exp(-lam * self.kit.tau_p)
        return self.A / diag[:, None]

    def eigenvalues(self, w):
        return np.linalg.eigvals(self.matrix(w))

    def moduli(self, w):
        return np.sort(np.abs(self.eigenvalues(w)))[::-1]

    def delay(self, w):
        """The smallest delay ``> 0`` of the crossing at frequency ``w`` (a zero of moduli)."""
        g = self.eigenvalues(w)
        off = np.abs(self.scale * np.abs(g) - 1)
        # every eigenvalue on the circle at this frequency, not only the nearest: eigenvalues of
        # equal modulus and other phases (a ring's +-2 / delta) cross at once, and the smallest
        # delay is the one of the least phase (argmin alone picked one of a tie by rounding)
        on = g[off <= off.min() + 1e-9 * (1.0 + self.scale * np.abs(g).max())]
        phase = np.mod(-np.angle(-1 / (self.sigma * self.scale * on)), 2 * np.pi)
        return float(phase.min() / w)

    def crossings(self, ws, mods, first=False, vectors=True):
        """The crossings at the sign changes of ``scale * mods - 1`` on the grid ``ws``
        (``mods[i]`` the sorted moduli at ``ws[i]``), each refined by Brent's method; sorted
        by delay.  ``first=True``: only the crossing of smallest delay (one null-vector
        computation instead of one per crossing); ``[]`` if there is none.
        ``vectors=False``: ``(tau, omega, iterations)`` triples instead of :class:`Crossing`
        records (no null vectors: no factorisation of ``Delta``)."""
        s = self.scale
        found = []
        for j in range(mods.shape[1]):
            f = s * mods[:, j] - 1
            g = lambda x: s * self.moduli(x)[j] - 1  # noqa: E731
            for i in np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1])):
                tol = ON_CIRCLE * (1.0 + s * max(mods[i, 0], mods[i + 1, 0]))
                if max(abs(f[i]), abs(f[i + 1])) <= tol:
                    # the modulus is 1 / scale to rounding at both ends (a band of frequencies
                    # where it stays on the circle): the grid point is the crossing
                    w = ws[i] if abs(f[i]) <= abs(f[i + 1]) else ws[i + 1]
                    found.append((self.delay(w), w, 0))
                    continue
                if np.sign(g(ws[i])) == np.sign(g(ws[i + 1])):
                    continue        # a sign change of the grid's rounding only (a tangency)
                w, info = so.brentq(g, ws[i], ws[i + 1], xtol=1e-15, rtol=1e-14, full_output=True)
                found.append((self.delay(w), w, info.iterations))
        found.sort()
        if first:
            found = found[:1]
        if not vectors:
            return found
        return [_crossing_at(self.kit, self.parameter, self, w, it) for _, w, it in found]


class Modes:
    """The transfer matrix ``M(w)^{-1}`` of the unpinned network without transmission delay
    from one eigen-decomposition: ``M(w) = j w I + L = V diag(j w + theta) V^{-1}``, so
    ``[M(w)^{-1}]_ab = sum_k V_ak (V^{-1})_kb / (j w + theta_k)``.  A block ``[M^{-1}]_SS`` on
    a whole frequency grid then costs ``|S|^2 n`` per frequency instead of a factorisation,
    and the diagonal (every node as the single pinned node) ``n^2``.

    :meth:`of` gives ``None`` where this does not apply: ``tau_r > 0``, or an eigenvector
    matrix of condition number above :data:`MODES_MAX_COND` (a defective ``L``).
    """

    def __init__(self, theta, V, Vi, symmetric=False):
        self.theta, self.V, self.Vi = theta, V, Vi
        self.n = V.shape[0]
        #: ``L`` symmetric (``theta`` real ``>= 0``, ``V`` orthogonal): every eigenvalue of a
        #: block ``[M(w)^{-1}]_SS`` then lies in the closed fourth quadrant (see
        #: :func:`pinsym.design` on the lowest useful frequency)
        self.symmetric = symmetric

    @classmethod
    def of(cls, kit):
        if kit.tau_r != 0 or kit.n > MODES_MAX_N:
            return None
        A = kit.A_dense()
        L = np.diag(kit.k) - A
        if np.array_equal(L, L.T):
            theta, V = np.linalg.eigh(L)
            return cls(theta.astype(complex), V, V.T, symmetric=True)
        theta, V = np.linalg.eig(L)
        cond = np.linalg.cond(V)
        if not np.isfinite(cond) or cond > MODES_MAX_COND:
            return None
        return cls(theta, V, np.linalg.inv(V))

    def _resolvent(self, ws):
        return 1.0 / (1j * np.asarray(ws, dtype=float)[:, None] + self.theta[None, :])

    def block(self, ws, S):
        """``[M(w)^{-1}]_SS`` for every ``w`` in ``ws``: shape ``(len(ws), |S|, |S|)``."""
        S = list(S)
        VS, ViS = self.V[S, :], self.Vi[:, S]
        out = np.empty((len(ws), len(S), len(S)), dtype=complex)
        step = max(1, MODES_CHUNK // max(1, len(S) * self.n))
        for a in range(0, len(ws), step):
            R = self._resolvent(ws[a:a + step])
            out[a:a + step] = (VS[None, :, :] * R[:, None, :]) @ ViS
        return out

    def block_at(self, w, S):
        return self.block(np.array([w]), S)[0]

    def bordered(self, R, S, GSS, j, gjj):
        """``[M(w)^{-1}]`` on ``S + [j]`` for every frequency of the resolvent ``R``
        (:meth:`resolvent`), from the block ``GSS`` on ``S`` and the diagonal entries ``gjj``
        of ``j``: two products of ``|S| n`` per frequency instead of ``|S|^2 n``."""
        S = list(S)
        m = len(S)
        out = np.empty((R.shape[0], m + 1, m + 1), dtype=complex)
        out[:, :m, :m] = GSS
        out[:, :m, m] = R @ (self.Vi[:, j][:, None] * self.V[S, :].T)
        out[:, m, :m] = R @ (self.V[j, :][:, None] * self.Vi[:, S])
        out[:, m, m] = gjj
        return out

    def resolvent(self, ws):
        """``1 / (j w + theta_k)`` on the grid ``ws``: shape ``(len(ws), n)``."""
        return self._resolvent(ws)

    def diagonal(self, ws):
        """``[M(w)^{-1}]_ii`` for every ``w`` in ``ws`` and every node ``i``: ``(len(ws), n)``."""
        P = (self.V * self.Vi.T).T              # P[k, i] = V_ik (V^{-1})_ki
        return self._resolvent(ws) @ P


def _crossing_at(kit, parameter, reduced, w, iterations):
    """The :class:`Crossing` at frequency ``w``, with null vectors, speed and backward error."""
    tau = reduced.delay(w)
    k = kit.with_delay(parameter, tau)
    lam = 1j * w
    v, wl = k.null_vectors(lam, refine=2)
    speed = root_speed(k, parameter, lam, v, wl)
    return Crossing(omega=float(w), tau=tau, speed=float(speed.real),
                    residual=k.backward_error(lam, v), iterations=int(iterations),
                    parameter=parameter, v=v, w=wl)
