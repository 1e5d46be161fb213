"""The claims of Section IV, pinning a single node: (eqnx11), Props. single_pin_thm1 and single_pin_thm2, the
Remark, the algorithm and Fig. single_region."""

from __future__ import annotations

from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from ... import _validate as _v
from ...criteria import GROUP_RTOL, single_pin_delay_bound, single_pin_modal_weights
from ...errors import ParameterError
from ...margins import delay_margin
from ...model import PinnedNetwork
from ...spectrum import count_roots_right_of, dominant_root
from .. import FIG_SINGLE_REGION
from ..tables import lambert_engine_comparison
from .claims import DERIVED_COND, PRINTED_COND, Claim, _below, _claim, _g, _is, _per_reading
from .shared import (DIGRAPH_3Z_EDGES, PinnedNodeScan, SinglePinComparison, _digraph_network, _paper_single_pin,
                     pinned_node_scan, single_pin_comparison)

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["check_eqnx11_definitions", "check_single_pin_bound", "check_zeta_xi_positive", "check_largest_z",
           "check_remark_pinned_node", "check_secular_degree", "check_tau_m_decreasing", "check_tau_m_approximates",
           "check_single_region_offset", "check_lambert"]


# ======================================================================= Section IV: one pin
def check_eqnx11_definitions(net: PinnedNetwork | None = None, lam: complex = 0.3 + 0.7j) -> Claim:
    """Eq. (eqnx11): with ``zeta``, ``xi`` as printed, (chsing) equals (eqnx1).

    Compared at one ``lam``: ``u_q^T (lam I + L)^{-1} u_q`` (a linear solve) against
    ``sum_i w_i / (lam + theta_i)`` with each reading's weights; and the exact weights of the
    path of 3 (SymPy residues) against the printed ``1/3``.

    Parameters
    ----------
    net : PinnedNetwork, optional
        One pinned node (default: the paper's network, node 0 pinned).
    lam : complex
        Where the two sides are compared (not a pole).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.criteria.single_pin_modal_weights`.
    """
    import sympy as sp

    from ...symbolic import modal_weights_exact

    net = _paper_single_pin() if net is None else net
    lam = complex(lam)
    q = net.pinned[0]
    L = np.asarray(net.L.toarray() if net.is_sparse else net.L, dtype=float)
    u = np.zeros(net.n)
    u[q] = 1.0
    lhs = np.linalg.solve(lam * np.eye(net.n) + L, u)[q]
    mism = {}
    for reading in ("derived", "printed"):
        th, wt = single_pin_modal_weights(net, reading=reading)
        mism[reading] = float(abs(np.sum(wt / (lam + th)) - lhs) / abs(lhs))
    P3 = sp.Matrix([[1, -1, 0], [-1, 2, -1], [0, -1, 1]])
    exact = modal_weights_exact(P3, 0)
    ok = mism["printed"] <= 1e-8          # rounding is ~1e-15 here; 1e-8 tells it from a different sum
    evidence = (f"node {q}, lam = {lam}: |sum w_i/(lam + theta_i) - u_q^T (lam + L)^-1 u_q| / |.| "
                f"{_is(mism['printed'], 1e-12)} with the printed weights, {_is(mism['derived'], 1e-12)} with the "
                f"derived ones; "
                f"path of 3, end node: exact residues {', '.join(f'{k}: {v}' for k, v in exact.items())} "
                f"(printed: 1/3 each)")
    return _claim("eqnx11-definitions", "eq. (eqnx11), (chsing)",
                  "zeta^T = u_q^T Q (the q-th left eigenvector) and xi = Q^-1 u_q (the q-th right eigenvector), "
                  "L = Q^-1 J Q, make (chsing) equal (eqnx1). (The derivation needs u_q^T Q^-1 and Q u_q: the q-th "
                  "components of the i-th eigenvectors)", ok, evidence,
                  {"relative mismatch printed": _below(mism["printed"], 1e-12),
                   "relative mismatch derived": _below(mism["derived"], 1e-12),
                   "path-3 exact weight of theta = 1": str(exact.get(sp.Integer(1)))})


