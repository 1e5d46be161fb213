"""The search's check against the rightmost collocation eigenvalues
(:meth:`pinsym.spectrum.collocation.Collocation.rightward`, :meth:`_Search._rightward`).

References are independent of the code under test: the dense eigenvalues of the collocation
matrix (LAPACK), the Lambert W roots of a periodic grid's modes
(:func:`tests.oracles.torus_all_pinned`), and the certified search (argument-principle count).
"""

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from threadpoolctl import threadpool_info

import pinsym as ps
import pinsym.spectrum.search as _search
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum import cache_clear
from pinsym.spectrum.collocation import Collocation

from .oracles import torus_all_pinned


def _er_kit(n, degree, seed, directed, pins_every, c, tau_r, tau_p):
    g = nx.gnp_random_graph(n, degree / n, seed=seed, directed=directed)
    L = nx.laplacian_matrix(g.reverse(copy=True) if directed else g).astype(float)
    k = L.diagonal()
    d = np.zeros(n)
    d[::pins_every] = 1.0
    return CharacteristicMatrix.from_arrays(k, sp.diags(k) - L, d, c, tau_r, tau_p)


def _dense_rightmost(coll, m):
    ev = np.linalg.eigvals(coll.dense_matrix())
    return ev[np.argsort(-ev.real, kind="stable")][:m]


@pytest.mark.parametrize("directed", [False, True])
def test_rightward_matches_the_dense_collocation_eigenvalues(directed):
    # 60 nodes, N = 8: a matrix of order 540 whose eigenvalues LAPACK computes to ~1e-13 of
    # its norm.  With ARPACK's tolerance 1e-10 the Rayleigh quotients agree to 1e-8 of the root
    # scale (they are first-order accurate in a non-normal matrix: the residual 1e-10 times a
    # condition number below 1e2); with the search's 1e-3, each estimate lies within its
    # residual of an eigenvalue (observed: 10x inside).
    kit = _er_kit(60, 4.0, seed=11, directed=directed, pins_every=3, c=3.0, tau_r=0.3, tau_p=1.5)
    coll = Collocation(kit, 8)
    ref = _dense_rightmost(coll, 12)
    lam, V, res = coll.rightward(4, tol=1e-10)
    assert lam.size == 4 and V.shape == (kit.n, 4)
    assert np.all(np.diff(lam.real) <= 1e-12)
    scale = kit.scale()
    for e in lam:
        assert np.min(np.abs(ref - e)) <= 1e-8 * scale
    assert abs(lam[0].real - ref[0].real) <= 1e-8 * scale
    lam, _V, res = coll.rightward(4, tol=_search.RIGHTWARD_TOL)
    for e, r in zip(lam, res):
        assert np.min(np.abs(ref - e)) <= r


def test_rightward_halves_a_step_outside_the_stability_region(monkeypatch):
    # a step bound 20 times too small puts the spurious eigenvalues outside the Runge-Kutta
    # stability region, where they grow fastest: the Ritz values are then not the images of
    # their estimates, and the step is halved until they are
    kit = _er_kit(60, 4.0, seed=11, directed=False, pins_every=3, c=3.0, tau_r=0.3, tau_p=1.5)
    coll = Collocation(kit, 8)
    ref = _dense_rightmost(coll, 4)
    true_bound = coll.step_bound()
    monkeypatch.setattr(Collocation, "step_bound", lambda self: true_bound / 6.0)
    lam, _V, _res = coll.rightward(4, tol=1e-10)
    assert np.abs(lam - ref).max() <= 1e-8 * kit.scale()


def test_rightward_restores_the_callers_blas_threads():
    before = [(i["filepath"], i["num_threads"]) for i in threadpool_info()]
    kit = _er_kit(40, 4.0, seed=2, directed=False, pins_every=2, c=1.0, tau_r=0.1, tau_p=0.5)
    Collocation(kit, 8).rightward(3)
    assert [(i["filepath"], i["num_threads"]) for i in threadpool_info()] == before


def _torus(m, c, tau):
    g = nx.convert_node_labels_to_integers(nx.grid_2d_graph(m, m, periodic=True), ordering="sorted")
    return ps.PinnedNetwork(nx.laplacian_matrix(g).astype(float), pinned=list(range(m * m)), c=c,
                            tau_r=tau, tau_p=tau)


def test_uncertified_search_finds_a_torus_dominant_pair_far_up(monkeypatch):
    # 24 x 24 periodic grid, every node pinned, c = 10, tau = 0.5: every mode is oscillatory and
    # the dominant pair 1.33397 + 4.81465j (a simple root, 1.1e-3 right of a fourfold one and
    # of more such groups) lies far from the shift at the origin, whose disc held a pair near
    # Re = 0.015 that the search alone returned.  The Lambert W roots are the reference; the
    # polish ends at rounding level on a well-conditioned root: 1e-10 of the scale (1 + 4 + c).
    net = _torus(24, 10.0, 0.5)
    oracle = torus_all_pinned(24, 10.0, 0.5)[0]
    scale = 1.0 + 4.0 + 10.0
    monkeypatch.setattr(_search, "RIGHTWARD_CHECK", False)
    cache_clear()
    missed = ps.dominant_root(net, verify=False)
    assert abs(missed.value - oracle) > 1.0  # without the check: the wrong pair
    monkeypatch.setattr(_search, "RIGHTWARD_CHECK", True)
    cache_clear()
    got = ps.dominant_root(net, verify=False)
    cache_clear()
    assert not got.certified
    assert got.multiplicity == 1
    assert abs(got.value - oracle) <= 1e-10 * scale


