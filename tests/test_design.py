"""Pinning design: ``rank_pins``, ``select_pins``, ``evaluate_pins``, ``evaluate_pin_sets``.

The references are independent of the code under test:

* the delay margins of the ranking against ``delay_margin(method="march")`` (a march of root
  counts and Newton on the full ``Delta``: it shares no step with the ranking's modal sweep
  but the engine's root count);
* closed forms: one node alone, ``y' = -c y(t - tau_p)``, has the margin ``pi / (2 c)`` and
  the dominant root ``W_0(-c tau) / tau``; a pinned pair has (eqnx3) in closed form;
* Proposition single_pin_thm1, which is exact for ``tau_r = 0`` (its ``tau_p^M`` is the
  first crossing of the secular equation, solved in multiprecision);
* ``dominant_root`` of each pinned network (the decay rates), ``small_c_coefficients`` node by
  node (the vectorised small-``c`` column);
* the exhaustive search (the greedy), on graphs where they agree and on counterexamples.

Tolerances: margins ``1e-9`` relative (both sides solve a crossing to machine precision;
``1e-9`` leaves room for the conditioning of slow crossings); decay rates ``1e-9`` relative
(the same certified root); bounds ``1e-12``.
"""

import json
import math

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

import pinsym as ps
from pinsym.criteria import single_pin_delay_bounds

RTOL = 1e-9


def _close(a, b, rtol=RTOL):
    return abs(a - b) <= rtol * max(abs(a), abs(b))


# ---------------------------------------------------------------------- closed forms
def test_one_node_margin_is_pi_over_2c():
    r = ps.rank_pins(ps.PinnedNetwork([[0.0]]), c=4.0)
    assert r.node == (0,) and r.status == ("crossing",) and r.certified.all()
    assert _close(r.score[0], math.pi / 8, 1e-13) and _close(r.omega[0], 4.0, 1e-13)


def test_one_node_decay_rate_is_lambert_w():
    c, tau = 1.0, 0.5                      # y' = -c y(t - tau): lam = W_0(-c tau) / tau
    r = ps.rank_pins(ps.PinnedNetwork([[0.0]]), c=c, tau_p=tau, objective="decay_rate")
    lam = complex(lambertw(-c * tau, 0)) / tau
    assert _close(r.score[0], -lam.real) and r.certified[0]


def test_pinned_pair_matches_the_secular_closed_form():
    # path of 2 nodes, c = 2: c^2 (z + 1) = z (z + 4) -> z = 2 (Prop. single_pin_thm1's example)
    r = ps.rank_pins(nx.path_graph(2), c=2.0)
    assert _close(r.score[0], 1.35102171771208, 1e-13) and _close(r.omega[0], math.sqrt(2.0), 1e-13)
    assert _close(r.score[1], r.score[0], 1e-13)          # the two ends alike


# ---------------------------------------------------------------------- margins = delay_margin
GRAPHS = {
    "path5": (nx.path_graph(5), {}),
    "star6": (nx.star_graph(6), {}),
    "lollipop": (nx.lollipop_graph(4, 3), {}),
    "tau_r>0": (nx.cycle_graph(6), {"tau_r": 0.3}),          # no eigen-decomposition shortcut
}


@pytest.mark.parametrize("name", GRAPHS)
def test_ranking_margins_equal_delay_margin_node_by_node(name):
    G, kw = GRAPHS[name]
    r = ps.rank_pins(G, c=2.0, **kw)
    assert r.certified.all()
    # largest first; scores equal to 1e-9 (equivalent nodes: the path's ends, the star's
    # leaves) in node order, not in the order of their last digits
    for a, b, i, j in zip(r.score[:-1], r.score[1:], r.index[:-1], r.index[1:]):
        assert a >= b or (_close(a, b, 1e-9) and i < j)
        if _close(a, b, 1e-9):
            assert i < j
    for node, score, omega in zip(r.node, r.score, r.omega):
        m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=[node], c=2.0, **kw), method="march")
        assert _close(score, m.value) and _close(omega, m.omega), (node, score, m.value)


