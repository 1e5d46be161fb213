"""The a-priori root box from the spectral radius, and the modal normaliser's zeros paired with
the known roots.

* ``CharacteristicMatrix.rho`` is a Collatz-Wielandt upper bound of the numerical radius of
  ``A`` (checked against ``eigvalsh`` of ``(|A| + |A|^T) / 2``, an independent dense eigenvalue
  problem), and ``box(alpha)`` uses it, with ``|w^H A w| <= w^H K w`` where ``K +- A`` is
  diagonally dominant: every closed-form root (Lambert W, ``tests/oracles.py``) right of
  ``alpha`` must lie in the box, including networks where that dominance fails.
* ``_ModalNormaliser.pair`` divides the zeros of its factors next to the known roots out of
  ``N``: the count must not change (references: closed-form roots, and the count with the
  pairing switched off), and it takes fewer samples where a known root sits near the line.
"""

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

import pinsym as ps
from pinsym._delta import CharacteristicMatrix, _radius_bound
from pinsym.spectrum import certificate as C
from pinsym.spectrum.normalisers import _ModalNormaliser
from pinsym.spectrum.results import Root

from . import oracles


def _radius(A):
    A = np.abs(np.asarray(A.toarray() if sp.issparse(A) else A, dtype=float))
    return float(np.max(np.abs(np.linalg.eigvalsh(0.5 * (A + A.T))), initial=0.0))


GRAPHS = {
    "star 200 (bipartite: -rho is an eigenvalue too)": nx.to_numpy_array(nx.star_graph(200)),
    "E-R 400, mean degree 10": nx.to_numpy_array(nx.gnp_random_graph(400, 10 / 399, seed=2)),
    "complete 30": nx.to_numpy_array(nx.complete_graph(30)),
    "grid 12 x 9": nx.to_numpy_array(nx.grid_2d_graph(12, 9)),
    "path 2 + isolated node": np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
    "directed scale-free 300": nx.to_numpy_array(
        nx.DiGraph(nx.scale_free_graph(300, seed=3)), nonedge=0.0, weight=None),
    "signed weights": np.array([[0.0, -2.0, 0.5], [-2.0, 0.0, 3.0], [0.5, 3.0, 0.0]]),
    "no edge": np.zeros((4, 4)),
}


@pytest.mark.parametrize("name", list(GRAPHS))
def test_radius_bound_is_an_upper_bound_within_its_tolerance(name):
    # reference: eigvalsh of the symmetric part of |A| (its spectral radius bounds |w^H A w|);
    # the bound is rigorous (>= the reference up to the 1e-10 rounding margin it adds) and
    # stops once its upper and lower Collatz-Wielandt bounds agree to 1e-3
    A = GRAPHS[name]
    np.fill_diagonal(A, 0.0)
    absA = np.abs(A)
    cap = float(absA.sum(axis=1).max())
    ref = _radius(A)
    got = _radius_bound(absA, cap)
    assert got >= ref * (1 - 1e-12)
    assert got <= ref * (1 + 2e-3) + 1e-12 or got == cap
    assert got <= cap
    assert _radius_bound(sp.csr_matrix(absA), cap) == pytest.approx(got, rel=1e-12, abs=1e-300)


def _kit(A, l, mask, c, tau):
    """Constant ``L_ii = l`` and equal delays: the roots are ``oracles.regular_equal_delays``."""
    n = A.shape[0]
    return CharacteristicMatrix.from_arrays(np.full(n, float(l)), np.asarray(A, dtype=float),
                                            np.asarray(mask, dtype=float), c, tau, tau)


