"""Networks of several strongly connected components (pinsym.spectrum.blocks).

``det Delta`` is the product of the blocks' determinants, so the roots of the network are the
roots of its blocks.  Each case is checked against a reference the block path does not use:
the argument-principle count and the search on the *whole* characteristic matrix (the generic
engine, which never splits), Lambert W closed forms evaluated by mpmath, or eigenvalues."""

import mpmath as mp
import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

import pinsym as ps
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum import blocks
from pinsym.spectrum.certificate import Certificate
from pinsym.spectrum.search import _Search


def _directed(n=40, seed=3):
    G = nx.DiGraph(nx.scale_free_graph(n, seed=seed))
    G.remove_edges_from(list(nx.selfloop_edges(G)))
    probe = ps.PinnedNetwork.from_graph(G)
    pinned = sorted({comp[0] for comp in probe.source_components()} | set(range(0, n, 9)))
    return ps.PinnedNetwork.from_graph(G, pinned=pinned, c=1.0, tau_r=0.2, tau_p=0.5)


def test_directed_network_counts_equal_the_whole_matrix_count():
    net = _directed()
    kit = ps.spectrum._kit(net)
    comps = blocks._components(kit)
    assert comps is not None and len(comps) > 5 and max(b.size for b in comps) >= 2
    roots = ps.rightmost_roots(net, 6, verify=True)
    assert all(r.certified for r in roots)
    # lines between the roots found, and left of the bulk: the block sums against one contour
    # around the whole determinant (integers: exact agreement)
    reals = sorted({round(r.value.real, 9) for r in roots}, reverse=True)
    lines = [0.0] + [0.5 * (a + b) for a, b in zip(reals, reals[1:])] + [reals[-1] - 0.05]
    for alpha in lines:
        whole = Certificate(kit).count(alpha).count
        ps.spectrum.cache_clear()
        assert ps.count_roots_right_of(net, alpha) == whole, alpha


def test_directed_network_roots_equal_the_whole_matrix_search():
    net = _directed()
    kit = ps.spectrum._kit(net)
    split = ps.rightmost_roots(net, 5, verify=True)
    whole = _Search(kit).rightmost(5, verify="strict")
    # the same roots with the same multiplicities; 1e-10 relative (each polished to a backward
    # error near machine precision; the roots are simple or exactly repeated closed forms)
    a = sorted(((r.value, r.multiplicity) for r in split), key=lambda t: (-t[0].real, -t[0].imag))
    b = sorted(((r.value, r.multiplicity) for r in whole), key=lambda t: (-t[0].real, -t[0].imag))
    assert [m for _, m in a] == [m for _, m in b]
    for (x, _), (y, _) in zip(a, b):
        assert abs(x - y) <= 1e-10 * max(1.0, abs(y))


def test_singleton_roots_are_the_lambert_branches():
    # a pinned node with in-degree 2 alone in its block: lam = -2 + W_j(-c tp e^{2 tp}) / tp
    A = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    kit = ps.spectrum._kit(ps.PinnedNetwork(np.diag(A.sum(1)) - A, pinned=[0, 2], c=3.0, tau_r=0.1, tau_p=0.7))
    got = blocks._scalar_roots(blocks._node_factor(kit, 2), 6)
    with mp.workdps(30):
        x = -3.0 * 0.7 * mp.e ** (1.0 * 0.7)
        ref = sorted((complex(-1 + mp.lambertw(x, j) / 0.7) for j in range(-5, 5)),
                     key=lambda z: (-z.real, -z.imag))
    for r, z in zip(got, ref):
        assert abs(r.value - z) <= 1e-13 * max(1.0, abs(z))
        assert r.certified and r.residual < 1e-14


def test_roots_at_the_branch_point():
    # c tp e^{k tp} = 1/e: W_0 and W_{-1} meet at -1, a double root lam = -k - 1/tp for the exact
    # parameters; the rounded c puts the argument within rounding of -1/e, where scipy's lambertw
    # returns NaN (once dropped silently from the normaliser's zero count).  The two roots are a
    # conjugate pair within sqrt(eps) of -1/tp (mpmath, 30 digits, of the same rounded c).
    tp = 0.5
    c = np.exp(-1.0) / tp
    kit = ps.spectrum._kit(ps.PinnedNetwork([[0.0]], pinned=[0], c=c, tau_p=tp))
    got = blocks._scalar_roots(blocks._node_factor(kit, 0), 2)
    assert sum(r.multiplicity for r in got[:2]) == 2
    with mp.workdps(30):
        ref = [complex(mp.lambertw(-mp.mpf(c) * tp, j) / tp) for j in (0, -1)]
    for r in got[:2]:
        assert min(abs(r.value - z) for z in ref) <= 1e-7  # sqrt(eps): the roots' conditioning
    assert blocks._scalar_count(blocks._node_factor(kit, 0), -2.1) == 2
    from pinsym.spectrum.lambert import _scalar_zeros
    assert _scalar_zeros(0.0, c, tp, -2.1).size == 2


