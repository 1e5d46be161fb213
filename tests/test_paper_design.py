"""pinsym.paper.design (notebook 08) against references it does not compute itself.

Oracles and tolerances:

* every value a function of the module reports for a pinned set -- a rule's score, a baseline, the exhaustive
  best -- against :func:`pinsym.delay_margin` with ``method="march"`` on that pinned network
  built from scratch (the certified root count marched in ``tau_p``, no frequency sweep):
  1e-9 relative, both solve ``Delta(j omega) v = 0`` to rounding;
* the exhaustive search against :func:`pinsym.select_pins` ``(method="exhaustive")``, the
  library's own enumeration: the same best sets and values (1e-12 relative, the same sweep);
* orderings that must hold whatever the numbers: greedy <= exhaustive and best random <=
  exhaustive at every size searched exhaustively (with a 1e-9 relative slack for rounding),
  regrets >= 0;
* the random baseline against its own draws redone with :func:`numpy.random.default_rng` and
  evaluated set by set;
* Proposition 4: the ``small_c`` column against :func:`pinsym.small_c_coefficients` of each
  single-pin network (1e-10), the first order against its closed form ``c psi_i / (1 + tau_r
  psi^T A 1)`` (``psi_i = 1/n`` on an undirected graph; 1e-12), Spearman's correlation against
  :func:`scipy.stats.spearmanr`;
* bad arguments raise :class:`pinsym.ParameterError` or :class:`pinsym.PinnedSetError` whose
  message starts with the parameter's name.

The graphs are small and without symmetries (a symmetric pair of nodes has equal margins up to
rounding, so its order in a ranking would be rounding's), and their pinning strengths avoid
``c = 2 / R`` for the effective resistance ``R`` of a pinned pair (``c = 2`` on a tree: there
the sweep's second modulus sits on ``1 / c`` at low frequency, which is slow).
"""

import math

import networkx as nx
import numpy as np
import pytest
from scipy.stats import spearmanr

import pinsym as ps
from pinsym.errors import ParameterError, PinnedSetError
from pinsym.paper import design as pd


def tree():
    """A path 0-1-2-3-4-5 with a leaf 6 on node 2: no automorphism, node 2 the one hub."""
    G = nx.path_graph(6)
    G.add_edge(2, 6)
    return G


T = tree()


def march(G, pinned, c, weight="weight", **kw):
    """The exact delay margin of ``G`` with ``pinned``, from scratch (no sweep)."""
    net = ps.PinnedNetwork.from_graph(G, pinned=list(pinned), c=c, weight=weight, **kw)
    return ps.delay_margin(net, method="march").value


@pytest.fixture(scope="module")
def ranking():
    return ps.rank_pins(T, c=1.0, certify=False, bounds=True)


# ------------------------------------------------------------------------------ rules
def test_rule_regret_against_margins_from_scratch(ranking):
    exact = {u: march(T, [u], 1.0) for u in T}
    best = max(exact, key=exact.get)
    hub = pd.rule_regret(ranking, "degree")
    assert hub.nodes == (2,) and hub.best_node == best == 2 and hub.regret == 0.0
    prop1 = pd.rule_regret(ranking, "tau_p_star")            # the leaves tie: the rule scores their mean
    assert prop1.nodes == (0, 5, 6)
    mean = np.mean([exact[u] for u in (0, 5, 6)])
    assert prop1.score == pytest.approx(mean, rel=1e-9)
    assert prop1.regret == pytest.approx(exact[best] - mean, rel=1e-9)
    assert prop1.relative == pytest.approx((exact[best] - mean) / exact[best], rel=1e-9)
    # from the margins from scratch, rounded to 9 digits: the leaves 0, 5, 6 (equivalent nodes)
    # rank as ties, as the theory has them, whatever their last digits
    ref = spearmanr([float(f"{exact[u]:.9g}") for u in ranking.node], ranking.tau_p_star).statistic
    assert prop1.spearman == pytest.approx(ref, abs=1e-12)
    for col in pd.RULE_COLUMNS:
        assert pd.rule_regret(ranking, col).regret >= 0


