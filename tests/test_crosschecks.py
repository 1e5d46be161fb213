"""Cross-checks of pinsym.criteria against the certified root engine (issue 3, part 3).

Each test compares a formula of the paper, as evaluated by :mod:`pinsym.criteria`, with a
quantity that the test itself extracts from :mod:`pinsym.spectrum` (certified rightmost roots of
``det Delta``) or from a computation written out here.  No expected value is produced by the
function under test.

* tau_p^M (Proposition single_pin_thm1) = the first pinning delay at which the engine's rightmost
  root reaches the imaginary axis (march + bisection on the certified count, Newton on
  ``Re lambda(tau_p) = 0`` with ``d lambda / d tau_p`` from the null vectors of ``Delta``).
* Lambert-W roots (Proposition single_pin_thm2) = the engine's roots, as multisets.
* small c: lambda_1^1 = Richardson-extrapolated difference quotient of the engine's dominant root
  at c -> 0; the fitted orders of the first- and second-order errors.
* large c (Proposition 5): fitted decay order of ``|lambda(c) - mu*|`` with ``tau_p = 1 / c``.
* H(c, l) of Proposition 1: an independent double-precision minimisation, the monotonicity claimed
  in the paper's ``\\ignore{}`` text, and Proposition 1 itself on random small networks.

Every tolerance is stated with its reason next to the assertion.
"""

import networkx as nx
import numpy as np
import pytest
import scipy.optimize as so

import pinsym as ps

RTOL_TAU = 1e-9        # the target for tau_p^M versus the engine's crossing


# ------------------------------------------------------------------------------------ helpers
def _delta_and_derivatives(net, lam):
    """``Delta(lam)`` and its derivatives in ``lam`` and ``tau_p``, from K, A, D."""
    K = np.diag(np.asarray(net.degrees, dtype=float))
    A = np.asarray(net.A.toarray() if net.is_sparse else net.A, dtype=float)
    D = np.diag(np.asarray(net.pinned_mask, dtype=float))
    er, ep = np.exp(-lam * net.tau_r), np.exp(-lam * net.tau_p)
    I = np.eye(net.n)
    Delta = lam * I + K - A * er + net.c * D * ep
    d_lam = I + net.tau_r * A * er - net.c * net.tau_p * D * ep
    d_tau = -net.c * lam * D * ep
    return Delta, d_lam, d_tau


def _dlam_dtau_p(net, lam):
    """Implicit derivative ``d lambda / d tau_p = -(w^H Delta_tau v) / (w^H Delta_lam v)``.

    ``v``, ``w``: right and left null vectors of ``Delta(lam)`` (SVD); ``lam`` a simple root.
    """
    Delta, d_lam, d_tau = _delta_and_derivatives(net, lam)
    U, s, Vh = np.linalg.svd(Delta)
    v, w = Vh[-1].conj(), U[:, -1]
    assert s[-1] <= 1e-10 * s[0], "lam is not a root of Delta"
    return -(w.conj() @ d_tau @ v) / (w.conj() @ d_lam @ v)


def _unstable(net, tau_p):
    """Certified: some root has Re > 0 (argument-principle count of pinsym.spectrum)."""
    return ps.count_roots_right_of(net.replace(tau_p=float(tau_p)), 0.0) > 0


