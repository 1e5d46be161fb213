"""Tests of pinsym.criteria against closed forms and independent second methods.

References used (none is produced by the code under test):
* H(c, 0) = pi / (2 c); a brute-force H (dense omega grid + golden refinement + bisection in
  tau, at 30 digits);
* single pin, 2-node path: c^2 (z + 1) = z (z + 4), tau = acos(-c / (z + 4)) / sqrt(z);
  for larger graphs the grounded-Laplacian form c^2 prod(z + eta_j^2) = prod(z + theta_i^2)
  (no eigenvectors) with a, b from a direct linear solve of (j omega I + L) x = u_q;
* Lambert W oracles W_k(-c tau)/tau and the residual of det Delta;
* small c: SymPy's implicit differentiation of det Delta (pinsym.symbolic) and exact roots
  from the Lambert W formula;
* large c: -lambda_min(L22) for tau_r = 0, and a Lambert W closed form on a cycle.
"""

import mpmath as mp
import networkx as nx
import numpy as np
import pytest
import scipy.special
import sympy as sp

from pinsym import PinnedNetwork
from pinsym import symbolic as sy
from pinsym.criteria import (gershgorin_delay_bound, lambert_w_roots, large_c_limit,
                             single_pin_delay_bound, single_pin_delay_curve,
                             single_pin_modal_weights, small_c_coefficients, small_c_estimate,
                             small_c_slope, tau_p_star)
from pinsym.errors import AssumptionError, ParameterError

ER_SEED = 44   # the first seed for which nx.gnp_random_graph(100, 0.03, seed) is connected


@pytest.fixture(scope="module")
def er_graph():
    G = nx.gnp_random_graph(100, 0.03, seed=ER_SEED)
    assert nx.is_connected(G)
    return G


# A weighted directed 4-node Laplacian (strongly connected, real diagonalisable spectrum) whose
# modal weights for pinned node 1 have mixed signs: (eqnx3) has three positive roots at c = 1.
W_DIRECTED = np.array([[0.0, 0.0, 0.12495286, 0.0],
                       [0.77909321, 0.0, 0.0, 0.39053631],
                       [0.0, 0.06357918, 0.0, 0.0],
                       [0.13302188, 0.97683276, 0.01363294, 0.0]])
L_DIRECTED = np.diag(W_DIRECTED.sum(1)) - W_DIRECTED


# ============================================================================ H(c, l)
def _brute_H(c, l, dps=30):
    """Independent H: min over a dense omega grid refined by golden section; bisection in tau.

    The first delay at which the grid's minimum of F is <= 0 is bracketed in double precision
    (a scan in steps of 2 %), the bracket is widened by a step on each side and checked at
    30 digits, and then bisected at 30 digits (45 halvings of a 4 % bracket: 1e-15 relative;
    70 golden-section steps: 1e-15 of the grid spacing in omega, the minimum's value to ~1e-30)."""
    with mp.workdps(dps):
        c, l = mp.mpf(c), mp.mpf(l)
        cf, lf = float(c), float(l)
        ws = np.linspace(0.0, cf + np.sqrt(2 * cf * lf), 3001)

        def F_grid(tau):
            return cf**2 + ws**2 + 2 * cf * (lf * np.cos(ws * float(tau)) - ws * np.sin(ws * float(tau)))

        def G(tau):
            i = int(np.argmin(F_grid(tau)))
            a, b = mp.mpf(ws[max(i - 1, 0)]), mp.mpf(ws[min(i + 1, len(ws) - 1)])
            f = lambda x: c**2 + x**2 + 2 * c * (l * mp.cos(x * tau) - x * mp.sin(x * tau))  # noqa: E731
            g = (mp.sqrt(5) - 1) / 2
            for _ in range(70):
                x1, x2 = b - g * (b - a), a + g * (b - a)
                if f(x1) < f(x2):
                    b = x2
                else:
                    a = x1
            return f((a + b) / 2)

        t = 0.01
        while F_grid(t).min() > 0:
            t *= 1.02
        lo, hi = mp.mpf(t) / mp.mpf("1.02") ** 2, mp.mpf(t) * mp.mpf("1.02")
        assert G(lo) > 0 >= G(hi), "the double-precision scan did not bracket the first zero"
        for _ in range(45):
            mid = (lo + hi) / 2
            if G(mid) > 0:
                lo = mid
            else:
                hi = mid
        return (lo + hi) / 2


