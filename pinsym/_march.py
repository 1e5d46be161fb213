"""The march of :func:`pinsym.margins.delay_margin` (``method="march"``): the delay grows from 0
with certified root counts until the network is unstable, the bracket is narrowed, and the
crossing is solved by Newton's method on ``(omega, tau)`` seeded from the engine's dominant root.
Without the certificate (``verify=False``, :class:`_Track`) the search's dominant root decides
stability and the crossing root is tracked (:func:`pinsym._crossing.track`).

Private; see :func:`pinsym.margins.delay_margin` for the algorithm and its guarantees.
"""

from __future__ import annotations

import math

import numpy as np

from . import _validate as _v
from ._crossing import (MAX_VERIFY_DELTA, TRACK_SHIFT, VERIFY_DELTA, DelayMargin, track_polish,
                        check_offset, kit_of, newton_from_root, track, verify_counts,
                        zero_delay_bound)
from .errors import ConvergenceError, ParameterError, PinsymError
from .spectrum import CertificateTooCostly, count_roots_right_of, dominant_root, rightmost_roots
from .spectrum.search import rightmost_from

__all__ = ["GROWTH", "TRACK_GROWTH", "PREDICT_ROOTS", "BRACKET_RATIO", "UPPER_SCALE", "MAX_EVALUATIONS", "OPTIONS",
           "march_margin"]

#: Ratio by which the march multiplies the delay while the network is stable.
GROWTH = 2.0
#: Ratio of the march without certificate (:class:`_Track`): a search costs several steps of
#: the tracking, so fewer delays searched and a longer tracking win (the benchmark network of
#: 10^5 nodes: searches at 0.622 and 1.244, 76 s and 84 s, the tracking 33 s, the check below
#: the crossing 48 s: 243 s; by 1.5, searches at 0.467, 0.700 and 1.050 (65 s, 96 s, 101 s;
#: a test beside them), the tracking 34 s, the check 49 s: 347 s)
TRACK_GROWTH = 2.0
#: Rightmost roots (the search's) whose crossings the certified march predicts at each stable
#: step (:meth:`_March.predicted`)
PREDICT_ROOTS = 4
#: The stable/unstable bracket is narrowed by bisection to this ratio before Newton is seeded.
BRACKET_RATIO = 1.05
#: Default ``upper`` is ``UPPER_SCALE / R`` with ``R`` the root bound at zero delay.
UPPER_SCALE = 1e4
#: Engine calls allowed to one march.
MAX_EVALUATIONS = 80
#: The options of :func:`march_margin`.
OPTIONS = ("upper", "start", "delta", "max_evaluations")


def march_margin(net, parameter, *, upper=None, start=None, delta=VERIFY_DELTA,
                 max_evaluations=MAX_EVALUATIONS, verify=True):
    """The margin by marching (``net`` and ``parameter`` already checked); a :class:`DelayMargin`
    whose ``crossing`` holds the null vectors, for continuation.  ``verify=False``: the march
    of :class:`_Track`, on the search alone."""
    delta = _v.real("delta", delta, minimum=0.0, strict=True)
    if delta > MAX_VERIFY_DELTA:
        raise ParameterError(f"delta: expected a relative offset <= {MAX_VERIFY_DELTA}, got {delta!r}")
    max_evaluations = _v.integer("max_evaluations", max_evaluations, minimum=3)
    kit = kit_of(net)
    R = zero_delay_bound(kit, parameter)
    upper = _v.real("upper", UPPER_SCALE / R if upper is None else upper, minimum=0.0, strict=True)
    given = start is not None
    start = _v.real("start", min(upper, 0.25 / R) if start is None else start, minimum=0.0,
                    strict=True)
    if start > upper:
        raise ParameterError(f"start: expected start <= upper = {upper!r}, got {start!r}")
    if not verify:
        return _Track(net, kit, parameter, R, upper, delta, max_evaluations).run(start, given)
    return _March(net, kit, parameter, R, upper, delta, max_evaluations).run(start)