def first_crossing(net, seed, calls):
    """First ``tau_p`` at which the engine's rightmost root reaches ``Re = 0``.

    March ``tau_k = t0 1.2**k`` from ``t0 = min(tau_p^*, seed / 4)`` until the certified count of
    roots in ``Re > 0`` becomes positive (every earlier march point is certified stable; below
    ``tau_p^*`` Proposition 1 applies, itself checked against the engine below), bisect the
    bracket on that count to 2 %, then Newton on ``Re lambda(tau_p) = 0`` with ``lambda`` =
    ``dominant_root`` and the derivative from the null vectors.  ``seed`` only sets the scale of
    the march.  (The count is used for the march and the bisection because it is ~5x cheaper
    than ``dominant_root`` and ``count > 0`` iff ``Re(dominant) > 0``.)  A crossing followed by
    a return within one 20 % march step would go unseen.  Returns ``(tau, omega)``.
    """
    lo, t = 0.0, min(ps.tau_p_star(net), 0.25 * seed)
    for _ in range(40):
        calls["count"] += 1
        if _unstable(net, t):
            hi = t
            break
        lo, t = t, 1.2 * t
    else:
        raise AssertionError("no crossing found by the march")
    assert lo > 0, "unstable at the first march point: the seed is too large"
    while hi - lo > 0.02 * hi:
        mid = 0.5 * (lo + hi)
        calls["count"] += 1
        if _unstable(net, mid):
            hi = mid
        else:
            lo = mid
    t = 0.5 * (lo + hi)
    for _ in range(8):
        calls["dominant"] += 1
        r = ps.dominant_root(net.replace(tau_p=t))
        lam = r.value
        assert lam.imag > 0, "the crossing root should be a complex pair (single pin, omega > 0)"
        dlam = _dlam_dtau_p(net.replace(tau_p=t), lam)
        step = lam.real / dlam.real
        t -= step
        assert lo <= t <= hi, "Newton left the bracket"
        if abs(step) <= 1e-7 * t:     # quadratic convergence: the new iterate is within ~step**2
            return t, lam.imag - step * dlam.imag     # omega at the new iterate, to O(step**2)
    raise AssertionError("Newton on Re lambda(tau_p) = 0 did not converge")


# ----------------------------------------------------------------------- graphs of the paper
@pytest.fixture(scope="module")
def er100():
    G, seed = ps.connected_gnp(100, 0.03, seed=0)
    return G


# ============================================================ tau_p^M versus the engine's crossing
TREE = nx.random_labeled_tree(30, seed=1)
PATH = nx.path_graph(8)
RING8 = nx.cycle_graph(8)
# A weighted, strongly connected digraph with real, well-conditioned spectrum whose modal weights
# for node 3 have mixed signs: (eqnx2) has three positive roots z, and the non-monotone branch of
# single_pin_delay_bound (all roots of the secular equation, min over tau(z)) is exercised.
DIGRAPH_3Z = nx.DiGraph()
DIGRAPH_3Z.add_weighted_edges_from([
    (0, 1, 5.0), (0, 2, 0.2), (0, 3, 5.0), (0, 4, 5.0), (1, 0, 1.0), (1, 2, 0.2), (1, 3, 1.0),
    (1, 4, 1.0), (2, 0, 0.2), (2, 1, 5.0), (2, 4, 0.2), (3, 1, 0.2), (3, 2, 1.0), (4, 0, 0.2),
    (4, 3, 1.0)])


@pytest.mark.parametrize("graph, pinned, c", [
    (PATH, 0, 2.0),           # an end of the path (least central)
    (PATH, 3, 2.0),           # a middle node
    (TREE, 3, 3.0),           # degree 3
    (TREE, 24, 3.0),          # the hub (degree 5)
    (TREE, 1, 3.0),           # a leaf
    (DIGRAPH_3Z, 3, 8.0),     # directed, three crossing frequencies
    (RING8, 0, 5.0),          # repeated eigenvalues; the sine modes vanish on the pinned node
    (nx.complete_graph(5), 0, 1.0),    # theta = 5 four-fold
    (nx.star_graph(4), 1, 1.0),        # a leaf of a star
], ids=["path-end", "path-middle", "tree-deg3", "tree-hub", "tree-leaf", "digraph-3z",
        "ring", "K5", "star-leaf"])