def test_rule_regret_bad_input(ranking):
    with pytest.raises(ParameterError, match="^column"):
        pd.rule_regret(ranking, "betweenness")
    with pytest.raises(ParameterError, match="^ranking"):
        pd.rule_regret(ranking.as_dict(), "degree")
    no_bounds = ps.rank_pins(T, c=1.0, certify=False, bounds=False)
    with pytest.raises(ParameterError, match="^column: 'tau_p_M' has no finite value"):
        pd.rule_regret(no_bounds, "tau_p_M")


def test_regret_table_names_networks_and_ties(ranking):
    text = pd.regret_table({"tree": [pd.rule_regret(ranking, c) for c in ("degree", "tau_p_star")]})
    lines = text.splitlines()
    assert lines[0].startswith("network | rule") and len(lines) == 3
    assert "tree" in lines[1] and "| 0, 5, 6 " in lines[2]
    with pytest.raises(ParameterError, match="^studies"):
        pd.regret_table([pd.rule_regret(ranking, "degree")])
    with pytest.raises(ParameterError, match="^studies"):
        pd.regret_table({"tree": [1.0]})


# ------------------------------------------------------------------------- single pins
def test_single_pin_study_certifies_what_it_reports():
    s = pd.single_pin_study(T, c=1.0, top=2, rules=("degree", "tau_p_star"), name="tree")
    r = s.ranking
    assert s.certified_nodes == tuple(r.node[:2]) + (0,)        # the top rows, then the leaves' first
    rows = [r.node.index(u) for u in s.certified_nodes]
    assert r.certified[rows].all() and r.certified.sum() == len(rows)
    np.testing.assert_allclose(r.score, r.tau_p_M, rtol=1e-9)   # tau_r = 0: Prop. single_pin_thm1 is exact
    assert s.regret("tau_p_star").nodes == (0, 5, 6)
    assert "tree" in s.table(3) and r.table(3).splitlines()[2].split()[1] == "2"
    with pytest.raises(ParameterError, match="^column"):
        s.regret("pagerank")


@pytest.mark.parametrize("kwargs, match", [({"top": 0}, "^top"), ({"rules": ("closeness",)}, "^rules"),
                                           ({"rules": ()}, "^rules"), ({"c": -1.0}, "^c")])
def test_single_pin_study_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        pd.single_pin_study(T, **{"c": 1.0, **kwargs})


def test_certify_rows():
    r = ps.rank_pins(T, c=1.0, certify=False, bounds=False)
    assert not r.certified.any()
    got = pd.certify_rows(r, T, [3, 2])
    assert got.certified.tolist() == [u in (2, 3) for u in r.node]
    np.testing.assert_array_equal(got.score, r.score)
    with pytest.raises(PinnedSetError, match="^nodes"):
        pd.certify_rows(r, T, [7])
    with pytest.raises(ParameterError, match="^ranking"):
        pd.certify_rows(None, T, [2])


def test_regret_curve_equals_one_ranking_per_c():
    cs = [0.7, 3.0]
    rc = pd.regret_curve(T, cs, rules=("degree", "tau_p_star"))
    for i, c in enumerate(cs):
        r = ps.rank_pins(T, c=c, certify=False, bounds=False)
        x = pd.rule_regret(r, "tau_p_star")
        assert rc.best_node[i] == r.node[0] and rc.best[i] == pytest.approx(r.score[0], rel=1e-12)
        assert rc.picks["tau_p_star"][i] == x.nodes
        assert rc.relative["tau_p_star"][i] == pytest.approx(x.relative, rel=1e-12)
    assert rc.groups() == [("degree",), ("tau_p_star",)] and rc.tau_r == 0.0
    assert len(rc.table().splitlines()) == 1 + len(cs)


@pytest.mark.parametrize("cs, rules, match", [([], ("degree",), "^cs"), ([1.0, -2.0], ("degree",), "^cs"),
                                              (3.0, ("degree",), "^cs"), ([1.0], ("tau_p_M",), "^rules")])
def test_regret_curve_bad_input(cs, rules, match):
    with pytest.raises(ParameterError, match=match):
        pd.regret_curve(T, cs, rules=rules)