def test_weighted_directed_ranking_against_delay_margin():
    D = nx.DiGraph()
    rng = np.random.default_rng(3)
    n = 7
    for i in range(n):                      # a strongly connected weighted ring with chords
        D.add_edge(i, (i + 1) % n, weight=float(rng.uniform(0.5, 2.0)))
    D.add_edge(0, 3, weight=1.5)
    D.add_edge(5, 1, weight=0.7)
    r = ps.rank_pins(D, c=1.5)
    for node, score in zip(r.node, r.score):
        m = ps.delay_margin(ps.PinnedNetwork.from_graph(D, pinned=[node], c=1.5), method="march")
        assert _close(score, m.value), node
    assert np.isnan(r.psi).sum() == 0 and np.allclose(r.psi.sum(), 1.0)


def test_tau_r_zero_margins_equal_prop_single_pin_bound_in_multiprecision():
    net, _ = ps.paper.instance.network(pinned=[0], c=4.0)
    r = ps.rank_pins(net, tau_r=0.0, certify=False)
    for k in (0, 1, 2, 50, 99):             # the best, the worst and some between
        b = ps.single_pin_delay_bound(net.replace(pinned=[int(r.index[k])], tau_r=0.0), dps=30)
        assert _close(r.score[k], float(b.tau_p)), k
        assert _close(r.tau_p_M[k], float(b.tau_p), 1e-12)


def test_single_pin_delay_bounds_equal_the_one_node_function():
    G = nx.karate_club_graph()
    net = ps.PinnedNetwork.from_graph(G, c=3.0, weight=None)
    many = single_pin_delay_bounds(net, dps=20)
    fast = single_pin_delay_bounds(net, dps=None)          # double precision throughout
    for q in (0, 11, 33):
        one = ps.single_pin_delay_bound(net.replace(pinned=[q]), dps=20)
        for b in (many[q], fast[q]):
            assert _close(float(b.tau_p), float(one.tau_p), 1e-12)
            assert _close(float(b.omega), float(one.omega), 1e-12)
    assert isinstance(fast[0].tau_p, float) and fast[0].unique_root_proved
    with pytest.raises(ps.AssumptionError, match="tau_r = 0"):
        single_pin_delay_bounds(net.replace(tau_r=0.1))
    with pytest.raises(ps.PinnedSetError, match="nodes"):
        single_pin_delay_bounds(net, nodes=[40])


def test_decay_rates_equal_dominant_root():
    G = nx.path_graph(4)
    r = ps.rank_pins(G, c=1.0, tau_r=0.2, tau_p=0.5, objective="decay_rate")
    for node, score in zip(r.node, r.score):
        root = ps.dominant_root(ps.PinnedNetwork.from_graph(G, pinned=[node], c=1.0, tau_r=0.2, tau_p=0.5))
        assert _close(score, -root.value.real)
    assert r.node[0] in (1, 2)               # an inner node converges fastest


def test_small_c_column_equals_small_c_coefficients():
    G = nx.lollipop_graph(4, 2)
    c, tr, tp = 0.05, 0.3, 0.2
    r = ps.rank_pins(G, c=c, tau_r=tr, tau_p=tp, objective="decay_rate", certify=False)
    for node, pred in zip(r.node, r.small_c):
        l1, l2 = ps.small_c_coefficients(ps.PinnedNetwork.from_graph(G, pinned=[node], tau_r=tr, tau_p=tp))
        assert _close(pred, -(l1 * c + l2 * c * c), 1e-12)
    # and the prediction is the decay rate to O(c^3): within 1 % of it at c = 0.05
    assert np.allclose(r.small_c, r.score, rtol=1e-2)


