"""pinsym.paper.ensembles (notebook 09) against references it does not compute itself.

Oracles and tolerances:

* every rate an ensemble reports against :func:`pinsym.dominant_root` of the draw's network
  built from scratch -- ``networkx.gnp_random_graph(n, p, seed)`` and the first ``m`` nodes of
  ``numpy.random.default_rng(pin_seed).permutation(n)`` -- with the engine's kept results
  forgotten first (:func:`pinsym.spectrum.cache_clear`): 1e-10 relative (one algorithm, the
  same network: equal to rounding);
* an exact root: every node pinned, ``tau_r = 0``, the dominant root is
  ``W_0(-c tau_p) / tau_p`` (the zero Laplacian mode, DESIGN.md's decoupled oracle): 1e-12;
* Proposition 4's coefficients against their closed forms on an undirected graph:
  ``lambda^1 = -(m/n) / (1 + tau_r dbar)`` (eq. lambda11, ``psi_i = 1/n``) to 1e-12, and at
  ``tau_r = 0`` ``lambda^2 = delta^T L^+ delta / n - tau_p (m/n)**2`` (``delta`` the pinned
  indicator, ``L^+`` from :func:`numpy.linalg.pinv`) to 1e-10;
* the pairing: a denser graph from a draw's seed contains the sparser one (networkx edge
  sets), larger pinned sets contain smaller ones;
* the fractions and the different-draw comparisons recomputed from the raw arrays with plain
  loops; the executor: serial and ``ThreadPoolExecutor(2)`` give identical arrays;
* bad arguments raise :class:`pinsym.ParameterError` whose message starts with the parameter's name.
"""

from concurrent.futures import ThreadPoolExecutor

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

import pinsym as ps
from pinsym.errors import ParameterError
from pinsym.paper import ensembles as pe

N = 12
PLAN = {"base": {"m": 4, "tau_r": 0.1, "mean_degree": 4.0}, "pinned": (2, 4), "tau_r": (0.0, 0.1),
        "mean_degree": (4.0, 6.0), "size": 6, "seed": 1}


def scratch(n, d, graph_seed, pin_seed, m, c, tau_r, tau_p):
    """The draw's network from networkx and numpy alone, and its graph."""
    G = nx.gnp_random_graph(n, d / (n - 1), seed=graph_seed)
    assert nx.is_connected(G)
    pinned = sorted(int(i) for i in np.random.default_rng(pin_seed).permutation(n)[:m])
    return ps.PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p, nodelist=range(n)), G


@pytest.fixture(scope="module")
def ens():
    ps.spectrum.cache_clear()
    return pe.prop4_ensembles(N, **PLAN, executor="serial")


# ------------------------------------------------------------------------------ one draw
def test_draw_rate_against_a_network_from_scratch():
    draw = pe.Draw(n=10, p=0.4, graph_seed=3, pin_seed=5, m=3, c=0.1, tau_r=0.2, tau_p=0.1)
    got = pe.draw_rate(draw)
    ps.spectrum.cache_clear()
    net, G = scratch(10, 0.4 * 9, 3, 5, 3, 0.1, 0.2, 0.1)
    root = ps.dominant_root(net)
    assert got.certified and root.certified and got.graph_seed == 3
    assert got.re == pytest.approx(root.value.real, rel=1e-10)
    assert got.im == pytest.approx(abs(root.value.imag), abs=1e-12)
    dbar = 2 * G.number_of_edges() / 10
    assert got.mean_degree == dbar
    assert got.lambda1 == pytest.approx(-(3 / 10) / (1 + 0.2 * dbar), rel=1e-12)   # eq. lambda11, psi_i = 1/n


