"""Tests of pinsym.paper.audit: each check against something it does not compute itself.

References (none produced by the check under test):
* closed forms: one pinned node alone, ``y' = -c y(t - tau)`` (``tau_p^* = H(c, 0) = pi/(2c)``,
  roots ``W_k(-c tau)/tau``, ``lambda_1^1 = -1``); the 2-node path (``c**2 (z + 1) = z (z + 4)``,
  ``tau_p^M = acos(-c/(z + 4))/sqrt(z)``); the path of 3 pinned at an end for large ``c``
  (``(mu + 2)(mu + 1) = exp(-2 mu tau_r)``, solved here by Brent's method);
* structure: on a vertex-transitive graph (ring) the printed and derived weights of (eqnx11) give
  the same (chsing), so the claims that split on the reading hold there; for ``l >= c/2`` the
  band of eq. (F) reaches ``omega = 0`` and ``min F > 0`` cannot come back after its first zero;
* certified root counts (integers, no tolerance) at delays the checks name;
* hand-built records (:class:`PinnedNodeScan`, :class:`SinglePinComparison`,
  :class:`Prop4Ensemble`) whose trends are known by construction, for the verdict logic.
The audit as a whole (``claims_audit``, ~45 s) runs in notebook 07 under nbval, not here.
"""

import math

import networkx as nx
import numpy as np
import pytest
import scipy.optimize as so
from scipy.special import lambertw
from scipy.stats import binom

import pinsym as ps
from pinsym import reproduce
from pinsym.errors import ParameterError
from pinsym.paper import audit as au
from pinsym.paper.audit.claims import _below, _per_reading
from pinsym.paper.audit.shared import _digraph_network


def _path(n, pinned=(0,), **kw):
    return ps.PinnedNetwork.from_graph(nx.path_graph(n), pinned=list(pinned), **kw)


def _ring(n, pinned=(0,), **kw):
    return ps.PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=list(pinned), **kw)


ONE = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)


# ====================================================================== the verdict rule, the record
def test_verdict_rule():
    assert au.verdict(True) == au.verdict(True, False) == au.HOLDS
    assert au.verdict(False, True) == au.CONDITIONAL
    assert au.verdict(False) == au.verdict(False, False) == au.FAILS
    assert au.verdict(np.bool_(True)) == au.HOLDS
    with pytest.raises(ParameterError, match="holds"):
        au.verdict("yes")


@pytest.mark.parametrize("derived, printed, expected", [
    (True, True, (True, None, None)), (True, False, (False, True, "D")), (False, True, (False, True, "P")),
    (False, False, (False, False, None))])
def test_per_reading(derived, printed, expected):
    assert _per_reading(derived, printed, "D", "P") == expected


def test_below_keeps_records_byte_stable():
    assert _below(3.3e-16, 1e-12) == "< 1e-12" and _below(-2e-13, 1e-12) == "< 1e-12"
    assert _below(0.0123456, 1e-12) == 0.0123                 # 3 digits: the text's precision


def _claim(cid="x", verdict=au.HOLDS, condition=None, **values):
    return au.Claim(id=cid, where="eq. (F)", statement="s", verdict=verdict, condition=condition,
                    evidence="e 1.5", values=values)


def test_claim_validates_and_normalises():
    c = _claim(a=np.float64(2.5), b=np.int64(3), ok=np.bool_(False), s="t")
    assert c.values == {"a": 2.5, "b": 3, "ok": False, "s": "t"}
    assert type(c.values["a"]) is float and type(c.values["b"]) is int and type(c.values["ok"]) is bool
    with pytest.raises(ParameterError, match="verdict"):
        _claim(verdict="true")
    with pytest.raises(ParameterError, match="condition"):
        _claim(verdict=au.CONDITIONAL)                        # a conditional claim names its condition
    with pytest.raises(ParameterError, match="condition"):
        _claim(verdict=au.HOLDS, condition="never")
    with pytest.raises(ParameterError, match="values"):
        _claim(z=1 + 2j)