def test_bounds_lie_below_the_exact_margin():
    net, _ = ps.paper.instance.network(pinned=[0], c=4.0)
    r = ps.rank_pins(net, tau_r=0.0, certify=False)
    assert (r.tau_p_star <= r.score * (1 + 1e-12)).all()     # Prop. 1 is sufficient
    assert r.spearman("degree") > 0.8                          # margins follow degree here


# ---------------------------------------------------------------------- selection
@pytest.mark.parametrize("G", [nx.cycle_graph(7), nx.complete_graph(5)], ids=["cycle7", "K5"])
@pytest.mark.parametrize("objective", ["delay_margin", "decay_rate"])
def test_greedy_equals_exhaustive_on_symmetric_graphs(G, objective):
    kw = dict(c=2.0, tau_r=0.0 if objective == "delay_margin" else 0.2, tau_p=0.3, objective=objective)
    for m in (2, 3):
        g = ps.select_pins(G, m, lazy=False, swap=False, certify=False, **kw)
        e = ps.select_pins(G, m, method="exhaustive", **kw)
        assert _close(g.value, e.value), (m, g.nodes, e.nodes)
        assert e.final_certified


def test_greedy_counterexample_and_the_exchange_that_repairs_it():
    # path of 6, c = 2, m = 2: the greedy takes the centre first, (2, 4) = 1.95584, while the
    # best pair is (1, 4) = 2.21430: the margin is not submodular in the pinned set
    G = nx.path_graph(6)
    g = ps.select_pins(G, 2, c=2.0, lazy=False, swap=False)
    e = ps.select_pins(G, 2, c=2.0, method="exhaustive")
    assert set(g.nodes) == {2, 3} or set(g.nodes) == {2, 4}
    assert g.value < e.value * (1 - 0.1)
    s = ps.select_pins(G, 2, c=2.0)                  # default: the exchange passes run
    assert s.swaps and _close(s.value, e.value) and s.final_certified
    m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=list(e.nodes), c=2.0), method="march")
    assert _close(e.value, m.value)


def test_lazy_greedy_is_not_the_full_greedy_when_gains_grow():
    # a 7-node tree where the lazy greedy (stale gains) stops at a worse third node
    G = nx.Graph([(0, 3), (0, 4), (0, 5), (0, 6), (1, 6), (2, 6)])
    full = ps.select_pins(G, 3, c=2.0, lazy=False, swap=False, certify=False)
    lazy = ps.select_pins(G, 3, c=2.0, lazy=True, swap=False, certify=False)
    assert full.sets[:2] == lazy.sets[:2]
    assert lazy.value < full.value
    assert lazy.evaluations < full.evaluations


def test_selection_values_are_the_margins_of_its_sets():
    G = nx.karate_club_graph()
    s = ps.select_pins(G, 3, c=2.0, weight=None, swap=False)
    assert s.method == "greedy" and len(s.sets) == 3 and s.certified.all()
    for S, v in zip(s.sets, s.values):
        m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=list(S), c=2.0, weight=None), method="march")
        assert _close(v, m.value), S
    json.dumps(s.as_dict())


def test_selection_with_a_transmission_delay_against_the_march():
    # tau_r > 0: no eigen-decomposition; candidates bordered from the base's columns and rows
    G = nx.path_graph(5)
    s = ps.select_pins(G, 2, c=2.0, tau_r=0.2, lazy=False, swap=False)
    e = ps.select_pins(G, 2, c=2.0, tau_r=0.2, method="exhaustive")
    for S, v in zip(s.sets + e.sets[-1:], list(s.values) + [e.value]):
        m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=list(S), c=2.0, tau_r=0.2), method="march")
        assert _close(v, m.value), S
    assert s.value <= e.value * (1 + 1e-12)


