"""The computations behind notebook ``08-choosing-pinned-nodes``: which nodes to pin, exactly,
against the rules of thumb and the paper's bounds.

==================================  =======================================================
:func:`single_pin_study`,           every node as the single pinned node (exact delay margin,
:class:`SinglePinStudy`             :func:`pinsym.rank_pins`), the rows it reports certified,
                                    and the regret of each rule of thumb
:func:`rule_regret`,                what pinning the node a heuristic column ranks first loses
:class:`RuleRegret`,                against the best node (ties of the column: their mean), and
:func:`regret_table`                those rows as a text table
:func:`regret_curve`,               the same regrets along the pinning strength ``c``
:class:`RegretCurve`
:func:`certify_rows`                certify some rows of an uncertified ranking by the
                                    engine's root counts
:func:`top_degree_sets`,            the baselines of a pinned set of ``m`` nodes: the ``m``
:func:`random_sets`                 nodes of largest degree, seeded random sets
:func:`compare_selections`,         greedy (full and lazy) against exhaustive search, the
:class:`SelectionComparison`        degree rule and the best of random sets, for ``m = 1 ..``
:func:`small_c_comparison`,         Proposition 4's small-``c`` decay rate of every single pin
:class:`SmallCComparison`           against the exact one: rank correlation, top-``k`` overlap
:func:`draw_pinned_sets`            the graph coloured by the single-pin scores, pinned sets
                                    ringed
==================================  =======================================================

The paper [1]_ leaves open which nodes to pin.  The library answers it with exact quantities
(:mod:`pinsym.design`); this module sets those answers against what a practitioner would do
without them -- pin the hubs (largest degree, eigenvector centrality, PageRank), follow the
paper's bound (Proposition 1's ``tau_p^*`` is largest at the node of smallest degree), draw
the pinned nodes at random -- and measures how much each rule loses.

Rules and ties
--------------
A *rule* is a heuristic column of :class:`pinsym.PinRanking` (:data:`RULES`, or ``psi``,
``small_c``, ``tau_p_M``): it pins the node with the largest value.  When several nodes share
the largest value (degrees are integers; ``tau_p^*`` depends on the degree alone) the rule
cannot tell them apart, and its score is the *mean* score of the tied nodes -- the expected
outcome of picking one of them at random.  (:meth:`pinsym.PinRanking.regret` breaks such ties
by the exact score, i.e. in the rule's favour.)

Examples
--------
A path of 6 nodes with a leaf on node 2, at ``c = 2``, ``tau_r = 0``: the hub (node 2, the
only node of degree 3) tolerates the longest pinning delay; Proposition 1's bound is largest
at the three leaves, which it cannot tell apart, so its rule loses the mean of what they lose:

>>> import networkx as nx
>>> import pinsym as ps
>>> T = nx.path_graph(6); T.add_edge(2, 6)
>>> r = ps.rank_pins(T, c=2.0, certify=False, bounds=False)
>>> [(x.nodes, x.best_node, round(x.regret, 6)) for x in (rule_regret(r, "degree"), rule_regret(r, "tau_p_star"))]
[((2,), 2, 0.0), ((0, 5, 6), 2, 3.130048)]

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from .. import _validate as _v
from .._repr import short_repr
from ..design import (EXHAUSTIVE_MAX_SETS, HEURISTICS, OBJECTIVES, PinRanking, PinSelection, _spec,
                      evaluate_pin_sets, rank_pins, select_pins)
from ..errors import ParameterError, PinnedSetError
from ..model import PinnedNetwork
from ..parallel import map_tasks

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = ["RULES", "RULE_LABELS", "RuleRegret", "rule_regret", "regret_table", "SinglePinStudy", "single_pin_study",
           "certify_rows", "RegretCurve", "regret_curve", "top_degree_sets", "random_sets", "SelectionComparison",
           "compare_selections", "SmallCComparison", "small_c_comparison", "draw_pinned_sets"]

#: The rules of thumb whose regret :func:`single_pin_study` and :func:`regret_curve` measure:
#: pin the hub (degree, eigenvector centrality, PageRank) or the node of Proposition 1's
#: largest bound ``tau_p^*`` (the node of smallest degree).
RULES = ("degree", "eigenvector", "pagerank", "tau_p_star")
#: Every column a rule may follow: the heuristics of :class:`pinsym.PinRanking` and its bounds.
RULE_COLUMNS = HEURISTICS + ("tau_p_M", "tau_p_star")
#: Legend names of the columns.
RULE_LABELS = {"degree": "degree", "eigenvector": "eigenvector", "pagerank": "PageRank", "psi": r"$\psi_i$",
               "small_c": "Prop. 4 (2nd order)", "tau_p_M": r"$\tau_p^M$", "tau_p_star": r"$\tau_p^*$ (Prop. 1)"}
#: Relative tolerance within which two values of a column count as a tie.
TIE_RTOL = 1e-12
#: A relative spread of the first-order prediction below this is rounding: no node is preferred.
SPREAD_ZERO = 1e-12


# ===================================================================================== rules
@dataclass(frozen=True, repr=False)
class RuleRegret:
    """What a rule of thumb loses: the result of :func:`rule_regret`.

    Attributes
    ----------
    column : str
        The heuristic column the rule follows (largest value first).
    nodes : tuple
        The nodes the rule ranks first (several when the column ties), in the order of the
        network's nodes.
    score : float
        The rule's score: the mean exact score of ``nodes``.
    best_node : object
        The best node (the first row of the ranking).
    best : float
        Its exact score.
    regret : float
        ``best - score`` (``>= 0``; ``0`` when the rule finds the best node).
    relative : float
        ``regret / best`` (``nan`` when ``best`` is ``0`` or infinite).
    spearman : float
        Spearman's rank correlation between the exact score and the column.
    objective : str
        The ranking's objective.
    """

    column: str
    nodes: tuple
    score: float
    best_node: object
    best: float
    regret: float
    relative: float
    spearman: float
    objective: str

    __repr__ = short_repr


def rule_regret(ranking: PinRanking, column: str) -> RuleRegret:
    """What pinning the node that the heuristic ``column`` ranks first loses against the best node.

    Parameters
    ----------
    ranking : PinRanking
        From :func:`pinsym.rank_pins`.
    column : str
        One of :data:`RULE_COLUMNS`: ``"degree"``, ``"eigenvector"``, ``"pagerank"``,
        ``"psi"``, ``"small_c"``, ``"tau_p_M"`` or ``"tau_p_star"``.

    Returns
    -------
    RuleRegret
        Nodes whose column value ties the largest one (relative tolerance :data:`TIE_RTOL`)
        are all the rule's picks; its score is their mean score.

    Raises
    ------
    ParameterError
        If ``ranking`` is not a :class:`pinsym.PinRanking`, ``column`` is not one of
        :data:`RULE_COLUMNS`, or the column has no finite value in this ranking (e.g.
        ``tau_p_M`` at ``tau_r > 0``, ``psi`` of a graph that is not strongly connected).

    Examples
    --------
    >>> import networkx as nx, pinsym as ps
    >>> T = nx.path_graph(6); T.add_edge(2, 6)          # node 2: the only node of degree 3
    >>> r = ps.rank_pins(T, c=1.0, certify=False, bounds=False)
    >>> x = rule_regret(r, "degree")                     # the hub is the best single pin
    >>> x.nodes, x.best_node, x.regret, round(x.spearman, 6)
    ((2,), 2, 0.0, 0.92582)
    """
    if not isinstance(ranking, PinRanking):
        raise ParameterError(f"ranking: expected a PinRanking (pinsym.rank_pins), got {type(ranking).__name__}")
    column = _v.choice("column", column, RULE_COLUMNS)
    vals = np.asarray(getattr(ranking, column), dtype=float)
    fin = np.isfinite(vals)
    if not fin.any():
        raise ParameterError(f"column: {column!r} has no finite value in this ranking (tau_p_M needs tau_r = 0 and "
                             f"bounds=True, psi and small_c a strongly connected graph)")
    top = vals[fin].max()
    tied = fin & (vals >= top - TIE_RTOL * max(abs(top), 1.0))
    scores = np.asarray(ranking.score, dtype=float)
    score = float(np.mean(scores[tied]))     # inf if a tied node never crosses (then so does the best)
    best = float(scores[0])
    regret = 0.0 if best == score else best - score
    relative = regret / best if best != 0 and math.isfinite(best) else math.nan
    order = np.flatnonzero(tied)[np.argsort(np.asarray(ranking.index)[tied], kind="stable")]
    return RuleRegret(column=column, nodes=tuple(ranking.node[i] for i in order), score=score,
                      best_node=ranking.node[0], best=best, regret=float(regret), relative=float(relative),
                      spearman=ranking.spearman(column), objective=ranking.objective)


def regret_table(studies: dict) -> str:
    """The regrets of several networks' rules as a text table (6 significant digits).

    Parameters
    ----------
    studies : dict
        Network name -> :class:`SinglePinStudy` (or a sequence of :class:`RuleRegret`).

    Returns
    -------
    str
        One row per network and rule: the rule's node(s) and score, the best node and its
        score, the regret (absolute and in % of the best) and Spearman's rank correlation.

    Raises
    ------
    ParameterError
        If ``studies`` is not a dict of studies or of sequences of :class:`RuleRegret`.

    Examples
    --------
    >>> import networkx as nx, pinsym as ps
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> r = ps.rank_pins(T, c=4.0, certify=False, bounds=False)
    >>> print(regret_table({"T": [rule_regret(r, "degree"), rule_regret(r, "tau_p_star")]}))
    network | rule              | rule's node(s) | its score | best node | best score | regret   | regret % | Spearman
    T       | degree            | 2              | 0.989141  | 2         | 0.989141   | 0        | 0        | 0.92582
    T       | tau_p^* (Prop. 1) | 0, 5, 6        | 0.484943  | 2         | 0.989141   | 0.504198 | 50.9733  | -0.92582
    """
    if not isinstance(studies, dict):
        raise ParameterError(f"studies: expected a dict of name -> SinglePinStudy, got {type(studies).__name__}")
    rows = []
    for name, study in studies.items():
        regrets = study.regrets if isinstance(study, SinglePinStudy) else study
        if not all(isinstance(x, RuleRegret) for x in regrets):
            raise ParameterError(f"studies: {name!r} is neither a SinglePinStudy nor a sequence of RuleRegret")
        for x in regrets:
            nodes = ", ".join(map(str, x.nodes[:4])) + (f" (+{len(x.nodes) - 4} tied)" if len(x.nodes) > 4 else "")
            rows.append((str(name), RULE_LABELS.get(x.column, x.column).replace("$", "").replace("\\", ""), nodes,
                         _g(x.score), str(x.best_node), _g(x.best), _g(x.regret), _g(100 * x.relative),
                         _g(x.spearman)))
    head = ("network", "rule", "rule's node(s)", "its score", "best node", "best score", "regret", "regret %",
            "Spearman")
    return _format_rows(head, rows)


# ============================================================================= single pins
@dataclass(frozen=True, repr=False)
class SinglePinStudy:
    """Every node as the single pinned node, and what the rules of thumb lose: :func:`single_pin_study`.

    Attributes
    ----------
    ranking : PinRanking
        The exact ranking (:func:`pinsym.rank_pins`, the ``tau_p_M`` column computed), with
        the rows of ``certified_nodes`` certified by the engine's root counts.
    regrets : tuple of RuleRegret
        One per rule, in the order asked.
    certified_nodes : tuple
        The nodes whose score was certified: the first ``top`` rows and each rule's first
        pick (in the order of the network's nodes).
    name : str
        The network's name in :meth:`table`.
    """

    ranking: PinRanking
    regrets: tuple
    certified_nodes: tuple
    name: str = ""

    __repr__ = short_repr

    def regret(self, column):
        """The :class:`RuleRegret` of one rule (by column name)."""
        for x in self.regrets:
            if x.column == column:
                return x
        raise ParameterError(f"column: no rule {column!r} in this study; it has {[x.column for x in self.regrets]}")

    def table(self, rows=5):
        """The first ``rows`` rows of the ranking and the rules' regrets, as text."""
        return self.ranking.table(rows) + "\n\n" + regret_table({self.name: self.regrets})


def single_pin_study(net_or_graph: PinnedNetwork | nx.Graph, *, c: float | None = None, tau_r: float | None = None,
                     top: int = 5, rules: Sequence[str] = RULES, weight: str | None = "weight",
                     name: str = "") -> SinglePinStudy:
    """Every node as the single pinned node, scored by its exact delay margin in ``tau_p``, and the rules' regrets.

    One uncertified :func:`pinsym.rank_pins` (the frequency sweep's exact crossings, and
    Proposition single_pin_thm1's ``tau_p^M`` beside them), then the engine's root counts
    certify the rows this study reports (:func:`certify_rows`): the best ``top`` nodes and
    the first node each rule picks.  Certifying every row costs a pair of root counts per
    node (0.1-0.3 s each); these are the values printed as exact.  A rule that ties many
    nodes (``tau_p_star``: every node of the smallest degree) scores their mean, of
    uncertified values.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        The network (its pinned set is not used) or a graph (``c`` then required).
    c, tau_r : float, optional
        Pinning strength and transmission delay (default: the network's; a graph:
        ``tau_r = 0``).  ``tau_p`` is what the margin measures.
    top : int
        Certify the best ``top`` rows (``>= 1``).
    rules : sequence of str
        The columns whose rule is measured (:data:`RULE_COLUMNS`).
    weight : str or None
        Edge attribute of a graph's weights (``None``: every link weighs 1).
    name : str
        The network's name, for the tables.

    Returns
    -------
    SinglePinStudy

    Raises
    ------
    ParameterError
        For a bad ``top``, ``rules`` or argument of :func:`pinsym.rank_pins`.
    HypothesisViolation
        If no single pinned node satisfies hypothesis (H) (several source components).

    Examples
    --------
    >>> import networkx as nx
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> s = single_pin_study(T, c=2.0, top=2, rules=("degree", "tau_p_star"))
    >>> s.ranking.node[:2], s.certified_nodes, int(s.ranking.certified.sum())
    ((2, 3), (2, 3, 0), 3)
    """
    top = _v.integer("top", top, minimum=1)
    rules = _rules(rules)
    ranking = rank_pins(net_or_graph, c=c, tau_r=tau_r, objective="delay_margin", certify=False, bounds=True,
                        weight=weight)
    regrets = tuple(rule_regret(ranking, col) for col in rules)
    nodes = list(ranking.node[:top])
    nodes += [u for u in dict.fromkeys(x.nodes[0] for x in regrets) if u not in nodes]
    ranking = certify_rows(ranking, net_or_graph, nodes, weight=weight)
    return SinglePinStudy(ranking=ranking, regrets=regrets, certified_nodes=tuple(nodes), name=str(name))


def certify_rows(ranking: PinRanking, net_or_graph: PinnedNetwork | nx.Graph, nodes: Iterable,
                 *, weight: str | None = "weight") -> PinRanking:
    """The ranking with the rows of ``nodes`` certified by the engine's root counts.

    Parameters
    ----------
    ranking : PinRanking
        From :func:`pinsym.rank_pins` on ``net_or_graph`` (typically ``certify=False``).
    net_or_graph : PinnedNetwork or networkx graph
        The network or graph the ranking was computed on (at the ranking's ``c``, ``tau_r``,
        ``tau_p``).
    nodes : iterable
        Node labels whose score to certify.
    weight : str or None
        Edge attribute of a graph's weights, as given to :func:`pinsym.rank_pins`.

    Returns
    -------
    PinRanking
        A copy whose ``certified`` column is ``True`` for the rows of ``nodes`` that the root
        counts confirm (:func:`pinsym.evaluate_pin_sets` with ``certify=True``), the other
        rows as they were.

    Raises
    ------
    ParameterError
        If ``ranking`` is not a :class:`pinsym.PinRanking`.
    PinnedSetError
        If a node of ``nodes`` is not in the ranking.

    Examples
    --------
    >>> import networkx as nx, pinsym as ps
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> r = ps.rank_pins(T, c=1.0, certify=False, bounds=False)
    >>> r.node[:3], certify_rows(r, T, [3]).certified.tolist()
    ((2, 3, 1), [False, True, False, False, False, False, False])
    """
    if not isinstance(ranking, PinRanking):
        raise ParameterError(f"ranking: expected a PinRanking (pinsym.rank_pins), got {type(ranking).__name__}")
    nodes = list(nodes)
    rows = []
    for u in nodes:
        if u not in ranking.node:
            raise PinnedSetError(f"nodes: {u!r} is not a node of the ranking")
        rows.append(ranking.node.index(u))
    certified = np.array(ranking.certified, dtype=bool)
    if rows:
        _vals, ok = evaluate_pin_sets(net_or_graph, [[u] for u in nodes], c=ranking.c, tau_r=ranking.tau_r,
                                      tau_p=ranking.tau_p, objective=ranking.objective, certify=True, weight=weight)
        certified[rows] = ok
    return dataclasses.replace(ranking, certified=certified)


# =============================================================================== along c
@dataclass(frozen=True, repr=False)
class RegretCurve:
    """The rules' regrets along the pinning strength: the result of :func:`regret_curve`.

    Attributes
    ----------
    c : ndarray
        The pinning strengths.
    best_node : tuple
        The best single pin at each ``c``.
    best : ndarray
        Its exact delay margin (uncertified sweep values).
    columns : tuple of str
        The rules.
    picks : dict
        Column -> tuple (per ``c``) of the node(s) the rule ranks first.
    regret, relative, spearman : dict
        Column -> ndarray per ``c``: ``best - score`` of the rule, that divided by ``best``, and
        Spearman's rank correlation between the exact margin and the column.
    tau_r : float
    """

    c: np.ndarray
    best_node: tuple
    best: np.ndarray
    columns: tuple
    picks: dict
    regret: dict
    relative: dict
    spearman: dict
    tau_r: float

    __repr__ = short_repr

    def groups(self):
        """The columns grouped by identical picks at every ``c`` (their curves coincide)."""
        out = []
        for col in self.columns:
            for g in out:
                if self.picks[g[0]] == self.picks[col]:
                    g.append(col)
                    break
            else:
                out.append([col])
        return [tuple(g) for g in out]

    def table(self):
        """One row per ``c``: the best node and its margin, each group of rules' pick and regret
        (in % of the best margin), and the rank correlation of the margin with the degree."""
        head = ["c", "best node", "best margin"]
        for g in self.groups():
            name = " = ".join(RULE_LABELS.get(col, col).replace("$", "").replace("\\", "") for col in g)
            head += [f"{name}: pick", "regret %"]
        if "degree" in self.columns:
            head.append("Spearman (degree)")
        rows = []
        for i, c in enumerate(self.c):
            row = [_g(c), str(self.best_node[i]), _g(self.best[i])]
            for g in self.groups():
                picks = self.picks[g[0]][i]
                row += [", ".join(map(str, picks[:3])) + (f" (+{len(picks) - 3})" if len(picks) > 3 else ""),
                        _g(100 * self.relative[g[0]][i])]
            if "degree" in self.columns:
                row.append(_g(self.spearman["degree"][i]))
            rows.append(tuple(row))
        return _format_rows(tuple(head), rows)

    def plot(self, ax=None, label="", percent=True, **style):
        """Draw each group of rules' relative regret (in %) against ``c`` (log axis); returns ``ax``.

        Rules that pick the same node at every ``c`` share one curve, labelled ``a = b``;
        ``label`` prefixes the legend entries, ``style`` goes to ``Axes.plot``.
        """
        import matplotlib.pyplot as plt
        from matplotlib.ticker import NullFormatter

        ax = plt.gca() if ax is None else ax
        marks = ("o-", "s--", "^:", "d-.")
        for k, g in enumerate(self.groups()):
            y = self.relative[g[0]] * (100 if percent else 1)
            name = " = ".join(RULE_LABELS.get(col, col) for col in g)
            ax.plot(self.c, y, marks[k % len(marks)], ms=4, mfc="none", label=f"{label}{name}", **style)
        ax.set_xscale("log")
        ax.set_xticks(self.c, [f"{c:g}" for c in self.c])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("pinning strength $c$")
        ax.set_ylabel("regret of the rule (% of the best margin)" if percent else "relative regret")
        return ax


def regret_curve(net_or_graph: PinnedNetwork | nx.Graph, cs: Sequence[float], *, tau_r: float | None = None,
                 rules: Sequence[str] = RULES, weight: str | None = "weight") -> RegretCurve:
    """The regret of each rule of thumb for a single pinned node, at each pinning strength in ``cs``.

    One uncertified :func:`pinsym.rank_pins` per value of ``c`` (the frequency sweep's exact
    crossings; no root counts, no ``tau_p^M``): values to compare, not to report as certified.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        As in :func:`pinsym.rank_pins`.
    cs : sequence of float
        Pinning strengths, each ``> 0`` (at least one).
    tau_r : float, optional
        Transmission delay (default: the network's; a graph: 0).
    rules : sequence of str
        Columns of :data:`RULE_COLUMNS` but ``tau_p_M`` (not computed here).
    weight : str or None
        Edge attribute of a graph's weights.

    Returns
    -------
    RegretCurve

    Raises
    ------
    ParameterError
        For an empty ``cs``, a ``c <= 0``, a bad rule (or ``tau_p_M``).

    Examples
    --------
    >>> import networkx as nx
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> rc = regret_curve(T, [1.0, 4.0], rules=("degree", "tau_p_star"))
    >>> rc.best_node, rc.picks["tau_p_star"], [round(float(x), 4) for x in rc.relative["tau_p_star"]]
    ((2, 2), ((0, 5, 6), (0, 5, 6)), [0.6794, 0.5097])
    """
    cs = np.array([_v.real("cs", x, minimum=0.0, strict=True) for x in _seq("cs", cs)], dtype=float)
    if cs.size == 0:
        raise ParameterError("cs: expected at least one pinning strength")
    rules = _rules(rules)
    if "tau_p_M" in rules:
        raise ParameterError("rules: tau_p_M is not computed along c (bounds=False); use single_pin_study at one c")
    best_node, best = [], []
    picks = {col: [] for col in rules}
    regret = {col: [] for col in rules}
    relative = {col: [] for col in rules}
    spear = {col: [] for col in rules}
    tr = None
    for c in cs:
        r = rank_pins(net_or_graph, c=float(c), tau_r=tau_r, certify=False, bounds=False, weight=weight)
        tr = r.tau_r
        best_node.append(r.node[0])
        best.append(float(r.score[0]))
        for col in rules:
            x = rule_regret(r, col)
            picks[col].append(x.nodes)
            regret[col].append(x.regret)
            relative[col].append(x.relative)
            spear[col].append(x.spearman)
    arr = lambda d: {k: np.array(v, dtype=float) for k, v in d.items()}  # noqa: E731
    return RegretCurve(c=cs, best_node=tuple(best_node), best=np.array(best), columns=rules,
                       picks={k: tuple(v) for k, v in picks.items()}, regret=arr(regret), relative=arr(relative),
                       spearman=arr(spear), tau_r=float(tr))


# =============================================================================== baselines
def top_degree_sets(net_or_graph: PinnedNetwork | nx.Graph, ms: Iterable[int], *,
                    weight: str | None = "weight") -> tuple:
    """The degree rule for ``m`` pinned nodes: the ``m`` nodes of largest (weighted out-)degree.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        The network (its pinned set is not used) or a graph.
    ms : iterable of int
        Set sizes, each in ``1 .. n``.
    weight : str or None
        Edge attribute of a graph's weights (``None``: the number of links).

    Returns
    -------
    tuple of tuple
        For each ``m``, the labels of the ``m`` nodes of largest total weight of outgoing
        links (the degree of an undirected graph), largest first; ties in the order of the
        network's nodes (never by a score: the rule does not know it).

    Raises
    ------
    ParameterError
        For a size outside ``1 .. n`` or ``net_or_graph`` neither a network nor a graph.

    Examples
    --------
    >>> import networkx as nx
    >>> top_degree_sets(nx.star_graph(3), [1, 2, 4])
    ((0,), (0, 1), (0, 1, 2, 3))
    """
    net = _as_network(net_or_graph, 1.0, None, None, weight)
    deg = np.asarray(net.A.sum(axis=0)).ravel().astype(float)
    order = sorted(range(net.n), key=lambda i: (-deg[i], i))
    out = []
    for m in _seq("ms", ms):
        m = _v.integer("ms", m, minimum=1)
        if m > net.n:
            raise ParameterError(f"ms: at most n = {net.n} nodes can be pinned, got {m}")
        out.append(tuple(net.nodes[i] for i in order[:m]))
    return tuple(out)


def random_sets(nodes: Sequence, m: int, count: int, rng: np.random.Generator | int) -> list:
    """``count`` pinned sets of ``m`` distinct nodes, drawn uniformly (with repetition between draws).

    Parameters
    ----------
    nodes : sequence
        The node labels (e.g. ``net.nodes``, ``list(G)``), without repeats.
    m : int
        Nodes per set, ``1 <= m <= len(nodes)``.
    count : int
        Number of sets, ``>= 1``.
    rng : numpy.random.Generator or int
        The generator (advanced by the draws), or a seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    list of tuple
        Each set's labels in the order of ``nodes``; a set may be drawn more than once.

    Raises
    ------
    ParameterError
        For ``m`` or ``count`` out of range, repeated nodes, or ``rng`` neither a Generator
        nor a non-negative integer.

    Examples
    --------
    >>> random_sets("abcde", 2, 3, 0)
    [('d', 'e'), ('b', 'e'), ('a', 'e')]
    """
    nodes = list(nodes)
    if len(set(nodes)) != len(nodes):
        raise ParameterError("nodes: the node labels repeat")
    m = _v.integer("m", m, minimum=1)
    if m > len(nodes):
        raise ParameterError(f"m: at most {len(nodes)} nodes can be drawn, got {m}")
    count = _v.integer("count", count, minimum=1)
    if not isinstance(rng, np.random.Generator):
        rng = np.random.default_rng(_v.integer("rng", rng, minimum=0))
    return [tuple(nodes[i] for i in np.sort(rng.choice(len(nodes), m, replace=False))) for _ in range(count)]


# ============================================================================ comparison
@dataclass(frozen=True, repr=False)
class SelectionComparison:
    """Greedy against exhaustive search, the degree rule and random sets: :func:`compare_selections`.

    Every array is indexed by the set size ``m = 1 .. m_max`` (``ms``); ``nan`` (and an empty
    set) where a method was not run at that size.

    Attributes
    ----------
    objective : str
    c, tau_r, tau_p : float
    ms : ndarray of int
        The set sizes ``1 .. m_max``.
    greedy, lazy : PinSelection
        The full greedy (every candidate evaluated at every step) and the lazy greedy
        (:func:`pinsym.select_pins`, ``lazy=False`` / ``True``, ``swap=False``, uncertified:
        their sets are certified here, once each).
    greedy_certified, lazy_certified : ndarray of bool
        Whether the engine's root counts certify the value of each of their sets.
    exchanged : tuple of PinSelection
        :func:`pinsym.select_pins` with its defaults at each size (the greedy, then the
        exchanges of a selected node for an unselected one within its budget): the library's
        own answer, one selection per size, uncertified (certified here).
    exchanged_certified : ndarray of bool
    exhaustive_max : int
        The largest size searched exhaustively.
    exhaustive_sets : tuple of tuple
        The best set of each size ``<= exhaustive_max`` (the first found among equals).
    exhaustive, exhaustive_certified : ndarray
        Its objective, and whether the engine's root counts certify it.
    exhaustive_counts : ndarray of int
        How many sets of each size were evaluated (``C(n, m)``).
    degree_sets : tuple of tuple
        The ``m`` nodes of largest degree (:func:`top_degree_sets`).
    degree, degree_certified : ndarray
    n_random : int
        Random sets drawn per size.
    seed : int
        Seed of :func:`numpy.random.default_rng` for every draw.
    random_sets : tuple of tuple
        The best random set of each size (the first drawn among equals).
    random_best, random_certified : ndarray
        Its objective and certificate.
    random_median : ndarray
        The median objective of the ``n_random`` draws (a typical random set).
    random_values : tuple of ndarray
        Each size's ``n_random`` values, in the order drawn.
    random_distinct : ndarray of int
        How many distinct sets each size's draws hold.
    """

    objective: str
    c: float
    tau_r: float
    tau_p: float
    ms: np.ndarray
    greedy: PinSelection
    lazy: PinSelection
    greedy_certified: np.ndarray
    lazy_certified: np.ndarray
    exchanged: tuple
    exchanged_certified: np.ndarray
    exhaustive_max: int
    exhaustive_sets: tuple
    exhaustive: np.ndarray
    exhaustive_certified: np.ndarray
    exhaustive_counts: np.ndarray
    degree_sets: tuple
    degree: np.ndarray
    degree_certified: np.ndarray
    n_random: int
    seed: int
    random_sets: tuple
    random_best: np.ndarray
    random_certified: np.ndarray
    random_median: np.ndarray
    random_values: tuple
    random_distinct: np.ndarray

    __repr__ = short_repr

    #: The methods in the order of :meth:`table` and :meth:`plot`.
    METHODS = ("greedy", "lazy greedy", "greedy + exchanges", "exhaustive", "degree", "best random",
               "median random")

    def values(self, method):
        """The objective of ``method`` (one of :attr:`METHODS`) at each size."""
        table = {"greedy": self.greedy.values, "lazy greedy": self.lazy.values,
                 "greedy + exchanges": [x.final_value for x in self.exchanged], "exhaustive": self.exhaustive,
                 "degree": self.degree, "best random": self.random_best, "median random": self.random_median}
        if method not in table:
            raise ParameterError(f"method: expected one of {list(table)}, got {method!r}")
        return np.asarray(table[method], dtype=float)

    def sets(self, method):
        """The pinned set of ``method`` at each size (``()`` where it was not run)."""
        table = {"greedy": self.greedy.sets, "lazy greedy": self.lazy.sets,
                 "greedy + exchanges": tuple(x.nodes for x in self.exchanged),
                 "exhaustive": self.exhaustive_sets + ((),) * (len(self.ms) - len(self.exhaustive_sets)),
                 "degree": self.degree_sets, "best random": self.random_sets}
        if method not in table:
            raise ParameterError(f"method: expected one of {list(table)}, got {method!r}")
        return tuple(tuple(s) for s in table[method])

    @property
    def greedy_gap(self):
        """``exhaustive - greedy`` at each size (``>= 0``; ``nan`` beyond ``exhaustive_max``)."""
        return self.exhaustive - self.greedy.values

    @property
    def lazy_loss(self):
        """``greedy - lazy greedy`` at each size (``0`` where they pick the same set)."""
        return self.greedy.values - self.lazy.values

    def table(self):
        """The objective of every method at each size, as text (6 significant digits)."""
        head = ("m",) + self.METHODS
        rows = [(str(int(m)),) + tuple(_g(self.values(k)[i]) for k in self.METHODS) for i, m in enumerate(self.ms)]
        return _format_rows(head, rows)

    def sets_table(self):
        """The pinned set of every method at each size, as text."""
        head = ("m",) + self.METHODS[:-1]
        rows = [(str(int(m)),) + tuple(_set_text(self.sets(k)[i]) for k in self.METHODS[:-1])
                for i, m in enumerate(self.ms)]
        return _format_rows(head, rows)

    def plot(self, ax=None, random_band=True):
        """Draw the objective of each method against ``m``; returns ``ax``.

        ``random_band``: also shade the range between the 10th and 90th percentiles of the
        random draws.
        """
        import matplotlib.pyplot as plt

        from ..plotting import COLORS

        ax = plt.gca() if ax is None else ax
        ms = self.ms
        if random_band:
            lo = [np.percentile(v, 10) for v in self.random_values]
            hi = [np.percentile(v, 90) for v in self.random_values]
            ax.fill_between(ms, lo, hi, color="0.85", lw=0, label=f"random sets, 10-90 % ({self.n_random} per m)")
        styles = {"median random": ("-", "0.55", "", "median random set"),
                  "best random": (":", "0.3", "v", f"best of {self.n_random} random sets"),
                  "degree": ("--", COLORS["simulation"], "s", "largest degree"),
                  "lazy greedy": ("-.", COLORS["limit"], "x", "lazy greedy"),
                  "greedy": ("-", COLORS["estimate"], "o", "greedy (full)"),
                  "greedy + exchanges": ("-", COLORS["exact"], "D", "greedy + exchanges (select_pins)"),
                  "exhaustive": ("none", COLORS["exact"], "*", f"exhaustive (m <= {self.exhaustive_max})")}
        for k, (ls, colour, mk, text) in styles.items():
            y = self.values(k)
            ok = np.isfinite(y)
            ax.plot(ms[ok], y[ok], ls=ls, color=colour, marker=mk or None, ms=9 if mk == "*" else 5,
                    mfc="none" if mk in ("o", "s", "D") else colour, label=text, zorder=4 if k == "exhaustive" else 3)
        ax.set_xticks(ms)
        ax.set_xlabel("pinned nodes $m$")
        ax.set_ylabel("exact delay margin $\\tau_p$" if self.objective == "delay_margin"
                      else "decay rate $-\\mathrm{Re}\\,\\lambda_1$")
        return ax

    def record(self, prefix=""):
        """The key numbers as a flat dict for :func:`pinsym.reproduce.record`: each method's
        value at each size, and the greedy's and the exhaustive search's sets (as text)."""
        out = {}
        for i, m in enumerate(self.ms):
            for k in self.METHODS[:-1]:
                v = self.values(k)[i]
                if np.isfinite(v):
                    out[f"{prefix}m = {int(m)}: {k}"] = float(v)
            for k in ("greedy", "greedy + exchanges", "exhaustive"):
                s = self.sets(k)[i]
                if s:
                    out[f"{prefix}m = {int(m)}: {k} set"] = _set_text(s)
        return out


def compare_selections(net_or_graph: PinnedNetwork | nx.Graph, m_max: int = 5, *, c: float | None = None,
                       tau_r: float | None = None, tau_p: float | None = None, objective: str = "delay_margin",
                       n_random: int = 1000, seed: int = 0, exhaustive_max: int = 2,
                       max_sets: int = EXHAUSTIVE_MAX_SETS, certify: bool = True,
                       weight: str | None = "weight", executor: object = None) -> SelectionComparison:
    """Greedy (full and lazy) against exhaustive search, the degree rule and the best of random sets.

    For each size ``m = 1 .. m_max``: :func:`pinsym.select_pins` greedy with ``lazy=False``
    and with ``lazy=True`` (one run each, the sets after each step), and with its defaults
    (greedy and exchanges, one run per size); every set of size
    ``<= exhaustive_max`` (:func:`pinsym.evaluate_pin_sets`, one shared sweep); the ``m``
    nodes of largest degree; ``n_random`` random sets (:func:`random_sets`, one
    :func:`numpy.random.default_rng` ``(seed)`` for all sizes in turn).  A random set of a
    size searched exhaustively takes its value from that search; the distinct random sets of
    the other sizes are evaluated once each.  The values to compare are the sweep's
    (uncertified); the sets reported -- the greedy's, the exhaustive best, the degree sets,
    the best random sets -- are then certified by the engine's root counts (``certify``),
    each distinct set once.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        As in :func:`pinsym.select_pins` (the network's pinned set is not used).
    m_max : int
        The largest set size, ``1 <= m_max <= n``.
    c, tau_r, tau_p, objective
        As in :func:`pinsym.select_pins`.
    n_random : int
        Random sets per size (``>= 1``).
    seed : int
        Seed of the random draws (``>= 0``).
    exhaustive_max : int
        Search every set of each size up to this one (``0 .. m_max``; ``0``: none).
    max_sets : int
        The most sets the exhaustive search may evaluate in all.
    certify : bool
        Certify the reported sets' values by root counts.
    weight : str or None
        Edge attribute of a graph's weights.
    executor : Executor, "serial", "processes" or None
        Where the many sets' margins (:func:`pinsym.evaluate_pin_sets`) and the per-size
        selections run (:func:`pinsym.parallel.map_tasks`); the numbers do not depend on it.

    Returns
    -------
    SelectionComparison

    Raises
    ------
    ParameterError
        For a bad argument; for an exhaustive search over more than ``max_sets`` sets (the
        message names ``exhaustive_max``).
    PinnedSetError
        If ``m_max`` is smaller than the number of source components (no set satisfies (H)).

    Examples
    --------
    >>> import networkx as nx
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> s = compare_selections(T, 2, c=1.5, n_random=10, certify=False)
    >>> s.greedy.sets, s.exhaustive_sets, [round(float(x), 6) for x in s.greedy_gap]
    (((2,), (2, 4)), ((2,), (1, 4)), [0.0, 0.28823])
    >>> print(s.table())
    m | greedy  | lazy greedy | greedy + exchanges | exhaustive | degree  | best random | median random
    1 | 6.92409 | 6.92409     | 6.92409            | 6.92409    | 6.92409 | 6.92409     | 2.7392
    2 | 3.34646 | 3.34646     | 3.63469            | 3.63469    | 2.60205 | 3.34845     | 1.89357
    """
    objective = _v.choice("objective", objective, OBJECTIVES)
    net = _as_network(net_or_graph, c, tau_r, tau_p, weight)
    n = net.n
    m_max = _v.integer("m_max", m_max, minimum=1)
    if m_max > n:
        raise ParameterError(f"m_max: at most n = {n} nodes can be pinned, got {m_max}")
    n_random = _v.integer("n_random", n_random, minimum=1)
    seed = _v.integer("seed", seed, minimum=0)
    exhaustive_max = _v.integer("exhaustive_max", exhaustive_max, minimum=0)
    if exhaustive_max > m_max:
        raise ParameterError(f"exhaustive_max: at most m_max = {m_max}, got {exhaustive_max}")
    max_sets = _v.integer("max_sets", max_sets, minimum=1)
    total = sum(math.comb(n, k) for k in range(1, exhaustive_max + 1))
    if total > max_sets:
        raise ParameterError(f"exhaustive_max: every set of sizes 1 .. {exhaustive_max} of n = {n} nodes is {total} "
                             f"sets, more than max_sets = {max_sets} (lower exhaustive_max or raise max_sets)")
    sources = net.source_components()
    if len(sources) > m_max:
        raise PinnedSetError(f"m_max: the graph has {len(sources)} source components, so no set of m_max = {m_max} "
                             f"nodes satisfies hypothesis (H)")
    kw = {"objective": objective}
    # the plain greedy, step by step (no exchange passes after it: swap=False); certified below
    greedy = select_pins(net, m_max, method="greedy", lazy=False, swap=False, certify=False, **kw)
    lazy = select_pins(net, m_max, method="greedy", lazy=True, swap=False, certify=False, **kw)
    ms = np.arange(1, m_max + 1)
    nan = np.full(m_max, np.nan)
    labels = list(net.nodes)
    # exhaustive: every set of each size up to exhaustive_max, one value table per size
    tables, ex_sets, ex_vals, counts = {}, [], nan.copy(), np.zeros(m_max, dtype=int)
    for k in range(1, exhaustive_max + 1):
        sets = list(itertools.combinations(labels, k))
        vals, _ = evaluate_pin_sets(net, sets, certify=False, executor=executor, **kw)
        tables[k] = dict(zip(sets, vals.tolist()))
        b = _first_max(vals)
        ex_sets.append(sets[b])
        ex_vals[k - 1] = vals[b]
        counts[k - 1] = len(sets)
    # the degree rule
    deg_sets = top_degree_sets(net, ms)
    deg_vals, _ = evaluate_pin_sets(net, deg_sets, certify=False, **kw)
    # random sets
    rng = np.random.default_rng(seed)
    r_sets, r_best, r_median, r_values, r_distinct = [], nan.copy(), nan.copy(), [], np.zeros(m_max, dtype=int)
    draws = [random_sets(labels, int(m), n_random, rng) for m in ms]
    # the distinct draws of the sizes not searched exhaustively, evaluated together (one map
    # of many sets keeps an executor's workers busy)
    todo = sorted({s for m, d in zip(ms, draws) if int(m) not in tables for s in d},
                  key=lambda s: (len(s), [labels.index(u) for u in s]))
    if todo:
        vals, _ = evaluate_pin_sets(net, todo, certify=False, executor=executor, **kw)
        for s, v in zip(todo, vals.tolist()):
            tables.setdefault(len(s), {})[s] = v
    for i, m in enumerate(ms):
        value = tables[int(m)]
        distinct = set(draws[i])
        v = np.array([value[s] for s in draws[i]], dtype=float)
        b = _first_max(v)
        r_sets.append(draws[i][b])
        r_best[i] = v[b]
        r_median[i] = float(np.median(v))
        r_values.append(v)
        r_distinct[i] = len(distinct)
    # select_pins with its defaults (greedy + exchanges), one selection per size
    spec = _spec(net, ())
    # the two smallest first (the default executor times them here), then the largest first
    order = sorted(ms.tolist())[:2] + sorted(ms.tolist())[2:][::-1]
    runs = dict(zip(order, map_tasks(_select_task, [(spec, int(m), objective) for m in order], executor)))
    exchanged = tuple(_relabel(runs[int(m)], labels) for m in ms)
    # the reported sets, each distinct one certified once
    groups = (greedy.sets, lazy.sets, tuple(x.nodes for x in exchanged), tuple(ex_sets), deg_sets, tuple(r_sets))
    ok = _certify_sets(net, [s for g in groups for s in g], labels, certify, kw)
    (g_cert, l_cert, x_cert, ex_cert, deg_ok, r_cert) = (
        np.array([ok[_key(s, labels)] for s in g] + [False] * (m_max - len(g)), dtype=bool) for g in groups)
    return SelectionComparison(
        objective=objective, c=float(net.c), tau_r=float(net.tau_r), tau_p=float(net.tau_p), ms=ms, greedy=greedy,
        lazy=lazy, greedy_certified=g_cert, lazy_certified=l_cert, exchanged=exchanged, exchanged_certified=x_cert,
        exhaustive_max=exhaustive_max,
        exhaustive_sets=tuple(ex_sets), exhaustive=ex_vals, exhaustive_certified=ex_cert, exhaustive_counts=counts,
        degree_sets=deg_sets, degree=np.asarray(deg_vals, dtype=float), degree_certified=deg_ok, n_random=n_random,
        seed=seed, random_sets=tuple(r_sets), random_best=r_best, random_certified=r_cert, random_median=r_median,
        random_values=tuple(r_values), random_distinct=r_distinct)


# ============================================================================ Proposition 4
@dataclass(frozen=True, repr=False)
class SmallCComparison:
    """Proposition 4's small-``c`` decay rate of each single pin against the exact one: :func:`small_c_comparison`.

    Attributes
    ----------
    ranking : PinRanking
        :func:`pinsym.rank_pins` with ``objective="decay_rate"`` (certified dominant roots),
        whose ``small_c`` column is the second-order prediction ``-(lam^1 c + lam^2 c**2)``.
    first_order : ndarray
        The first-order prediction ``-lam^1 c = c psi_i / (1 + tau_r psi^T A 1)`` of each row
        (eq. lambda11): equal for every node of an undirected graph (``psi_i = 1/n``).
    top : int
        The ``k`` of the top-``k`` comparison.
    exact_top, predicted_top : tuple
        The best ``top`` nodes by the exact decay rate and by the prediction (its ties in the
        order of the network's nodes).
    overlap : int
        How many nodes the two share.
    same_first : bool
        Whether the prediction's best node is the exact best.
    spearman : float
        Spearman's rank correlation between prediction and exact rate over all nodes.
    max_relative_error : float
        ``max |prediction - exact| / exact`` over the nodes.
    first_order_spread : float
        ``(max - min) / max`` of ``first_order``: ``0`` when the first order cannot tell the
        nodes apart.
    """

    ranking: PinRanking
    first_order: np.ndarray
    top: int
    exact_top: tuple
    predicted_top: tuple
    overlap: int
    same_first: bool
    spearman: float
    max_relative_error: float
    first_order_spread: float

    __repr__ = short_repr

    def summary(self):
        """The comparison in a few lines of text (6 significant digits)."""
        r = self.ranking
        lines = [
            (f"c = {r.c:g}, tau_r = {r.tau_r:g}, tau_p = {r.tau_p:g}: {len(r)} single pins, "
             f"{int(np.count_nonzero(r.certified))} exact decay rates certified"),
            (f"first order (eq. lambda11): {_g(self.first_order.min())} .. {_g(self.first_order.max())} "
             f"(relative spread {_spread(self.first_order_spread)})"),
            f"top {self.top}, exact decay rate:        {', '.join(map(str, self.exact_top))}",
            f"top {self.top}, Prop. 4 (second order): {', '.join(map(str, self.predicted_top))}",
            (f"overlap {self.overlap} of {self.top}, same best node: {'yes' if self.same_first else 'no'}, "
             f"Spearman {_g(self.spearman)}, max relative error {_g(self.max_relative_error)}"),
        ]
        return "\n".join(lines)

    def plot(self, ax=None, label_top=3):
        """Draw the exact decay rate against the prediction, the line ``y = x`` and the first order; returns ``ax``."""
        import matplotlib.pyplot as plt

        from ..plotting import COLORS

        ax = plt.gca() if ax is None else ax
        r = self.ranking
        x, y = np.asarray(r.small_c, float), np.asarray(r.score, float)
        lo, hi = min(x.min(), y.min()), max(x.max(), y.max())
        pad = 0.05 * (hi - lo)
        ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], color="0.5", lw=0.8, label="$y = x$")
        if self.first_order_spread <= SPREAD_ZERO:
            ax.axvline(float(self.first_order[0]), color=COLORS["bound"], ls="--", lw=1.0,
                       label="1st order (equal for every node)")
        ax.scatter(x, y, s=18, color=COLORS["estimate"], zorder=3, label="single pins: 2nd order vs exact")
        for i in range(min(int(label_top), len(r))):
            ax.annotate(str(r.node[i]), (x[i], y[i]), textcoords="offset points", xytext=(4, -10), fontsize=8)
        ax.set_xlabel(r"Prop. 4 prediction $-(\lambda^1 c + \lambda^2 c^2)$")
        ax.set_ylabel(r"exact decay rate $-\mathrm{Re}\,\lambda_1$")
        return ax


