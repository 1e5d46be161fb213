"""Benchmark of the exact stability charts against a grid of certified root counts.

Run: ``python benchmarks/bench_charts.py [--quick]``.  Prints a markdown table.

For each network and plane, :func:`pinsym.stability_chart` (crossing curves, regions, the
certified counts of every region of at least ``min_cells`` cells) is timed against the
baseline a user would otherwise write, in the same run: :func:`pinsym.count_roots_right_of`
on a coarse grid of the window (TRACE-DDE's approach of gridding a plane), ``GRID`` points.
The columns: the chart's time, curves, regions and certified regions; the grid's time; the
ratio grid / chart; and the grid points whose count disagrees with the chart's region at that
point (points within one cell of a curve, where the cell's centre may lie across it, are left
out), as a check that the two agree.

Both run in this process with the library's own BLAS thread setting (the default
environment).
"""

import argparse
import time

import networkx as nx
import numpy as np

import pinsym as ps


def cases(quick):
    one = ps.PinnedNetwork([[0.0]], pinned=[0], c=1.0)
    path2 = ps.PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=2.0, tau_r=0.5, tau_p=0.5)
    ring = ps.PinnedNetwork.from_graph(nx.cycle_graph(20), pinned=[0, 10], c=1.0, tau_r=0.3)
    grid = ps.PinnedNetwork.from_graph(nx.convert_node_labels_to_integers(nx.grid_2d_graph(6, 6)),
                                       pinned=[0, 35], c=2.0, tau_r=0.1)
    star = ps.PinnedNetwork.from_graph(nx.star_graph(30), pinned=list(range(1, 31)), c=1.0, tau_r=0.1)
    out = [("one node", one, ("c", 0.5, 4.0), ("tau_p", 0.0, 4.0)),
           ("path:2", path2, ("tau_r", 0.0, 6.0), ("tau_p", 0.0, 6.0)),
           ("ring:20", ring, ("c", 0.2, 8.0), ("tau_p", 0.0, 3.0)),
           ("grid 6x6", grid, ("tau_r", 0.0, 3.0), ("tau_p", 0.0, 3.0)),
           ("star:30 leaves", star, ("c", 0.2, 8.0), ("tau_p", 0.0, 3.0))]
    if not quick:
        net, _ = ps.paper.network()
        out.append(("paper n=100", net, ("c", 0.1, 10.0), ("tau_p", 0.0, 0.3)))
    return out


def dense_polyline(x, y, per=20):
    """The polyline's points with ``per`` points on each segment (distances to it, not to its
    vertices)."""
    t = np.linspace(0.0, 1.0, per, endpoint=False)
    px = (x[:-1, None] + t * np.diff(x)[:, None]).ravel()
    py = (y[:-1, None] + t * np.diff(y)[:, None]).ravel()
    return np.append(px, x[-1]), np.append(py, y[-1])


def at(net, x, y, xv, yv):
    return net.replace(**{x[0]: float(xv), y[0]: float(yv)})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small networks only")
    ap.add_argument("--grid", type=int, default=20, help="baseline grid points per axis (default 20)")
    args = ap.parse_args()
    print("| network | plane | chart s | curves | regions | certified | grid s | grid / chart | disagreements |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, net, x, y in cases(args.quick):
        t0 = time.perf_counter()
        ch = ps.stability_chart(net, x=x, y=y, resolution=(100, 75), min_cells=20)
        t_chart = time.perf_counter() - t0
        gx = np.linspace(x[1], x[2], args.grid + 2)[1:-1]
        gy = np.linspace(y[1], y[2], args.grid + 2)[1:-1]
        t0 = time.perf_counter()
        counts = [[ps.count_roots_right_of(at(net, x, y, a, b)) for a in gx] for b in gy]
        t_grid = time.perf_counter() - t0
        hx, hy = (x[2] - x[1]) / ch.xs.size, (y[2] - y[1]) / ch.ys.size
        dense = [dense_polyline(c.x, c.y) for c in ch.curves]
        bad = checked = 0
        for i, b in enumerate(gy):
            for j, a in enumerate(gx):
                near = min((np.abs((px - a) / hx) + np.abs((py - b) / hy)).min() for px, py in dense) \
                    if dense else np.inf
                if near < 1.0:
                    continue
                checked += 1
                bad += ch.count_at(a, b) != counts[i][j]
        print(f"| {name} | ({x[0]}, {y[0]}) | {t_chart:.2f} | {len(ch.curves)} | {len(ch.counts)} | "
              f"{sum(ch.confirmed)} | {t_grid:.2f} | {t_grid / t_chart:.1f} | {bad} of {checked} |", flush=True)


if __name__ == "__main__":
    main()
