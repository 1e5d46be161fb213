"""Benchmark of the spectrum engine (run by hand: ``python benchmarks/bench_spectrum.py``).

Cases (issue "Foundation"): a ring of 100 nodes with every 10th pinned; the paper's E-R network
(n = 100, p = 0.03, connected instance, 30 pinned, c = 0.1, tau_r = tau_p = 0.1); E-R n = 1000;
sparse E-R n = 10^4 (largest connected component of G(n, 3.4/(n-1)), 30 % pinned).

Columns: the first call (it includes work cached per graph, such as the eigendecomposition of
the low-rank certificate), median wall time (and CPU time of the process, less sensitive to a loaded machine) of ``dominant_root`` (certified where ``n <= VERIFY_MAX_N``) and of
``count_roots_right_of(net, 0)``; peak resident memory of a fresh process running the case;
the error of the double-precision root against ``refine(dps=40)`` (n <= 100: the mpmath
refinement costs O(n^3) multiprecision operations) and its backward error; and the baseline: a
dense eigen-decomposition of the collocation matrix of order n (N + 1) with N = 8 (the order
DDE-BIFTOOL needs for 1e-10), timed in the same run, with the ratio baseline / dominant_root.

Each case runs in its own subprocess so that the memory column is that case's alone.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time


def build(case):
    import networkx as nx

    import pinsym as ps

    if case == "ring100":
        G = nx.cycle_graph(100)
        return ps.PinnedNetwork.from_graph(G, pinned=ps.pin_every(100, 10), c=2.0, tau_r=0.1, tau_p=0.5)
    if case == "er100":
        G, _ = ps.connected_gnp(100, 0.03, seed=0)
        return ps.PinnedNetwork.from_graph(G, pinned=ps.pin_random(100, 0.3, seed=0), c=0.1, tau_r=0.1, tau_p=0.1)
    n = {"er1000": 1000, "er10000": 10000}[case]
    G = nx.fast_gnp_random_graph(n, 3.4 / (n - 1), seed=1)
    G = nx.convert_node_labels_to_integers(G.subgraph(max(nx.connected_components(G), key=len)))
    m = G.number_of_nodes()
    return ps.PinnedNetwork.from_graph(G, pinned=ps.pin_random(m, 0.3, seed=0), c=0.1, tau_r=0.1, tau_p=0.1,
                                       sparse=(case == "er10000"))


def run_case(case, repeats):
    import mpmath as mp
    import numpy as np

    import pinsym as ps
    from pinsym._delta import CharacteristicMatrix
    from pinsym.spectrum import VERIFY_MAX_N
    from pinsym.spectrum.collocation import Collocation

    net = build(case)
    out = {"case": case, "n": net.n, "certified": net.n <= VERIFY_MAX_N}
    # every timed call from scratch: the results kept between calls are forgotten first (the
    # per-graph eigendecomposition of the low-rank certificate stays: that is the first call's)
    forget = getattr(ps.spectrum, "cache_clear", lambda: None)
    t0 = time.perf_counter()
    ps.dominant_root(net)  # first call: includes the per-graph eigendecomposition cached for the others
    out["first_s"] = time.perf_counter() - t0
    times, cpu = [], []
    for _ in range(repeats):
        forget()
        t0, c0 = time.perf_counter(), time.process_time()
        r = ps.dominant_root(net)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    out["dominant_s"], out["dominant_cpu_s"] = statistics.median(times), statistics.median(cpu)
    times, cpu = [], []
    for _ in range(repeats):
        forget()
        t0, c0 = time.perf_counter(), time.process_time()
        r0 = ps.dominant_root(net, verify=False)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    out["search_s"], out["search_cpu_s"] = statistics.median(times), statistics.median(cpu)
    out["search_agrees"] = bool(abs(r0.value - ps.dominant_root(net).value) <= 1e-12 * max(1, abs(r0.value)))
    out["root"] = [r.value.real, r.value.imag]
    out["backward_error"] = r.residual
    if net.n <= 1000:
        ct = []
        for _ in range(max(1, repeats // 3) if net.n > 100 else repeats):
            forget()
            t0 = time.perf_counter()
            cnt = ps.count_roots_right_of(net, 0.0)
            ct.append(time.perf_counter() - t0)
        out["count_s"], out["count"] = statistics.median(ct), cnt
    if net.n <= 100:
        with mp.workdps(40):
            z = ps.refine(net, r, dps=40)
            out["refine_error"] = float(abs(z - mp.mpc(r.value)) / max(1, abs(z)))
        bt, bc = [], []
        for _ in range(max(1, repeats // 5)):
            t0, c0 = time.perf_counter(), time.process_time()
            M = Collocation(CharacteristicMatrix.from_network(net), 8).dense_matrix()
            ev = np.linalg.eigvals(M)
            bt.append(time.perf_counter() - t0)
            bc.append(time.process_time() - c0)
        out["baseline_s"], out["baseline_cpu_s"] = statistics.median(bt), statistics.median(bc)
        out["baseline_root_error"] = float(np.min(np.abs(ev - r.value)))
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="ring100,er100,er1000,er10000")
    ap.add_argument("--repeats", type=int, default=11)
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_case(args.one, args.repeats)))
        return
    rows = []
    for case in args.cases.split(","):
        reps = args.repeats if case in ("ring100", "er100") else 3 if case == "er1000" else 1
        res = subprocess.run([sys.executable, __file__, "--one", case, "--repeats", str(reps)],
                             capture_output=True, text=True, env=dict(os.environ), check=True)
        rows.append(json.loads(res.stdout.strip().splitlines()[-1]))

    def f(x, fmt):
        return "—" if x is None else format(x, fmt)

    print("| case | n | dominant_root median (CPU) | first call | certified | search only (verify=False) | count_roots_right_of(0) | "
          "peak RSS | error vs refine | backward error | dense N=8 baseline (CPU) | ratio certified / search (CPU) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ratio = (f"{r['baseline_s'] / r['dominant_s']:.0f}x / {r['baseline_s'] / r['search_s']:.0f}x "
                 f"({r['baseline_cpu_s'] / r['dominant_cpu_s']:.0f}x / {r['baseline_cpu_s'] / r['search_cpu_s']:.0f}x)"
                 if "baseline_s" in r else None)
        print(f"| {r['case']} | {r['n']} | {r['dominant_s'] * 1e3:.1f} ms ({r['dominant_cpu_s'] * 1e3:.1f} ms) | "
              f"{r['first_s'] * 1e3:.1f} ms | "
              f"{'yes' if r['certified'] else 'no'} | "
              f"{r['search_s'] * 1e3:.1f} ms{'' if r['search_agrees'] else ' (differs!)'} | "
              f"{f(r.get('count_s', None) and r['count_s'] * 1e3, '.1f')} ms | {r['peak_rss_mb']:.0f} MB | "
              f"{f(r.get('refine_error'), '.1e')} | {r['backward_error']:.1e} | "
              f"{f(r.get('baseline_s', None) and r['baseline_s'] * 1e3, '.0f')} ms "
              f"({f(r.get('baseline_cpu_s', None) and r['baseline_cpu_s'] * 1e3, '.0f')} ms) | {f(ratio, 's')} |")
    for r in rows:
        print(f"{r['case']}: dominant root {complex(*r['root']):.15g}" +
              (f", baseline (N=8) nearest eigenvalue error {r['baseline_root_error']:.1e}" if "baseline_root_error" in r else ""))


if __name__ == "__main__":
    main()
