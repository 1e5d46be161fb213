"""Map a function over tasks of plain data on an executor: the machinery of every sweep.

=============================  ==============================================================
:func:`map_tasks`              ``[fn(t) for t in tasks]`` on an executor; the default: a
                               spawn-context process pool when there are enough tasks to pay
                               for its start-up (:data:`POOL_STARTUP_SECONDS`), started once
                               and reused by every later call
:func:`memoised_map`           :func:`map_tasks` over tasks that are dicts of plain data,
                               remembering each result in a bounded cache keyed on the task
:func:`pool_status`,           the shared pool: workers, measured start-up, maps and tasks
:func:`shutdown`               run; stop it (also at exit)
=============================  ==============================================================

Every task is plain data (integers, floats, strings, tuples of them), so a sweep runs
unchanged on any :class:`concurrent.futures.Executor` (a spawn-context process pool, or a
``dask.distributed`` ``Client.get_executor()``); results come back in the order of the
tasks, so a sweep gives the same numbers on every executor.  The default pool starts its
workers with :data:`pinsym._env.DETERMINISTIC_ENV` (one BLAS thread, as the notebook
kernels), so their numbers are bit-for-bit those of the serial path.

Users: :func:`pinsym.charts.stability_boundary` and the Section V panels of
:mod:`pinsym.paper`.  This module imports only :mod:`pinsym._env` and :mod:`pinsym.errors`,
so any layer above the model may use it.

Examples
--------
>>> from collections import OrderedDict
>>> map_tasks(abs, [-1, 2, -3])                  # microseconds of work: no pool
[1, 2, 3]
>>> cache = OrderedDict()
>>> double = lambda task: {"x": 2 * task["x"]}
>>> memoised_map(double, [{"x": 1}, {"x": 2}, {"x": 1}], cache, executor="serial")
[{'x': 2}, {'x': 4}, {'x': 2}]
>>> len(cache)                                   # the repeated task was computed once
2
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ._env import DETERMINISTIC_ENV, _deterministic_environ
from .errors import ParameterError, PinsymError

__all__ = ["POOL_STARTUP_SECONDS", "POOL_DISPATCH_SECONDS", "POOL_TASK_SECONDS", "DASK_WORKER_ENVIRON", "map_tasks", "memoised_map", "progress_map",
           "pool_status", "shutdown", "describe_task"]

#: What a process pool costs before it computes anything, in seconds: spawning the workers,
#: importing pinsym in them (numpy, scipy, sympy, mpmath, networkx) and the first-call set-up
#: of the engine there.  Measured on the 2-core machine the notebooks are timed on: a pool of 2
#: spawned workers mapping ``abs`` takes 3.0 s; the 100 root-count certificates of
#: ``rank_pins`` on the paper's network take 5.8 s serial and 10.4 s on a fresh 2-worker pool
#: (``benchmarks/bench_design.py``), i.e. about 7 s of start-up for real engine tasks.  With
#: ``w`` workers a pool saves ``(1 - 1/w)`` of the work, so ``executor=None`` starts one only
#: when the remaining work, estimated from the fastest task so far, exceeds ``w / (w - 1)``
#: times this.
POOL_STARTUP_SECONDS = 6.0
#: What a map costs on the shared pool once its workers run (:func:`pool_status`): handing the
#: tasks over and collecting the results, per map and per task.  Measured on the same
#: machine with ``abs`` as the task: 1.4 ms for 2 tasks, 9.7 ms for 20, 94 ms for 200 (about
#: 0.5 ms a task); these are twice that.
POOL_DISPATCH_SECONDS = 0.005
POOL_TASK_SECONDS = 0.001
#: The environment to start ``dask.distributed`` workers with: the deterministic one (one
#: BLAS thread) and glibc's heap trimmed only above 64 MiB.  Dask's nanny sets
#: ``MALLOC_TRIM_THRESHOLD_=65536`` by default, which also freezes glibc's mmap threshold:
#: every array above 128 KiB is then mapped and unmapped anew, and pinsym's tasks ran 1.3-1.5x
#: slower in a worker than in this process (12 delay margins of n = 60: 18.2 s against
#: 13.8 s in a plain process with that variable, 13.9 s with 64 MiB).  Use it as
#: ``dask.config.set({"distributed.nanny.pre-spawn-environ": DASK_WORKER_ENVIRON})`` before
#: starting a ``LocalCluster``, or export it before ``dask worker``.
DASK_WORKER_ENVIRON = {**DETERMINISTIC_ENV, "MALLOC_TRIM_THRESHOLD_": str(64 * 1024 * 1024)}


def map_tasks(fn, tasks, executor=None):
    """``[fn(t) for t in tasks]``, evaluated where ``executor`` says; results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function (it must pickle for a process pool), plain data in and out.
    tasks : iterable
        Its arguments, one per call.
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        ``None`` (default): the tasks are evaluated in this process and timed; from the
        third on, as soon as the remaining ones would take more than
        ``w / (w - 1) * POOL_STARTUP_SECONDS`` here (estimated from the fastest task so far,
        so that first-call set-up does not count; ``w = min(os.cpu_count(), remaining
        tasks)``), i.e. as soon as ``w`` workers would save more than they cost to start, the
        rest go to the shared spawn-context :class:`~concurrent.futures.ProcessPoolExecutor`
        of ``w`` workers.  That pool is started once and reused by later calls (until
        :func:`shutdown`, or the exit of this process); while it runs, the cost to beat is
        only handing the tasks over (:data:`POOL_DISPATCH_SECONDS` +
        :data:`POOL_TASK_SECONDS` a task).  Never a pool with one CPU or inside a worker
        process.  ``"serial"``: this process.  ``"processes"``: the shared pool for every task
        (at least two workers).  A ``dask.distributed`` ``Client`` runs them on its cluster
        (through ``client.get_executor()``).  Any other object with a ``map`` method (a
        process or thread pool, ``Client.get_executor()``) is used as is.

    Returns
    -------
    list

    Raises
    ------
    ParameterError
        If ``executor`` is none of the above.
    Exception
        Whatever a task raised, wherever it ran, with a note naming the task (its index and
        its parameters, :func:`describe_task`); the tasks after it are not awaited.
    PinsymError
        If called while a spawned worker imports an unguarded ``__main__`` (see Notes).

    See Also
    --------
    memoised_map : the same, remembering each task's result.

    Notes
    -----
    The pool's workers are started with :data:`pinsym._env.DETERMINISTIC_ENV` in their
    environment (one BLAS thread), so they round exactly as a notebook kernel does and the
    results do not depend on where they were computed.  A spawned worker imports the
    ``__main__`` module of a script again: a script that calls a sweep at its top level,
    outside ``if __name__ == "__main__":``, breaks the pool; then the tasks are evaluated in
    this process, with a warning.

    Examples
    --------
    >>> map_tasks(abs, [-1, 2, -3], executor="serial")
    [1, 2, 3]
    """
    return _map(fn, tasks, executor)


def _map(fn, tasks, executor, tick=None):
    """:func:`map_tasks`; ``tick(1)`` after each result in order (a progress bar)."""
    tick = tick or (lambda k: None)
    tasks = list(tasks)
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        # a spawned worker re-running an unguarded script: stop it here (the parent then
        # evaluates the tasks itself) instead of running the whole script a second time
        raise PinsymError("map_tasks: called while a pool worker imports the __main__ module; "
                          "guard the script's top level with `if __name__ == '__main__':`")
    if isinstance(executor, str):
        if executor == "serial":
            return _serial(fn, tasks, tick)
        if executor == "processes":
            return _pool_map(fn, tasks, max(2, min(os.cpu_count() or 1, len(tasks))), tick=tick)
        raise ParameterError(f"executor: expected an Executor, None, 'serial' or 'processes', got {executor!r}")
    if executor is not None:
        executor = _as_executor(executor)
        return _collect(executor.map(fn, tasks), tasks, tick=tick)
    may_pool = (os.cpu_count() or 1) >= 2 and multiprocessing.parent_process() is None
    out, seconds = [], []
    for i, task in enumerate(tasks):
        if may_pool and len(seconds) >= 2:
            workers = min(os.cpu_count() or 1, len(tasks) - i)
            live = pool_status().get("workers", 0)
            cost = (POOL_DISPATCH_SECONDS + POOL_TASK_SECONDS * (len(tasks) - i) if live >= workers
                    else POOL_STARTUP_SECONDS)
            if workers >= 2 and min(seconds) * (len(tasks) - i) > workers / (workers - 1) * cost:
                return out + _pool_map(fn, tasks[i:], max(workers, live), first=i, total=len(tasks), tick=tick)
        t0 = time.perf_counter()
        out.append(_call(fn, task, i, len(tasks)))
        seconds.append(time.perf_counter() - t0)
        tick(1)
    return out


def _as_executor(executor):
    """``executor`` as an object whose ``map`` gives results: a ``dask.distributed`` ``Client``
    becomes ``client.get_executor()`` (its own ``map`` gives futures)."""
    if type(executor).__module__.split(".")[0] == "distributed" and callable(getattr(executor, "get_executor", None)):
        return executor.get_executor()
    if not callable(getattr(executor, "map", None)):
        raise ParameterError(f"executor: expected an Executor, a dask Client, None, 'serial' or 'processes', "
                             f"got {executor!r}")
    return executor


def _serial(fn, tasks, tick=None):
    out = []
    for i, t in enumerate(tasks):
        out.append(_call(fn, t, i, len(tasks)))
        if tick is not None:
            tick(1)
    return out


def _call(fn, task, i, total):
    try:
        return fn(task)
    except Exception as exc:
        _name_task(exc, fn, task, i, total)
        raise


def _collect(results, tasks, first=0, total=None, tick=None):
    """The results of an executor's ``map``, in order; a failed task's exception says which
    task it was (:func:`_name_task`)."""
    total = len(tasks) + first if total is None else total
    out = []
    it = iter(results)
    while True:
        try:
            out.append(next(it))
            if tick is not None:
                tick(1)
        except StopIteration:
            return out
        except Exception as exc:
            k = len(out)
            _name_task(exc, None, tasks[k] if k < len(tasks) else None, first + k, total)
            raise


def _name_task(exc, fn, task, i, total):
    """Add to ``exc`` a note naming the failed task: its index and its parameters."""
    if getattr(exc, "_pinsym_task_named", False):
        return
    what = f" ({fn.__module__}.{fn.__qualname__})" if fn is not None and hasattr(fn, "__qualname__") else ""
    exc.add_note(f"pinsym: raised by task {i} of {total}{what}, parameters: {describe_task(task)}")
    try:
        exc._pinsym_task_named = True
    except AttributeError:      # an exception type with __slots__
        pass


def describe_task(task, width=400) -> str:
    """A short text of a task's plain data: arrays by shape and dtype, long texts cut.

    Parameters
    ----------
    task : object
        A task of :func:`map_tasks` (tuples, lists and dicts of numbers, strings, arrays).
    width : int
        Longest text returned.

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> describe_task((np.zeros((3, 3)), (0, 2), 1.5, "tau_p"))
    "(<3x3 float64 array>, (0, 2), 1.5, 'tau_p')"
    """
    def text(x, depth=0):
        if hasattr(x, "shape") and hasattr(x, "dtype"):
            return f"<{'x'.join(map(str, x.shape))} {x.dtype} {'sparse ' if hasattr(x, 'nnz') else ''}array>"
        if depth > 3:
            return "..."
        if isinstance(x, tuple):
            inner = ", ".join(text(y, depth + 1) for y in x[:12]) + (", ..." if len(x) > 12 else "")
            return f"({inner}{',' if len(x) == 1 else ''})"
        if isinstance(x, list):
            return "[" + ", ".join(text(y, depth + 1) for y in x[:12]) + (", ..." if len(x) > 12 else "") + "]"
        if isinstance(x, dict):
            return "{" + ", ".join(f"{k!r}: {text(v, depth + 1)}" for k, v in list(x.items())[:12]) + "}"
        return repr(x)

    out = text(task)
    return out if len(out) <= width else out[:width - 3] + "..."


def progress_map(fn, tasks, executor=None, progress=False, what="tasks"):
    """:func:`map_tasks`, with a progress bar (tqdm, stderr) over the tasks when ``progress``:
    it advances as each result arrives, in task order, wherever the tasks run."""
    tasks = list(tasks)
    if not progress or not tasks:
        return map_tasks(fn, tasks, executor)
    import sys

    from tqdm.auto import tqdm

    with tqdm(total=len(tasks), desc=what, leave=False, file=sys.stderr) as bar:
        return _map(fn, tasks, executor, tick=bar.update)


def memoised_map(fn, tasks, cache, executor=None, maxsize=256):
    """:func:`map_tasks` of ``fn`` over dict tasks, each result remembered in ``cache``.

    Tasks already in ``cache`` are not recomputed, and a task repeated in ``tasks`` is
    computed once; the others go to :func:`map_tasks` together.

    Parameters
    ----------
    fn : callable
        A module-level function, one dict of plain data in, one dict of plain data out.
    tasks : iterable of dict
        Its arguments; the key of a task is ``tuple(sorted(task.items()))`` (hashable values).
    cache : collections.OrderedDict
        The caller's cache, updated in place: least recently used entries go first.
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        As in :func:`map_tasks`.
    maxsize : int
        Entries kept in ``cache`` (default 256).

    Returns
    -------
    list of dict
        One fresh dict per task, in task order.

    Raises
    ------
    ParameterError
        As :func:`map_tasks`.
    """
    keys = [tuple(sorted(t.items())) for t in tasks]
    found = {k: cache[k] for k in keys if k in cache}
    todo = list(dict.fromkeys(k for k in keys if k not in found))
    for k, row in zip(todo, map_tasks(fn, [dict(k) for k in todo], executor)):
        found[k] = tuple(sorted(row.items()))
    for k in keys:
        cache[k] = found[k]
        cache.move_to_end(k)
    while len(cache) > maxsize:
        cache.popitem(last=False)
    return [dict(found[k]) for k in keys]


# ---------------------------------------------------------------------------- private helpers
def _pool_map(fn, tasks, workers, first=0, total=None, tick=None):
    """``fn`` over ``tasks`` on the shared spawn-context pool of at least ``workers``
    deterministic workers (started now if there is none); ``first``, ``total``: where these
    tasks are in the caller's list (for the note of a failed task)."""
    total = len(tasks) + first if total is None else total
    try:
        pool = _shared_pool(workers)
        # workers are spawned on demand while tasks are submitted: in the deterministic
        # environment, so that a worker started by a later call rounds as the first ones
        with _deterministic_environ():
            futures = [pool.submit(fn, t) for t in tasks]
        out = []
        for k, f in enumerate(futures):
            try:
                out.append(f.result())
                if tick is not None:
                    tick(1)
            except BrokenProcessPool:
                raise
            except Exception as exc:
                for g in futures[k + 1:]:
                    g.cancel()
                _name_task(exc, fn, tasks[k], first + k, total)
                raise
            except BaseException:  # KeyboardInterrupt: the tasks not started are dropped
                for g in futures[k:]:
                    g.cancel()
                raise
    except BrokenProcessPool:
        shutdown()
        warnings.warn("pinsym: the process pool broke (a script calling a sweep at its top level "
                      "must guard it by `if __name__ == '__main__':`, or a worker died); evaluating "
                      "in this process", RuntimeWarning, stacklevel=3)
        return [_call(fn, t, first + k, total) for k, t in enumerate(tasks)]
    _POOL["maps"] += 1
    _POOL["tasks"] += len(tasks)
    return out


