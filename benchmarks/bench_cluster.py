"""Benchmark of an ensemble on a ``dask.distributed`` cluster: 1 against 2 local workers.

Run: ``python benchmarks/bench_cluster.py [--networks N] [--n NODES]`` (needs the
``distributed`` extra).  Prints a markdown table.

The ensemble is the README's example: the certified delay margin in ``tau_p``
(:func:`pinsym.delay_margin`) of ``N`` random networks (connected ``G(n, p)`` draws of mean
degree about 3.4, 30 % of the nodes pinned at random, ``c = 2``), one task per network
through :func:`pinsym.parallel.map_tasks`.  It runs in the same run

* in this process (``executor="serial"``: the baseline),
* on a ``LocalCluster`` of 1 worker process and then of 2 (one thread each, started with
  :data:`pinsym.parallel.DASK_WORKER_ENVIRON`), the cluster's start-up timed apart,

and checks that the three give the same margins, bit for bit.  The speed-up column is the
serial time over the cluster's.  A 2-core machine gives at most 2x; the workers' start-up
(spawning them, importing pinsym there) is the ``start s`` column, paid once per cluster.
"""

import argparse
import time

import numpy as np

import pinsym as ps


def margin(task):
    """One network of the ensemble: its certified delay margin in tau_p (a module-level task)."""
    seed, n, mean_degree = task
    G, used = ps.graphs.connected_gnp(n, mean_degree / (n - 1), seed=seed)
    net = ps.PinnedNetwork.from_graph(G, pinned=ps.graphs.pin_random(n, 0.3, used), c=2.0)
    return ps.delay_margin(net).value


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--networks", type=int, default=100)
    ap.add_argument("--n", type=int, default=60)
    args = ap.parse_args()
    import dask
    from dask.distributed import Client, LocalCluster

    # seeds 1000 apart: connected_gnp moves to the next seed until a draw is connected
    tasks = [(1000 * i, args.n, 3.4) for i in range(args.networks)]
    t0 = time.perf_counter()
    serial = ps.parallel.map_tasks(margin, tasks, executor="serial")
    t_serial = time.perf_counter() - t0
    rows = [("this process (serial)", 1, 0.0, t_serial, 1.0, True)]
    for workers in (1, 2):
        t0 = time.perf_counter()
        with dask.config.set({"distributed.nanny.pre-spawn-environ": ps.parallel.DASK_WORKER_ENVIRON}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=50)
        client = Client(cluster)
        client.run(lambda: __import__("pinsym"))          # import pinsym on every worker
        t_start = time.perf_counter() - t0
        t0 = time.perf_counter()
        out = ps.parallel.map_tasks(margin, tasks, executor=client)
        t_run = time.perf_counter() - t0
        client.close()
        cluster.close()
        rows.append((f"LocalCluster, {workers} worker(s)", workers, t_start, t_run, t_serial / t_run,
                     bool(np.array_equal(out, serial))))
    print(f"Ensemble: {args.networks} networks of n = {args.n} (mean degree 3.4, 30 % pinned, c = 2), "
          f"certified delay margin each; median margin {np.median(serial):.6g}\n")
    print("| where | workers | start s | run s | speed-up | same margins |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, w, ts, tr, sp, same in rows:
        print(f"| {name} | {w} | {ts:.1f} | {tr:.1f} | {sp:.2f} | {same} |")


if __name__ == "__main__":
    main()
