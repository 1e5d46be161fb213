"""The context of one engine call: its BLAS threads, its budget and its progress bar.

Every public computation of the engine (the roots, the counts, the delay margins) runs inside
one :func:`engine_call`.  The outermost call

* limits the BLAS threads (threadpoolctl) where one thread is faster: the engine factorises
  many small and medium matrices, for which OpenBLAS's threads cost more than they give
  (``benchmarks/bench_threads.py`` measures it; :data:`ONE_THREAD_BELOW`), and restores the
  caller's setting on exit;
* holds a :class:`Budget` (``max_seconds``, ``max_evaluations``), charged by :func:`tick` at
  every factorisation of ``Delta`` and every batch of contour samples, so that a computation
  that runs out stops with a :class:`BudgetExceeded` that says what was done;
* shows a tqdm progress bar on stderr when asked (``progress=True``; off by default, so off in
  tests and notebooks).

Nested calls (``is_stable`` calling ``dominant_root``, ``delay_margin`` calling the counts)
run in the outer call's context: one budget, one bar, one thread limit.

=====================================  ======================================================
:func:`engine_call`                    the context of one public call
:func:`tick`                           charge the current budget (no-op outside a call)
:func:`stage`                          name what the current call is doing (the bar's text)
:func:`note`                           record a partial result (reported if the budget runs out)
:class:`Budget`                        the limits and the counters of one call
:class:`BudgetExceeded`                the budget ran out
:data:`ONE_THREAD_BELOW`               below this many nodes the engine uses one BLAS thread
:func:`blas_limit`                     the thread limit for a network of ``n`` nodes
=====================================  ======================================================

The environment variable ``PINSYM_BLAS_THREADS`` overrides the rule: an integer sets that many
threads for every size, ``default`` leaves BLAS as the caller set it.

Examples
--------
>>> with engine_call("demo", n=10, max_evaluations=3) as run:
...     tick(2)
...     run.budget.evaluations
2
>>> try:
...     with engine_call("demo", n=10, max_evaluations=3):
...         tick(5)
... except BudgetExceeded as exc:
...     print(exc.parameter, exc.evaluations)
max_evaluations 5
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import sys
import time

from .errors import PinsymError

__all__ = ["engine_call", "tick", "stage", "note", "Budget", "BudgetExceeded", "ONE_THREAD_BELOW",
           "blas_limit"]

#: Networks with fewer nodes than this run the engine on one BLAS thread: on the 2-core
#: reference machine the certified dominant root and verdict of a sparse E-R network (mean
#: degree 3.4) took, one thread against two, 0.17 / 0.18 s at n = 100, 1.35 / 1.60 s at 300,
#: 5.3 / 5.4 s at 600, 14.1 / 30.4 s at 1000 and 42.9 / 94.6 s at 1500
#: (``python benchmarks/bench_threads.py``): the sparse factorisations and the many ``n x 4``
#: solves lose from threads.  Above it (unmeasured) the caller's setting is kept.
ONE_THREAD_BELOW = 2000

_CURRENT = contextvars.ContextVar("pinsym_engine_call", default=None)


class BudgetExceeded(PinsymError):
    """A computation ran out of its budget (``max_seconds`` or ``max_evaluations``).

    Attributes
    ----------
    parameter : str
        ``"max_seconds"`` or ``"max_evaluations"``: the limit that was reached.
    limit : float
        Its value.
    seconds : float
        Time spent.
    evaluations : int
        Factorisations of ``Delta`` (and contour samples) spent.
    stage : str
        What the computation was doing when it stopped.
    done : dict
        Partial results recorded before it stopped (e.g. uncertified roots).
    """

    def __init__(self, message, *, parameter, limit, seconds, evaluations, stage, done):
        super().__init__(message)
        self.parameter, self.limit = parameter, limit
        self.seconds, self.evaluations = seconds, evaluations
        self.stage, self.done = stage, dict(done)


class Budget:
    """The limits and counters of one engine call.

    Parameters
    ----------
    what : str
        The public function, for messages.
    max_seconds : float or None
    max_evaluations : int or None
    """

    def __init__(self, what, max_seconds=None, max_evaluations=None):
        self.what = what
        self.max_seconds = max_seconds
        self.max_evaluations = max_evaluations
        self.start = time.perf_counter()
        self.evaluations = 0
        self.stage = "start"
        self.done = {}

    @property
    def seconds(self):
        """Seconds since the call started."""
        return time.perf_counter() - self.start

    def charge(self, n=1):
        """Count ``n`` evaluations; raise :class:`BudgetExceeded` if a limit is passed."""
        self.evaluations += n
        if self.max_evaluations is not None and self.evaluations > self.max_evaluations:
            self._exceeded("max_evaluations", self.max_evaluations)
        if self.max_seconds is not None and self.seconds > self.max_seconds:
            self._exceeded("max_seconds", self.max_seconds)

    def _exceeded(self, parameter, limit):
        done = "; ".join(f"{k}: {v}" for k, v in self.done.items()) or "nothing certified yet"
        raise BudgetExceeded(
            f"{self.what}: {parameter} = {limit:g} reached after {self.seconds:.3g} s and "
            f"{self.evaluations} evaluations, while {self.stage} ({done}); raise {parameter} "
            f"(or pass None for no limit) to continue, or ask for less (verify=False, fewer roots, "
            f"a counting line further right)",
            parameter=parameter, limit=limit, seconds=self.seconds, evaluations=self.evaluations,
            stage=self.stage, done=self.done)


class _Call:
    """What :func:`engine_call` yields: the budget and the progress bar of the call."""

    def __init__(self, budget, bar):
        self.budget, self.bar = budget, bar

    def tick(self, n=1):
        self.budget.charge(n)
        if self.bar is not None:
            self.bar.update(n)

    def stage(self, text):
        self.budget.stage = text
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=False)


def blas_limit(n):
    """BLAS threads for the engine on a network of ``n`` nodes: ``1`` below
    :data:`ONE_THREAD_BELOW`, ``None`` (the caller's setting) above; ``PINSYM_BLAS_THREADS``
    (an integer, or ``default``) overrides."""
    env = os.environ.get("PINSYM_BLAS_THREADS", "").strip().lower()
    if env == "default":
        return None
    if env:
        try:
            return max(1, int(env))
        except ValueError:
            raise PinsymError(f"PINSYM_BLAS_THREADS: expected an integer or 'default', got {env!r}") from None
    return 1 if n < ONE_THREAD_BELOW else None


@contextlib.contextmanager
def engine_call(what, n, *, max_seconds=None, max_evaluations=None, progress=False):
    """The context of one public engine call (see the module docstring); yields a handle with
    ``.budget`` (a :class:`Budget`).  A nested call joins the outer one: its own limits, if
    given, are checked against the outer counters from the moment it starts."""
    outer = _CURRENT.get()
    if outer is not None:
        if max_seconds is None and max_evaluations is None:
            yield outer
            return
        inner = _Nested(outer, what, max_seconds, max_evaluations)
        token = _CURRENT.set(inner)
        try:
            yield inner
        finally:
            _CURRENT.reset(token)
        return
    budget = Budget(what, max_seconds, max_evaluations)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(desc=what, unit=" eval", file=sys.stderr, leave=False, dynamic_ncols=True)
    call = _Call(budget, bar)
    token = _CURRENT.set(call)
    limit = blas_limit(int(n))
    try:
        if limit is None:
            yield call
        else:
            from threadpoolctl import threadpool_limits

            with threadpool_limits(limits=limit, user_api="blas"):
                yield call
    except Exception as exc:
        import numpy as np

        if isinstance(exc, np.linalg.LinAlgError):
            raise _numerical_failure(what, budget, exc) from exc
        raise
    finally:
        _CURRENT.reset(token)
        if bar is not None:
            bar.close()


def _numerical_failure(what, budget, exc):
    """The :class:`~pinsym.errors.ConvergenceError` of a call whose linear algebra failed
    (a LAPACK routine that did not converge, or overflow far left of the roots): named, with
    what was done, instead of numpy's bare error."""
    from .errors import ConvergenceError

    return ConvergenceError(f"{what}: the linear algebra failed ({type(exc).__name__}: {exc}) while "
                            f"{budget.stage or 'computing'}; the roots asked for may lie beyond double "
                            "precision's reach (fewer roots, or a smaller delay, may succeed)",
                            {"stage": budget.stage, **getattr(budget, "done", {})})


class _Nested:
    """A nested call with limits of its own, charged together with the outer call."""

    def __init__(self, outer, what, max_seconds, max_evaluations):
        self.outer = outer
        self.budget = Budget(what, max_seconds, max_evaluations)

    def tick(self, n=1):
        self.budget.charge(n)
        self.outer.tick(n)

    def stage(self, text):
        self.budget.stage = text
        self.outer.stage(text)


def tick(n=1):
    """Charge ``n`` evaluations to the current call's budget (nothing outside a call)."""
    call = _CURRENT.get()
    if call is not None:
        call.tick(n)


def stage(text):
    """Name what the current call is doing (shown on the progress bar, named if the budget runs out)."""
    call = _CURRENT.get()
    if call is not None:
        call.stage(text)


def note(**done):
    """Record partial results of the current call, reported if its budget runs out."""
    call = _CURRENT.get()
    if call is not None:
        call.budget.done.update(done)
