"""Large sparse networks: the Krylov solves behind the search from ``ITERATIVE_MIN_N`` nodes on,
the refusal of the contour count there, and the node reordering of the integrator.

References are independent of the code under test: scipy's sparse LU for the solves, the
search with LU solves (certified by the root count) for the search with Krylov solves, the
Lambert W roots of a periodic grid's modes (:func:`tests.oracles.torus_all_pinned`), and the
integration in the caller's node order for the reordered one.
"""

import functools

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import pinsym as ps
import pinsym._delta as _delta
import pinsym._integrator as _integrator
import pinsym.spectrum.search as _search
from pinsym._delta import CharacteristicMatrix, Iterative
from pinsym.errors import ConvergenceError
from pinsym.spectrum import CertificateTooCostly, cache_clear

from .oracles import torus_all_pinned


def _er(n, degree, seed, directed=False):
    g = nx.gnp_random_graph(n, degree / n, seed=seed, directed=directed)
    if directed:
        g = g.subgraph(max(nx.strongly_connected_components(g), key=len)).copy()
    else:
        g = g.subgraph(max(nx.connected_components(g), key=len)).copy()
    g = nx.convert_node_labels_to_integers(g)
    L = nx.laplacian_matrix(g).astype(float) if not directed else \
        sp.csr_matrix(nx.laplacian_matrix(g.reverse(copy=True)).astype(float))
    return sp.csr_matrix(L)


def _kit(L, pins, c=2.0, tau_r=0.1, tau_p=0.1):
    k = L.diagonal()
    A = sp.diags(k) - L
    d = np.zeros(L.shape[0])
    d[pins] = 1.0
    return CharacteristicMatrix.from_arrays(k, A, d, c, tau_r, tau_p)


@pytest.mark.parametrize("directed", [False, True])
@pytest.mark.parametrize("lam", [0.02, -0.05 + 0.3j, 0.1 + 2.0j, -0.4])
def test_iterative_solves_agree_with_sparse_lu(directed, lam):
    # CG (real shift, undirected), COCG (complex symmetric), BiCGSTAB (directed; and the
    # fallback): each column to a relative residual 1e-12; Delta's condition number here is
    # below 1e3, so the forward error is below 1e-9 relative (observed: 1e-12)
    L = _er(600, 3.4, seed=3, directed=directed)
    n = L.shape[0]
    kit = _kit(L, np.arange(0, n, 3))
    M = kit.matrix(lam)
    it = Iterative(M)
    assert it.symmetric == (not directed)
    assert it.spd == (not directed and lam == 0.02)
    rng = np.random.default_rng(0)
    B = rng.standard_normal((n, 3)) + 1j * rng.standard_normal((n, 3))
    lu = spla.splu(sp.csc_matrix(M))
    for X, ref in ((it.solve(B), lu.solve(B)), (it.solve_H(B[:, 0]), lu.solve(B[:, 0], trans="H"))):
        assert X.shape == ref.shape
        assert np.abs(X - ref).max() <= 1e-9 * np.abs(ref).max()


def test_iterative_reports_nonconvergence():
    L = _er(400, 3.4, seed=1)
    kit = _kit(L, [0])
    it = Iterative(kit.matrix(-0.3 + 0.5j), maxiter=3)
    with pytest.raises(ConvergenceError, match="relative residual"):
        it.solve(np.ones(L.shape[0]))
    with pytest.raises(NotImplementedError):
        it.phase_logabs()