def _complex(lam):
    """Whether the root ``lam`` is not real (to rounding)."""
    return abs(lam.imag) > 1e-9 * max(1.0, abs(lam))


class _March:
    """The search for one network: engine calls are counted against ``max_evaluations``."""

    certified = True

    def __init__(self, net, kit, parameter, R, upper, delta, max_evaluations):
        self.net, self.kit, self.parameter, self.R = net, kit, parameter, R
        self.upper, self.delta, self.max_ev = upper, delta, max_evaluations
        self.evaluations = 0

    def at(self, tau):
        return self.net.replace(**{self.parameter: float(tau)})

    def _spend(self, k=1):
        self.evaluations += k
        if self.evaluations > self.max_ev:
            raise ConvergenceError(f"delay_margin: no crossing located in {self.max_ev} engine calls",
                                   {"evaluations": self.evaluations, "parameter": self.parameter})

    def unstable(self, tau):
        """Whether some root has ``Re > 0`` at ``tau`` (certified count); nudges off the axis."""
        for attempt in range(4):
            self._spend()
            try:
                return count_roots_right_of(self.at(tau), 0.0) > 0
            except CertificateTooCostly:
                raise  # (not a root on the axis: no nudge helps)
            except ConvergenceError:
                tau = tau * (1 + 1e-7 * 10 ** attempt)
        raise ConvergenceError(f"delay_margin: a root stays on the imaginary axis near "
                               f"{self.parameter} = {tau!r}", {"tau": tau})

    def engine_result(self, value, bracket, status):
        return DelayMargin(value=float(value), omega=math.nan, bracket=tuple(map(float, bracket)),
                           evaluations=self.evaluations, method="engine", status=status,
                           parameter=self.parameter, upper=self.upper, certified=self.certified)

    def run(self, start):
        self._spend()
        r0 = dominant_root(self.at(0.0))
        if r0.value.real >= -1e-12 * max(1.0, abs(r0.value)):
            return self.engine_result(0.0, (0.0, 0.0), "unstable_at_zero")
        bracket = self.march(start)
        if bracket is None:
            return self.engine_result(math.inf, (self.upper, math.inf), "stable_up_to_upper")
        if isinstance(bracket, DelayMargin):
            return bracket
        return self.locate(*bracket)

    def march(self, tau):
        """``(lo, hi)``, stable at ``lo`` and not at ``hi``; ``None`` if stable up to ``upper``;
        or the margin of a crossing predicted between two steps (:meth:`predicted`)."""
        lo = 0.0
        while not self.unstable(tau):
            lo = tau
            if tau >= self.upper:
                return None
            nxt = min(self.upper, tau * GROWTH)
            m = self.predicted(tau, nxt)
            if m is not None:
                return m        # (a margin, or a bracket ending before nxt)
            tau = nxt
        return lo, tau

    def predicted(self, tau, nxt):
        """A crossing between the stable delay ``tau`` and the next step ``nxt``, predicted from
        the search's :data:`PREDICT_ROOTS` rightmost roots at ``tau``: each complex one is
        followed to the crossing of its branch (:func:`~pinsym._crossing.track`), and the first
        crossing in ``(tau, nxt]`` is checked by the certified counts on either side.  Returns
        its margin, or ``(tau, hi)`` when a root is unstable already below it, or None.  The
        step could pass over a window of instability that such a root opens (an 11-node
        network: unstable from 0.886 to about 1.3 only, sampled at 0.74 and 1.48)."""
        self._spend()
        try:
            roots = rightmost_roots(self.at(tau), PREDICT_ROOTS, verify=False)
        except PinsymError:
            return None
        crossings = []
        for r in roots:
            if r.value.imag > 0 and _complex(r.value):
                x = self.cross(r.value, tau)
                if x is not None and tau < x.tau <= nxt:
                    crossings.append(x)
        if not crossings:
            return None
        x = min(crossings, key=lambda c: c.tau)
        try:
            kb, ka, dl, ev = verify_counts(self.net, self.parameter, x.tau, x.speed, self.delta, self.R)
        except ConvergenceError:    # (a root on the axis there: the march goes on as before)
            return None
        self._spend(ev)
        if kb == 0 and ka > 0:
            return DelayMargin.from_crossing(x, dl, self.evaluations, "march+newton", self.upper)
        if kb > 0:
            return tau, x.tau * (1 - dl)
        return None

    def locate(self, lo, hi):
        """The first crossing in ``(lo, hi]``: bisection, Newton, checks on either side."""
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
            x = self.newton_from(hi)
            if x is None or not (lo < x.tau <= hi * (1 + 1e-12)):
                force_bisect = True
                continue
            kb, ka, dl, ev = verify_counts(self.net, self.parameter, x.tau, x.speed, self.delta, self.R)
            self._spend(ev)
            if kb == 0 and ka > 0:
                return DelayMargin.from_crossing(x, dl, self.evaluations, "march+newton", self.upper)
            if kb > 0:                  # another root is unstable already below this crossing
                hi = x.tau * (1 - dl)
                if hi <= lo:
                    raise ConvergenceError("delay_margin: inconsistent root counts",
                                           {"lo": lo, "hi": hi})
                continue
            raise ConvergenceError(f"delay_margin: the root j{x.omega:.6g} at {self.parameter} = "
                                   f"{x.tau:.10g} touches the axis without crossing",
                                   {"omega": x.omega, "tau": x.tau, "speed": x.speed})

    def cross(self, lam, tau):
        """The crossing of the branch through the search's root ``lam`` at ``tau``
        (:func:`~pinsym._crossing.track`), or None when the tracking fails."""
        self._spend()
        try:
            with np.errstate(over="ignore", invalid="ignore"):   # (far-left roots overflow)
                x = track(self.kit, self.parameter, lam, tau)
        except ConvergenceError:
            return None
        return x if np.isfinite(x.tau) and np.isfinite(x.omega) else None

    def newton_from(self, hi):
        """:func:`newton` seeded by the first-order prediction from the dominant root at ``hi``."""
        self._spend()
        r = dominant_root(self.at(hi))
        return newton_from_root(self.kit, self.parameter, complex(r.value.real, abs(r.value.imag)), hi)