def test_source_components_are_pinned_first():
    # two source components {3} and {5, 6} feed the cycle 0 -> 1 -> 2 -> 0
    D = nx.DiGraph([(0, 1), (1, 2), (2, 0), (3, 4), (4, 2), (5, 6), (6, 5), (6, 1)])
    s = ps.select_pins(D, 3, c=2.0)
    assert s.forced == 2 and s.sets[0] == (3,) and s.sets[1][1] in (5, 6)
    assert s.values[0] == 0.0                              # (H) still fails after one pin
    assert _close(s.value, math.pi / 4, 1e-12)            # node 3 alone: y' = -c y(t - tau_p)
    assert any("hypothesis (H)" in note for note in s.notes)
    with pytest.raises(ps.PinnedSetError, match="cannot satisfy hypothesis"):
        ps.select_pins(D, 1, c=2.0)
    with pytest.raises(ps.HypothesisViolation, match="2 source components") as info:
        ps.rank_pins(D, c=2.0)
    assert info.value.labels == [[3], [5, 6]]
    e = ps.select_pins(D, 2, c=2.0, method="exhaustive")
    assert e.sets[0] == () and e.values[0] == 0.0 and 3 in e.nodes


def test_ranking_of_a_graph_with_one_source_component():
    D = nx.DiGraph([(0, 1), (1, 2), (2, 0), (0, 3), (3, 4)])   # 3, 4 follow the cycle
    r = ps.rank_pins(D, c=2.0)
    assert set(r.node[:3]) == {0, 1, 2} and r.status[3:] == ("violates_H", "violates_H")
    assert (r.score[3:] == 0).all() and r.certified.all()
    assert any("strongly connected" in note for note in r.notes)


# ---------------------------------------------------------------------- other entry points
def test_evaluate_pins_and_pin_sets():
    G = nx.path_graph(5)
    value, ok = ps.evaluate_pins(G, [0, 4], c=2.0)
    m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=[0, 4], c=2.0), method="march")
    assert ok and _close(value, m.value)
    vals, cert = ps.evaluate_pin_sets(G, [[0, 4], [2]], c=2.0, certify=True)
    assert cert.all() and _close(vals[0], value)
    r = ps.rank_pins(G, c=2.0)
    assert _close(vals[1], r.score[r.node.index(2)])


def test_a_modulus_on_the_circle_over_a_band():
    # pins 0 and 11 of the unweighted karate club are joined by a bridge (effective resistance
    # R = 1): at c = 2 / R the second modulus of c G sits on 1 to rounding at low frequencies,
    # hundreds of sign changes of noise; the margin is still the march's
    G = nx.karate_club_graph()
    vals, ok = ps.evaluate_pin_sets(G, [[0, 11]], c=2.0, weight=None, certify=True)
    m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=[0, 11], c=2.0, weight=None), method="march")
    assert ok[0] and _close(vals[0], m.value)


def test_ranking_record_methods():
    G = nx.star_graph(5)
    r = ps.rank_pins(G, c=1.0)
    assert r.order_by("degree")[0] == 0
    assert r.regret("degree") == pytest.approx(r.score[0] - r.score[r.node.index(0)])
    row = r.row(0)
    assert row["node"] == 0 and row["degree"] == 5.0
    text = r.table(3)
    assert "tau_p^M" in text and len(text.splitlines()) == 5
    json.dumps(r.as_dict())
    assert "PinRanking(" in repr(r)
    with pytest.raises(ps.ParameterError, match="node"):
        r.row(99)
    with pytest.raises(ps.ParameterError, match="column"):
        r.order_by("betweenness")


def test_executors_give_the_same_ranking():
    from concurrent.futures import ThreadPoolExecutor

    G = nx.cycle_graph(5)
    a = ps.rank_pins(G, c=2.0, tau_r=0.1, tau_p=0.4, objective="decay_rate", executor="serial")
    with ThreadPoolExecutor(2) as pool:
        b = ps.rank_pins(G, c=2.0, tau_r=0.1, tau_p=0.4, objective="decay_rate", executor=pool)
    assert np.array_equal(a.score, b.score) and a.node == b.node


