"""The claims of Section III: Proposition 1 and the ``\\ignore{}`` block after it."""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from ...criteria import gershgorin_delay_bound, tau_p_star
from ...errors import ParameterError
from ...margins import delay_margin
from ...model import PinnedNetwork
from ...spectrum import count_roots_right_of
from ..instance import network
from .claims import Claim, _below, _claim, _g, _is
from .shared import C_SINGLE, DIGRAPH_3Z_EDGES, PinnedNodeScan, _digraph_network, _paper_single_pin, pinned_node_scan

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["check_prop1_sup", "check_prop1_bound", "check_h_decreasing", "check_degree_advice"]


# ================================================================== Proposition 1 (Section III)
@functools.lru_cache(maxsize=1)
def _F_numpy():
    """Eq. (F) as derived in :func:`pinsym.symbolic.gershgorin_F`, lambdified to numpy."""
    import sympy as sp

    from ... import symbolic as sy

    return sp.lambdify((sy.omega, sy.c, sy.l, sy.tau), sy.gershgorin_F(), "numpy")


def _min_F(c, l, taus, n_omega):
    """``min_omega F(omega, c, l, tau)`` on a grid of the band, and a bound on its grid error.

    Outside the band ``(omega**2 - c**2)**2 <= 4 c**2 l**2`` eq. (F) is positive for every tau
    (:func:`pinsym.symbolic.gershgorin_first_zero`), so the band is where the minimum is; with
    ``|dF/domega| <= 2 omega + 2 c (1 + tau (l + omega))`` the true minimum exceeds the grid's
    minus half a grid step times that bound.
    """
    w = np.linspace(math.sqrt(max(0.0, c * c - 2 * c * l)), math.sqrt(c * c + 2 * c * l), n_omega)
    F = _F_numpy()(w[:, None], c, l, np.asarray(taus)[None, :])
    h = w[1] - w[0] if n_omega > 1 else 0.0
    lip = 2 * w[-1] + 2 * c * (1 + np.asarray(taus) * (l + w[-1]))
    return F.min(axis=0), lip * h / 2


_PROP1_SUP = ("tau_p^* = sup{tau : min_omega min_{i in D} F(omega, c, L_ii, tau) > 0} is a stability bound: "
              "stable for every tau_p < tau_p^*. Reading: the sup as printed (against the first zero, which the "
              "proof needs)")


