"""How often the uncertified search misses the dominant root (run by hand:
``python benchmarks/bench_coverage.py [--networks 150] [--sizes 5 40] [--margins]``).

With ``--margins``: how often the delay margin in ``tau_p`` without certificate
(``delay_margin(net, verify=False)``) differs from the certified one (``verify=True``), on the
same random networks (those whose certified margin is a crossing), with the median times.

Random networks (G(n, p) with n in [5, 40) by default, directed or not, every source component
and one to three more nodes pinned, c in [0.1, 8], tau_r in [0, 1], tau_p in [0, 2]; seeded).
The reference is the certified ``dominant_root(net, verify=True)`` (collocation search checked
by the argument-principle count); cases the certificate cannot afford are skipped.  Rows:
``verify=False`` with ``pinsym.spectrum.UNCERTIFIED_EXTRA_DISCS`` = 0 (the first Arnoldi disc
only; the default) or = 4, with or without the check against the rightmost collocation
eigenvalues (``pinsym.spectrum.search.RIGHTWARD_CHECK``; on by default), each with its number of wrong dominant roots (real
part off by more than 1e-8 relative) and its median time per network.  The results kept between calls
(``pinsym.spectrum.memo``) are forgotten before each uncertified call, which would otherwise
return the certified reference.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings


def networks(count, sizes=(5, 40)):
    import networkx as nx
    import numpy as np

    import pinsym as ps

    rng = np.random.default_rng(7)
    for _ in range(count):
        n = int(rng.integers(*sizes))
        directed = bool(rng.integers(2))
        # mean degree 2 to 16 (small networks: edge probability 0.05 to 0.4, as before)
        prob = rng.uniform(0.05, 0.4) if sizes[1] <= 40 else rng.uniform(2.0, 16.0) / n
        G = nx.gnp_random_graph(n, prob, seed=int(rng.integers(10 ** 6)), directed=directed)
        probe = ps.PinnedNetwork.from_graph(G)
        extra = rng.choice(n, int(rng.integers(1, 4)), replace=False).tolist()
        pinned = sorted({comp[0] for comp in probe.source_components()} | set(extra))
        yield ps.PinnedNetwork.from_graph(G, pinned=pinned, c=float(rng.uniform(0.1, 8)),
                                          tau_r=float(rng.uniform(0, 1)), tau_p=float(rng.uniform(0, 2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--networks", type=int, default=150)
    ap.add_argument("--sizes", type=int, nargs=2, default=(5, 40), metavar=("MIN", "MAX"),
                    help="node counts drawn from [MIN, MAX) (default 5 40; above 40 the mean "
                         "degree is drawn from [2, 16])")
    ap.add_argument("--margins", action="store_true",
                    help="compare delay margins (verify=False against verify=True) instead")
    args = ap.parse_args()

    import pinsym as ps
    from pinsym import spectrum

    if args.margins:
        return margins(args)

    refs = []
    for net in networks(args.networks, tuple(args.sizes)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                refs.append((net, ps.dominant_root(net, verify=True).value))
            except ps.PinsymError:
                continue
    from pinsym.spectrum import search

    default_discs, default_check = spectrum.UNCERTIFIED_EXTRA_DISCS, search.RIGHTWARD_CHECK
    print("| extra discs | rightward check | wrong dominant root | networks | median time (verify=False) |")
    print("|---|---|---|---|---|")
    try:
        for discs, rightward in ((0, False), (4, False), (0, True), (4, True)):
            spectrum.UNCERTIFIED_EXTRA_DISCS = discs
            search.RIGHTWARD_CHECK = rightward
            wrong, times = 0, []
            for net, ref in refs:
                spectrum.cache_clear()  # the search from scratch, not the certified result kept
                t0 = time.perf_counter()
                r = ps.dominant_root(net, verify=False).value
                times.append(time.perf_counter() - t0)
                wrong += abs(r.real - ref.real) > 1e-8 * max(1.0, abs(ref))
            print(f"| {discs} | {'yes' if rightward else 'no'} | {wrong} | {len(refs)} | "
                  f"{statistics.median(times) * 1e3:.1f} ms |", flush=True)
    finally:
        spectrum.UNCERTIFIED_EXTRA_DISCS, search.RIGHTWARD_CHECK = default_discs, default_check


def margins(args):
    """The ``--margins`` table."""
    import pinsym as ps
    from pinsym import spectrum

    wrong, skipped, rows = [], 0, []
    for i, net in enumerate(networks(args.networks, tuple(args.sizes))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            spectrum.cache_clear()
            t0 = time.perf_counter()
            try:
                ref = ps.delay_margin(net, verify=True, max_seconds=120)
            except ps.PinsymError:
                skipped += 1
                continue
            t1 = time.perf_counter()
            if not ref.is_crossing:
                skipped += 1
                continue
            spectrum.cache_clear()  # the search from scratch, not the certified results kept
            t2 = time.perf_counter()
            try:
                got = ps.delay_margin(net, verify=False).value
            except ps.PinsymError as exc:
                got = f"{type(exc).__name__}"
            t3 = time.perf_counter()
        rows.append((t1 - t0, t3 - t2))
        if not (isinstance(got, float) and abs(got - ref.value) <= 1e-9 * ref.value):
            # the third opinion: the frequency sweep cannot step over a window of instability,
            # which the certified march can
            try:
                sweep = ps.delay_margin(net, method="sweep", max_seconds=120).value
            except ps.PinsymError as exc:
                sweep = f"{type(exc).__name__}"
            wrong.append({"network": i, "n": net.n, "without certificate": got,
                          "certified march": ref.value, "sweep": sweep})
    print("| margins compared | differ from the certified march by > 1e-9 (relative) | skipped (no certified crossing) | "
          "median certified | median without certificate |")
    print("|---|---|---|---|---|")
    print(f"| {len(rows)} | {len(wrong)} | {skipped} | "
          f"{statistics.median([a for a, _ in rows]):.2f} s | {statistics.median([b for _, b in rows]):.2f} s |")
    for w in wrong:
        print("differs:", w)


if __name__ == "__main__":
    main()