def check_single_pin_bound(scan: PinnedNodeScan | None = None, net: PinnedNetwork | None = None) -> Claim:
    """Prop. single_pin_thm1: stable for ``tau_p < tau_p^M``, under each reading of (eqnx11).

    A node where the printed ``tau_p^M`` exceeds the derived one (= the exact first crossing)
    is tested by the certified count midway between the two; the derived bound by the count at
    ``0.999 tau_p^M`` for every node of the scan, and on the digraph :data:`DIGRAPH_3Z_EDGES`
    (node 3, ``c = 8``, mixed-sign weights) against the exact margin (frequency sweep).

    Parameters
    ----------
    scan : PinnedNodeScan, optional
        Default :func:`pinned_node_scan` (the paper's network, ``c = 4.48``).
    net : PinnedNetwork, optional
        The network of the scan (default: the paper's, ``c = 4.48``).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.single_pin_delay_bound`.
    """
    net = _paper_single_pin() if net is None else net
    scan = pinned_node_scan(net) if scan is None else scan
    derived_counts = [count_roots_right_of(net.replace(pinned=[int(i)], tau_p=0.999 * t))
                      for i, t in zip(scan.nodes, scan.tau_derived)]
    dg = _digraph_network(DIGRAPH_3Z_EDGES, [3], c=8.0)
    dg_bound = float(single_pin_delay_bound(dg).tau_p)
    dg_exact = delay_margin(dg, method="sweep").value
    derived_ok = max(derived_counts) == 0 and abs(dg_bound / dg_exact - 1) <= 1e-8
    above = np.flatnonzero(scan.tau_printed > scan.tau_derived * (1 + 1e-6))
    if above.size:
        k = int(above[np.argmax(scan.tau_printed[above] / scan.tau_derived[above])])
        t_mid = 0.5 * (scan.tau_derived[k] + scan.tau_printed[k])
        count = count_roots_right_of(net.replace(pinned=[int(scan.nodes[k])], tau_p=t_mid))
        printed_ok = count == 0
        printed_text = (f"printed: node {scan.nodes[k]} (degree {scan.degrees[k]}) has tau_p^M = "
                        f"{_g(scan.tau_printed[k])} above the exact crossing {_g(scan.tau_derived[k])}, and at "
                        f"tau_p = {_g(t_mid)} the certified count finds {count} root(s) with Re > 0")
    else:
        k, t_mid, count, printed_ok = None, float("nan"), 0, True
        printed_text = "printed: below the derived bound at every node of the scan"
    hold, cond_ok, cond = _per_reading(derived_ok, printed_ok, DERIVED_COND, PRINTED_COND)
    evidence = (f"c = {_g(scan.c)}; derived: stable at 0.999 tau_p^M for all {len(scan.nodes)} nodes scanned, "
                f"and on the digraph (mixed-sign weights) tau_p^M = {_g(dg_bound, 6)} = exact margin "
                f"{_g(dg_exact, 6)}: {derived_ok}; {printed_text}")
    return _claim("single-pin-bound", "Prop. single_pin_thm1",
                  "The system is stable for tau_p < tau_p^M (eq. tauPP), under each reading of (eqnx11)", hold,
                  evidence, {"derived valid": derived_ok, "printed valid": printed_ok,
                             "printed tau_p^M": float(scan.tau_printed[k]) if k is not None else float("nan"),
                             "exact crossing": float(scan.tau_derived[k]) if k is not None else float("nan"),
                             "roots Re > 0 below printed bound": count},
                  condition=cond, holds_under_condition=cond_ok)