class _Track(_March):
    """The march without certificate, for networks whose root counts are out of reach.

    Stability at a delay is the sign of the search's dominant root (``dominant_root(...,
    verify=False)``: collocation, Arnoldi and the rightward check of
    :mod:`pinsym.spectrum.search`).  For ``tau_p`` the march starts at Proposition 1's
    ``tau_p^*`` (:func:`pinsym.criteria.tau_p_star`), below which the network is stable for
    every ``tau_r`` by the theorem: no search at smaller delays, and none at zero.  The delay
    grows by :data:`TRACK_GROWTH` while stable.  A complex dominant root at a stable delay, or
    the dominant root at the first unstable one, is tracked to the crossing of its branch
    (:func:`~pinsym._crossing.track`: Newton on ``Re lam(tau) = 0``, the root polished by
    Newton where the kit factorises, by residual inverse iteration with Krylov solves on a
    large network); the crossing is accepted when the network is stable at ``tau* (1 - d)``,
    and then the crossing root is right of the axis at ``tau* (1 + d)`` by its speed.  If a
    root is unstable at ``tau* (1 - d)``, it crossed first and is tracked in turn.  When a
    tracking fails, the bracket is bisected and tracked again from the new end.

    Just below a crossing, stability is decided from the crossing root: polished there from
    its vectors, and compared with the search's rightward check, the rightmost collocation
    eigenvalues (:meth:`rightmost`); the search's discs (at the origin, and at the crossing
    root, which the check finds outside it), more than half of a search at 10^5 nodes, are
    left out.  The search runs when that is undecided."""

    certified = False

    def __init__(self, *args):
        super().__init__(*args)
        self.found = {}

    def unstable(self, tau, hint=None):
        """Whether the dominant root at ``tau`` has ``Re > 0`` (the root is kept).  From a root
        known near it with its vectors (``hint = (lam, v, w)``) by :meth:`rightmost`; else,
        or when that is undecided, the search's (``dominant_root(..., verify=False)``).  (From
        the root of the last delay searched, without vectors, it was dearer than the search:
        10^5 nodes, 115 s against 83 s; the real root there, among many near the origin,
        polished slowly from a random vector.)"""
        self._spend()
        lam = self.rightmost(tau, *hint) if hint is not None else None
        if lam is None:
            lam = dominant_root(self.at(tau), verify=False).value
        self.found[tau] = lam
        return lam.real > 0

    def rightmost(self, tau, lam, v=None, w=None):
        """The rightmost root at ``tau`` from the root near ``lam`` (polished there,
        :func:`~pinsym._crossing.track_polish`) by the search's rightward check alone
        (:func:`~pinsym.spectrum.search.rightmost_from`): the search without its disc at the
        origin, where the known root lies (10^5 nodes: the check just below the crossing
        took 50 s instead of the search's 115 s).  None when a polish fails."""
        k = self.kit.with_delay(self.parameter, tau)
        lam = complex(lam.real, abs(lam.imag))
        with np.errstate(over="ignore", invalid="ignore"):
            p = track_polish(k, lam, v, w, TRACK_SHIFT * k.scale())
            if not (p.converged and np.isfinite(p.value)):
                return None
            return rightmost_from(k, complex(p.value.real, abs(p.value.imag)))

    def run(self, start, given=False):
        lo = 0.0
        if self.parameter == "tau_p" and self.net.m > 0 and not given:
            from .criteria import tau_p_star

            lo = min(float(tau_p_star(self.net)) * (1 - 1e-12), self.upper)
        if lo == 0.0:
            if self.unstable(0.0):
                return self.engine_result(0.0, (0.0, 0.0), "unstable_at_zero")
        tau = min(self.upper, max(start, TRACK_GROWTH * lo))
        while True:
            if self.unstable(tau):
                return self.locate(lo, tau)
            lo = tau
            lam = self.found[tau]
            if _complex(lam):
                # a complex dominant root moving right crosses first, unless another overtakes
                x = self.cross(lam, tau)
                if x is not None and tau < x.tau <= self.upper:
                    return self.accept(x, lo)
            if tau >= self.upper:
                return self.engine_result(math.inf, (self.upper, math.inf), "stable_up_to_upper")
            tau = min(self.upper, tau * TRACK_GROWTH)

    def locate(self, lo, hi):
        """The crossing in ``(lo, hi]`` from the unstable root at ``hi``; when its tracking
        fails, the bracket is bisected: an unstable midpoint's root is tracked back, a stable
        one's complex dominant root forward."""
        x = self.cross(self.found[hi], hi)
        while True:
            if x is not None and lo < x.tau <= hi * (1 + 1e-12):
                return self.accept(x, lo)
            mid = math.sqrt(lo * hi) if lo > 0 else 0.5 * hi
            if self.unstable(mid):
                hi = mid
                x = self.cross(self.found[hi], hi)
            else:
                lo = mid
                x = self.cross(self.found[lo], lo) if _complex(self.found[lo]) else None

    def accept(self, x, lo):
        """The margin of crossing ``x`` if the network is stable just below it (:meth:`unstable`
        from the crossing root); else that of the root unstable there, tracked in turn
        (recursively; bisection when its tracking fails)."""
        d = check_offset(self.delta, x.speed, x.tau, self.R)
        below = x.tau * (1 - d)
        lam0 = complex(-x.speed * (x.tau - below), x.omega)     # (first order from the crossing)
        if not self.unstable(below, hint=(lam0, x.v, x.w)):
            return DelayMargin.from_crossing(x, d, self.evaluations, "march+track", self.upper,
                                             certified=self.certified)
        if below <= lo:
            raise ConvergenceError("delay_margin: the search finds the network unstable below a "
                                   "delay it found stable", {"lo": lo, "tau": below})
        y = self.cross(self.found[below], below)
        if y is None or not (lo < y.tau <= below * (1 + 1e-12)):
            return self.locate(lo, below)
        return self.accept(y, lo)
