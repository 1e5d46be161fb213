"""Tests of pinsym.spectrum against closed forms, a second method and high precision.

References (never computed by pinsym.spectrum): the Lambert W oracles of tests/oracles.py,
dense eigenvalues of the delay-free problem, the full dense collocation matrix at a high
order N (a second discretisation, independent of the shift-invert search), and mpmath.
"""

import mpmath as mp
import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pinsym as ps
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum.collocation import Collocation

from . import oracles

# Double precision on roots of modulus O(1..100): 1e-12 relative leaves a margin of
# about 100 ulp for the Newton polish and for scipy's lambertw.
RTOL = 1e-12


def values(roots):
    return np.array([r.value for r in roots])


def assert_roots_match(roots, ref, rtol=RTOL):
    got = values(roots)
    ref = np.asarray(ref)[: got.size]
    scale = np.maximum(1.0, np.abs(ref))
    err = np.abs(got - ref) / scale
    assert err.max() <= rtol, f"max rel error {err.max():.2e}\n got {got}\n ref {ref}"


def expand(roots):
    """Repeat each root by its multiplicity."""
    return np.concatenate([[r.value] * r.multiplicity for r in roots])


# ------------------------------------------------------------------------------- oracles
@pytest.mark.parametrize("c,tau", [(1.0, 1.0), (0.3, 2.0), (2.0, 0.7), (5.0, 0.05)])
def test_single_pinned_node_lambert_w(c, tau):
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=c, tau_p=tau)
    roots = ps.rightmost_roots(net, 7)
    ref = oracles.single_node(c, tau)  # ref: W_k(-c tau)/tau, k = -6..6
    assert_roots_match(roots, ref)


@pytest.mark.parametrize("graph", [nx.path_graph(6), nx.star_graph(4), nx.cycle_graph(7)])
def test_all_pinned_without_transmission_delay(graph):
    net = ps.PinnedNetwork.from_graph(graph, pinned=list(graph), c=1.5, tau_r=0.0, tau_p=0.7)
    ref = oracles.all_pinned_no_transmission(net.L, 1.5, 0.7)
    roots = ps.rightmost_roots(net, 8)
    got = expand(roots)
    np.testing.assert_allclose(got, ref[: got.size], rtol=RTOL, atol=RTOL)


@pytest.mark.parametrize("pinned", [[0], [0, 5], [0, 3, 6, 9], [1, 2, 3]])
def test_regular_graph_equal_delays(pinned):
    G = nx.cycle_graph(12)
    net = ps.PinnedNetwork.from_graph(G, pinned=pinned, c=2.0, tau_r=0.4, tau_p=0.4)
    ref = oracles.regular_equal_delays(net.A, 2.0, net.pinned_mask, 2.0, 0.4)
    got = expand(ps.rightmost_roots(net, 10))
    np.testing.assert_allclose(got, ref[: got.size], rtol=RTOL, atol=RTOL)


def test_directed_regular_graph_complex_roots():
    # directed ring: each node receives from its predecessor with weight 1.5, L_ii = 1.5
    G = nx.DiGraph()
    for i in range(8):
        G.add_edge(i, (i + 1) % 8, weight=1.5)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 4], c=1.0, tau_r=0.3, tau_p=0.3)
    ref = oracles.regular_equal_delays(net.A, 1.5, net.pinned_mask, 1.0, 0.3)
    roots = ps.rightmost_roots(net, 6)
    assert any(abs(r.value.imag) > 0.1 for r in roots)
    got = expand(roots)
    np.testing.assert_allclose(got, ref[: got.size], rtol=RTOL, atol=RTOL)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_delay_is_an_eigenvalue_problem_with_negative_real_parts(seed):
    G = nx.gnp_random_graph(15, 0.2, seed=seed, directed=True)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 1, 2], c=0.7)
    ref = oracles.no_delay(net.L, net.pinned_mask, 0.7)
    got = expand(ps.rightmost_roots(net, 5))
    np.testing.assert_allclose(got, ref[: got.size], rtol=RTOL, atol=RTOL)
    if net.satisfies_H():  # Corollary 1 of the paper
        assert ref.real.max() < 0
        assert ps.is_stable(net)


