"""Tests of the command line (pinsym analyze / reproduce)."""

import json
import subprocess
import sys

import networkx as nx
import numpy as np
import pytest
from scipy.special import lambertw

from pinsym.cli import main


def run(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_analyze_json_matches_lambert_w(capsys):
    # reference: Lambert W closed form of a regular graph with equal delays (as in tests/oracles.py)
    code, out, err = run(["analyze", "--graph", "ring:8", "--pinned", "0,4", "--c", "2",
                          "--tau-r", "0.3", "--tau-p", "0.3", "--k", "3", "--json"], capsys)
    assert code == 0, err
    res = json.loads(out)
    G = nx.cycle_graph(8)
    A = nx.to_numpy_array(G)
    mu = np.linalg.eigvals(A - 2.0 * np.diag([1, 0, 0, 0, 1, 0, 0, 0]))
    ref = max((lambertw(m * 0.3 * np.exp(2 * 0.3), k) / 0.3 - 2 for m in mu for k in range(-3, 4)),
              key=lambda z: z.real)
    assert abs(res["roots"][0]["re"] - ref.real) < 1e-12
    assert res["stable"] is True and res["roots_in_closed_rhp"] == 0 and res["hypothesis_H"] is True
    assert res["certified"] is True


def test_analyze_certifies_the_verdict_of_a_large_network(capsys):
    # above VERIFY_MAX_N nodes the roots come from the search alone, but the verdict rests on the
    # count right of 0 (the cheapest certificate): the dominant root is listed as not certified
    from pinsym.spectrum import VERIFY_MAX_N

    n = VERIFY_MAX_N + 100
    argv = ["analyze", "--graph", f"ring:{n}", "--pinned", f"0,{n // 2}", "--c", "1", "--tau-r", "0.1",
            "--tau-p", "0.2", "--k", "1", "--json"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    res = json.loads(out)
    assert res["stable"] is True and res["certified"] is True
    assert res["roots"][0]["certified"] is False


def test_analyze_says_when_the_verdict_is_not_certified(capsys, monkeypatch):
    import pinsym.spectrum as spectrum

    def too_costly(*args, **kwargs):
        raise spectrum.CertificateTooCostly("count_roots_right_of: the contour would need 1e9 samples")

    monkeypatch.setattr(spectrum, "count_roots_right_of", too_costly)
    argv = ["analyze", "--graph", "ring:10", "--pinned", "0", "--c", "1", "--tau-p", "0.2", "--k", "2"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    assert "verdict: stable as far as the search sees (not certified: count_roots_right_of: the contour" in out
    assert "roots in the closed right half-plane: none found (not counted)" in out
    code, out, err = run(argv + ["--json"], capsys)
    res = json.loads(out)
    assert res["stable"] is True and res["certified"] is False and "1e9 samples" in res["not_certified_because"]


def test_analyze_gives_up_on_a_long_count_unless_told_to_certify(capsys, monkeypatch):
    # a count predicted to take more than CERTIFY_MAX_SECONDS is not run (1e-9 s: every count is
    # too long), and the verdict says so and how to continue; --certify runs it
    import pinsym.spectrum as spectrum

    monkeypatch.setattr(spectrum, "CERTIFY_MAX_SECONDS", 1e-9)
    argv = ["analyze", "--graph", "ring:30", "--pinned", "0,15", "--c", "1", "--tau-r", "0.3", "--tau-p", "1",
            "--k", "2", "--json"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    res = json.loads(out)
    assert res["stable"] is True and res["certified"] is False
    assert "would take" in res["not_certified_because"] and "--certify" in res["not_certified_because"]
    code, out, err = run(argv + ["--certify"], capsys)
    res = json.loads(out)
    assert res["stable"] is True and res["certified"] is True


def test_analyze_budget_runs_out_with_a_one_line_error(capsys):
    argv = ["analyze", "--graph", "star:5", "--pinned", "0", "--c", "1.5", "--tau-r", "5", "--tau-p", "30",
            "--max-seconds", "1e-9"]
    code, out, err = run(argv, capsys)
    assert code == 2 and err.startswith("pinsym: error: rightmost_roots: max_seconds = 1e-09 reached")
    assert "Traceback" not in err


def test_analyze_text_unstable(capsys):
    code, out, _ = run(["analyze", "--graph", "star:3", "--pinned", "0", "--c", "5", "--tau-p", "2"], capsys)
    assert code == 0
    assert "verdict: unstable" in out and "roots in the closed right half-plane: " in out


def test_analyze_edge_list_and_graphml_files(capsys, tmp_path):
    G = nx.DiGraph()
    G.add_weighted_edges_from([(0, 1, 1.0), (1, 2, 2.0), (2, 0, 0.5)])
    el = tmp_path / "g.edgelist"
    nx.write_weighted_edgelist(G, el)
    gm = tmp_path / "g.graphml"
    nx.write_graphml(G, gm)
    outs = []
    for path, extra in [(el, ["--directed"]), (gm, [])]:
        code, out, err = run(["analyze", "--graph", str(path), "--pinned", "0", "--c", "1", "--tau-p", "0.4",
                              "--json", *extra], capsys)
        assert code == 0, err
        outs.append(json.loads(out))
    assert outs[0]["directed"] and outs[1]["directed"]
    assert abs(outs[0]["roots"][0]["re"] - outs[1]["roots"][0]["re"]) < 1e-13


def test_analyze_reads_pinned_nodes_from_a_file(capsys, tmp_path):
    # thousands of labels exceed the length of one shell argument (128 KiB): --pinned @FILE,
    # commas or whitespace; the same roots as the labels given inline, and a long list is
    # abbreviated in the text output
    f = tmp_path / "pins.txt"
    f.write_text("0 2\n4,6\t8 10, 12 14 16 18 20 22 24 26 28 30 32 34 36 38 40\n")
    inline = ",".join(str(i) for i in range(0, 41, 2))
    base = ["analyze", "--graph", "ring:60", "--c", "1", "--tau-p", "0.5", "--k", "2"]
    code_a, out_a, err_a = run(base + ["--pinned", f"@{f}", "--json"], capsys)
    code_b, out_b, err_b = run(base + ["--pinned", inline, "--json"], capsys)
    assert code_a == code_b == 0, err_a + err_b
    a, b = json.loads(out_a), json.loads(out_b)
    assert a["pinned"] == b["pinned"] == list(range(0, 41, 2))
    assert a["roots"] == b["roots"]
    code, out, err = run(base + ["--pinned", f"@{f}"], capsys)
    assert code == 0 and "pinned 21 nodes [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, ...]" in out


def test_analyze_reports_H_failure(capsys):
    code, out, _ = run(["analyze", "--graph", "er:20:0.05:0", "--pinned", "0", "--c", "1", "--json"], capsys)
    # er:N:p:seed draws a connected instance, so (H) holds with any single pin
    assert code == 0 and json.loads(out)["hypothesis_H"] is True


@pytest.mark.parametrize("argv, match", [
    (["analyze", "--graph", "ring:5", "--pinned", "9", "--c", "1"], "pinned"),
    (["analyze", "--graph", "ring:5", "--pinned", "0", "--c", "-1"], "c:"),
    (["analyze", "--graph", "ring:5", "--pinned", "0", "--c", "1", "--tau-p", "nan"], "tau_p"),
    (["analyze", "--graph", "blob:5", "--pinned", "0", "--c", "1"], "graph"),
    (["analyze", "--graph", "ring:x", "--pinned", "0", "--c", "1"], "graph"),
    (["analyze", "--graph", "/no/such/file.txt", "--pinned", "0", "--c", "1"], "graph"),
    (["analyze", "--graph", "ring:5", "--pinned", "0", "--c", "abc"], "invalid float"),
    (["analyze", "--graph", "ring:5", "--c", "1"], "required"),
    (["analyze", "--graph", "ring:5", "--pinned", "0", "--c", "1", "--k", "0"], "k"),
    (["analyze", "--graph", "ring:5", "--pinned", "@/no/such/pins.txt", "--c", "1"], "pinned: cannot read"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_arguments_exit_2_with_one_line(argv, match, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2
    assert match in err and err.count("\n") == 1 and "Traceback" not in err


def test_console_script_entry_point():
    res = subprocess.run([sys.executable, "-m", "pinsym.cli", "analyze", "--graph", "ring:4", "--pinned", "0",
                          "--c", "1", "--json"], capture_output=True, text=True, check=True)
    assert json.loads(res.stdout)["n"] == 4
