"""Crossings ``Delta(j omega; tau) v = 0``: the records of a delay margin, Newton's method on
``(omega, tau)``, the root speed ``dlam/dtau`` and the certified checks on either side.

Private: the shared core of :mod:`pinsym._march`, :mod:`pinsym._sweep` and
:mod:`pinsym.boundaries`; the public names (:class:`Crossing`, :class:`DelayMargin`, the
constants) are re-exported by :mod:`pinsym.margins`.  Every matrix, derivative, factorisation,
null vector and backward error comes from the kit :class:`pinsym._delta.CharacteristicMatrix`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _validate as _v
from ._delta import LU, CharacteristicMatrix
from .errors import ConvergenceError, ParameterError
from .model import PinnedNetwork
from .spectrum import CertificateTooCostly, count_roots_right_of

__all__ = ["PARAMETERS", "VERIFY_DELTA", "MAX_VERIFY_DELTA", "NEWTON_MAXIT", "Crossing",
           "DelayMargin", "newton", "newton_from_root", "track", "track_polish", "TRACK_SHIFT", "TRACK_MAX_STEP",
           "TRACK_HALVINGS", "root_speed", "verify_counts", "check_offset",
           "zero_delay_bound", "check_net", "check_parameter", "kit_of"]

#: The delays a margin can be taken in.
PARAMETERS = ("tau_p", "tau_r")
#: Relative offset of the two checks on either side of a crossing: ``tau (1 -+ VERIFY_DELTA)``.
VERIFY_DELTA = 1e-6
#: Largest offset tried when the root moves too slowly for the root count to separate it
#: from the imaginary axis at ``VERIFY_DELTA`` (very slow crossings, large delays).
MAX_VERIFY_DELTA = 1e-3
#: Newton iterations allowed to :func:`newton` (:func:`pinsym.margins.solve_crossing`).
NEWTON_MAXIT = 60
#: The root count needs the crossing root this far from the axis (relative to ``R``).
_AXIS_SEPARATION = 1e-8
#: The polish of :func:`track` solves with ``Delta`` this far (relative to the scale) right of
#: the predicted root: nearer, the Krylov solves of a large network slow down (``Delta`` is
#: nearly singular there); farther, the residual inverse iteration converges more slowly
TRACK_SHIFT = 1e-3
#: Largest relative change of the delay in one step of :func:`track`: ``Re lam(tau)`` is
#: concave along the benchmark's crossing branch (10^5 nodes: from ``tau_p = 1.244``, where the
#: root is 0.148 right of the axis, Newton's step went to 0.799, past the crossing at 0.9565
#: into a crowd of roots where the polish stalled)
TRACK_MAX_STEP = 0.25
#: Times :func:`track` halves a step after which the root does not polish
TRACK_HALVINGS = 3
#: Seed of the default starting vectors of :func:`newton`.
_START_SEED = 20240607
_EPS = np.finfo(float).eps


@dataclass(frozen=True)
class Crossing:
    """A purely imaginary root ``j omega`` of ``det Delta(lam; tau) = 0``.

    Returned by :func:`pinsym.margins.solve_crossing` (Newton) and
    :func:`pinsym.margins.crossing_delays` (frequency sweep), and held by
    :attr:`DelayMargin.crossing`.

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
        Normwise backward error of ``Delta(j omega; tau) v = 0``
        (:meth:`pinsym._delta.CharacteristicMatrix.backward_error`, infinity norms), of order
        machine epsilon when converged.
    iterations : int
        Newton iterations (Brent iterations for a crossing of the sweep).
    parameter : str
        ``"tau_p"`` or ``"tau_r"``.
    v, w : ndarray
        Right and left null vectors (unit 2-norm), reusable as starting vectors.
    """

    omega: float
    tau: float
    speed: float = math.nan
    residual: float = math.nan
    iterations: int = 0
    parameter: str = "tau_p"
    v: np.ndarray | None = field(default=None, repr=False, compare=False)
    w: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def tau_p(self):
        """``tau`` of a ``tau_p`` crossing (the name used by the frequency sweep before 0.2)."""
        if self.parameter != "tau_p":
            raise AttributeError(f"tau_p: this is a {self.parameter} crossing; read .tau")
        return self.tau

    @property
    def lam(self):
        """The root ``j omega``."""
        return complex(0.0, self.omega)


@dataclass(frozen=True)
class DelayMargin:
    """An exact delay margin: the result of :func:`pinsym.margins.delay_margin`, whichever
    the method, and the points of :func:`pinsym.boundaries.stability_boundary`.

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
        unstable at zero.  Without certificate (``certified`` False): the search found no
        root right of the axis at ``lo``, and the crossing root is right of it at ``hi`` by
        its speed.
    evaluations : int
        Engine calls (root counts and dominant roots).
    method : str
        ``"march+newton"`` (marching from 0), ``"continuation+newton"`` (seeded from a
        neighbouring point of :func:`~pinsym.boundaries.stability_boundary`), ``"engine"``
        (decided by the engine alone: unstable at zero or stable up to ``upper``),
        ``"sweep+count"`` (frequency sweep, ``method="sweep"``), ``"march+track"`` (the
        march without certificate, ``verify=False``).
    status : str
        ``"crossing"``, ``"unstable_at_zero"`` or ``"stable_up_to_upper"``.
    parameter : str
        ``"tau_p"`` or ``"tau_r"``.
    speed : float
        ``d Re(lam) / d tau`` of the crossing root (``nan`` without a crossing).
    residual : float
        Backward error of the crossing (``nan`` without a crossing).
    iterations : int
        Newton (or Brent) iterations of the final solve.
    upper : float
        The largest delay that was (or would have been) examined (``inf`` for the sweep,
        which examines every delay).
    crossing : Crossing or None
        The crossing itself, with its null vectors (``None`` without a crossing).
    certified : bool
        Whether ``bracket`` rests on certified root counts (``True``), or on the search's
        dominant root (``False``: ``delay_margin(..., verify=False)``, the default above
        :data:`~pinsym.spectrum.VERIFY_MAX_N` nodes; see ``method="march"`` there).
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
    crossing: Crossing | None = field(default=None, repr=False, compare=False)
    certified: bool = True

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

    @classmethod
    def from_crossing(cls, x, d, evaluations, method, upper=math.inf, certified=True):
        """The margin of a checked crossing ``x``, checked at ``x.tau (1 -+ d)``."""
        return cls(value=float(x.tau), omega=float(x.omega),
                   bracket=(float(x.tau * (1 - d)), float(x.tau * (1 + d))),
                   evaluations=int(evaluations), method=method, status="crossing",
                   parameter=x.parameter, speed=x.speed, residual=x.residual,
                   iterations=x.iterations, upper=float(upper), crossing=x,
                   certified=bool(certified))


