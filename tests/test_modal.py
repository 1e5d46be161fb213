"""The modal normaliser of the argument-principle count (pinsym.spectrum.normalisers._ModalNormaliser):
counts against closed forms and an independent Lipschitz-walk count, with and without its
second-order factor, and the step guard that keeps zero/root pairs apart."""

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

import pinsym as ps
from pinsym._delta import CharacteristicMatrix
from pinsym.spectrum import normalisers
from pinsym.spectrum.certificate import _count

from . import oracles


def _complete_one_pinned(n, c, tau_r, tau_p, alpha):
    """Roots right of ``alpha`` of K_n with node 0 pinned, by its exact mode split: ``n - 2``
    copies of ``lam + n - 1 + e^{-lam tau_r}`` (the vectors on the unpinned nodes summing to 0;
    Lambert W), and the 2 x 2 block on ``e_0`` and the unpinned nodes' mean,
    ``(lam + k + c e^{-lam tau_p})(lam + k - (n - 2) e^{-lam tau_r}) - (n - 1) e^{-2 lam tau_r}``,
    ``k = n - 1``, counted by :func:`oracles.lipschitz_count` in the disc ``|lam + k| <= rho
    e^{-alpha tau_r} + c e^{-alpha tau_p}`` (``rho`` the spectral radius of the block's ``A``)."""
    k = n - 1
    Er, Ep = np.exp(-alpha * tau_r), np.exp(-alpha * tau_p)
    rho = (n - 2 + np.sqrt((n - 2) ** 2 + 4 * (n - 1))) / 2
    R0 = rho * Er + c * Ep
    box = (alpha, -k + R0 + 1e-3, R0 + 1e-3)
    block = 0
    if box[1] > alpha:
        def f(lam):
            return ((lam + k + c * np.exp(-lam * tau_p)) * (lam + k - (n - 2) * np.exp(-lam * tau_r))
                    - (n - 1) * np.exp(-2 * lam * tau_r))
        R = abs(complex(box[1], box[2])) + k
        M = ((1 + c * tau_p * Ep) * (R + (n - 2) * Er) + (R + c * Ep) * (1 + (n - 2) * tau_r * Er)
             + 2 * (n - 1) * tau_r * Er ** 2)
        block = oracles.lipschitz_count(f, M, box)
    if tau_r == 0:
        anti = int(-k - 1 > alpha)
    else:
        K = int(R0 * tau_r / np.pi) + 50
        mu = np.array([lambertw(-tau_r * np.exp(k * tau_r), j) / tau_r for j in range(-K, K + 1)]) - k
        anti = int(np.sum(mu.real > alpha))
    return block + (n - 2) * anti


def _cm(G, **kw):
    return CharacteristicMatrix.from_network(ps.PinnedNetwork.from_graph(G, **kw))


def test_step_guard_keeps_a_triangles_155_roots():
    # K3, node 0 pinned, delays near 9: the modal factors' zeros sit next to the roots, and
    # without the step guard (speed = max_k |n_k'/n_k| + |n_k''/n_k|^(1/2)) a zero/root pair
    # cancelled in Delta^{-1} Delta' - N^{-1} N' and the count was 153.  Reference: the exact
    # mode split (38 Lambert-W roots of the antisymmetric mode + 117 of the 2 x 2 block).
    c, tau_r, tau_p, alpha = 0.18395755649174728, 8.64025848011758, 9.219466179740103, -0.3033
    ref = _complete_one_pinned(3, c, tau_r, tau_p, alpha)
    assert ref == 155
    prob = _cm(nx.complete_graph(3), pinned=[0], c=c, tau_r=tau_r, tau_p=tau_p)
    for nm in ["modal", "delay-free", "diagonal"]:
        assert _count(prob, alpha, normaliser=nm).count == ref


@pytest.mark.parametrize("n, c, tau_r, tau_p, alpha", [
    (11, 25.73542554816823, 5.92941018104284, 2.6009744773722323, 0.007857825237690408),
    (15, 2.4431544458540904, 9.176922571709127, 6.89630155447081, -0.3995722831157549),
    (6, 22.842225491164015, 7.264736103123704, 3.650072635085589, -0.4619244287866189),
    (7, 0.15136510664791172, 7.687717599091664, 5.256295231622541, -0.821142371955145),
    (18, 20.042470524518, 0.0, 3.7514699649664185, -0.6199142001316429),
    (12, 0.530770766611035, 8.673205056421992, 6.32135117500167, -0.027670777472441177),
])
def test_modal_count_of_complete_graphs_against_the_mode_split(n, c, tau_r, tau_p, alpha):
    # drawn at random (n in 3..20, c in 10^-2..10^2, delays in 0..10): up to 16201 roots in the
    # box, (n - 2)-fold roots from the unpinned nodes' symmetry
    ref = _complete_one_pinned(n, c, tau_r, tau_p, alpha)
    prob = _cm(nx.complete_graph(n), pinned=[0], c=c, tau_r=tau_r, tau_p=tau_p)
    assert _count(prob, alpha, normaliser="modal").count == ref