def test_single_pin_bound_is_the_first_crossing(graph, pinned, c):
    # ref: the engine's first crossing (bisection on certified counts + Newton to ~1e-14);
    # tolerance 1e-9 relative (the target).  Both sides are double-precision limited:
    # tau_p^M through LAPACK eigenvectors (observed 1e-16..5e-16 relative, 3.6e-13 for the
    # digraph; with eig_dps=40 the digraph's difference drops to 8e-16, so that is the eigen-data
    # of single_pin_delay_bound), the crossing through Re lambda (~1e-15 / slope).
    # (The tree uses c = 3: with c = 1.5, tau_p^M = 11.08 and dominant_root hangs in
    # spectrum._scalar_zeros -- see the report of issue 3.)
    net = ps.PinnedNetwork.from_graph(graph, pinned=[pinned], c=c)
    b = ps.single_pin_delay_bound(net)
    if graph is DIGRAPH_3Z:
        assert len(b.Z) == 3 and not b.unique_root_proved
    calls = {"count": 0, "dominant": 0}
    tau, omega = first_crossing(net, float(b.tau_p), calls)
    print(f"tau_p^M = {float(b.tau_p):.15g}, crossing = {tau:.15g}, "
          f"rel diff = {abs(tau - float(b.tau_p)) / tau:.2e}, calls = {calls}")
    assert abs(tau - float(b.tau_p)) <= RTOL_TAU * tau
    assert abs(omega - float(b.omega)) <= RTOL_TAU * omega   # the crossing frequency
    assert ps.tau_p_star(net) < tau      # Prop. 1's sufficient bound lies below the exact crossing
    # the refined crossing is on the axis: |Re lambda| <= 1e-13 means |tau error| <= 1e-13 / slope
    # (slopes here 0.05..1), i.e. the Newton result itself is good to ~1e-12.
    assert abs(ps.dominant_root(net.replace(tau_p=tau)).value.real) <= 1e-13


def test_single_pin_bound_is_the_first_crossing_paper_er_network(er100):
    # The paper's E-R network (n = 100, p = 0.03), its "first node" and a degree-1 node, c = 4.48
    # (the value of the paper's Fig. single_region).  Same reference and tolerance as above.
    leaf = min(n for n, d in er100.degree() if d == 1)
    taus = {}
    for q in (0, leaf):
        net = ps.PinnedNetwork.from_graph(er100, pinned=[q], c=4.48)
        b = ps.single_pin_delay_bound(net)
        calls = {"count": 0, "dominant": 0}
        tau, omega = first_crossing(net, float(b.tau_p), calls)
        print(f"node {q} (degree {er100.degree(q)}): tau_p^M = {float(b.tau_p):.15g}, crossing = "
              f"{tau:.15g}, rel diff = {abs(tau - float(b.tau_p)) / tau:.2e}, calls = {calls}")
        assert abs(tau - float(b.tau_p)) <= RTOL_TAU * tau
        assert abs(omega - float(b.omega)) <= RTOL_TAU * omega
        assert ps.tau_p_star(net) < tau
        taus[q] = tau
    # The paper's Remark after Prop. single_pin_thm1 says tau_p^M does not depend on the pinned
    # node; the engine's crossings differ by far more than any tolerance.
    assert abs(taus[0] - taus[leaf]) > 1e-3 * taus[0]
    # The paper's printed reading of the weights (zeta = the Perron vector, 1/n here) makes the
    # bound node-independent -- 0.70688 for both -- and for the leaf it lies above the engine's
    # crossing 0.41936, so it is not a sufficient condition: at tau_p = 0.6 < printed tau_p^M the
    # engine certifies instability.
    printed = {q: float(ps.single_pin_delay_bound(ps.PinnedNetwork.from_graph(
        er100, pinned=[q], c=4.48), reading="printed").tau_p) for q in (0, leaf)}
    assert printed[0] == pytest.approx(printed[leaf], rel=1e-12)
    assert taus[leaf] < 0.6 < printed[leaf]
    assert ps.count_roots_right_of(ps.PinnedNetwork.from_graph(er100, pinned=[leaf], c=4.48,
                                                               tau_p=0.6), 0.0) > 0


