"""Tests of pinsym.parallel: where map_tasks evaluates, in which order, in which environment.

References: the plain list comprehension ``[fn(t) for t in tasks]`` and the process ids and
environment variables the workers report about themselves.
"""

import os
import time
from collections import OrderedDict

import pytest

from pinsym import parallel
from pinsym._env import DETERMINISTIC_ENV
from pinsym.errors import ParameterError
from pinsym.parallel import map_tasks, memoised_map

two_cpus = pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="a process pool needs two CPUs")


@two_cpus
def test_process_pool_workers_get_the_deterministic_environment():
    names = sorted(DETERMINISTIC_ENV)
    assert map_tasks(os.getenv, names, executor="processes") == [DETERMINISTIC_ENV[k] for k in names]


def _sleep(seconds):
    time.sleep(seconds)
    return os.getpid()


@two_cpus
def test_default_pools_only_work_that_pays_for_the_start_up(monkeypatch):
    parallel.shutdown()                                         # no pool running yet
    here = os.getpid()
    assert map_tasks(_sleep, [0.01] * 6) == [here] * 6          # 0.04 s left: stays here
    monkeypatch.setattr(parallel, "POOL_STARTUP_SECONDS", 0.01)  # now 4 x 0.05 s pays for it
    pids = map_tasks(_sleep, [0.05] * 6)
    assert pids[:2] == [here, here] and here not in pids[2:]
    parallel.shutdown()


@two_cpus
def test_unguarded_script_falls_back_to_serial(tmp_path):
    # a spawned worker re-imports an unguarded __main__; it stops at the sweep, the pool
    # breaks, and the parent evaluates the tasks itself with a warning
    import subprocess
    import sys

    script = tmp_path / "unguarded.py"
    script.write_text("import pinsym.parallel as par\n"
                      "print(par.map_tasks(abs, [-1, 2, -3], executor='processes'))\n")
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[-1] == "[1, 2, 3]"
    assert "guard" in run.stderr and "RuntimeWarning" in run.stderr


def test_map_tasks_serial_runs_in_process():
    square = lambda x: x * x                                    # noqa: E731  (does not pickle)
    assert map_tasks(square, range(10), executor="serial") == [x * x for x in range(10)]
    assert map_tasks(square, []) == []
    with pytest.raises(ParameterError, match="executor"):
        map_tasks(square, [1], executor="threads")
    with pytest.raises(ParameterError, match="executor"):
        map_tasks(square, [1], executor=4)


def test_memoised_map_computes_each_task_once_and_bounds_the_cache():
    calls = []

    def fn(task):
        calls.append(task["x"])
        return {"y": task["x"] ** 2}

    cache = OrderedDict()
    tasks = [{"x": 3}, {"x": 1}, {"x": 3}, {"x": 2}]
    assert memoised_map(fn, tasks, cache, executor="serial") == [{"y": x ** 2} for x in (3, 1, 3, 2)]
    assert calls == [3, 1, 2]                                    # the repeat is not recomputed
    assert memoised_map(fn, [{"x": 1}, {"x": 4}], cache, executor="serial", maxsize=3) == [{"y": 1}, {"y": 16}]
    assert calls == [3, 1, 2, 4]                                 # {"x": 1} came from the cache
    assert list(cache) == [(("x", 2),), (("x", 1),), (("x", 4),)]  # least recently used (3) dropped
    out = memoised_map(fn, [{"x": 2}], cache, executor="serial")
    out[0]["y"] = -1                                              # results are fresh dicts
    assert memoised_map(fn, [{"x": 2}], cache, executor="serial") == [{"y": 4}]


def _env_and_pid(name):
    return os.getenv(name), os.getpid()


@two_cpus
def test_the_pool_is_started_once_and_reused():
    parallel.shutdown()
    assert parallel.pool_status() == {}
    first = map_tasks(_env_and_pid, ["OMP_NUM_THREADS"] * 4, executor="processes")
    status = parallel.pool_status()
    assert status["workers"] >= 2 and status["maps"] == 1 and status["startup"] > 0
    second = map_tasks(_env_and_pid, ["OMP_NUM_THREADS"] * 4, executor="processes")
    # the same worker processes, each still in the deterministic environment
    assert {p for _, p in second} <= {p for _, p in first} and os.getpid() not in {p for _, p in second}
    assert {e for e, _ in first + second} == {DETERMINISTIC_ENV["OMP_NUM_THREADS"]}
    assert parallel.pool_status()["maps"] == 2 and parallel.pool_status()["tasks"] == 8
    # with the pool running, default maps use it for far less work than a start-up
    pids = map_tasks(_sleep, [0.02] * 8)
    assert os.getpid() not in pids[2:]
    parallel.shutdown()
    assert parallel.pool_status() == {}
    third = map_tasks(_env_and_pid, ["OMP_NUM_THREADS"] * 2, executor="processes")
    assert not {p for _, p in third} & {p for _, p in first}     # a new pool after shutdown
    parallel.shutdown()


