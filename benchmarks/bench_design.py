"""Benchmark of the pinning design (:func:`pinsym.rank_pins`, :func:`pinsym.select_pins`).

Run: ``python benchmarks/bench_design.py [--quick]``.  Prints markdown tables.

1. *Ranking by exact delay margin.*  Every node of the paper's network (n = 100) as the single
   pinned node, scored by its certified margin in ``tau_p``: :func:`pinsym.rank_pins` against
   the baseline a user would otherwise write, in the same run -- :func:`pinsym.delay_margin`
   node by node from scratch (the march, its default).  With ``tau_r = 0`` (Fig.
   single_region's setting, ``c = 4.48``) every node is timed; with ``tau_r = 0.1`` (no
   eigen-decomposition shortcut) the baseline runs on ``SAMPLE`` nodes and its total is
   extrapolated (said so in the table).  The last column is the largest relative difference of
   the two margins (the check that they agree).
2. *Greedy selection on a sparse network of n = 1000.*  ``select_pins(m=10)`` (lazy greedy,
   each step's value certified) on the largest component of ``G(1042, 3.4/1041)``, ``c = 2``,
   ``tau_r = 0``; beside it the value of the 10 nodes of largest degree and the best of
   ``RANDOM`` random sets.

Targets: ranking the paper's 100 nodes <= 10 s; greedy m = 10 at
n = 1000 <= 120 s.  Both run with the library's own BLAS thread setting (default environment).
"""

import argparse
import math
import time

import networkx as nx
import numpy as np

import pinsym as ps

#: Nodes on which the slow baseline is timed when it is extrapolated.
SAMPLE = 8
#: Random sets of the greedy's comparison.
RANDOM = 100


def ranking_rows(quick):
    net, _ = ps.paper.network(pinned=[0], c=4.48, tau_r=0.0, tau_p=0.0)
    rows = []
    for tau_r in ((0.0,) if quick else (0.0, 0.1)):
        t0 = time.perf_counter()
        r = ps.rank_pins(net, tau_r=tau_r)
        t_rank = time.perf_counter() - t0
        t0 = time.perf_counter()
        ps.rank_pins(net, tau_r=tau_r, certify=False, bounds=False)
        t_fast = time.perf_counter() - t0
        nodes = list(range(net.n)) if tau_r == 0 else list(r.index[:: max(1, net.n // SAMPLE)][:SAMPLE])
        t0 = time.perf_counter()
        diff = 0.0
        for i in nodes:
            m = ps.delay_margin(net.replace(pinned=[int(i)], tau_r=tau_r))
            k = int(np.flatnonzero(r.index == i)[0])
            diff = max(diff, abs(m.value - r.score[k]) / m.value)
        t_base = (time.perf_counter() - t0) * net.n / len(nodes)
        rows.append((f"paper n=100, c=4.48, tau_r={tau_r:g}", t_rank, t_fast, int(r.certified.sum()), t_base,
                     len(nodes) < net.n, t_base / t_rank, diff, r.node[:3]))
    return rows


def greedy_row():
    G0 = nx.gnp_random_graph(1042, 3.4 / 1041, seed=1)
    G = nx.convert_node_labels_to_integers(G0.subgraph(max(nx.connected_components(G0), key=len)).copy())
    net = ps.PinnedNetwork.from_graph(G, c=2.0)
    t0 = time.perf_counter()
    s = ps.select_pins(net, 10)
    t_sel = time.perf_counter() - t0
    deg = np.asarray(net.degrees)
    top = sorted(range(net.n), key=lambda i: (-deg[i], i))[:10]
    t0 = time.perf_counter()
    v_deg, _ = ps.evaluate_pins(net, top)
    rng = np.random.default_rng(0)
    sets = [sorted(rng.choice(net.n, size=10, replace=False).tolist()) for _ in range(RANDOM)]
    vals, _ = ps.evaluate_pin_sets(net, sets)
    t_base = time.perf_counter() - t0
    return net.n, t_sel, s, v_deg, float(vals.max()), float(np.median(vals)), t_base


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the tau_r = 0 ranking only")
    args = ap.parse_args()
    print("## Ranking every node by its exact delay margin in tau_p\n")
    print("| network | rank_pins (certified) s | certify=False s | certified | delay_margin node by node s "
          "| ratio | max rel. diff | best nodes |")
    print("|---|---|---|---|---|---|---|---|")
    for name, t_rank, t_fast, ncert, t_base, extrap, ratio, diff, best in ranking_rows(args.quick):
        base = f"{t_base:.1f}" + (f" (extrapolated from {SAMPLE} nodes)" if extrap else "")
        print(f"| {name} | {t_rank:.2f} | {t_fast:.2f} | {ncert}/100 | {base} | {ratio:.1f}x | {diff:.1e} | "
              f"{', '.join(map(str, best))} |")
    if args.quick:
        return
    n, t_sel, s, v_deg, v_rnd, v_med, t_base = greedy_row()
    print("\n## Greedy selection of m = 10 pinned nodes, sparse E-R network (c = 2, tau_r = 0)\n")
    print("| n | select_pins s | evaluations | exchanges | margin of the selection | certified "
          "| 10 nodes of largest degree | best / median of 100 random sets | baselines s |")
    print("|---|---|---|---|---|---|---|---|---|")
    print(f"| {n} | {t_sel:.1f} | {s.evaluations} | {len(s.swaps)} | {s.value:.6g} | {s.final_certified} | "
          f"{v_deg:.6g} | {v_rnd:.6g} / {v_med:.6g} | {t_base:.1f} |")
    print(f"\nselected: {', '.join(map(str, s.nodes))}; values after each step: "
          + ", ".join(f"{v:.5g}" for v in s.values))
    if not math.isfinite(s.value):
        print("(no crossing: delay-independent stability)")


if __name__ == "__main__":
    main()
