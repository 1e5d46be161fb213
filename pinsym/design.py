"""Which nodes to pin: the exact pinning design of a network.

=================================  ==========================================================
:func:`rank_pins`                  every node as the single pinned node, scored by its exact
                                   delay margin in ``tau_p`` or its decay rate, with the
                                   paper's bounds and the usual heuristics beside it
:func:`select_pins`                ``m`` pinned nodes: greedy (lazy) or exhaustive, the
                                   objective after each added node, hypothesis (H) first
:func:`evaluate_pins`              the objective of a given pinned set (baselines: the
                                   ``m`` nodes of largest degree, random sets)
:func:`evaluate_pin_sets`          the same for many sets, sharing the sweep
:class:`PinRanking`                the table of :func:`rank_pins`, best first
:class:`PinSelection`              the result of :func:`select_pins`
=================================  ==========================================================

The paper [1]_ ends by noting that the choice of the pinned nodes is open.  Here it is
answered with the exact quantities of the engine, not with a bound:

* ``objective="delay_margin"``: the largest pinning delay the network takes, the first
  crossing of :func:`pinsym.delay_margin` in ``tau_p`` at the given ``c`` and ``tau_r``;
* ``objective="decay_rate"``: ``-Re lam_1``, the exponential rate at which the pinned
  network converges at the given ``c``, ``tau_r``, ``tau_p`` (the certified dominant root of
  :func:`pinsym.dominant_root`).

Larger is better for both.

How the margins of many pinned sets are computed
------------------------------------------------
With ``S`` the pinned set and ``M(w) = j w I + K - A e^{-j w tau_r}`` (the characteristic
matrix without the pinning term), ``j w`` is a root at pinning delay ``tau_p`` iff
``-1 / (c g)`` is ``e^{-j w tau_p}`` for an eigenvalue ``g`` of ``G_S(w) = [M(w)^{-1}]_SS``
(the frequency sweep of :func:`pinsym.margins.crossing_delays`).  ``M`` does not depend on
``S``: every candidate set shares it.  With ``tau_r = 0``, one eigen-decomposition
``L = V diag(theta) V^{-1}`` gives ``G_S(w)`` for every ``S`` and ``w`` as
``V_S diag(1 / (j w + theta)) (V^{-1})_S`` (:class:`pinsym._sweep.Modes`), so ranking all
``n`` single pins costs one ``n_w x n x n`` product for the whole grid of ``n_w``
frequencies instead of ``n`` sweeps of ``n_w`` factorisations each; with ``tau_r > 0`` the
diagonal of ``M(w)^{-1}`` is formed once per frequency.  Each sign change of
``c |g| - 1`` on the grid is refined by Brent's method, the delay of each crossing read
from its phase, and only the first crossing gets null vectors (its backward error and root
speed).  The margin is then certified as :func:`pinsym.delay_margin` certifies a crossing:
the engine's root count finds no root right of the axis at ``tau (1 - d)`` and one at
``tau (1 + d)``.  A node whose crossing fails that check is handed to
:func:`pinsym.delay_margin` (``method="march"``).

The greedy selection adds, at every step, the node whose addition gives the largest
objective.  ``lazy=True`` (default) re-evaluates candidates in the order of their gains at
the previous step and stops as soon as a fresh gain is at least every stale one (Minoux's
lazy greedy): it picks what the full greedy picks whenever gains do not grow as the set
grows, which :func:`select_pins` does not assume -- ``lazy=False`` evaluates every
candidate at every step, and ``method="exhaustive"`` every set.

Examples
--------
>>> import networkx as nx
>>> import pinsym as ps
>>> r = ps.rank_pins(nx.path_graph(5), c=2.0)          # tau_r = 0: the middle is best
>>> r.node[0], [round(float(x), 6) for x in r.score[:2]], bool(r.certified.all())
(2, [2.642177, 2.359546], True)

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from . import _run
from . import _validate as _v
from ._crossing import VERIFY_DELTA, kit_of, verify_counts, zero_delay_bound
from ._repr import short_repr
from ._sweep import Modes, _Reduced, frequency_grid
from .errors import AssumptionError, ParameterError, PinnedSetError, PinsymError
from .model import PinnedNetwork
from .parallel import progress_map

if TYPE_CHECKING:
    from collections.abc import Iterable

    import networkx as nx

__all__ = ["rank_pins", "select_pins", "evaluate_pins", "evaluate_pin_sets", "PinRanking", "PinSelection", "OBJECTIVES",
           "METHODS", "EXHAUSTIVE_MAX_SETS", "HEURISTICS", "SWAP_MAX_EVALUATIONS", "LAZY_ABOVE", "MARGIN_CHUNK"]

#: The objectives: the exact delay margin in ``tau_p`` and the decay rate ``-Re lam_1``.
OBJECTIVES = ("delay_margin", "decay_rate")
#: The methods of :func:`select_pins`.
METHODS = ("greedy", "exhaustive")
#: Largest number of pinned sets ``method="exhaustive"`` evaluates (it refuses more).
EXHAUSTIVE_MAX_SETS = 20_000
#: ``select_pins(lazy=None)`` is the full greedy up to this many evaluations (``n m``), by objective.
LAZY_ABOVE = {"delay_margin": 5000, "decay_rate": 500}
#: The evaluations the exchanges of ``select_pins(swap=None)`` may spend, by objective (a delay
#: margin from the shared sweep: ~10-40 ms; a decay rate: one certified dominant root,
#: ~0.05-0.5 s at n = 100).
SWAP_MAX_EVALUATIONS = {"delay_margin": 300, "decay_rate": 40}
#: A pinned set's sweep first takes every ``COARSE``-th frequency of the grid ...
COARSE = 4
#: ... and then every frequency of the coarse intervals where ``c |g| - 1`` changes sign or
#: comes within ``max(NEAR, 2 x its change over the interval)`` of 0 for a modulus ``|g|``
#: (the moduli are smooth in ``log w``: a coarse step is a factor 1.06 in ``w``).
NEAR = 0.1
#: Coarse points per band of the top-down sweep of a symmetric network (:meth:`_Design._margin`):
#: about 0.65 of a decade of the grid.
BAND = 24
#: Pinned sets per executor task when many unrelated sets' delay margins are spread over an
#: executor (:func:`evaluate_pin_sets`, the exhaustive search): about 0.2-1.5 s of sweeps on
#: the karate club (sets of 1-5 nodes, 2-30 ms each).
MARGIN_CHUNK = 50
#: The heuristic columns of :class:`PinRanking` (larger = the heuristic prefers the node).
HEURISTICS = ("degree", "eigenvector", "pagerank", "psi", "small_c")


# =============================================================================== results
@dataclass(frozen=True, repr=False)
class PinRanking:
    """Every node as the single pinned node, best first: the result of :func:`rank_pins`.

    Attributes
    ----------
    objective : str
        ``"delay_margin"`` or ``"decay_rate"``.
    node : tuple
        Node labels, best first.
    index : ndarray of int
        Their indices in the network.
    score : ndarray
        The objective: the exact delay margin in ``tau_p`` (``inf``: no crossing at any
        frequency, stable for every ``tau_p``), or the decay rate ``-Re lam_1``.  ``0`` for a
        node whose pinning leaves hypothesis (H) violated (a root at 0 for every delay).
    omega : ndarray
        The crossing frequency of the margin, or ``|Im lam_1|`` of the dominant root.
    certified : ndarray of bool
        Whether the engine's root counts certify the score (see :func:`rank_pins`).
    status : tuple of str
        ``"crossing"`` (a margin), ``"no_crossing"`` (``score = inf``), ``"root"`` (a decay
        rate), ``"violates_H"``.
    degree, eigenvector, pagerank, psi, small_c : ndarray
        Heuristics (see :func:`rank_pins`): weighted out-degree, eigenvector centrality,
        PageRank (of the direction of influence), Proposition 4's weight ``psi_i`` and its
        second-order small-``c`` decay rate ``-(lam^1 c + lam^2 c**2)``; ``nan`` where the
        hypothesis of a formula fails.
    tau_p_M, tau_p_star : ndarray
        The paper's bounds for the node as single pin: Proposition single_pin_thm1's
        ``tau_p^M`` (``tau_r = 0`` only, else ``nan``) and Proposition 1's ``tau_p^*``.
    c, tau_r, tau_p : float
        The parameters (``tau_p`` is not used by the delay margin).
    evaluations : int
        Engine calls (root counts, dominant roots, fallback margins).
    seconds : float
        Wall-clock time.
    notes : tuple of str
        What was not computed and why.
    """

    objective: str
    node: tuple
    index: np.ndarray
    score: np.ndarray
    omega: np.ndarray
    certified: np.ndarray
    status: tuple
    degree: np.ndarray
    eigenvector: np.ndarray
    pagerank: np.ndarray
    psi: np.ndarray
    small_c: np.ndarray
    tau_p_M: np.ndarray
    tau_p_star: np.ndarray
    c: float
    tau_r: float
    tau_p: float
    evaluations: int = 0
    seconds: float = 0.0
    notes: tuple = ()

    __repr__ = short_repr

    def __len__(self):
        return len(self.node)

    def row(self, node):
        """The row of one node (by label) as a dict."""
        try:
            i = self.node.index(node)
        except ValueError:
            raise ParameterError(f"node: {node!r} is not in the ranking") from None
        cols = ("index", "score", "omega", "certified", "status") + HEURISTICS + ("tau_p_M", "tau_p_star")
        out = {"node": node, "rank": i + 1}
        for name in cols:
            v = getattr(self, name)[i]
            out[name] = v.item() if hasattr(v, "item") else v
        return out

    def order_by(self, column):
        """Node labels ordered by a heuristic column, largest first (ties in node order)."""
        col = _v.choice("column", column, HEURISTICS + ("tau_p_M", "tau_p_star", "score"))
        vals = np.asarray(getattr(self, col), dtype=float)
        vals = _tie_groups(np.where(np.isfinite(vals), vals, -np.inf))
        keyed = sorted(range(len(self)), key=lambda i: (-vals[i], self.index[i]))
        return tuple(self.node[i] for i in keyed)

    def regret(self, column):
        """``score(best) - score of the node the heuristic ``column`` ranks first``: what
        pinning by that rule loses (``0`` when it finds the best node).  Where the rule ties
        several nodes for first (``tau_p_star``: every node of the smallest degree), their
        mean score."""
        col = _v.choice("column", column, HEURISTICS + ("tau_p_M", "tau_p_star"))
        vals = np.asarray(getattr(self, col), dtype=float)
        fin = np.isfinite(vals)
        if not fin.any():
            return math.nan
        top = fin & (_tie_groups(np.where(fin, vals, -np.inf)) == _tie_groups(np.where(fin, vals, -np.inf))[fin].max())
        return float(self.score[0] - np.mean(self.score[top]))

    def spearman(self, column):
        """Spearman's rank correlation between the score and a heuristic column."""
        from scipy.stats import spearmanr

        col = _v.choice("column", column, HEURISTICS + ("tau_p_M", "tau_p_star"))
        x, y = np.asarray(self.score, float), np.asarray(getattr(self, col), float)
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3:
            return math.nan
        # scores tied to rounding (structurally equivalent nodes) rank as ties
        x, y = _tie_groups(x[ok]), _tie_groups(y[ok])
        if np.all(x == x[0]) or np.all(y == y[0]):
            return math.nan             # a constant column: no rank correlation
        return float(spearmanr(x, y).statistic)

    def table(self, rows=10):
        """The first ``rows`` rows as text."""
        head = (f"{'rank':>4} {'node':>8} {'score':>12} {'omega':>10} {'cert':>5} {'degree':>7} "
                f"{'eigvec':>7} {'pagerank':>8} {'tau_p^M':>10} {'tau_p*':>9}")
        lines = [f"objective {self.objective}, c = {self.c:g}, tau_r = {self.tau_r:g}"
                 + (f", tau_p = {self.tau_p:g}" if self.objective == "decay_rate" else ""), head]
        for i in range(min(int(rows), len(self))):
            lines.append(f"{i + 1:>4} {str(self.node[i]):>8} {self.score[i]:>12.6g} {self.omega[i]:>10.5g} "
                         f"{'yes' if self.certified[i] else 'no':>5} {self.degree[i]:>7.4g} "
                         f"{self.eigenvector[i]:>7.3f} {self.pagerank[i]:>8.4f} {self.tau_p_M[i]:>10.6g} "
                         f"{self.tau_p_star[i]:>9.4g}")
        return "\n".join(lines)

    def as_dict(self):
        """Plain data (lists, floats, strings; ``None`` for ``nan`` and ``inf``) for JSON."""
        return {f: _plain(getattr(self, f)) for f in self.__dataclass_fields__}

    def plot(self, **kwargs):
        """:func:`pinsym.plotting.pin_ranking` of this ranking."""
        from . import plotting

        return plotting.pin_ranking(self, **kwargs)


