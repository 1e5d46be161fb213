"""Stability boundaries: the delay margin along a family of networks, ``tau*(x)``.

=================================  ==========================================================
:func:`stability_boundary`         :func:`pinsym.margins.delay_margin` of ``make_net(x)`` for
                                   many ``x`` (any order), by continuation, optionally over
                                   an Executor
:class:`StabilityBoundary`         the curve: float arrays ``x``, ``values``, ``omegas``, the
                                   points, and ``.plot()``
=================================  ==========================================================

Examples
--------
>>> import numpy as np
>>> from pinsym import PinnedNetwork
>>> b = stability_boundary(lambda c: PinnedNetwork([[0.0]], pinned=[0], c=c), [4.0, 1.0, 2.0])
>>> b
StabilityBoundary(parameter='tau_p', points=3, x=[1, 4], values=[0.392699, 1.5708], restarts=0, evaluations=...)
>>> np.allclose(b.values, np.pi / (2 * b.x), rtol=1e-13)
True
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from . import _validate as _v
from ._crossing import (NEWTON_MAXIT, VERIFY_DELTA, DelayMargin, check_net, check_parameter,
                        kit_of, newton, verify_counts, zero_delay_bound)
from ._march import march_margin
from .errors import ConvergenceError, ParameterError
from .model import PinnedNetwork
from .parallel import map_tasks

if TYPE_CHECKING:
    from collections.abc import Callable
    from concurrent.futures import Executor

    from numpy.typing import ArrayLike

__all__ = ["StabilityBoundary", "stability_boundary"]


@dataclass(frozen=True, repr=False)
class StabilityBoundary:
    """Result of :func:`stability_boundary`: the curve ``tau*(x)``, in the caller's order of ``x``.

    Attributes
    ----------
    x : ndarray
        The abscissae, as given (also ``cs``, the name before 0.2).
    values, omegas : ndarray
        ``tau*(x)`` and the crossing frequencies (``points[i].value`` and ``.omega``).
    points : tuple of DelayMargin
    parameter : str
        ``"tau_p"`` or ``"tau_r"``.
    evaluations : int
        Engine calls in total.
    restarts : int
        Points where continuation failed its check (e.g. another root crossed first, a kink
        of the boundary) and the margin was recomputed by marching.
    order : ndarray of int
        The order in which the points were computed (indices into ``x``).
    """

    x: np.ndarray
    values: np.ndarray
    omegas: np.ndarray
    points: tuple = field(compare=False)
    parameter: str = "tau_p"
    evaluations: int = 0
    restarts: int = 0
    order: np.ndarray | None = field(default=None, compare=False)

    @property
    def cs(self):
        """``x`` (its name before 0.2, when ``x`` was the pinning strength ``c``)."""
        return self.x

    @property
    def speeds(self):
        """``d Re(lam) / d tau`` of the crossing roots (NaN where there is no crossing)."""
        return np.array([p.speed for p in self.points], dtype=float)

    def __repr__(self):
        def span(a):
            a = np.asarray(a, dtype=float)
            return f"[{a.min():.6g}, {a.max():.6g}]" if a.size else "[]"

        return (f"StabilityBoundary(parameter={self.parameter!r}, points={len(self.x)}, "
                f"x={span(self.x)}, values={span(self.values)}, restarts={self.restarts}, "
                f"evaluations={self.evaluations})")

    def plot(self, bounds=None, ax=None, **kw):
        """:func:`pinsym.plotting.stability_chart` of this boundary; returns the axes."""
        from .plotting import stability_chart

        return stability_chart(self, bounds=bounds, ax=ax, **kw)


def stability_boundary(make_net: Callable[[float], PinnedNetwork], cs: ArrayLike, parameter: str = "tau_p",
                       executor: Executor | str | None = None, progress: bool = False, *,
                       start: str | None = None, upper: float | None = None,
                       delta: float = VERIFY_DELTA) -> StabilityBoundary:
    """The exact stability boundary ``tau*(x)``: the delay margin of ``make_net(x)`` for every ``x``.

    Parameters
    ----------
    make_net : callable
        ``make_net(x) -> PinnedNetwork`` (e.g. ``lambda c: net.replace(c=c)``).  Called in
        this process only (it need not pickle), once per ``x``, in the order given.
    cs : array_like, 1-D
        The abscissae ``x``, finite, in any order (repeats allowed).  The points are continued
        in sorted order of ``x``, ascending if ``cs[0] <= cs[-1]`` and descending otherwise:
        a sorted ``cs`` is continued as given.  The result is in the order given.
    parameter : {"tau_p", "tau_r"}
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Runs the engine checks of the points (``map`` over plain data: the Laplacian, pinned
        set, ``c``, delays), through :func:`pinsym.sweeps.map_tasks`.  Default ``None``: a
        spawn-context process pool when the checks are enough work to pay for its start-up
        (:data:`pinsym.sweeps.POOL_STARTUP_SECONDS`), else this process; ``"serial"``: this
        process; ``"processes"``: the pool.  A process pool or
        ``dask.distributed.Client.get_executor()`` works too.  The result does not depend on
        the executor.
    progress : bool
        Print one line per round to ``sys.stderr``.
    start : {"low", "high"}, optional
        Continue from the smallest or the largest ``x`` (whatever the order of ``cs``): start
        where the margin is cheap to find, i.e. small (for ``tau_p`` along ``c``: ``"high"``).
        Default: as described under ``cs``.
    upper, delta
        As in :func:`pinsym.margins.delay_margin` (``method="march"``), for the points that are
        computed by marching.

    Returns
    -------
    StabilityBoundary
        In the order of ``cs``; ``boundary.plot()`` draws it.

    Raises
    ------
    ParameterError
        If ``cs`` is not a non-empty 1-D array of finite numbers, ``make_net`` does not
        return a PinnedNetwork, or a point's parameters are invalid.
    HypothesisViolation, ConvergenceError
        As in :func:`pinsym.margins.delay_margin`.

    See Also
    --------
    pinsym.margins.delay_margin : one point of the boundary, certified.
    pinsym.margins.solve_crossing : the Newton step that continues the boundary.
    pinsym.criteria.single_pin_delay_curve : Proposition single_pin_thm1's ``tau_p^M(c)``.
    pinsym.plotting.stability_chart : draws the stable and unstable regions.

    Notes
    -----
    The first point is computed by :func:`~pinsym.margins.delay_margin` (march).  Each next
    point is found by :func:`~pinsym.margins.solve_crossing` alone, seeded with the secant
    prediction (in ``log tau``, ``log omega``) from the previous two points and their null
    vectors: a few ``n x n`` factorisations.  Then every continued point is checked as in
    :func:`~pinsym.margins.delay_margin` -- no root right of the axis at ``tau* (1 - delta)``,
    at least one at ``tau* (1 + delta)`` -- these checks are independent and go to
    ``executor``.  At the first point that fails (where another root crosses first: a kink of
    the boundary) the margin is recomputed by marching and the continuation restarts from
    it.  The result equals point-by-point :func:`~pinsym.margins.delay_margin` to Newton's
    rounding floor, whatever the order of ``cs``.

    Examples
    --------
    >>> import numpy as np
    >>> from pinsym import PinnedNetwork
    >>> b = stability_boundary(lambda c: PinnedNetwork([[0.0]], pinned=[0], c=c), [1.0, 2.0, 4.0])
    >>> np.allclose(b.values, np.pi / (2 * b.cs), rtol=1e-13), b.restarts
    (True, 0)
    >>> b2 = stability_boundary(lambda c: PinnedNetwork([[0.0]], pinned=[0], c=c), [1.0, 2.0, 4.0], start="high")
    >>> b2.order.tolist(), np.allclose(b2.values, b.values, rtol=1e-13)
    ([2, 1, 0], True)
    """
    xs, nets = _networks(make_net, cs)
    check_parameter(parameter)
    delta = _v.real("delta", delta, minimum=0.0, strict=True)
    if upper is not None:
        upper = _v.real("upper", upper, minimum=0.0, strict=True)
    if start is None:
        start = "low" if xs[0] <= xs[-1] else "high"
    _v.choice("start", start, ("low", "high"))
    order = np.argsort(xs if start == "low" else -xs, kind="stable")
    run = _Continuation([nets[i] for i in order], xs[order], parameter, executor, progress,
                        upper, delta)
    pts = [None] * len(nets)
    for i, p in zip(order, run.points()):
        pts[i] = p
    return StabilityBoundary(x=xs, values=np.array([p.value for p in pts], dtype=float),
                             omegas=np.array([p.omega for p in pts], dtype=float),
                             points=tuple(pts), parameter=parameter,
                             evaluations=int(run.evaluations), restarts=run.restarts, order=order)


def _networks(make_net, cs):
    """``cs`` as a float array and the checked networks ``make_net(x)``."""
    if not callable(make_net):
        raise ParameterError(f"make_net: expected a callable c -> PinnedNetwork, got {make_net!r}")
    try:
        xs = np.array(cs, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"cs: expected a 1-D array of numbers, got {cs!r}") from None
    if xs.ndim != 1 or xs.size == 0 or not np.all(np.isfinite(xs)):
        raise ParameterError(f"cs: expected a non-empty 1-D array of finite numbers, got {cs!r}")
    nets = []
    for x in xs:
        net = make_net(float(x))
        if not isinstance(net, PinnedNetwork):
            raise ParameterError(f"make_net: returned {type(net).__name__} for c = {x!r}, "
                                 "expected a PinnedNetwork")
        check_net(net)
        nets.append(net)
    return xs, nets


class _Continuation:
    """The continuation along networks already in continuation order (``xs`` sorted)."""

    def __init__(self, nets, xs, parameter, executor, progress, upper, delta):
        self.nets, self.xs, self.parameter = nets, xs, parameter
        self.executor, self.progress, self.upper, self.delta = executor, progress, upper, delta
        self.evaluations, self.restarts = 0, 0
        self.crossings = {}             # index -> Crossing, kept across restarts (for the secant)

    def march(self, i):
        m = march_margin(self.nets[i], self.parameter, upper=self.upper, delta=self.delta)
        self.evaluations += m.evaluations
        return m

    def points(self):
        """The margins, in continuation order; restarts by marching where a check fails."""
        pts = [None] * len(self.nets)
        start = 0
        while start < len(self.nets):
            failed = self.round(start, pts)
            if self.progress:
                done = failed if failed is not None else len(self.nets)
                print(f"stability_boundary: points {start}..{done - 1} of {len(self.nets)} done"
                      + (f"; restart at c = {self.xs[failed]:.6g}" if failed is not None else ""),
                      file=sys.stderr, flush=True)
            if failed is None:
                break
            self.restarts += 1
            start = failed
        return pts

    def round(self, start, pts):
        """Point ``start`` by marching, the rest by Newton, then their checks (in ``pts``);
        the index of the first point that fails its check, or ``None``."""
        crossings = self.crossings
        pts[start] = first = self.march(start)
        crossings[start] = first.crossing
        todo = []
        for i in range(start + 1, len(self.nets)):
            x = self.continued(i)
            if x is None:               # nothing to continue from, or Newton failed: march
                pts[i] = self.march(i)
                crossings[i] = pts[i].crossing
            else:
                crossings[i] = x
                pts[i] = None
                todo.append(i)
        tasks = [(_spec(self.nets[i]), self.parameter, crossings[i].tau, crossings[i].speed,
                  self.delta) for i in todo]
        failed = None
        for i, (kb, ka, dl, ev) in zip(todo, map_tasks(_verify_task, tasks, self.executor)):
            self.evaluations += ev
            if failed is None and (kb != 0 or ka == 0):
                failed = i
            if failed is None:
                pts[i] = DelayMargin.from_crossing(crossings[i], dl, ev, "continuation+newton",
                                                   first.upper)
        return failed

    def continued(self, i):
        """The crossing at point ``i`` by Newton from the secant prediction; ``None`` if none."""
        prev = self.crossings.get(i - 1)
        if prev is None:
            return None
        om, ta = _predict(self.xs, self.crossings, i)
        try:
            return newton(kit_of(self.nets[i]), self.parameter, om, ta, prev.v, prev.w, NEWTON_MAXIT)
        except ConvergenceError:
            return None


def _predict(xs, crossings, i):
    """Secant prediction of ``(omega, tau)`` at ``xs[i]`` from the two previous crossings."""
    p1 = crossings[i - 1]
    p2 = crossings.get(i - 2)
    if p2 is None or xs[i - 1] == xs[i - 2] or p1.omega <= 0 or p2.omega <= 0:
        return p1.omega, p1.tau
    t = (xs[i] - xs[i - 1]) / (xs[i - 1] - xs[i - 2])
    tau = math.exp(math.log(p1.tau) + t * (math.log(p1.tau) - math.log(p2.tau)))
    om = math.exp(math.log(p1.omega) + t * (math.log(p1.omega) - math.log(p2.omega)))
    return om, tau


def _verify_task(args):
    """Executor task (plain data in and out): the checks of one continued point."""
    spec, parameter, tau, speed, delta = args
    net = _from_spec(spec)
    R = zero_delay_bound(kit_of(net), parameter)
    return verify_counts(net, parameter, tau, speed, delta, R)


def _spec(net):
    """Plain data of a network, for executor tasks."""
    L = net.L
    L = sp.csr_matrix(L) if net.is_sparse else np.array(L)
    return (L, tuple(int(i) for i in net.pinned), float(net.c), float(net.tau_r), float(net.tau_p))


def _from_spec(spec):
    L, pinned, c, tau_r, tau_p = spec
    return PinnedNetwork(L, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p)