@pytest.mark.parametrize("cv, lv", [(1.0, 2.0), (2.0, 0.5), (0.3, 5.0), (5.0, 1.0)])
def test_gershgorin_bound_against_brute_force(cv, lv):
    got = gershgorin_delay_bound(cv, lv)
    ref = _brute_H(cv, lv)
    # ref: independent grid + golden + bisection at 30 digits; the target accuracy is 1e-12
    assert abs(got - float(ref)) <= 1e-12 * float(ref)


def _golden_first_zero_H(c, l, dps=60, N=400):
    """Independent minimiser (grid + golden section at 60 digits) of the first zero tau_1(omega)."""
    with mp.workdps(dps):
        c, l = mp.mpf(c), mp.mpf(l)
        R = lambda x: mp.sqrt(l**2 + x**2)  # noqa: E731
        f = lambda x: (mp.acos(-(c**2 + x**2) / (2 * c * R(x))) - mp.atan2(x, l)) / x  # noqa: E731
        lo, hi = mp.sqrt(max(0, c**2 - 2 * c * l)), mp.sqrt(c**2 + 2 * c * l)
        xs = [lo + (hi - lo) * i / N for i in range(1, N)]
        i = min(range(len(xs)), key=lambda j: f(xs[j]))
        a, b = xs[max(i - 1, 0)], xs[min(i + 1, len(xs) - 1)]
        g = (mp.sqrt(5) - 1) / 2
        for _ in range(250):
            x1, x2 = b - g * (b - a), a + g * (b - a)
            a, b = (a, x2) if f(x1) < f(x2) else (x1, b)
        return f((a + b) / 2)


@pytest.mark.parametrize("cv, lv", [(5.0, 1e-9), (1e3, 1e-3), (1e-3, 1e4), (1.0, 1e-6)])
def test_gershgorin_bound_extreme_ratios(cv, lv):
    # c / l up to 5e9: tau_1 varies by < 1e-9 relative across the band
    ref = _golden_first_zero_H(cv, lv)
    assert abs(gershgorin_delay_bound(cv, lv) - float(ref)) <= 1e-12 * float(ref)


def test_gershgorin_bound_closed_form_l0_and_precision():
    for cv in (0.5, 1.0, 3.0):
        # ref: F = c^2 + w^2 - 2 c w sin(w tau) >= (w - c)^2 touches 0 at w = c, c tau = pi/2
        assert gershgorin_delay_bound(cv, 0.0) == pytest.approx(np.pi / (2 * cv), rel=1e-15)
    with mp.workdps(40):
        h = gershgorin_delay_bound(2, 1, dps=40)
        assert isinstance(h, mp.mpf)
        # at H the minimum over omega of F is 0: (omega*, H) solves the tangency system
        F, Fw = sy.lambdified("F"), sy.lambdified("dF_domega")
        wstar = mp.findroot(lambda x: Fw(x, 2, 1, h), 2)
        assert abs(F(wstar, 2, 1, h)) < mp.mpf("1e-35")   # 40 digits, F = O(1): rounding only
        # the dps=40 value agrees with the default float (1e-12 target)
        assert abs(h - gershgorin_delay_bound(2.0, 1.0)) < 1e-12 * h


def test_gershgorin_bound_is_first_zero_and_F_positive_before():
    cv, lv = 1.5, 2.5
    h = gershgorin_delay_bound(cv, lv)
    ws = np.linspace(0, 20, 200001)
    Fm = lambda tau: np.min(cv**2 + ws**2 + 2 * cv * (lv * np.cos(ws * tau) - ws * np.sin(ws * tau)))  # noqa: E731
    for frac in (0.2, 0.5, 0.9, 0.999):
        assert Fm(frac * h) > 0
    assert Fm(1.001 * h) < 0