def test_one_delay_zero_each_way():
    G = nx.cycle_graph(6)
    a = ps.PinnedNetwork.from_graph(G, pinned=list(G), c=1.0, tau_r=0.0, tau_p=0.5)
    ref = oracles.all_pinned_no_transmission(a.L, 1.0, 0.5)
    np.testing.assert_allclose(expand(ps.rightmost_roots(a, 6))[:6], ref[:6], rtol=RTOL)
    # tau_p = 0, tau_r > 0: compare with the dense collocation matrix at high order
    b = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0, tau_r=0.5, tau_p=0.0)
    ev = np.linalg.eigvals(Collocation(CharacteristicMatrix.from_network(b), 48).dense_matrix())
    ev = ev[np.lexsort((-ev.imag, -np.round(ev.real, 8)))]
    got = expand(ps.rightmost_roots(b, 6))
    # collocation at N = 48 is accurate to ~1e-10 for these moderate roots
    np.testing.assert_allclose(got, ev[: got.size], rtol=1e-9, atol=1e-9)


# ------------------------------------------------------------------------------- structure
def test_double_roots_of_a_ring_with_evenly_spaced_pins():
    G = nx.cycle_graph(20)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 5, 10, 15], c=2.0, tau_r=0.3, tau_p=0.3)
    roots = ps.rightmost_roots(net, 8)
    ref = oracles.regular_equal_delays(net.A, 2.0, net.pinned_mask, 2.0, 0.3)
    assert any(r.multiplicity == 2 for r in roots)
    got = expand(roots)
    np.testing.assert_allclose(got, ref[: got.size], rtol=1e-11, atol=1e-11)
    # the argument principle agrees with the multiplicities
    alpha = 0.5 * (roots[-1].value.real + roots[-2].value.real) if roots[-1].value.real != roots[-2].value.real else roots[-1].value.real - 1e-3
    assert ps.count_roots_right_of(net, alpha) == sum(r.multiplicity for r in roots if r.value.real > alpha)


def test_exact_roots_where_delta_is_singular():
    # star with the hub pinned: e_i - e_j on two leaves is a Laplacian mode vanishing on the
    # pinned node, so lam = -1 (leaf degree) is a root of multiplicity leaves - 1, exactly.
    G = nx.star_graph(5)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0, tau_r=0.2, tau_p=0.3)
    roots = ps.rightmost_roots(net, 3)
    minus_one = [r for r in roots if abs(r.value + 1) < 1e-12]
    assert len(minus_one) == 1 and minus_one[0].multiplicity == 4
    assert minus_one[0].residual < 1e-15
    with pytest.raises(ps.ConvergenceError, match="alpha"):
        ps.count_roots_right_of(net, -1.0)


def test_sparse_and_dense_storage_agree():
    G = nx.cycle_graph(60)
    dense = ps.PinnedNetwork.from_graph(G, pinned=[0, 20, 40], c=2.0, tau_r=0.1, tau_p=0.5)
    sparse = dense.replace(L=sp.csr_matrix(dense.L))
    a, b = values(ps.rightmost_roots(dense, 5)), values(ps.rightmost_roots(sparse, 5))
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-13)
    assert ps.count_roots_right_of(dense, -0.5) == ps.count_roots_right_of(sparse, -0.5)