def test_format_and_record_round_trip(tmp_path):
    claims = [_claim("first", x=1.25, flag=True), _claim("second", au.CONDITIONAL, "tau_r > 0", y=float("nan")),
              _claim("third", au.FAILS, n=7)]
    text = au.format_audit(claims, width=60).splitlines()
    assert [c.strip() for c in text[0].split("|")] == ["#", "claim", "where", "verdict"]
    assert text[2].split("|")[1].strip() == "first" and text[2].split("|")[3].strip() == au.HOLDS
    assert any(ln.strip().startswith("| condition: tau_r > 0") for ln in text)
    assert all(len(ln) <= 60 for ln in text if ln.startswith("   |"))            # wrapped to the width
    assert text[-1] == "3 claims: 1 holds, 1 holds only under a condition, 1 fails"
    rec = au.audit_record(claims)
    assert list(rec)[:2] == ["01 first: where", "01 first: statement"]
    assert rec["02 second: value: y"] == "n/a"                    # the record takes finite numbers only
    # through pinsym.reproduce.record (rounding, sorted keys, JSON) and back
    written = reproduce.record(reproduce.AUDIT_STEM, rec, directory=tmp_path)
    back = au.claims_from_record(written)
    assert [(c.id, c.verdict, c.condition, c.evidence) for c in back] == \
        [(c.id, c.verdict, c.condition, c.evidence) for c in claims]
    assert back[0].values == {"x": 1.25, "flag": True} and back[2].values == {"n": 7}
    assert reproduce.audit_table(tmp_path).splitlines()[1:] == au.format_audit(back).splitlines()
    assert reproduce.audit_table(tmp_path / "nothing") is None
    with pytest.raises(ParameterError, match="twice"):
        au.audit_record([claims[0], claims[0]])
    with pytest.raises(ParameterError, match="audit record"):
        au.claims_from_record({"verdict": "holds"})
    with pytest.raises(ParameterError, match="field"):
        au.claims_from_record({"01 x: colour": "red"})
    with pytest.raises(ParameterError, match="no verdict"):
        au.claims_from_record({"01 x: where": "here"})
    with pytest.raises(ParameterError, match="width"):
        au.format_audit(claims, width=10)


def test_checks_are_the_public_check_functions_in_paper_order():
    public = [getattr(au, n) for n in au.__all__ if n.startswith("check_")]
    assert list(au.CHECKS) == public and len(set(au.CHECKS)) == 25


# ============================================================================ Proposition 1
def test_prop1_sup_single_node_closed_form():
    # l = 0: H = pi/(2c) exactly, and F = 2 c^2 (1 - sin(c tau)) at the band's one point omega = c, which
    # is > 0 but at isolated tau: the printed sup is infinite (the grid's end).  y' = -c y(t - tau) is
    # unstable for c tau > pi/2: the sup reading fails, the first zero holds.
    c = 2.0
    claim = au.check_prop1_sup(ONE.replace(c=c), tau_max=6.0, n_tau=600)
    assert claim.verdict == au.CONDITIONAL and "first zero" in claim.condition
    assert claim.values["H (first zero)"] == pytest.approx(math.pi / (2 * c), rel=1e-12)   # 30 digits -> double
    assert claim.values["sup lower bound"] >= 0.99 * 6.0 * math.pi / (2 * c)
    t = claim.values["tau_p in window"]
    assert t > math.pi / (2 * c) and claim.values["roots Re > 0 at tau_p in window"] >= 2
    # independent: the rightmost Lambert root of the scalar equation at that delay is unstable
    assert lambertw(-c * t, 0).real / t > 0


def test_prop1_sup_holds_when_the_band_reaches_zero():
    # l >= c/2: the band (omega^2 - c^2)^2 <= 4 c^2 l^2 contains omega -> 0, where the zero set of F in
    # tau is unbounded, so {min F > 0} is the interval (0, H): sup = first zero.
    claim = au.check_prop1_sup(_path(2, c=1.0), n_tau=600)
    assert claim.verdict == au.HOLDS and claim.values["stable at 0.999 H"] is True
    assert claim.values["H (first zero)"] == pytest.approx(ps.gershgorin_delay_bound(1.0, 1.0), rel=1e-15)