def test_modal_count_of_a_ring_with_long_delays():
    # tau_r = tau_p = 10 on a ring (L_ii = 2): Lambert-W roots; 6219 of them right of -0.5, which
    # the modal normaliser holds in far fewer samples than the delay-free one
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(10), pinned=[0], c=1, tau_r=10, tau_p=10)
    ref = oracles.regular_equal_delays(net.A, 2.0, net.pinned_mask, 1.0, 10.0, branches=range(-800, 801))
    prob = CharacteristicMatrix.from_network(net)
    for alpha in [-0.5, -0.2, 0.0]:
        assert _count(prob, alpha, normaliser="modal").count == int(np.sum(ref.real > alpha))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_second_order_factor_leaves_the_count(seed, monkeypatch):
    # e^{g} has winding number 0 on the contour: the count with and without it is the same, and
    # that of the delay-free normaliser (a different function on the same contour)
    rng = np.random.default_rng(seed)
    G = nx.gnp_random_graph(40, 0.15, seed=seed)
    pinned = sorted(rng.choice(40, 12, replace=False))
    prob = _cm(G, pinned=pinned, c=float(rng.uniform(0.5, 3)), tau_r=float(rng.uniform(0.1, 1)),
               tau_p=float(rng.uniform(0.1, 2)))
    alpha = float(rng.uniform(-1.0, -0.2))
    ref = _count(prob, alpha, normaliser="delay-free").count
    with_g = _count(prob, alpha, normaliser="modal")
    monkeypatch.setattr(normalisers, "SECOND_ORDER", False)
    without = _count(prob, alpha, normaliser="modal")
    assert with_g.count == without.count == ref
    assert with_g.normaliser == "modal"


def test_auto_takes_the_modal_normaliser_only_where_it_applies():
    sym = _cm(nx.cycle_graph(8), pinned=[0], c=1.0, tau_r=0.5, tau_p=0.5)
    assert normalisers._ModalNormaliser.applies(sym)
    assert _count(sym, -0.3).normaliser == "modal"
    directed = _cm(nx.cycle_graph(8, create_using=nx.DiGraph), pinned=[0], c=1.0, tau_r=0.5, tau_p=0.5)
    assert not normalisers._ModalNormaliser.applies(directed)
    no_delay = _cm(nx.cycle_graph(8), pinned=[0], c=1.0)
    assert not normalisers._ModalNormaliser.applies(no_delay)


def test_the_eigendecomposition_is_kept_across_delays():
    # L + cD does not depend on the delays: a margin or sweep counting one network at many delays
    # decomposes it once; the counts are those of a fresh decomposition, and a change of c is a
    # new network
    G = nx.gnp_random_graph(30, 0.2, seed=4)
    ps.spectrum.cache_clear()
    assert not normalisers._MODES
    counts = []
    for tau in (0.2, 0.7, 1.3):
        prob = _cm(G, pinned=[0, 5, 9], c=2.0, tau_r=0.3, tau_p=tau)
        counts.append(_count(prob, -0.4, normaliser="modal").count)
        assert len(normalisers._MODES) == 1
    ps.spectrum.cache_clear()
    fresh = [_count(_cm(G, pinned=[0, 5, 9], c=2.0, tau_r=0.3, tau_p=tau), -0.4, normaliser="modal").count
             for tau in (0.2, 0.7, 1.3)]
    assert counts == fresh == [_count(_cm(G, pinned=[0, 5, 9], c=2.0, tau_r=0.3, tau_p=tau), -0.4,
                                      normaliser="delay-free").count for tau in (0.2, 0.7, 1.3)]
    _count(_cm(G, pinned=[0, 5, 9], c=2.5, tau_r=0.3, tau_p=0.2), -0.4, normaliser="modal")
    assert len(normalisers._MODES) == 2
    Q, *_ = normalisers._modes(_cm(G, pinned=[0, 5, 9], c=2.0, tau_r=0.0, tau_p=5.0))
    assert not Q.flags.writeable