def test_large_sparse_regular_network_against_lambert_w():
    n = 1000
    G = nx.cycle_graph(n)
    net = ps.PinnedNetwork.from_graph(G, pinned=list(range(0, n, 10)), c=2.0, tau_r=0.2, tau_p=0.2, sparse=True)
    assert net.is_sparse
    r = ps.dominant_root(net)
    # dominant of the closed form: mu ranges over eig(A - cD) of the ring (dense eig, n = 2000)
    ref = oracles.regular_equal_delays(net.A.toarray(), 2.0, net.pinned_mask, 2.0, 0.2, branches=[0, -1])
    assert abs(r.value - ref[0]) <= RTOL * max(1, abs(ref[0]))


# ------------------------------------------------------------------------------- second methods
def test_collocation_newton_and_refine_agree():
    G = nx.DiGraph()
    rng = np.random.default_rng(1)
    for u, v in [(0, 1), (1, 2), (2, 3), (3, 0), (1, 3), (2, 0), (3, 4), (4, 1)]:
        G.add_edge(u, v, weight=float(rng.uniform(0.5, 2.0)))
    net = ps.PinnedNetwork.from_graph(G, pinned=[2], c=3.0, tau_r=0.3, tau_p=0.6)
    roots = ps.rightmost_roots(net, 5)
    assert any(abs(r.value.imag) > 0.1 for r in roots)
    ev = np.linalg.eigvals(Collocation(CharacteristicMatrix.from_network(net), 40).dense_matrix())
    for r in roots:
        # collocation (N = 40) alone: ~1e-10; the polish must land within that of it
        assert np.min(np.abs(ev - r.value)) < 1e-8 * max(1, abs(r.value))
        assert r.residual < 1e-14
        with mp.workdps(50):
            z = ps.refine(net, r, dps=50)
            # 50-digit value vs double: the double root is correct to ~1e-15 relative
            assert abs(complex(z) - r.value) <= 1e-13 * max(1, abs(r.value))
        # and refine converged to its 50 digits: a 70-digit refinement agrees to 1e-48
        with mp.workdps(70):
            z70 = ps.refine(net, r, dps=70)
            assert abs(z70 - z) <= mp.mpf(10) ** -48 * max(1, abs(z70))


@pytest.mark.parametrize("normaliser", ["auto", "low-rank", "delay-free", "diagonal", "modal"])
def test_count_against_closed_form_counts(normaliser):
    # each of the four certificates (low-rank determinant lemma, delay-free, decoupled and modal
    # normalisers) against Lambert-W counts; "auto" is what count_roots_right_of uses
    from pinsym.spectrum.certificate import _count

    def count(net, alpha):
        return _count(CharacteristicMatrix.from_network(net), alpha, normaliser=normaliser).count

    c, tau = 1.0, 1.0
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=c, tau_p=tau)
    ref = oracles.single_node(c, tau, range(-40, 41))
    for alpha in [0.5, -0.1, -0.5, -2.2, -3.0, -3.5]:
        assert count(net, alpha) == int(np.sum(ref.real > alpha))
    G = nx.cycle_graph(12)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 6], c=2.0, tau_r=0.4, tau_p=0.4)
    ref = oracles.regular_equal_delays(net.A, 2.0, net.pinned_mask, 2.0, 0.4, branches=range(-30, 31))
    for alpha in [0.0, -0.2, -1.0, -2.5]:
        assert count(net, alpha) == int(np.sum(ref.real > alpha))
    # all pinned, tau_r = 0 (the low-rank form with m = n): -theta + W_k(-c tau e^{theta tau}) / tau
    G = nx.path_graph(5)
    net = ps.PinnedNetwork.from_graph(G, pinned=range(5), c=1.3, tau_p=0.8)
    ref = oracles.all_pinned_no_transmission(net.L, 1.3, 0.8, branches=range(-40, 41))
    for alpha in [0.0, -0.7, -2.0]:
        assert count(net, alpha) == int(np.sum(ref.real > alpha))