@dataclass(frozen=True, repr=False)
class PinSelection:
    """``m`` pinned nodes: the result of :func:`select_pins`.

    Attributes
    ----------
    objective, method : str
    nodes : tuple
        The selected labels; for ``"greedy"`` in the order they were added.
    index : tuple of int
        Their indices.
    sets : tuple of tuple
        The pinned set after each step (labels): for ``"greedy"`` the prefixes of
        ``nodes``; for ``"exhaustive"`` the best set of each size ``1 .. m`` (not nested in
        general).
    values : ndarray
        The objective of each of ``sets`` (``0`` while (H) fails).
    certified : ndarray of bool
        Whether each value is certified by the engine's root counts.
    forced : int
        How many of the first steps were forced by hypothesis (H) (one node in each
        unpinned source component of a directed or disconnected graph).
    lazy : bool
        Whether the greedy re-evaluated candidates lazily.
    swaps : tuple of (removed, added, value)
        The exchanges of the local search that followed the greedy, each improving the
        objective (labels and the value after it); ``nodes`` is the set after them.
    final_certified : bool
        Whether the value of ``nodes`` is certified.
    evaluations : int
        Objective evaluations (pinned sets whose margin or dominant root was computed).
    c, tau_r, tau_p : float
    seconds : float
    notes : tuple of str
    """

    objective: str
    method: str
    nodes: tuple
    index: tuple
    sets: tuple
    values: np.ndarray
    certified: np.ndarray
    forced: int
    lazy: bool
    evaluations: int
    c: float
    tau_r: float
    tau_p: float
    swaps: tuple = ()
    final_value: float = math.nan
    final_certified: bool = False
    seconds: float = 0.0
    notes: tuple = ()

    __repr__ = short_repr

    @property
    def value(self):
        """The objective of the final set ``nodes`` (after the exchanges, if any)."""
        return float(self.final_value)

    def as_dict(self):
        """Plain data (lists, floats, strings; ``None`` for ``nan`` and ``inf``) for JSON."""
        return {f: _plain(getattr(self, f)) for f in self.__dataclass_fields__}


