"""The computations several claims share: Fig. single_region's curves, one pin per node, Prop. 4's ensemble.

=================================  ==========================================================
:func:`single_pin_comparison`      ``tau_p^M(c)`` under both readings against the exact boundary
:func:`pinned_node_scan`           ``tau_p^M`` for each node pinned alone, both readings
:func:`prop4_ensemble`             Proposition 4's trends on draws of ``G(n, d / (n - 1))``
=================================  ==========================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from ... import _validate as _v
from ..._repr import short_repr
from ...boundaries import stability_boundary
from ...criteria import gershgorin_delay_bound, single_pin_delay_bound, single_pin_delay_curve, small_c_estimate
from ...errors import ParameterError
from ...graphs import connected_gnp
from ...model import PinnedNetwork
from ...parallel import map_tasks
from ...spectrum import dominant_root
from .. import FIG_SINGLE_REGION, FIG_SMALL_C
from ..instance import network

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence
    from concurrent.futures import Executor

__all__ = ["C_SINGLE", "DIGRAPH_3Z_EDGES", "DIRECTED_CHORDS_EDGES", "ENSEMBLE_N", "ENSEMBLE_DEFAULTS",
           "ENSEMBLE_SWEEPS", "SinglePinComparison", "single_pin_comparison", "PinnedNodeScan", "pinned_node_scan",
           "EnsembleSweep", "Prop4Ensemble", "prop4_ensemble"]

#: The pinning strength of Fig. single_region and of the single-pin claims (the paper's 4.48).
C_SINGLE = FIG_SINGLE_REGION["c"]

#: A weighted, strongly connected digraph with real, well-conditioned spectrum whose modal
#: weights at node 3 have mixed signs: at ``c = 8`` eq. (eqnx2) has three positive roots z
#: (the digraph of ``tests/test_crosschecks.py``).  Edges ``(u, v, w)``: ``v`` receives from ``u``.
DIGRAPH_3Z_EDGES = (
    (0, 1, 5.0), (0, 2, 0.2), (0, 3, 5.0), (0, 4, 5.0), (1, 0, 1.0), (1, 2, 0.2), (1, 3, 1.0),
    (1, 4, 1.0), (2, 0, 0.2), (2, 1, 5.0), (2, 4, 0.2), (3, 1, 0.2), (3, 2, 1.0), (4, 0, 0.2),
    (4, 3, 1.0))

#: A weighted directed 6-ring with two chords: strongly connected, in- and out-degrees differ
#: (so the left Perron vector of ``L`` is not constant and ``1^T A psi != psi^T K 1``).
DIRECTED_CHORDS_EDGES = ((0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 4, 1.0), (4, 5, 1.0), (5, 0, 1.0),
                         (0, 3, 2.0), (4, 1, 0.5))

#: Prop. 4's ensemble: G(n, d / (n - 1)) draws of n nodes; c, tau_p as in Fig. Fig4_small_c.
ENSEMBLE_N = 50
ENSEMBLE_DEFAULTS = {"c": FIG_SMALL_C["c"], "tau_p": FIG_SMALL_C["tau_p"], "f": FIG_SMALL_C["f"],
                     "tau_r": FIG_SMALL_C["tau_r"], "mean_degree": 4.0}
ENSEMBLE_SWEEPS = {"f": (0.1, 0.2, 0.3, 0.5), "tau_r": (0.0, 0.1, 0.2, 0.5),
                   "mean_degree": (3.0, 4.0, 6.0, 10.0), "c": (0.05, 0.1, 0.2, 0.4)}


# ===================================================================== shared computations
def _paper_single_pin(pinned=FIG_SINGLE_REGION["pinned"], c=C_SINGLE):
    """The paper's network with one node pinned, ``tau_r = 0`` (Section IV)."""
    return network(pinned=[pinned], c=c, tau_r=0.0, tau_p=0.0)[0]


def _digraph_network(edges, pinned, c=1.0, tau_r=0.0, tau_p=0.0):
    G = nx.DiGraph()
    G.add_weighted_edges_from(edges)
    return PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p, nodelist=sorted(G))