def check_zeta_xi_positive(examples: Sequence[tuple[str, PinnedNetwork]] | None = None) -> Claim:
    """The proof of Prop. single_pin_thm1: "``zeta_i, xi_i > 0`` for all ``i``" (by irreducibility).

    Parameters
    ----------
    examples : sequence of (name, PinnedNetwork), optional
        Irreducible networks with one pinned node.  Default: the path of 3 pinned at its centre
        (a mode vanishes there), the digraph :data:`DIGRAPH_3Z_EDGES` pinned at node 3 and the
        paper's network pinned at node 0.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.criteria.single_pin_modal_weights`.
    """
    if examples is None:
        examples = [("path of 3, centre", PinnedNetwork.from_graph(nx.path_graph(3), pinned=[1])),
                    ("digraph, node 3", _digraph_network(DIGRAPH_3Z_EDGES, [3])),
                    ("paper's network, node 0", _paper_single_pin())]
    mins = {}
    for name, net in examples:
        th, wd = single_pin_modal_weights(net)
        _, wp = single_pin_modal_weights(net, reading="printed")
        theta_pos = bool(np.all(np.sort(th)[1:] > 1e-12))
        mins[name] = (min(_mode_weights(th, wd)), float(np.min(wp)), theta_pos)
    derived_ok = all(v[0] > 1e-12 for v in mins.values())
    printed_ok = all(v[1] > 0 for v in mins.values())
    theta_ok = all(v[2] for v in mins.values())
    hold, cond_ok, cond = _per_reading(derived_ok and theta_ok, printed_ok and theta_ok, DERIVED_COND, PRINTED_COND)

    def show(w):              # weights sum to 1; below 1e-12 they are a mode vanishing at q, i.e. 0
        return "0" if abs(w) <= 1e-12 else _g(w, 3)

    evidence = ("; ".join(f"{k}: min derived weight xi_i zeta_i = {show(v[0])}, min printed {show(v[1])}"
                          for k, v in mins.items())
                + f"; theta_i > 0 for i != q: {theta_ok}")
    return _claim("zeta-xi-positive", "proof of Prop. single_pin_thm1",
                  "By irreducibility, theta_i > 0 for i != q and zeta_i, xi_i > 0 for all i. Reading: the weights "
                  "xi_i zeta_i of (chsing), summed over a repeated eigenvalue, whose signs are what the proof uses "
                  "(a(omega) > 0, b(omega) <= 0 for omega < 0)", hold, evidence,
                  {f"min derived weight ({k})": _below(v[0], 1e-12) for k, v in mins.items()}
                  | {"min printed weight": min(v[1] for v in mins.values()), "theta_i > 0": theta_ok},
                  condition=cond, holds_under_condition=cond_ok)


def _mode_weights(theta, weights):
    """The derived weights summed over each distinct eigenvalue (per eigenvector of a repeated
    eigenvalue they depend on the basis chosen; their sum is the residue of (eqnx1) there)."""
    order = np.argsort(theta)
    th, w = np.asarray(theta)[order], np.asarray(weights)[order]
    breaks = np.flatnonzero(np.diff(th) > GROUP_RTOL * max(1.0, float(np.abs(th).max()))) + 1
    return [float(g.sum()) for g in np.split(w, breaks)]