# =============================================================================== Newton
def newton(kit, parameter, omega, tau, v=None, w=None, maxit=NEWTON_MAXIT):
    """Newton's method on ``(omega, tau)`` for ``Delta(j omega; tau) v = 0`` (see
    :func:`pinsym.margins.solve_crossing`, which validates the arguments); ``kit`` is the
    network's :class:`~pinsym._delta.CharacteristicMatrix` (its value of ``parameter`` is
    ignored)."""
    v, w = _starting_vectors(kit.n, v, w)
    prev, small, it = math.inf, 0, 0
    for it in range(1, maxit + 1):
        v, w, steps = _newton_update(kit.with_delay(parameter, tau), parameter, omega, v, w)
        if steps is None:               # on the root, or the solves overflowed
            break
        if isinstance(steps, str):
            raise ConvergenceError("solve_crossing: singular Newton system (the root does not "
                                   "depend on the delay, or is multiple)",
                                   {"omega": omega, "tau": tau, "iteration": it})
        d_om, d_tau = steps
        omega, tau = omega + d_om, tau + d_tau
        if not (np.isfinite(omega) and np.isfinite(tau)) or tau <= 0:
            raise ConvergenceError(f"solve_crossing: Newton left tau > 0 (tau = {tau!r})",
                                   {"omega": omega, "tau": tau, "iteration": it})
        step = max(abs(d_om) / max(1.0, abs(omega)), abs(d_tau) / max(1.0, tau))
        done, small = _settled(step, prev, small)
        if done:
            break
        prev = step
    else:
        raise ConvergenceError(f"solve_crossing: Newton did not converge in {maxit} iterations",
                               {"omega": omega, "tau": tau, "last_step": prev})
    return _converged(kit.with_delay(parameter, float(tau)), parameter, omega, v, w, it)