def test_residual_inverse_iteration_with_loose_solves(monkeypatch):
    # The polish of a large network's root solves with Delta(sigma) to a relative residual of
    # RII_SOLVE_RTOL (1e-4) instead of 1e-12, and goes on with the exact solves when that does
    # not converge: the root is the one Newton's method with sparse LU finds (polished to
    # rounding: 1e-12 of the scale), and both kinds of solve are seen when the loose ones
    # are made too loose to converge (1e-1).  (Undirected: on the directed draw the iteration
    # stalls at a backward error of 4.5e-12 with exact solves too, the root right to 2e-16.)
    import pinsym.spectrum.polish as _polish_module

    L = _er(600, 3.4, seed=3)
    n = L.shape[0]
    kit = _kit(L, np.arange(0, n, 3), tau_p=1.2)
    ref = _polish_module._polish(kit, ps.dominant_root(kit, verify=False).value, None)
    assert ref.converged
    lam0 = ref.value + 1e-3 * (1 + 1j)
    F = Iterative(kit.matrix(lam0 + 1e-3 * kit.scale()))
    loose = F.loose(1e-4)
    assert loose.rtol == 1e-4 and F.rtol == 1e-12 and loose.M is F.M
    rtols = []
    real = Iterative._solve

    def spy(self, M, dinv, b):
        rtols.append(self.rtol)
        return real(self, M, dinv, b)

    monkeypatch.setattr(Iterative, "_solve", spy)
    v0 = np.random.default_rng(1).standard_normal(n) + 0j
    v0 = F.solve(F.solve(v0))
    rtols.clear()
    got = _polish_module._polish_rii(kit, lam0, v0, F)
    assert got.converged and abs(got.value - ref.value) <= 1e-12 * kit.scale()
    assert set(rtols) == {_polish_module.RII_SOLVE_RTOL}
    monkeypatch.setattr(_polish_module, "RII_SOLVE_RTOL", 1e-1)
    rtols.clear()
    got = _polish_module._polish_rii(kit, lam0, v0, F, maxit=8)
    assert abs(got.value - ref.value) <= 1e-9 * kit.scale()
    assert 1e-1 in rtols and (got.converged <= (1e-12 in rtols))


@functools.lru_cache(maxsize=None)
def _certified_reference(directed):
    """A 700-node E-R network (directed: its largest strong component) and its four rightmost
    roots, certified (computed once: the directed count takes most of this module's time)."""
    L = _er(700, 3.4, seed=5, directed=directed)
    n = L.shape[0]
    net = ps.PinnedNetwork(L, pinned=list(range(0, n, 4)), c=2.0, tau_r=0.1, tau_p=0.2)
    cache_clear()
    ref = ps.rightmost_roots(net, 4, verify=True)
    cache_clear()
    return L, net, tuple(ref)


@pytest.mark.parametrize("krylov", [False, True])
@pytest.mark.parametrize("directed", [False, True])
def test_search_with_krylov_solves_matches_the_certified_search(monkeypatch, directed, krylov):
    # the same network searched with LU solves and Newton's polish (and certified by the root
    # count), and as a large network is: the RII polish with the shift's factorisation, with
    # LU (krylov=False) or Krylov solves: the same roots, to the polish's rounding level (1e-12
    # relative to the root scale).  Directed, the RII polish from the shift drifted from the
    # third root pair (-0.7291 +- 0.2552j) to the fourth (-0.7304 +- 0.0931j), which was then
    # returned as the third: the estimate is polished again with a factorisation next to it.
    L, net, ref = _certified_reference(directed)
    assert all(r.certified for r in ref)
    monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 100 if krylov else 10 ** 9)
    monkeypatch.setattr(_search, "_RII_MIN_N", 100)
    monkeypatch.setattr(_search, "EXTRA_DISCS_MAX_N", 100)  # as at that size: no extra discs
    calls = []
    real_init = Iterative.__init__

    def spy(self, *a, **kw):
        calls.append(1)
        real_init(self, *a, **kw)

    monkeypatch.setattr(Iterative, "__init__", spy)
    got = ps.rightmost_roots(net, 4, verify=False)
    cache_clear()
    assert bool(calls) == krylov, "the search did not use the Krylov solves"
    assert not any(r.certified for r in got)
    scale = 1.0 + L.diagonal().max() + 2.0
    assert len(got) == len(ref)
    for a, b in zip(got, ref):
        assert a.multiplicity == b.multiplicity
        assert abs(a.value - b.value) <= 1e-12 * scale


