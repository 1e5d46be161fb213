"""Exact pinning-delay margins, and checks of the paper's delay criteria against the engine.

=================================  ==========================================================
:func:`crossing_delays`            all pinning delays at which a root sits on the imaginary
                                   axis (frequency sweep of ``[Delta_0(j w)^{-1}]_PP``)
:func:`exact_delay_margin`         the smallest destabilising ``tau_p`` (engine-certified)
:func:`degree_l_network`           one pinned node of degree ``l``: star hub or node of K_{l+1}
:func:`gershgorin_margin_table`    ``H(c, l)`` of Proposition 1 against exact margins
:func:`lambert_engine_comparison`  Proposition single_pin_thm2's Lambert-W roots vs the engine
=================================  ==========================================================

These are the computations behind notebooks ``01-gershgorin-delay-bound`` and
``03-lambert-w-homogeneous``.

Two exact delay margins, one result type
----------------------------------------
:func:`exact_delay_margin` (a frequency sweep over the band where crossings can occur, then
root counts at ``tau_p = 0``, half and ``1 -+ gap`` times the first crossing) and
:func:`pinsym.charts.delay_margin` (a march of the delay with root counts, then Newton on
``Delta(j omega; tau) v = 0``) share no step but the engine's root count, and they have
different weaknesses: a march could step over a narrow window of instability, which the sweep
cannot; the sweep works with ``tau_p`` only and with dense ``n x n`` solves, the march and
its continuation (:func:`pinsym.charts.stability_boundary`) also with ``tau_r`` and sparse
networks.  Both are kept as cross-checks of each other (``tests/test_margins.py`` compares
them) and both return :class:`pinsym.charts.DelayMargin`, with ``method`` naming the
algorithm (``"sweep+count"`` here).

Examples
--------
>>> from pinsym.margins import degree_l_network, exact_delay_margin
>>> net = degree_l_network("star", 1, c=1.0)          # 2-node path, one end pinned
>>> round(exact_delay_margin(net).value, 7)           # = tau_p^M of Prop. single_pin_thm1
3.2809586

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize as so

from .charts import DelayMargin
from .criteria import gershgorin_delay_bound, lambert_w_roots
from .errors import AssumptionError, ConvergenceError, ParameterError
from .model import PinnedNetwork
from .spectrum import count_roots_right_of, dominant_root, is_stable, rightmost_roots

__all__ = ["Crossing", "DelayMargin", "crossing_delays", "exact_delay_margin", "degree_l_network",
           "MarginRow", "gershgorin_margin_table", "LambertComparison",
           "lambert_engine_comparison"]

#: Points of the log-spaced part of the frequency sweep of :func:`crossing_delays`.
SWEEP_LOG = 1500
#: Relative distances from the margin at which stability / instability is certified (the
#: first at which the argument principle is not troubled by a root near the axis).
CERTIFY_GAPS = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
#: Points per period ``2 pi / tau_r`` of the linear part of the sweep (``tau_r > 0``).
SWEEP_PER_PERIOD = 24


@dataclass(frozen=True)
class Crossing:
    """A root ``j omega`` (``omega > 0``) of ``det Delta`` at pinning delay ``tau_p``."""

    tau_p: float
    omega: float


def crossing_delays(net, n_log=SWEEP_LOG, per_period=SWEEP_PER_PERIOD):
    """Pinning delays ``tau_p`` (ascending) at which ``det Delta`` has a root ``j omega``.

    Parameters
    ----------
    net : PinnedNetwork
        At least one pinned node and ``c > 0``; ``net.tau_r`` is used, ``net.tau_p`` is not.
    n_log, per_period : int
        Sweep resolution: ``n_log`` log-spaced frequencies, plus ``per_period`` points per
        period ``2 pi / tau_r`` of ``e^{-j omega tau_r}`` when ``tau_r > 0``.

    Returns
    -------
    list of Crossing
        For every crossing frequency ``omega > 0`` the smallest ``tau_p > 0``; sorted by
        ``tau_p``.  The later crossings ``tau_p + 2 pi k / omega`` are not listed.

    Notes
    -----
    With ``M(w) = j w I + K - A e^{-j w tau_r}`` (nonsingular for ``w != 0``: strict
    diagonal dominance) and ``P`` the pinned set, ``det(M + c z D) = det M det(I + c z G)``
    with ``G = [M^{-1}]_{PP}``, so ``j w`` is a root for ``z = e^{-j w tau_p}`` iff
    ``-1/(c z)`` is an eigenvalue ``g`` of ``G(w)`` with ``|c g| = 1``; then
    ``tau_p = (-arg(-1/(c g)) mod 2 pi) / w``.  Varah's bound
    ``||M^{-1}||_inf <= 1 / min_i (sqrt(w**2 + L_ii**2) - L_ii)`` confines the crossings to
    ``w**2 <= c**2 + 2 c max L_ii`` (the band of Proposition 1).  The sorted moduli
    ``|g|_(1) >= |g|_(2) >= ...`` are continuous in ``w``; each change of sign of
    ``c |g|_(k) - 1`` on the sweep is refined with Brent's method.  For a single pinned node
    and ``tau_r = 0`` this is eq. (TT) of Proposition single_pin_thm1.

    Examples
    --------
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=2.0)      # y' = -2 y(t - tau_p)
    >>> [round(x.tau_p, 12) for x in crossing_delays(net)]   # pi / (2 c)
    [0.785398163397]
    """
    if net.m == 0:
        raise AssumptionError("crossing_delays needs at least one pinned node; got pinned = ()")
    if net.c <= 0:
        raise ParameterError(f"c: the pinning strength must be > 0, got {net.c!r}")
    K = np.asarray(net.degrees, dtype=float)
    A = np.asarray(net.A.toarray() if net.is_sparse else net.A, dtype=float)
    P = list(net.pinned)
    c, tr = float(net.c), float(net.tau_r)
    w_max = np.sqrt(c * c + 2 * c * K.max()) * (1 + 1e-9) + 1e-12
    w_min = w_max * 1e-9
    grid = [np.geomspace(w_min, w_max, int(n_log))]
    if tr > 0:
        grid.append(np.linspace(w_min, w_max, int(np.ceil(w_max * tr / (2 * np.pi) * per_period)) + 2))
    ws = np.unique(np.concatenate(grid))

    def moduli(w):
        return np.sort(np.abs(np.linalg.eigvals(_G(w, K, A, P, tr))))[::-1]

    mods = np.array([moduli(w) for w in ws])
    out = []
    for k in range(len(P)):
        f = c * mods[:, k] - 1
        for i in np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1])):
            w = so.brentq(lambda x: c * moduli(x)[k] - 1, ws[i], ws[i + 1], xtol=1e-15, rtol=1e-14)
            g = np.linalg.eigvals(_G(w, K, A, P, tr))
            gk = g[np.argmin(np.abs(c * np.abs(g) - 1))]
            phase = np.mod(-np.angle(-1 / (c * gk)), 2 * np.pi)
            out.append(Crossing(tau_p=float(phase / w), omega=float(w)))
    return sorted(out, key=lambda x: x.tau_p)


def exact_delay_margin(net, parameter="tau_p", rtol=1e-3):
    """The smallest pinning delay that destabilises ``net`` (its other parameters fixed).

    Parameters
    ----------
    net : PinnedNetwork
        Stable at ``tau_p = 0`` (hypothesis (H) suffices); ``net.tau_p`` is ignored.
    parameter : {"tau_p"}
        Only the pinning delay is supported.
    rtol : float
        Largest accepted relative half-width of the engine-certified bracket.

    Returns
    -------
    DelayMargin
        :class:`pinsym.charts.DelayMargin` with ``method = "sweep+count"``,
        ``status = "crossing"``, ``parameter = "tau_p"``: ``value`` is the first crossing of
        the sweep (accurate to about ``1e-12`` relative), ``omega`` its frequency, ``bracket``
        ``value * (1 -+ gap)`` with ``gap`` (also :attr:`~pinsym.charts.DelayMargin.gap`) the
        first of ``CERTIFY_GAPS`` at which the count could be certified (it refuses to work
        with a root within rounding of the imaginary axis), ``evaluations`` the engine calls
        (``count_roots_right_of``).  ``speed`` and ``residual`` are not computed (NaN).

    Raises
    ------
    AssumptionError
        If ``net`` is not stable at ``tau_p = 0`` or no node is pinned.
    ConvergenceError
        If the engine does not confirm the sweep's first crossing to ``rtol``.

    Notes
    -----
    The candidate is the first crossing ``tau_0`` of :func:`crossing_delays` (exact up to the
    sweep resolution and the Brent tolerance, about ``1e-12``).  The engine's root count in
    ``Re lam > 0`` (:func:`pinsym.spectrum.count_roots_right_of`, argument principle, no
    search involved) must then be zero at ``tau_p = 0``, ``0.5`` and
    ``1 - gap`` times ``tau_0``, and nonzero at ``1 + gap`` times ``tau_0``, for the first
    ``gap`` of ``CERTIFY_GAPS`` at which the count works (``gap <= rtol`` required).

    Why not a march of ``is_stable`` plus bisection: (1) a march cannot exclude a narrow
    instability window between two samples; (2) :func:`pinsym.spectrum.is_stable` certifies
    at an ``alpha < 0`` left of the dominant root, with a box growing like
    ``e^{-alpha tau_p}`` (about 10 s at ``tau_p = 5`` for a 6-node star), and
    ``dominant_root(..., verify=False)`` missed the crossing pair near ``49.7 j`` of a
    6-node star with ``c = 50``, ``tau_r = 1``; the count at ``alpha = 0`` costs ~0.03 s.

    Examples
    --------
    >>> r = exact_delay_margin(PinnedNetwork([[0.0]], pinned=[0], c=1.0))
    >>> round(r.value, 7), round(r.omega, 6)        # y' = -y(t - tau): pi / 2, omega = 1
    (1.5707963, 1.0)
    """
    if parameter != "tau_p":
        raise ParameterError(f"parameter: only 'tau_p' is supported, got {parameter!r}")
    if not 0 < rtol < 1e-2:
        raise ParameterError(f"rtol: expected a number in (0, 1e-2), got {rtol!r}")
    calls = [0]

    def stable(t):
        calls[0] += 1
        return count_roots_right_of(net.replace(tau_p=float(t)), 0.0) == 0

    if not stable(0.0):
        raise AssumptionError("exact_delay_margin: the network is not stable at tau_p = 0 "
                              "(hypothesis (H) fails?)")
    cands = crossing_delays(net)
    if not cands:
        raise ConvergenceError("exact_delay_margin: the frequency sweep found no crossing", {})
    t0, w0 = cands[0].tau_p, cands[0].omega
    for f in (0.5,):
        if not stable(f * t0):
            raise ConvergenceError("exact_delay_margin: the engine finds the network unstable "
                                   "below the first crossing of the sweep",
                                   {"tau_p": f * t0, "sweep_first_crossing": t0})
    for gap in CERTIFY_GAPS:
        lo, hi = t0 * (1 - gap), t0 * (1 + gap)
        try:
            ok = stable(lo) and not stable(hi)
        except ConvergenceError:        # a root within rounding of the imaginary axis
            continue
        if ok:
            break
    else:
        raise ConvergenceError("exact_delay_margin: the engine does not confirm the sweep's "
                               "first crossing", {"tau_p": t0, "omega": w0})
    if gap > rtol:
        raise ConvergenceError(f"exact_delay_margin: the certified bracket has relative width "
                               f"{gap:.1e} > rtol = {rtol:.1e}", {"bracket": (lo, hi)})
    return DelayMargin(value=float(t0), omega=float(w0), bracket=(float(lo), float(hi)),
                       evaluations=calls[0], method="sweep+count", status="crossing",
                       parameter="tau_p")


def degree_l_network(kind, l, c=1.0, tau_r=0.0, tau_p=0.0):
    """A network whose single pinned node (index 0) has degree ``l``.

    Parameters
    ----------
    kind : {"star", "complete"}
        ``"star"``: the hub of a star with ``l`` leaves (``n = l + 1``); ``"complete"``: a
        node of the complete graph ``K_{l+1}`` (``l``-regular).  For ``l = 1`` both are the
        2-node path.
    l : int
        Degree ``>= 1`` of the pinned node.

    Examples
    --------
    >>> net = degree_l_network("complete", 3)
    >>> net.n, net.pinned, net.degrees.tolist()
    (4, (0,), [3.0, 3.0, 3.0, 3.0])
    """
    from .graphs import builtin_graph

    if kind not in ("star", "complete"):
        raise ParameterError(f"kind: expected 'star' or 'complete', got {kind!r}")
    if isinstance(l, bool) or not isinstance(l, (int, np.integer)) or l < 1:
        raise ParameterError(f"l: expected an integer >= 1, got {l!r}")
    spec = f"star:{int(l)}" if kind == "star" else f"complete:{int(l) + 1}"
    return PinnedNetwork.from_graph(builtin_graph(spec), pinned=[0], c=c, tau_r=tau_r, tau_p=tau_p)


@dataclass(frozen=True)
class MarginRow:
    """One row of :func:`gershgorin_margin_table`: ``ratio = exact / H``."""

    kind: str
    l: int
    c: float
    tau_r: float
    H: float
    exact: float
    omega: float
    ratio: float


def gershgorin_margin_table(cases):
    """``H(c, l)`` (Proposition 1) against the exact margin, for many networks.

    Parameters
    ----------
    cases : iterable of (kind, l, c, tau_r)
        ``kind`` as in :func:`degree_l_network`.

    Returns
    -------
    list of MarginRow

    Examples
    --------
    >>> [(r.kind, r.l, round(r.ratio, 4)) for r in gershgorin_margin_table([("star", 1, 1.0, 0.0)])]
    [('star', 1, 2.9327)]
    """
    rows = []
    for kind, l, c, tau_r in cases:
        net = degree_l_network(kind, l, c=c, tau_r=tau_r)
        H = gershgorin_delay_bound(float(c), float(l))
        m = exact_delay_margin(net)
        rows.append(MarginRow(kind=kind, l=int(l), c=float(c), tau_r=float(tau_r), H=H,
                              exact=m.value, omega=m.omega, ratio=m.value / H))
    return rows


@dataclass(frozen=True)
class LambertComparison:
    """Result of :func:`lambert_engine_comparison`.

    Attributes
    ----------
    lambert : numpy.ndarray
        ``lambert_w_roots(net, branches)``, shape ``(len(branches), n)``.
    branches : tuple of int
    engine : tuple of complex
        ``rightmost_roots(net, k)`` values.
    branch_of : tuple of int
        For each engine root, the branch of its nearest Lambert root.
    distance : tuple of float
        ``|engine - nearest Lambert| / max(1, |engine|)``.
    rightmost_lambert : complex
        The finite Lambert root of largest real part (of a conjugate pair, ``Im >= 0``).
    lambert_stable, engine_stable : bool
        ``Re rightmost_lambert < 0`` and :func:`pinsym.spectrum.is_stable`.
    """

    lambert: np.ndarray
    branches: tuple
    engine: tuple
    branch_of: tuple
    distance: tuple
    rightmost_lambert: complex
    lambert_stable: bool
    engine_stable: bool

    @property
    def max_distance(self):
        return max(self.distance)


def lambert_engine_comparison(net, k=12, branches=range(-3, 4)):
    """Match the engine's ``k`` rightmost roots to the Lambert-W roots (Prop. single_pin_thm2).

    Parameters
    ----------
    net : PinnedNetwork
        ``tau_r = tau_p``, all ``L_ii`` equal (see :func:`pinsym.criteria.lambert_w_roots`).
    k : int
        Engine roots wanted (:func:`pinsym.spectrum.rightmost_roots`).
    branches : iterable of int

    Returns
    -------
    LambertComparison

    Notes
    -----
    The Lambert verdict "stable iff every Lambert root has ``Re < 0``" needs only the
    principal branch: for real or complex ``mu`` the root of largest real part of
    ``tau (lam + l) e^{tau (lam + l)} = mu tau e^{l tau}`` is ``W_0`` (branch 0 of the
    Lambert function has the largest real part), so ``branches`` must contain 0.

    Examples
    --------
    >>> net = PinnedNetwork([[1., -1.], [-1., 1.]], pinned=[0], c=1.0, tau_r=0.5, tau_p=0.5)
    >>> r = lambert_engine_comparison(net, k=4)
    >>> r.max_distance < 1e-12, r.lambert_stable == r.engine_stable == True
    (True, True)
    """
    branches = tuple(int(b) for b in branches)
    if 0 not in branches:
        raise ParameterError(f"branches: must contain the principal branch 0, got {branches}")
    W = lambert_w_roots(net, branches=branches)
    finite = np.isfinite(W)
    flat, bidx = W[finite], np.nonzero(finite)[0]
    eng = tuple(complex(r.value) for r in rightmost_roots(net, k))
    branch_of, dist = [], []
    for z in eng:
        j = int(np.argmin(np.abs(flat - z)))
        branch_of.append(branches[bidx[j]])
        dist.append(float(abs(flat[j] - z) / max(1.0, abs(z))))
    top = flat[np.isclose(flat.real, flat.real.max(), rtol=0, atol=1e-12 * max(1.0, abs(flat.real.max())))]
    right = complex(top[np.argmax(top.imag)])          # of a conjugate pair, Im >= 0
    return LambertComparison(lambert=W, branches=branches, engine=eng, branch_of=tuple(branch_of),
                             distance=tuple(dist), rightmost_lambert=right,
                             lambert_stable=bool(right.real < 0), engine_stable=is_stable(net))


# ---------------------------------------------------------------------------- private helpers
def _G(w, K, A, P, tr):
    """``[M(w)^{-1}]_{PP}``, ``M(w) = j w I + diag(K) - A e^{-j w tr}``."""
    M = -A * np.exp(-1j * w * tr)
    M[np.diag_indices_from(M)] += 1j * w + K
    E = np.zeros((len(K), len(P)))
    E[P, np.arange(len(P))] = 1.0
    return np.linalg.solve(M, E)[P, :]
