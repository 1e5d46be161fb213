"""Delay margins: how large may the pinning delay ``tau_p`` (or the transmission delay ``tau_r``) be?

=================================  ==========================================================
:func:`delay_margin`               the smallest delay at which the network stops being
                                   asymptotically stable, with the crossing frequency;
                                   ``method="march"`` or ``"sweep"``
:func:`solve_crossing`             Newton on ``(omega, tau)`` for ``det Delta(j omega; tau) = 0``
:func:`crossing_delays`            every delay at which a root sits on the imaginary axis
                                   (frequency sweep)
:class:`Crossing`                  a root ``j omega`` at a delay ``tau``, with null vectors
:class:`DelayMargin`               the result of :func:`delay_margin`, whichever the method
=================================  ==========================================================

The curve of margins over a family of networks is :func:`pinsym.boundaries.stability_boundary`.

The certified margin uses nothing of :mod:`pinsym.criteria`: it is certified by the root count
of :mod:`pinsym.spectrum` on both sides of a crossing ``Delta(j omega; tau) v = 0`` solved to
machine precision, so the propositions of [1]_ can be tested against it.  The margin without
certificate (``verify=False``, the default above :data:`~pinsym.spectrum.VERIFY_MAX_N` nodes)
starts its march at Proposition 1's ``tau_p^*``, below which the theorem proves stability.

Two algorithms, one answer
--------------------------
``method="march"`` (a march of the delay with root counts, then Newton on ``(omega, tau)``)
and ``method="sweep"`` (a frequency sweep over the band where crossings can occur, then root
counts) share no step but the engine's root count, and they have different weaknesses: a march
could step over a window of instability that no root it follows opens, which the sweep cannot
(it follows the rightmost roots at each step to their crossings); the sweep uses dense
eigenvalue problems at every frequency and must find a crossing, while the march also reports
networks unstable at zero delay or stable up to a given delay, and its crossing seeds the
continuation of :func:`~pinsym.boundaries.stability_boundary`.  Both are kept as cross-checks
of each other (``tests/test_margins.py`` compares them) and return one :class:`DelayMargin`,
with ``method`` naming the algorithm.

Examples
--------
One pinned node alone is ``y' = -c y(t - tau_p)``, which is stable iff ``c tau_p < pi/2``:

>>> import math
>>> from pinsym import PinnedNetwork
>>> net = PinnedNetwork([[0.0]], pinned=[0], c=2.0)
>>> m = delay_margin(net)
>>> round(m.value / (math.pi / 4), 12), round(m.omega, 12), m.status, m.method
(1.0, 2.0, 'crossing', 'march+newton')
>>> s = delay_margin(net, method="sweep")
>>> abs(s.value - m.value) < 1e-14, s.method
(True, 'sweep+count')

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import _march, _run, _sweep
from . import _validate as _v
from ._crossing import (MAX_VERIFY_DELTA, NEWTON_MAXIT, PARAMETERS, VERIFY_DELTA, Crossing,
                        DelayMargin, check_net, check_parameter, kit_of, newton)
from ._march import BRACKET_RATIO, GROWTH, MAX_EVALUATIONS, TRACK_GROWTH, UPPER_SCALE
from ._sweep import CERTIFY_GAPS, SWEEP_LOG, SWEEP_PER_PERIOD, SWEEP_RTOL
from .errors import AssumptionError, ParameterError
from .model import PinnedNetwork
from . import spectrum as _spectrum

__all__ = ["delay_margin", "solve_crossing", "crossing_delays", "Crossing", "DelayMargin",
           "PARAMETERS", "METHODS", "AUTO_METHOD", "VERIFY_DELTA", "MAX_VERIFY_DELTA", "NEWTON_MAXIT",
           "GROWTH", "TRACK_GROWTH", "BRACKET_RATIO", "UPPER_SCALE", "MAX_EVALUATIONS", "SWEEP_LOG",
           "SWEEP_PER_PERIOD", "CERTIFY_GAPS", "SWEEP_RTOL", "exact_delay_margin"]

#: The values of ``method`` of :func:`delay_margin`.
METHODS = ("auto", "march", "sweep")
#: The method ``method="auto"`` picks.
AUTO_METHOD = "march"


def delay_margin(net: PinnedNetwork, parameter: str = "tau_p", method: str = "auto", *,
                 verify: bool | None = None, max_seconds: float | None = None, progress: bool = False,
                 **options: object) -> DelayMargin:
    """The exact delay margin: the smallest delay at which ``net`` stops being asymptotically stable.

    The delay ``parameter`` (``tau_p`` by default, or ``tau_r``) varies from 0; the other
    parameters are those of ``net``.

    Parameters
    ----------
    net : PinnedNetwork
        With ``c > 0`` and hypothesis (H).  Its value of ``parameter`` is ignored.
    parameter : {"tau_p", "tau_r"}
    method : {"auto", "march", "sweep"}
        ``"march"``: march the delay from 0 with certified root counts, then Newton on
        ``(omega, tau)``.  ``"sweep"``: sweep the frequency over the band where crossings
        can occur, then confirm the first crossing by root counts.  ``"auto"`` (default) is
        ``"march"`` (:data:`AUTO_METHOD`), which handles every network the sweep does and also
        reports networks unstable at zero delay or stable up to ``upper``.
    verify : bool or None
        ``True``: decide stability by certified root counts (both methods).  ``False``
        (march only): by the search's dominant root, tracking the crossing root (see Notes);
        ``DelayMargin.certified`` is then False.  ``None`` (default): certified for networks
        of at most :data:`~pinsym.spectrum.VERIFY_MAX_N` nodes, as in
        :func:`~pinsym.spectrum.dominant_root`.
    max_seconds : float or None
        Time budget of the whole computation (every root count and Newton step in it); when it
        runs out, :class:`~pinsym._run.BudgetExceeded` says where it stopped.
    progress : bool
        Show a progress bar (factorisations of ``Delta``) on stderr.
    **options
        For ``"march"``:

        upper : float, optional
            Largest delay to examine.  Default ``UPPER_SCALE / R`` with ``R`` the a-priori
            root bound at zero delay (:func:`pinsym.spectrum.root_bound`); the root count at
            a delay ``tau`` costs ``O(R tau)`` factorisations.
        start : float, optional
            First delay of the march (default ``min(upper, 1 / (4 R))``).
        delta : float
            Relative offset of the final checks, ``tau* (1 -+ delta)`` (default 1e-6);
            increased tenfold, up to ``MAX_VERIFY_DELTA``, when the crossing root moves too
            slowly for the root count to tell it from the axis.
        max_evaluations : int
            Engine calls allowed before :class:`ConvergenceError` (default 80).

        For ``"sweep"``:

        rtol : float
            Largest accepted relative half-width of the certified bracket (default 1e-3).
        n_log, per_period : int
            Sweep resolution, as in :func:`crossing_delays`.

    Returns
    -------
    DelayMargin
        ``status`` is ``"crossing"`` (``value`` = the margin, ``omega`` = the crossing
        frequency, ``crossing`` the :class:`Crossing` with its null vectors),
        ``"unstable_at_zero"`` (``value = 0``; march only) or ``"stable_up_to_upper"``
        (``value = inf``: no root reached the right half-plane on the march up to
        ``upper``; this is not a proof of stability for all delays; march only).

    Raises
    ------
    ParameterError
        For a bad ``parameter``, ``method``, option (or an option of the other method), or
        ``c == 0``.
    HypothesisViolation
        If (H) fails: then ``lam = 0`` is a root for every delay.
    AssumptionError
        ``"sweep"`` only: if ``net`` is not stable at zero delay.
    ConvergenceError
        If the crossing cannot be located (march: within ``max_evaluations`` engine calls;
        sweep: no crossing in the band, or not confirmed to ``rtol``), or the final check
        fails (a root touching the axis without crossing).

    See Also
    --------
    solve_crossing : the Newton step of the march, for one crossing.
    crossing_delays : all crossings of the sweep.
    pinsym.boundaries.stability_boundary : the margin along a family of networks.
    pinsym.criteria.tau_p_star : Proposition 1's sufficient bound (a lower bound of the margin).
    pinsym.criteria.single_pin_delay_bound : Proposition single_pin_thm1's ``tau_p^M`` (one pin).

    Notes
    -----
    *March.*  Stability at a delay is decided by the engine's certified root count,
    :func:`pinsym.spectrum.count_roots_right_of` (``0`` roots with ``Re > 0`` iff the
    dominant root has ``Re < 0``; a root on the axis raises and the delay is nudged).
    Starting at ``start`` the delay is multiplied by ``GROWTH = 2`` while the network is
    stable, which brackets the margin: ``lo`` stable, ``hi`` not.  At each stable step the
    search's ``PREDICT_ROOTS = 4`` rightmost roots (without certificate) are followed to the
    crossings of their branches (as in the march without certificate, below); the first
    crossing before the next step, if any, is checked by the counts on either side and
    returned, so that a window of instability that such a root opens between two steps is
    not stepped over (an 11-node network unstable from 0.886 to about 1.3 only, sampled at
    0.74 and 1.48, gave 3.40 before).  A window opened by a root that is not among them at
    the step can still be stepped over, as by any sampling of the delay axis.
    The bracket is bisected (geometric mean) to ``hi / lo <= BRACKET_RATIO``; the engine's
    dominant root ``lam_h`` at ``hi`` (in the right half-plane) seeds :func:`solve_crossing`
    through the first-order prediction ``tau_0 = hi - Re lam_h / Re(dlam/dtau)``.  A crossing
    in ``(lo, hi]`` is accepted after the certified count finds no root right of the axis at
    ``tau* (1 - delta)`` and at least one at ``tau* (1 + delta)``.  If another root is already
    unstable below it, ``hi`` moves to ``tau* (1 - delta)`` and the search repeats; if Newton
    fails or leaves the bracket, the bracket is bisected once more.  At ``lam = 0``,
    ``Delta = L + c D`` does not depend on the delays and is nonsingular under (H), so every
    crossing has ``omega > 0``.

    *March without certificate* (``verify=False``).  Stability at a delay is the sign of the
    search's dominant root (``dominant_root(..., verify=False)``, with its rightward check),
    and no root count is made, so the march reaches networks of ``10^5`` nodes.  For
    ``tau_p`` it starts at Proposition 1's ``tau_p^*`` (:func:`pinsym.criteria.tau_p_star`:
    stable below it for every ``tau_r``, zero delay included, by the theorem) unless ``start``
    is given, and doubles (``TRACK_GROWTH``: a search costs several tracking steps).  The
    root that crosses is tracked rather than bracketed: a complex dominant root at a stable
    delay, or the dominant root at the first unstable one, is followed to the crossing of its
    branch by Newton's method on ``Re lam(tau) = 0`` (steps of at most a quarter of the delay,
    halved where the root does not polish), the root polished at each delay by residual
    inverse iteration with solves of ``Delta`` just right of it (Krylov iterations to a
    relative residual of ``1e-4`` on a large network) and the step from its speed
    ``dlam/dtau``.  The crossing is accepted when no root is right of the axis at
    ``tau* (1 - delta)``: the crossing root is polished there from its vectors and compared
    with the rightmost collocation eigenvalues (the search's rightward check, without its
    discs); the crossing root is right of the axis at ``tau* (1 + delta)`` by its speed.  If
    a root is unstable at ``tau* (1 - delta)``, it crossed first and is tracked in turn; a
    tracking that fails is replaced by a bisection of the bracket.  The answer is as reliable
    as the search at the delays it visits (a root that the rightward check misses at
    ``tau* (1 - delta)`` is not seen); ``certified`` is False.

    *Sweep.*  The candidate is the first crossing ``tau_0`` of :func:`crossing_delays` (exact
    up to the sweep resolution and the Brent tolerance, about ``1e-12``).  The root count in
    ``Re lam > 0`` must then be zero at delay 0, ``0.5 tau_0`` and ``(1 - gap) tau_0``, and
    nonzero at ``(1 + gap) tau_0``, for the first ``gap`` of ``CERTIFY_GAPS`` at which the
    count works (``gap <= rtol`` required); ``bracket`` is ``tau_0 (1 -+ gap)``.  The sweep
    cannot step over a window of instability, and is the cross-check of the march.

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
    check_net(net)
    check_parameter(parameter)
    method = _v.choice("method", method, METHODS)
    if method == "auto":
        method = AUTO_METHOD
    if verify is None:
        verify = method == "sweep" or net.n <= _spectrum.VERIFY_MAX_N
    elif not isinstance(verify, (bool, np.bool_)):
        raise ParameterError(f"verify: expected True, False or None, got {verify!r}")
    if not verify and method == "sweep":
        raise ParameterError("verify: the sweep's crossings are confirmed by root counts only "
                             "(verify=False needs method='march')")
    allowed = _march.OPTIONS if method == "march" else _sweep.OPTIONS
    for name in options:
        if name not in allowed:
            raise ParameterError(f"{name}: not an option of method={method!r} (its options: "
                                 f"{', '.join(allowed)})")
    with _run.engine_call("delay_margin", net.n, max_seconds=max_seconds, progress=progress):
        if method == "march":
            return _march.march_margin(net, parameter, verify=bool(verify), **options)
        return _sweep.sweep_margin(net, parameter, **options)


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
        For a bad ``net``, ``parameter``, ``omega``, ``tau``, ``v``, ``w`` or ``maxit``.
    ConvergenceError
        If Newton does not converge, or leaves ``tau > 0``.

    See Also
    --------
    delay_margin : the first crossing, certified (it seeds this Newton from the engine).
    pinsym.boundaries.stability_boundary : continues crossings with this Newton.

    Notes
    -----
    With ``lam = j omega``, ``M = Delta(lam; tau)``, ``M_lam = dDelta/dlam`` and
    ``M_tau = dDelta/dtau`` (the kit's ``d_lam`` and ``d_delay``), one step updates the
    null-vector estimates by a step of inverse iteration, ``v <- M^{-1} M_lam v``,
    ``w <- M^{-H} M_lam^H w`` (normalised), and then solves the two real equations of the
    linearised two-sided Rayleigh functional,
    ``w^H M v + d_omega w^H (j M_lam) v + d_tau w^H M_tau v = 0`` (real and imaginary
    parts), for the real steps ``d_omega, d_tau``.  This is nonlinear inverse iteration
    with the eigenvalue parameter confined to the imaginary axis and the delay freed; it
    converges quadratically to a simple crossing.  It stops when the relative step is
    below ``4 eps`` or stagnates at the rounding floor.  Only ``n x n`` LU factorisations of
    ``Delta`` are used (sparse when the kit stores ``Delta`` as sparse).  The speed of the
    root is ``dlam/dtau = -(w^H M_tau v) / (w^H M_lam v)``.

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
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    check_parameter(parameter)
    omega = _v.real("omega", omega)
    tau = _v.real("tau", tau, minimum=0.0, strict=True)
    maxit = _v.integer("maxit", maxit, minimum=1)
    return newton(kit_of(net), parameter, omega, tau, v, w, maxit)


def crossing_delays(net, parameter="tau_p", n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """The delays (ascending) at which ``det Delta`` has a root ``j omega``, ``omega > 0``.

    Parameters
    ----------
    net : PinnedNetwork
        At least one pinned node and ``c > 0``; its value of ``parameter`` is not used.
    parameter : {"tau_p", "tau_r"}
        The delay that varies (the other one is ``net``'s).
    n_log, per_period : int
        Sweep resolution: ``n_log`` log-spaced frequencies, plus ``per_period`` points per
        period ``2 pi / tau`` of the other delay's exponential when that delay ``tau > 0``.

    Returns
    -------
    list of Crossing
        For every crossing frequency the smallest delay ``> 0``, with null vectors, speed and
        backward error; sorted by ``tau``.  The later crossings ``tau + 2 pi k / omega`` are
        not listed.

    Raises
    ------
    AssumptionError
        If no node is pinned.
    ParameterError
        For ``c <= 0``, a bad ``parameter``, ``n_log`` or ``per_period``.

    See Also
    --------
    delay_margin : ``method="sweep"`` certifies the first of these crossings.

    Notes
    -----
    *tau_p.*  With ``M(w) = j w I + K - A e^{-j w tau_r}`` (nonsingular for ``w != 0``: strict
    diagonal dominance) and ``P`` the pinned set, ``det(M + c z D) = det M det(I + c z G)``
    with ``G = [M^{-1}]_{PP}``, so ``j w`` is a root for ``z = e^{-j w tau_p}`` iff
    ``-1/(c z)`` is an eigenvalue ``g`` of ``G(w)`` with ``|c g| = 1``; then
    ``tau_p = (-arg(-1/(c g)) mod 2 pi) / w``.  For a single pinned node and ``tau_r = 0``
    this is eq. (TT) of Proposition single_pin_thm1.

    *tau_r.*  With the diagonal ``N(w) = j w I + K + c D e^{-j w tau_p}``,
    ``det(N - z A) = det N det(I - z N^{-1} A)``: ``j w`` is a root for
    ``z = e^{-j w tau_r} = 1/g``, ``g`` an eigenvalue of ``N^{-1} A`` with ``|g| = 1``.

    In both cases a root ``j w`` lies in a Gershgorin disc of ``Delta(j w)``,
    ``sqrt(w**2 + L_ii**2) - c d_i <= L_ii``, which confines the crossings to
    ``w**2 <= c**2 + 2 c max L_ii`` (the band of Proposition 1).  The sorted moduli
    ``|g|_(1) >= |g|_(2) >= ...`` are continuous in ``w``; each change of sign of
    ``s |g|_(k) - 1`` (``s = c`` or 1) on the sweep is refined with Brent's method.

    Examples
    --------
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=2.0)      # y' = -2 y(t - tau_p)
    >>> [round(x.tau, 12) for x in crossing_delays(net)]     # pi / (2 c)
    [0.785398163397]
    """
    if not isinstance(net, PinnedNetwork):
        raise ParameterError(f"net: expected a PinnedNetwork, got {type(net).__name__}")
    check_parameter(parameter)
    if net.m == 0:
        raise AssumptionError("crossing_delays needs at least one pinned node; got pinned = ()")
    if net.c <= 0:
        raise ParameterError(f"c: the pinning strength must be > 0, got {net.c!r}")
    n_log = _v.integer("n_log", n_log, minimum=2)
    per_period = _v.integer("per_period", per_period, minimum=1)
    return _sweep.sweep_crossings(net, parameter, n_log, per_period)


def exact_delay_margin(net, parameter="tau_p", rtol=SWEEP_RTOL):
    """Deprecated alias of ``delay_margin(net, parameter, method="sweep", rtol=rtol)``.

    .. deprecated:: 0.2
       Use :func:`delay_margin` with ``method="sweep"``; this alias will be removed in the
       next release.  It returns the same :class:`DelayMargin`.
    """
    warnings.warn("pinsym.margins.exact_delay_margin is deprecated; use "
                  "pinsym.margins.delay_margin(net, method='sweep')", DeprecationWarning,
                  stacklevel=2)
    return delay_margin(net, parameter, method="sweep", rtol=rtol)