def _plain(v):
    """A field of a result as JSON-ready data."""
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, (tuple, list)):
        return [_plain(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, np.generic):
        return _plain(v.item())
    return str(v)


# =============================================================================== API
def rank_pins(net_or_graph: PinnedNetwork | nx.Graph, *, c: float | None = None, tau_r: float | None = None,
              tau_p: float | None = None, objective: str = "delay_margin", certify: bool = True,
              bounds: bool = True, weight: str | None = "weight", executor: object = None,
              progress: bool = False, max_seconds: float | None = None) -> PinRanking:
    """Every node as the single pinned node, scored exactly and sorted best first.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx.Graph / DiGraph
        The network (its pinned set is not used) or a graph (``c`` is then required).
    c, tau_r, tau_p : float, optional
        Pinning strength (``> 0``) and delays; default: the network's (a graph: ``tau_r =
        tau_p = 0``).  The delay margin does not use ``tau_p``.
    objective : {"delay_margin", "decay_rate"}
        The exact delay margin in ``tau_p`` (first crossing) or the decay rate
        ``-Re lam_1`` at ``(c, tau_r, tau_p)``.
    certify : bool
        Certify every score by the engine's root counts (default).  ``False`` gives the
        sweep's margins (exact crossings, not checked by a count) in a fraction of the time;
        it does not apply to ``"decay_rate"``, whose dominant roots are certified when the
        engine can.
    bounds : bool
        Compute the column ``tau_p_M`` (Proposition single_pin_thm1, one eigen-decomposition
        for all nodes).  ``tau_p_star`` (Proposition 1) is always there; its first use in a
        process derives ``H`` in SymPy (about 2 s).
    weight : str or None
        Edge attribute of a graph's weights.
    executor : Executor, "serial", "processes" or None
        Where the root counts and dominant roots run (:func:`pinsym.parallel.map_tasks`).
    progress : bool
        A progress bar over the nodes (stderr).
    max_seconds : float, optional
        Time budget; :class:`~pinsym.BudgetExceeded` when it runs out.

    Returns
    -------
    PinRanking

    Raises
    ------
    ParameterError
        For a bad argument (``c <= 0``, an unknown objective, a graph without ``c``).
    HypothesisViolation
        If the graph has more than one source component, so that no single pinned node
        satisfies (H).

    See Also
    --------
    select_pins : several pinned nodes.
    pinsym.delay_margin : the margin of one network (the scores equal it node by node).

    Notes
    -----
    *Heuristics.*  ``degree``: the total weight of the node's outgoing links (its degree
    for an undirected graph).  ``eigenvector``: the Perron vector of ``A^T`` (a node is
    central if it sends to central nodes), scaled to maximum 1.  ``pagerank``: networkx's
    PageRank (damping 0.85) of the graph with every link reversed (influence flows from the
    pinned node along its links).  ``psi``: Proposition 4's weight ``psi_i`` of the left
    null vector of ``L`` (``1/n`` for every node of an undirected graph, so the first order
    cannot tell nodes apart).  ``small_c``: the decay rate predicted by the second-order
    expansion ``lam_1 = lam^1 c + lam^2 c**2`` of :func:`pinsym.small_c_coefficients` for
    the node as single pin (strongly connected graphs).

    *Certification.*  A margin is certified when the engine counts no root right of the
    imaginary axis at ``tau (1 - d)`` and at least one at ``tau (1 + d)``
    (:data:`~pinsym.margins.VERIFY_DELTA` and up).  That the crossing is the *first* rests
    on the sweep, which finds every crossing whose sign change of ``c |g| - 1`` the grid
    resolves (as for ``delay_margin(method="sweep")``).
    """
    t0 = time.perf_counter()
    objective = _v.choice("objective", objective, OBJECTIVES)
    net = _network(net_or_graph, c, tau_r, tau_p, weight)
    with _run.engine_call("rank_pins", net.n, max_seconds=max_seconds):
        design = _Design(net, objective)
        comps = net.source_components()
        if len(comps) > 1:
            from .errors import HypothesisViolation

            raise HypothesisViolation(
                f"rank_pins: the graph has {len(comps)} source components (the first: "
                f"{_labels(net, comps[0])[:5]}); no single pinned node satisfies hypothesis (H). "
                "Use select_pins with m >= the number of source components", comps,
                [_labels(net, comp) for comp in comps])
        feasible = comps[0]
        n = net.n
        score = np.zeros(n)
        omega = np.full(n, np.nan)
        certified = np.ones(n, dtype=bool)
        status = ["violates_H"] * n
        if objective == "delay_margin":
            results = design.single_margins(feasible, certify, executor, progress)
        else:
            results = design.decay_rates([[i] for i in feasible], executor, progress)
            if not certify:
                results = [(v, om, False, st) for v, om, _, st in results]
        for i, (val, om, cert, st) in zip(feasible, results):
            score[i], omega[i], certified[i], status[i] = val, om, cert, st
        heur = _heuristics(net)
        tau_M, notes = _tau_p_M(net, feasible, bounds)
        tau_star = _tau_p_star(net)
        tied = _tie_groups(np.where(np.isnan(score), -np.inf, score))
        order = sorted(range(n), key=lambda i: (-tied[i], i))
        evaluations = design.evaluations
    pick = np.array(order, dtype=int)
    return PinRanking(
        objective=objective, node=tuple(net.nodes[i] for i in order), index=pick, score=score[pick],
        omega=omega[pick], certified=certified[pick], status=tuple(status[i] for i in order),
        degree=heur["degree"][pick], eigenvector=heur["eigenvector"][pick], pagerank=heur["pagerank"][pick],
        psi=heur["psi"][pick], small_c=heur["small_c"][pick], tau_p_M=tau_M[pick], tau_p_star=tau_star[pick],
        c=float(net.c), tau_r=float(net.tau_r), tau_p=float(net.tau_p), evaluations=int(evaluations),
        seconds=time.perf_counter() - t0, notes=tuple(notes + heur["notes"]))


def select_pins(net_or_graph: PinnedNetwork | nx.Graph, m: int, *, c: float | None = None,
                tau_r: float | None = None, tau_p: float | None = None, objective: str = "delay_margin",
                method: str = "greedy", lazy: bool | None = None, swap: bool | None = None, start: Iterable = (),
                certify: bool = True,
                max_sets: int = EXHAUSTIVE_MAX_SETS, weight: str | None = "weight", executor: object = None,
                progress: bool = False, max_seconds: float | None = None) -> PinSelection:
    """``m`` pinned nodes that maximise the delay margin or the decay rate.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        As in :func:`rank_pins` (the network's pinned set is not used).
    m : int
        Number of pinned nodes, ``1 <= m <= n``.
    c, tau_r, tau_p, objective, weight, executor, progress, max_seconds
        As in :func:`rank_pins`.
    method : {"greedy", "exhaustive"}
        ``"greedy"``: add the best node one at a time.  ``"exhaustive"``: every set of each
        size ``1 .. m`` (at most ``max_sets`` sets in all), to measure the greedy's gap.
    lazy : bool, optional
        Greedy only: re-evaluate candidates lazily (see the module docstring).  Default:
        every candidate at every step (the full greedy) while that costs at most
        :data:`LAZY_ABOVE` ``[objective]`` evaluations in all (``n m``), lazily above.  The
        lazy greedy equals the full one only when gains do not grow as the set grows; on the
        karate club at ``c = 1.5`` it ends at half the full greedy's margin for ``m = 4, 5``.
    swap : bool, optional
        Greedy only: after the greedy, exchange a selected node for an unselected one as
        soon as that improves the objective (the candidates in the order of their single-pin
        objective), starting from the better of the greedy's set and the ``m`` best single
        pins.  ``True``: until a local optimum (no exchange improves; a pass costs up to
        ``m (n - m)`` evaluations); ``None`` (default): the same within
        :data:`SWAP_MAX_EVALUATIONS` ``[objective]`` evaluations (a note says when they ran
        out); ``False``: the greedy's set as it is.  The margin in ``tau_p`` is not submodular in the pinned set
        -- it usually falls as nodes are added -- and the greedy alone can end far below the
        ``m`` nodes of largest degree (``benchmarks/bench_design.py``); the exchanges are
        reported in ``swaps``.
    start : iterable of labels
        Nodes pinned before the selection starts (counted in ``m``).
    certify : bool
        Certify the value of the set after each step by the engine's root counts.
    max_sets : int
        Exhaustive only: the largest number of sets to evaluate.

    Returns
    -------
    PinSelection

    Raises
    ------
    ParameterError
        For a bad ``m``, ``method``, ``objective``, or an exhaustive search over more than
        ``max_sets`` sets.
    PinnedSetError
        If ``m`` is smaller than the number of source components (no set of ``m`` nodes
        satisfies (H)), or ``start`` holds an unknown or repeated node.

    Notes
    -----
    A directed (or disconnected) graph whose source components are not all pinned has the
    root 0 at every delay: hypothesis (H).  The first steps therefore pin one node in each
    unpinned source component (``forced`` of them): the node of the component that
    maximises the objective with every other unpinned source component pinned at its node
    of largest out-degree.  The free steps then range over all nodes.
    """
    t0 = time.perf_counter()
    objective = _v.choice("objective", objective, OBJECTIVES)
    method = _v.choice("method", method, METHODS)
    net = _network(net_or_graph, c, tau_r, tau_p, weight)
    n = net.n
    m = _v.integer("m", m, minimum=1)
    if m > n:
        raise ParameterError(f"m: at most n = {n} nodes can be pinned, got {m}")
    S = _start_set(net, start)
    if len(S) > m:
        raise ParameterError(f"m: start already pins {len(S)} nodes, more than m = {m}")
    unpinned = [comp for comp in net.source_components() if not set(comp) & set(S)]
    if len(S) + len(unpinned) > m:
        raise PinnedSetError(
            f"m: {m} pinned nodes cannot satisfy hypothesis (H): the graph has {len(unpinned)} source "
            f"component(s) without a pinned node (the first: {_labels(net, unpinned[0])[:5]}) and start "
            f"pins {len(S)}")
    notes = []
    with _run.engine_call("select_pins", n, max_seconds=max_seconds):
        design = _Design(net, objective)
        swaps = []
        if method == "greedy":
            if lazy is None:
                lazy = n * m > LAZY_ABOVE[objective]
            sets, values, forced = _greedy(design, S, m, unpinned, lazy, executor, progress)
            final = list(sets[-1])
            top = _best_singles(design, S, m) if swap is not False else None
            if top is not None and design.value(top) > design.value(final):
                final = top
                notes.append(f"the {m} best single pins ({design.value(top):.6g}) beat the greedy's set "
                             f"({values[-1]:.6g}); the exchanges start from them")
            if swap is not False:
                final, swaps, local = _exchange(design, final, set(S), swap, SWAP_MAX_EVALUATIONS[objective],
                                                executor, progress)
                if not local:
                    notes.append(f"the exchanges stopped after SWAP_MAX_EVALUATIONS = "
                                 f"{SWAP_MAX_EVALUATIONS[objective]} evaluations, before a local optimum "
                                 "(swap=True runs them to one)")
        else:
            max_sets = _v.integer("max_sets", max_sets, minimum=1)
            sets, values, forced = _exhaustive(design, S, m, unpinned, max_sets, executor, progress)
            final = list(sets[-1])
        cert = np.array([design.certify_set(s, v, certify) if s else False for s, v in zip(sets, values)],
                        dtype=bool)
        final_value = design.value(final)
        final_cert = design.certify_set(final, final_value, certify)
        evaluations = design.evaluations
    label = lambda s: tuple(net.nodes[i] for i in s)  # noqa: E731
    if forced:
        notes.insert(0, f"the first {forced} node(s) pin the source components of hypothesis (H)")
    if swaps:
        notes.append(f"{len(swaps)} exchange(s) after the greedy raised the objective from "
                     f"{values[-1]:.6g} to {final_value:.6g}")
    return PinSelection(objective=objective, method=method, nodes=label(final), index=tuple(final),
                        sets=tuple(label(s) for s in sets), values=np.array(values, dtype=float),
                        certified=cert, forced=int(forced), lazy=bool(lazy and method == "greedy"),
                        evaluations=int(evaluations), c=float(net.c), tau_r=float(net.tau_r),
                        tau_p=float(net.tau_p),
                        swaps=tuple((net.nodes[a], net.nodes[b], float(v)) for a, b, v in swaps),
                        final_value=float(final_value), final_certified=bool(final_cert),
                        seconds=time.perf_counter() - t0, notes=tuple(notes))


def evaluate_pins(net_or_graph: PinnedNetwork | nx.Graph, pinned: Iterable, *, c: float | None = None,
                  tau_r: float | None = None, tau_p: float | None = None, objective: str = "delay_margin",
                  certify: bool = True, weight: str | None = "weight",
                  max_seconds: float | None = None) -> tuple[float, bool]:
    """The objective of one pinned set (a baseline: the nodes of largest degree, a random set).

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        As in :func:`rank_pins`.
    pinned : iterable
        The pinned nodes, by label.
    c, tau_r, tau_p, objective, certify, weight, max_seconds
        As in :func:`rank_pins`.

    Returns
    -------
    (float, bool)
        The objective (``0`` when the set violates hypothesis (H)) and whether the engine's
        root counts certify it.

    Raises
    ------
    ParameterError, PinnedSetError
        For a bad argument, an unknown or repeated node, or an empty set.

    >>> import networkx as nx
    >>> value, ok = evaluate_pins(nx.path_graph(5), [0, 4], c=2.0)
    >>> round(value, 9), ok
    (1.183649841, True)
    """
    objective = _v.choice("objective", objective, OBJECTIVES)
    net = _network(net_or_graph, c, tau_r, tau_p, weight)
    S = _start_set(net, pinned)
    if not S:
        raise PinnedSetError("pinned: expected at least one node")
    with _run.engine_call("evaluate_pins", net.n, max_seconds=max_seconds):
        design = _Design(net, objective)
        value = design.value(S)
        cert = design.certify_set(S, value, certify)
    return float(value), bool(cert)


def evaluate_pin_sets(net_or_graph: PinnedNetwork | nx.Graph, sets: Iterable[Iterable], *, c: float | None = None,
                      tau_r: float | None = None, tau_p: float | None = None, objective: str = "delay_margin",
                      certify: bool = False, weight: str | None = "weight", executor: object = None,
                      progress: bool = False, max_seconds: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The objective of many pinned sets at once (e.g. the best of 1000 random sets).

    The sets share one frequency grid and one eigen-decomposition (see the module
    docstring), so each costs a sweep of ``|S| x |S|`` eigenvalue problems, not a
    :func:`pinsym.delay_margin` from scratch.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        As in :func:`rank_pins`.
    sets : iterable of iterables
        The pinned sets, by node label.
    c, tau_r, tau_p, objective, weight, executor, progress, max_seconds
        As in :func:`rank_pins`.
    certify : bool
        Certify every value by root counts (default ``False``: two root counts per set).

    Returns
    -------
    (ndarray, ndarray)
        The values (``0`` for a set violating (H)) and whether each is certified.

    Raises
    ------
    ParameterError, PinnedSetError
        As :func:`evaluate_pins`.

    Examples
    --------
    >>> import networkx as nx
    >>> vals, ok = evaluate_pin_sets(nx.path_graph(5), [[0, 4], [2], [1, 3]], c=2.0)
    >>> [round(float(v), 9) for v in vals], ok.tolist()
    ([1.183649841, 2.642177344, 1.954246274], [False, False, False])
    """
    objective = _v.choice("objective", objective, OBJECTIVES)
    net = _network(net_or_graph, c, tau_r, tau_p, weight)
    idx = [_start_set(net, S) for S in sets]
    if any(not S for S in idx):
        raise PinnedSetError("sets: every pinned set needs at least one node")
    with _run.engine_call("evaluate_pin_sets", net.n, max_seconds=max_seconds):
        design = _Design(net, objective)
        vals = design.values(idx, executor, progress, spread=True)
        cert = [design.certify_set(S, v, certify) for S, v in zip(idx, vals)]
    return np.array(vals, dtype=float), np.array(cert, dtype=bool)


# =============================================================================== engine
class _Design:
    """The objective of pinned sets of one network, sharing the frequency grid and the
    transfer matrix ``M(w)^{-1}`` (see the module docstring).  ``cache`` maps a sorted set of
    indices to ``[value, omega, status, certified]`` (``certified`` is ``None`` until
    checked); ``crossings`` holds the first crossing of each margin."""

    def __init__(self, net, objective):
        if net.c <= 0:
            raise ParameterError(f"c: the pinning strength must be > 0 to design a pinning, got {net.c!r}")
        self.net, self.objective = net, objective
        self.kit = kit_of(net)          # unpinned: the reduced matrices use Delta without pinning
        self.evaluations = 0
        self.cache = {}
        self.crossings = {}
        self.R = None
        self.base = None                # (set, its block on the grid): the greedy's current set
        self.modes = None
        if objective == "delay_margin":
            self.modes = Modes.of(self.kit)
            self.ws = frequency_grid(self.kit, "tau_p")
            self._diag = self._res = None

    # ------------------------------------------------------------------ one set
    def value(self, S):
        """The objective of the pinned set ``S`` (indices), not certified; cached."""
        key = tuple(sorted(S))
        if key not in self.cache:
            if not self._feasible(key):
                self.cache[key] = [0.0, math.nan, "violates_H", True]
            elif self.objective == "delay_margin":
                self.cache[key] = self._margin(list(S))
            else:
                self.decay_rates([key], None, False)
        return self.cache[key][0]

    def diagonal(self):
        """``[M(w)^{-1}]_ii`` of every node on the grid (computed once)."""
        if self._diag is None:
            self._diag = self.modes.diagonal(self.ws) if self.modes is not None else self._diagonal(self.ws)
        return self._diag

    def block(self, S, rows=None):
        """``[M(w)^{-1}]_SS`` on the grid (or on its points ``rows``), ``S`` in the given
        order: bordered from the current base set when ``S`` is the base plus one node (the
        greedy's and the exchanges' candidates)."""
        S = list(S)
        rows = np.arange(len(self.ws)) if rows is None else np.asarray(rows)
        ws = self.ws[rows]
        bordering = self.base is not None and len(S) == len(self.base[0]) + 1 and S[:-1] == list(self.base[0])
        if self.modes is None:
            if bordering:           # the base's columns and rows of M^{-1} at every frequency
                j, (X, Y) = S[-1], self.base[2]
                m = len(S) - 1
                out = np.empty((len(rows), m + 1, m + 1), dtype=complex)
                out[:, :m, :m] = self.base[1][rows]
                out[:, :m, m] = Y[rows][:, :, j]
                out[:, m, :m] = X[rows][:, j, :]
                out[:, m, m] = self.diagonal()[rows, j]
                return out
            if len(S) == 1 and self._diag is not None:
                return self._diag[rows, S[0]][:, None, None]
            red = _Reduced(self.kit, "tau_p", S)
            _run.tick(len(ws))
            return np.array([red.matrix(w) for w in ws])
        if bordering:
            if self._res is None:
                self._res = self.modes.resolvent(self.ws)
            j = S[-1]
            return self.modes.bordered(self._res[rows], self.base[0], self.base[1][rows], j,
                                       self.diagonal()[rows, j])
        if len(S) == 1 and self._diag is not None:
            return self._diag[rows, S[0]][:, None, None]
        return self.modes.block(ws, S)

    def set_base(self, S):
        """Make ``S`` (in this order) the set whose block the next candidates border.  Without
        the eigen-decomposition (``tau_r > 0``) the columns ``M^{-1} E_S`` and rows
        ``E_S^T M^{-1}`` of every frequency are kept (one factorisation per frequency), so that
        a candidate costs no factorisation either."""
        S = list(S)
        if self.objective != "delay_margin":
            return
        if self.modes is not None:
            self.base = (tuple(S), self.block(S))
            return
        n, m = self.net.n, len(S)
        E = np.zeros((n, m))
        E[S, np.arange(m)] = 1.0
        X = np.empty((len(self.ws), n, m), dtype=complex)
        Y = np.empty((len(self.ws), m, n), dtype=complex)
        for a, w in enumerate(self.ws):
            F = self.kit.factor(1j * w, ep=0.0)
            X[a] = F.solve(E)
            Y[a] = F.solve_H(E).conj().T
        _run.tick(len(self.ws))
        self.base = (tuple(S), X[:, S, :], (X, Y))

    def _margin(self, S):
        """The first crossing of ``S``: the sorted moduli of ``c G_S`` on every
        :data:`COARSE`-th point of the grid, then on every point of the coarse intervals where
        a modulus comes near ``1 / c`` (see :data:`NEAR`), then Brent on each sign change.

        For a symmetric ``L`` (and ``tau_r = 0``) the grid is swept from the top down, a band
        of :data:`BAND` coarse points at a time, and stops below ``pi / tau`` once a crossing
        of delay ``tau`` is found: no crossing at a lower frequency comes sooner.  (Every
        ``x^H G_S(w) x = sum_k |v_k^T x|^2 / (j w + theta_k)`` with ``theta_k >= 0`` lies in
        the closed fourth quadrant, so do the eigenvalues ``g`` of ``G_S``, and a crossing at
        ``w`` has ``w tau = arg(-1 / (c g)) in [pi, 3 pi / 2]`` modulo ``2 pi``.)"""
        self.evaluations += 1
        nw = len(self.ws)
        coarse = np.unique(np.append(np.arange(0, nw, COARSE), nw - 1))
        red = _Reduced(self.kit, "tau_p", S, self.modes)
        if self.modes is None or not self.modes.symmetric:
            return self._first(tuple(sorted(S)), self._band(S, red, coarse))
        found, hi = [], coarse.size
        while hi > 1:
            lo = max(hi - BAND, 0)
            if found:               # only frequencies from pi / tau up can still come first
                w_cut = np.pi / found[0][0] * (1 - 1e-12)
                lo = max(lo, int(np.searchsorted(self.ws[coarse], w_cut, side="right")) - 1)
            if lo >= hi - 1:
                break
            found = sorted(found + self._band(S, red, coarse[lo:hi]))
            if found and self.ws[coarse[lo]] <= np.pi / found[0][0]:
                break
            hi = lo + 1             # the next band shares its top point with this one's bottom
        return self._first(tuple(sorted(S)), found[:1])

    def _band(self, S, red, coarse):
        """:meth:`_margin` on the grid between the coarse points ``coarse``: the first crossing
        there, as ``[(tau, omega, iterations)]`` (``[]`` if none)."""
        mc = self._moduli(S, coarse)
        f = self.net.c * mc - 1
        near = (np.sign(f[1:]) != np.sign(f[:-1])) | (np.minimum(abs(f[1:]), abs(f[:-1]))
                                                      < np.maximum(NEAR, 2 * abs(f[1:] - f[:-1])))
        near = near.any(axis=1)
        fine = [np.arange(coarse[i] + 1, coarse[i + 1]) for i in np.flatnonzero(near)]
        fine = np.concatenate(fine) if fine else np.zeros(0, dtype=int)
        rows = np.concatenate([coarse, fine])
        mods = np.concatenate([mc, self._moduli(S, fine)]) if fine.size else mc
        order = np.argsort(rows)
        return red.crossings(self.ws[rows[order]], mods[order], first=True, vectors=False)

    def _moduli(self, S, rows):
        if len(rows) == 0:
            return np.zeros((0, len(S)))
        G = self.block(S, rows)
        if len(S) == 1:
            return np.abs(G[:, :, 0])
        return -np.sort(-np.abs(np.linalg.eigvals(G)), axis=1)

    def _first(self, key, found):
        if not found:
            return [math.inf, math.nan, "no_crossing", None]
        tau, w, _ = found[0]
        self.crossings[key] = (float(tau), float(w))
        return [float(tau), float(w), "crossing", None]

    def certify_set(self, S, value, certify):
        """Whether the value of ``S`` is certified (``certify=False``: not checked)."""
        key = tuple(sorted(S))
        entry = self.cache[key]
        if not certify:
            return False
        if entry[3] is None:
            if entry[2] != "crossing":
                entry[3] = False
            else:
                tau, w = self.crossings[key]
                entry[3] = _certify_task((_spec(self.net, key), tau, w, self._bound()))
                self.evaluations += 2
        return bool(entry[3])

    def _bound(self):
        if self.R is None:
            self.R = float(zero_delay_bound(self.kit, "tau_p"))
        return self.R

    def _feasible(self, S):
        return self.net.replace(pinned=tuple(sorted(S))).satisfies_H()

    # ------------------------------------------------------------------ many sets
    def single_margins(self, nodes, certify, executor, progress):
        """``(margin, omega, certified, status)`` of each of ``nodes`` as the single pin."""
        ws, diag = self.ws, self.diagonal()
        for i in nodes:
            red = _Reduced(self.kit, "tau_p", [i], self.modes)
            found = red.crossings(ws, np.abs(diag[:, i])[:, None], first=True, vectors=False)
            self.cache[(i,)] = self._first((i,), found)
        self.evaluations += len(nodes)
        if certify:
            todo = [(i,) for i in nodes if self.cache[(i,)][2] == "crossing"]
            R = self._bound()
            tasks = [(_spec(self.net, k),) + self.crossings[k] + (R,) for k in todo]
            oks = progress_map(_certify_task, tasks, executor, progress, "rank_pins: certificates")
            self.evaluations += 2 * len(tasks)
            for k, ok in zip(todo, oks):
                self.cache[k][3] = bool(ok)
                if not ok:      # a crossing the counts do not confirm: the march decides
                    self.cache[k] = self._march(k)
        return [(e[0], e[1], bool(e[3]), e[2]) for e in (self.cache[(i,)] for i in nodes)]

    def _march(self, S):
        from .margins import delay_margin

        dm = delay_margin(self.net.replace(pinned=S), method="march")
        self.evaluations += dm.evaluations
        if dm.status == "crossing":
            self.crossings[S] = (float(dm.value), float(dm.omega))
            return [float(dm.value), float(dm.omega), "crossing", True]
        if dm.status == "unstable_at_zero":
            return [0.0, math.nan, "unstable_at_zero", True]
        return [math.inf, math.nan, "no_crossing", False]

    def _diagonal(self, ws):
        """``[M(w)^{-1}]_ii`` on the grid without an eigen-decomposition (``tau_r > 0``)."""
        out = np.empty((len(ws), self.net.n), dtype=complex)
        for a, w in enumerate(ws):
            M = self.kit.matrix(1j * w, ep=0.0)
            M = M.toarray() if sp.issparse(M) else np.asarray(M)
            out[a] = np.diagonal(np.linalg.inv(M))
            _run.tick()
        return out

    def decay_rates(self, sets, executor, progress):
        """``(decay rate, |Im lam_1|, certified, status)`` of each pinned set (feasible)."""
        keys = [tuple(sorted(s)) for s in sets]
        res = progress_map(_decay_task, [_spec(self.net, k) for k in keys], executor, progress, "decay rates")
        self.evaluations += len(keys)
        for k, (re, im, cert) in zip(keys, res):
            self.cache[k] = [-re, abs(im), "root", bool(cert)]
        return [(e[0], e[1], e[3], e[2]) for e in (self.cache[k] for k in keys)]

    def values(self, sets, executor, progress, spread=False):
        """The (uncertified) objective of each of ``sets``; dominant roots on the executor,
        and with ``spread`` (many unrelated sets: the random baselines, the exhaustive search)
        the delay margins too, in chunks of :data:`MARGIN_CHUNK` sets (each task sweeps its
        sets on its own copy of the grid and the eigen-decomposition, so the values are
        those of this process)."""
        if self.objective == "decay_rate":
            todo = sorted({tuple(sorted(s)) for s in sets
                           if tuple(sorted(s)) not in self.cache and self._feasible(s)})
            if todo:
                self.decay_rates(todo, executor, progress)
        elif spread and executor != "serial":
            todo = {}                   # first occurrence of each new set, in its given order
            for s in sets:
                key = tuple(sorted(s))
                if key not in self.cache and key not in todo and self._feasible(key):
                    todo[key] = tuple(int(i) for i in s)
            todo = list(todo.items())
            if len(todo) > MARGIN_CHUNK:
                chunks = [todo[a:a + MARGIN_CHUNK] for a in range(0, len(todo), MARGIN_CHUNK)]
                spec = _spec(self.net, ())
                res = progress_map(_margins_task, [(spec, tuple(S for _, S in ch)) for ch in chunks],
                                   executor, progress, "pinned sets: delay margins")
                for ch, out in zip(chunks, res):
                    for (key, _), (value, omega, status) in zip(ch, out):
                        self.evaluations += 1
                        self.cache[key] = [value, omega, status, None]
                        if status == "crossing":
                            self.crossings[key] = (value, omega)
        return [self.value(s) for s in sets]


# =============================================================================== selection
def _greedy(design, S, m, unpinned, lazy, executor, progress):
    net = design.net
    S = list(S)
    sets, values = [], []
    if S:
        sets.append(tuple(S))
        values.append(design.value(S))
    forced = 0
    outdeg = _out_degree(net)
    pending = [list(comp) for comp in unpinned]
    while pending:                      # hypothesis (H) first
        comp = pending.pop(0)
        others = [max(c_, key=lambda i: (outdeg[i], -i)) for c_ in pending]
        cands = list(comp)
        vals = design.values([S + [j] + others for j in cands], executor, progress)
        j = cands[_argmax(vals)]
        S.append(j)
        forced += len(comp) < net.n
        sets.append(tuple(S))
        values.append(design.value(S))
    stale = None
    if S:
        design.set_base(S)
    while len(S) < m:
        cands = [j for j in range(net.n) if j not in S]
        f_S = design.value(S) if S else 0.0
        if not lazy or stale is None or not math.isfinite(f_S) \
                or not all(math.isfinite(g) for g in stale.values()):
            vals = design.values([S + [j] for j in cands], executor, progress)
            k = _argmax(vals)
            j = cands[k]
            stale = {c_: v - f_S for c_, v in zip(cands, vals)}
        else:
            heap = [(-stale[c_], c_) for c_ in cands]
            heapq.heapify(heap)
            fresh = set()
            while True:
                g, j = heapq.heappop(heap)
                if j in fresh:
                    break
                stale[j] = design.value(S + [j]) - f_S
                fresh.add(j)
                heapq.heappush(heap, (-stale[j], j))
            # every candidate whose (stale) gain may tie with the best is evaluated, and the
            # first of the ties in node order taken, as the full greedy does
            best = f_S + stale[j]
            heapq.heappush(heap, (-stale[j], j))
            while heap and (f_S - heap[0][0] >= best or _tied(f_S - heap[0][0], best)):
                _, c_ = heapq.heappop(heap)
                if c_ not in fresh:
                    stale[c_] = design.value(S + [c_]) - f_S
                    fresh.add(c_)
                    best = max(best, f_S + stale[c_])
            tied = [c_ for c_ in fresh if _tied(f_S + stale[c_], best) or f_S + stale[c_] >= best]
            j = min(tied)
        del stale[j]
        S.append(j)
        sets.append(tuple(S))
        values.append(design.value(S))
        if len(S) < m:
            design.set_base(S)
    return sets, values, forced


def _best_singles(design, S, m):
    """``S`` completed by the nodes of largest single-pin objective (``None`` if that set
    violates (H)): a second starting point beside the greedy's set."""
    n = design.net.n
    single = design.values([[j] for j in range(n)], None, False)
    order = sorted((j for j in range(n) if j not in S), key=lambda j: (-single[j], j))
    top = list(S) + order[:m - len(S)]
    if not design._feasible(top):
        return None
    return top


def _exchange(design, S, keep, swap, budget, executor, progress):
    """Local search from ``S``: exchange a selected node ``a`` (not in ``keep``) for an
    unselected ``b`` as soon as that raises the objective (first improvement), the nodes
    ``b`` tried in the order of their single-pin objective, until a whole pass improves
    nothing (a local optimum) or, with ``swap=None``, ``budget`` evaluations are spent.
    The trial sets ``S - a + b`` are bordered from the block of ``S - a``.  Returns the set,
    the exchanges and whether it is a local optimum."""
    n = design.net.n
    single = design.values([[j] for j in range(n)], None, False)
    order = sorted(range(n), key=lambda j: (-single[j], j))
    S = list(S)
    f = design.value(S)
    swaps, spent = [], 0
    limit = math.inf if swap else budget
    chunk = 16
    while True:
        improved = False
        for a in sorted((x for x in S if x not in keep), key=lambda x: (single[x], x)):
            rest = [x for x in S if x != a]
            cands = [b for b in order if b not in S]
            design.set_base(rest)
            for k in range(0, len(cands), chunk):
                if spent >= limit:
                    design.base = None
                    return S, swaps, False
                part = cands[k:k + chunk]
                vals = design.values([rest + [b] for b in part], executor, progress)
                spent += len(part)
                best = _argmax(vals)
                if vals[best] > f and not _tied(vals[best], f):
                    f, b = vals[best], part[best]
                    S = rest + [b]
                    swaps.append((a, b, f))
                    improved = True
                    break
            if improved:
                break
        if not improved:
            design.base = None
            return S, swaps, True


def _exhaustive(design, S, m, unpinned, max_sets, executor, progress):
    net = design.net
    free = [j for j in range(net.n) if j not in S]
    need = len(S) + len(unpinned)
    sizes = [k for k in range(max(1, len(S)), m + 1)]
    total = sum(math.comb(len(free), k - len(S)) for k in sizes)
    if total > max_sets:
        raise ParameterError(f"max_sets: an exhaustive search over sizes up to m = {m} of n = {net.n} nodes "
                             f"evaluates {total} sets, more than max_sets = {max_sets} (raise max_sets or use "
                             f"method='greedy')")
    sets, values = [], []
    for k in sizes:
        if k < need:
            sets.append(())
            values.append(0.0)
            continue
        cands = [tuple(S) + extra for extra in itertools.combinations(free, k - len(S))]
        cands = [s for s in cands if all(set(comp) & set(s) for comp in unpinned)]
        vals = design.values([list(s) for s in cands], executor, progress, spread=True)
        b = _argmax(vals)
        sets.append(tuple(cands[b]))
        values.append(vals[b])
    return sets, values, 0


#: objective values within this relative distance are ties (structurally equivalent nodes --
#: the karate club's 17 and 21 -- give equal margins up to rounding, which must not choose between
#: them: the first in node order is taken, on every machine)
TIE_RTOL = 1e-9


def _tied(a, b):
    """Whether two objective values are equal to :data:`TIE_RTOL`."""
    if a == b:
        return True
    return math.isfinite(a) and math.isfinite(b) and abs(a - b) <= TIE_RTOL * max(abs(a), abs(b))


def _argmax(vals):
    """Index of the largest value (the first of those tied with it, :func:`_tied`: the smallest
    node order)."""
    fin = [v for v in vals if math.isfinite(v)]
    if not fin:
        return 0
    top = max(fin)
    for i, v in enumerate(vals):
        if v == top or (math.isfinite(v) and _tied(v, top)):
            return i
    return 0


def _tie_groups(x):
    """``x`` with every run of values tied to its neighbour (:func:`_tied`) set to the run's
    first value: ranks that rounding cannot split."""
    x = np.array(x, dtype=float)
    order = np.argsort(x, kind="stable")
    for a, b in zip(order[:-1], order[1:]):
        if _tied(x[a], x[b]):
            x[b] = x[a]
    return x


# =============================================================================== tasks
def _spec(net, pinned):
    """:func:`pinsym.boundaries._spec` of ``net`` with the pinned set ``pinned``."""
    from .boundaries import _spec as spec

    L, _, c, tau_r, tau_p = spec(net)
    return (L, tuple(int(i) for i in pinned), c, tau_r, tau_p)


def _certify_task(task):
    """Executor task: the root counts on either side of the crossing ``j omega`` at ``tau``
    confirm it (the root speed, from the null vectors, sets the offset of the counts)."""
    from ._crossing import root_speed

    from .boundaries import _from_spec

    spec, tau, omega, R = task
    net = _from_spec(spec)
    k = kit_of(net).with_delay("tau_p", tau)
    lam = 1j * omega
    v, w = k.null_vectors(lam, refine=2)
    if k.backward_error(lam, v) > 1e-8:
        return False
    speed = float(root_speed(k, "tau_p", lam, v, w).real)
    try:
        kb, ka, _, _ = verify_counts(net, "tau_p", tau, speed, VERIFY_DELTA, R)
    except PinsymError:         # a count that cannot separate the root from the axis
        return False
    return kb == 0 and ka >= 1


def _margins_task(task):
    """Executor task: ``(margin, omega, status)`` of each pinned set of a chunk, swept on
    this worker's own grid and eigen-decomposition (the same numbers as the caller's)."""
    from .boundaries import _from_spec

    spec, sets = task
    design = _Design(_from_spec(spec), "delay_margin")
    out = []
    for S in sets:                  # in the caller's order of the nodes: the same rounding
        design.value(list(S))
        value, omega, status, _ = design.cache[tuple(sorted(S))]
        out.append((float(value), float(omega), status))
    return out


def _decay_task(spec):
    """Executor task: ``(Re, Im, certified)`` of the dominant root."""
    from .spectrum import dominant_root

    from .boundaries import _from_spec

    r = dominant_root(_from_spec(spec))
    return (float(r.value.real), float(r.value.imag), bool(r.certified))


# =============================================================================== helpers
def _network(net_or_graph, c, tau_r, tau_p, weight):
    import networkx as nx

    if isinstance(net_or_graph, PinnedNetwork):
        base = net_or_graph
        kw = {k: v for k, v in (("c", c), ("tau_r", tau_r), ("tau_p", tau_p)) if v is not None}
        return base.replace(pinned=(), **kw)
    if isinstance(net_or_graph, nx.Graph):
        if c is None:
            raise ParameterError("c: required when a graph is given (the pinning strength, > 0)")
        return PinnedNetwork.from_graph(net_or_graph, pinned=(), c=c, tau_r=0.0 if tau_r is None else tau_r,
                                        tau_p=0.0 if tau_p is None else tau_p, weight=weight)
    raise ParameterError(f"net_or_graph: expected a PinnedNetwork or a networkx graph, got "
                         f"{type(net_or_graph).__name__}")


def _start_set(net, start):
    if isinstance(start, (str, bytes)):
        start = [start]
    index = {u: i for i, u in enumerate(net.nodes)}
    out = []
    for u in start:
        try:
            i = index[u]
        except (KeyError, TypeError):
            raise PinnedSetError(f"pinned: node {u!r} is not in the graph") from None
        if i in out:
            raise PinnedSetError(f"pinned: node {u!r} is listed more than once")
        out.append(i)
    return out


def _labels(net, idx):
    return [net.nodes[i] for i in idx]


def _out_degree(net):
    A = net.A
    return np.asarray(A.sum(axis=0)).ravel().astype(float)


def _heuristics(net):
    """The heuristic columns of :class:`PinRanking` (indexed by node)."""
    import networkx as nx

    n = net.n
    notes = []
    A = sp.csr_matrix(net.A, dtype=float)
    deg = _out_degree(net)
    # eigenvector centrality: Perron vector of A^T
    try:
        if n <= 2000:
            Ad = A.toarray()
            if np.array_equal(Ad, Ad.T):
                ev, V = np.linalg.eigh(Ad)
                x = V[:, -1]
            else:
                ev, V = np.linalg.eig(Ad.T)
                x = V[:, np.argmax(ev.real)].real
        else:
            import scipy.sparse.linalg as sla

            ev, V = sla.eigs(A.T.astype(float), k=1, which="LR")
            x = V[:, 0].real
        x = np.abs(x)
        eig = x / x.max() if x.max() > 0 else np.full(n, np.nan)
    except Exception as exc:   # pragma: no cover - LAPACK/ARPACK failure
        eig = np.full(n, np.nan)
        notes.append(f"eigenvector centrality not computed: {exc}")
    # PageRank along the direction of influence (every link reversed)
    G = nx.from_scipy_sparse_array(A, create_using=nx.DiGraph)   # edge v -> u for each link u -> v
    if A.nnz:
        pr = nx.pagerank(G, alpha=0.85, weight="weight")
        page = np.array([pr[i] for i in range(n)])
    else:
        page = np.full(n, 1.0 / n)
    psi = np.full(n, np.nan)
    small = np.full(n, np.nan)
    comps = net.source_components()
    if len(comps) == 1 and len(comps[0]) == n and n <= 3000:
        psi, small = _small_c_columns(net)
    else:
        notes.append("psi and small_c: Proposition 4 needs a strongly connected graph (n <= 3000 here)")
    return {"degree": deg, "eigenvector": eig, "pagerank": page, "psi": psi, "small_c": small, "notes": notes}


def _small_c_columns(net):
    """``psi_i`` and the second-order decay rate ``-(lam^1 c + lam^2 c**2)`` of every node as
    the single pinned node: :func:`pinsym.small_c_coefficients` vectorised over the node."""
    from .criteria._common import dense_A, dense_L, left_perron

    L, A = dense_L(net), dense_A(net)
    n = net.n
    one = np.ones(n)
    psi = left_perron(L)
    Ls = np.linalg.inv(L + np.outer(one, psi)) - np.outer(one, psi)      # group inverse L^#
    a = A @ one
    pAp = psi @ a
    tr, tp, c = net.tau_r, net.tau_p, net.c
    den = 1 + tr * pAp
    lam1 = -psi / den
    La = Ls @ a                       # L^# A 1
    pAL = (psi @ A) @ Ls              # psi^T A L^#
    s1 = pAL @ a                      # psi^T A L^# A 1
    quad = lam1 * tr * (lam1 * tr * s1 + pAL) + psi * (lam1 * tr * La + np.diagonal(Ls))
    lam2 = (quad + lam1 ** 2 * tr ** 2 * pAp / 2 + lam1 * tp * psi) / den
    return psi, -(lam1 * c + lam2 * c * c)


def _tau_p_M(net, nodes, bounds):
    out = np.full(net.n, np.nan)
    if not bounds:
        return out, ["tau_p_M not computed (bounds=False)"]
    if net.tau_r != 0:
        return out, ["tau_p_M: Proposition single_pin_thm1 needs tau_r = 0"]
    from .criteria import single_pin_delay_bounds

    try:
        res = single_pin_delay_bounds(net, nodes, dps=None)
    except AssumptionError as exc:
        return out, [f"tau_p_M not computed: {exc}"]
    for i, b in zip(nodes, res):
        out[i] = float(b.tau_p)
    return out, []


def _tau_p_star(net):
    from .criteria import gershgorin_delay_bound

    deg = net.degrees
    memo = {}
    out = np.empty(net.n)
    for i in range(net.n):
        d = float(deg[i])
        if d not in memo:
            memo[d] = float(gershgorin_delay_bound(net.c, d))
        out[i] = memo[d]
    return out
