"""Benchmark of size: sparse networks of 10^3, 10^4 and 10^5 nodes.

Run: ``python benchmarks/bench_scale.py [--sizes 1000 10000 100000] [--timeout 900]
[--only dominant_root is_stable ...] [--baseline /path/to/old/checkout [--baseline-timeout 120]]``.
Prints a markdown table; with ``--baseline``, each case is also run on the other checkout
(``PYTHONPATH``) in the same run, with the ratio of the times.

The network of size ``n`` is the largest component of a ``G(1.04 n, 3.4 / (1.04 n))`` draw
(mean degree about 3.4), 30 % of its nodes pinned at random, ``c = 2``, ``tau_r = tau_p = 0.1``
(the paper's Section V setting at another size).  Each computation runs in its own process
(``subprocess``), so that its peak memory (the child's maximum resident set) and a time limit
are its own:

* ``dominant_root``: the default call (certified when the engine can, within its
  ``CERTIFY_MAX_SECONDS``), and the search alone (``verify=False``);
* ``is_stable``: the verdict (certified, or ``CertificateTooCostly`` said at once);
* ``delay_margin``: the first crossing in ``tau_p`` (default method; certified up to
  ``VERIFY_MAX_N`` nodes, the march without certificate above);
* ``sweep``: the dominant root's real part at 20 values of ``tau_p`` in ``[0.05, 1]``
  (a loop of ``dominant_root(..., verify=False)``), search alone;
* ``simulate``: ``pinsym.simulate(net, t_end=100)``.

The table gives seconds (the build of the network apart), peak memory, and what is certified;
the last rows are the growth exponents ``d log t / d log n`` fitted over the sizes that
finished.  Targets (issue: scale-out): at ``n = 10^5``, ``dominant_root`` <= 60 s and <= 4 GiB,
``simulate`` to ``t_end = 100`` <= 60 s, ``delay_margin`` <= 5 min.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

CASES = ("dominant_root", "search", "is_stable", "delay_margin", "sweep", "simulate")

CHILD = r'''
import json, resource, sys, time, warnings
import numpy as np, scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
import pinsym as ps

n, case = int(sys.argv[1]), sys.argv[2]
t0 = time.perf_counter()
rng = np.random.default_rng(1)
N0 = int(round(1.04 * n))
m = rng.binomial(N0 * (N0 - 1) // 2, 3.4 / N0)
i, j = rng.integers(0, N0, m), rng.integers(0, N0, m)
keep = i != j
W = sp.coo_matrix((np.ones(int(keep.sum())), (i[keep], j[keep])), shape=(N0, N0)).tocsr()
W = ((W + W.T) > 0).astype(float)
_, lab = connected_components(W, directed=False)
big = np.flatnonzero(lab == np.bincount(lab).argmax())
W = W[big][:, big].tocsr()
L = sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W
N = L.shape[0]
pins = np.sort(rng.choice(N, size=int(round(0.3 * N)), replace=False))
net = ps.PinnedNetwork(sp.csr_matrix(L), pinned=pins.tolist(), c=2.0, tau_r=0.1, tau_p=0.1)
build = time.perf_counter() - t0
out = {"n": N, "build": build}
t0 = time.perf_counter()
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    try:
        if case == "dominant_root":
            r = ps.dominant_root(net)
            out.update(value=[r.value.real, r.value.imag], certified=bool(r.certified))
        elif case == "search":
            r = ps.dominant_root(net, verify=False)
            out.update(value=[r.value.real, r.value.imag], certified=False)
        elif case == "is_stable":
            out.update(value=bool(ps.is_stable(net)), certified=True)
        elif case == "delay_margin":
            d = ps.delay_margin(net)
            out.update(value=float(d.value), certified=bool(getattr(d, "certified", True)),
                       method=str(getattr(d, "method", "")), evaluations=int(d.evaluations))
        elif case == "sweep":
            taus = np.linspace(0.05, 1.0, 20)
            vals = [ps.dominant_root(net.replace(tau_p=float(t)), verify=False).value.real for t in taus]
            out.update(value=[float(v) for v in vals], certified=False)
        elif case == "simulate":
            tr = ps.simulate(net, t_end=100.0, store_every=150)      # 101 snapshots of n values
            out.update(value=float(np.abs(tr.x[-1]).max()), certified=None)
    except ps.PinsymError as exc:
        out.update(error=f"{type(exc).__name__}: {str(exc)[:160]}")
out["seconds"] = time.perf_counter() - t0
out["warnings"] = [str(w.message)[:120] for w in caught]
out["maxrss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print("RESULT " + json.dumps(out))
'''


def run(n, case, timeout, pythonpath=None):
    t0 = time.perf_counter()
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    try:
        # in a neutral directory: with ``-c`` the working directory comes first on sys.path,
        # and a checkout there would shadow the baseline's PYTHONPATH
        p = subprocess.run([sys.executable, "-c", CHILD, str(n), case], capture_output=True, text=True,
                           timeout=timeout, env=env, cwd=tempfile.gettempdir())
    except subprocess.TimeoutExpired:
        return {"n": n, "timeout": timeout, "seconds": time.perf_counter() - t0}
    for line in p.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {"n": n, "error": (p.stderr.strip().splitlines() or ["no output"])[-1][:160],
            "seconds": time.perf_counter() - t0}


def fit(points):
    """Least-squares slope of log t against log n."""
    pts = [(math.log(n), math.log(t)) for n, t in points if t > 0]
    if len(pts) < 2:
        return float("nan")
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--only", nargs="+", choices=CASES, default=list(CASES))
    ap.add_argument("--baseline", default=None,
                    help="checkout of the previous version, run beside each case (its time and the ratio)")
    ap.add_argument("--baseline-timeout", type=float, default=None,
                    help="time limit of the baseline's runs (default: --timeout)")
    args = ap.parse_args()
    btime = args.timeout if args.baseline_timeout is None else args.baseline_timeout
    extra = " baseline s | ratio |" if args.baseline else ""
    print("| case | n | build s | s | peak MiB | certified | result |" + extra)
    print("| --- | --- | --- | --- | --- | --- | --- |" + (" --- | --- |" if args.baseline else ""))
    done = {}
    for case in args.only:
        for n in args.sizes:
            r = run(n, case, args.timeout + 120)
            if "timeout" in r:
                text, cert, secs = f"no answer in {args.timeout + 120:.0f} s (incl. build)", "-", r["seconds"]
            elif "error" in r:
                text, cert, secs = r["error"], "-", r["seconds"]
            else:
                v = r.get("value")
                text = (f"{v[0]:.6g}{v[1]:+.4g}j" if case in ("dominant_root", "search") else
                        f"{min(v):.4g} .. {max(v):.4g}" if case == "sweep" else f"{v}")
                if r.get("warnings"):
                    text += f" (warning: {r['warnings'][0]})"
                cert, secs = r.get("certified"), r["seconds"]
                done.setdefault(case, []).append((r["n"], secs, cert))
            row = (f"| {case} | {r.get('n', n)} | {r.get('build', float('nan')):.1f} | {secs:.1f} | "
                   f"{r.get('maxrss_mib', float('nan')):.0f} | {cert} | {text} |")
            if args.baseline:
                b = run(n, case, btime + 30, pythonpath=os.path.abspath(args.baseline))
                if "timeout" in b:
                    row += f" > {btime:.0f} | < {secs / btime:.2f} |"
                elif "error" in b:
                    row += f" {b['error'][:60]} | - |"
                else:
                    row += f" {b['seconds']:.1f} | {secs / b['seconds']:.2f} |"
            print(row, flush=True)
    print()
    print("| case | growth exponent d log t / d log n |")
    print("| --- | --- |")
    for case, pts in done.items():
        if len({c for _, _, c in pts}) > 1:     # certified at some sizes only: not one computation
            print(f"| {case} | - (certified at some sizes only) |")
        else:
            print(f"| {case} | {fit([(n, t) for n, t, _ in pts]):.2f} |")


if __name__ == "__main__":
    main()