@two_cpus
def test_a_broken_pool_is_replaced():
    parallel.shutdown()
    with pytest.warns(RuntimeWarning, match="pool broke"):
        with pytest.raises(SystemExit):
            # the fallback evaluates in this process, where the task exits: pytest sees it
            map_tasks(_exit_in_worker, [1, 2], executor="processes")
    assert parallel.pool_status() == {}
    assert map_tasks(abs, [-1, -2], executor="processes") == [1, 2]
    parallel.shutdown()


def _exit_in_worker(x):
    import multiprocessing

    if multiprocessing.parent_process() is not None:
        os._exit(3)
    raise SystemExit(x)


def _fails_on_two(task):
    x, label = task
    if x == 2:
        raise ParameterError(f"x: two is not allowed, got {x}")
    return x


@pytest.mark.parametrize("where", ["serial", "threads", pytest.param("processes", marks=two_cpus)])
def test_a_failed_task_says_which_task_and_keeps_its_type(where):
    import numpy as np
    from concurrent.futures import ThreadPoolExecutor

    tasks = [(0, "a"), (1, "b"), (2, np.zeros((4, 4))), (3, "d")]
    if where == "threads":
        with ThreadPoolExecutor(2) as pool, pytest.raises(ParameterError, match="two is not allowed") as info:
            map_tasks(_fails_on_two, tasks, executor=pool)
    else:
        with pytest.raises(ParameterError, match="two is not allowed") as info:
            map_tasks(_fails_on_two, tasks, executor=where)
    notes = getattr(info.value, "__notes__", [])
    assert any("task 2 of 4" in n and "<4x4 float64 array>" in n for n in notes), notes


def test_describe_task_is_short():
    import numpy as np
    import scipy.sparse as sp

    assert parallel.describe_task({"L": sp.eye(5, format="csr"), "c": 2.0}) == "{'L': <5x5 float64 sparse array>, 'c': 2.0}"
    assert len(parallel.describe_task(tuple(range(1000)), width=50)) <= 50
    assert parallel.describe_task((np.arange(3),)) == "(<3 int64 array>,)"


@pytest.mark.parametrize("where", ["serial", None, "threads"])
def test_progress_bar_counts_every_task_wherever_they_run(where, monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    import tqdm.auto

    seen = []

    class Bar:
        def __init__(self, total, desc, **kw):
            self.total, self.desc, self.n = total, desc, 0
            seen.append(self)

        def update(self, k):
            self.n += k

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

    monkeypatch.setattr(tqdm.auto, "tqdm", Bar)
    tasks = list(range(-5, 5))
    if where == "threads":
        with ThreadPoolExecutor(2) as pool:
            out = parallel.progress_map(abs, tasks, pool, progress=True, what="numbers")
    else:
        out = parallel.progress_map(abs, tasks, where, progress=True, what="numbers")
    assert out == [abs(t) for t in tasks]
    assert [(b.desc, b.total, b.n) for b in seen] == [("numbers", 10, 10)]


def _sigint_handler(_):
    import signal

    return signal.getsignal(signal.SIGINT) == signal.SIG_IGN, os.getpid()


def _sigint_self(_):
    import signal

    os.kill(os.getpid(), signal.SIGINT)  # what an interrupt of the whole process group does
    time.sleep(0.05)
    return os.getpid()


def _mark(task):
    folder, i, seconds = task
    time.sleep(seconds)
    open(os.path.join(folder, f"{i}"), "w").close()
    return i


@two_cpus
def test_pool_workers_ignore_an_interrupt_and_the_parent_drops_the_rest(tmp_path):
    # Ctrl-C (or Jupyter's interrupt, or nbclient shutting a kernel down) signals the whole
    # process group: the workers ignore it (no KeyboardInterrupt traceback from their idle
    # wait, no broken pool), the parent stops the map and cancels the tasks not yet started
    parallel.shutdown()
    flags = map_tasks(_sigint_handler, [0, 1], executor="processes")
    assert all(ignored for ignored, _ in flags) and os.getpid() not in {p for _, p in flags}
    pids = map_tasks(_sigint_self, [0, 1, 2], executor="processes")
    assert os.getpid() not in pids and parallel.pool_status()["maps"] == 2  # the same pool
    workers = parallel.pool_status()["workers"]

    def interrupt(_):
        raise KeyboardInterrupt

    tasks = [(str(tmp_path), 0, 0.0)] + [(str(tmp_path), i, 0.2) for i in range(1, 31)]
    with pytest.raises(KeyboardInterrupt):
        parallel._pool_map(_mark, tasks, workers, tick=interrupt)
    # the pool runs its queue in order: once this map is done, every task of the interrupted
    # one that was not cancelled has run.  Those are the ones already handed to the workers
    # (running, or in the executor's call queue of workers + 1)
    assert map_tasks(abs, [-1, -2], executor="processes") == [1, 2]
    assert len(list(tmp_path.iterdir())) <= 1 + 2 * workers + 1 < len(tasks)
    parallel.shutdown()