# =========================================================== Lambert-W roots versus the engine
RING = RING8
COMPLETE = nx.complete_graph(5)
DIRECTED_RING = nx.cycle_graph(7, create_using=nx.DiGraph)


@pytest.mark.parametrize("graph, pinned", [
    (RING, [0]), (RING, [0, 4]), (RING, [0, 1, 3]),
    (COMPLETE, [0]), (COMPLETE, [1, 2]),
    (DIRECTED_RING, [0]), (DIRECTED_RING, [0, 3]),
], ids=["ring-1", "ring-2", "ring-3", "K5-1", "K5-2", "dring-1", "dring-2"])
@pytest.mark.parametrize("tau, c", [(0.3, 1.0), (1.0, 2.0)])
def test_lambert_w_roots_are_the_engine_roots(graph, pinned, tau, c):
    # ref: the engine's certified k = 8 rightmost roots (with multiplicity).  Tolerance 1e-12
    # absolute (roots are O(1)): both sides are double precision -- scipy's lambertw and
    # eig(A - cD) to a few ulp, the engine's Newton polish to backward error ~eps, and the roots
    # are simple or semisimple (the repeated ones of the ring and K5 come from a symmetric A - cD),
    # so the forward error is ~1e-15 (observed <= 3.6e-15).
    net = ps.PinnedNetwork.from_graph(graph, pinned=pinned, c=c, tau_r=tau, tau_p=tau)
    engine = ps.rightmost_roots(net, k=8)
    W = ps.lambert_w_roots(net, branches=range(-6, 7)).ravel()
    W = W[np.isfinite(W)]
    err = 0.0
    for r in engine:
        d = np.abs(W - r.value)
        err = max(err, d.min())
        # the multiplicity the engine reports = the number of Lambert roots at that point
        assert np.count_nonzero(d <= 1e-9) == r.multiplicity
    assert err <= 1e-12
    # ... and no Lambert root lies right of the engine's last one that the engine did not report
    # (the engine's list is certified complete to the right of its last root).
    last = min(r.value.real for r in engine)
    assert np.count_nonzero(W.real > last + 1e-9) == sum(
        r.multiplicity for r in engine if r.value.real > last + 1e-9)
    print(f"max |lambert - engine| = {err:.2e} over {sum(r.multiplicity for r in engine)} roots")


# ================================================================= small c: slope and orders
def _digraph():
    """A weighted, strongly connected digraph (a directed 12-ring plus 10 random chords)."""
    rng = np.random.default_rng(5)
    G = nx.DiGraph()
    n = 12
    for i in range(n):
        G.add_edge(i, (i + 1) % n, weight=float(rng.uniform(0.5, 2.0)))
    for _ in range(10):
        a, b = rng.choice(n, 2, replace=False)
        G.add_edge(int(a), int(b), weight=float(rng.uniform(0.5, 2.0)))
    assert nx.is_strongly_connected(G)
    return G


SMALL_C_NETS = {
    "er30": lambda: ps.PinnedNetwork.from_graph(ps.connected_gnp(30, 0.15, seed=3)[0],
                                                pinned=[0, 4, 9], tau_r=0.2, tau_p=0.5),
    "digraph": lambda: ps.PinnedNetwork.from_graph(_digraph(), pinned=[2, 7], tau_r=0.3, tau_p=0.4),
}


