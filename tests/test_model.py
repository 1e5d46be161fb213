"""Tests of pinsym.model: validation, storage, hypothesis (H)."""

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp

import pinsym as ps

L2 = np.array([[1.0, -1.0], [-1.0, 1.0]])


# ------------------------------------------------------------------------------- construction
def test_from_graph_undirected_weighted():
    G = nx.Graph()
    G.add_edge("a", "b", weight=2.0)
    G.add_edge("b", "c", weight=0.5)
    net = ps.PinnedNetwork.from_graph(G, pinned=["b"], c=1.0)
    np.testing.assert_array_equal(net.L, [[2, -2, 0], [-2, 2.5, -0.5], [0, -0.5, 0.5]])
    assert net.pinned == (1,) and net.nodes == ("a", "b", "c")
    np.testing.assert_array_equal(net.A, -net.L + np.diag(np.diag(net.L)))
    np.testing.assert_array_equal(net.D, np.diag([0.0, 1.0, 0.0]))


def test_from_graph_directed_edge_means_receiver_row():
    G = nx.DiGraph([(0, 1)])  # 1 receives from 0
    net = ps.PinnedNetwork.from_graph(G, pinned=[0])
    assert net.L[1, 0] == -1.0 and net.L[0, 1] == 0.0
    assert net.degrees.tolist() == [0.0, 1.0]


def test_self_loops_ignored_and_sparse_kept():
    G = nx.cycle_graph(5)
    G.add_edge(2, 2, weight=7.0)
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], sparse=True)
    assert sp.issparse(net.L) and net.is_sparse
    assert net.degrees.tolist() == [2.0] * 5
    dense = ps.PinnedNetwork(net.L.toarray(), pinned=[0])
    assert not dense.is_sparse


def test_immutable_and_replace():
    net = ps.PinnedNetwork(L2, pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    with pytest.raises(AttributeError):
        net.c = 3.0
    with pytest.raises(ValueError):
        net.L[0, 0] = 5.0  # read-only array
    net2 = net.replace(c=3.0, pinned=[1])
    assert (net2.c, net2.pinned, net.c, net.pinned) == (3.0, (1,), 1.0, (0,))
    with pytest.raises(ps.ParameterError, match="unknown"):
        net.replace(gamma=1.0)


def test_input_matrix_is_copied():
    L = L2.copy()
    net = ps.PinnedNetwork(L, pinned=[0])
    L[0, 0] = 99.0
    assert net.L[0, 0] == 1.0


# ------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("L, match", [
    (np.ones((2, 3)), "square"),
    (np.zeros((0, 0)), "empty"),
    (np.array([[1.0, -1.0], [-1.0, np.nan]]), "finite"),
    (np.array([[np.inf, -1.0], [-1.0, 1.0]]), "finite"),
    (np.array([[-1.0, 1.0], [1.0, -1.0]]), "off-diagonal"),
    (np.array([[2.0, -1.0], [-1.0, 1.0]]), "sum"),
    (np.array([[1.0 + 1j, -1.0], [-1.0, 1.0]]), "real"),
    ([["a", "b"], ["c", "d"]], "numeric"),
    (sp.csr_matrix(np.array([[-1.0, 1.0], [1.0, -1.0]])), "off-diagonal"),
    (sp.csr_matrix(np.array([[2.0, -1.0], [-1.0, 1.0]])), "sum"),
])
def test_bad_laplacian(L, match):
    with pytest.raises(ps.LaplacianError, match=match):
        ps.PinnedNetwork(L, pinned=[0])


def test_laplacian_row_sum_tolerance_is_relative():
    L = L2 * 1e6
    L[0, 0] += 1e-6  # rounding-level error on a large weight: accepted
    ps.PinnedNetwork(L, pinned=[0])


@pytest.mark.parametrize("name", ["c", "tau_r", "tau_p"])
@pytest.mark.parametrize("value", [-1.0, float("nan"), float("inf"), "1", None, True, 1j])
def test_bad_scalars(name, value):
    kw = {"c": 1.0, "tau_r": 0.0, "tau_p": 0.0, name: value}
    with pytest.raises(ps.ParameterError, match=name):
        ps.PinnedNetwork(L2, pinned=[0], **kw)


@pytest.mark.parametrize("pinned, match", [
    ([2], "out of range"), ([-1], "out of range"), ([0, 0], "duplicated"), ([0.0], "integers"),
    ([True], "integers"), ("0", "iterable"), (0, "iterable"),
])
def test_bad_pinned(pinned, match):
    with pytest.raises(ps.PinnedSetError, match=match):
        ps.PinnedNetwork(L2, pinned=pinned)


def test_bad_graph_inputs():
    with pytest.raises(ps.ParameterError, match="G"):
        ps.PinnedNetwork.from_graph(L2)
    with pytest.raises(ps.LaplacianError, match="no nodes"):
        ps.PinnedNetwork.from_graph(nx.Graph())
    with pytest.raises(ps.PinnedSetError, match="not in the graph"):
        ps.PinnedNetwork.from_graph(nx.path_graph(3), pinned=[7])
    G = nx.Graph()
    G.add_edge(0, 1, weight=-2.0)
    with pytest.raises(ps.LaplacianError, match="weight"):
        ps.PinnedNetwork.from_graph(G, pinned=[0])


def test_errors_are_value_errors():
    with pytest.raises(ValueError):
        ps.PinnedNetwork(L2, pinned=[5])


# ------------------------------------------------------------------------------- hypothesis (H)
def test_H_on_a_directed_chain_needs_the_source():
    G = nx.DiGraph([(0, 1), (1, 2)])
    assert ps.PinnedNetwork.from_graph(G, pinned=[0]).satisfies_H()
    bad = ps.PinnedNetwork.from_graph(G, pinned=[2])
    assert not bad.satisfies_H()
    with pytest.raises(ps.HypothesisViolation) as exc:
        bad.check_H()
    assert exc.value.components == [[0]]


def test_H_with_two_source_components_and_a_sink_cycle():
    # sources {0, 1} (a 2-cycle) and {2}; both feed the cycle {3, 4}
    G = nx.DiGraph([(0, 1), (1, 0), (2, 3), (1, 3), (3, 4), (4, 3)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[3])
    assert net.source_components() == [[0, 1], [2]]
    assert net.unpinned_source_components() == [[0, 1], [2]]
    assert ps.PinnedNetwork.from_graph(G, pinned=[1, 2]).satisfies_H()
    assert not ps.PinnedNetwork.from_graph(G, pinned=[1]).satisfies_H()


def test_H_undirected_components():
    G = nx.disjoint_union(nx.path_graph(3), nx.cycle_graph(4))
    assert not ps.PinnedNetwork.from_graph(G, pinned=[0]).satisfies_H()
    assert ps.PinnedNetwork.from_graph(G, pinned=[0, 5]).satisfies_H()


def test_H_failure_means_a_zero_root():
    # independent check of (H) through the spectrum: without (H), L + cD is singular
    G = nx.DiGraph([(0, 1), (2, 1)])
    net = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0)
    assert not net.satisfies_H()
    assert abs(np.linalg.det(net.L + net.c * net.D)) < 1e-12