@dataclass(frozen=True, repr=False)
class SinglePinComparison:
    """Result of :func:`single_pin_comparison`: ``tau_p^M(c)`` under both readings and the exact boundary.

    Attributes
    ----------
    c : ndarray
        The fine grid of pinning strengths of the two curves.
    tau_derived, tau_printed : ndarray
        ``tau_p^M(c)`` of Prop. single_pin_thm1 with the derived and the printed weights.
    c_exact : ndarray
        The coarser grid of the exact boundary.
    tau_exact : ndarray
        The exact first crossing (:func:`pinsym.stability_boundary`, certified counts).
    derived_at_exact, printed_at_exact : ndarray
        ``tau_p^M`` of each reading on ``c_exact``.
    gershgorin : ndarray
        Prop. 1's ``tau_p^* = H(c, L_qq)`` on ``c``.
    pinned, degree, n : int
        The pinned node, its degree and the number of nodes.
    """

    c: np.ndarray
    tau_derived: np.ndarray
    tau_printed: np.ndarray
    c_exact: np.ndarray
    tau_exact: np.ndarray
    derived_at_exact: np.ndarray
    printed_at_exact: np.ndarray
    gershgorin: np.ndarray
    pinned: int
    degree: int
    n: int

    def plot(self, ax=None):
        """Draw ``tau_p^M`` (both readings), the exact boundary and ``tau_p^*`` against ``c``; returns ``ax``."""
        import matplotlib.pyplot as plt

        from ...plotting import COLORS

        ax = plt.gca() if ax is None else ax
        ax.plot(self.c, self.tau_derived, "-", color=COLORS["estimate"], lw=1.5,
                label=r"$\tau_p^M$, derived weights")
        ax.plot(self.c, self.tau_printed, "--", color=COLORS["simulation"], lw=1.2,
                label=r"$\tau_p^M$, printed weights $1/n$")
        ax.plot(self.c, self.gershgorin, ":", color=COLORS["bound"], lw=1.2, label=r"$\tau_p^*$ (Prop. 1)")
        ax.plot(self.c_exact, self.tau_exact, "o", mfc="none", color=COLORS["exact"], ms=6,
                label="exact first crossing")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("pinning strength $c$")
        ax.set_ylabel(r"pinning delay $\tau_p$")
        return ax


def single_pin_comparison(net: PinnedNetwork | None = None, cs: Sequence[float] | None = None,
                          cs_exact: Sequence[float] | None = None,
                          executor: Executor | str | None = None) -> SinglePinComparison:
    """``tau_p^M(c)`` of Prop. single_pin_thm1 under both readings, against the exact boundary.

    Parameters
    ----------
    net : PinnedNetwork, optional
        One pinned node, ``tau_r = 0`` (default: the paper's network, node 0 pinned, as in
        Fig. single_region).
    cs : sequence of float, optional
        Fine grid of the two curves (default 25 points log-spaced on ``[0.2, 20]``).
    cs_exact : sequence of float, optional
        Grid of the exact boundary (default every 4th point of ``cs``: 7 points).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        For the checks of :func:`pinsym.stability_boundary`.

    Returns
    -------
    SinglePinComparison

    Raises
    ------
    AssumptionError
        If ``net`` does not satisfy the hypotheses of Prop. single_pin_thm1.
    ParameterError
        For a non-positive ``c``.
    """
    net = _paper_single_pin() if net is None else net
    cs = np.geomspace(0.2, 20.0, 25) if cs is None else np.asarray(cs, dtype=float)
    cx = cs[::4] if cs_exact is None else np.asarray(cs_exact, dtype=float)
    q = net.pinned[0] if net.m else None
    grid = np.union1d(cs, cx)                          # the two readings once, on both grids
    at = {reading: single_pin_delay_curve(net, grid, reading=reading).tau_p for reading in ("derived", "printed")}
    fine, coarse = np.searchsorted(grid, cs), np.searchsorted(grid, cx)
    boundary = stability_boundary(lambda c: net.replace(c=float(c)), cx, start="high", executor=executor)
    deg = float(net.degrees[q])
    return SinglePinComparison(
        c=cs, tau_derived=at["derived"][fine], tau_printed=at["printed"][fine], c_exact=cx, tau_exact=boundary.values,
        derived_at_exact=at["derived"][coarse], printed_at_exact=at["printed"][coarse],
        gershgorin=np.array([gershgorin_delay_bound(float(c), deg) for c in cs]), pinned=int(q),
        degree=int(round(deg)), n=int(net.n))


@dataclass(frozen=True, repr=False)
class PinnedNodeScan:
    """Result of :func:`pinned_node_scan`: ``tau_p^M`` of each pinned node, both readings.

    Attributes
    ----------
    c : float
    nodes, degrees : ndarray of int
        The pinned node of each row and its degree.
    tau_derived, tau_printed : ndarray
        ``tau_p^M`` with the derived (= the exact first crossing for an undirected graph) and the
        printed weights.
    gershgorin : ndarray
        Prop. 1's ``tau_p^* = H(c, degree)``.
    """

    c: float
    nodes: np.ndarray
    degrees: np.ndarray
    tau_derived: np.ndarray
    tau_printed: np.ndarray
    gershgorin: np.ndarray