def check_largest_z(examples: Sequence[tuple[str, PinnedNetwork]] | None = None, n_grid: int = 400) -> Claim:
    """Eq. (tauPP) and its proof: the largest ``z`` in ``Z`` gives the smallest crossing delay.

    For each example: whether ``arccos(-a(sqrt(max Z)))/sqrt(max Z)`` equals the smallest
    crossing delay over all of ``Z`` (``SinglePinBound.max_z_is_min``), and whether the map
    ``z -> arccos(-a(sqrt z))/sqrt z`` decreases on a grid around ``Z`` (the proof's argument).

    Parameters
    ----------
    examples : sequence of (name, PinnedNetwork), optional
        Default: the paper's network (node 0, ``c = 4.48``) and the digraph
        :data:`DIGRAPH_3Z_EDGES` (node 3, ``c = 8``: three roots in ``Z``, mixed-sign weights).
    n_grid : int
        Points of the ``z`` grid, ``[min Z / 4, 4 max Z]`` log-spaced.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.single_pin_delay_bound`.
    """
    if examples is None:
        examples = [("paper's network", _paper_single_pin()),
                    ("digraph", _digraph_network(DIGRAPH_3Z_EDGES, [3], c=8.0))]
    rows = []
    for name, net in examples:
        b = single_pin_delay_bound(net)
        th = np.array([float(x) for x in b.thetas])
        W = np.array([float(x) for x in b.weights])
        z = np.geomspace(float(b.Z[0]) / 4, float(b.Z[-1]) * 4, n_grid)
        S = (W[None, :] / (1j * np.sqrt(z)[:, None] + th[None, :])).sum(axis=1)     # (AB): a - j b = c S
        g = np.arccos(np.clip(-net.c * S.real, -1.0, 1.0)) / np.sqrt(z)
        rows.append((name, b, bool(np.all(np.diff(g) < 0))))
    ok = all(b.max_z_is_min and mono for _n, b, mono in rows)
    evidence = "; ".join(f"{name}: |Z| = {len(b.Z)}, tau(z) = {', '.join(_g(t) for t in b.taus)} for z = "
                         f"{', '.join(_g(z) for z in b.Z)}, max Z gives the minimum: {b.max_z_is_min}, "
                         f"map decreasing: {mono}" for name, b, mono in rows)
    return _claim("largest-z", "eq. (tauPP), proof of Prop. single_pin_thm1",
                  "The largest z in Z gives the smallest crossing delay, since z -> arccos(-a(sqrt z))/sqrt z is "
                  "decreasing", ok, evidence + " (proved for weights >= 0; mixed signs tested on the digraph only)",
                  {f"|Z| ({n})": len(b.Z) for n, b, _m in rows}
                  | {f"max Z gives min tau ({n})": b.max_z_is_min for n, b, _m in rows})


def check_remark_pinned_node(scan: PinnedNodeScan | None = None,
                             directed: PinnedNetwork | None = None) -> Claim:
    """The Remark after Prop. single_pin_thm1: ``tau_p^M`` does not depend on the pinned node.

    Parameters
    ----------
    scan : PinnedNodeScan, optional
        Default :func:`pinned_node_scan` (the paper's network, ``c = 4.48``).
    directed : PinnedNetwork, optional
        A directed network whose nodes are all scanned under the printed reading, whose Perron
        weights differ from node to node (default the digraph :data:`DIGRAPH_3Z_EDGES`, ``c = 8``).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinned_node_scan`.
    """
    scan = pinned_node_scan() if scan is None else scan
    directed = _digraph_network(DIGRAPH_3Z_EDGES, [0], c=8.0) if directed is None else directed
    dscan = pinned_node_scan(directed, nodes=range(directed.n))

    def spread(t):
        return float(t.max() / t.min() - 1)

    sd, sp_, sdir = spread(scan.tau_derived), spread(scan.tau_printed), spread(dscan.tau_printed)
    tol = 1e-9                   # the 20-digit secular solve on LAPACK eigen-data: ~1e-13 relative
    derived_ok, printed_ok = sd <= tol, sp_ <= tol
    hold, cond_ok, cond = _per_reading(derived_ok, printed_ok, DERIVED_COND,
                                       "with the printed weights (eqnx11) on an undirected graph (all 1/n), "
                                       "where tau_p^M is not the crossing delay")
    evidence = (f"{len(scan.nodes)} nodes of the network scanned at c = {_g(scan.c)}: derived tau_p^M from "
                f"{_g(scan.tau_derived.min())} to {_g(scan.tau_derived.max())} (max/min - 1 = {_g(sd)}); printed "
                f"tau_p^M = {_g(scan.tau_printed.min(), 6)} for all (spread {_below(sp_, tol)}); "
                f"printed on the digraph ({directed.n} nodes, c = {_g(dscan.c)}): spread {_g(sdir)}")
    return _claim("remark-pinned-node", "Remark after Prop. single_pin_thm1",
                  "(chsing) does not depend on the ordering of the eigenvalues, therefore tau_p^M does not depend on "
                  "the choice of the pinned node", hold, evidence,
                  {"spread derived": _below(sd, tol), "spread printed": _below(sp_, tol),
                   "spread printed (digraph)": _below(sdir, tol),
                   "min derived tau_p^M": float(scan.tau_derived.min()),
                   "max derived tau_p^M": float(scan.tau_derived.max())},
                  condition=cond, holds_under_condition=cond_ok)


