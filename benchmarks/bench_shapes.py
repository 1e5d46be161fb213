"""Benchmark of network shapes: the certified dominant root and verdict, and the search alone.

Run by hand (not by the tests), in the default environment (no BLAS thread variables: the
engine limits its own threads)::

    python benchmarks/bench_shapes.py                   # every case, new version only
    python benchmarks/bench_shapes.py --quick           # a subset of a few minutes
    python benchmarks/bench_shapes.py --baseline /path/to/old/checkout   # previous version beside

Each case runs in its own process with a time limit (``--timeout``, default 120 s), so a case
that hangs is reported as such instead of stopping the benchmark.  Columns:

* ``cert s``: ``dominant_root(net)`` (certified next to the root where ``n <= VERIFY_MAX_N``)
  followed by ``is_stable(net)`` (certified by the count right of 0, or read off the region
  the first call certified), in seconds;
* ``stable``: the verdict of ``is_stable``, or ``n/c`` where its count was predicted to take
  more than ``pinsym.spectrum.CERTIFY_MAX_SECONDS`` and it said so (``CertificateTooCostly``);
* ``cert``: whether the dominant root came back certified (``Root.certified``; for the
  previous version, whether no ``CertificateWarning`` was raised and ``n <= VERIFY_MAX_N``);
* ``search s``: ``dominant_root(net, verify=False)``, from scratch (the results kept between
  calls are forgotten first);
* ``err``: ``|lam - refine(net, lam, dps=30)| / max(1, |lam|)`` of the certified root (up to
  n = 2000);
* ``agree``: whether the search alone found the same dominant root (to 1e-8 relative);
* ``base cert s`` / ``ratio``: the same measurement of the previous version (without its
  ``refine``), and new / base; "no answer" is a case that ran out of the time limit.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


# ------------------------------------------------------------------------------ the cases
def _er(n, mean_degree, pins, seed=1):
    import networkx as nx
    import numpy as np

    G = nx.gnp_random_graph(n, mean_degree / (n - 1), seed=seed)
    G = G.subgraph(max(nx.connected_components(G), key=len)).copy()
    G = nx.convert_node_labels_to_integers(G)
    rng = np.random.default_rng(seed)
    m = max(1, int(round(0.3 * G.number_of_nodes()))) if pins == "30%" else 2
    return G, sorted(int(i) for i in rng.choice(G.number_of_nodes(), m, replace=False))


def _case(name):
    """``(graph, pinned, c, tau_r, tau_p)`` of the case ``name``."""
    import networkx as nx

    kind, *rest = name.split(":")
    if kind == "er":  # er:n:mean_degree:pins
        n, k, pins = int(rest[0]), float(rest[1]), rest[2]
        G, pinned = _er(n, k, pins)
        return G, pinned, 1.0, 0.2, 0.5
    if kind == "star":  # star:leaves:hub|leaves
        leaves, who = int(rest[0]), rest[1]
        G = nx.star_graph(leaves)
        pinned = [0] if who == "hub" else list(range(1, leaves + 1))
        return G, pinned, 1.0, (0.0 if who == "hub" else 0.2), 1.0
    if kind == "complete":
        n = int(rest[0])
        return nx.complete_graph(n), [0, 1], 1.0, 0.05, 0.2
    if kind == "grid":
        r, c_ = (int(x) for x in rest[0].split("x"))
        G = nx.convert_node_labels_to_integers(nx.grid_2d_graph(r, c_))
        return G, list(range(0, G.number_of_nodes(), 7)), 1.0, 0.2, 0.5
    if kind == "scalefree":  # directed scale-free, its source components pinned
        n = int(rest[0])
        G = nx.DiGraph(nx.scale_free_graph(n, seed=3))
        G.remove_edges_from(list(nx.selfloop_edges(G)))
        src = [sorted(c)[0] for c in nx.strongly_connected_components(G)
               if not any(u not in c for v in c for u in G.predecessors(v))]
        return G, sorted(set(src) | set(range(0, n, 10))), 1.0, 0.2, 0.5
    if kind == "ring":  # ring:n:tau_p
        n, tp = int(rest[0]), float(rest[1])
        return nx.cycle_graph(n), list(range(0, n, 5)), 1.0 / tp, 0.0, tp
    if kind == "ringc":  # ringc:n:c  (c tau_p = 1)
        n, c = int(rest[0]), float(rest[1])
        return nx.cycle_graph(n), list(range(0, n, 5)), c, 0.0, 1.0 / c
    raise ValueError(name)


CASES = ([f"er:{n}:{k}:{p}" for n in (200, 500, 1000, 2000, 5000) for k in (3.4, 10, 30) for p in ("30%", "2")]
         + [f"star:{m}:{w}" for m in (20, 60, 200) for w in ("hub", "leaves")]
         + [f"complete:{n}" for n in (20, 50, 100)]
         + ["grid:20x20", "scalefree:300"]
         + [f"ring:50:{t}" for t in (1, 10, 50)]
         + [f"ringc:50:{c}" for c in (1e-3, 1e4)])
QUICK = ["er:200:3.4:30%", "er:200:10:2", "er:500:10:30%", "er:1000:3.4:30%", "star:20:hub", "star:60:leaves",
         "complete:50", "grid:20x20", "scalefree:300", "ring:50:10", "ringc:50:1e4", "ringc:50:0.001"]


# ------------------------------------------------------------------------------ one case, in a worker
def _measure(name, with_refine=True):
    import numpy as np

    import pinsym as ps

    G, pinned, c, tau_r, tau_p = _case(name)
    net = ps.PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)
    out = {"n": net.n, "mean_degree": round(2 * G.number_of_edges() / net.n, 1)}
    t = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = ps.dominant_root(net)
        try:
            stable = ps.is_stable(net)
        except ps.CertificateTooCostly:  # predicted to take more than CERTIFY_MAX_SECONDS: said at once
            stable = None
    out["cert_s"] = time.perf_counter() - t
    warned = any("certificate" in str(w.message) for w in caught)
    out["certified"] = bool(getattr(r, "certified", (not warned) and net.n <= ps.spectrum.VERIFY_MAX_N))
    out["stable"] = stable
    out["root"] = [r.value.real, r.value.imag]
    getattr(ps.spectrum, "cache_clear", lambda: None)()  # the search from scratch, not the kept result
    t = time.perf_counter()
    s = ps.dominant_root(net, verify=False)
    out["search_s"] = time.perf_counter() - t
    out["agree"] = bool(abs(s.value - r.value) <= 1e-8 * max(1.0, abs(r.value)))
    if with_refine and net.n <= 2000:
        import mpmath as mp

        with mp.workdps(30):
            z = complex(ps.refine(net, r, dps=30))
        out["err"] = abs(z - r.value) / max(1.0, abs(r.value))
    return out


def _run_case(name, pythonpath, timeout, with_refine=True):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(pythonpath)
    t = time.perf_counter()
    try:
        cmd = [sys.executable, __file__, "--worker", name] + ([] if with_refine else ["--no-refine"])
        p = subprocess.run(cmd, env=env, capture_output=True,
                           text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"no answer in {timeout:g} s"}
    if p.returncode != 0:
        last = (p.stderr.strip().splitlines() or ["?"])[-1]
        return {"error": last[:70], "wall": time.perf_counter() - t}
    return json.loads(p.stdout.strip().splitlines()[-1])


def _fmt(x, spec):
    return format(x, spec) if isinstance(x, (int, float)) else str(x)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--baseline", type=Path, default=None, help="checkout of the previous version")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--no-refine", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(_measure(args.worker, with_refine=not args.no_refine)))
        return 0
    cases = args.only or (QUICK if args.quick else CASES)
    head = (f"{'case':<18} {'n':>5} {'deg':>5} {'cert s':>8} {'cert':>5} {'stable':>6} {'search s':>8} "
            f"{'agree':>5} {'err':>8}")
    if args.baseline:
        head += f" {'base cert s':>11} {'base cert':>9} {'ratio':>6}"
    print(head)
    print("-" * len(head))
    for name in cases:
        new = _run_case(name, ROOT, args.timeout)
        if "error" in new:
            row = f"{name:<18} {new['error']}"
        else:
            row = (f"{name:<18} {new['n']:>5} {new['mean_degree']:>5} {new['cert_s']:>8.2f} "
                   f"{'yes' if new['certified'] else 'no':>5} "
                   f"{ {True: 'yes', False: 'no', None: 'n/c'}[new['stable']]:>6} "
                   f"{new['search_s']:>8.2f} {'yes' if new['agree'] else 'NO':>5} "
                   f"{_fmt(new.get('err', '-'), '8.1e'):>8}")
        if args.baseline:
            # the previous version's refine is not timed: before python-flint it took minutes
            old = _run_case(name, args.baseline.resolve(), args.timeout, with_refine=False)
            if "error" in old:
                row += f" {old['error'][:40]}"
            else:
                ratio = new["cert_s"] / old["cert_s"] if "cert_s" in new else float("nan")
                row += (f" {old['cert_s']:>11.2f} {'yes' if old['certified'] else 'no':>9} {ratio:>6.2f}")
                if "root" in new and abs(complex(*new["root"]) - complex(*old["root"])) > 1e-8 * max(1, abs(complex(*new["root"]))):
                    row += f"  (base root {complex(*old['root']):.6g})"
        print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