# ----------------------------------------------------------------------------- baselines
def test_top_degree_sets_follow_networkx_degrees():
    G = nx.Graph()
    G.add_weighted_edges_from([(0, 1, 5.0), (1, 2, 1.0), (2, 3, 1.0), (3, 0, 1.0), (2, 4, 1.0)])
    for weight in (None, "weight"):
        deg = dict(G.degree(weight=weight))
        ref = sorted(G, key=lambda u: (-deg[u], u))
        assert pd.top_degree_sets(G, [1, 3, 5], weight=weight) == (tuple(ref[:1]), tuple(ref[:3]), tuple(ref))
    assert pd.top_degree_sets(G, [2], weight=None) == ((2, 0),)          # 2 has degree 3; 0, 1, 3 tie: order
    assert pd.top_degree_sets(G, [2], weight="weight") == ((0, 1),)      # 6 and 6: node order
    with pytest.raises(ParameterError, match="^ms"):
        pd.top_degree_sets(G, [0])
    with pytest.raises(ParameterError, match="^ms"):
        pd.top_degree_sets(G, [6])
    with pytest.raises(ParameterError, match="^net_or_graph"):
        pd.top_degree_sets(np.eye(3), [1])


def test_random_sets_are_seeded_and_distinct():
    nodes = list("abcdefg")
    a = pd.random_sets(nodes, 3, 50, 7)
    assert a == pd.random_sets(nodes, 3, 50, np.random.default_rng(7))
    assert len(a) == 50 and all(len(set(s)) == 3 and list(s) == sorted(s, key=nodes.index) for s in a)
    rng = np.random.default_rng(1)
    first, second = pd.random_sets(nodes, 2, 5, rng), pd.random_sets(nodes, 2, 5, rng)
    assert first != second                                # the generator advances
    assert {u for s in pd.random_sets(nodes, 1, 200, 0) for u in s} == set(nodes)


@pytest.mark.parametrize("args, match", [((list("abc"), 0, 5, 0), "^m"), ((list("abc"), 4, 5, 0), "^m"),
                                         ((list("abc"), 2, 0, 0), "^count"), ((list("abc"), 2, 5, -1), "^rng"),
                                         ((list("abc"), 2, 5, "seed"), "^rng"), ((list("aab"), 1, 5, 0), "^nodes")])
def test_random_sets_bad_input(args, match):
    with pytest.raises(ParameterError, match=match):
        pd.random_sets(*args)


# ---------------------------------------------------------------------------- comparison
C = 1.5          # not 2 / R for any pair of the tree (R = 1 for every edge)


@pytest.fixture(scope="module")
def comparison():
    return pd.compare_selections(T, 3, c=C, n_random=25, seed=3, exhaustive_max=3)


def test_comparison_orderings_hold(comparison):
    s = comparison
    ex = s.exhaustive
    slack = 1e-9 * ex
    for name in ("greedy", "lazy greedy", "greedy + exchanges", "degree", "best random", "median random"):
        assert (s.values(name) <= ex + slack).all(), (name, s.values(name), ex)
    # the exchanges start from the greedy's set (or better) and only ever raise the margin
    assert (s.values("greedy + exchanges") >= s.greedy.values - slack).all()
    assert s.greedy.values[0] == pytest.approx(ex[0], rel=1e-12)        # one node: the greedy is exact
    assert (s.random_median <= s.random_best).all()
    assert (s.greedy_gap >= -slack).all() and s.exhaustive_counts.tolist() == [7, 21, 35]
    assert s.greedy_certified.all() and s.lazy_certified.all() and s.exhaustive_certified.all()
    assert s.degree_certified.all() and s.random_certified.all() and s.exchanged_certified.all()


def test_exhaustive_equals_select_pins_and_margins_from_scratch(comparison):
    s = comparison
    lib = ps.select_pins(T, 3, c=C, method="exhaustive", certify=False)
    assert s.exhaustive_sets == lib.sets
    np.testing.assert_allclose(s.exhaustive, lib.values, rtol=1e-12)
    for S, v in zip(s.exhaustive_sets, s.exhaustive):
        assert v == pytest.approx(march(T, S, C), rel=1e-9)