def track(kit, parameter, lam, tau, v=None, w=None, maxit=NEWTON_MAXIT, shift=TRACK_SHIFT):
    """The crossing of the root branch through the root ``lam`` (with right null vector ``v``,
    or ``None``: three steps of inverse iteration from a seeded random vector) at delay
    ``tau``: Newton's method on ``Re lam(tau) = 0``.

    At each delay the root is polished (:func:`track_polish`): by two-sided Newton with
    factorisations when the kit factorises, on a large sparse network (where factorisations are
    out of reach) by residual inverse iteration (:func:`pinsym.spectrum.polish._polish_rii`)
    with Krylov solves of ``Delta(sigma)``, ``sigma = lam + shift scale`` just right of the
    predicted root; its speed
    ``dlam/dtau`` from the right and left null vectors gives the Newton step
    ``tau <- tau - Re lam / Re(dlam/dtau)`` and the prediction of the next root.  The delay
    converges quadratically to the crossing of that branch; it need not be the first crossing
    of the network (:mod:`pinsym._march` checks that).  Raises :class:`ConvergenceError` if a
    polish fails, the root does not move right as the delay grows, or the delay leaves
    ``tau > 0``."""
    lam = complex(lam.real, abs(lam.imag))
    if not kit.iterative and v is None:
        x = newton_from_root(kit, parameter, lam, tau, maxit, rightward=True)
        if x is not None:
            return x
    scale = kit.scale()
    prev, small, it, s = math.inf, 0, 0, complex(np.nan)
    good, halved = None, 0      # the last polished (tau, lam, v, w, speed); steps halved
    for it in range(1, maxit + 1):
        k = kit.with_delay(parameter, tau)
        p = track_polish(k, lam, v, w, shift * scale)
        if not p.converged or p.left is None:
            if good is None or halved >= TRACK_HALVINGS:
                raise ConvergenceError(f"delay_margin: the root near {lam:.6g} at {parameter} = {tau:.10g} "
                                       f"did not polish (backward error {p.residual:.3g})",
                                       {"lam": lam, "tau": tau, "iteration": it})
            # (far from the crossing the branch can run into a crowd of roots, where the
            # polish stalls: back to half the step)
            halved += 1
            t0, l0, v, w, s0 = good
            tau = 0.5 * (t0 + tau)
            lam = l0 + s0 * (tau - t0)
            continue
        lam, v, w = p.value, p.vector, p.left
        s = root_speed(k, parameter, lam, v, w)
        if not (np.isfinite(s) and s.real > 0):
            raise ConvergenceError(f"delay_margin: the root {lam:.6g} at {parameter} = {tau:.10g} "
                                   f"does not move right as the delay grows (dlam/dtau = {s:.3g})",
                                   {"lam": lam, "tau": tau, "speed": s})
        d_tau = -lam.real / s.real
        step = abs(d_tau) / tau
        done, small = _settled(step, prev, small)
        if done:
            break
        if tau + d_tau <= 0:
            raise ConvergenceError(f"delay_margin: the tracked root leaves {parameter} > 0",
                                   {"lam": lam, "tau": tau, "d_tau": d_tau})
        good = (tau, lam, v, w, s)
        prev = step
        d_tau = max(-TRACK_MAX_STEP * tau, min(TRACK_MAX_STEP * tau, d_tau))
        tau = tau + d_tau
        lam = lam + s * d_tau           # first order (on the axis after a full Newton step)
    else:
        raise ConvergenceError(f"delay_margin: the tracked crossing did not converge in {maxit} "
                               f"iterations", {"lam": lam, "tau": tau, "last_step": prev})
    return Crossing(omega=abs(lam.imag), tau=float(tau), speed=float(s.real),
                    residual=k.backward_error(lam, v), iterations=it, parameter=parameter, v=v, w=w)