def test_prop1_sup_window_on_the_two_node_path():
    # l = 1 < c/2 = 2.24: windows exist; the delay picked in the first one is certified unstable by an
    # independent count here, and lies below the 2-node path's exact margin's multiple it is compared with
    net = _path(2, c=4.48)
    claim = au.check_prop1_sup(net, n_tau=800)
    t = claim.values["tau_p in window"]
    assert claim.verdict == au.CONDITIONAL
    assert ps.count_roots_right_of(net.replace(tau_p=t)) > 0
    assert t > ps.delay_margin(net, method="sweep").value > claim.values["H (first zero)"]


def test_prop1_bound_single_node_is_sharp():
    # tau_p^* = pi/(2c) is the exact margin of y' = -c y(t - tau): ratio 1 (to the 1e-9 of the sweep's
    # Newton refinement; both sides are pi/(2c) analytically)
    claim = au.check_prop1_bound([ONE.replace(c=3.0), _path(3, c=2.0, pinned=[1])], tau_rs=(0.0, 0.5))
    assert claim.verdict == au.HOLDS and claim.values["max roots Re > 0 at 0.999 tau_p^*"] == 0
    assert claim.values["min exact margin / tau_p^*"] == pytest.approx(1.0, rel=1e-9)


def test_h_decreasing_on_a_small_grid():
    claim = au.check_h_decreasing(ratios=[1e-3, 0.1, 1.0, 10.0, 1e3])
    assert claim.verdict == au.HOLDS
    assert claim.values["h(0) = pi/2"] == pytest.approx(math.pi / 2, rel=1e-15)   # H(1, 0) = pi/2, closed form
    with pytest.raises(ParameterError, match="ratios"):
        au.check_h_decreasing(ratios=[-1.0])


def _scan(degrees, exact, bound):
    d = np.array(degrees)
    return au.PinnedNodeScan(c=1.0, nodes=np.arange(len(d)), degrees=d, tau_derived=np.array(exact, float),
                             tau_printed=np.ones(len(d)), gershgorin=np.array(bound, float))


@pytest.mark.parametrize("exact, bound, verdict", [
    ([3.0, 2.0, 1.0], [3.0, 2.0, 1.0], au.HOLDS),            # both fall with the degree
    ([1.0, 2.0, 3.0], [3.0, 2.0, 1.0], au.CONDITIONAL),      # the bound does, the exact delay does not
    ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], au.FAILS)])
def test_degree_advice_verdicts(exact, bound, verdict):
    claim = au.check_degree_advice(_scan([1, 2, 3], exact, bound))
    assert claim.verdict == verdict and claim.values["pairs"] == 3


# ======================================================================= Section IV: one pin
def test_eqnx11_definitions_hold_on_a_ring_and_fail_on_a_path():
    # ring: vertex-transitive, so u_q^T (lam + L)^-1 u_q = tr((lam + L)^-1)/n = sum (1/n)/(lam + theta_i):
    # the printed weights give (chsing) = (eqnx1) (to rounding, 1e-8 is the check's threshold)
    ring = au.check_eqnx11_definitions(_ring(6))
    assert ring.verdict == au.HOLDS and ring.values["relative mismatch derived"] == "< 1e-12"
    path = au.check_eqnx11_definitions(_path(4))
    assert path.verdict == au.FAILS and path.values["relative mismatch printed"] > 1e-2
    assert path.values["path-3 exact weight of theta = 1"] == "1/2"       # SymPy residue, by hand: 1/2


def test_single_pin_bound_on_the_path_of_four():
    # at c = 4.48 the printed tau_p^M of the end nodes lies above their exact crossing (the derived one):
    # the certified count below the printed bound finds roots in Re > 0
    net = _path(4, c=4.48)
    scan = au.pinned_node_scan(net, nodes=range(4))
    claim = au.check_single_pin_bound(scan, net)
    assert claim.verdict == au.CONDITIONAL and "derived weights" in claim.condition
    assert claim.values["roots Re > 0 below printed bound"] > 0
    # the derived bound is the exact first crossing of the end node (independent: the march of delay_margin)
    end = net.replace(pinned=[0])
    assert scan.tau_derived[0] == pytest.approx(ps.delay_margin(end).value, rel=1e-8)


