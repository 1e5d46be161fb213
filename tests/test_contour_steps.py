"""The step control of the argument-principle contour walk (pinsym.spectrum.winding,
pinsym.spectrum.certificate._sampler).

A sample with a factorisation bounds its step by the spectral radius of ``Y`` (a root nobody
accounts for is not approached half-way) and by the probes' trace, and leaves the rest of the
phase to the walk, which bisects every interval whose phase moves by more than pi/4 -- also at
the speed of a neighbouring interval, the one guard against a phase that winds a whole turn
between two samples.  The references here are independent of the sampler under test: the
number of zeros placed by hand, the low-rank count (another determinant identity and its own
sampler), and the roots the search finds right of the line."""

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym.spectrum import certificate as C
from pinsym.spectrum import winding as W


def _band(hmax):
    # 161 zeros on a vertical band at Re = 0.5 and their conjugates, all inside the box
    # [0, 1] x [-10, 10]; the reported step ignores them (hmax everywhere), so only the walk's
    # phase checks can see them.  Along the left edge the phase moves at about pi * 20 rad per
    # unit, smoothly (the band is 0.5 away, its spacing 0.05): a grid of steps near
    # 2 pi / (20 pi) = 0.1 sees almost no phase change in the middle of the band.
    ys = np.arange(1.0, 9.0001, 0.05)
    zeros = np.concatenate([0.5 + 1j * ys, 0.5 - 1j * ys])

    def evaluate(z):
        z = np.asarray(z, dtype=complex)
        return np.sum(np.angle(z[:, None] - zeros[None, :]), axis=1), np.full(z.size, hmax)

    return evaluate, zeros.size


@pytest.mark.parametrize("hmax", [0.1, 0.105, 0.11])
@pytest.mark.parametrize("batch", [True, False])
def test_a_phase_that_winds_a_turn_between_samples_is_caught_by_the_neighbours(hmax, batch):
    evaluate, inside = _band(hmax)
    # the uniform grid of the left edge alone misses turns (the test is not vacuous): the
    # wrapped increments add up to a few turns instead of the ~ 161 / 2 the edge carries
    t = np.linspace(0.0, 10.0, int(np.ceil(10.0 / hmax)) + 1)
    naive = np.sum(W._wrap(np.diff(evaluate(1j * (10.0 - t))[0]))) / (2 * np.pi)
    assert abs(naive) < 6
    w, _samples = W._winding(evaluate, (0.0, 1.0, 10.0), hmax, 1e-9, 10 ** 6, batch=batch)
    assert w == inside  # exact: an integer count


def _search_count(net, alpha, k=12):
    roots = ps.rightmost_roots(net, k, verify=False)
    assert roots[-1].value.real < alpha  # every root right of the line is among them
    return sum(r.multiplicity for r in roots if r.value.real > alpha)


def _network(directed, tau_r):
    # 160 nodes (> BATCH_MAX_N: one factorisation per sample), the source components and two
    # more nodes pinned
    n = 160
    G = nx.gnp_random_graph(n, 6.0 / n, seed=5, directed=directed)
    probe = ps.PinnedNetwork.from_graph(G)
    pinned = sorted({comp[0] for comp in probe.source_components()} | {0, 1})
    net = ps.PinnedNetwork.from_graph(G, pinned=pinned, c=2.0, tau_r=tau_r, tau_p=0.8)
    kit = ps.spectrum._kit(net)
    assert kit.n > C.BATCH_MAX_N
    return net, kit


def test_factorised_counts_agree_with_the_low_rank_count_and_the_search():
    # undirected, tau_r = 0: the modal normaliser's count against the low-rank identity (another
    # determinant, another sampler) and the roots the search finds
    net, kit = _network(False, 0.0)
    cert = C.Certificate(kit)
    lead = ps.rightmost_roots(net, 1, verify=False)[0].value.real
    for alpha in (lead - 0.01, lead - 0.3, lead - 1.0):
        generic = cert.count(alpha, normaliser="modal")
        reference = cert.count(alpha, normaliser="low-rank")
        assert (generic.normaliser, reference.normaliser) == ("modal", "low-rank")
        assert generic.count == reference.count == _search_count(net, alpha, k=24)


def test_factorised_counts_of_a_directed_network_agree_with_the_search():
    # directed, tau_r > 0: the delay-free and the decoupled-node normalisers (two phase
    # functions for the same sampler) against the roots the search finds
    net, kit = _network(True, 0.3)
    cert = C.Certificate(kit)
    lead = ps.rightmost_roots(net, 1, verify=False)[0].value.real
    for alpha in (lead - 0.01, lead - 0.3):
        a = cert.count(alpha, normaliser="delay-free")
        b = cert.count(alpha, normaliser="diagonal")
        assert a.count == b.count == _search_count(net, alpha)


def test_the_step_bound_comes_from_the_spectral_radius_not_the_frobenius_norm():
    # Y = P / (lam - r) + (many small poles): the power steps see the one near pole, 1/d
    rng = np.random.default_rng(0)
    n, d = 400, 0.2
    u = rng.standard_normal(n)
    u /= np.linalg.norm(u)
    bulk = rng.standard_normal((n, n)) / (3.0 * np.sqrt(n))  # spectral radius about 1/3

    def Y(Z):
        return np.outer(u, u @ Z) / d + bulk @ Z

    probes = rng.choice([-1.0, 1.0], size=(n, 4)).astype(complex)
    rho = C._spectral_radius(Y, Y(probes))
    assert 0.8 / d <= rho <= 1.2 / d + 0.5
    fro = np.sqrt(np.mean(np.sum(np.abs(Y(probes)) ** 2, axis=0)))
    assert fro > 1.4 * rho  # the Frobenius bound it replaces is larger