def test_many_sets_spread_over_an_executor_give_the_serial_margins(monkeypatch):
    # evaluate_pin_sets hands delay margins to the executor in chunks of MARGIN_CHUNK sets,
    # each swept on the worker's own grid and eigen-decomposition in the caller's order of
    # the nodes: the same numbers, bit for bit, as in this process; repeated and reordered
    # sets are swept once.  Checked against the march for two sets.
    from concurrent.futures import ThreadPoolExecutor

    from pinsym import design

    monkeypatch.setattr(design, "MARGIN_CHUNK", 4)
    G = nx.lollipop_graph(5, 4)
    rng = np.random.default_rng(7)
    sets = [sorted(rng.choice(G.number_of_nodes(), size=3, replace=False).tolist()) for _ in range(14)]
    sets += [sets[0][::-1], sets[1]]
    a, _ = ps.evaluate_pin_sets(G, sets, c=2.0, executor="serial")
    with ThreadPoolExecutor(2) as pool:
        b, _ = ps.evaluate_pin_sets(G, sets, c=2.0, executor=pool)
    assert np.array_equal(a, b)
    assert a[-2] == a[0] and a[-1] == a[1]
    for S, v in zip(sets[:2], a[:2]):
        m = ps.delay_margin(ps.PinnedNetwork.from_graph(G, pinned=S, c=2.0), method="march")
        assert _close(v, m.value)


def test_the_top_down_sweep_of_a_symmetric_network_is_the_full_sweep():
    # undirected: every eigenvalue of G_S(w) = [(j w I + L)^-1]_SS lies in the closed fourth
    # quadrant (checked here at random frequencies of a weighted graph), so a crossing at w
    # has w tau in [pi, 3 pi / 2] and the sweep stops below pi / tau once it has a crossing;
    # the margins are those of the full sweep, bit for bit, on sets of 1-5 nodes
    from pinsym import design

    G = nx.karate_club_graph()
    rng = np.random.default_rng(11)
    L = nx.laplacian_matrix(G, weight="weight").toarray()
    for w in rng.uniform(1e-3, 10, 5):
        S = rng.choice(34, size=4, replace=False)
        g = np.linalg.eigvals(np.linalg.inv(1j * w * np.eye(34) + L)[np.ix_(S, S)])
        assert (g.real >= -1e-12 * abs(g)).all() and (g.imag <= 1e-12 * abs(g)).all()
    for c in (0.5, 4.0):
        net = design._network(G, c, None, None, None)
        top, full = design._Design(net, "delay_margin"), design._Design(net, "delay_margin")
        assert top.modes.symmetric
        full.modes.symmetric = False
        for _ in range(12):
            S = rng.choice(34, size=int(rng.integers(1, 6)), replace=False).tolist()
            assert top.value(S) == full.value(S), (c, S)