def check_secular_degree(n_modes: int = 3) -> Claim:
    """Eq. (eqnx3) with its denominators cleared: a polynomial in ``z = omega**2`` of degree ``n``, not ``2n``.

    The paper prints no degree; the slip recorded earlier (issue 3) reads the squared
    denominators ``(z + theta_i**2)(z + theta_j**2)`` of ``a**2 + b**2`` as a degree-``2n``
    polynomial.  Derived with SymPy for ``n_modes`` generic modes (one of them the zero mode).

    Parameters
    ----------
    n_modes : int
        Number of modes, ``2 <= n_modes <= 4`` (SymPy time grows fast).

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For ``n_modes`` out of range.
    """
    import sympy as sp

    from ... import symbolic as sy

    n = _v.integer("n_modes", n_modes, minimum=2)
    if n > 4:
        raise ParameterError(f"n_modes: expected 2..4 (SymPy), got {n}")
    poly, th, _wt = sy.secular_polynomial(n, zero_mode=True)
    g, th, _wt = sy.secular_equation(n, zero_mode=True)
    Q = sp.Mul(*[(sy.z + t**2) for t in th])
    squared = sp.Poly(sp.expand(sp.cancel(Q**2 * (g - 1))), sy.z)
    _quotient, rem = sp.div(squared, sp.Poly(Q, sy.z) * poly)
    lead = sp.simplify(poly.LC())
    ok_2n = poly.degree() == 2 * n
    evidence = (f"{n} modes (theta_0 = 0): prod_i (z + theta_i^2) (a^2 + b^2 - 1) is a polynomial of degree "
                f"{poly.degree()} in z, leading coefficient {lead}; clearing with the squares prod (z + theta_i^2)^2 "
                f"gives degree {squared.degree()} = that polynomial times prod (z + theta_i^2) "
                f"(remainder {rem.as_expr()}), "
                f"whose extra roots z = -theta_i^2 <= 0 are not in Z")
    return _claim("secular-degree", "eq. (eqnx3), step 1 of the algorithm",
                  "(eqnx3) cleared of its denominators is a polynomial equation in z = omega^2 of degree 2n. Reading: "
                  "the slip recorded in issue 3 (the paper prints no degree)", ok_2n, evidence,
                  {"modes": n, "degree": int(poly.degree()), "degree with squared denominators": int(squared.degree())})