def test_count_with_five_fold_roots():
    # A perfect matching on 10 nodes, all pinned, two unequal delays: every root of the
    # 2-node network is a root of multiplicity 5 here (five identical decoupled blocks).  A
    # contour walk that aliases one 2 pi of a five-fold cluster gave 58 instead of 60 here
    # once; the 2-node counts come from the decoupled normaliser (no low-rank form involved).
    from pinsym.spectrum.certificate import _count

    kw = dict(c=1.0777365673588928, tau_r=1.2512093374271798, tau_p=1.7982095667018891)
    G = nx.Graph([(2 * i, 2 * i + 1) for i in range(5)])
    net = ps.PinnedNetwork.from_graph(G, pinned=range(10), **kw)
    two = ps.PinnedNetwork.from_graph(nx.Graph([(0, 1)]), pinned=[0, 1], **kw)
    for alpha in [-1.1166167696844969, -0.3, 0.0]:
        ref = 5 * _count(CharacteristicMatrix.from_network(two), alpha, normaliser="diagonal").count
        for nm in ["low-rank", "delay-free", "modal"]:
            assert _count(CharacteristicMatrix.from_network(net), alpha, normaliser=nm).count == ref


@settings(max_examples=30, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 9), p=st.floats(0.2, 0.9), seed=st.integers(0, 10_000), regular=st.booleans(),
       c=st.floats(0.1, 4.0), tau_r=st.floats(0.0, 1.5), tau_p=st.floats(0.0, 2.0), alpha=st.floats(-2.0, 0.3))
def test_low_rank_count_agrees_with_the_delay_free_normaliser(n, p, seed, regular, c, tau_r, tau_p, alpha):
    # the low-rank certificate applies to tau_r = 0 (any undirected graph) and to regular
    # undirected graphs; the delay-free normaliser is a different function on the same contour
    from pinsym.spectrum.certificate import _count

    if regular:
        G = nx.cycle_graph(n + 1)
    else:
        G, tau_r = nx.gnp_random_graph(n, p, seed=seed), 0.0
    rng = np.random.default_rng(seed)
    pinned = sorted(rng.choice(G.number_of_nodes(), int(rng.integers(1, G.number_of_nodes() + 1)), replace=False))
    net = ps.PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)
    prob = CharacteristicMatrix.from_network(net)
    try:
        ref = _count(prob, alpha, normaliser="delay-free").count
    except ps.ConvergenceError:
        return  # a root on (or within rounding of) the line: no reference
    assert _count(CharacteristicMatrix.from_network(net), alpha, normaliser="low-rank").count == ref


def test_root_box_contains_the_closed_form_roots():
    # every root with Re >= alpha lies in [alpha, X] x [-Y, Y] (pinsym._delta.CharacteristicMatrix.box)
    cases = []
    G = nx.cycle_graph(12)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 6], c=2.0, tau_r=0.4, tau_p=0.4)
    cases.append((net, oracles.regular_equal_delays(net.A, 2.0, net.pinned_mask, 2.0, 0.4, branches=range(-30, 31))))
    net = ps.PinnedNetwork.from_graph(nx.path_graph(5), pinned=range(5), c=1.3, tau_p=0.8)
    cases.append((net, oracles.all_pinned_no_transmission(net.L, 1.3, 0.8, branches=range(-40, 41))))
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=3.0, tau_p=1.0)
    cases.append((net, oracles.single_node(3.0, 1.0, range(-40, 41))))
    D = nx.DiGraph([(0, 1), (1, 2), (2, 0), (0, 3), (3, 1)])  # directed: no symmetric shortcut
    net = ps.PinnedNetwork.from_graph(D, pinned=[0], c=1.0, tau_r=0.3, tau_p=0.3)
    cases.append((net, values(ps.rightmost_roots(net, 30))))
    for net, roots in cases:
        prob = CharacteristicMatrix.from_network(net)
        for alpha in [0.0, -0.5, -1.5, -3.0]:
            X, Y = prob.box(alpha)
            right = roots[roots.real >= alpha]
            assert np.all(right.real <= X * (1 + 1e-12) + 1e-12) and np.all(np.abs(right.imag) <= Y * (1 + 1e-12) + 1e-12)
            assert X <= prob.bound(alpha) and Y <= prob.bound(alpha)