def small_c_comparison(net_or_graph: PinnedNetwork | nx.Graph, *, c: float | None = None,
                       tau_r: float | None = None, tau_p: float | None = None, top: int = 5,
                       weight: str | None = "weight") -> SmallCComparison:
    """Does Proposition 4's small-``c`` expansion pick the nodes that converge fastest?

    Every node as the single pinned node, its exact decay rate ``-Re lam_1`` (the certified
    dominant root, :func:`pinsym.rank_pins` with ``objective="decay_rate"``) against the
    second-order prediction ``-(lam^1 c + lam^2 c**2)`` of the ranking's ``small_c`` column.

    Parameters
    ----------
    net_or_graph : PinnedNetwork or networkx graph
        Strongly connected (Proposition 4); its pinned set is not used.
    c, tau_r, tau_p : float, optional
        Pinning strength and delays (default: the network's; a graph: ``tau_r = tau_p = 0``).
    top : int
        Compare the best ``top`` nodes (``1 .. n``).
    weight : str or None
        Edge attribute of a graph's weights.

    Returns
    -------
    SmallCComparison

    Raises
    ------
    ParameterError
        For a bad ``top`` or argument of :func:`pinsym.rank_pins`, or a graph that is not
        strongly connected (no prediction).

    Examples
    --------
    >>> import networkx as nx
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> s = small_c_comparison(T, c=0.05, tau_r=0.1, tau_p=0.1, top=3)
    >>> s.exact_top, s.predicted_top, s.overlap, s.same_first, round(s.spearman, 6), s.first_order_spread < 1e-12
    ((2, 3, 1), (2, 3, 1), 3, True, 1.0, True)
    """
    top = _v.integer("top", top, minimum=1)
    net = _as_network(net_or_graph, c, tau_r, tau_p, weight)
    if top > net.n:
        raise ParameterError(f"top: at most n = {net.n}, got {top}")
    comps = net.source_components()
    if len(comps) != 1 or len(comps[0]) != net.n:
        raise ParameterError("net_or_graph: Proposition 4 needs a strongly connected graph")
    r = rank_pins(net, objective="decay_rate", certify=True, bounds=False)
    pred = np.asarray(r.small_c, dtype=float)
    exact = np.asarray(r.score, dtype=float)
    if not np.isfinite(pred).all():
        raise ParameterError("net_or_graph: the small-c prediction is not defined for this network")
    psi = np.empty(net.n)
    psi[np.asarray(r.index)] = np.asarray(r.psi, dtype=float)
    a = np.asarray(net.A.sum(axis=1)).ravel()
    first = r.c * np.asarray(r.psi, dtype=float) / (1 + r.tau_r * float(psi @ a))
    order = sorted(range(len(r)), key=lambda i: (-pred[i], int(r.index[i])))
    exact_top, predicted_top = tuple(r.node[:top]), tuple(r.node[i] for i in order[:top])
    spread = float((first.max() - first.min()) / first.max()) if first.max() > 0 else math.nan
    return SmallCComparison(ranking=r, first_order=first, top=top, exact_top=exact_top, predicted_top=predicted_top,
                            overlap=len(set(exact_top) & set(predicted_top)), same_first=order[0] == 0,
                            spearman=r.spearman("small_c"),
                            max_relative_error=float(np.max(np.abs(pred - exact) / np.abs(exact))),
                            first_order_spread=spread)