def test_zeta_xi_positive_counterexamples_and_a_positive_case():
    # path of 3 pinned at the centre: the mode (1, 0, -1)/sqrt(2) vanishes there, weight exactly 0
    claim = au.check_zeta_xi_positive([("centre", _path(3, pinned=[1]))])
    assert claim.verdict == au.CONDITIONAL and "printed" in claim.condition
    assert claim.values["min derived weight (centre)"] == "< 1e-12"
    # complete graph K3: weights 1/3 (theta = 0) and 2/3 (theta = 3, twice: summed over its eigenvectors,
    # whose single weights depend on the basis LAPACK picks), all > 0 under both readings
    k3 = au.check_zeta_xi_positive([("K3", ps.PinnedNetwork.from_graph(nx.complete_graph(3), pinned=[0]))])
    assert k3.verdict == au.HOLDS   # the value is recorded to 3 digits (_below), hence rel=1e-3:
    assert k3.values["min derived weight (K3)"] == pytest.approx(1 / 3, rel=1e-3)
    # the digraph: a negative weight
    dg = au.check_zeta_xi_positive([("dg", _digraph_network(au.DIGRAPH_3Z_EDGES, [3]))])
    assert dg.values["min derived weight (dg)"] < 0


def test_largest_z_on_the_digraph_with_three_crossings():
    net = _digraph_network(au.DIGRAPH_3Z_EDGES, [3], c=8.0)
    claim = au.check_largest_z([("dg", net)])
    assert claim.verdict == au.HOLDS and claim.values["|Z| (dg)"] == 3
    # independent: every tau(z) is a crossing delay -- the certified count changes across it
    # (0 -> 2 at 1.094, 2 -> 0 at 1.353, 0 -> 2 at 2.597); 1 % either side is far from the others
    b = ps.single_pin_delay_bound(net)
    for t in (float(x) for x in b.taus):
        below, above = (ps.count_roots_right_of(net.replace(tau_p=s * t)) for s in (0.99, 1.01))
        assert below != above, (t, below, above)
    assert float(b.tau_p) == min(float(x) for x in b.taus)


def test_remark_holds_on_a_ring_and_only_printed_on_a_path():
    ring = _ring(6, c=2.0)
    claim = au.check_remark_pinned_node(au.pinned_node_scan(ring, nodes=range(6)))
    assert claim.verdict == au.HOLDS and claim.values["spread derived"] == "< 1e-09"   # vertex-transitive
    path = _path(4, c=1.0)
    claim = au.check_remark_pinned_node(au.pinned_node_scan(path, nodes=range(4)))
    assert claim.verdict == au.CONDITIONAL
    # by hand: the path's ends and middle differ (3.8455 against 6.6202 at c = 1, derived); the spread is
    # recorded to 3 digits (_below), hence rel=1e-3
    assert claim.values["spread derived"] == pytest.approx(6.6202 / 3.8455 - 1, rel=1e-3)
    assert claim.values["spread printed (digraph)"] > 0.01


def test_secular_degree_is_n():
    claim = au.check_secular_degree(2)
    assert claim.verdict == au.FAILS
    assert claim.values["degree"] == 2 and claim.values["degree with squared denominators"] == 4
    with pytest.raises(ParameterError, match="n_modes"):
        au.check_secular_degree(7)


def _curves(derived, printed, exact):
    c = np.array([1.0, 2.0, 4.0])
    return au.SinglePinComparison(c=c, tau_derived=np.array(derived, float), tau_printed=np.array(printed, float),
                                  c_exact=c, tau_exact=np.array(exact, float),
                                  derived_at_exact=np.array(derived, float), printed_at_exact=np.array(printed, float),
                                  gershgorin=np.ones(3), pinned=0, degree=1, n=2)