def _ready(_):
    """Warm-up task of a new pool's workers: the process id, once pinsym is imported there."""
    return os.getpid()


def _worker_init():
    """Initializer of the pool's workers: they ignore SIGINT.  An interrupt (Ctrl-C, Jupyter's
    "interrupt kernel", a kernel shut down by nbclient at the end of ``pinsym reproduce``) goes
    to the whole process group; the parent stops the map and cancels the tasks not started,
    while a worker that took it would print a ``KeyboardInterrupt`` traceback from its idle
    wait on the task queue and leave the pool broken."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


#: The shared pool: ``{"pool", "workers", "pid", "startup", "maps", "tasks"}``, or empty.
_POOL: dict = {}


def _shared_pool(workers):
    if _POOL and _POOL["pid"] == os.getpid() and _POOL["workers"] >= workers:
        return _POOL["pool"]
    shutdown()
    t0 = time.perf_counter()
    with _deterministic_environ():
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_worker_init)
        ready = [pool.submit(_ready, i) for i in range(workers)]
    try:
        for f in ready:
            f.result()
    except BrokenProcessPool:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    _POOL.update(pool=pool, workers=workers, pid=os.getpid(), startup=time.perf_counter() - t0,
                 maps=0, tasks=0)
    return pool


def pool_status() -> dict:
    """The shared process pool: its ``workers``, measured ``startup`` seconds (spawning them
    and importing pinsym there), and the ``maps`` and ``tasks`` it has run; ``{}`` if none.

    Returns
    -------
    dict

    Examples
    --------
    >>> shutdown()
    >>> pool_status()
    {}
    """
    if not _POOL or _POOL["pid"] != os.getpid():
        return {}
    return {k: _POOL[k] for k in ("workers", "startup", "maps", "tasks")}


def shutdown() -> None:
    """Stop the shared process pool (the next pooled map starts a new one).  Called at exit.

    Returns
    -------
    None
    """
    if _POOL:
        pool, pid = _POOL["pool"], _POOL["pid"]
        _POOL.clear()
        if pid == os.getpid():
            pool.shutdown(wait=True, cancel_futures=True)


atexit.register(shutdown)