def test_baselines_equal_margins_from_scratch(comparison):
    s = comparison
    deg = dict(T.degree())
    for m, S, v in zip(s.ms, s.degree_sets, s.degree):
        assert S == tuple(sorted(T, key=lambda u: (-deg[u], u))[:m])
        assert v == pytest.approx(march(T, S, C), rel=1e-9)
    for S, v in zip(s.random_sets, s.random_best):
        assert v == pytest.approx(march(T, S, C), rel=1e-9)
    for S, v in zip(s.greedy.sets, s.greedy.values):
        assert v == pytest.approx(march(T, S, C), rel=1e-9)
    # the library's default selection, size by size: select_pins itself, and the march
    for m, x in zip(s.ms, s.exchanged):
        lib = ps.select_pins(T, int(m), c=C, certify=False)
        assert x.nodes == lib.nodes and x.final_value == lib.final_value
        assert x.final_value == pytest.approx(march(T, x.nodes, C), rel=1e-9)


def test_random_baseline_is_its_draws(comparison):
    s = comparison
    rng = np.random.default_rng(3)                        # the same draws, size by size
    for i, m in enumerate(s.ms):
        draws = pd.random_sets(list(T), int(m), 25, rng)
        vals, _ = ps.evaluate_pin_sets(T, draws, c=C)
        np.testing.assert_allclose(s.random_values[i], vals, rtol=1e-12)
        assert s.random_best[i] == pytest.approx(vals.max(), rel=1e-12)
        assert s.random_median[i] == pytest.approx(np.median(vals), rel=1e-12)
        assert s.random_distinct[i] == len(set(draws))


def test_comparison_tables_and_record(comparison):
    s = comparison
    assert [c.strip() for c in s.table().splitlines()[0].split(" | ")] == ["m"] + list(s.METHODS)
    assert len(s.sets_table().splitlines()) == 1 + len(s.ms)
    rec = s.record("tree, ")
    assert rec["tree, m = 1: exhaustive"] == pytest.approx(s.exhaustive[0])
    assert rec["tree, m = 3: greedy set"] == "{" + ", ".join(map(str, s.greedy.sets[2])) + "}"
    assert all(isinstance(v, (float, str)) for v in rec.values())
    with pytest.raises(ParameterError, match="^method"):
        s.values("annealing")


def test_comparison_beyond_the_exhaustive_sizes():
    s = pd.compare_selections(T, 2, c=C, n_random=5, exhaustive_max=1, certify=False)
    assert np.isnan(s.exhaustive[1]) and s.exhaustive_sets == ((2,),) and s.sets("exhaustive")[1] == ()
    assert np.isnan(s.greedy_gap[1]) and not s.exhaustive_certified.any()
    assert s.random_best[1] == pytest.approx(max(march(T, S, C) for S in [s.random_sets[1]]), rel=1e-9)


def test_comparison_speaks_the_graphs_labels():
    # the per-size selections run on the network's plain data (indices) and come back in labels
    L = nx.relabel_nodes(T, {u: f"n{u}" for u in T})
    s = pd.compare_selections(L, 2, c=C, n_random=5, exhaustive_max=1, certify=False)
    lib = ps.select_pins(L, 2, c=C, certify=False)
    assert s.exchanged[-1].nodes == lib.nodes and all(u.startswith("n") for u in s.sets("greedy + exchanges")[1])
    assert [(a, b) for a, b, _ in s.exchanged[-1].swaps] == [(a, b) for a, b, _ in lib.swaps]


@pytest.mark.parametrize("kwargs, error, match", [
    ({"m_max": 0}, ParameterError, "^m_max"),
    ({"m_max": 8}, ParameterError, "^m_max"),
    ({"exhaustive_max": 3}, ParameterError, "^exhaustive_max"),
    ({"exhaustive_max": 2, "max_sets": 20}, ParameterError, "^exhaustive_max"),
    ({"n_random": 0}, ParameterError, "^n_random"),
    ({"seed": -1}, ParameterError, "^seed"),
    ({"objective": "speed"}, ParameterError, "^objective"),
    ({"c": None}, ParameterError, "^c"),
])
def test_compare_selections_bad_input(kwargs, error, match):
    args = {"m_max": 2, "c": C, "n_random": 5, **kwargs}
    with pytest.raises(error, match=match):
        pd.compare_selections(T, args.pop("m_max"), **args)