def check_prop1_sup(net: PinnedNetwork | None = None, *, tau_max: float = 12.0, n_tau: int = 2400,
                    n_omega: int = 2001) -> Claim:
    """Prop. 1, eq. (taup): ``tau_p^*`` as the printed ``sup`` against the first zero of ``min F``.

    The set ``{tau : min_omega min_i F > 0}`` is computed on a grid of ``tau`` in
    ``(0, tau_max H]`` (``H`` = the first zero, :func:`pinsym.gershgorin_delay_bound`), ``min F``
    over a grid of the band with a proved error bound (a grid point counts as inside the set only
    if the grid minimum exceeds the bound).  If the set extends beyond ``H`` (a window after
    the first zero), the certified root count at a delay inside that window says whether the
    ``sup`` reading is a valid bound there.

    Parameters
    ----------
    net : PinnedNetwork, optional
        Default: the paper's network with its lowest-index node of degree 1 pinned, ``c = 4.48``
        (``tau_r = 0``; Prop. 1 holds for every ``tau_r``).
    tau_max : float
        The grid ends at ``tau_max H``.
    n_tau, n_omega : int
        Grid sizes.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.tau_p_star` (no pinned node, (H) fails).
    """
    if net is None:
        base = _paper_single_pin()
        leaf = int(np.flatnonzero(np.rint(base.degrees) == 1)[0])
        net = base.replace(pinned=[leaf])
    c = float(net.c)
    H = tau_p_star(net)
    taus = np.linspace(H / 100, tau_max * H, n_tau)
    G = np.full(taus.shape, np.inf)
    err = np.zeros(taus.shape)
    for l in sorted({float(net.degrees[i]) for i in net.pinned}):
        g, e = _min_F(c, l, taus, n_omega)
        worse = g - e < G - err
        G, err = np.where(worse, g, G), np.where(worse, e, err)
    proven = G > err
    beyond = proven & (taus > H * (1 + 1e-9))
    first_ok = count_roots_right_of(net.replace(tau_p=0.999 * H)) == 0
    if not beyond.any():
        return _claim("prop1-sup", "Prop. 1, eq. (taup)", _PROP1_SUP, first_ok,
                      f"min F > 0 holds on (0, H) only: sup = first zero H = {_g(H)}; "
                      f"stable at 0.999 H: {first_ok}", {"H (first zero)": H, "stable at 0.999 H": first_ok})
    idx = np.flatnonzero(beyond)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    t_gap = float(taus[runs[0][len(runs[0]) // 2]])
    sup_low = float(taus[idx[-1]])
    count = count_roots_right_of(net.replace(tau_p=t_gap))
    evidence = (f"node(s) {list(net.pinned)} of degree {sorted({int(round(net.degrees[i])) for i in net.pinned})}, "
                f"c = {_g(c)}: first zero H = {_g(H)}, but min F > 0 again on {len(runs)} window(s) beyond it, "
                f"so sup >= {_g(sup_low)} (grid to {_g(tau_max)} H); at tau_p = {_g(t_gap)} (inside the first "
                f"window, below the sup) the certified count finds {count} root(s) with Re > 0; at 0.999 H: "
                f"{'stable' if first_ok else 'unstable'}")
    return _claim("prop1-sup", "Prop. 1, eq. (taup)", _PROP1_SUP, count == 0, evidence,
                  {"H (first zero)": H, "sup lower bound": sup_low, "tau_p in window": t_gap,
                   "roots Re > 0 at tau_p in window": count, "stable at 0.999 H": first_ok},
                  condition="tau_p^* read as the first zero of min_omega F (the \\ignore{} block's H(c, l), "
                            "'the smallest positive solution'), not the sup",
                  holds_under_condition=first_ok)


def check_prop1_bound(nets: Sequence[PinnedNetwork] | None = None,
                      tau_rs: Sequence[float] = (0.0, 0.1, 1.0)) -> Claim:
    """Prop. 1: ``tau_p < tau_p^*`` (first zero) gives stability for every ``tau_r``.

    Parameters
    ----------
    nets : sequence of PinnedNetwork, optional
        Default: the paper's network (30 % pinned, ``c = 1``), the 2-node path pinned at one
        end (``c = 4.48``) and the weighted digraph :data:`DIGRAPH_3Z_EDGES` (node 3, ``c = 8``).
    tau_rs : sequence of float
        Transmission delays tried.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.tau_p_star`.
    """
    if nets is None:
        nets = [network(c=1.0, tau_r=0.0, tau_p=0.0)[0],
                PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=C_SINGLE),
                _digraph_network(DIGRAPH_3Z_EDGES, [3], c=8.0)]
    counts, ratios = [], []
    for net in nets:
        ts = tau_p_star(net)
        counts += [count_roots_right_of(net.replace(tau_p=0.999 * ts, tau_r=float(tr))) for tr in tau_rs]
        if net.n <= 10:      # the exact margin is cheap on the small ones (sweep: sees every window)
            ratios.append(delay_margin(net.replace(tau_r=float(tau_rs[-1])), method="sweep").value / ts)
    # exact >= tau_p^*, to the 1e-9 of the margin's Newton refinement (a single pinned node of degree 0
    # has margin = tau_p^* = pi/(2c) exactly, the bound is sharp there)
    ok = max(counts) == 0 and all(r >= 1 - 1e-9 for r in ratios)
    evidence = (f"{len(nets)} networks x tau_r in {list(tau_rs)}: roots with Re > 0 at 0.999 tau_p^*: "
                f"{max(counts)} (max over {len(counts)} certified counts)"
                + (f"; exact margin / tau_p^* = {', '.join(_g(r) for r in ratios)} on the small ones "
                   f"(tau_r = {_g(tau_rs[-1])}, frequency sweep)"
                   if ratios else ""))
    return _claim("prop1-bound", "Prop. 1", "If tau_p < tau_p^* (the first zero of min F), the system is "
                  "stable for all tau_r >= 0", ok, evidence,
                  {"max roots Re > 0 at 0.999 tau_p^*": max(counts), "cases": len(counts),
                   "min exact margin / tau_p^*": min(ratios) if ratios else float("nan")})


def check_h_decreasing(ratios: Sequence[float] | None = None) -> Claim:
    """The ``\\ignore{}`` block after Prop. 1: ``H(c, l)`` decreases in ``c`` and in ``l``.

    Eq. (F) scales: ``F(omega, c, l, tau) = c**2 F(omega/c, 1, l/c, c tau)``, so
    ``H(c, l) = h(l/c)/c`` with ``h(r) = H(1, r)``; ``H`` decreases in ``l`` iff ``h`` decreases
    and in ``c`` iff ``r h(r)`` increases.  Checked: the scaling at three points, ``h`` on a grid
    of ``r`` (12 decades, and ``r = 0``), and the two panels of Fig. Fig1 directly.

    Parameters
    ----------
    ratios : sequence of float, optional
        The grid of ``r = l / c`` (default 25 points log-spaced on ``[1e-6, 1e6]``).

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For a negative ratio.
    """
    rs = np.geomspace(1e-6, 1e6, 25) if ratios is None else np.asarray(ratios, dtype=float)
    if np.any(rs < 0):
        raise ParameterError(f"ratios: expected values >= 0, got {rs.tolist()}")
    scale = max(abs(gershgorin_delay_bound(c, l) * c / gershgorin_delay_bound(1.0, l / c) - 1)
                for c, l in ((0.1, 0.3), (4.48, 1.0), (7.0, 20.0)))
    h = np.array([gershgorin_delay_bound(1.0, 0.0)] + [gershgorin_delay_bound(1.0, float(r)) for r in rs])
    r = np.concatenate([[0.0], rs])
    in_l, in_c = bool(np.all(np.diff(h) < 0)), bool(np.all(np.diff(r * h) >= 0) and np.all(np.diff(r[1:] * h[1:]) > 0))
    cs = np.geomspace(0.05, 50.0, 9)
    panel_a = np.array([gershgorin_delay_bound(float(c), 5.0) for c in cs])
    panel_b = np.array([gershgorin_delay_bound(1.0, float(l)) for l in range(0, 31, 5)])
    panels = bool(np.all(np.diff(panel_a) < 0) and np.all(np.diff(panel_b) < 0))
    ok = in_l and in_c and panels and scale <= 1e-9
    evidence = (f"scaling H(c, l) = H(1, l/c)/c: relative error {_is(scale, 1e-12)}; h(r) = H(1, r) strictly "
                f"decreasing on r in {{0}} u [{_g(r[1])}, {_g(r[-1])}] ({len(r)} points): {in_l}; r h(r) increasing: "
                f"{in_c}; "
                f"Fig1 panels (H(c, 5), c in [0.05, 50]; H(1, l), l = 0..30) decreasing: {panels}")
    return _claim("h-decreasing", "\\ignore{} block after Prop. 1, Fig. Fig1",
                  "H(c, l) decreases with respect to both c and l", ok, evidence,
                  {"scaling error": _below(scale, 1e-12), "h(0) = pi/2": float(h[0]), "decreasing in l": in_l,
                   "decreasing in c": in_c, "grid points": len(r)})


def check_degree_advice(scan: PinnedNodeScan | None = None) -> Claim:
    """The ``\\ignore{}`` block: "a larger tau_p^* requires ... pinning lower-degree nodes".

    Parameters
    ----------
    scan : PinnedNodeScan, optional
        Default :func:`pinned_node_scan` (the paper's network, one node pinned, ``c = 4.48``).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinned_node_scan`.
    """
    scan = pinned_node_scan() if scan is None else scan
    d, H, t = scan.degrees, scan.gershgorin, scan.tau_derived
    pairs = [(i, j) for i in range(len(d)) for j in range(len(d)) if d[i] < d[j]]
    bound_ok = all(H[i] > H[j] for i, j in pairs)
    bad = [(i, j) for i, j in pairs if t[i] <= t[j]]
    i, j = min(bad, key=lambda ij: (d[ij[0]], -d[ij[1]])) if bad else (None, None)
    evidence = (f"c = {_g(scan.c)}, {len(d)} single pinned nodes of degrees {sorted(set(d.tolist()))}: "
                f"tau_p^* = H(c, degree) decreases with the degree: {bound_ok}; the exact admissible delay "
                f"(tau_p^M, derived weights) is smaller for the lower degree in {len(bad)} of {len(pairs)} pairs"
                + (f", e.g. node {scan.nodes[i]} (degree {d[i]}): {_g(t[i])} against node {scan.nodes[j]} "
                   f"(degree {d[j]}): {_g(t[j])}" if bad else ""))
    return _claim("degree-advice", "\\ignore{} block after Prop. 1",
                  "The larger the degree of the pinned node, the smaller tau_p^*; equivalently, a larger admissible "
                  "pinning delay requires pinning lower-degree nodes. Reading: also for the exact admissible delay "
                  "of one pinned node, not only for the bound", bound_ok and not bad, evidence,
                  {"bound ordered by degree": bound_ok, "discordant pairs (exact)": len(bad), "pairs": len(pairs)},
                  condition="for the bound tau_p^* = H(c, degree) only, not for the exact admissible delay",
                  holds_under_condition=bound_ok)