def test_known_roots_divided_out_leave_the_count_unchanged():
    # dividing known roots out of det Delta is exact bookkeeping, also with wrong "roots"
    from pinsym.spectrum.certificate import _count

    G, _ = ps.connected_gnp(40, 0.1, seed=3)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 5, 9], c=0.8, tau_r=0.2, tau_p=0.3)
    prob = CharacteristicMatrix.from_network(net)
    roots = ps.rightmost_roots(net, 6)
    alpha = 0.5 * (roots[0].value.real + roots[-1].value.real)
    ref = _count(prob, alpha).count
    assert ref == sum(r.multiplicity for r in roots if r.value.real > alpha)
    for known in [roots, roots[:1], [roots[0].value + 0.05, -0.3 + 0.2j, -0.3 - 0.2j]]:
        assert _count(CharacteristicMatrix.from_network(net), alpha, known=known).count == ref


def test_unstable_network():
    # c tau > pi/2 destabilises a single pinned node (roots of mu + e^{-mu tau})
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=2.0, tau_p=1.0)
    assert not ps.is_stable(net)
    assert ps.count_roots_right_of(net, 0.0) == 2
    assert ps.is_stable(net.replace(tau_p=0.7))


def test_characteristic_matrix_vanishes_at_a_root():
    G = nx.path_graph(5)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0, tau_r=0.2, tau_p=0.4)
    r = ps.dominant_root(net)
    M = ps.characteristic_matrix(net, r.value)
    s = np.linalg.svd(M, compute_uv=False)
    assert s[-1] / s[0] < 1e-14


# ------------------------------------------------------------------------------- properties
small_graphs = st.builds(
    lambda n, p, seed, directed: nx.gnp_random_graph(n, p, seed=seed, directed=directed),
    st.integers(3, 9), st.floats(0.3, 0.9), st.integers(0, 10_000), st.booleans())


@settings(max_examples=25, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(G=small_graphs, c=st.floats(0.2, 3.0), tau_r=st.floats(0.0, 1.0), tau_p=st.floats(0.0, 1.0))
def test_properties_on_random_small_graphs(G, c, tau_r, tau_p):
    # pin one node of every source component so that (H) holds and 0 is not a root
    probe = ps.PinnedNetwork.from_graph(G)
    pinned = [comp[0] for comp in probe.source_components()]
    net = ps.PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)
    roots = ps.rightmost_roots(net, 4)
    vals = values(roots)
    # conjugate symmetry: the list is closed under conjugation (the last pair may be cut)
    for z in vals[:-1]:
        assert np.min(np.abs(vals - np.conj(z))) <= 1e-10 * max(1, abs(z))
    count = ps.count_roots_right_of(net, 0.0)
    assert isinstance(count, int) and count >= 0
    # Re of the dominant root is continuous in c (a max of continuous branches)
    r0 = ps.dominant_root(net).value.real
    r1 = ps.dominant_root(net.replace(c=c * (1 + 1e-7))).value.real
    assert abs(r1 - r0) <= 1e-4 * max(1.0, abs(r0))


# ------------------------------------------------------------------------------- bad input
def test_bad_k():
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    for k in [0, -1, 1.5, True, "3"]:
        with pytest.raises(ps.ParameterError, match="k"):
            ps.rightmost_roots(net, k)


def test_bad_alpha():
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    for a in [float("nan"), float("inf"), "x", None]:
        with pytest.raises(ps.ParameterError, match="alpha"):
            ps.count_roots_right_of(net, a)


def test_bad_lam():
    # refine's bad dps and root: tests/test_refine.py::test_bad_dps_and_root
    net = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    with pytest.raises(ps.ParameterError, match="lam"):
        ps.characteristic_matrix(net, complex("nan"))