@pytest.mark.parametrize("cv, lv, kappa", [(1.0, 2.0, 3.0), (0.7, 0.2, 0.1), (2.5, 4.0, 10.0)])
def test_gershgorin_bound_scaling(cv, lv, kappa):
    # ref: F(k w, k c, k l, tau / k) = k^2 F(w, c, l, tau), hence H(k c, k l) = H(c, l) / k
    assert gershgorin_delay_bound(kappa * cv, kappa * lv) == pytest.approx(
        gershgorin_delay_bound(cv, lv) / kappa, rel=1e-13)


def test_gershgorin_bound_decreases_in_c_and_l():
    # the paper's (commented) Fig. 1: H decreases with c and with l
    hs_c = [gershgorin_delay_bound(cv, 5.0) for cv in (0.5, 1, 2, 4, 8)]
    hs_l = [gershgorin_delay_bound(1.0, lv) for lv in (0.1, 1, 2, 5, 10)]
    assert all(np.diff(hs_c) < 0) and all(np.diff(hs_l) < 0)


@pytest.mark.parametrize("kw, name", [({"c": 0.0, "l": 1.0}, "c"), ({"c": -1.0, "l": 1.0}, "c"),
                                      ({"c": 1.0, "l": -1.0}, "l"), ({"c": 1.0, "l": 1.0, "dps": 5}, "dps"),
                                      ({"c": "1", "l": 1.0}, "c")])
def test_gershgorin_bound_bad_input(kw, name):
    with pytest.raises(ParameterError, match=name):
        gershgorin_delay_bound(**kw)


def test_tau_p_star():
    net = PinnedNetwork.from_graph(nx.path_graph(5), pinned=[0, 2], c=1.5)
    # ref: min over pinned degrees {1, 2} of H; H decreases in l
    assert tau_p_star(net) == gershgorin_delay_bound(1.5, 2.0)
    with mp.workdps(30):
        assert abs(tau_p_star(net, dps=30) - gershgorin_delay_bound(1.5, 2.0, dps=30)) == 0
    with pytest.raises(AssumptionError, match="at least one pinned"):
        tau_p_star(net.replace(pinned=[]))
    G = nx.disjoint_union(nx.path_graph(3), nx.path_graph(2))
    with pytest.raises(AssumptionError, match=r"\(H\)"):
        tau_p_star(PinnedNetwork.from_graph(G, pinned=[0]))


# ============================================================================ single pin
def _two_node_reference(cv):
    with mp.workdps(50):
        cv = mp.mpf(cv)
        zz = ((cv**2 - 4) + mp.sqrt((4 - cv**2) ** 2 + 4 * cv**2)) / 2   # c^2 (z+1) = z (z+4)
        return zz, mp.acos(-cv / (zz + 4)) / mp.sqrt(zz)


@pytest.mark.parametrize("cv", [0.25, 1.0, 2.0, 7.5])
def test_single_pin_two_nodes_closed_form(cv):
    net = PinnedNetwork.from_graph(nx.path_graph(2), pinned=[1], c=cv)
    zref, tref = _two_node_reference(cv)
    r = single_pin_delay_bound(net, dps=30)
    # double-precision eigenvectors (weights 1/2 to ~1e-16) limit the agreement
    assert len(r.Z) == 1 and abs(r.Z[0] - zref) <= 1e-14 * zref
    assert abs(r.tau_p - tref) <= 1e-14 * tref
    rh = single_pin_delay_bound(net, dps=40, eig_dps=50)
    with mp.workdps(40):
        assert abs(rh.tau_p - tref) <= mp.mpf("1e-35") * tref   # all at >= 40 digits
    assert r.unique_root_proved and r.max_z_is_min