@pytest.mark.parametrize("name", list(SMALL_C_NETS))
def test_small_c_slope_and_error_orders(name):
    net = SMALL_C_NETS[name]()
    l1, l2 = ps.small_c_coefficients(net)
    assert l1 == ps.small_c_slope(net)

    # (a) slope.  ref: lambda(0) = 0 exactly (simple zero root of det Delta at c = 0 under (H)),
    # so D(h) = lambda(h) / h = l1 + l2 h + l3 h**2 + ...; two Richardson levels on h = 2e-4,
    # 4e-4, 8e-4 leave O(h**3) ~ 1e-10 and rounding ~ 1e-15 / h ~ 1e-11.  Tolerance 1e-6 (the
    # issue's); observed ~1e-12.
    hs = (2e-4, 4e-4, 8e-4)
    lam = [ps.dominant_root(net.replace(c=h)).value for h in hs]
    assert all(x.imag == 0 for x in lam)
    Dq = [x.real / h for x, h in zip(lam, hs)]
    R1 = [2 * Dq[0] - Dq[1], 2 * Dq[1] - Dq[2]]          # l1 - l3 h**2 / 2 + ...
    slope_fd = (4 * R1[0] - R1[1]) / 3
    print(f"{name}: lambda_1^1 = {l1:.15g}, Richardson = {slope_fd:.15g}, "
          f"diff = {abs(slope_fd - l1):.2e}")
    assert abs(slope_fd - l1) <= 1e-6
    # the second-order coefficient from the same data: (D(h) - l1) / h -> l2, O(h) error
    l2_fd = 2 * (Dq[0] - l1) / hs[0] - (Dq[1] - l1) / hs[1]      # Richardson: O(h**2)
    # error O(h**2) ~ 1e-8 plus rounding ~ 1e-15 / h**2 ~ 3e-8; observed 2e-9..7e-9
    assert abs(l2_fd - l2) <= 1e-6

    # (b) orders.  ref: the engine's dominant root (real) on c in [1e-3, 3e-2]; the errors
    # (1e-8..1e-5 for order 1, 1e-12..1e-7 for order 2) are far above the engine's ~1e-16.
    cs = np.geomspace(1e-3, 3e-2, 6)
    exact = np.array([ps.dominant_root(net.replace(c=float(c))).value.real for c in cs])
    est1 = np.array([ps.small_c_estimate(net.replace(c=float(c)), order=1) for c in cs])
    est2 = np.array([ps.small_c_estimate(net.replace(c=float(c)), order=2) for c in cs])
    p1 = np.polyfit(np.log(cs), np.log(np.abs(est1 - exact)), 1)[0]
    p2 = np.polyfit(np.log(cs), np.log(np.abs(est2 - exact)), 1)[0]
    print(f"{name}: fitted orders of the error: first order {p1:.4f}, second order {p2:.4f}")
    assert 1.9 <= p1 <= 2.1      # observed 1.994..1.999
    assert 2.9 <= p2 <= 3.1      # observed 2.995..2.999


# ======================================================================= large c, tau_p = 1/c
def _large_c_decay(net):
    """``mu*`` checked against method="engine"; the fitted decay order of ``|lambda(c) - mu*|``."""
    mu = ps.large_c_limit(net)
    # ref: the engine on the reduced problem; both double precision, mu* is a simple real root
    # (Perron), so agreement to a few ulp is expected; tolerance 1e-12 (observed 6e-17..3e-15).
    mu_engine = ps.large_c_limit(net, method="engine")
    assert abs(mu - mu_engine) <= 1e-12
    assert mu.imag == 0 and mu.real < 0
    cs = np.array([10.0, 30.0, 100.0, 300.0, 1000.0])
    lam = np.array([ps.dominant_root(net.replace(c=float(c), tau_p=1.0 / c)).value for c in cs])
    err = np.abs(lam - mu)
    order = -np.polyfit(np.log(cs), np.log(err), 1)[0]
    print(f"mu* = {mu.real:.15g}; |lambda(c) - mu*| = {np.array2string(err, precision=3)}; "
          f"fitted decay order = {order:.4f}")
    assert np.all(lam.real < 0)
    assert np.all(np.diff(err) < 0)
    return order


def test_large_c_limit_is_approached_at_rate_one_over_c(er100):
    # Prop. 5 setting of the paper: E-R n = 100, p = 0.03, 30 pinned, tau_r = 0.1, tau_p = 1/c
    # (c tau_p = 1 < pi/2).  Prop. 5 states only o(1); the first-order perturbation in eps = 1/c
    # predicts O(1/c).  Observed order 1.002; the range allows pre-asymptotic curvature at c = 10.
    pinned = ps.pin_random(100, 0.3, seed=0)
    net = ps.PinnedNetwork.from_graph(er100, pinned=pinned, c=10.0, tau_r=0.1, tau_p=0.1)
    assert 0.9 <= _large_c_decay(net) <= 1.1