def test_tau_m_curves_verdicts():
    same = _curves([3.0, 2.0, 1.0], [3.0, 2.0, 1.0], [3.0, 2.0, 1.0])
    assert au.check_tau_m_decreasing(same).verdict == au.HOLDS
    assert au.check_tau_m_approximates(same).verdict == au.HOLDS
    bumpy = _curves([3.0, 2.0, 1.0], [3.0, 3.5, 1.2], [3.0, 2.0, 1.0])          # printed rises, 75 % off
    assert au.check_tau_m_decreasing(bumpy).verdict == au.CONDITIONAL
    approx = au.check_tau_m_approximates(bumpy)
    assert approx.verdict == au.CONDITIONAL and approx.values["max printed / exact - 1"] == pytest.approx(0.75)
    assert au.check_tau_m_approximates(bumpy, rtol=0.8).verdict == au.HOLDS      # the rule's threshold
    with pytest.raises(ParameterError, match="rtol"):
        au.check_tau_m_approximates(same, rtol=1.5)


def test_single_pin_comparison_on_the_two_node_path():
    # the 2-node path is vertex-transitive: both readings agree, and tau_p^M = acos(-c/(z + 4))/sqrt(z)
    # with c^2 (z + 1) = z (z + 4) (closed form, the example of pinsym.criteria)
    net = _path(2, c=1.0)
    cs = np.array([0.5, 1.0, 2.0, 4.0, 8.0])
    r = au.single_pin_comparison(net, cs=cs, cs_exact=[1.0, 4.0], executor="serial")
    z = ((cs**2 - 4) + np.sqrt((cs**2 - 4) ** 2 + 4 * cs**2)) / 2
    np.testing.assert_allclose(r.tau_derived, np.arccos(-cs / (z + 4)) / np.sqrt(z), rtol=1e-12)  # double rounding
    np.testing.assert_allclose(r.tau_printed, r.tau_derived, rtol=1e-12)
    np.testing.assert_allclose(r.tau_exact, r.derived_at_exact, rtol=1e-9)    # the boundary's Newton tolerance
    assert r.degree == 1 and r.n == 2


def test_single_region_offset_on_the_two_node_path():
    claim = au.check_single_region_offset(_path(2, c=1.0))
    assert claim.verdict == au.HOLDS
    z = (-3 + math.sqrt(13)) / 2                                       # c = 1: z^2 + 3 z - 1 = 0
    assert claim.values["derived tau_p^M"] == pytest.approx(math.acos(-1 / (z + 4)) / math.sqrt(z), rel=1e-12)


def test_lambert_on_a_ring():
    claim = au.check_lambert(cases=((5.0, 0.5), (1.0, 0.5)), n=6)
    assert claim.verdict == au.HOLDS and claim.values["verdicts agree"] is True
    # independent: the closed form W_0(mu tau e^{l tau})/tau - l, mu in eig(A - cD), says (5, 0.5) is unstable
    net = _ring(6, c=5.0, tau_r=0.5, tau_p=0.5)
    mu = np.linalg.eigvals(np.asarray(net.A) - 5.0 * np.diag(net.pinned_mask))
    assert max((lambertw(m * 0.5 * np.exp(2 * 0.5), 0) / 0.5 - 2).real for m in mu) > 0
    with pytest.raises(ParameterError, match="n"):
        au.check_lambert(n=2)


# ============================================================ Section V: small and large c
def test_psi_phi_swap_fails_on_a_digraph_and_is_harmless_undirected():
    claim = au.check_psi_phi_swap()
    assert claim.verdict == au.FAILS
    # the slope of the exact root: Richardson of two differences, error O(h^2) = 1e-8 relative;
    # eq. (lambda11) as defined agrees to that, the swapped roles are 11 % off
    assert claim.values["slope as defined"] == pytest.approx(claim.values["exact slope"], rel=1e-6)
    assert abs(claim.values["slope swapped"] / claim.values["exact slope"] - 1) > 0.05
    # undirected: psi^1 = 1/n is both a left and a right null vector, the swap changes nothing
    ring = au.check_psi_phi_swap(_ring(5, tau_r=0.5, tau_p=0.1))
    assert ring.verdict == au.HOLDS


