"""Tests of pinsym.paper.tables (the helpers of notebooks 01 and 03).

References: ``delay_margin`` (tested against closed forms in test_margins.py), the symmetric
modes shared by a star hub and a complete-graph node, and the Lambert closed form
``W_0(-c tau) / tau`` of a single node (scipy.special.lambertw).
"""

import networkx as nx
import numpy as np
import pytest
import scipy.special

from pinsym import PinnedNetwork
from pinsym.errors import ParameterError
from pinsym.paper.tables import degree_l_network, gershgorin_margin_table, lambert_engine_comparison


def test_degree_l_network():
    star, comp = degree_l_network("star", 4), degree_l_network("complete", 4)
    assert star.n == 5 and star.degrees[0] == 4 and star.pinned == (0,)
    assert comp.n == 5 and set(comp.degrees.tolist()) == {4.0}
    with pytest.raises(ParameterError):
        degree_l_network("ring", 2)
    with pytest.raises(ParameterError):
        degree_l_network("star", 0)


def test_star_and_complete_share_margin_without_transmission_delay():
    # symmetric modes of both obey x' = y - x, y' = l (x - y) - c y(t - tau_p)
    rows = gershgorin_margin_table([("star", 3, 1.0, 0.0), ("complete", 3, 1.0, 0.0)])
    np.testing.assert_allclose(rows[0].exact, rows[1].exact, rtol=1e-10)
    assert all(r.exact > r.H and np.isclose(r.ratio, r.exact / r.H) for r in rows)


@pytest.mark.parametrize("c, tau, stable", [(1.0, 1.0, True), (2.0, 1.0, False)])
def test_lambert_comparison_single_node(c, tau, stable):
    net = PinnedNetwork([[0.0]], pinned=[0], c=c, tau_r=tau, tau_p=tau)
    r = lambert_engine_comparison(net, k=6)
    assert r.max_distance < 1e-12
    ref = scipy.special.lambertw(-c * tau, 0) / tau          # ref: W_0(-c tau) / tau
    np.testing.assert_allclose(r.rightmost_lambert, ref, rtol=1e-13)
    assert r.lambert_stable == r.engine_stable == stable     # c tau < pi/2 iff stable


def test_lambert_comparison_ring_and_branches():
    net = PinnedNetwork.from_graph(nx.cycle_graph(8), pinned=[0, 4], c=1.0, tau_r=0.5, tau_p=0.5)
    r = lambert_engine_comparison(net, k=8)
    assert r.max_distance < 1e-10 and 0 in r.branch_of
    with pytest.raises(ParameterError):
        lambert_engine_comparison(net, branches=[1, 2])