def pinned_node_scan(net: PinnedNetwork | None = None, nodes: Iterable[int] | None = None) -> PinnedNodeScan:
    """``tau_p^M`` of Prop. single_pin_thm1 for each node pinned alone, under both readings.

    Parameters
    ----------
    net : PinnedNetwork, optional
        ``tau_r = 0``, one pinned node (replaced row by row), ``c`` used (default: the paper's
        network at ``c = 4.48``).
    nodes : iterable of int, optional
        The nodes to pin (default: the lowest-index node of each distinct degree, and node 0).

    Returns
    -------
    PinnedNodeScan

    Raises
    ------
    AssumptionError
        If a network does not satisfy the hypotheses of Prop. single_pin_thm1.
    """
    net = _paper_single_pin() if net is None else net
    deg = np.rint(net.degrees).astype(int)
    if nodes is None:
        nodes = sorted({0} | {int(np.flatnonzero(deg == d)[0]) for d in np.unique(deg)})
    nodes = np.array([int(i) for i in nodes], dtype=int)
    td, tp = [], []
    for i in nodes:
        one = net.replace(pinned=[int(i)])
        td.append(float(single_pin_delay_bound(one, dps=20).tau_p))
        tp.append(float(single_pin_delay_bound(one, dps=20, reading="printed").tau_p))
    return PinnedNodeScan(c=float(net.c), nodes=nodes, degrees=deg[nodes], tau_derived=np.array(td),
                          tau_printed=np.array(tp),
                          gershgorin=np.array([gershgorin_delay_bound(net.c, float(d)) for d in deg[nodes]]))


@dataclass(frozen=True, repr=False)
class EnsembleSweep:
    """One sweep of :class:`Prop4Ensemble`: the exact dominant root and eq. (est) per value and draw.

    Attributes
    ----------
    parameter : str
        ``"f"``, ``"tau_r"``, ``"mean_degree"`` or ``"c"``.
    values : ndarray, shape (k,)
    exact : ndarray, shape (k, size)
        ``Re lambda_1`` (certified dominant root); ``-exact`` is the decay rate.
    estimate : ndarray, shape (k, size)
        Eq. (est), ``lambda_1^1 c``.
    mean_degree : ndarray, shape (k, size)
        Realised mean degree of each draw.
    tau_r : float
        The transmission delay of the sweep (for ``"tau_r"``: its values instead).
    """

    parameter: str
    values: np.ndarray
    exact: np.ndarray
    estimate: np.ndarray
    mean_degree: np.ndarray
    tau_r: float

    def fraction(self, sign: int, what: str = "rate") -> float:
        """Fraction of draws along which ``what`` moves with sign ``sign`` at every step of ``values``.

        ``what`` is ``"rate"`` (``-Re lambda_1``) or ``"error"`` (``|est - exact|``); ``sign`` is
        ``+1`` (strictly increasing) or ``-1`` (strictly decreasing).
        """
        y = -self.exact if what == "rate" else np.abs(self.estimate - self.exact)
        return float(np.mean(np.all(sign * np.diff(y, axis=0) > 0, axis=0)))

    def mean_moves(self, sign: int, what: str = "rate") -> bool:
        """Whether the ensemble mean of ``what`` moves with sign ``sign`` at every step."""
        y = -self.exact if what == "rate" else np.abs(self.estimate - self.exact)
        return bool(np.all(sign * np.diff(y.mean(axis=1)) > 0))


@dataclass(frozen=True, repr=False)
class Prop4Ensemble:
    """Result of :func:`prop4_ensemble`: Proposition 4's trends on draws of ``G(n, d / (n - 1))``.

    Attributes
    ----------
    n, size, seed : int
        Nodes per graph, draws, seed.
    fixed : dict
        The values held fixed: ``c``, ``tau_p``, ``f``, ``tau_r``, ``mean_degree``.
    sweeps : dict of str -> EnsembleSweep
        ``"f"`` (nested pinned sets), ``"tau_r"``, ``"mean_degree"`` (at ``fixed["tau_r"]``),
        ``"mean_degree at tau_r = 0"`` and ``"c"``.
    """

    n: int
    size: int
    seed: int
    fixed: dict
    sweeps: dict

    def plot(self, name: str, ax=None, what: str = "rate"):
        """Draw sweep ``name``: the ensemble mean and its min--max band; returns ``ax``."""
        import matplotlib.pyplot as plt

        from ...plotting import COLORS

        ax = plt.gca() if ax is None else ax
        s = self.sweeps[name]
        y = -s.exact if what == "rate" else np.abs(s.estimate - s.exact)
        colour = COLORS["exact"] if "tau_r = 0" not in name else COLORS["simulation"]
        label = rf"$\tau_r = {s.tau_r:g}$" if s.parameter == "mean_degree" else f"{self.size} draws"
        ax.fill_between(s.values, y.min(axis=1), y.max(axis=1), color=colour, alpha=0.18, lw=0)
        ax.plot(s.values, y.mean(axis=1), "o-", color=colour, ms=4, label=label)
        return ax