def test_prop4_first_order_single_node_closed_form():
    # y' = -c y(t - tau_p): lambda_1 = W_0(-c tau_p)/tau_p = -c - tau_p c^2 + O(c^3), lambda_1^1 = -1
    net = ps.PinnedNetwork([[0.0]], pinned=[0], tau_p=0.5)
    claim = au.check_prop4_first_order(net)
    assert claim.verdict == au.HOLDS
    assert claim.values["fitted order of the error"] == pytest.approx(2.0, abs=0.05)   # O(c^3)/O(c^2) ~ 4 %
    # the largest Re lambda_1 is at the smallest c = 0.01 (roots to ~1e-15; 1e-12 relative)
    assert claim.values["max Re lambda_1"] == pytest.approx(lambertw(-0.01 * 0.5, 0).real / 0.5, rel=1e-12)


def _ensemble(rates, name="f", values=(0.1, 0.2, 0.3), errors=None):
    rates = np.asarray(rates, dtype=float)                                   # (k, size) decay rates
    est = -rates - (np.zeros_like(rates) if errors is None else np.asarray(errors, dtype=float))
    sweep = au.EnsembleSweep(parameter=name, values=np.array(values, float), exact=-rates, estimate=est,
                             mean_degree=np.ones_like(rates), tau_r=0.1)
    sweeps = {k: sweep for k in ("f", "tau_r", "mean_degree", "mean_degree at tau_r = 0", "c")}
    return au.Prop4Ensemble(n=10, size=rates.shape[1], seed=0, fixed={"c": 0.1}, sweeps=sweeps)


def test_ensemble_trend_rule():
    up = [[1.0, 1.0, 1.0, 1.0], [2.0, 2.0, 2.0, 2.0], [3.0, 3.0, 3.0, 3.0]]
    s = _ensemble(up).sweeps["f"]
    assert s.fraction(+1) == 1.0 and s.fraction(-1) == 0.0 and s.mean_moves(+1)
    one_off = [[1.0, 1.0, 1.0, 1.0], [2.0, 2.0, 2.0, 0.5], [3.0, 3.0, 3.0, 3.0]]     # draw 4 dips
    assert _ensemble(one_off).sweeps["f"].fraction(+1) == 0.75
    assert au.check_prop4_pinned(_ensemble(up)).verdict == au.HOLDS
    assert au.check_prop4_pinned(_ensemble(one_off)).verdict == au.FAILS         # 75 % < ENSEMBLE_MAJORITY
    assert au.check_prop4_tau_r(_ensemble(up)).verdict == au.FAILS               # rates rise with tau_r here
    assert au.check_prop4_tau_r(_ensemble(up[::-1])).verdict == au.HOLDS


def test_prop4_mean_degree_condition_and_error_trends():
    down = [[3.0] * 4, [2.0] * 4, [1.0] * 4]
    ens = _ensemble(down)
    assert au.check_prop4_mean_degree(ens).verdict == au.HOLDS
    sweeps = dict(ens.sweeps, **{"mean_degree at tau_r = 0": _ensemble(down[::-1]).sweeps["f"]})
    mixed = au.Prop4Ensemble(n=10, size=4, seed=0, fixed={"c": 0.1}, sweeps=sweeps)
    claim = au.check_prop4_mean_degree(mixed)
    assert claim.verdict == au.CONDITIONAL and claim.values["fraction reversed (tau_r = 0)"] == 1.0
    # errors rising along every sweep: c and f parts hold, the mean-degree and tau_r parts fail
    err = _ensemble(down, errors=[[1.0] * 4, [2.0] * 4, [3.0] * 4])
    trends = au.check_fig4_error_trends(err)
    assert trends.verdict == au.FAILS and "'mean_degree', 'tau_r'" in trends.evidence