@pytest.mark.parametrize("directed", [False, True])
def test_krylov_search_leaves_the_roots_below_the_kth_unpolished(monkeypatch, directed):
    # No count can run with Krylov solves, so the estimates left of the k-th root (which only
    # place a counting line) are kept as estimates: at 5000 nodes and mean degree 30 seven of
    # them, in a crowd of the spectrum's bulk, took 73 of the search's 77 s to fail to polish.
    L, net, ref = _certified_reference(directed)
    monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 100)
    monkeypatch.setattr(_search, "_RII_MIN_N", 100)
    monkeypatch.setattr(_search, "EXTRA_DISCS_MAX_N", 100)
    polished = []
    for name in ("_polish_rii", "_polish_near"):
        real = getattr(_search, name)

        def spy(prob, est, *a, _real=real, **kw):
            polished.append(complex(est))
            return _real(prob, est, *a, **kw)

        monkeypatch.setattr(_search, name, spy)
    kit = CharacteristicMatrix.from_network(net)
    assert kit.iterative and not _search._Search(kit).polish_below
    got = ps.dominant_root(kit, verify=False)
    cache_clear()
    scale = kit.scale()
    assert abs(got.value - ref[0].value) <= 1e-12 * scale  # the certified dominant root
    # (the rightward check polishes estimates right of the root found, none left of it)
    assert polished and all(e.real >= got.value.real - 1e-5 * scale for e in polished)


def test_dominant_root_of_a_large_torus_matches_lambert_w():
    # 128 x 128 periodic grid (16 384 nodes, above ITERATIVE_MIN_N: the default path), every
    # node pinned, tau_r = tau_p: the rightmost root over the modes in closed form.  The polish
    # ends at a backward error of rounding level and the root is well conditioned, so 1e-10
    # relative to the root scale (1 + 4 + c) is a wide margin.
    m, c, tau = 128, 1.5, 0.3
    assert m * m >= _delta.ITERATIVE_MIN_N
    g = nx.grid_2d_graph(m, m, periodic=True)
    g = nx.convert_node_labels_to_integers(g, ordering="sorted")
    net = ps.PinnedNetwork(nx.laplacian_matrix(g).astype(float), pinned=list(range(m * m)), c=c,
                           tau_r=tau, tau_p=tau)
    cache_clear()
    r = ps.dominant_root(net)
    cache_clear()
    oracle = torus_all_pinned(m, c, tau)
    assert not r.certified
    assert abs(r.value - oracle[0]) <= 1e-10 * (5.0 + c)


def test_count_is_refused_at_once_for_a_large_network(monkeypatch):
    L = _er(300, 3.4, seed=2)
    net = ps.PinnedNetwork(L, pinned=[0, 1, 2], c=2.0, tau_r=0.1, tau_p=0.1)
    monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 100)
    cache_clear()
    with pytest.raises(CertificateTooCostly, match=r"n = \d+ nodes.*ITERATIVE_MIN_N = 100"):
        ps.count_roots_right_of(net, 0.0)
    with pytest.raises(CertificateTooCostly):
        ps.is_stable(net)

    def no_search(*a, **kw):
        raise AssertionError("the search ran before the refusal")

    monkeypatch.setattr(_search._Search, "_converge", no_search)
    with pytest.raises(CertificateTooCostly):
        ps.rightmost_roots(net, 3, verify=True)
    cache_clear()


