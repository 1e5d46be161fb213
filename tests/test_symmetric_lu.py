"""The symmetric factorisation of ``Delta`` for undirected networks (``pinsym._delta.LU`` with
``symmetric=True``: LAPACK's ``sytrf``, called without the GIL through scipy's cython_lapack
pointer).

References are independent of it: ``getrf`` through :class:`LU` without ``symmetric`` (solves,
adjoint solves, the phase and modulus of the determinant) and ``numpy.linalg.slogdet``.
Tolerances: both are backward stable, so their results differ by a few ``eps * cond``; the
matrices here have condition numbers up to about 1e3 at n = 300, hence ``1e-9`` relative.
"""

import threading

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym._delta import LU, CharacteristicMatrix, _zsytrf_nogil


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _matrices():
    rng = np.random.default_rng(1)
    out = []
    for n in (1, 2, 7, 64, 300):
        A = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
        out.append((f"random {n}", A + A.T + 0.5 * n * np.eye(n)))
        Z = A + A.T
        np.fill_diagonal(Z, 0.0)  # zero diagonal: Bunch-Kaufman takes 2 x 2 pivots
        out.append((f"zero diagonal {n}", Z + (1e-3 if n == 1 else 0.0)))
    return out


@pytest.mark.parametrize("name,M", _matrices(), ids=[m[0] for m in _matrices()])
def test_symmetric_factorisation_agrees_with_getrf(name, M):
    rng = np.random.default_rng(5)
    n = M.shape[0]
    sym = LU(np.asfortranarray(M.copy()), count=False, symmetric=True)
    ref = LU(M.copy(), count=False)
    assert sym.symmetric and not sym.singular
    B = rng.standard_normal((n, 3)) + 1j * rng.standard_normal((n, 3))
    for solve, solve_ref in [(sym.solve, ref.solve), (sym.solve_H, ref.solve_H)]:
        x, y = solve(B), solve_ref(B)
        assert np.abs(x - y).max() <= 1e-9 * np.abs(y).max()
        assert np.abs(solve(B[:, 0]) - solve_ref(B[:, 0])).max() <= 1e-9 * np.abs(y).max()
    (ph, la), (ph2, la2) = sym.phase_logabs(), ref.phase_logabs()
    sign, logabs = np.linalg.slogdet(M)
    assert abs(_wrap(ph - np.angle(sign))) <= 1e-9 and abs(_wrap(ph2 - np.angle(sign))) <= 1e-9
    assert abs(la - logabs) <= 1e-9 * max(1.0, abs(logabs))
    if n >= 7 and "zero" in name:
        assert np.any(sym._piv < 0)  # (the 2 x 2 blocks were exercised)


def test_an_exactly_singular_symmetric_matrix_is_reported():
    M = np.zeros((3, 3), dtype=complex)
    M[0, 0], M[1, 1] = 2.0, 1j
    F = LU(np.asfortranarray(M), count=False, symmetric=True)
    assert F.singular
    assert np.all(np.isnan(F.solve(np.ones(3))))
    assert F.phase_logabs()[1] == -np.inf


def test_the_factorisation_runs_without_the_gil_in_threads():
    # two threads factorising at once give the results of one at a time (nothing shared; to
    # rounding, 1e-12: BLAS may split its work differently when two calls run at once)
    if _zsytrf_nogil() is None:
        pytest.skip("scipy.linalg.cython_lapack exports no zsytrf here")
    rng = np.random.default_rng(3)
    mats = []
    for _ in range(6):
        A = rng.standard_normal((200, 200)) + 1j * rng.standard_normal((200, 200))
        mats.append(A + A.T + 30 * np.eye(200))
    serial = [LU(np.asfortranarray(M.copy()), count=False, symmetric=True).phase_logabs() for M in mats]
    out = [None] * len(mats)

    def work(i):
        out[i] = LU(np.asfortranarray(mats[i].copy()), count=False, overwrite=True, symmetric=True).phase_logabs()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(mats))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for (ph, la), (ph0, la0) in zip(out, serial):
        assert abs(_wrap(ph - ph0)) <= 1e-12 and abs(la - la0) <= 1e-12 * max(1.0, abs(la0))


def test_undirected_kits_factorise_symmetrically_and_count_the_same(monkeypatch):
    # an undirected E-R network (dense storage, > 128 nodes: one factorisation per sample):
    # the count with sytrf equals the count with getrf, root for root of the search
    G, _ = ps.connected_gnp(150, 0.08, seed=6)
    net = ps.PinnedNetwork.from_graph(G, pinned=range(0, 150, 5), c=1.0, tau_r=0.2, tau_p=0.5)
    kit = CharacteristicMatrix.from_network(net)
    assert kit.hermitian and not kit.sparse and kit.factor(0.1 + 0.3j).symmetric
    D = nx.DiGraph(G)
    D.remove_edge(*next(iter(G.edges())))
    directed = CharacteristicMatrix.from_network(ps.PinnedNetwork.from_graph(D, pinned=[0], c=1.0, tau_r=0.2, tau_p=0.5))
    assert not directed.factor(0.1 + 0.3j).symmetric
    from pinsym.spectrum import certificate as C

    roots = ps.rightmost_roots(net, 3, verify=False)
    alpha = roots[-1].value.real - 0.05
    sym = C.Certificate(kit).count(alpha, normaliser="delay-free").count
    monkeypatch.setattr(CharacteristicMatrix, "factor",
                        lambda self, lam, er=None, ep=None: LU(self.matrix(lam, er, ep), overwrite=True))
    plain = C.Certificate(CharacteristicMatrix.from_network(net)).count(alpha, normaliser="delay-free").count
    assert sym == plain >= sum(r.multiplicity for r in roots)