# =============================================================================== drawing
def draw_pinned_sets(graph: nx.Graph, ranking: PinRanking, sets: dict, ax: object = None, *,
                     layout_seed: int = 0) -> object:
    """The graph with every node coloured by its exact single-pin score and some pinned sets ringed.

    Parameters
    ----------
    graph : networkx.Graph
        The graph the ranking was computed on (its labels are the ranking's nodes).
    ranking : PinRanking
        From :func:`pinsym.rank_pins` (or :attr:`SinglePinStudy.ranking`).
    sets : dict
        Legend label -> pinned set (labels), drawn as rings of growing radius in the order
        given (at most 4).
    ax : matplotlib.axes.Axes, optional
        Default: the current axes.
    layout_seed : int
        Seed of :func:`networkx.spring_layout` (the layout is deterministic given it).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    ParameterError
        If ``ranking`` is not a :class:`pinsym.PinRanking`, ``sets`` is not a dict of at most
        4 sets, or a node of a set or of the ranking is not in ``graph``.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import networkx as nx, pinsym as ps
    >>> T = nx.path_graph(6); T.add_edge(2, 6)
    >>> r = ps.rank_pins(T, c=1.0, certify=False, bounds=False)
    >>> ax = draw_pinned_sets(T, r, {"best pair": (1, 4)})
    >>> sorted(t.get_text() for t in ax.get_legend().get_texts())
    ['best pair']
    """
    import matplotlib.pyplot as plt

    from ..plotting import COLORS

    if not isinstance(ranking, PinRanking):
        raise ParameterError(f"ranking: expected a PinRanking (pinsym.rank_pins), got {type(ranking).__name__}")
    if not isinstance(sets, dict) or len(sets) > 4:
        raise ParameterError("sets: expected a dict of at most 4 label -> pinned set")
    nodes = list(graph.nodes)
    missing = [u for u in ranking.node if u not in graph] + [u for s in sets.values() for u in s if u not in graph]
    if missing:
        raise ParameterError(f"sets: node {missing[0]!r} is not in the graph")
    ax = plt.gca() if ax is None else ax
    pos = nx.spring_layout(graph, seed=_v.integer("layout_seed", layout_seed, minimum=0))
    score = dict(zip(ranking.node, np.asarray(ranking.score, dtype=float)))
    xy = np.array([pos[u] for u in nodes])
    for u, v in graph.edges:
        ax.plot([pos[u][0], pos[v][0]], [pos[u][1], pos[v][1]], color="0.75", lw=0.6, zorder=1)
    sc = ax.scatter(xy[:, 0], xy[:, 1], c=[score[u] for u in nodes], cmap="viridis", s=70, zorder=2,
                    edgecolors="white", linewidths=0.5)
    for u in nodes:
        ax.annotate(str(u), pos[u], ha="center", va="center", fontsize=5.5, color="white", zorder=3)
    colours = (COLORS["simulation"], COLORS["estimate"], COLORS["limit"], "0.2")
    for k, (label, s) in enumerate(sets.items()):
        pts = np.array([pos[u] for u in s])
        ax.scatter(pts[:, 0], pts[:, 1], s=170 + 110 * k, facecolors="none", edgecolors=colours[k],
                   linewidths=1.4, zorder=2.5 - 0.1 * k, label=label)
    plt.colorbar(sc, ax=ax, shrink=0.8, label="single-pin margin $\\tau_p$" if ranking.objective == "delay_margin"
                 else "single-pin decay rate")
    ax.set_axis_off()
    ax.legend(loc="lower left", fontsize=7, frameon=True, framealpha=0.8)
    return ax