def test_draw_rate_second_order_at_tau_r_zero():
    net, G = scratch(10, 3.6, 3, 5, 3, 0.1, 0.0, 0.25)
    got = pe.draw_rate(pe.Draw(10, 0.4, 3, 5, 3, 0.1, 0.0, 0.25))
    L = nx.laplacian_matrix(G, nodelist=range(10)).toarray().astype(float)
    delta = np.zeros(10)
    delta[list(net.pinned)] = 1.0
    ref = delta @ np.linalg.pinv(L) @ delta / 10 - 0.25 * (3 / 10) ** 2
    assert got.lambda2 == pytest.approx(ref, rel=1e-10)


def test_draw_rate_every_node_pinned_is_lambert_w():
    c, tau_p = 0.3, 0.5
    got = pe.draw_rate(pe.Draw(8, 0.5, 0, 0, 8, c, 0.0, tau_p))
    ref = lambertw(-c * tau_p, 0).real / tau_p          # the zero mode: lam = W_0(-c tau_p) / tau_p
    assert got.certified and got.re == pytest.approx(ref, rel=1e-12)


def test_a_plain_tuple_is_a_draw():
    t = (10, 0.4, 3, 5, 3, 0.1, 0.2, 0.1)
    assert pe.draw_rate(t) == pe.draw_rate(pe.Draw(*t))


def test_nested_seeds_give_connected_nested_graphs():
    seeds = pe.nested_seeds(20, 3.0, 4, seed=2)
    for k, s in enumerate(seeds):
        assert s >= pe.SEED_STRIDE * (4 * 2 + k)
        sparse = nx.gnp_random_graph(20, 3.0 / 19, seed=s)
        dense = nx.gnp_random_graph(20, 6.0 / 19, seed=s)
        assert nx.is_connected(sparse) and set(sparse.edges) <= set(dense.edges)
        # the first connected draw: every seed scanned before it is disconnected
        assert all(not nx.is_connected(nx.gnp_random_graph(20, 3.0 / 19, seed=t))
                   for t in range(pe.SEED_STRIDE * (4 * 2 + k), s))


# ------------------------------------------------------------------------------ the plan
def test_every_rate_is_the_root_of_its_draw_from_scratch(ens):
    seeds = pe.nested_seeds(N, 4.0, PLAN["size"], seed=PLAN["seed"])
    assert ens.points == 5 and ens.roots == 5 * PLAN["size"] and ens.all_certified
    ps.spectrum.cache_clear()
    for s in ens.sweeps.values():
        assert s.paired_graphs and (s.graph_seed == np.array(seeds)[None, :]).all()
        for i, v in enumerate(s.values):
            at = dict(s.fixed, **{s.parameter: v})
            for k in range(s.size):
                net, G = scratch(N, at["mean_degree"], seeds[k], int(ens.pin_seed[k]), int(at["m"]), 0.1,
                                 at["tau_r"], 0.1)
                root = ps.dominant_root(net)
                assert s.rate[i, k] == pytest.approx(-root.value.real, rel=1e-10), (s.name, i, k)
                dbar = 2 * G.number_of_edges() / N
                assert s.mean_degree[i, k] == dbar
                ref = 0.1 * at["m"] / (N * (1 + at["tau_r"] * dbar))          # eq. approxc1
                assert s.first_order[i, k] == pytest.approx(ref, rel=1e-12)


def test_the_draws_are_paired(ens):
    seeds = pe.nested_seeds(N, 4.0, PLAN["size"], seed=PLAN["seed"])
    for k, s in enumerate(seeds):
        small = np.random.default_rng(int(ens.pin_seed[k])).permutation(N)[:2]
        large = np.random.default_rng(int(ens.pin_seed[k])).permutation(N)[:4]
        assert set(small) <= set(large)
        sparse, dense = (nx.gnp_random_graph(N, d / (N - 1), seed=s) for d in (4.0, 6.0))
        assert set(sparse.edges) <= set(dense.edges) and dense.number_of_edges() > sparse.number_of_edges()
    m, t = ens.sweeps["m"], ens.sweeps["tau_r"]
    np.testing.assert_array_equal(m.rate[1], t.rate[1])   # the base point, in both sweeps
    np.testing.assert_array_equal(m.rate[1], ens.sweeps["mean_degree, tau_r = 0.1"].rate[0])
    np.testing.assert_array_equal(t.rate[0], ens.sweeps["mean_degree, tau_r = 0"].rate[0])


