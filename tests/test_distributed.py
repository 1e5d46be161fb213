"""Sweeps, boundaries and pin sets on a ``dask.distributed`` cluster (the ``distributed`` extra).

A ``LocalCluster`` of two worker processes (one thread each, started with
:data:`pinsym.parallel.DASK_WORKER_ENVIRON`: the deterministic environment of the notebook
kernels and the default pool, and glibc's heap trimmed above 64 MiB) runs
the same tasks as this process.  The reference is the serial run of each computation: the
results must be the same numbers, bit for bit, in the same order (every task is
deterministic plain data), and a failed task must raise its own error naming it.
"""

import pickle

import networkx as nx
import numpy as np
import pytest

import pinsym as ps
from pinsym import parallel
from pinsym._env import DETERMINISTIC_ENV
from pinsym.boundaries import stability_boundary
from pinsym.errors import ParameterError
from pinsym.paper import panels
from pinsym.paper.panels import small_c_panel

distributed = pytest.importorskip("distributed", reason="the 'distributed' extra (pip install -e '.[distributed]')")


@pytest.fixture(scope="module")
def client():
    import dask

    with dask.config.set({"distributed.nanny.pre-spawn-environ": parallel.DASK_WORKER_ENVIRON}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=50)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _tree_net(c):
    G = nx.balanced_tree(2, 2)
    return ps.PinnedNetwork.from_graph(G, pinned=[0, 4], c=c, tau_r=0.1)


def test_the_workers_run_in_the_deterministic_environment(client):
    import os

    # (PYTHONHASHSEED: distributed fixes its own, the same in every worker)
    names = sorted(k for k in parallel.DASK_WORKER_ENVIRON if k != "PYTHONHASHSEED")
    seen = client.run(lambda: [os.getenv(k) for k in names])
    want = [str(parallel.DASK_WORKER_ENVIRON[k]) for k in names]
    assert len(seen) == 2 and all(v == want for v in seen.values())
    assert set(DETERMINISTIC_ENV) - {"PYTHONHASHSEED"} <= set(names)
    assert len(set(map(tuple, client.run(lambda: [os.getenv("PYTHONHASHSEED")]).values()))) == 1


def test_a_stability_boundary_on_the_cluster_is_the_serial_one(client):
    cs = np.geomspace(6.0, 1.5, 5)
    serial = stability_boundary(_tree_net, cs, executor="serial")
    cluster = stability_boundary(_tree_net, cs, executor=client)
    assert np.array_equal(serial.values, cluster.values) and np.array_equal(serial.omegas, cluster.omegas)
    assert [(p.bracket, p.evaluations, p.method) for p in serial.points] == \
        [(p.bracket, p.evaluations, p.method) for p in cluster.points]


def test_an_ensemble_on_the_cluster_is_the_serial_one(client):
    # a small ensemble: one random G(n, p) draw per point of the small-c panel, each point a
    # certified dominant root and a Lyapunov estimate from simulation
    values = [0.3, 0.05, 0.2, 0.1]
    kw = dict(n=12, mean_degree=4.0, f=0.25, lyapunov=True)
    panels._CACHE.clear()
    serial = small_c_panel("c", values, executor="serial", **kw)
    panels._CACHE.clear()
    cluster = small_c_panel("c", values, executor=client, **kw)
    panels._CACHE.clear()
    for field in ("values", "estimate", "estimate2", "lyapunov", "exact", "multiplicity", "graph_seed"):
        np.testing.assert_array_equal(getattr(cluster, field), getattr(serial, field), err_msg=field)


def test_pin_sets_on_the_cluster_are_the_serial_ones(client, monkeypatch):
    from pinsym import design

    monkeypatch.setattr(design, "MARGIN_CHUNK", 5)
    G = nx.lollipop_graph(5, 4)
    rng = np.random.default_rng(2)
    sets = [sorted(rng.choice(9, size=2, replace=False).tolist()) for _ in range(12)]
    a, _ = ps.evaluate_pin_sets(G, sets, c=2.0, executor="serial")
    b, _ = ps.evaluate_pin_sets(G, sets, c=2.0, executor=client)
    c, _ = ps.evaluate_pin_sets(G, sets, c=2.0, executor=client.get_executor())
    assert np.array_equal(a, b) and np.array_equal(a, c)


def _fails_on_two(x):
    if x == 2:
        raise ParameterError(f"x: two is not allowed, got {x}")
    return x * x


def test_a_failed_task_on_the_cluster_names_the_task(client):
    assert parallel.map_tasks(_fails_on_two, [0, 1, 3], executor=client) == [0, 1, 9]
    with pytest.raises(ParameterError, match="two is not allowed") as info:
        parallel.map_tasks(_fails_on_two, [0, 1, 2, 3], executor=client)
    assert any("task 2 of 4" in n for n in getattr(info.value, "__notes__", []))


def test_networks_pickle_with_their_labels():
    G = nx.relabel_nodes(nx.path_graph(4), dict(enumerate("abcd")))
    net = ps.PinnedNetwork.from_graph(G, pinned=["b"], c=2.0, tau_r=0.1, tau_p=0.3)
    back = pickle.loads(pickle.dumps(net))
    assert back.nodes == net.nodes and back.pinned == net.pinned
    assert (back.c, back.tau_r, back.tau_p) == (net.c, net.tau_r, net.tau_p)
    assert np.array_equal(np.asarray(back.L), np.asarray(net.L)) and not back.L.flags.writeable
    sparse = ps.PinnedNetwork.from_graph(nx.cycle_graph(6), pinned=[0], c=1.0, sparse=True)
    assert (pickle.loads(pickle.dumps(sparse)).L != sparse.L).nnz == 0