def check_tau_m_decreasing(curves: SinglePinComparison | None = None) -> Claim:
    """Fig. single_region: "the inverse dependence of ``tau_p^M`` on ``c``".

    Parameters
    ----------
    curves : SinglePinComparison, optional
        Default :func:`single_pin_comparison`.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`single_pin_comparison`.
    """
    curves = single_pin_comparison() if curves is None else curves
    res = {}
    for name, t in (("derived", curves.tau_derived), ("printed", curves.tau_printed)):
        slope = np.diff(np.log(t)) / np.diff(np.log(curves.c))
        res[name] = (bool(np.all(np.diff(t) < 0)), float(slope.min()), float(slope.max()))
    hold, cond_ok, cond = _per_reading(res["derived"][0], res["printed"][0], DERIVED_COND, PRINTED_COND)
    near = all(abs(v[1] + 1) <= 0.1 and abs(v[2] + 1) <= 0.1 for v in res.values())   # slope -1 +- 0.1
    evidence = "; ".join(f"{k}: strictly decreasing on c in [{_g(curves.c[0])}, {_g(curves.c[-1])}] "
                         f"({len(curves.c)} points): {v[0]}, log-log slope from {_g(v[1], 3)} to {_g(v[2], 3)}"
                         for k, v in res.items()) + (" (close to 1/c)" if near else " (not proportional to 1/c)")
    return _claim("tau-m-decreasing", "Fig. single_region, text",
                  "tau_p^M depends inversely on c. Reading: tau_p^M decreases as c grows", hold, evidence,
                  {"derived decreasing": res["derived"][0], "printed decreasing": res["printed"][0],
                   "min log-log slope (derived)": res["derived"][1], "max log-log slope (derived)": res["derived"][2]},
                  condition=cond, holds_under_condition=cond_ok)


def check_tau_m_approximates(curves: SinglePinComparison | None = None, rtol: float = 0.1) -> Claim:
    """Fig. single_region: "the curve ... turns out to be a good approximation of the boundary of the exact
    stability region".

    Parameters
    ----------
    curves : SinglePinComparison, optional
        Default :func:`single_pin_comparison`.
    rtol : float
        "Good": within this relative distance of the exact boundary at every point (default
        0.1, the paper's "very close" +-10 % points).

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For ``rtol`` not in ``(0, 1)``.
    """
    rtol = _v.real("rtol", rtol, minimum=0.0, strict=True)
    if rtol >= 1:
        raise ParameterError(f"rtol: expected a relative distance in (0, 1), got {rtol!r}")
    curves = single_pin_comparison() if curves is None else curves
    rd = curves.derived_at_exact / curves.tau_exact - 1
    rp = curves.printed_at_exact / curves.tau_exact - 1
    derived_ok, printed_ok = bool(np.abs(rd).max() <= rtol), bool(np.abs(rp).max() <= rtol)
    hold, cond_ok, cond = _per_reading(derived_ok, printed_ok, DERIVED_COND, PRINTED_COND)
    above = curves.c_exact[rp > 0]
    evidence = (f"{len(curves.c_exact)} exact crossings (certified) for c in [{_g(curves.c_exact.min())}, "
                f"{_g(curves.c_exact.max())}]: |derived tau_p^M / exact - 1| {_is(np.abs(rd).max(), 1e-9)} (equal); "
                f"printed from {_g(rp.min(), 3)} to {_g(rp.max(), 3)}"
                + (f", above the exact boundary (claims stability where there is none) at c = "
                   f"{', '.join(_g(c, 3) for c in above)}" if above.size else ""))
    return _claim("tau-m-approximates", "Fig. single_region(a), text",
                  f"The curve tau_p^M(c) is a good approximation of the exact stability boundary. Reading: within "
                  f"{_g(100 * rtol)} % everywhere", hold, evidence,
                  {"max |derived / exact - 1|": _below(np.abs(rd).max(), 1e-9),
                   "min printed / exact - 1": float(rp.min()), "max printed / exact - 1": float(rp.max())},
                  condition=cond, holds_under_condition=cond_ok)