def _box_cases():
    star = nx.to_numpy_array(nx.star_graph(30))
    er = nx.to_numpy_array(nx.gnp_random_graph(60, 0.15, seed=5))
    ring = nx.to_numpy_array(nx.DiGraph([(i, (i + 1) % 9) for i in range(9)]))
    signed = er * np.where(np.random.default_rng(4).random(er.shape) < 0.3, -1.0, 1.0)
    signed = np.triu(signed, 1) + np.triu(signed, 1).T
    leaves = np.r_[0.0, np.ones(30)]
    hub = np.r_[1.0, np.zeros(30)]
    return [
        # (label, A, l, pinned mask, c, tau): l >= the row sums (K +- A dominant) or below them
        ("star, leaves pinned, l = hub degree", star, 30.0, leaves, 1.0, 0.3),
        ("star, hub pinned, l = 1 (not dominant)", star, 1.0, hub, 2.0, 0.5),
        ("E-R, l = max degree", er, er.sum(axis=1).max(), (np.arange(60) % 3 == 0), 0.7, 0.4),
        ("E-R, l = 2 (not dominant)", er, 2.0, (np.arange(60) % 4 == 0), 1.5, 0.2),
        ("signed symmetric weights, l = max |row|", signed, np.abs(signed).sum(axis=1).max(),
         (np.arange(60) % 2 == 0), 1.0, 0.3),
        ("directed ring, l = 1", ring, 1.0, (np.arange(9) == 0), 1.0, 1.0),
    ]


@pytest.mark.parametrize("case", _box_cases(), ids=lambda c: c[0])
def test_box_contains_every_closed_form_root_right_of_alpha(case):
    _, A, l, mask, c, tau = case
    prob = _kit(A, l, mask, c, tau)
    with np.errstate(invalid="ignore", divide="ignore"):  # (mu = 0: W_k(0) = -inf off the branch 0)
        roots = oracles.regular_equal_delays(A, l, mask, c, tau, branches=range(-40, 41))
    roots = roots[np.isfinite(roots)]
    for alpha in [0.5, 0.0, -0.3, -1.0, -2.5, -0.5 * l]:
        X, Y = prob.box(alpha)
        right = roots[roots.real >= alpha]
        # (rounding of the oracle's Lambert W: 1e-9 of the scale)
        tol = 1e-9 * (1 + l + c)
        assert np.all(right.real <= X + tol), (alpha, right.real.max(), X)
        assert np.all(np.abs(right.imag) <= Y + tol), (alpha, np.abs(right.imag).max(), Y)


def test_box_of_a_laplacian_uses_the_degrees_against_the_spectral_radius():
    # E-R 1000-node-like shape at 300 nodes, mean degree 10, alpha = -0.3, tau = (0.2, 0.5):
    # K - A, K + A >= 0 give X near rho (e^{-alpha tau_r} - 1) + c e^{-alpha tau_p}, far below
    # the previous -min L_ii + ||A||_inf e^{-alpha tau_r} (still a valid, looser bound)
    G, _ = ps.connected_gnp(300, 10 / 299, seed=1)
    net = ps.PinnedNetwork.from_graph(G, pinned=range(0, 300, 3), c=1.0, tau_r=0.2, tau_p=0.5)
    prob = CharacteristicMatrix.from_network(net)
    assert prob.dominance is not None and prob.dominance <= 1e-8 * prob.normA
    alpha = -0.3
    X, Y = prob.box(alpha)
    rho = _radius(prob.A_dense())
    assert prob.rho == pytest.approx(rho, rel=2e-3)
    loose = -prob.k.min() + prob.normA * np.exp(-alpha * 0.2) + np.exp(-alpha * 0.5)
    assert X < 0.2 * loose
    assert X <= rho * (np.exp(-alpha * 0.2) - 1) * (1 + 3e-3) + np.exp(-alpha * 0.5) + 1e-9
    # the roots the search finds right of alpha are in it
    for r in ps.rightmost_roots(net, 4, verify=False):
        if r.value.real >= alpha:
            assert r.value.real <= X and abs(r.value.imag) <= Y


def _count(prob, alpha, known, pair=True, monkeypatch=None):
    if not pair:
        monkeypatch.setattr(_ModalNormaliser, "pair", lambda self, roots, mult: 0)
    try:
        return C.Certificate(prob).count(alpha, known=known, normaliser="modal")
    finally:
        if not pair:
            monkeypatch.undo()


