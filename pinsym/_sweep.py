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
           "sweep_crossings", "sweep_margin"]

#: Points of the log-spaced part of the frequency sweep.
SWEEP_LOG = 1500
#: Points per period ``2 pi / tau`` of the linear part of the sweep (``tau`` the fixed delay > 0).
SWEEP_PER_PERIOD = 24
#: Relative distances from the margin at which stability / instability is certified (the
#: first at which the argument principle is not troubled by a root near the axis).
CERTIFY_GAPS = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
#: Default largest accepted relative half-width of the certified bracket.
SWEEP_RTOL = 1e-3
#: The options of :func:`sweep_margin`.
OPTIONS = ("rtol", "n_log", "per_period")


def sweep_crossings(net, parameter="tau_p", n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """The crossings of :func:`pinsym.margins.crossing_delays` (arguments already checked)."""
    kit = kit_of(net)
    reduced = _Reduced(kit, parameter, net.pinned)
    c = float(net.c)
    w_max = np.sqrt(c * c + 2 * c * kit.k.max()) * (1 + 1e-9) + 1e-12
    w_min = w_max * 1e-9
    fixed = kit.tau_r if parameter == "tau_p" else kit.tau_p
    grid = [np.geomspace(w_min, w_max, int(n_log))]
    if fixed > 0:
        grid.append(np.linspace(w_min, w_max, int(np.ceil(w_max * fixed / (2 * np.pi) * per_period)) + 2))
    ws = np.unique(np.concatenate(grid))
    mods = np.array([reduced.moduli(w) for w in ws])
    s = reduced.scale
    out = []
    for j in range(mods.shape[1]):
        f = s * mods[:, j] - 1
        for i in np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1])):
            w, info = so.brentq(lambda x: s * reduced.moduli(x)[j] - 1, ws[i], ws[i + 1],
                                xtol=1e-15, rtol=1e-14, full_output=True)
            out.append(_crossing_at(kit, parameter, reduced, w, info.iterations))
    return sorted(out, key=lambda x: x.tau)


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

    def __init__(self, kit, parameter, pinned):
        self.kit, self.parameter = kit, parameter
        self.P = list(pinned)
        if parameter == "tau_p":
            self.scale, self.sigma = kit.c, 1
            self.E = np.zeros((kit.n, len(self.P)))
            self.E[self.P, np.arange(len(self.P))] = 1.0
        else:
            self.scale, self.sigma = 1.0, -1
            self.A = kit.A_dense()

    def matrix(self, w):
        lam = 1j * w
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
        gk = g[np.argmin(np.abs(self.scale * np.abs(g) - 1))]
        phase = np.mod(-np.angle(-1 / (self.sigma * self.scale * gk)), 2 * np.pi)
        return float(phase / w)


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
