"""The Section V panels of the paper: Figs. Fig4_small_c and Fig5, on the paper's network.

=============================  ==============================================================
:func:`small_c_panel`          one panel of Fig. Fig4_small_c: eq. (est) to first and second
                               order, the Lyapunov exponent (LE) and the exact dominant root,
                               for a list of values of ``c``, ``f``, ``mean_degree`` or ``tau_r``
:func:`large_c_panel`          Fig. Fig5: the exact dominant root, eq. (LE) and the limit
                               ``mu*`` of Proposition 5 (large_c_equ) along ``c``, with
                               ``tau_p = tau_pc / c`` (the text) or a fixed ``tau_p`` (the caption)
:func:`loglog_slope`           least-squares order ``p`` of ``err ~ C x**p`` (convergence orders)
:class:`SmallCPanel`,          the records the two panels return: one float array per
:class:`LargeCPanel`           column, in the order of the swept values
=============================  ==============================================================

Every point of a panel is one task of plain data (integers and floats: network size, edge
probability, seeds, ``f``, ``c``, delays), so a panel runs unchanged on any
:class:`concurrent.futures.Executor` (:func:`pinsym.parallel.map_tasks`): the worker
rebuilds the seeded network with :func:`pinsym.paper.network` and calls
:func:`pinsym.small_c_estimate`, :func:`pinsym.lyapunov_exponent` and
:func:`pinsym.dominant_root` on it.  Results come back in the order of the values, so a
panel gives the same numbers on every executor, and every point is memoised on its
parameters (:func:`pinsym.parallel.memoised_map`): the four panels of Fig. Fig4_small_c
share their fixed point, which is computed once.

The default network is the paper's, :func:`pinsym.paper.network`: the first connected draw
of ``G(100, 0.03)`` from seed 0 (realised mean degree 3.24), the network of notebook 02 too.

Examples
--------
>>> import numpy as np
>>> p = small_c_panel("c", [0.05, 0.1], n=12, mean_degree=4.0, f=0.25, lyapunov=False)
>>> p.m.tolist(), np.round(p.mean_degree, 4).tolist()
([3, 3], [2.6667, 2.6667])
>>> bool(np.allclose(p.estimate, -0.25 * p.c / (1 + 0.1 * p.mean_degree)))   # eq. (approxc1)
True
>>> bool(np.all(np.abs(p.estimate2 - p.exact.real) < np.abs(p.estimate - p.exact.real)))
True
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .._repr import short_repr
from ..criteria import large_c_limit, small_c_coefficients
from ..errors import ParameterError
from ..parallel import memoised_map
from ..simulate import lyapunov_exponent
from ..spectrum import dominant_root
from . import ER_NETWORK, FIG_LARGE_C, FIG_SMALL_C
from .. import _validate as _v
from .instance import edge_probability, network

__all__ = ["SMALL_C_PARAMETERS", "SmallCPanel", "LargeCPanel", "small_c_panel", "large_c_panel",
           "loglog_slope"]

#: Parameters that :func:`small_c_panel` can sweep (the four panels of Fig. Fig4_small_c).
SMALL_C_PARAMETERS = ("c", "f", "mean_degree", "tau_r")

#: Results of :func:`_evaluate` kept by this process, keyed on the task (plain data).
_CACHE_SIZE = 256
_CACHE = OrderedDict()


@dataclass(frozen=True, repr=False)
class SmallCPanel:
    """One panel of Fig. Fig4_small_c: the estimates, the Lyapunov exponent and the exact root.

    Every array has one entry per swept value, in the order given.

    Attributes
    ----------
    parameter : str
        The swept parameter, one of :data:`SMALL_C_PARAMETERS`.
    values : ndarray
        The swept values (for ``"mean_degree"`` the nominal ``p (n - 1)``).
    c, f, tau_r, tau_p : ndarray
        The parameters of every point (``f`` as requested; the pinned fraction is ``m / n``).
    mean_degree : ndarray
        Realised mean degree ``2 |E| / n`` of the connected instance (conditioning on
        connectivity raises it above the nominal value).
    graph_seed, m : ndarray of int
        Seed of the connected ``G(n, p)`` draw (:func:`pinsym.connected_gnp`) and number of
        pinned nodes.
    slope, coefficient2 : ndarray
        ``lambda_1^1`` of eq. (lambda11) and the second-order coefficient ``lambda_1^2``
        (:func:`pinsym.small_c_coefficients`).
    estimate, estimate2 : ndarray
        Eq. (est), ``lambda_1^1 c``, and the second-order estimate ``lambda_1^1 c + lambda_1^2 c**2``.
    lyapunov, lyapunov_stderr : ndarray
        Eq. (LE) by :func:`pinsym.lyapunov_exponent` (its ``value`` and ``stderr``); NaN if
        not computed.
    exact : ndarray of complex
        The certified dominant characteristic root (:func:`pinsym.dominant_root`).
    multiplicity : ndarray of int
        Its multiplicity.
    """

    parameter: str
    values: np.ndarray
    c: np.ndarray
    f: np.ndarray
    tau_r: np.ndarray
    tau_p: np.ndarray
    mean_degree: np.ndarray
    graph_seed: np.ndarray
    m: np.ndarray
    slope: np.ndarray
    coefficient2: np.ndarray
    estimate: np.ndarray
    estimate2: np.ndarray
    lyapunov: np.ndarray
    lyapunov_stderr: np.ndarray
    exact: np.ndarray
    multiplicity: np.ndarray


@dataclass(frozen=True, repr=False)
class LargeCPanel:
    """Fig. Fig5: the dominant root along large pinning strengths and its limit ``mu*``.

    Attributes
    ----------
    c, tau_p : ndarray
        Pinning strengths and pinning delays of the points.
    c_tau_p : ndarray
        ``c tau_p``; Proposition 5 needs ``c tau_p < pi / 2``
        (:data:`pinsym.paper.LARGE_C_DELAY_LIMIT`).
    prop5 : ndarray of bool
        Whether ``c tau_p < pi / 2`` at the point.
    exact : ndarray of complex
        The certified dominant characteristic root.
    multiplicity : ndarray of int
    lyapunov, lyapunov_stderr : ndarray
        Eq. (LE) where computed (``c <= lyapunov_max_c``), NaN elsewhere.
    mu_star : float
        ``mu*`` of Proposition 5, the dominant root of (large_c_equ) (:func:`pinsym.large_c_limit`);
        it depends on the unpinned block and ``tau_r`` only, not on ``c`` or ``tau_p``.
    tau_r, mean_degree : float
        Transmission delay and realised mean degree of the network.
    n, m, graph_seed : int
        Nodes, pinned nodes and seed of the connected ``G(n, p)`` draw.
    """

    c: np.ndarray
    tau_p: np.ndarray
    c_tau_p: np.ndarray
    prop5: np.ndarray
    exact: np.ndarray
    multiplicity: np.ndarray
    lyapunov: np.ndarray
    lyapunov_stderr: np.ndarray
    mu_star: float
    tau_r: float
    mean_degree: float
    n: int
    m: int
    graph_seed: int


def small_c_panel(parameter, values, *, n=ER_NETWORK["n"], c=FIG_SMALL_C["c"], f=FIG_SMALL_C["f"],
                  tau_r=FIG_SMALL_C["tau_r"], tau_p=FIG_SMALL_C["tau_p"], mean_degree=None, p=None,
                  graph_seed=0, pin_seed=0, lyapunov=True, verify=True, executor=None):
    """One panel of Fig. Fig4_small_c: ``Re lambda_1`` against one parameter, four ways.

    For every value of ``parameter`` the network :func:`pinsym.paper.network` is built with the other
    parameters fixed, and the panel records eq. (est) (first order, the paper's blue ``+``),
    the second-order estimate, eq. (LE) by simulation (the paper's red diamonds) and the
    certified exact dominant root (which the paper did not have).

    Parameters
    ----------
    parameter : {"c", "f", "mean_degree", "tau_r"}
        The parameter to sweep; the others keep the values given.
    values : sequence of float
        Its values (at least one).
    n, c, f, tau_r, tau_p, mean_degree, p, graph_seed, pin_seed
        As in :func:`pinsym.paper.network`; the defaults are the paper's network (``n = 100``,
        ``p = 0.03``) and the fixed values of the caption (``pinsym.paper.FIG_SMALL_C``:
        ``c = tau_r = tau_p = 0.1``, ``f = 0.3``).  Give ``mean_degree`` ``d`` (or ``p``) for
        ``G(n, d / (n - 1))``.  Sweeping ``mean_degree`` draws a new connected graph per value
        (from the same ``graph_seed``, ``p = d / (n - 1)``; a fixed ``p`` or ``mean_degree`` is
        then ignored); the pinned set (same ``pin_seed``) is then the same node set.
    lyapunov : bool
        Compute eq. (LE) (default); ``False`` leaves NaN.
    verify : bool
        Certify the dominant root with the argument principle (default; see
        :func:`pinsym.dominant_root`).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Where to evaluate the points (see :func:`pinsym.parallel.map_tasks`): ``None`` (default) a
        spawn-context process pool if the points are enough work to pay for its start-up,
        else this process; ``"serial"`` this process; ``"processes"`` the pool.  Every point
        is memoised on its parameters, so panels that share a point (the four panels of
        Fig. Fig4_small_c share their fixed values) compute it once.  The numbers do not
        depend on the executor.

    Returns
    -------
    SmallCPanel

    Raises
    ------
    ParameterError
        For an unknown ``parameter``, empty or non-finite ``values``, or invalid fixed values.
    AssumptionError
        If a network has no pinned node (Proposition 4; e.g. ``f * n < 0.5``).

    See Also
    --------
    large_c_panel : Fig. Fig5, the other end of the range of ``c``.
    pinsym.paper.network : the network of every point.
    pinsym.small_c_estimate : eq. (est) on one network.

    Notes
    -----
    Eq. (est) of [1]_ is ``Re lambda_1,est = -psi^T D phi c / (1 + tau_r psi^T K phi)`` with
    ``phi = 1`` and ``psi`` the left null vector of ``L``; for these undirected graphs it is
    eq. (approxc1), ``-f c / (1 + tau_r d)`` with ``f = m / n`` and ``d`` the mean degree.

    References
    ----------
    .. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
       transmission and pinning delays", IEEE Trans. Automat. Control.

    Examples
    --------
    >>> p = small_c_panel("tau_r", [0.1, 0.5], n=12, mean_degree=4.0, f=0.25, lyapunov=False)
    >>> bool(p.exact[0].real < p.exact[1].real)     # Re lambda_1 increases with tau_r
    True
    """
    if parameter not in SMALL_C_PARAMETERS:
        raise ParameterError(f"parameter: expected one of {SMALL_C_PARAMETERS}, got {parameter!r}")
    vals = _values("values", values)
    n = _v.integer("n", n, minimum=2)
    fixed = {"c": _v.real("c", minimum=0, value=c), "f": _v.real("f", minimum=0, value=f), "tau_r": _v.real("tau_r", minimum=0, value=tau_r),
             "p": edge_probability(n, p, mean_degree)}
    common = {"kind": "small", "n": n, "tau_p": _v.real("tau_p", minimum=0, value=tau_p),
              "graph_seed": _v.integer("graph_seed", graph_seed, minimum=0),
              "pin_seed": _v.integer("pin_seed", pin_seed, minimum=0), "lyapunov": bool(lyapunov),
              "verify": bool(verify)}
    tasks = []
    for v in vals:
        point = dict(fixed)
        if parameter == "mean_degree":
            point["p"] = edge_probability(n, mean_degree=v)
        else:
            point[parameter] = v
        tasks.append(dict(common, **point))
    rows = _run(tasks, executor)
    col = lambda key, dtype=float: np.array([r[key] for r in rows], dtype=dtype)  # noqa: E731
    return SmallCPanel(
        parameter=parameter, values=np.array(vals, dtype=float),
        c=col("c"), f=col("f"), tau_r=col("tau_r"), tau_p=col("tau_p"),
        mean_degree=col("realised_mean_degree"), graph_seed=col("graph_seed_used", int), m=col("m", int),
        slope=col("slope"), coefficient2=col("coefficient2"),
        estimate=col("estimate"), estimate2=col("estimate2"),
        lyapunov=col("lyapunov"), lyapunov_stderr=col("lyapunov_stderr"),
        exact=col("exact", complex), multiplicity=col("multiplicity", int))


def large_c_panel(cs, *, tau_p=None, tau_pc=1.0, n=FIG_LARGE_C["n"], f=FIG_LARGE_C["f"],
                  tau_r=FIG_LARGE_C["tau_r"], mean_degree=None, p=None, graph_seed=0, pin_seed=0,
                  lyapunov_max_c=100.0, verify=True, executor=None):
    """Fig. Fig5: the dominant root for large ``c`` and its limit ``mu*`` (Proposition 5).

    Parameters
    ----------
    cs : sequence of float
        Pinning strengths, ``> 0``.
    tau_p : float, optional
        A fixed pinning delay (the caption of Fig. Fig5 says ``0.1``).  Default ``None``: the
        text's choice ``tau_p = tau_pc / c``.
    tau_pc : float
        ``c tau_p`` when ``tau_p`` is ``None`` (the text takes ``1``); must be ``< pi / 2``.
    n, f, tau_r, mean_degree, p, graph_seed, pin_seed
        As in :func:`pinsym.paper.network`; the defaults are the paper's network (``n = 100``,
        ``p = 0.03``, ``m = 30`` pinned) and ``tau_r = 0.1`` (``pinsym.paper.FIG_LARGE_C``).
    lyapunov_max_c : float
        Compute eq. (LE) only for ``c <= lyapunov_max_c`` (NaN beyond): the default step
        (:func:`pinsym.default_dt`) is ``<= 0.1 / c``, so the cost of a simulation grows like ``c``.
        ``0`` computes none.
    verify : bool
        Certify every dominant root (default).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        As in :func:`small_c_panel`.

    Returns
    -------
    LargeCPanel

    Raises
    ------
    ParameterError
        For empty or non-positive ``cs`` or invalid parameters, or ``tau_pc >= pi / 2``.
    AssumptionError
        If ``mu*`` is undefined: no node or every node pinned.

    See Also
    --------
    small_c_panel : Fig. Fig4_small_c, small ``c``.
    pinsym.large_c_limit : ``mu*`` on one network.

    Notes
    -----
    With ``epsilon = 1 / c`` and ``mu = lambda / c`` the characteristic equation is
    (large_tau_ch) of [1]_; for ``c tau_p < pi / 2`` Proposition 5 gives
    ``lambda(c) = mu* + o(1)``, ``mu*`` the dominant root of (large_c_equ),
    ``y' = -K2 y + A22 y(t - tau_r)``.  A fixed ``tau_p`` violates the hypothesis once
    ``c >= pi / (2 tau_p)``; the points record it in ``prop5``.

    Examples
    --------
    >>> p = large_c_panel([10.0, 100.0], n=12, mean_degree=4.0, f=0.25, lyapunov_max_c=0)
    >>> bool(abs(p.exact[1] - p.mu_star) < abs(p.exact[0] - p.mu_star)), p.c_tau_p.tolist()
    (True, [1.0, 1.0])
    """
    c_vals = _values("cs", cs)
    if any(v <= 0 for v in c_vals):
        raise ParameterError(f"cs: expected pinning strengths > 0, got {list(cs)!r}")
    if tau_p is None:
        tau_pc = _v.real("tau_pc", minimum=0, value=tau_pc)
        if tau_pc >= math.pi / 2:
            raise ParameterError(f"tau_pc: expected c tau_p < pi/2 = {math.pi / 2:.6g}, got {tau_pc!r}")
        taus = [tau_pc / v for v in c_vals]
    else:
        taus = [_v.real("tau_p", minimum=0, value=tau_p)] * len(c_vals)
    le_max = _v.real("lyapunov_max_c", minimum=0, value=lyapunov_max_c)
    n = _v.integer("n", n, minimum=2)
    common = {"kind": "large", "n": n, "p": edge_probability(n, p, mean_degree),
              "f": _v.real("f", minimum=0, value=f), "tau_r": _v.real("tau_r", minimum=0, value=tau_r),
              "graph_seed": _v.integer("graph_seed", graph_seed, minimum=0),
              "pin_seed": _v.integer("pin_seed", pin_seed, minimum=0), "verify": bool(verify)}
    tasks = [dict(common, c=float(v), tau_p=float(t), lyapunov=bool(v <= le_max)) for v, t in zip(c_vals, taus)]
    rows = _run(tasks, executor)
    net, seed = network(n, common["p"], f=common["f"], c=1.0, tau_r=common["tau_r"], tau_p=0.0,
                        graph_seed=common["graph_seed"], pin_seed=common["pin_seed"])
    mu_star = large_c_limit(net)      # tau_p = 0 satisfies c tau_p < pi/2; mu* does not depend on it
    col = lambda key, dtype=float: np.array([r[key] for r in rows], dtype=dtype)  # noqa: E731
    c_arr, tp = np.array(c_vals, dtype=float), np.array(taus, dtype=float)
    return LargeCPanel(
        c=c_arr, tau_p=tp, c_tau_p=c_arr * tp, prop5=c_arr * tp < math.pi / 2,
        exact=col("exact", complex), multiplicity=col("multiplicity", int),
        lyapunov=col("lyapunov"), lyapunov_stderr=col("lyapunov_stderr"),
        mu_star=float(mu_star.real), tau_r=common["tau_r"], mean_degree=float(net.degrees.mean()),
        n=net.n, m=net.m, graph_seed=int(seed))


def loglog_slope(x, err):
    """Least-squares slope ``p`` of ``log|err|`` against ``log x``: the order of ``err ~ C x**p``.

    Returns
    -------
    (float, float)
        ``p`` and ``C``.

    Raises
    ------
    ParameterError
        If there are fewer than two points, or an ``x`` or ``err`` is zero, negative (``x``)
        or not finite.

    Examples
    --------
    >>> p, C = loglog_slope([0.1, 0.2, 0.4], [0.03, 0.12, 0.48])    # 3 x**2
    >>> round(p, 12), round(C, 12)
    (2.0, 3.0)
    """
    x = np.asarray(x, dtype=float).ravel()
    e = np.abs(np.asarray(err, dtype=complex).ravel())
    if x.size < 2 or x.size != e.size:
        raise ParameterError(f"x: expected two or more points matching err, got {x.size} and {e.size}")
    if not (np.all(np.isfinite(x)) and np.all(x > 0) and np.all(np.isfinite(e)) and np.all(e > 0)):
        raise ParameterError("x: expected finite x > 0 and finite non-zero err")
    p, logC = np.polyfit(np.log(x), np.log(e), 1)
    return float(p), float(np.exp(logC))


# ---------------------------------------------------------------------------- private helpers
def _run(tasks, executor):
    """:func:`_evaluate` over ``tasks`` through :func:`pinsym.parallel.memoised_map`."""
    return memoised_map(_evaluate, tasks, _CACHE, executor, maxsize=_CACHE_SIZE)


def _evaluate(task):
    """One point of a sweep (runs in a worker): plain data in, plain data out."""
    net, seed = network(task["n"], task["p"], f=task["f"], c=task["c"], tau_r=task["tau_r"],
                        tau_p=task["tau_p"], graph_seed=task["graph_seed"], pin_seed=task["pin_seed"])
    out = dict(task, graph_seed_used=int(seed), m=int(net.m), realised_mean_degree=float(net.degrees.mean()))
    if task["kind"] == "small":
        l1, l2 = small_c_coefficients(net)
        out.update(slope=l1, coefficient2=l2, estimate=l1 * net.c, estimate2=l1 * net.c + l2 * net.c ** 2)
    if task["lyapunov"]:
        le = lyapunov_exponent(net)
        out.update(lyapunov=float(le.value), lyapunov_stderr=float(le.stderr))
    else:
        out.update(lyapunov=math.nan, lyapunov_stderr=math.nan)
    root = dominant_root(net, verify=task["verify"])
    out.update(exact=complex(root.value), multiplicity=int(root.multiplicity))
    return out


def _values(name, values):
    """``values`` as a list of one or more finite floats; else ParameterError naming ``name``."""
    try:
        vals = [float(v) for v in np.asarray(values, dtype=float).ravel()]
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a sequence of numbers, got {values!r}") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ParameterError(f"{name}: expected one or more finite numbers, got {values!r}")
    return vals


# results print short: arrays by shape and range (pinsym._repr)
for _cls in (SmallCPanel, LargeCPanel):
    _cls.__repr__ = short_repr
del _cls