def test_large_network_search_finds_the_oscillatory_dominant_root(monkeypatch):
    # a 211-node E-R network, every 4th node pinned, tau_p = 2: the dominant root is the pair
    # 0.15698 + 1.08888j (unstable) behind many real roots near -0.2.  The search as a large
    # network runs it (RII polish from the shift, no extra discs) returned -0.2025 before the
    # check; the certified search with the default settings is the reference (1e-12 of the
    # scale: both polish the same root to rounding level).
    g = nx.gnp_random_graph(220, 3.4 / 220, seed=5)
    g = nx.convert_node_labels_to_integers(g.subgraph(max(nx.connected_components(g), key=len)).copy())
    L = sp.csr_matrix(nx.laplacian_matrix(g).astype(float))
    n = L.shape[0]
    net = ps.PinnedNetwork(L, pinned=list(range(0, n, 4)), c=2.0, tau_r=0.1, tau_p=2.0)
    cache_clear()
    ref = ps.dominant_root(net, verify=True)
    cache_clear()
    assert ref.certified and ref.value.real > 0.1 and ref.value.imag > 1.0
    monkeypatch.setattr(_search, "_RII_MIN_N", 100)
    got = ps.dominant_root(net, verify=False)
    cache_clear()
    scale = 1.0 + L.diagonal().max() + 2.0
    assert abs(got.value - ref.value) <= 1e-12 * scale


def test_ritz_fallback_is_exact_on_the_whole_space():
    # m = size - 1 steps of Arnoldi on a 40 x 40 matrix span all but one direction; on a
    # normal matrix with well separated extreme eigenvalues the largest Ritz values agree with
    # LAPACK's eigenvalues to rounding (1e-10 of the norm is a wide margin)
    from pinsym.spectrum.collocation import _ritz

    rng = np.random.default_rng(4)
    Q, _ = np.linalg.qr(rng.standard_normal((40, 40)))
    d = np.concatenate([[5.0, -4.0, 3.5], rng.uniform(-1, 1, 37)])
    M = Q @ np.diag(d) @ Q.T
    theta, V = _ritz(lambda x: M @ x, rng.standard_normal(40), 39, 3)
    assert np.allclose(np.sort(np.abs(theta))[::-1], [5.0, 4.0, 3.5], atol=1e-10 * 5.0)
    for t, v in zip(theta, V.T):
        assert np.linalg.norm(M @ v - t * v) <= 1e-8 * np.linalg.norm(v)


def _directed_ring(n, c, tau, every):
    from .oracles import regular_equal_delays

    G = nx.cycle_graph(n, create_using=nx.DiGraph)
    mask = np.zeros(n)
    mask[::every] = 1.0
    net = ps.PinnedNetwork.from_graph(G, pinned=list(np.flatnonzero(mask)), c=c, tau_r=tau, tau_p=tau)
    A = np.roll(np.eye(n), -1, axis=1)  # A_ij = 1 for the link j -> i of the ring
    L = np.asarray(net.L.toarray() if sp.issparse(net.L) else net.L)
    assert np.allclose(np.diag(np.diag(L)) - L, A) or np.allclose(np.diag(np.diag(L)) - L, A.T)
    A = np.diag(np.diag(L)) - L
    return net, regular_equal_delays(A, 1.0, mask, c, tau, branches=range(-2, 3))


@pytest.mark.parametrize("n", [200, 600])
def test_directed_ring_whose_roots_crowd_on_a_curve(n):
    # every node of a directed ring pinned, c = 10, tau = 0.5: the roots near the origin lie at
    # distances equal to 1e-4 relative, so no Arnoldi run at the origin converged (a
    # ConvergenceError after 3-5 s at 200 nodes, after 317 s at 600).  The disc is placed at
    # the rightmost collocation eigenvalues' estimate instead, and more discs right of the
    # rightmost root found while it moves right (at 600 nodes the first disc held a root 0.0103
    # left of the dominant one).  Reference: the Lambert W roots of the ring's modes (L_ii = 1,
    # tau_r = tau_p); 1e-10 of the scale, as for the torus.
    net, oracle = _directed_ring(n, 10.0, 0.5, 1)
    cache_clear()
    got = ps.dominant_root(net, verify=False)
    cache_clear()
    assert abs(got.value - oracle[0]) <= 1e-10 * (1.0 + 1.0 + 10.0)


def test_undirected_ring_whose_fallback_disc_took_the_lower_half_plane():
    # every node of an undirected ring of 400 pinned, c = 10, tau = 0.5: no disc at the origin
    # converged, and the disc placed at the rightmost estimate took its sign of Im, which was
    # the lower one of the pair: every eigenvalue it found was a conjugate, dropped, and the
    # search ended with "found 0 of the k = 2 roots" after 72 s.  Reference: the Lambert W
    # roots of the modes lam + 2 + (10 - a) e^{-lam / 2} = 0, a = 2 cos(2 pi j / n): the
    # alternating mode (simple) first, then j = n/2 -+ 1 (a double root).  1e-10 of the scale,
    # as for the directed ring.
    from scipy.special import lambertw

    n = 400
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(n), pinned=list(range(n)), c=10.0,
                                      tau_r=0.5, tau_p=0.5)
    exact = [2 * lambertw(-(10 - 2 * np.cos(2 * np.pi * j / n)) * np.e / 2) - 2 for j in (n // 2, n // 2 - 1)]
    cache_clear()
    got = ps.rightmost_roots(net, 4, verify=False)
    cache_clear()
    assert [r.multiplicity for r in got[::2]] == [1, 2]
    for r, z in zip(got[::2], exact):
        assert abs(r.value - z) <= 1e-10 * 12.0
    dom = ps.dominant_root(net)      # certified (400 nodes)
    cache_clear()
    assert dom.certified and abs(dom.value - exact[0]) <= 1e-10 * 12.0
