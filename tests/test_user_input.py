"""A user's own input: graph files, weights, labels, limits, results that print short.

Each case is one a new user ran into: input lost or misread without a word, a traceback where a
named error belongs, indices where the user gave labels, a limit found only after the memory
was spent.  The command line is run as a user runs it, through ``subprocess`` (exit codes and
stderr), and the library through its public functions."""

import json
import math
import subprocess
import sys
import time

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym.errors import GraphFormatError, HypothesisViolation, LaplacianError, ParameterError, PinnedSetError


def cli(*argv, timeout=120):
    """``pinsym ...`` in a fresh interpreter: (exit code, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "pinsym.cli", *argv], capture_output=True, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------ edge lists
@pytest.mark.parametrize("text, line, why", [
    ("0 1\n1 2\n3\n2 0\n", 3, "got 1 field"),                        # one token: once dropped silently
    ("0 1\n1 2 x\n", 2, "the weight 'x' is not a number"),
    ("0 1\n1 2 1 7\n", 2, "got 4 fields"),
    ("0 1\n1 1\n", 2, "a self-loop"),
    ("0 1\n1 2 -3\n", 2, "finite number >= 0"),
    ("0 1\n1 2 nan\n", 2, "finite number >= 0"),
    ("0 1\n1 2 {'weight': 'heavy'}\n", 2, "is not a real number"),
    ("0 1\n1 2 {'weight': \n", 2, "is not a number"),
])
def test_a_malformed_line_is_named_with_file_line_and_content(tmp_path, text, line, why):
    path = write(tmp_path, "g.txt", text)
    with pytest.raises(GraphFormatError) as exc:
        ps.read_edgelist(path)
    msg = str(exc.value)
    assert f"{path}, line {line}:" in msg and why in msg
    bad = text.splitlines()[line - 1].strip()
    assert repr(bad) in msg


def test_a_comma_line_in_a_whitespace_file_is_refused(tmp_path):
    path = write(tmp_path, "g.txt", "0 1\n2,3\n")
    with pytest.raises(GraphFormatError, match=r"line 2: .*got 1 field: '2,3'"):
        ps.read_edgelist(path)
    G = ps.read_edgelist(write(tmp_path, "c.csv", "0,1\n2,3\n1,2,2.5\n"), delimiter=",")
    assert sorted(G.edges(data="weight")) == [(0, 1, 1.0), (1, 2, 2.5), (2, 3, 1.0)]
    with pytest.raises(GraphFormatError, match=r"line 2: an empty field \(fields separated by a tab\)"):
        ps.read_edgelist(write(tmp_path, "t.tsv", "a b\tc\n1\t\t2\n"), delimiter="\t")


def test_duplicate_edges_are_summed_and_listed_or_refused(tmp_path):
    # the documented rule of from_graph for multigraphs (weights add up) holds for edge lists:
    # weights 1 and 3 on one pair give the network of weight 4, the same as an nx.MultiGraph
    path = write(tmp_path, "m.txt", "0 1 1\n1 2 1\n0 1 3\n")
    G = ps.read_edgelist(path)
    assert G[0][1]["weight"] == 4.0 and G.graph["duplicate_edges"] == [(0, 1, [1, 3])]
    assert G.graph["reversed_duplicates"] == 0
    M = nx.MultiGraph([(0, 1, {"weight": 1.0}), (1, 2, {"weight": 1.0}), (0, 1, {"weight": 3.0})])
    a = ps.PinnedNetwork.from_graph(G, pinned=[0], c=1.0, tau_p=0.3)
    b = ps.PinnedNetwork.from_graph(M, pinned=[0], c=1.0, tau_p=0.3)
    np.testing.assert_array_equal(a.L, b.L)
    with pytest.raises(GraphFormatError, match=r"line 3: edge 0 - 1 is already listed on line 1"):
        ps.read_edgelist(path, duplicates="error")
    # listed both ways in an undirected read: one edge, flagged (a directed file read as undirected?)
    rev = write(tmp_path, "r.txt", "0 1\n1 0 2\n1 2\n")
    G = ps.read_edgelist(rev)
    assert G[0][1]["weight"] == 3.0 and G.graph["reversed_duplicates"] == 1
    D = ps.read_edgelist(rev, directed=True)
    assert D.is_directed() and D[0][1]["weight"] == 1.0 and D[1][0]["weight"] == 2.0
    with pytest.raises(GraphFormatError, match="as its reverse"):
        ps.read_edgelist(rev, duplicates="error")


def test_networkx_write_edgelist_reads_back_with_labels_that_have_spaces(tmp_path):
    G = nx.davis_southern_women_graph()
    for delim in ("\t", ";"):
        path = tmp_path / "davis.txt"
        nx.write_edgelist(G, path, delimiter=delim)  # data=True: "Evelyn Jefferson<delim>E1<delim>{}"
        H = ps.read_edgelist(path, delimiter=delim)
        assert set(H.nodes) == set(G.nodes)
        assert {frozenset(e) for e in H.edges} == {frozenset(e) for e in G.edges}
    # with the default whitespace delimiter the spaces are ambiguous: refused, and told why
    nx.write_edgelist(G, tmp_path / "space.txt")
    with pytest.raises(GraphFormatError, match="labels with spaces need another --delimiter"):
        ps.read_edgelist(tmp_path / "space.txt")


def test_networkx_weight_dictionaries_are_read(tmp_path):
    G = nx.Graph()
    G.add_edge("a", "b", weight=2.5)
    G.add_edge("b", "c", weight=0.5, colour="red")
    nx.write_edgelist(G, tmp_path / "w.txt")  # "a b {'weight': 2.5}"
    H = ps.read_edgelist(tmp_path / "w.txt")
    assert sorted(H.edges(data="weight")) == [("a", "b", 2.5), ("b", "c", 0.5)]


def test_empty_files_and_bad_options(tmp_path):
    with pytest.raises(GraphFormatError, match="lists no edge"):
        ps.read_edgelist(write(tmp_path, "e.txt", "# nothing\n\n"))
    with pytest.raises(ParameterError, match="duplicates"):
        ps.read_edgelist(write(tmp_path, "g.txt", "0 1\n"), duplicates="max")
    with pytest.raises(ParameterError, match="delimiter"):
        ps.read_edgelist(tmp_path / "g.txt", delimiter="")


# ------------------------------------------------------------------------------ the command line
def test_cli_refuses_a_malformed_file_with_exit_code_2(tmp_path):
    path = write(tmp_path, "g.txt", "0 1\n1 2\n3\n2 0\n")
    code, out, err = cli("analyze", "--graph", str(path), "--pinned", "0", "--c", "1")
    assert code == 2 and out == ""
    assert f"pinsym: error: graph: {path}, line 3:" in err and "Traceback" not in err


def test_cli_delimiter_duplicates_and_notes(tmp_path):
    G = nx.davis_southern_women_graph()
    nx.write_edgelist(G, tmp_path / "davis.tsv", delimiter="\t")
    code, out, err = cli("analyze", "--graph", str(tmp_path / "davis.tsv"), "--delimiter", "\\t",
                         "--pinned", "E1,Evelyn Jefferson", "--c", "1", "--tau-p", "0.5", "--k", "1", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["pinned"] == ["E1", "Evelyn Jefferson"] and res["n"] == G.number_of_nodes()
    # the same network built by hand from networkx's graph: the same dominant root (the search
    # and certificate run again from scratch; 1e-12 relative, both polished to machine precision)
    net = ps.PinnedNetwork.from_graph(G, pinned=["E1", "Evelyn Jefferson"], c=1.0, tau_p=0.5)
    r = ps.dominant_root(net)
    assert abs(complex(res["dominant_root"]["re"], res["dominant_root"]["im"]) - r.value) <= 1e-12 * abs(r.value)
    dup = write(tmp_path, "m.txt", "0 1 1\n1 2 1\n1 0 3\n")
    code, out, err = cli("analyze", "--graph", str(dup), "--pinned", "0", "--c", "1", "--k", "1", "--json")
    assert code == 0
    assert "pinsym: note: 1 edge(s) listed more than once, their weights added" in err and "--directed" in err
    assert json.loads(out)["notes"] and "--duplicates error" in json.loads(out)["notes"][0]
    code, out, err = cli("analyze", "--graph", str(dup), "--pinned", "0", "--c", "1", "--duplicates", "error")
    assert code == 2 and "line 3: edge 1 - 0 is already listed on line 1 as its reverse" in err


def test_cli_version_and_json_fields():
    code, out, err = cli("--version")
    assert code == 0 and out.strip() == f"pinsym {ps.__version__}"
    code, out, err = cli("analyze", "--graph", "ring:8", "--pinned", "0,4", "--c", "2", "--tau-p", "0.3",
                         "--k", "2", "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["pinsym_version"] == ps.__version__
    assert res["pinned"] == [0, 4] and res["pinned_index"] == [0, 4]  # integers stay integers
    dom = complex(res["dominant_root"]["re"], res["dominant_root"]["im"])
    assert res["decay_rate"] == -dom.real and dom == complex(res["roots"][0]["re"], abs(res["roots"][0]["im"]))
    assert res["dominant_root"]["certified"] is True and res["roots_in_closed_rhp_certified"] is True


def test_cli_speaks_labels(tmp_path):
    # a directed edge list with string labels: b and d are fed by a and c; only a is pinned, so
    # the source component {c} violates (H): reported by label, in text and JSON
    path = write(tmp_path, "d.txt", "a b\nc b\nb d\n")
    code, out, err = cli("analyze", "--graph", str(path), "--directed", "--pinned", "a", "--c", "1", "--k", "1",
                         "--json")
    assert code == 0, err
    res = json.loads(out)
    assert res["unpinned_source_components"] == [["c"]] and res["pinned"] == ["a"]
    code, out, err = cli("analyze", "--graph", str(path), "--directed", "--pinned", "a", "--c", "1", "--k", "1")
    assert "hypothesis (H): fails, 1 unpinned source components [['c']]" in out
    # many: the text shows ten (JSON all); a star of 12 leaves pointing at an unpinned hub
    many = write(tmp_path, "m.txt", "".join(f"l{i} hub\n" for i in range(12)))
    code, out, err = cli("analyze", "--graph", str(many), "--directed", "--pinned", "hub", "--c", "1", "--k", "1")
    assert "fails, 12 unpinned source components [['l0'], " in out and "and 2 more (--json lists all)" in out
    code, out, err = cli("analyze", "--graph", str(path), "--directed", "--pinned", "a,a", "--c", "1")
    assert code == 2 and "pinned: node 'a' is listed more than once" in err


def test_cli_far_delays_say_what_is_counted():
    # tau_p = 1e5: the found root right of the axis certifies "unstable", but the count right of
    # the axis (thousands of roots within 1e-4 of it) is not run: the text says "at least"
    code, out, err = cli("analyze", "--graph", "ring:6", "--pinned", "0", "--c", "1", "--tau-p", "1e5", "--k", "2")
    assert code == 0, err
    assert "roots in the closed right half-plane: at least 2 (those found; not counted)" in out
    assert "verdict: unstable (certified by the root found with Re >= 0" in out
    # tau_p = 1e6: beyond the engine's reach; a one-line named error, no traceback
    code, out, err = cli("analyze", "--graph", "ring:6", "--pinned", "0", "--c", "1", "--tau-p", "1e6", "--k", "2")
    assert code in (0, 2) and "Traceback" not in err


def test_cli_er_below_the_connectivity_threshold_fails_at_once():
    t = time.perf_counter()
    code, out, err = cli("analyze", "--graph", "er:2000:0.002:1", "--pinned", "0", "--c", "1", timeout=60)
    assert code == 2 and "below the connectivity threshold" in err and "p >= 0.00303" in err
    assert time.perf_counter() - t < 30  # (a generous bound on interpreter start-up: it draws nothing)


# ------------------------------------------------------------------------------ the library
def test_connected_gnp_rule():
    # mu = n (1 - p)^(n - 1) isolated nodes on average; refused when e^mu > max_tries
    with pytest.raises(ParameterError, match=r"mu = n \(1 - p\)\^\(n - 1\) = 36.6"):
        ps.connected_gnp(2000, 0.002)
    with pytest.raises(ParameterError, match="never connected"):
        ps.connected_gnp(5, 0.0)
    assert ps.connected_gnp(1, 0.0)[0].number_of_nodes() == 1
    G, seed = ps.connected_gnp(100, 0.03, seed=0)  # mu = 4.9: accepted, the paper's instance
    assert nx.is_connected(G) and seed == 44
    mu = 100 * 0.97 ** 99
    tries = int(math.exp(mu)) - 30
    with pytest.raises(ParameterError, match=f"more than max_tries = {tries}"):
        ps.connected_gnp(100, 0.03, max_tries=tries)


@pytest.mark.parametrize("w, shown", [("x", "weight='x' (str)"), (1 + 2j, "weight=(1+2j) (complex)"),
                                      (True, "weight=True (bool)"), (np.float64(-1.0), "weight=-1.0;"),
                                      (float("nan"), "weight=nan;"), (float("inf"), "weight=inf;")])
def test_bad_weights_name_the_edge(w, shown):
    G = nx.path_graph(["p", "q", "r"])
    G["q"]["r"]["weight"] = w
    with pytest.raises(LaplacianError) as exc:
        ps.PinnedNetwork.from_graph(G, pinned=["p"])
    assert "edge 'q' - 'r'" in str(exc.value) and shown in str(exc.value)
    assert "np.float64" not in str(exc.value)
    D = nx.DiGraph([(0, 1, {"weight": -2.0})])
    with pytest.raises(LaplacianError, match="edge 0 -> 1 has weight=-2.0"):
        ps.PinnedNetwork.from_graph(D, pinned=[0])


def test_labels_in_errors_and_components():
    G = nx.relabel_nodes(nx.karate_club_graph(), {i: f"n{i}" for i in range(34)})
    with pytest.raises(PinnedSetError, match="pinned: node 'n1' is listed more than once"):
        ps.PinnedNetwork.from_graph(G, pinned=["n1", "n1"])
    D = nx.DiGraph([("a", "b"), ("c", "b")])
    net = ps.PinnedNetwork.from_graph(D, pinned=["a"])
    assert net.unpinned_source_components() == [[2]]
    assert net.unpinned_source_components(labels=True) == [["c"]]
    assert net.source_components(labels=True) == [["a"], ["c"]]
    assert net.has_labels and net.label(2) == "c"
    with pytest.raises(HypothesisViolation) as exc:
        net.check_H()
    assert "[['c']]" in str(exc.value) and exc.value.components == [[2]] and exc.value.labels == [["c"]]
    plain = ps.PinnedNetwork(np.array([[0.0, 0.0], [-1.0, 1.0]]), pinned=[1])
    assert not plain.has_labels and plain.unpinned_source_components(labels=True) == [[0]]


def test_simulate_limits_are_checked_before_memory_is_spent():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    t = time.perf_counter()
    with pytest.raises(ParameterError, match=r"t_end: 1000000000.0 takes 1e\+11 steps"):
        ps.simulate(net, t_end=1e9)  # once: MemoryError, 3.6 TiB
    with pytest.raises(ParameterError, match="t_end: 1000000.0 takes 1e\\+08 steps of dt = 0.01, more than "
                                             "pinsym.simulate.MAX_STEPS"):
        ps.simulate(net, t_end=1e6)
    big = ps.PinnedNetwork.from_graph(nx.cycle_graph(20), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    with pytest.raises(ParameterError, match="keeps 15000001 x 20 values .* at least 3"):
        ps.simulate(big, t_end=1.5e5)
    assert time.perf_counter() - t < 5.0  # nothing was allocated or integrated


def test_results_print_short():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    traj = ps.simulate(net, 10.0)
    assert repr(traj).startswith("Trajectory(t=<1001 float64 in [0, 10]>, x=<1001x6 float64 in [")
    est = ps.lyapunov_exponent(net, t_end=20.0)
    assert len(repr(est)) < 400 and "running=<100 float64" in repr(est)
    bound = ps.single_pin_delay_bound(net.replace(tau_r=0.0))
    assert len(repr(bound)) < 200
    assert complex(ps.dominant_root(net)) == ps.dominant_root(net).value


def test_linear_algebra_failures_are_named_errors():
    # a LAPACK routine that does not converge (once: the SVD of a Delta that overflowed far
    # left of the roots, for rightmost_roots(ring, 1000)) ends as a ConvergenceError naming the call
    from pinsym import _run

    with pytest.raises(ps.ConvergenceError, match="rightmost_roots: the linear algebra failed .*SVD did not"):
        with _run.engine_call("rightmost_roots", 10):
            _run.stage("searching")
            raise np.linalg.LinAlgError("SVD did not converge")


def test_refine_digits_are_limited_before_work():
    net = ps.PinnedNetwork.from_graph(nx.cycle_graph(10), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
    with pytest.raises(ParameterError, match="dps: 100000 digits is more than pinsym.spectrum.REFINE_MAX_DPS"):
        ps.refine(net, -0.1, dps=100_000)