def newton_from_root(kit, parameter, lam, tau, maxit=NEWTON_MAXIT, rightward=False):
    """:func:`newton` on ``(omega, tau)`` seeded by the first-order prediction of the crossing
    from the root ``lam`` (``Im lam >= 0``) at ``tau``; ``None`` if Newton fails, or with
    ``rightward`` if the crossing found moves left.  (The tracking tries it first: about six
    factorisations, against one per polish step at each delay.)"""
    k = kit.with_delay(parameter, tau)
    v, w = k.null_vectors(lam)
    s = root_speed(k, parameter, lam, v, w)
    tau0, om0 = tau, lam.imag
    if np.isfinite(s) and s.real > 0:
        tau0 = tau - lam.real / s.real
        om0 = lam.imag + s.imag * (tau0 - tau)
        if not tau0 > 0:
            tau0, om0 = tau, lam.imag
    try:
        x = newton(kit, parameter, om0, tau0, v, w, maxit)
    except ConvergenceError:
        return None
    return x if x.speed > 0 or not rightward else None


def track_polish(k, lam, v, w, shift):
    """The root of ``k`` near ``lam``: two-sided Newton (:func:`pinsym.spectrum.polish._polish`,
    factorisations at the iterate) when ``k`` factorises; else residual inverse iteration with
    Krylov solves at ``lam + shift``, the shift divided by 100 (at most twice) while it does not
    converge: the root's neighbours (a 64 x 64 torus's next modes, 7e-4 of the scale away) slow the
    iteration down at a rate of about ``shift / distance``."""
    from .spectrum.polish import _polish, _polish_rii

    if not k.iterative:
        return _polish(k, lam, v, w)
    for _ in range(3):
        F = k.solver(lam + shift)
        if v is None:       # (a root of the search, which keeps no vectors) inverse iteration
            v = _starting_vectors(k.n, None, None)[0]
            for _ in range(3):
                v = _unit(F.solve(v))
        p = _polish_rii(k, lam, v, F, w=w)
        if p.converged:
            return p
        shift /= 100.0
    return p


def _settled(step, prev, small):
    """The stop rule of :func:`newton` and :func:`track`: ``(done, small)``, done when the
    relative step is below ``4 eps`` or has stagnated at the rounding floor twice (a step
    below ``1e-9`` that is not half the previous one; ``small`` counts them)."""
    if step <= 4 * _EPS:
        return True, small
    if step < 1e-9 and step > 0.5 * prev:
        small += 1
    return small >= 2, small


def _newton_update(k, parameter, omega, v, w):
    """One step at ``lam = j omega``: a step of inverse iteration on ``v``, ``w``, then the real
    steps ``(d_omega, d_tau)`` of the linearised two-sided Rayleigh functional.  Returns
    ``(v, w, steps)``; ``steps`` is ``None`` at an exactly singular ``Delta`` (``v``, ``w`` its
    null vectors) or on overflow, ``"singular"`` for a singular 2 x 2 system."""
    lam = 1j * omega
    M = k.matrix(lam)
    F = LU(M)
    if F.singular:                      # Delta exactly singular: on the root
        v, w = k.null_vectors(lam)
        return v, w, None
    x = F.solve(k.d_lam(lam, v))
    y = F.solve_H(k.d_lam(lam, w, adjoint=True))
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return v, w, None
    v, w = _unit(x), _unit(y)
    r = np.vdot(w, M @ v)
    g_om = np.vdot(w, 1j * k.d_lam(lam, v))
    g_tau = np.vdot(w, k.d_delay(lam, parameter, v))
    J = np.array([[g_om.real, g_tau.real], [g_om.imag, g_tau.imag]])
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    if not np.isfinite(det) or abs(det) <= 1e3 * _EPS * (np.abs(J).max() ** 2):
        return v, w, "singular"
    return v, w, tuple(np.linalg.solve(J, -np.array([r.real, r.imag])))