for _cls in (SinglePinComparison, PinnedNodeScan, EnsembleSweep, Prop4Ensemble):
    _cls.__repr__ = short_repr
del _cls


def _ensemble_point(task):
    """One point of :func:`prop4_ensemble` (runs in a worker): ``(mean degree, Re lambda_1, est)``."""
    n, p, graph_seed, pin_seed, m, c, tau_r, tau_p = task
    G, _ = connected_gnp(n, p, seed=graph_seed)
    pinned = sorted(int(i) for i in np.random.default_rng(pin_seed).permutation(n)[:m])
    net = PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p, nodelist=range(n))
    return float(net.degrees.mean()), float(dominant_root(net).value.real), float(small_c_estimate(net))


def prop4_ensemble(size: int = 12, seed: int = 0, n: int = ENSEMBLE_N, executor: Executor | str | None = None
                   ) -> Prop4Ensemble:
    """Proposition 4's claimed trends, on ``size`` draws of ``G(n, d / (n - 1))``.

    Every draw ``k`` is the first connected ``G(n, d / (n - 1))`` from seed
    ``10000 (size seed + k)`` on (:func:`pinsym.connected_gnp`), its pinned sets the first
    ``round(f n)`` nodes of one seeded random permutation (nested: a larger ``f`` adds pinned
    nodes).  Sweeps (:data:`ENSEMBLE_SWEEPS`), the others at :data:`ENSEMBLE_DEFAULTS`
    (``c = tau_p = tau_r = 0.1``, ``f = 0.3``, the caption's; mean degree 4): ``f``,
    ``tau_r``, the nominal mean degree ``d`` (each ``d`` its own draw, at ``tau_r = 0.1`` and at
    ``tau_r = 0``) and ``c``.  Each point: the certified dominant root and eq. (est).

    Parameters
    ----------
    size : int
        Draws per point, ``>= 2``.
    seed : int
        Seed of the graph and pin seeds, ``>= 0``.
    n : int
        Nodes per graph, ``n - 1 >=`` the largest mean degree of the sweep (10).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Where the points are computed (:func:`pinsym.parallel.map_tasks`; default: a process
        pool when the work pays for it).  The result does not depend on it.

    Returns
    -------
    Prop4Ensemble

    Raises
    ------
    ParameterError
        For ``size``, ``seed`` or ``n`` out of range.
    """
    size = _v.integer("size", size, minimum=2)
    seed = _v.integer("seed", seed, minimum=0)
    n = _v.integer("n", n, minimum=2)
    if n - 1 < max(ENSEMBLE_SWEEPS["mean_degree"]):
        raise ParameterError(f"n: G(n, d / (n - 1)) needs n - 1 >= the largest mean degree d = "
                             f"{max(ENSEMBLE_SWEEPS['mean_degree']):g} of the sweep, got n = {n}")
    fx = dict(ENSEMBLE_DEFAULTS)
    base = [10_000 * (size * seed + k) for k in range(size)]

    def task(k, f=fx["f"], tau_r=fx["tau_r"], d=fx["mean_degree"], c=fx["c"]):
        return (n, float(d) / (n - 1), base[k], 10_000 * seed + k, int(round(f * n)), float(c), float(tau_r),
                float(fx["tau_p"]))

    plan = {"f": [[task(k, f=v) for k in range(size)] for v in ENSEMBLE_SWEEPS["f"]],
            "tau_r": [[task(k, tau_r=v) for k in range(size)] for v in ENSEMBLE_SWEEPS["tau_r"]],
            "mean_degree": [[task(k, d=v) for k in range(size)] for v in ENSEMBLE_SWEEPS["mean_degree"]],
            "mean_degree at tau_r = 0": [[task(k, d=v, tau_r=0.0) for k in range(size)]
                                         for v in ENSEMBLE_SWEEPS["mean_degree"]],
            "c": [[task(k, c=v) for k in range(size)] for v in ENSEMBLE_SWEEPS["c"]]}
    unique = list(dict.fromkeys(t for rows in plan.values() for row in rows for t in row))
    got = dict(zip(unique, map_tasks(_ensemble_point, unique, executor)))
    sweeps = {}
    for name, rows in plan.items():
        arr = np.array([[got[t] for t in row] for row in rows])          # (k, size, 3)
        key = "mean_degree" if name.startswith("mean_degree") else name
        sweeps[name] = EnsembleSweep(parameter=key, values=np.array(ENSEMBLE_SWEEPS[key], dtype=float),
                                     exact=arr[:, :, 1], estimate=arr[:, :, 2], mean_degree=arr[:, :, 0],
                                     tau_r=0.0 if name.endswith("= 0") else float(fx["tau_r"]))
    return Prop4Ensemble(n=n, size=size, seed=seed, fixed=fx, sweeps=sweeps)