def test_long_pinning_delay_and_both_normalisers_agree():
    # tau_p ~ 11: the Lambert-W zeros of the decoupled normaliser are dense along the
    # imaginary axis; only those inside the contour's height are enumerated.
    from pinsym.spectrum.certificate import _count

    net = ps.PinnedNetwork.from_graph(nx.random_labeled_tree(30, seed=1), pinned=[3], c=1.5, tau_p=10.9695)
    r = ps.dominant_root(net)
    assert abs(r.value.real) < 1e-2 and r.value.imag > 0.1
    prob = CharacteristicMatrix.from_network(net)
    for alpha in [r.value.real - 5e-3, 0.0]:
        assert _count(prob, alpha, normaliser="diagonal").count == _count(prob, alpha, normaliser="delay-free").count


def test_lambert_zeros_against_the_branches():
    # _scalar_zeros_many (all c at once) against an independent enumeration of the Lambert W
    # branches -kk + W_j(-c tp e^{kk tp}) / tp, j = -60..60, filtered to the region; without a
    # delay (or c = 0) the one zero is -(kk + c)
    from scipy.special import lambertw

    from pinsym.spectrum.lambert import _scalar_zeros_many

    rng = np.random.default_rng(0)
    for _ in range(60):
        kk, tp = rng.uniform(0, 5), rng.choice([0.0, rng.uniform(0.05, 3.0)])
        cs = np.concatenate([[0.0], rng.uniform(-5, 5, size=5)])
        alpha, im = rng.uniform(-4, 1), rng.uniform(0.5, 60)
        z, idx = _scalar_zeros_many(kk, cs, tp, alpha, im)
        for i, c in enumerate(cs):
            if tp > 0 and c != 0:
                ref = np.array([-kk + lambertw(-c * tp * np.exp(kk * tp), j) / tp for j in range(-60, 61)])
            else:
                ref = np.array([-(kk + c) + 0j])
            ref = np.sort_complex(ref[(ref.real > alpha) & (np.abs(ref.imag) <= im)])
            np.testing.assert_allclose(np.sort_complex(z[idx == i]), ref, rtol=1e-12, atol=1e-12)


def test_eigendecomposition_cache_is_keyed_by_the_matrix():
    from pinsym.spectrum.lowrank import _eigh_cached

    rng = np.random.default_rng(1)
    M = rng.standard_normal((6, 6))
    M = M + M.T
    ev1, U1 = _eigh_cached(M)
    ev2, U2 = _eigh_cached(M.copy())  # equal matrix: the same (read-only) arrays
    assert ev2 is ev1 and U2 is U1 and not ev1.flags.writeable
    M2 = M.copy()
    M2[0, 1] = M2[1, 0] = M[0, 1] + 1e-12  # a different matrix is decomposed afresh
    ev3, _ = _eigh_cached(M2)
    assert ev3 is not ev1
    np.testing.assert_allclose(ev1, np.linalg.eigvalsh(M), rtol=1e-13, atol=1e-13)


def test_uncertified_search_covers_the_root_box():
    # An unstable network whose dominant pair (Re ~ 1.0, Im ~ 1.7) lies outside the first
    # Arnoldi disc (radius ~1): the search alone reported a stable real root near -0.11.  Without
    # the certificate the search checks its roots against the rightmost collocation eigenvalues
    # (it added discs over the root box before); the count is the reference.
    G = nx.gnp_random_graph(30, 0.06774641934529468, seed=469473)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 8, 11, 12, 27], c=6.737333655551278,
                                      tau_r=0.11240574149257898, tau_p=1.2075580506337307)
    assert ps.count_roots_right_of(net, 0.0) >= 2
    certified = ps.dominant_root(net, verify=True)
    searched = ps.dominant_root(net, verify=False)
    assert certified.value.real > 0.9
    assert abs(searched.value - certified.value) <= RTOL * abs(certified.value)