def test_fractions_from_the_raw_arrays(ens):
    for x in ens.claims:
        s = ens.sweeps[x.sweep]
        y = s.rate
        as_claimed = [all(x.sign * (y[i + 1, k] - y[i, k]) > 0 for i in range(len(s.values) - 1))
                      for k in range(s.size)]
        reversed_ = [all(x.sign * (y[i + 1, k] - y[i, k]) < 0 for i in range(len(s.values) - 1))
                     for k in range(s.size)]
        assert x.paired == np.mean(as_claimed) and x.reversed == np.mean(reversed_)
        pairs = [x.sign * (y[1, l] - y[0, k]) > 0 for k in range(s.size) for l in range(s.size) if k != l]
        assert x.different_draws[0] == pytest.approx(np.mean(pairs), abs=1e-15)
        np.testing.assert_array_equal(x.median, np.median(y, axis=1))
        lo, hi = s.band()
        assert (lo <= x.median).all() and (x.median <= hi).all()
    # at tau_r = 0 the first order c m / n is the same for every graph: no change, either way
    flat = ens.claim("mean_degree, tau_r = 0")
    np.testing.assert_allclose(ens.sweeps[flat.sweep].first_order, 0.1 * 4 / N, rtol=1e-12)
    assert flat.first_order == 0.0 and ens.sweeps[flat.sweep].paired_fraction(+1, "first_order") == 0.0


def test_ties_within_the_tolerance_are_no_change():
    ones = np.ones((2, 2))
    s = pe.EnsembleSweep(name="m", parameter="m", values=np.array([1.0, 2.0]), fixed={},
                         rate=np.array([[1.0, 1.0], [1.0 + 1e-12, 2.0]]), imag=0 * ones, certified=ones > 0,
                         mean_degree=ones, first_order=ones, second_order=ones, graph_seed=np.zeros((2, 2), int))
    assert s.paired_fraction(+1) == 0.5 and s.paired_fraction(-1) == 0.0
    np.testing.assert_array_equal(s.different_draws(+1), [0.5])   # (k, l) = (0, 1): 2 > 1; (1, 0): 1 + 1e-12 = 1


def test_mean_degree_sweeps_at_chosen_delays(ens):
    # one mean-degree sweep, at a delay of its own: its points are new, the others are the plan's
    one = pe.prop4_ensembles(N, **dict(PLAN, degree_tau_r=(0.05,)), executor="serial")
    assert list(one.sweeps) == ["m", "tau_r", "mean_degree, tau_r = 0.05"] and one.points == 5
    assert [x.claim for x in one.claims][-1] == "smaller mean degree, tau_r = 0.05"
    for name in ("m", "tau_r"):
        np.testing.assert_array_equal(one.sweeps[name].rate, ens.sweeps[name].rate)
    only_zero = pe.prop4_ensembles(N, **dict(PLAN, degree_tau_r=(0.0,)), executor="serial")
    assert only_zero.points == 4 and list(only_zero.sweeps)[-1] == "mean_degree, tau_r = 0"
    np.testing.assert_array_equal(only_zero.sweeps["mean_degree, tau_r = 0"].rate,
                                  ens.sweeps["mean_degree, tau_r = 0"].rate)


def test_executors_give_identical_arrays(ens):
    ps.spectrum.cache_clear()                       # or the second run reads the first's kept roots
    with ThreadPoolExecutor(2) as pool:
        other = pe.prop4_ensembles(N, **PLAN, executor=pool)
    for name, s in ens.sweeps.items():
        o = other.sweeps[name]
        for field in ("rate", "imag", "certified", "mean_degree", "first_order", "second_order", "graph_seed"):
            np.testing.assert_array_equal(getattr(s, field), getattr(o, field), err_msg=f"{name}.{field}")
    assert ens.record() == other.record()