def _grounded_reference(net, dps=40):
    """Z from c^2 prod(z + eta^2) = prod(z + theta^2) and tau from a direct resolvent solve."""
    L = np.asarray(net.L, dtype=float)
    q = net.pinned[0]
    th = np.linalg.eigvalsh(L)
    keep = [i for i in range(net.n) if i != q]
    eta = np.linalg.eigvalsh(L[np.ix_(keep, keep)])
    with mp.workdps(dps):
        cv = mp.mpf(net.c)
        h = lambda x: (mp.fsum(mp.log(x + mp.mpf(t) ** 2) for t in th)  # noqa: E731
                       - mp.fsum(mp.log(x + mp.mpf(e) ** 2) for e in eta) - 2 * mp.log(cv))
        lo, hi = mp.mpf("1e-12"), cv**2 + 1
        for _ in range(200):                      # h increases: bisection
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if h(mid) < 0 else (lo, mid)
        zz = (lo + hi) / 2
    wz = float(mp.sqrt(zz))
    S = np.linalg.solve(1j * wz * np.eye(net.n) + L, np.eye(net.n)[q])[q]
    a, b = net.c * S.real, -net.c * S.imag
    return float(zz), float(np.arctan2(b, -a) % (2 * np.pi)) / wz


@pytest.mark.parametrize("graph", ["er", "tree", "path"])
def test_single_pin_against_grounded_laplacian_method(graph, er_graph):
    G = {"er": er_graph, "tree": nx.random_labeled_tree(30, seed=3), "path": nx.path_graph(12)}[graph]
    net = PinnedNetwork.from_graph(G, pinned=[list(G)[0]], c=4.48)
    r = single_pin_delay_bound(net, dps=30)
    zref, tref = _grounded_reference(net)
    # both use double-precision eigenvalues of n <= 100 matrices: ~1e-13 relative
    assert r.unique_root_proved and len(r.Z) == 1
    assert abs(float(r.Z[0]) - zref) <= 1e-11 * zref
    assert abs(float(r.tau_p) - tref) <= 1e-11 * tref
    # at tau_p^M, j omega is a characteristic root: Delta(j omega) is singular
    w_ = float(r.omega)
    Delta = 1j * w_ * np.eye(net.n) + net.L + net.c * net.D * np.exp(-1j * w_ * float(r.tau_p))
    sv = np.linalg.svd(Delta, compute_uv=False)
    assert sv[-1] <= 1e-11 * sv[0]       # double-precision SVD of a singular matrix


def test_modal_weights_make_chsing_equal_eqnx1(er_graph):
    for G, q in [(er_graph, 0), (nx.path_graph(6), 2)]:
        net = PinnedNetwork.from_graph(G, pinned=[q], c=1.0)
        th, wt = single_pin_modal_weights(net)
        assert abs(wt.sum() - 1) < 1e-12
        for lam_ in (0.3 + 1.1j, -0.05 + 2.0j, 1.7):
            eqnx1 = np.linalg.solve(lam_ * np.eye(net.n) + net.L, np.eye(net.n)[q])[q]
            chsing = np.sum(wt / (lam_ + th))
            # residue expansion of the resolvent, double precision, O(1) values
            assert abs(chsing - eqnx1) <= 1e-12 * abs(eqnx1)
    # the printed reading (w_i = zeta_i = 1/n for undirected graphs) is not (eqnx1)
    net = PinnedNetwork.from_graph(nx.path_graph(6), pinned=[2])
    th, wt = single_pin_modal_weights(net, reading="printed")
    np.testing.assert_allclose(wt, 1 / 6, rtol=1e-12)   # ref: uniform Perron vector
    eqnx1 = np.linalg.solve(0.3j * np.eye(6) + net.L, np.eye(6)[2])[2]
    assert abs(np.sum(wt / (0.3j + th)) - eqnx1) > 1e-3


def test_tau_pM_depends_on_the_pinned_node():
    # Remark after Prop. single_pin_thm1 claims independence of the pinned node
    G = nx.path_graph(5)
    taus = [float(single_pin_delay_bound(PinnedNetwork.from_graph(G, pinned=[q], c=1.0)).tau_p)
            for q in range(5)]
    assert taus[0] == pytest.approx(taus[4], rel=1e-12) and taus[1] == pytest.approx(taus[3], rel=1e-12)
    assert min(abs(taus[0] - taus[1]), abs(taus[1] - taus[2])) > 0.1 * taus[0]   # clearly different
    printed = [float(single_pin_delay_bound(PinnedNetwork.from_graph(G, pinned=[q], c=1.0),
                                            reading="printed").tau_p) for q in range(5)]
    np.testing.assert_allclose(printed, printed[0], rtol=1e-12)   # holds for the printed reading


