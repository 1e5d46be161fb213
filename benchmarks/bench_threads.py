"""One BLAS thread against the machine's default, per network size: the measurement behind
``pinsym._run.ONE_THREAD_BELOW``.

Run by hand::

    python benchmarks/bench_threads.py [--sizes 100 300 1000 2000] [--repeats 3]

Each measurement runs in a fresh process with ``PINSYM_BLAS_THREADS`` set to ``1`` or to
``default`` (BLAS as the environment leaves it: all cores), and times the certified
``dominant_root`` followed by ``is_stable`` (both ``verify=True``: certified whatever it costs,
so that both settings do the same work) on a sparse E-R network (mean degree 3.4, 30 %
pinned, c = 1, tau = (0.2, 0.5)); the median of the repeats is printed with the ratio
default / one thread (above 1: one thread wins).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import time, numpy as np, networkx as nx, pinsym as ps
n = {n}
G = nx.gnp_random_graph(n, 3.4 / (n - 1), seed=1)
G = nx.convert_node_labels_to_integers(G.subgraph(max(nx.connected_components(G), key=len)).copy())
rng = np.random.default_rng(1)
pins = sorted(int(i) for i in rng.choice(G.number_of_nodes(), int(0.3 * G.number_of_nodes()), replace=False))
net = ps.PinnedNetwork.from_graph(G, pinned=pins, c=1.0, tau_r=0.2, tau_p=0.5)
t = time.perf_counter(); ps.dominant_root(net, verify=True); ps.is_stable(net, verify=True)
print(time.perf_counter() - t)
"""


def _time(n, threads):
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["PINSYM_BLAS_THREADS"] = threads
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", WORKER.format(n=n)], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[100, 300, 600, 1000, 1500])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"cores: {os.cpu_count()}")
    print(f"{'n':>6} {'1 thread s':>11} {'default s':>10} {'default / 1':>12}")
    for n in args.sizes:
        one = statistics.median(_time(n, "1") for _ in range(args.repeats))
        dflt = statistics.median(_time(n, "default") for _ in range(args.repeats))
        print(f"{n:>6} {one:>11.2f} {dflt:>10.2f} {dflt / one:>12.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