def test_record_table_and_plots(ens):
    import matplotlib.pyplot as plt

    rec = ens.record("e: ")
    assert rec["e: draws per point"] == PLAN["size"] and rec["e: all certified"] is True
    assert rec["e: more pinned nodes: paired fraction"] == ens.claim("m").paired
    assert "e: median decay rate, m = 4, tau_r = 0.1, mean degree = 4" in rec
    assert len([k for k in rec if k.startswith("e: median decay rate")]) == ens.points
    err = np.abs(ens.relative_errors("second_order"))
    assert err.size == ens.roots and rec["e: 2nd order: max |relative error|"] == err.max()
    table = ens.table()
    assert all(x.claim in table for x in ens.claims) and "reversed" in table
    fig, axes = plt.subplots(1, 2)
    ens.plot("tau_r", axes[0])
    assert len(axes[0].lines) == 3 and len(axes[0].collections) == 1     # median, 1st, 2nd order; the band
    ens.plot_changes(axes[1])
    labels = [t.get_text().split("\n")[0] for t in axes[1].get_yticklabels()]
    assert labels == [x.claim.replace("tau_r", r"$\tau_r$") for x in ens.claims]
    assert "Prop4Ensembles(" in repr(ens) and len(repr(ens)) < 6000


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kwargs, match", [
    ({"n": 2}, "^n"), ({"c": 0.0}, "^c"), ({"tau_p": -1.0}, "^tau_p"), ({"size": 1}, "^size"), ({"seed": -1}, "^seed"),
    ({"pinned": (4, 2)}, "^pinned"), ({"pinned": (2, 40)}, "^pinned"), ({"pinned": (1.5, 2)}, "^pinned"),
    ({"tau_r": (0.1,)}, "^tau_r"), ({"tau_r": (-0.1, 0.1)}, "^tau_r"), ({"tau_r": "0.1"}, "^tau_r"),
    ({"mean_degree": (4.0, 40.0)}, "^mean_degree"), ({"mean_degree": (0.01, 4.0)}, "^mean_degree"),
    ({"base": {"m": 4, "tau_r": 0.1}}, "^base"), ({"base": {"f": 1.5, "tau_r": 0.1, "mean_degree": 4.0}}, "^base"),
    ({"base": {"m": 40, "tau_r": 0.1, "mean_degree": 4.0}}, "^base"), ({"base": [4, 0.1, 4.0]}, "^base"),
    ({"executor": "threads"}, "^executor"), ({"degree_tau_r": ()}, "^degree_tau_r"),
    ({"degree_tau_r": (0.1, 0.0)}, "^degree_tau_r"), ({"degree_tau_r": (-0.1,)}, "^degree_tau_r"),
])
def test_prop4_ensembles_bad_input(kwargs, match):
    args = {"n": N, **PLAN, **kwargs}
    with pytest.raises(ParameterError, match=match):
        pe.prop4_ensembles(args.pop("n"), **args)


def test_bad_input_of_the_helpers(ens):
    with pytest.raises(ParameterError, match="^mean_degree"):
        pe.nested_seeds(40, 0.5, 2)
    with pytest.raises(ParameterError, match="^sweep"):
        ens.plot("f")
    with pytest.raises(ParameterError, match="^sweep"):
        ens.claim("f")
    with pytest.raises(ParameterError, match="^what"):
        ens.sweeps["m"].median("error")
    with pytest.raises(ParameterError, match="^what"):
        ens.relative_errors("rate")
    with pytest.raises(ParameterError, match="^sign"):
        ens.sweeps["m"].paired_fraction(2)
    with pytest.raises(ParameterError, match="^n"):
        pe.draw_rate(pe.Draw(0, 0.5, 0, 0, 0, 0.1, 0.0, 0.1))