@pytest.mark.parametrize("taus", [(0.1, 0.1), (0.1, 0.25), (0.0, 0.2), (0.3, 0.0)])
@pytest.mark.parametrize("directed", [False, True])
def test_reordered_integration_matches_the_callers_order(monkeypatch, taus, directed):
    # the stepper's reverse Cuthill-McKee order changes only the order of the sums in the
    # delayed products: the trajectories agree to rounding (1e-13 of their size)
    L = _er(500, 3.4, seed=7, directed=directed)
    n = L.shape[0]
    net = ps.PinnedNetwork(L, pinned=list(range(0, n, 3)), c=2.0, tau_r=taus[0], tau_p=taus[1])
    v = np.random.default_rng(0).standard_normal(n)

    def hist(t):
        return v * (1.0 + t)

    monkeypatch.setattr(_integrator, "REORDER_MIN_N", 10 ** 9)
    a = ps.simulate(net, t_end=4.0, history=hist, store_every=40)
    la = ps.lyapunov_exponent(net, t_end=20.0, strict=False).value
    monkeypatch.setattr(_integrator, "REORDER_MIN_N", 50)
    b = ps.simulate(net, t_end=4.0, history=hist, store_every=40)
    lb = ps.lyapunov_exponent(net, t_end=20.0, strict=False).value
    assert not np.array_equal(_integrator.Stepper(net, a.dt, _integrator.History(hist, n, 0.0, 1.0)).perm,
                              np.arange(n))
    assert np.abs(a.x - b.x).max() <= 1e-13 * np.abs(a.x).max()
    assert np.array_equal(a.t, b.t)
    assert abs(la - lb) <= 1e-12 * max(1.0, abs(la))



@pytest.mark.filterwarnings("ignore::pinsym.spectrum.CertificateWarning")
def test_delay_margin_of_a_network_too_large_to_count_says_so_at_once(monkeypatch):
    # the march rests on certified root counts: beyond them it stops with the count's
    # CertificateTooCostly before any search, not after hours of LUs
    L = _er(300, 3.4, seed=2)
    net = ps.PinnedNetwork(L, pinned=[0, 1, 2], c=2.0, tau_r=0.1, tau_p=0.1)
    monkeypatch.setattr(_delta, "ITERATIVE_MIN_N", 100)
    cache_clear()
    with pytest.raises(CertificateTooCostly, match="ITERATIVE_MIN_N"):
        ps.delay_margin(net)
    cache_clear()


def test_dense_fill_networks_solve_by_krylov_iterations(monkeypatch):
    # Above SPARSE_FILL_MAX_N nodes a network with ITERATIVE_MIN_DEGREE links per node or more
    # solves by Krylov iterations (its LU fills like a dense block: at 5000 nodes and mean
    # degree 30 SuperLU gave no answer in 10 min).  Made small by lowering SPARSE_FILL_MAX_N:
    # an E-R network of 400 nodes and mean degree 12 is searched by Krylov solves, and its
    # dominant root is the certified one of the default (dense LU) path to 1e-12 of the scale;
    # the count is refused at once, naming the degree.
    L = _er(400, 12.0, seed=2)
    n = L.shape[0]
    net = ps.PinnedNetwork(L, pinned=list(range(0, n, 3)), c=2.0, tau_r=0.1, tau_p=1.5)
    cache_clear()
    ref = ps.dominant_root(net, verify=True)
    cache_clear()
    assert ref.certified
    assert not _delta.CharacteristicMatrix.from_network(net).iterative
    monkeypatch.setattr(_delta, "SPARSE_FILL_MAX_N", 200)
    kit = _delta.CharacteristicMatrix.from_network(net)
    assert kit.sparse and kit.iterative and kit.degree >= _delta.ITERATIVE_MIN_DEGREE
    assert isinstance(kit.solver(0.1), Iterative)
    got = ps.dominant_root(kit, verify=False)
    cache_clear()
    assert abs(got.value - ref.value) <= 1e-12 * kit.scale()
    with pytest.raises(CertificateTooCostly, match="ITERATIVE_MIN_DEGREE = 8 links per node or more; this network: 1"):
        ps.count_roots_right_of(kit, 0.0)
