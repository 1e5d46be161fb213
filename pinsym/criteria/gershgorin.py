"""Proposition 1 of Lu & Atay [1]_: the Gershgorin delay bound ``H(c, l)`` and ``tau_p^*``.

=================================  ==========================================================
:func:`gershgorin_delay_bound`     ``H(c, l)`` behind Proposition 1 (eqs. F, taup)
:func:`tau_p_star`                 Proposition 1's ``tau_p^*`` = min over pinned nodes of ``H``
=================================  ==========================================================


References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mpmath as mp

from .. import _validate as _v
from ..errors import AssumptionError, ConvergenceError

__all__ = ["gershgorin_delay_bound", "tau_p_star", "GERSHGORIN_SCAN"]

if TYPE_CHECKING:
    from collections.abc import Iterable

    from ..model import PinnedNetwork


#: Scan points of the Gershgorin band (only seeds: every discrete local minimum is refined).
GERSHGORIN_SCAN = 96


def gershgorin_delay_bound(c: float, l: float, dps: int | None = None) -> float | mp.mpf:
    """``H(c, l)``: the smallest ``tau > 0`` at which ``min_omega F(omega, c, l, tau) = 0``.

    Parameters
    ----------
    c : float
        Pinning strength, ``> 0``.
    l : float
        In-degree ``L_ii`` of the pinned node, ``>= 0``.
    dps : int, optional
        Decimal digits.  Default: computed at 30 digits and returned as a ``float``; with
        ``dps`` given, an ``mpmath.mpf`` accurate to about ``dps`` digits.

    Returns
    -------
    float or mpmath.mpf

    Raises
    ------
    ParameterError
        If ``c <= 0``, ``l < 0`` or ``dps`` is not an integer ``>= 15``.
    ConvergenceError
        If the tangency could not be refined (not expected).

    Notes
    -----
    Eq. (taup) of [1]_ writes a ``sup``; the proof of Proposition 1 needs the first ``tau`` at
    which ``F`` of eq. (F) touches zero, which is what is computed.  For fixed ``omega``,
    ``F = c**2 + omega**2 + 2 c R cos(omega tau + phi)`` (``R = sqrt(l**2 + omega**2)``,
    ``phi = atan2(omega, l)``) first vanishes at ``tau_1(omega)``
    (:func:`pinsym.symbolic.gershgorin_first_zero`), which exists only on the band
    ``(omega**2 - c**2)**2 <= 4 c**2 l**2``; outside it ``F > 0`` for every ``tau``
    (so also outside the cruder ``(|omega| - c)**2 > 2 c l``).  Hence
    ``H = min_band tau_1``.  Towards both band edges ``tau_1`` rises with infinite slope
    (``acos`` at ``-1``), and at ``omega -> 0`` it tends to ``+inf``, so the minimum is
    interior, where ``F = dF/domega = 0`` (the tangency).  A scan of ``tau_1`` at the working
    precision (``GERSHGORIN_SCAN`` points of the band) seeds :func:`mpmath.findroot` on the
    tangency system at every discrete local minimum (at most 4); a Newton result is accepted
    only inside the seed's grid cell, with ``d2F/domega2 >= 0``, below the scanned value and
    equal to ``tau_1`` there (the *first* zero), otherwise golden-section search on ``tau_1``
    in that cell is used.  The smallest value is returned.  (In our checks ``tau_1`` had a
    single minimum on the band for ``c, l`` in ``[1e-3, 1e3]``.)  ``l = 0`` gives
    ``pi / (2 c)`` exactly.

    Examples
    --------
    >>> import mpmath as mp
    >>> with mp.workdps(30):
    ...     print(gershgorin_delay_bound(2, 0, dps=30) - mp.pi / 4)
    0.0
    >>> round(gershgorin_delay_bound(1.0, 2.0), 10)
    0.9327524968
    """
    c = _v.real("c", c, minimum=0, strict=True, keep_mpf=True)
    l = _v.real("l", l, minimum=0, keep_mpf=True)
    work = _v.dps(dps, default=30)
    with mp.workdps(work + 10):
        cm, lm = mp.mpf(c), mp.mpf(l)
        H = mp.pi / (2 * cm) if lm == 0 else _gershgorin_tangency(cm, lm)
    if dps is None:
        return float(H)
    with mp.workdps(dps):
        return +H


def tau_p_star(net: PinnedNetwork, dps: int | None = None) -> float | mp.mpf:
    """Proposition 1's ``tau_p^*``: ``min_{i pinned} H(c, L_ii)``; stable for ``tau_p < tau_p^*``.

    Parameters
    ----------
    net : PinnedNetwork
    dps : int, optional
        As in :func:`gershgorin_delay_bound`.

    Returns
    -------
    float or mpmath.mpf
        ``tau_p^*`` (an ``mpf`` when ``dps`` is given).

    Raises
    ------
    AssumptionError
        If no node is pinned, or hypothesis (H) fails.
    ParameterError
        If ``net.c == 0``.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.star_graph(3), pinned=[0, 1], c=1.0)
    >>> tau_p_star(net) == gershgorin_delay_bound(1.0, 3.0)     # the hub has degree 3
    True
    """
    if net.m == 0:
        raise AssumptionError("Proposition 1 needs at least one pinned node; got pinned = ()")
    if not net.satisfies_H():
        raise AssumptionError("Proposition 1 needs hypothesis (H): the source components "
                              f"{net.unpinned_source_components(labels=net.has_labels)} have no pinned node")
    degrees = sorted({float(net.degrees[i]) for i in net.pinned})
    vals = [gershgorin_delay_bound(net.c, d, dps=dps) for d in degrees]
    return min(vals)


def _gershgorin_tangency(c, l):
    """``min_band tau_1(omega)`` at the current mp precision (``c, l > 0``).

    The scan runs at the working precision: in double, ``acos`` near ``-1`` loses half the
    digits, which for ``c / l > 1e5`` is more than the variation of ``tau_1`` on the band.
    """
    u_lo, u_hi = max(mp.mpf(0), c * c - 2 * c * l), c * c + 2 * c * l
    w_lo, w_hi = mp.sqrt(u_lo), mp.sqrt(u_hi)
    from .. import symbolic as sy  # (imported when first needed: sympy costs 0.7 s of import pinsym)

    tau1 = sy.lambdified("gershgorin_first_zero")
    N = GERSHGORIN_SCAN
    ws = [w_lo + (w_hi - w_lo) * (i + mp.mpf(1) / 2) / N for i in range(N)]
    taus = []
    for x in ws:
        v = tau1(x, c, l)
        taus.append(mp.re(v) if abs(mp.im(v)) == 0 and mp.isfinite(v) else mp.inf)
    idx = [i for i in range(N)
           if taus[i] <= (taus[i - 1] if i > 0 else mp.inf) and taus[i] <= (taus[i + 1] if i < N - 1 else mp.inf)]
    idx = sorted(idx, key=lambda i: taus[i])[:4]
    best = None
    for i in idx:
        lo = ws[i - 1] if i > 0 else w_lo
        hi = ws[i + 1] if i < N - 1 else w_hi
        val = _tangency_newton(c, l, ws[i], taus[i], lo, hi, tau1)
        if val is None:
            val = _golden_min(lambda x: mp.re(tau1(x, c, l)), lo, hi)
        if best is None or val < best:
            best = val
    if best is None or not mp.isfinite(best):
        raise ConvergenceError("gershgorin_delay_bound: the band scan found no finite tau",
                               {"c": c, "l": l})
    return best


def _tangency_newton(c, l, w0, t0, lo, hi, tau1):
    from .. import symbolic as sy

    F = sy.lambdified("F")
    Fw = sy.lambdified("dF_domega")
    Ft = sy.lambdified("dF_dtau")
    Fww = sy.lambdified("d2F_domega2")
    Fwt = sy.lambdified("d2F_domega_dtau")
    try:
        wr, tr = mp.findroot(lambda x, y: [F(x, c, l, y), Fw(x, c, l, y)], (w0, t0),
                             J=lambda x, y: [[Fw(x, c, l, y), Ft(x, c, l, y)],
                                             [Fww(x, c, l, y), Fwt(x, c, l, y)]])
    except (ValueError, ZeroDivisionError):
        return None
    wr, tr = mp.re(wr), mp.re(tr)
    tol = mp.mpf(10) ** (-mp.mp.dps + 8)
    if not (lo <= wr <= hi and tr > 0 and Fww(wr, c, l, tr) >= 0):
        return None
    if abs(tau1(wr, c, l) - tr) > tol * max(1, abs(tr)):   # a later zero, not the first one
        return None
    if tr > t0 * (1 + tol):                                 # not below the scanned value
        return None
    return tr


def _golden_min(f, lo, hi):
    g = (mp.sqrt(5) - 1) / 2
    a, b = lo, hi
    x1, x2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = f(x1), f(x2)
    tol = mp.mpf(10) ** (-(mp.mp.dps // 2) - 2) * max(1, abs(hi))
    for _ in range(400):
        if b - a < tol:
            break
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - g * (b - a)
            f1 = f(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + g * (b - a)
            f2 = f(x2)
    return min(f1, f2)