@pytest.mark.parametrize("m", [40, 140])  # stacked samples (n <= 128) and factorised ones
def test_paired_zeros_leave_the_count_of_a_multiple_root_unchanged(m, monkeypatch):
    # star of m leaves, leaves pinned, L_ii = 2, tau_r = tau_p = 0.3: the leaf differences give
    # a pair of roots of multiplicity m - 1 (zeros of lam + 2 + c e^{-lam tau}, the factor of each
    # of their modes: all of them are paired), the line 0.15 left of them; reference: the closed
    # form, counted right of the line
    A = nx.to_numpy_array(nx.star_graph(m))
    mask = np.r_[0.0, np.ones(m)]
    l, c, tau = 2.0, 1.0, 0.3
    roots = oracles.regular_equal_delays(A, l, mask, c, tau, branches=range(-60, 61))
    vals, counts = np.unique(np.round(roots, 9), return_counts=True)
    multiple = vals[counts == m - 1]  # (every branch of the leaves' factor)
    alpha = multiple.real.max() - 0.15
    assert np.min(np.abs(roots.real - alpha)) > 0.05
    expected = int(np.sum(roots.real > alpha))
    assert expected > 2 * (m - 1)
    known = [Root(complex(v), 0.0, int(k)) for v, k in zip(vals, counts) if v.imag >= 0 and v.real > alpha - 3]
    with_pairs = _count(_kit(A, l, mask, c, tau), alpha, known)
    without = _count(_kit(A, l, mask, c, tau), alpha, known, pair=False, monkeypatch=monkeypatch)
    assert with_pairs.count == without.count == expected
    assert with_pairs.normaliser_zeros <= without.normaliser_zeros - 2 * (m - 1)


def test_pairing_takes_fewer_samples_next_to_a_known_root(monkeypatch):
    # an undirected E-R network of 160 nodes (factorised samples), the dominant root 0.2 right
    # of the line as in search's counts: with its mode's zero paired the line needs fewer
    # samples, for the same count as without the pairing and as the search's roots
    G, _ = ps.connected_gnp(160, 8 / 159, seed=4)
    net = ps.PinnedNetwork.from_graph(G, pinned=range(0, 160, 4), c=1.0, tau_r=0.2, tau_p=0.5)
    roots = ps.rightmost_roots(net, 6, verify=False)
    alpha = roots[0].value.real - 0.2
    expected = sum(r.multiplicity for r in roots if r.value.real > alpha)
    assert roots[-1].value.real < alpha  # the six reach past the line
    prob = CharacteristicMatrix.from_network(net)
    with_pairs = _count(prob, alpha, roots)
    without = _count(CharacteristicMatrix.from_network(net), alpha, roots, pair=False, monkeypatch=monkeypatch)
    assert with_pairs.count == without.count == expected
    assert with_pairs.points < without.points


def test_pairing_with_wrong_known_roots_is_still_exact_bookkeeping():
    # "known roots" that are no roots: their Newton-located partners (if any) are exact zeros
    # of the factors, so the count stays the reference's (the delay-free normaliser's count)
    G, _ = ps.connected_gnp(60, 0.1, seed=7)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0, 5, 9, 20], c=0.8, tau_r=0.3, tau_p=0.6)
    roots = ps.rightmost_roots(net, 6, verify=False)
    alpha = 0.5 * (roots[0].value.real + roots[-1].value.real)
    ref = C.Certificate(CharacteristicMatrix.from_network(net)).count(alpha, normaliser="delay-free").count
    for known in [roots, [roots[0].value + 0.03, roots[1].value - 0.02j, -0.3 + 0.2j, -0.3 - 0.2j]]:
        got = C.Certificate(CharacteristicMatrix.from_network(net)).count(alpha, known=known, normaliser="modal")
        assert got.count == ref


def test_pairing_far_left_known_roots_raises_no_floating_point_warning():
    # a star of 300 leaves, hub pinned, tau = (1, 3): the known roots reach far left, where
    # e^{-lam tau} overflows in the factors; the pairing skips them without a RuntimeWarning
    # reaching the user (as `pinsym analyze` printed), and the verdict stays the certified one
    import warnings

    net = ps.PinnedNetwork.from_graph(nx.star_graph(300), pinned=[0], c=2.0, tau_r=1.0, tau_p=3.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        r = ps.dominant_root(net)
        assert ps.is_stable(net)
    assert r.certified and -0.01 < r.value.real < 0