def test_plotting_pin_ranking():
    import matplotlib

    matplotlib.use("Agg")
    r = ps.rank_pins(nx.path_graph(5), c=2.0)
    ax = r.plot(against="pagerank")
    assert ax.get_xlabel() == "pagerank" and [t.get_text() for t in ax.texts] == [str(u) for u in r.node[:3]]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("tau_p^M" in s for s in labels) and any("certified" in s for s in labels)
    with pytest.raises(ps.ParameterError, match="against"):
        ps.plotting.pin_ranking(r, against="closeness")


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, error, match", [
    (lambda: ps.rank_pins(nx.path_graph(3)), ps.ParameterError, "c: required"),
    (lambda: ps.rank_pins(nx.path_graph(3), c=0.0), ps.ParameterError, "c: the pinning strength"),
    (lambda: ps.rank_pins(nx.path_graph(3), c=1.0, objective="speed"), ps.ParameterError, "objective"),
    (lambda: ps.rank_pins([[1, -1], [-1, 1]], c=1.0), ps.ParameterError, "net_or_graph"),
    (lambda: ps.select_pins(nx.path_graph(3), 0, c=1.0), ps.ParameterError, "m"),
    (lambda: ps.select_pins(nx.path_graph(3), 4, c=1.0), ps.ParameterError, "at most n = 3"),
    (lambda: ps.select_pins(nx.path_graph(3), 1.5, c=1.0), ps.ParameterError, "m"),
    (lambda: ps.select_pins(nx.path_graph(3), 1, c=1.0, method="annealing"), ps.ParameterError, "method"),
    (lambda: ps.select_pins(nx.path_graph(40), 6, c=1.0, method="exhaustive"), ps.ParameterError, "max_sets"),
    (lambda: ps.select_pins(nx.path_graph(3), 2, c=1.0, start=[7]), ps.PinnedSetError, "node 7"),
    (lambda: ps.select_pins(nx.path_graph(3), 1, c=1.0, start=[0, 1]), ps.ParameterError, "start already pins"),
    (lambda: ps.evaluate_pins(nx.path_graph(3), [], c=1.0), ps.PinnedSetError, "at least one"),
    (lambda: ps.evaluate_pins(nx.path_graph(3), [1, 1], c=1.0), ps.PinnedSetError, "more than once"),
    (lambda: ps.evaluate_pin_sets(nx.path_graph(3), [[0], []], c=1.0), ps.PinnedSetError, "at least one"),
])
def test_bad_input_names_the_parameter(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_start_nodes_are_kept():
    G = nx.path_graph(6)
    s = ps.select_pins(G, 3, c=2.0, start=[0], swap=True)
    assert 0 in s.nodes and s.sets[0] == (0,)


# ---------------------------------------------------------------------- command line
def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "pinsym.cli", *args], capture_output=True, text=True, timeout=600)


def test_cli_suggest_pins_text_and_json():
    p = _cli("analyze", "--graph", "path:6", "--c", "2", "--suggest-pins", "2", "--random", "30")
    assert p.returncode == 0, p.stderr
    assert "suggested pinned set" in p.stdout and "largest degree" in p.stdout and "best of 30 random" in p.stdout
    p = _cli("analyze", "--graph", "path:6", "--c", "2", "--suggest-pins", "2", "--random", "30", "--json")
    out = json.loads(p.stdout)
    e = ps.select_pins(nx.path_graph(6), 2, c=2.0, method="exhaustive")
    assert sorted(out["selected"]) == sorted(e.nodes) and _close(out["value"], e.value) and out["certified"]
    assert out["random"]["best_value"] <= out["value"] * (1 + 1e-12)
    assert [s["value"] for s in out["steps"]][0] == pytest.approx(ps.rank_pins(nx.path_graph(6), c=2.0).score[0])


def test_cli_random_sets_as_good_as_the_selection_are_not_below_it(cli_here):
    # a star's leaves are interchangeable: every random set containing the hub and two leaves
    # ties with the suggested set to rounding, and is not counted as below it
    p = cli_here("analyze", "--graph", "star:12", "--c", "2", "--suggest-pins", "3", "--random", "40", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert _close(out["random"]["best_value"], out["value"])        # a random set ties with it
    assert out["random"]["fraction_below_selection"] < 1.0


def test_cli_suggest_pins_errors(cli_here):
    p = _cli("analyze", "--graph", "path:6", "--c", "2", "--suggest-pins", "9")     # the console script's exit
    assert p.returncode == 2 and "m: at most n = 6" in p.stderr and "Traceback" not in p.stderr
    p = cli_here("analyze", "--graph", "path:6", "--c", "2")
    assert p.returncode == 2 and "--pinned: required" in p.stderr
    p = cli_here("analyze", "--graph", "path:6", "--c", "2", "--suggest-pins", "2", "--random", "-1")
    assert p.returncode == 2 and "--random" in p.stderr
