"""Benchmark of pinsym.simulate (run by hand: ``python benchmarks/bench_simulate.py``).

Prints a markdown table: run times against the targets of issue 4, the peak memory of the
sparse run (tracemalloc) against the size of its history window, and a comparison with a
straightforward scipy baseline (``solve_ivp`` RK45 by the method of steps, the delayed values
taken from the dense output of the previous interval) on the n = 100 case.
"""

import time
import tracemalloc

import networkx as nx
import numpy as np
from scipy.integrate import solve_ivp

from pinsym.model import PinnedNetwork
from pinsym._integrator import History as _History, Stepper as _Stepper
from pinsym.simulate import simulate

SEED = 1


def er_network(n, mean_degree, fraction, c, tau_r, tau_p, seed=SEED):
    """E-R graph G(n, mean_degree / (n - 1)) restricted to its largest component, a fraction pinned."""
    p = mean_degree / (n - 1)
    G = nx.gnp_random_graph(n, p, seed=seed) if n <= 2000 else nx.fast_gnp_random_graph(n, p, seed=seed)
    G = G.subgraph(max(nx.connected_components(G), key=len)).copy()
    nodes = sorted(G)
    pins = np.random.default_rng(seed).choice(nodes, int(round(fraction * len(nodes))), replace=False)
    return PinnedNetwork.from_graph(G, pinned=pins.tolist(), c=c, tau_r=tau_r, tau_p=tau_p,
                                    nodelist=nodes, sparse=n > 1000)


def best_of(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def baseline_solve_ivp(net, history, t_end, rtol=1e-9, atol=1e-12):
    """RK45 per interval of length tau_min; delayed values from the previous intervals' dense output."""
    K = np.asarray(net.degrees)
    A = net.A
    d = np.asarray(net.pinned_mask)
    c, tr, tp = net.c, net.tau_r, net.tau_p
    width = min(t for t in (tr, tp) if t > 0)
    pieces = []          # (t0, t1, OdeSolution)

    def y_at(t):
        if t <= 0:
            return history
        for t0, t1, sol in reversed(pieces):
            if t >= t0:
                return sol(t)
        return history

    def rhs(t, y):
        return -K * y + A @ y_at(t - tr) - c * d * y_at(t - tp)

    y = history.copy()
    t0 = 0.0
    while t0 < t_end - 1e-12:
        t1 = min(t0 + width, t_end)
        sol = solve_ivp(rhs, (t0, t1), y, method="RK45", rtol=rtol, atol=atol, dense_output=True)
        pieces.append((t0, t1, sol.sol))
        if len(pieces) > 64:           # the delays reach back at most max(tau) / width intervals
            pieces.pop(0)
        y = sol.y[:, -1]
        t0 = t1
    return y


def main():
    rows = []
    # n = 100, the paper's setting (mean degree 3.4, 30 pinned, c = 0.1)
    for tr, tp in [(0.1, 0.1), (0.1, 0.3), (0.0, 0.1)]:
        net = er_network(100, 3.4, 0.3, 0.1, tr, tp)
        t, _ = best_of(lambda: simulate(net, 1000.0, dt=0.01, history=1.0, store_every=100), 3)
        rows.append((f"E-R n={net.n}, dense, tau_r={tr}, tau_p={tp}", net.n, 1000.0, 0.01, t,
                     "<= 1 s" if (tr, tp) == (0.1, 0.1) else "-", "-"))
    # n = 10^4 sparse, mean degree 3.4, 30 % pinned
    for tr, tp in [(0.1, 0.1), (0.1, 0.3), (0.0, 0.1)]:
        net = er_network(10_000, 3.4, 0.3, 0.1, tr, tp)
        t, _ = best_of(lambda: simulate(net, 100.0, dt=0.01, history=1.0, store_every=1000), 1)
        tracemalloc.start()
        simulate(net, 100.0, dt=0.01, history=1.0, store_every=1000)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        st = _Stepper(net, 0.01, _History(1.0, net.n, 0.0, 1.0))
        window = st.Ybuf.nbytes + st.Fbuf.nbytes
        rows.append((f"E-R n={net.n}, sparse, tau_r={tr}, tau_p={tp}", net.n, 100.0, 0.01, t,
                     "<= 10 s" if (tr, tp) == (0.1, 0.1) else "-",
                     f"{peak / 1e6:.1f} MB (window {window / 1e6:.1f} MB, L {net.L.data.nbytes * 2 / 1e6:.1f} MB)"))

    print("| case | n | t_end | dt | time (s) | target | peak memory |")
    print("|---|---|---|---|---|---|---|")
    for name, n, te, dt, t, target, mem in rows:
        print(f"| {name} | {n} | {te:g} | {dt:g} | {t:.3f} | {target} | {mem} |")

    # baseline comparison on the n = 100 case, shorter horizon
    print()
    print("| n=100, t_end=50 | time (s) | max abs difference to pinsym dt=0.01 |")
    print("|---|---|---|")
    net = er_network(100, 3.4, 0.3, 0.1, 0.1, 0.1)
    rng = np.random.default_rng(SEED)
    x0 = rng.standard_normal(net.n)
    t_end = 50.0
    t_ps, traj = best_of(lambda: simulate(net, t_end, dt=0.01, history=x0, store_every=5000), 3)
    t_bl, y_bl = best_of(lambda: baseline_solve_ivp(net, x0, t_end), 1)
    fine = simulate(net, t_end, dt=0.0025, history=x0, store_every=20000).x[-1]
    print(f"| pinsym simulate (RK4, dt=0.01) | {t_ps:.3f} | 0 |")
    print(f"| solve_ivp RK45 + dense-output history (rtol 1e-9, atol 1e-12) | {t_bl:.3f} | "
          f"{np.abs(y_bl - traj.x[-1]).max():.2e} |")
    print(f"| pinsym simulate (RK4, dt=0.0025), accuracy check | - | {np.abs(fine - traj.x[-1]).max():.2e} |")
    print()
    print(f"speed ratio baseline / pinsym: {t_bl / t_ps:.1f}; |x(t_end)| = {np.abs(traj.x[-1]).max():.3g}")


if __name__ == "__main__":
    main()
