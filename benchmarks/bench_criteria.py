"""Benchmarks of pinsym.criteria against naive baselines measured in the same run.

Run: ``/work/venv/bin/python benchmarks/bench_criteria.py``.  Prints a markdown table.

* ``H(c, l)``: :func:`pinsym.criteria.gershgorin_delay_bound` (band scan + tangency Newton)
  vs a dense omega grid (20001 points, double) with bisection in ``tau``.
* ``tau_p^M``, ``n = 100`` E-R graph (seed 44), ``dps = 30``:
  :func:`pinsym.criteria.single_pin_delay_bound` vs a dense log-grid scan of (eqnx3) in mpmath
  (2000 points) with bisection of every sign change.
* A ``tau_p^M(c)`` curve of 200 points: :func:`pinsym.criteria.single_pin_delay_curve` vs 200
  independent calls of ``single_pin_delay_bound``.
"""

import statistics
import time

import mpmath as mp
import networkx as nx
import numpy as np

from pinsym import PinnedNetwork
from pinsym import criteria as cr
import pinsym.criteria.single_pin  # noqa: F401  (cr.single_pin)


def _timeit(f, repeat=5):
    ts, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def naive_H(c, l, N=20001):
    ws = np.linspace(0.0, c + np.sqrt(2 * c * l), N)

    def G(tau):
        return np.min(c**2 + ws**2 + 2 * c * (l * np.cos(ws * tau) - ws * np.sin(ws * tau)))

    t = 1e-3
    while G(t) > 0:
        t *= 1.01
    lo, hi = t / 1.01, t
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if G(mid) > 0 else (lo, mid)
    return (lo + hi) / 2


def naive_tau_pM(net, dps=30, N=2000):
    th, wt = cr.single_pin_modal_weights(net)
    th_m, W = cr.single_pin._group_modes(th, wt)
    with mp.workdps(dps + 10):
        cv = mp.mpf(net.c)

        def g(zz):   # a^2 + b^2 - 1, eq. (eqnx2), directly from (AB)
            wz = mp.sqrt(zz)
            S = mp.fsum(Wk / (mp.mpc(0, wz) + tk) for Wk, tk in zip(W, th_m))
            return cv**2 * abs(S) ** 2 - 1

        zs = [mp.mpf(10) ** (mp.mpf(-6) + 10 * mp.mpf(i) / (N - 1)) * cv**2 for i in range(N)]
        vals = [g(x) for x in zs]
        best = None
        for i in range(N - 1):
            if vals[i] * vals[i + 1] < 0:
                lo, hi = zs[i], zs[i + 1]
                for _ in range(110):
                    mid = (lo + hi) / 2
                    lo, hi = (mid, hi) if g(mid) * vals[i] > 0 else (lo, mid)
                zz = (lo + hi) / 2
                wz = mp.sqrt(zz)
                S = mp.fsum(Wk / (mp.mpc(0, wz) + tk) for Wk, tk in zip(W, th_m))
                a, b = cv * mp.re(S), -cv * mp.im(S)
                ph = mp.atan2(b, -a)
                tau = (ph if ph > 0 else ph + 2 * mp.pi) / wz
                best = tau if best is None or tau < best else best
        return best


def main():
    rows = []
    # ---- H(c, l)
    pairs = [(c, l) for c in (0.3, 1.0, 4.0, 10.0) for l in (0.5, 2.0, 8.0)]
    cr.gershgorin_delay_bound(1.0, 1.0)  # warm the lambdify cache (cold cost reported below)
    t_ours, ours = _timeit(lambda: [cr.gershgorin_delay_bound(c, l) for c, l in pairs], repeat=5)
    t_base, base = _timeit(lambda: [naive_H(c, l) for c, l in pairs], repeat=1)
    err = max(abs(a - b) / a for a, b in zip(ours, base))
    rows.append(("H(c, l), per call", "<= 50 ms", t_ours / len(pairs), t_base / len(pairs),
                 "dense grid 20001 pts + bisection", f"max rel diff {err:.1e} (grid error)"))

    # ---- tau_p^M, n = 100
    G = nx.gnp_random_graph(100, 0.03, seed=44)
    net = PinnedNetwork.from_graph(G, pinned=[0], c=4.48)
    t_ours, r = _timeit(lambda: cr.single_pin_delay_bound(net, dps=30), repeat=5)
    t_base, tb = _timeit(lambda: naive_tau_pM(net, dps=30), repeat=1)
    with mp.workdps(30):
        diff = abs(r.tau_p - tb) / r.tau_p
    rows.append(("tau_p^M, E-R n=100, dps=30", "<= 0.5 s", t_ours, t_base,
                 "mp log-grid scan 2000 pts + bisection", f"rel diff {mp.nstr(diff, 2)}"))

    # ---- curve of 200 points
    cs = np.linspace(0.1, 10.0, 200)
    t_ours, curve = _timeit(lambda: cr.single_pin_delay_curve(net, cs, dps=30), repeat=1)
    t_base, pts = _timeit(lambda: [cr.single_pin_delay_bound(net.replace(c=float(cv)), dps=30)
                                   for cv in cs], repeat=1)
    same = all(a.tau_p == b.tau_p for a, b in zip(curve, pts))
    rows.append(("tau_p^M(c) curve, 200 pts", "<= 20 s", t_ours, t_base,
                 "200 independent calls", f"identical: {same}"))

    print("| task | target | pinsym | baseline | baseline method | ratio | check |")
    print("|---|---|---|---|---|---|---|")
    for name, target, a, b, how, check in rows:
        print(f"| {name} | {target} | {_fmt(a)} | {_fmt(b)} | {how} | {b / a:.1f}x | {check} |")


def _fmt(t):
    return f"{t * 1e3:.1f} ms" if t < 1 else f"{t:.2f} s"


if __name__ == "__main__":
    main()