def test_large_c_limit_directed():
    # The weighted digraph of the small-c test, 2 of 12 pinned, tau_r = 0.3.  Observed 0.976.
    net = ps.PinnedNetwork.from_graph(_digraph(), pinned=[2, 7], c=10.0, tau_r=0.3, tau_p=0.1)
    assert 0.9 <= _large_c_decay(net) <= 1.1


# ============================================================== H(c, l) and Proposition 1
def _H_reference(c, l):
    """``H(c, l)`` in double precision, written out independently of pinsym.

    For fixed omega, ``F = c**2 + omega**2 + 2 c R cos(omega tau + phi)`` (``R = hypot(l, omega)``,
    ``phi = atan2(omega, l)`` in ``(0, pi/2]``) first vanishes at
    ``tau_1 = (acos(kappa) - phi) / omega``, ``kappa = -(c**2 + omega**2) / (2 c R)``, on the band
    ``|kappa| <= 1``; ``H = min tau_1`` over the band (F is even in omega): a 2001-point scan and
    a bounded Brent minimisation around the best point.
    """
    def tau1(w):
        R = np.hypot(l, w)
        kappa = -(c * c + w * w) / (2 * c * R)
        return (np.arccos(np.clip(kappa, -1.0, 1.0)) - np.arctan2(w, l)) / w

    w_lo, w_hi = np.sqrt(max(0.0, c * c - 2 * c * l)), np.sqrt(c * c + 2 * c * l)
    ws = np.linspace(w_lo, w_hi, 2001)[1:-1]
    i = int(np.argmin(tau1(ws)))
    res = so.minimize_scalar(tau1, bounds=(ws[max(i - 1, 0)], ws[min(i + 1, len(ws) - 1)]),
                             method="bounded", options={"xatol": 1e-13})
    return float(res.fun)


@pytest.mark.parametrize("c, l", [(1.0, 2.0), (4.48, 1.0), (4.48, 4.0), (0.1, 5.0), (10.0, 0.3),
                                  (2.0, 37.0)])
def test_gershgorin_bound_against_independent_minimisation(c, l):
    # Tolerance 1e-9 relative: the reference minimises a smooth function to xatol = 1e-13 in
    # omega (value error ~ curvature * 1e-26) but evaluates tau_1 in double precision with acos
    # away from +-1 at the interior minimum (~1e-15 relative); 1e-9 leaves room for both.
    assert abs(ps.gershgorin_delay_bound(c, l) - _H_reference(c, l)) <= 1e-9 * _H_reference(c, l)


def test_gershgorin_bound_monotone_where_the_paper_says():
    # \ignore{} text of Prop. 1: "H(c, l) decreases with respect to both c and l".
    # Scaling omega = c w, tau = t / c in (F) gives H(c, l) = H(1, l / c) / c exactly (checked to
    # 1e-12 relative: both sides are 30-digit computations rounded to double).  So H decreasing in
    # l  <=>  h(r) = H(1, r) decreasing, and H decreasing in c  <=>  r h(r) increasing.
    for c, l in [(0.1, 0.3), (2.0, 5.0), (7.0, 0.01), (0.01, 100.0)]:
        assert ps.gershgorin_delay_bound(c, l) == pytest.approx(
            ps.gershgorin_delay_bound(1.0, l / c) / c, rel=1e-12)
    rs = np.geomspace(1e-6, 1e6, 49)
    h = np.array([ps.gershgorin_delay_bound(1.0, float(r)) for r in rs])
    assert np.all(np.diff(h) < 0)            # decreasing in l (for every c)
    assert np.all(np.diff(rs * h) > 0)       # decreasing in c (for every l)
    # Found: the claim holds on the whole scanned range r = l / c in [1e-6, 1e6] (12 decades;
    # also at l = 0, H = pi / (2 c)).  Asymptotes: h(r) = pi/2 - 0.862 r + ... (r -> 0) and
    # h(r) sqrt(r) -> ~1.974 (r -> inf; 1.9738 at r = 1e8), so a violation outside the scanned
    # range is not expected either (not proved).
    assert h[0] == pytest.approx(np.pi / 2, abs=1e-5)
    assert 1.96 <= h[-1] * np.sqrt(rs[-1]) <= 1.98