# =============================================================================== helpers
def _as_network(net_or_graph, c, tau_r, tau_p, weight):
    """A PinnedNetwork without pinned nodes at the given parameters, read as :func:`pinsym.rank_pins` reads them."""
    from ..design import _network

    return _network(net_or_graph, c, tau_r, tau_p, weight)


def _select_task(task):
    """Executor task: :func:`pinsym.select_pins` with its defaults (uncertified) for one size."""
    from ..boundaries import _from_spec

    spec, m, objective = task
    return select_pins(_from_spec(spec), m, objective=objective, certify=False)


def _relabel(sel, labels):
    """A selection made on the network's plain-data spec (nodes by index) in ``labels``."""
    lab = lambda s: tuple(labels[i] for i in s)  # noqa: E731
    return dataclasses.replace(sel, nodes=lab(sel.index), sets=tuple(lab(s) for s in sel.sets),
                               swaps=tuple((labels[a], labels[b], v) for a, b, v in sel.swaps))


def _key(s, labels):
    """A pinned set as the sorted tuple of its indices."""
    return tuple(sorted(labels.index(u) for u in s))


def _certify_sets(net, sets, labels, certify, kw):
    """``{key: certified}`` for each distinct set of ``sets`` (all ``False`` if not ``certify``)."""
    keys = list(dict.fromkeys(_key(s, labels) for s in sets))
    if not certify or not keys:
        return dict.fromkeys(keys, False)
    _vals, ok = evaluate_pin_sets(net, [[labels[i] for i in k] for k in keys], certify=True, **kw)
    return dict(zip(keys, (bool(x) for x in ok)))