def test_single_pin_directed_mixed_sign_weights_all_roots():
    net = PinnedNetwork(L_DIRECTED, pinned=[1], c=1.0)
    r = single_pin_delay_bound(net, dps=30)
    assert not r.unique_root_proved and min(r.weights) < 0
    # ref: all positive roots of the cleared polynomial (pinsym.symbolic) by mpmath.polyroots
    m = len(r.thetas)
    p, th, wt = sy.secular_polynomial(m, zero_mode=True)
    with mp.workdps(60):
        subs = {sy.c: sp.Float(1)}
        subs.update({th[i]: sp.Float(str(r.thetas[i]), 40) for i in range(1, m)})
        subs.update({wt[i]: sp.Float(str(r.weights[i]), 40) for i in range(m)})
        coeffs = [mp.mpf(str(sp.N(cf.subs(subs), 50))) for cf in p.all_coeffs()]
        roots = mp.polyroots(coeffs, maxsteps=200, extraprec=200)
        ref = sorted(mp.re(x) for x in roots if abs(mp.im(x)) < mp.mpf("1e-30") and mp.re(x) > 0)
    assert len(r.Z) == len(ref) == 3
    for got, want in zip(r.Z, ref):
        assert abs(got - want) <= mp.mpf("1e-25") * want    # same weights, 30-digit solve
    # the smallest crossing delay is at max Z here, as (tauPP) assumes
    assert r.max_z_is_min and r.tau_p == min(r.taus) == r.taus[-1]
    assert abs(r.tau_p - r.tau_p_paper) <= mp.mpf("1e-25") * r.tau_p


# Upper-triangular-dominant directed Laplacian whose pinned node 0 has Perron weight ~2.6e-9:
# the crossing frequency is ~1e-9 (z ~ 1e-18), below the resolution of a double eigensolver.
L_TINY = np.array([
    [5.99968860e+00, 0.0, -2.45196884e+00, -1.19448245e+00, -2.35323731e+00],
    [-1.52280089e-02, 5.50697377e+00, -2.86579918e+00, -2.03550214e+00, -5.90444445e-01],
    [0.0, -7.78428912e-04, 3.16404024e-01, -1.04932569e-01, -2.10693026e-01],
    [0.0, 0.0, -3.68748209e-03, 2.47996295e+00, -2.47627547e+00],
    [0.0, 0.0, -2.30068057e-03, -8.77310354e-03, 1.10737841e-02]])
L_TINY = L_TINY - np.diag(L_TINY.sum(1))


def test_single_pin_tiny_perron_weight_root_is_found():
    net = PinnedNetwork(L_TINY, pinned=[0], c=0.3524151453287907)
    r = single_pin_delay_bound(net, dps=30)
    assert len(r.Z) >= 1 and r.Z[0] < 1e-15
    for zz in r.Z:
        w_ = float(mp.sqrt(zz))
        S = np.linalg.solve(1j * w_ * np.eye(5) + L_TINY, np.eye(5)[0])[0]
        # ref: direct resolvent solve; (j w I + L) has condition ~1/w ~ 1e9, so ~1e-7 accuracy
        assert net.c**2 * abs(S) ** 2 == pytest.approx(1.0, rel=1e-5)


def test_single_pin_directed_high_precision_eigen_data():
    net = PinnedNetwork(L_DIRECTED, pinned=[1], c=1.0)
    r, rh = single_pin_delay_bound(net), single_pin_delay_bound(net, eig_dps=40)
    assert len(rh.Z) == len(r.Z) == 3
    # LAPACK (eigenvector condition ~10) vs 40-digit mpmath.eig
    assert all(abs(a - b) <= 1e-12 * b for a, b in zip(r.Z, rh.Z))
    assert abs(r.tau_p - rh.tau_p) <= 1e-12 * rh.tau_p