def _converged(k, parameter, omega, v, w, iterations):
    """The :class:`Crossing` at the final ``(omega, k's delay)``, checked."""
    omega = abs(float(omega))
    lam = 1j * omega
    if omega != 0 and np.vdot(w, k.d_lam(lam, v)) == 0:
        v, w = k.null_vectors(lam)
    res = k.backward_error(lam, v)
    speed = root_speed(k, parameter, lam, v, w)
    tau = k.tau_p if parameter == "tau_p" else k.tau_r
    if res > 1e-8:
        raise ConvergenceError(f"solve_crossing: converged to a point with backward error {res:.3g}",
                               {"omega": omega, "tau": tau})
    return Crossing(omega=omega, tau=float(tau), speed=float(speed.real), residual=res,
                    iterations=iterations, parameter=parameter, v=v, w=w)


def root_speed(k, parameter, lam, v, w):
    """``dlam/dp = -(w^H Delta_p v) / (w^H Delta'(lam) v)`` of a simple root ``lam`` of the kit
    ``k`` (at its own parameters) for ``p`` = ``"tau_p"``, ``"tau_r"`` or ``"c"``, ``v``, ``w``
    its right and left null vectors."""
    den = np.vdot(w, k.d_lam(lam, v))
    if den == 0:
        return complex(np.nan, np.nan)
    return complex(-np.vdot(w, k.d_delay(lam, parameter, v)) / den)


def _starting_vectors(n, v, w):
    rng = np.random.default_rng(_START_SEED)
    v0 = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    w0 = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    v = _unit(np.asarray(v0 if v is None else v, dtype=complex))
    w = _unit(np.asarray(w0 if w is None else w, dtype=complex))
    if v.shape != (n,) or w.shape != (n,):
        raise ParameterError(f"v, w: expected vectors of length {n}")
    return v, w


def _unit(x):
    nrm = np.linalg.norm(x)
    return x / nrm if nrm > 0 and np.isfinite(nrm) else x


# =============================================================================== checks
def verify_counts(net, parameter, tau, speed, delta, R):
    """Root counts right of the axis at ``tau (1 - d)`` and ``tau (1 + d)``; ``(kb, ka, d, calls)``.

    ``d`` starts at ``delta`` or at the offset that moves the crossing root
    ``_AXIS_SEPARATION * R`` off the axis (by its ``speed``), whichever is larger, and grows
    tenfold while the count cannot separate the root from the axis.
    """
    d = check_offset(delta, speed, tau, R)
    calls = 0
    while True:
        try:
            calls += 1
            kb = count_roots_right_of(net.replace(**{parameter: tau * (1 - d)}), 0.0)
            calls += 1
            ka = count_roots_right_of(net.replace(**{parameter: tau * (1 + d)}), 0.0)
            return kb, ka, d, calls
        except CertificateTooCostly:
            raise
        except ConvergenceError:
            if d >= MAX_VERIFY_DELTA:
                raise
            d = min(MAX_VERIFY_DELTA, 10 * d)


def check_offset(delta, speed, tau, R):
    """The relative offset of the checks on either side of a crossing at ``tau``: ``delta``, or
    the offset that moves the crossing root ``_AXIS_SEPARATION * R`` off the axis by its
    ``speed``, whichever is larger, at most :data:`MAX_VERIFY_DELTA`."""
    d = delta
    if np.isfinite(speed) and speed != 0:
        d = max(d, _AXIS_SEPARATION * R / (abs(speed) * tau))
    return min(d, MAX_VERIFY_DELTA)


def zero_delay_bound(kit, parameter):
    """The a-priori root bound ``R`` (:meth:`~pinsym._delta.CharacteristicMatrix.bound` at
    ``alpha = 0``) with the delay ``parameter`` set to 0."""
    return kit.with_delay(parameter, 0.0).bound(0.0)


def check_parameter(parameter):
    return _v.choice("parameter", parameter, PARAMETERS)


def check_net(net):
    """A :class:`~pinsym.model.PinnedNetwork` with ``c > 0`` and hypothesis (H)."""
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    if net.c <= 0 and net.m > 0:
        raise ParameterError(f"c: the pinning strength must be > 0 for a delay margin, got {net.c!r}")
    net.check_H()


def kit_of(net):
    """The network's :class:`~pinsym._delta.CharacteristicMatrix`."""
    return CharacteristicMatrix.from_network(net)