def _first_max(vals):
    """Index of the first largest value."""
    vals = np.asarray(vals, dtype=float)
    return int(np.flatnonzero(vals == vals.max())[0])


def _rules(rules):
    if isinstance(rules, str):
        rules = (rules,)
    rules = tuple(_v.choice("rules", r, RULE_COLUMNS) for r in _seq("rules", rules))
    if not rules:
        raise ParameterError("rules: expected at least one column")
    return rules


def _seq(name, value):
    try:
        return list(value)
    except TypeError:
        raise ParameterError(f"{name}: expected a sequence, got {type(value).__name__}") from None


def _g(x):
    """A number as text with 6 significant digits (``-`` for nan)."""
    x = float(x)
    if math.isnan(x):
        return "-"
    return f"{x:.6g}"


def _spread(x):
    return f"< {SPREAD_ZERO:g}" if x <= SPREAD_ZERO else _g(x)


def _set_text(s):
    return "{" + ", ".join(map(str, s)) + "}" if s else "-"


def _format_rows(head, rows):
    widths = [max(len(str(h)), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(head)]
    line = lambda cells: " | ".join(f"{c:<{w}}" for c, w in zip(cells, widths)).rstrip()  # noqa: E731
    return "\n".join([line(head)] + [line(r) for r in rows])