def test_prop4_ensemble_small_and_closed_form_estimate():
    ens = au.prop4_ensemble(size=2, seed=3, n=12, executor="serial")
    f = ens.sweeps["f"]
    assert f.exact.shape == (4, 2) and np.all(f.exact < 0)
    # eq. (est) of an undirected graph is eq. (approxc1): -(m/n) c / (1 + tau_r d), d the realised mean degree
    m = np.rint(np.array(au.shared.ENSEMBLE_SWEEPS["f"]) * 12)[:, None]
    np.testing.assert_allclose(f.estimate, -(m / 12) * 0.1 / (1 + 0.1 * f.mean_degree), rtol=1e-12)
    assert ens.sweeps["mean_degree at tau_r = 0"].tau_r == 0.0
    with pytest.raises(ParameterError, match="n"):
        au.prop4_ensemble(size=2, n=8)
    with pytest.raises(ParameterError, match="size"):
        au.prop4_ensemble(size=1)


def test_mean_degree_binomial_tail():
    claim = au.check_mean_degree(draws=2000)
    # |E| ~ Binomial(4950, 0.03); mean degree 2|E|/100 >= 3.4 iff |E| >= 170 (exact, scipy)
    assert claim.values["P(>= 3.4)"] == pytest.approx(binom.sf(169, 4950, 0.03), rel=1e-12)
    assert claim.values["nominal mean degree"] == pytest.approx(2.97, rel=1e-15)
    assert claim.values["pinsym instance mean degree"] == pytest.approx(3.24, rel=1e-15)   # 162 edges / 100
    assert claim.values["connected draws"] > 0
    with pytest.raises(ParameterError, match="draws"):
        au.check_mean_degree(draws=10)


def test_prop5_pi_half():
    claim = au.check_prop5_pi_half()                                     # c = 100
    assert claim.verdict == au.HOLDS
    assert claim.values["scalar delay margin / (pi/2) - 1"] == "< 1e-12"
    # above pi/2 each of the 30 pinned nodes' limit equation mu + e^{-mu tau} has 2 roots in Re > 0
    # (tau in (pi/2, 5 pi/2)); at c = 100 the network has them all: 2 m = 60 (at c = 20 only 46)
    assert claim.values["roots Re > 0 below pi/2"] == 0 and claim.values["roots Re > 0 above pi/2"] == 60
    with pytest.raises(ParameterError, match="tau_pcs"):
        au.check_prop5_pi_half(tau_pcs=(1.0, 1.2))


def test_prop5_limit_path_of_three_closed_form():
    # node 0 pinned: K2 = diag(2, 1), A22 = [[0, 1], [1, 0]]; (large_c_equ) has (mu + 2)(mu + 1) = e^{-2 mu tau_r},
    # whose real root in (-1, 0) is mu* (Brent to 1e-14; the check's positive-system method to ~1e-15)
    net = _path(3, tau_r=0.1)
    claim = au.check_prop5_limit(net)
    mu = so.brentq(lambda x: (x + 2) * (x + 1) - math.exp(-2 * x * 0.1), -0.999, 0.0, xtol=1e-14)
    assert claim.verdict == au.HOLDS and claim.values["mu*_1"] == pytest.approx(mu, rel=1e-10)
    assert claim.values["fitted order"] == pytest.approx(-1.0, abs=0.1)                # O(1/c)


def test_i_n_minus_m():
    paper = au.check_i_n_minus_m()
    assert paper.verdict == au.FAILS and (paper.values["n - m"], paper.values["m"]) == (70, 30)
    assert paper.values["sigma ratio with I_(n-m)"] == "< 1e-12"      # mu* is a root with I_(n-m)
    half = au.check_i_n_minus_m(_path(4, pinned=[0, 1], tau_r=0.1))    # n - m = m: the printed sum is defined
    assert half.verdict == au.HOLDS


def test_fig5_caption_verdicts():
    net = _path(3, tau_r=0.1)
    assert au.check_fig5_caption(net, cs=(5.0, 10.0)).verdict == au.HOLDS       # c tau_p < pi/2 throughout
    late = au.check_fig5_caption(net, cs=(5.0, 30.0))
    assert late.verdict == au.FAILS and late.values["first unstable c"] == 30.0
    # independent: at c = 30, tau_p = 0.1 the certified count is positive
    assert ps.count_roots_right_of(net.replace(c=30.0, tau_p=0.1)) > 0