def test_two_equal_components_double_every_root():
    # two disjoint 6-rings, one pinned node each: the roots of one ring, each twice
    ring = nx.cycle_graph(6)
    G = nx.disjoint_union(ring, ring)
    two = ps.PinnedNetwork.from_graph(G, pinned=[0, 6], c=1.0, tau_r=0.3, tau_p=1.0)
    one = ps.PinnedNetwork.from_graph(ring, pinned=[0], c=1.0, tau_r=0.3, tau_p=1.0)
    r1 = ps.rightmost_roots(one, 4, verify=True)
    r2 = ps.rightmost_roots(two, 8, verify=True)
    assert len(r2) == len(r1)
    for a, b in zip(r1, r2):
        assert abs(a.value - b.value) <= 1e-12 * max(1.0, abs(a.value))
        assert b.multiplicity == 2 * a.multiplicity and b.certified
    assert ps.count_roots_right_of(two, r1[-1].value.real - 1e-3) == 2 * ps.count_roots_right_of(
        one, r1[-1].value.real - 1e-3)


def test_block_without_delay_terms_has_its_eigenvalues():
    # 0 <-> 1 unpinned with tau_r = 0 (no delay term in its block), fed by a pinned source 2:
    # the block's roots are the eigenvalues of -(K_B - A_BB), here k = (2, 1): -(3 -+ sqrt 5)/2
    G = nx.DiGraph([(0, 1), (1, 0), (2, 0)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[2], c=1.0, tau_r=0.0, tau_p=1.0)
    roots = ps.rightmost_roots(net, 6, verify=True)  # the W_0 pair, -0.38, the W_1 pair, -2.62
    vals = [r.value for r in roots]
    for z in [(-3 + np.sqrt(5)) / 2, (-3 - np.sqrt(5)) / 2]:
        assert min(abs(v - z) for v in vals) <= 1e-12
    w = complex(mp.lambertw(-1.0))  # node 2: lam + e^{-lam} = 0
    assert min(abs(v - w) for v in vals) <= 1e-13
    assert all(r.certified for r in roots)


def test_unstable_block_makes_the_network_unstable():
    # a pinned source with c tp > pi/2 alone is unstable; the rest of the network is stable
    G = nx.DiGraph([(0, 1), (1, 2), (2, 1)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=2.0, tau_r=0.2, tau_p=1.0)
    assert ps.is_stable(net) is False
    assert ps.count_roots_right_of(net, 0.0) == 2  # W_0(-2), W_{-1}(-2): one pair right of 0
    assert Certificate(ps.spectrum._kit(net)).count(0.0).count == 2


# ------------------------------------------------------------------------------ twins
def _det_ratio_check(kit, lams):
    """det Delta = det Delta_quotient * prod (scalar factor)^mult at the points ``lams``
    (numpy slogdet of the dense matrices: independent of the factor code's own evaluations)."""
    factors = blocks._factors(kit)
    for lam in lams:
        s0, l0 = np.linalg.slogdet(np.asarray(kit.matrix(lam).todense() if kit.sparse else kit.matrix(lam)))
        s1, l1 = 1.0 + 0j, 0.0 + 0j
        for f in factors:
            if isinstance(f, blocks._Scalar):
                v = lam + f.kk + f.cd * np.exp(-lam * f.tp)
                s1 *= (v / abs(v)) ** f.mult
                l1 += f.mult * np.log(abs(v))
            elif isinstance(f, blocks._Repeated):  # a one-node kit: its factor written out
                i = f.node
                v = lam + kit.k[i] + kit.c * kit.d[i] * np.exp(-lam * kit.tau_p) - f.kit.A[0, 0] * np.exp(-lam * kit.tau_r)
                s1 *= (v / abs(v)) ** f.mult
                l1 += f.mult * np.log(abs(v))
            else:
                M = f.matrix(lam)
                s, l = np.linalg.slogdet(np.asarray(M.todense() if f.sparse else M))
                s1 *= s
                l1 += l
        assert abs(l0 - l1.real) <= 1e-10 * max(1.0, abs(l0))
        assert abs(s0 - s1) <= 1e-9


def test_star_leaves_are_twins_with_the_lambert_roots():
    # 8 pinned leaves on a hub: the leaf factor lam + 1 + e^{-lam} seven times (mpmath's W_j(-1)),
    # the 2-node quotient; checked against the whole 9x9 matrix's search and contour count
    G = nx.star_graph(8)
    net = ps.PinnedNetwork.from_graph(G, pinned=list(range(1, 9)), c=1.0, tau_r=0.2, tau_p=1.0)
    kit = ps.spectrum._kit(net)
    assert [t.tolist() for t in blocks._twins(kit)] == [list(range(1, 9))]
    _det_ratio_check(kit, [0.3 + 0.7j, -1.2 + 4.0j, 2.0 - 0.5j])
    roots = ps.rightmost_roots(net, 20, verify=True)
    with mp.workdps(30):  # lam + 1 + e^{-lam} = 0: lam = -1 + W_j(-e)
        w = [complex(-1 + mp.lambertw(-mp.e, j)) for j in range(-3, 3)]
    for r in roots:
        if r.multiplicity == 7:
            assert min(abs(r.value - z) for z in w) <= 1e-13 * max(1.0, abs(r.value))
    assert sum(r.multiplicity for r in roots if r.multiplicity == 7) >= 14
    whole = _Search(kit).rightmost(20, verify="strict")
    a = sorted(((r.value, r.multiplicity) for r in roots), key=lambda t: (-t[0].real, -t[0].imag))
    b = sorted(((r.value, r.multiplicity) for r in whole), key=lambda t: (-t[0].real, -t[0].imag))
    assert [m for _, m in a] == [m for _, m in b]
    for (x, _), (y, _) in zip(a, b):
        assert abs(x - y) <= 1e-9 * max(1.0, abs(y))  # (the whole-matrix search polishes a 7-fold root)
    for alpha in (0.0, -0.5, -1.0, roots[-1].value.real - 0.01):
        ps.spectrum.cache_clear()
        assert ps.count_roots_right_of(net, alpha) == Certificate(kit).count(alpha).count, alpha


def test_twins_need_equal_weights_pins_and_both_directions():
    G = nx.star_graph(4)
    G[0][2]["weight"] = 2.0  # leaf 2 differs: twins {1, 3, 4}
    net = ps.PinnedNetwork.from_graph(G, pinned=[1, 2, 3], c=1.0, tau_r=0.2, tau_p=1.0)
    assert [t.tolist() for t in blocks._twins(ps.spectrum._kit(net))] == [[1, 3]]  # 4 unpinned
    # directed: 1 and 2 both fed by 0 and both feeding 3, a cycle through 3 -> 0: twins; 4 is fed
    # by 0 but feeds 0 (other out-neighbour): not a twin of them
    D = nx.DiGraph([(0, 1), (0, 2), (1, 3), (2, 3), (3, 0), (0, 4), (4, 0)])
    dnet = ps.PinnedNetwork.from_graph(D, pinned=[0], c=2.0, tau_r=0.3, tau_p=0.4)
    dkit = ps.spectrum._kit(dnet)
    assert [t.tolist() for t in blocks._twins(dkit)] == [[1, 2]]
    _det_ratio_check(dkit, [0.1 + 0.2j, -2.0 + 3.0j])
    ps.spectrum.cache_clear()
    roots = ps.rightmost_roots(dnet, 6, verify=True)
    whole = _Search(dkit).rightmost(6, verify="strict")
    assert len(roots) == len(whole)
    for x, y in zip(roots, whole):
        assert abs(x.value - y.value) <= 1e-10 * max(1.0, abs(y.value)) and x.multiplicity == y.multiplicity


def test_complete_bipartite_twins_and_the_verdict():
    # K_{3,5}, two nodes of the 5-side pinned: classes {0,1,2}, {3,4}, {5,6,7}; quotient of 3 nodes
    G = nx.complete_bipartite_graph(3, 5)
    net = ps.PinnedNetwork.from_graph(G, pinned=[3, 4], c=1.5, tau_r=0.5, tau_p=2.0)
    kit = ps.spectrum._kit(net)
    assert [t.tolist() for t in blocks._twins(kit)] == [[0, 1, 2], [3, 4], [5, 6, 7]]
    q = blocks._factors(kit)[0]
    assert q.n == 3
    _det_ratio_check(kit, [0.05 + 0.3j, -0.7 + 2.5j])
    for alpha in (0.0, -0.2, -0.6):
        ps.spectrum.cache_clear()
        assert ps.count_roots_right_of(net, alpha) == Certificate(kit).count(alpha).count, alpha
    ps.spectrum.cache_clear()
    assert ps.is_stable(net) == (Certificate(kit).count(0.0).count == 0)


# ------------------------------------------------------------------------------ true twins
def test_kit_with_a_self_loop():
    # Delta(lam) = lam I + K - e^{-lam tau_r} A + c e^{-lam tau_p} D with A's diagonal kept
    # (the quotient by true twins has one), dense and sparse, against the formula written out
    A = np.array([[2.0, 1.0, 0.0], [1.0, 0.0, 3.0], [0.0, 3.0, -0.5]])
    k, d = np.array([3.0, 4.0, 2.5]), np.array([1.0, 0.0, 1.0])
    lam = 0.3 - 0.8j
    ref = lam * np.eye(3) + np.diag(k) - np.exp(-lam * 0.4) * A + 1.5 * np.exp(-lam * 1.1) * np.diag(d)
    for sparse in (False, True):
        kit = CharacteristicMatrix(k, sp.csr_matrix(A) if sparse else A, d, 1.5, 0.4, 1.1, sparse=sparse)
        assert kit.sparse == sparse
        M = kit.matrix(lam)
        assert np.abs((M.toarray() if sparse else M) - ref).max() <= 1e-15 * np.abs(ref).max()


@pytest.mark.parametrize("tau_r, tau_p", [(0.5, 3.0), (0.0, 1.0), (0.7, 0.7), (0.4, 0.0)])
def test_clique_members_are_true_twins(tau_r, tau_p):
    # K_12 with nodes 0 and 1 pinned, and a path 11 - 12 - 13 hanging off node 11: the pinned
    # pair {0, 1} and the unpinned {2, ..., 10} are true twins (linked, equal links outside);
    # 11 has the path.  det Delta factors into a 5-node quotient (with the classes' internal
    # links as self-loops) and one factor per class, each |C| - 1 times: checked on the whole
    # 14 x 14 determinant, and the roots against the search of the whole matrix (no factors)
    G = nx.complete_graph(12)
    G.add_edges_from([(11, 12), (12, 13)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 1], c=5.0, tau_r=tau_r, tau_p=tau_p)
    kit = ps.spectrum._kit(net)
    assert blocks._twins(kit) == []
    true = blocks._true_twins(kit, np.zeros(kit.n, dtype=bool))
    assert [(t.tolist(), a) for t, a in true] == [([0, 1], 1.0), (list(range(2, 11)), 1.0)]
    factors = blocks._factors(kit)
    assert factors[0].n == 5
    two_exponentials = tau_r > 0 and tau_p > 0 and tau_r != tau_p
    assert isinstance(factors[1], blocks._Repeated if two_exponentials else blocks._Scalar)
    _det_ratio_check(kit, [0.1 + 0.4j, -0.8 + 3.0j, 1.5 - 2.0j])
    ps.spectrum.cache_clear()
    roots = ps.rightmost_roots(net, 6, verify=True)
    whole = _Search(kit).rightmost(6, verify="strict")
    a = sorted(((r.value, r.multiplicity) for r in roots), key=lambda t: (-round(t[0].real, 9), -t[0].imag))
    b = sorted(((r.value, r.multiplicity) for r in whole), key=lambda t: (-round(t[0].real, 9), -t[0].imag))
    assert [m for _, m in a] == [m for _, m in b]
    for (x, _), (y, _) in zip(a, b):
        # the whole-matrix search polishes multiple roots (eight-fold) to ~1e-9 relative
        assert abs(x - y) <= 1e-9 * max(1.0, abs(y))
    for alpha in (0.0, -0.5, a[-1][0].real - 0.01):
        ps.spectrum.cache_clear()
        assert ps.count_roots_right_of(net, alpha) == Certificate(kit).count(alpha).count, alpha