def test_degree_ordering_of_H_does_not_carry_over_to_the_exact_bound(er100):
    # The \ignore{} text reads H's monotonicity in l as "pinning lower-degree nodes [gives] a
    # larger tau_p^*".  For the bound H that holds (H(c, 1) > H(c, 4)); for the *exact* admissible
    # delay it does not: on the paper's E-R network with c = 4.48 and a single pin, pinning the
    # degree-1 node 5 loses stability at tau_p = 0.4194 (the first crossing, see
    # test_single_pin_bound_is_the_first_crossing_paper_er_network), pinning the degree-4 node 0
    # only at tau_p = 1.1316.  At tau_p = 0.8 the engine certifies one stable and one unstable.
    c, tau = 4.48, 0.8
    assert er100.degree(5) == 1 and er100.degree(0) == 4
    assert ps.gershgorin_delay_bound(c, 1.0) > ps.gershgorin_delay_bound(c, 4.0)
    low = ps.PinnedNetwork.from_graph(er100, pinned=[5], c=c, tau_p=tau)
    high = ps.PinnedNetwork.from_graph(er100, pinned=[0], c=c, tau_p=tau)
    assert ps.count_roots_right_of(low, 0.0) > 0     # degree 1 pinned: unstable
    assert ps.count_roots_right_of(high, 0.0) == 0   # degree 4 pinned: stable
    # Prop. 1 itself is consistent: tau_p^* = H(c, 1) ~ 0.31 is below 0.4194.
    assert ps.tau_p_star(low) < 0.4193


def _random_small_networks():
    out = []
    for seed in range(4):
        rng = np.random.default_rng(100 + seed)
        G, _ = ps.connected_gnp(7, 0.4, seed=10 * seed)
        for u, v in G.edges:
            G[u][v]["weight"] = float(rng.uniform(0.3, 2.0))
        pinned = sorted(int(i) for i in rng.choice(7, size=int(rng.integers(1, 4)), replace=False))
        out.append((f"gnp-{seed}", G, pinned, float(rng.uniform(0.5, 3.0))))
    # a digraph that is not strongly connected but satisfies (H): a directed path fed by node 0
    # plus a back edge 4 -> 2 (source component {0}, pinned)
    D = nx.DiGraph([(0, 1), (1, 2), (2, 3), (3, 4), (4, 2)])
    out.append(("dipath", D, [0], 1.7))
    out.append(("digraph", _digraph(), [2, 7], 1.3))     # weighted, strongly connected
    return out


@pytest.mark.parametrize("name, graph, pinned, c", _random_small_networks(),
                         ids=[case[0] for case in _random_small_networks()])
def test_proposition_1_on_random_small_networks(name, graph, pinned, c):
    # Prop. 1: tau_p < tau_p^* => stable for all tau_r >= 0.  ref: the engine's certified count of
    # roots in Re > 0 (exact integer; no tolerance) at tau_p = 0.999 tau_p^*.
    net = ps.PinnedNetwork.from_graph(graph, pinned=pinned, c=c)
    assert net.satisfies_H()
    tau_p = 0.999 * ps.tau_p_star(net)
    for tau_r in (0.0, 0.3, 2.0, 10.0):
        probe = net.replace(tau_p=tau_p, tau_r=tau_r)
        assert ps.count_roots_right_of(probe, 0.0) == 0, (name, tau_r)
        assert ps.dominant_root(probe).value.real < 0