def test_single_pin_curve_and_high_precision_eigen_data():
    net = PinnedNetwork.from_graph(nx.random_labeled_tree(12, seed=7), pinned=[3], c=1.0)
    cs = [0.3, 1.0, 3.0]
    curve = single_pin_delay_curve(net, cs)
    for cv, rc in zip(cs, curve):
        r = single_pin_delay_bound(net.replace(c=cv))
        assert rc.tau_p == r.tau_p
    rh = single_pin_delay_bound(net, dps=30, eig_dps=40)
    r = single_pin_delay_bound(net, dps=30)
    assert abs(rh.tau_p - r.tau_p) <= 1e-12 * r.tau_p   # LAPACK eigen-data vs 40-digit mpmath


@pytest.mark.parametrize("make, match", [
    (lambda: PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0, 1]), "exactly one pinned"),
    (lambda: PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0], tau_r=0.1), "tau_r = 0"),
    (lambda: PinnedNetwork.from_graph(nx.DiGraph([(0, 1), (1, 2)]), pinned=[0]), "irreducible"),
    (lambda: PinnedNetwork.from_graph(nx.DiGraph([(0, 1), (1, 2), (2, 0)]), pinned=[0]), "real spectrum"),
])
def test_single_pin_hypotheses(make, match):
    with pytest.raises(AssumptionError, match=match):
        single_pin_delay_bound(make())


def test_single_pin_c_zero_is_a_parameter_error():
    with pytest.raises(ParameterError, match="c"):
        single_pin_delay_bound(PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0], c=0.0))


# ============================================================================ Lambert W
def test_lambert_single_node_oracle():
    cv, tv = 1.3, 0.7
    net = PinnedNetwork(np.zeros((1, 1)), pinned=[0], c=cv, tau_r=tv, tau_p=tv)
    br = list(range(-3, 4))
    roots = lambert_w_roots(net, branches=br)
    ref = np.array([scipy.special.lambertw(-cv * tv, k=b) / tv for b in br])
    # ref: W_k(-c tau)/tau (DESIGN.md oracle); same scipy routine, so agreement to rounding
    np.testing.assert_allclose(roots[:, 0], ref, rtol=1e-14)


def _rel_singular(net, lam_):
    Delta = (lam_ * np.eye(net.n) + net.K - net.A * np.exp(-lam_ * net.tau_r)
             + net.c * net.D * np.exp(-lam_ * net.tau_p))
    sv = np.linalg.svd(Delta, compute_uv=False)
    return sv[-1] / sv[0]


def test_lambert_roots_are_characteristic_roots_and_solve_chsing1():
    tv = 0.4
    net = PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.5, tau_r=tv, tau_p=tv)
    roots = lambert_w_roots(net, branches=[-1, 0, 1])
    for lam_ in roots.ravel():
        assert _rel_singular(net, lam_) < 1e-12        # det Delta = 0 to double precision
    # (chsing1) with the derived weights, for roots not shared with the unpinned factor
    th, wt = single_pin_modal_weights(net)
    mus_unpinned = np.linalg.eigvals(np.asarray(net.A))
    l_ = 2.0
    for lam_ in roots.ravel():
        E = np.exp(-lam_ * tv)
        if np.min(np.abs(mus_unpinned - (lam_ + l_) / E)) < 1e-6:
            continue
        val = 1 + net.c * np.sum(wt * E / ((lam_ + l_) + (th - l_) * E))
        assert abs(val) < 1e-10              # rounding in the sum over 6 modes
    # s = mu tau e^{l tau} solves (eqnx22)
    mus = np.linalg.eigvals(np.asarray(net.A) - net.c * np.asarray(net.D))
    s_vals = mus * tv * np.exp(l_ * tv)
    for sv_ in s_vals:
        if np.min(np.abs(mus_unpinned - sv_ * np.exp(-l_ * tv) / tv)) < 1e-6:
            continue
        val = 1 + net.c * np.sum(wt / (np.exp(-l_ * tv) * sv_ / tv + (th - l_)))
        assert abs(val) < 1e-9