def check_single_region_offset(net: PinnedNetwork | None = None, offset: float = FIG_SINGLE_REGION["relative_offset"]
                               ) -> Claim:
    """Fig. single_region(b)-(c): ``(1 - 0.1) tau_p^M`` is stable and ``(1 + 0.1) tau_p^M`` unstable.

    Parameters
    ----------
    net : PinnedNetwork, optional
        One pinned node, ``tau_r = 0``, ``c`` used (default: the paper's network, node 0,
        ``c = 4.48``).
    offset : float
        The relative offset of the two points (the paper's 10 %).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.single_pin_delay_bound`.
    """
    net = _paper_single_pin() if net is None else net
    rows = {}
    for reading in ("derived", "printed"):
        t = float(single_pin_delay_bound(net, reading=reading).tau_p)
        lo, hi = (dominant_root(net.replace(tau_p=(1 + s * offset) * t)).value.real for s in (-1, 1))
        rows[reading] = (t, lo, hi, lo < 0 < hi)
    paper = [dominant_root(net.replace(tau_p=FIG_SINGLE_REGION[k])).value.real
             for k in ("tau_p_stable", "tau_p_unstable")]
    hold, cond_ok, cond = _per_reading(rows["derived"][3], rows["printed"][3], DERIVED_COND, PRINTED_COND)
    evidence = ("; ".join(f"{k}: tau_p^M = {_g(v[0])}, Re lambda_1 = {_g(v[1], 3)} at {_g(1 - offset)} tau_p^M and "
                          f"{_g(v[2], 3)} at {_g(1 + offset)} tau_p^M: different stability {v[3]}"
                          for k, v in rows.items())
                + f"; the paper's points {FIG_SINGLE_REGION['tau_p_stable']} / {FIG_SINGLE_REGION['tau_p_unstable']} "
                  f"on this instance: Re lambda_1 = {_g(paper[0], 3)} / "
                  f"{_g(paper[1], 3)} (its instance is not given)")
    return _claim("single-region-offset", "Fig. single_region(b)-(c)",
                  f"At c = {_g(net.c)}, the points tau_p = (1 -+ {_g(offset)}) tau_p^M have different stability "
                  f"(stable below, unstable above)", hold, evidence,
                  {"derived tau_p^M": rows["derived"][0], "printed tau_p^M": rows["printed"][0],
                   "derived separates": rows["derived"][3], "printed separates": rows["printed"][3]},
                  condition=cond, holds_under_condition=cond_ok)


def check_lambert(cases: Sequence[tuple[float, float]] = ((1.0, 0.5), (5.0, 0.5), (1.0, 2.0)),
                  n: int = 8) -> Claim:
    """Prop. single_pin_thm2: with ``tau_r = tau_p`` and ``L_ii = l``, the Lambert-W numbers decide stability.

    Parameters
    ----------
    cases : sequence of (c, tau)
        Pinning strengths and delays, on the ring of ``n`` nodes with node 0 pinned.
    n : int
        Ring size, ``>= 3``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For ``n < 3``.
    """
    n = _v.integer("n", n, minimum=3)
    ring = nx.cycle_graph(n)
    rows = []
    for c, tau in cases:
        r = lambert_engine_comparison(PinnedNetwork.from_graph(ring, pinned=[0], c=c, tau_r=tau, tau_p=tau), k=8)
        rows.append((c, tau, r.lambert_stable, r.engine_stable, r.max_distance))
    ok = all(ls == es and d <= 1e-10 for _c, _t, ls, es, d in rows)
    evidence = (f"ring of {n}, node 0 pinned: " + "; ".join(
        f"(c, tau) = ({_g(c)}, {_g(t)}): Lambert {'stable' if ls else 'unstable'}, engine "
        f"{'stable' if es else 'unstable'}, distance of the 8 engine roots to Lambert-W roots {_is(d, 1e-12)}"
        for c, t, ls, es, d in rows))
    return _claim("lambert", "Prop. single_pin_thm2", "With tau_r = tau_p and L_ii = l, the system is stable "
                  "whenever all W(s)/tau_p - l, s in S, have negative real parts (and they are characteristic roots)",
                  ok, evidence, {"cases": len(rows), "max distance": _below(max(r[4] for r in rows), 1e-12),
                                 "verdicts agree": all(r[2] == r[3] for r in rows)})