def test_compare_selections_needs_every_source_component():
    D = nx.DiGraph([(0, 1), (2, 1), (1, 3)])              # two source components: {0} and {2}
    with pytest.raises(PinnedSetError, match="^m_max"):
        pd.compare_selections(D, 1, c=1.0, n_random=5, exhaustive_max=1)


# ---------------------------------------------------------------------------- Proposition 4
SMALL = {"c": 0.05, "tau_r": 0.1, "tau_p": 0.1}


def test_small_c_against_small_c_coefficients():
    s = pd.small_c_comparison(T, **SMALL, top=3)
    r = s.ranking
    assert r.objective == "decay_rate" and r.certified.all()
    for u, pred, first in zip(r.node, r.small_c, s.first_order):
        l1, l2 = ps.small_c_coefficients(ps.PinnedNetwork.from_graph(T, pinned=[u], **SMALL))
        assert pred == pytest.approx(-(l1 * SMALL["c"] + l2 * SMALL["c"] ** 2), rel=1e-10)
        assert first == pytest.approx(-l1 * SMALL["c"], rel=1e-10)
    n, dbar = T.number_of_nodes(), 2 * T.number_of_edges() / T.number_of_nodes()
    np.testing.assert_allclose(s.first_order, SMALL["c"] / (n * (1 + SMALL["tau_r"] * dbar)), rtol=1e-12)
    assert s.first_order_spread < pd.SPREAD_ZERO
    root = ps.dominant_root(ps.PinnedNetwork.from_graph(T, pinned=[r.node[0]], **SMALL))
    assert r.score[0] == pytest.approx(-root.value.real, rel=1e-9)
    assert s.spearman == pytest.approx(spearmanr(r.score, r.small_c).statistic, abs=1e-12)
    pred_order = sorted(range(len(r)), key=lambda i: -r.small_c[i])
    assert s.predicted_top == tuple(r.node[i] for i in pred_order[:3]) and s.exact_top == r.node[:3]
    assert s.overlap == len(set(s.predicted_top) & set(s.exact_top))
    assert s.same_first == (s.predicted_top[0] == s.exact_top[0])
    assert s.max_relative_error == pytest.approx(np.max(np.abs(r.small_c - r.score) / r.score), rel=1e-12)
    assert "overlap" in s.summary() and "< 1e-12" in s.summary()


def test_small_c_first_order_on_a_digraph():
    D = nx.DiGraph([(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)])   # strongly connected: psi is not uniform
    s = pd.small_c_comparison(D, **SMALL, top=2)
    for u, first in zip(s.ranking.node, s.first_order):
        l1, _ = ps.small_c_coefficients(ps.PinnedNetwork.from_graph(D, pinned=[u], **SMALL))
        assert first == pytest.approx(-l1 * SMALL["c"], rel=1e-10)
    assert s.first_order_spread > 0.1


def test_small_c_bad_input():
    with pytest.raises(ParameterError, match="^top"):
        pd.small_c_comparison(T, **SMALL, top=8)
    with pytest.raises(ParameterError, match="^net_or_graph"):
        pd.small_c_comparison(nx.DiGraph([(0, 1), (1, 2)]), **SMALL, top=1)
    with pytest.raises(ParameterError, match="^c"):
        pd.small_c_comparison(T, tau_r=0.1)


# ---------------------------------------------------------------------------- drawing
def test_draw_pinned_sets(ranking):
    import matplotlib.pyplot as plt

    _, ax = plt.subplots()
    pd.draw_pinned_sets(T, ranking, {"a": (2,), "b": (1, 4)}, ax)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["a", "b"]
    assert sorted(t.get_text() for t in ax.texts) == sorted(map(str, T))
    with pytest.raises(ParameterError, match="^sets"):
        pd.draw_pinned_sets(T, ranking, {"a": (9,)}, ax)
    with pytest.raises(ParameterError, match="^sets"):
        pd.draw_pinned_sets(T, ranking, {str(k): (k,) for k in range(5)}, ax)
    with pytest.raises(ParameterError, match="^ranking"):
        pd.draw_pinned_sets(T, None, {}, ax)
    assert math.isfinite(ranking.score[0])