def test_lambert_all_pinned_and_several_pins():
    tv = 0.25
    net = PinnedNetwork.from_graph(nx.cycle_graph(5), pinned=[0, 2], c=0.8, tau_r=tv, tau_p=tv)
    roots = lambert_w_roots(net)
    assert roots.shape == (7, 5)
    assert max(_rel_singular(net, r) for r in roots.ravel()) < 1e-12
    # tau = 0: eigenvalues of -(L + c D)
    net0 = net.replace(tau_r=0.0, tau_p=0.0)
    r0 = lambert_w_roots(net0, branches=[0, 1])
    ref = np.sort_complex(np.linalg.eigvals(-(np.asarray(net.L) + 0.8 * np.asarray(net.D))))
    np.testing.assert_allclose(np.sort_complex(r0[0]), ref, atol=1e-12)
    assert np.all(np.isnan(r0[1]))


def test_lambert_high_precision():
    tv = 0.35
    net = PinnedNetwork.from_graph(nx.cycle_graph(5), pinned=[1], c=0.9, tau_r=tv, tau_p=tv)
    rd = lambert_w_roots(net, branches=[-1, 0, 2])
    rm = lambert_w_roots(net, branches=[-1, 0, 2], dps=40)
    # double vs 40 digits (both sorted by mu; eig(A - cD) is well conditioned here)
    np.testing.assert_allclose(rd.astype(complex), rm.astype(complex), rtol=1e-13)
    with mp.workdps(40):
        A_cD = mp.matrix((np.asarray(net.A) - 0.9 * np.asarray(net.D)).tolist())  # no mu = 0 here
        for lam_ in rm.ravel():
            Delta = (lam_ + 2) * mp.eye(5) - A_cD * mp.exp(-lam_ * tv)
            assert abs(mp.det(Delta)) < mp.mpf("1e-33") * max(1, abs(lam_)) ** 5   # 40 digits


def test_lambert_hypotheses():
    with pytest.raises(AssumptionError, match="tau_r = tau_p"):
        lambert_w_roots(PinnedNetwork.from_graph(nx.cycle_graph(4), pinned=[0], tau_r=0.1, tau_p=0.2))
    with pytest.raises(AssumptionError, match="L_ii = l"):
        lambert_w_roots(PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0], tau_r=0.1, tau_p=0.1))


# ============================================================================ small c
def _dominant_lambert(net):
    r = lambert_w_roots(net, branches=[0]).ravel()
    return r[np.argmax(r.real)]


def test_small_c_against_exact_roots():
    tv = 0.3
    base = PinnedNetwork.from_graph(nx.cycle_graph(5), pinned=[0, 2], tau_r=tv, tau_p=tv)
    l1, l2 = small_c_coefficients(base)
    # approxc1: pinning fraction / (1 + tau_r mean degree)
    assert l1 == pytest.approx(-(2 / 5) / (1 + tv * 2), rel=1e-14)
    for cv in (1e-3, 1e-2):
        exact = _dominant_lambert(base.replace(c=cv)).real
        e1 = abs(exact - small_c_estimate(base.replace(c=cv)))
        e2 = abs(exact - small_c_estimate(base.replace(c=cv), order=2))
        assert e1 == pytest.approx(abs(l2) * cv**2, rel=0.1)   # the first neglected term
        assert e2 <= 5 * cv**3                                  # O(c^3), constant ~ 1 here
        assert e2 < 1e-2 * e1


def test_small_c_against_symbolic_implicit_differentiation():
    L = np.array([[1.0, 0.0, -1.0], [-2.0, 2.0, 0.0], [0.0, -1.0, 1.0]])   # directed cycle
    D = [0]
    tr, tp = 0.3, 0.7
    net = PinnedNetwork(L, pinned=D, tau_r=tr, tau_p=tp)
    i1, i2 = sy.small_c_implicit(sp.Matrix(L).applyfunc(sp.nsimplify), sp.diag(1, 0, 0))
    ref1 = float(i1.subs({sy.tau_r: tr}))
    ref2 = float(i2.subs({sy.tau_r: tr, sy.tau_p: tp}))
    got1, got2 = small_c_coefficients(net)
    # ref: exact SymPy derivatives of det Delta; numpy null vector / solve: rounding only
    assert got1 == pytest.approx(ref1, rel=1e-13) and got2 == pytest.approx(ref2, rel=1e-12)
    # directed: psi is not uniform; psi^T A phi = psi^T K phi
    psi = sp.Matrix(L).T.nullspace()[0]
    psi = np.array([float(x) for x in psi / sum(psi)])
    assert not np.allclose(psi, 1 / 3)
    A = np.asarray(net.A)
    assert psi @ A @ np.ones(3) == pytest.approx(psi @ np.asarray(net.K) @ np.ones(3), rel=1e-14)
    assert small_c_slope(net) == got1


