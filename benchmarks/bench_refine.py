"""Benchmark of ``pinsym.refine`` (run by hand: ``python benchmarks/bench_refine.py``).

Cases: random 3-regular graphs (networkx, seed 1) of n = 100, 300, 1000 nodes, stored sparse,
30 % of the nodes pinned (``pin_random(n, 0.3, seed=0)``), c = 2, tau_r = 0.5, tau_p = 1; the
start is ``dominant_root(net, verify=False)``.

Columns: n; wall seconds of the python-flint refinement at ``--dps`` digits
(``highprec._refine_ball``: the value that ``refine`` returns and its certified radius); the
significant digits that radius guarantees (``-`` if uncertified); ``|z - z'| / max(1, |z|)``
against a second python-flint refinement at ``dps + 20`` digits; and, for n <= ``--mpmath-max-n``
(the mpmath loop costs O(n^3) multiprecision operations per step: minutes from n = 300), the
seconds of the mpmath loop in the same run, its agreement with the ``dps + 20`` value, and the
ratio mpmath / flint.
"""

from __future__ import annotations

import argparse
import time


def build(n):
    import networkx as nx

    import pinsym as ps

    G = nx.random_regular_graph(3, n, seed=1)
    return ps.PinnedNetwork.from_graph(G, pinned=ps.pin_random(n, 0.3, seed=0), c=2.0, tau_r=0.5, tau_p=1.0,
                                       sparse=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 300, 1000])
    ap.add_argument("--dps", type=int, default=40)
    ap.add_argument("--mpmath-max-n", type=int, default=100)
    args = ap.parse_args(argv)

    import mpmath as mp

    import pinsym as ps
    from pinsym._delta import CharacteristicMatrix
    from pinsym.spectrum.highprec import _digits, _refine_ball
    from pinsym.spectrum.polish import _refine_mpmath

    dps = args.dps

    def rel(a, b):
        with mp.workdps(dps + 30):
            return float(abs(a - b) / max(1, abs(b)))

    head = (f"{'n':>5} {'flint s':>8} {'digits':>6} {'vs dps+20':>10} {'mpmath s':>9} {'mp vs dps+20':>12}"
            f" {'ratio':>7}")
    print(f"refine at dps = {dps}: random 3-regular, 30 % pinned, c = 2, tau_r = 0.5, tau_p = 1")
    print(head)
    print("-" * len(head))
    for n in args.sizes:
        net = build(n)
        prob = CharacteristicMatrix.from_network(net)
        lam0 = ps.dominant_root(net, verify=False).value
        t0 = time.perf_counter()
        z, radius = _refine_ball(prob, lam0, dps, 50)
        tf = time.perf_counter() - t0
        z20, _ = _refine_ball(prob, lam0, dps + 20, 50)
        digits = _digits(z, radius)
        row = f"{n:>5} {tf:>8.2f} {digits if digits is not None else '-':>6} {rel(z, z20):>10.1e}"
        if n <= args.mpmath_max_n:
            t0 = time.perf_counter()
            zm = _refine_mpmath(prob, lam0, dps, 50)
            tm = time.perf_counter() - t0
            row += f" {tm:>9.2f} {rel(zm, z20):>12.1e} {tm / tf:>7.0f}"
        else:
            row += f" {'-':>9} {'-':>12} {'-':>7}"
        print(row, flush=True)


if __name__ == "__main__":
    main()