def test_small_c_hypotheses_and_order():
    with pytest.raises(AssumptionError, match="strongly connected"):
        small_c_slope(PinnedNetwork.from_graph(nx.DiGraph([(0, 1), (1, 2)]), pinned=[0]))
    with pytest.raises(AssumptionError, match="at least one pinned"):
        small_c_slope(PinnedNetwork.from_graph(nx.path_graph(3)))
    with pytest.raises(ParameterError, match="order"):
        small_c_estimate(PinnedNetwork.from_graph(nx.path_graph(3), pinned=[0]), order=3)


# ============================================================================ large c
def test_large_c_limit_tau_r_zero_path():
    n = 6
    net = PinnedNetwork.from_graph(nx.path_graph(n), pinned=[0], c=10.0, tau_p=0.01)
    # ref: L22 = path Laplacian minus an end node: eigenvalues 2 - 2 cos((2k-1) pi / (2n-1))
    ref = -(2 - 2 * np.cos(np.pi / (2 * n - 1)))
    assert large_c_limit(net) == pytest.approx(complex(ref), rel=1e-13)


def test_large_c_limit_cycle_lambert_closed_form():
    n, tv = 7, 0.3
    net = PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=[0], c=10.0, tau_r=tv, tau_p=0.05)
    # ref: unpinned nodes form a path P_{n-1}, K2 = 2 I, A22 eigenvalues 2 cos(j pi / n)
    alphas = 2 * np.cos(np.arange(1, n) * np.pi / n)
    roots = scipy.special.lambertw(alphas * tv * np.exp(2 * tv), k=0) / tv - 2
    ref = roots.real.max()
    got = large_c_limit(net)
    assert got.imag == 0 and got.real == pytest.approx(ref, rel=1e-12)   # brentq to 1e-15


def test_large_c_hypotheses():
    G = nx.path_graph(4)
    with pytest.raises(AssumptionError, match="at least one pinned"):
        large_c_limit(PinnedNetwork.from_graph(G))
    with pytest.raises(AssumptionError, match="all nodes pinned"):
        large_c_limit(PinnedNetwork.from_graph(G, pinned=[0, 1, 2, 3]))
    with pytest.raises(AssumptionError, match="tau_p c < pi/2"):
        large_c_limit(PinnedNetwork.from_graph(G, pinned=[0], c=10.0, tau_p=0.2))
    with pytest.raises(AssumptionError, match="strongly connected"):
        large_c_limit(PinnedNetwork.from_graph(nx.DiGraph([(0, 1), (1, 2)]), pinned=[0]))
    with pytest.raises(ParameterError, match="method"):
        large_c_limit(PinnedNetwork.from_graph(G, pinned=[0]), method="nope")


def test_sparse_networks_give_the_dense_results():
    G = nx.random_labeled_tree(15, seed=11)
    kw = dict(pinned=[2], c=1.2)
    dense, sparse = (PinnedNetwork.from_graph(G, sparse=flag, **kw) for flag in (False, True))
    assert sparse.is_sparse
    assert single_pin_delay_bound(sparse).tau_p == single_pin_delay_bound(dense).tau_p
    assert small_c_coefficients(sparse) == pytest.approx(small_c_coefficients(dense), rel=1e-14)
    assert tau_p_star(sparse) == tau_p_star(dense)
    assert large_c_limit(sparse.replace(tau_p=0.01)) == pytest.approx(
        large_c_limit(dense.replace(tau_p=0.01)), rel=1e-13)
    C = nx.cycle_graph(6)
    ds, ss = (PinnedNetwork.from_graph(C, sparse=f, pinned=[0, 3], c=0.5, tau_r=0.2, tau_p=0.2)
              for f in (False, True))
    np.testing.assert_allclose(lambert_w_roots(ss), lambert_w_roots(ds), rtol=1e-13)
