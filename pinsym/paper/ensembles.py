"""The computations behind notebook ``09-ensembles``: Proposition 4's small-``c`` claims on
ensembles of random graphs, each draw's exact decay rate against the expansion.

==================================  =======================================================
:class:`Draw`, :func:`draw_rate`,   one task of plain data (``n``, ``p``, a graph seed, a pin
:class:`DrawRate`                   seed, ``m``, ``c``, ``tau_r``, ``tau_p``) and what it
                                    gives: the certified dominant root, the realised mean
                                    degree and Proposition 4's coefficients (a module-level
                                    function: it runs on any executor)
:func:`nested_seeds`                the graph seed of each draw: its first connected draw of
                                    the sparsest ``G(n, p)`` of the plan, so that the denser
                                    graphs drawn from the same seed contain it
:func:`prop4_ensembles`,            the plan: a base point and one sweep per claim (pinned
:class:`Prop4Ensembles`             count, ``tau_r``, mean degree at chosen ``tau_r``), the
                                    same ``size`` draws at every point, paired
:class:`EnsembleSweep`              one parameter's points: exact rates and predictions of
                                    every draw, medians, 10--90 % bands, paired fractions
:class:`ClaimEvidence`              one claim: the fraction of draws in which it holds
                                    (paired), the fraction of pairs of different draws, the
                                    medians
==================================  =======================================================

Proposition 4 [1]_ gives the dominant root for small ``c`` as ``lambda_1 = lambda^1 c + o(c)``
with ``lambda^1 = -psi^T D 1 / (1 + tau_r psi^T A 1)`` (eq. lambda11); on an undirected graph
``psi_i = 1/n``, so the decay rate ``-Re lambda_1`` is about ``c m / (n (1 + tau_r dbar))``
(eq. approxc1, ``dbar`` the mean degree), and the paper concludes that convergence is faster
with (i) more pinned nodes, (ii) a smaller transmission delay ``tau_r``, (iii) a smaller mean
degree.  The paper shows one random draw per point; this module draws ``size`` graphs per
point and computes each draw's exact rate.

Pairing
-------
Draw ``k`` is the same at every point of the plan: its pinned set is the first ``m`` nodes of
one permutation (``numpy.random.default_rng(pin seed).permutation(n)``), so a larger ``m``
contains a smaller one, and its graph comes from one seed for every mean degree.  networkx's
``gnp_random_graph(n, p, seed)`` links a pair when its uniform, the same for every ``p``, is
below ``p``: from one seed a denser graph contains the sparser one.  The seed is the first
connected draw of the *sparsest* ``G(n, p)`` of the plan (:func:`nested_seeds`), so every
denser graph from it is connected too and contains it.  Along ``m`` and ``tau_r`` a draw is
the same graph with the same pinned order; along the mean degree it is the same nodes and
pinned set with links added.  The sparsest graphs are draws of ``G(n, p)`` conditioned on
connectivity (:func:`pinsym.graphs.connected_gnp`); a denser graph is a draw of ``G(n, p')``
whose sparser part (the pairs whose uniform is below ``p``) carries that conditioning -- not
exactly ``G(n, p')`` conditioned on its own connectivity, so the sweeps record every draw's
realised mean degree.  Two fractions are measured per claim: the *paired* one (draw ``k``
against itself) and the one over *pairs of different draws* ``(k, l)``, ``k != l`` -- a
comparison of the two distributions, as if each point had its own graphs.

Examples
--------
Ten draws of ``G(12, 4/11)``, 2 and 4 of the 12 nodes pinned, at ``c = 0.1``: the median decay
rate against the median first order ``c m / (n (1 + tau_r dbar))`` and the second order, and in
how many draws each claim holds:

>>> ens = prop4_ensembles(12, base={"m": 4, "tau_r": 0.1, "mean_degree": 4.0}, pinned=(2, 4),
...                       tau_r=(0.0, 0.1), mean_degree=(4.0, 6.0), size=10, executor="serial")
>>> s = ens.sweeps["m"]
>>> bool(s.certified.all()), s.median().round(4), s.median("first_order").round(4), s.median("second_order").round(4)
(True, array([0.0118, 0.0243]), array([0.0124, 0.0249]), array([0.0118, 0.0243]))
>>> [(x.claim, x.paired, x.verdict) for x in ens.claims]  # doctest: +NORMALIZE_WHITESPACE
[('more pinned nodes', 1.0, 'every draw'), ('smaller tau_r', 1.0, 'every draw'),
 ('smaller mean degree, tau_r = 0', 0.0, 'reversed in every draw'),
 ('smaller mean degree, tau_r = 0.1', 1.0, 'every draw')]

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .. import _validate as _v
from .._repr import short_repr
from ..criteria import small_c_coefficients
from ..errors import ParameterError
from ..graphs import connected_gnp
from ..model import PinnedNetwork
from ..parallel import map_tasks
from ..spectrum import dominant_root
from . import FIG_SMALL_C

if TYPE_CHECKING:
    from collections.abc import Sequence
    from concurrent.futures import Executor

__all__ = ["BAND", "SEED_STRIDE", "TIE_RTOL", "DEFAULT_BASE", "Draw", "DrawRate", "draw_rate", "nested_seeds",
           "EnsembleSweep", "ClaimEvidence", "Prop4Ensembles", "prop4_ensembles"]

#: The quantiles of the bands: the 10--90 % range of the draws.
BAND = (0.1, 0.9)
#: Draw ``k`` of seed ``s`` scans graph seeds from ``SEED_STRIDE * (size * s + k)`` on (as notebook
#: 07's ensemble): far enough apart that the scans of two draws never meet.
SEED_STRIDE = 10_000
#: The base point: Fig. Fig4_small_c's caption (``f = 0.3``, ``tau_r = 0.1``, mean degree 3.4); ``m``
#: is ``round(f n)``.
DEFAULT_BASE = {"f": FIG_SMALL_C["f"], "tau_r": FIG_SMALL_C["tau_r"], "mean_degree": FIG_SMALL_C["mean_degree"]}
#: Two values closer than this (relative) count as equal: no change, neither as claimed nor reversed
#: (the first order at ``tau_r = 0``, ``c m / n``, is the same for every graph up to rounding).
TIE_RTOL = 1e-9
#: The claims of Proposition 4, by sweep: (text, sign of the rate's change along the values).
_CLAIMS = {"m": ("more pinned nodes", +1), "tau_r": ("smaller tau_r", -1), "mean_degree": ("smaller mean degree", -1)}
_WHAT = ("rate", "first_order", "second_order")


# ======================================================================== one draw
class Draw(NamedTuple):
    """One task of an ensemble, plain data: a graph, a pinned set and the parameters.

    The graph is :func:`pinsym.graphs.connected_gnp` ``(n, p, seed=graph_seed)`` (the draw of
    ``networkx.gnp_random_graph(n, p, graph_seed)`` when that one is connected), the pinned
    nodes the first ``m`` of ``numpy.random.default_rng(pin_seed).permutation(n)``.

    Attributes
    ----------
    n : int
    p : float
        Linking probability.
    graph_seed, pin_seed : int
    m : int
        Pinned nodes.
    c, tau_r, tau_p : float
    """

    n: int
    p: float
    graph_seed: int
    pin_seed: int
    m: int
    c: float
    tau_r: float
    tau_p: float

    def pinned(self) -> list[int]:
        """The pinned nodes, sorted: the first ``m`` of the draw's permutation."""
        return sorted(int(i) for i in np.random.default_rng(self.pin_seed).permutation(self.n)[:self.m])

    def network(self) -> tuple[PinnedNetwork, int]:
        """The draw's :class:`pinsym.PinnedNetwork` (nodes ``0 .. n-1``) and the graph seed that drew it."""
        G, used = connected_gnp(self.n, self.p, seed=self.graph_seed)
        net = PinnedNetwork.from_graph(G, pinned=self.pinned(), c=self.c, tau_r=self.tau_r, tau_p=self.tau_p,
                                       nodelist=range(self.n))
        return net, used


class DrawRate(NamedTuple):
    """What :func:`draw_rate` gives for one :class:`Draw` (plain data).

    Attributes
    ----------
    re, im : float
        The dominant root ``lambda_1`` (``Im >= 0``); the decay rate is ``-re``.
    certified : bool
        :attr:`pinsym.Root.certified`: no root right of it was missed.
    mean_degree : float
        The graph's mean degree ``2 |E| / n``.
    lambda1, lambda2 : float
        Proposition 4's coefficients, ``lambda_1 = lambda1 c + lambda2 c**2 + O(c**3)``
        (:func:`pinsym.small_c_coefficients`).
    graph_seed : int
        The seed that drew the graph (the task's when that draw is connected).
    """

    re: float
    im: float
    certified: bool
    mean_degree: float
    lambda1: float
    lambda2: float
    graph_seed: int


def draw_rate(draw: Draw) -> DrawRate:
    """The certified dominant root of one draw and Proposition 4's coefficients: the task of an ensemble.

    Parameters
    ----------
    draw : Draw
        Plain data (a tuple of the same fields works too: the task pickles for any executor).

    Returns
    -------
    DrawRate

    Raises
    ------
    ParameterError
        For a draw whose fields are out of range (as :func:`pinsym.graphs.connected_gnp` and
        :class:`pinsym.PinnedNetwork` check them).

    Examples
    --------
    >>> r = draw_rate(Draw(n=8, p=0.5, graph_seed=0, pin_seed=0, m=2, c=0.1, tau_r=0.1, tau_p=0.1))
    >>> r.certified, round(-r.re / (0.1 * 2 / (8 * (1 + 0.1 * r.mean_degree))), 2)   # exact / first order
    (True, 0.97)
    """
    draw = Draw(*draw)
    net, used = draw.network()
    root = dominant_root(net)
    l1, l2 = small_c_coefficients(net)
    return DrawRate(re=float(root.value.real), im=float(root.value.imag), certified=bool(root.certified),
                    mean_degree=float(np.mean(net.degrees)), lambda1=float(l1), lambda2=float(l2),
                    graph_seed=int(used))


def nested_seeds(n: int, mean_degree: float, size: int, seed: int = 0) -> list[int]:
    """The graph seed of each of ``size`` draws: the first connected ``G(n, mean_degree / (n - 1))`` of each.

    Draw ``k`` scans the seeds from ``SEED_STRIDE * (size * seed + k)`` on
    (:func:`pinsym.graphs.connected_gnp`).  A denser ``G(n, p')`` from the returned seed
    contains that connected graph (the same uniform per pair), so it is connected and drawn
    from the same seed.

    Parameters
    ----------
    n : int
        Nodes, ``>= 2``.
    mean_degree : float
        The nominal mean degree ``(n - 1) p`` of the sparsest graphs, in ``(0, n - 1]``.
    size : int
        Draws, ``>= 1``.
    seed : int
        Seed of the plan, ``>= 0``.

    Returns
    -------
    list of int

    Raises
    ------
    ParameterError
        For an argument out of range, or a mean degree below the connectivity threshold of
        ``G(n, p)`` (:func:`pinsym.graphs.connected_gnp` refuses it).

    Examples
    --------
    >>> import networkx as nx
    >>> s = nested_seeds(20, 3.0, 2)
    >>> [nx.is_connected(nx.gnp_random_graph(20, 3.0 / 19, seed=k)) for k in s]
    [True, True]
    """
    n = _v.integer("n", n, minimum=2)
    size = _v.integer("size", size, minimum=1)
    seed = _v.integer("seed", seed, minimum=0)
    p = _degree_to_p("mean_degree", mean_degree, n)
    try:
        return [int(connected_gnp(n, p, seed=SEED_STRIDE * (size * seed + k))[1]) for k in range(size)]
    except ParameterError as exc:
        raise ParameterError(f"mean_degree: G({n}, {mean_degree:g} / {n - 1}) cannot be drawn connected: "
                             f"{exc}") from None


# ===================================================================== the sweeps
@dataclass(frozen=True, repr=False)
class EnsembleSweep:
    """One parameter of :class:`Prop4Ensembles`: every draw's exact rate and predictions at each value.

    Row ``i`` is the value ``values[i]``, column ``k`` draw ``k`` (the same graph seed and pinned
    order in every row: the comparisons along a column are paired).

    Attributes
    ----------
    name : str
        The key in :attr:`Prop4Ensembles.sweeps`: ``"m"``, ``"tau_r"`` or
        ``"mean_degree, tau_r = <t>"``.
    parameter : str
        ``"m"``, ``"tau_r"`` or ``"mean_degree"`` (nominal ``(n - 1) p``).
    values : ndarray, shape (k,)
    fixed : dict
        The other parameters of the sweep: ``m``, ``tau_r``, ``mean_degree`` (the swept one left out).
    rate : ndarray, shape (k, size)
        The exact decay rate ``-Re lambda_1`` (certified dominant root).
    imag : ndarray, shape (k, size)
        ``Im lambda_1`` (``0``: a real dominant root).
    certified : ndarray of bool, shape (k, size)
    mean_degree : ndarray, shape (k, size)
        The realised mean degree ``2 |E| / n`` of each draw.
    first_order : ndarray, shape (k, size)
        Proposition 4's first order ``-lambda^1 c`` (eq. lambda11, :func:`pinsym.small_c_coefficients`).
    second_order : ndarray, shape (k, size)
        ``-(lambda^1 c + lambda^2 c**2)``.
    graph_seed : ndarray of int, shape (k, size)
        The seed that drew each graph (along a column: one seed, the graphs nested).
    """

    name: str
    parameter: str
    values: np.ndarray
    fixed: dict
    rate: np.ndarray
    imag: np.ndarray
    certified: np.ndarray
    mean_degree: np.ndarray
    first_order: np.ndarray
    second_order: np.ndarray
    graph_seed: np.ndarray

    __repr__ = short_repr

    @property
    def size(self) -> int:
        """Draws per value."""
        return int(self.rate.shape[1])

    @property
    def paired_graphs(self) -> bool:
        """Whether each draw has one graph seed along the sweep (one graph, or nested graphs)."""
        return bool(np.all(self.graph_seed == self.graph_seed[:1]))

    def _y(self, what):
        return getattr(self, _v.choice("what", what, _WHAT))

    def median(self, what: str = "rate") -> np.ndarray:
        """The median over the draws at each value of ``what`` (``"rate"``, ``"first_order"``, ``"second_order"``)."""
        return np.median(self._y(what), axis=1)

    def band(self, what: str = "rate") -> tuple[np.ndarray, np.ndarray]:
        """The :data:`BAND` quantiles (10 %, 90 %) over the draws at each value of ``what``."""
        y = self._y(what)
        return np.quantile(y, BAND[0], axis=1), np.quantile(y, BAND[1], axis=1)

    def step_fractions(self, sign: int, what: str = "rate") -> np.ndarray:
        """Per step ``i -> i + 1``: the fraction of draws whose ``what`` moves with ``sign``, paired.

        A move counts when it exceeds :data:`TIE_RTOL` relative: smaller ones are no change.
        """
        y = self._y(what)
        return np.mean(_moves(y[:-1], y[1:], sign), axis=1)

    def paired_fraction(self, sign: int, what: str = "rate") -> float:
        """The fraction of draws whose ``what`` moves with ``sign`` at every step of ``values`` (beyond
        :data:`TIE_RTOL` relative)."""
        y = self._y(what)
        return float(np.mean(np.all(_moves(y[:-1], y[1:], sign), axis=0)))

    def different_draws(self, sign: int, what: str = "rate") -> np.ndarray:
        """Per step ``i -> i + 1``: the fraction of pairs of different draws ``(k, l)``, ``k != l``, in which
        ``y[i + 1, l]`` differs from ``y[i, k]`` with ``sign`` -- the two distributions compared, as for
        independent graphs."""
        y = self._y(what)
        off = ~np.eye(self.size, dtype=bool)
        return np.array([float(np.mean(_moves(a[:, None], b[None, :], sign)[off])) for a, b in zip(y[:-1], y[1:])])

    def relative_change(self, sign: int, what: str = "rate") -> np.ndarray:
        """Each draw's change from the first to the last value, ``sign (y[-1] - y[0]) / y[0]``
        (``> 0`` where the claim of direction ``sign`` holds)."""
        y = self._y(what)
        return _sign(sign) * (y[-1] - y[0]) / y[0]

    def plot(self, ax: object = None, *, color: str | None = None, label: str | None = None,
             predictions: bool = True) -> object:
        """Draw the median exact rate with its 10--90 % band and the median predictions; returns ``ax``.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Default: the current axes.
        color : str, optional
            Of the exact rate and, when given, of the predictions (default: black, the predictions
            blue and green).
        label : str, optional
            Put in front of the legend texts (e.g. the sweep's fixed ``tau_r``).
        predictions : bool
            Also draw the median first order (dashed) and second order (dotted).

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        from ..plotting import COLORS

        ax = plt.gca() if ax is None else ax
        colour = COLORS["exact"] if color is None else color
        prefix = f"{label}: " if label else ""
        x = self.values
        lo, hi = self.band()
        ax.fill_between(x, lo, hi, color=colour, alpha=0.18, lw=0)
        ax.plot(x, self.median(), "o-", color=colour, ms=4, lw=1.5,
                label=f"{prefix}exact, median and 10–90 % of {self.size} draws")
        if predictions:
            ax.plot(x, self.median("first_order"), "--", color=COLORS["estimate"] if color is None else color,
                    lw=1.2, label=f"{prefix}1st order (eq. approxc1), median")
            ax.plot(x, self.median("second_order"), ":", color=COLORS["bound"] if color is None else color,
                    lw=1.6, label=f"{prefix}2nd order, median")
        ax.set_xticks(x)
        return ax


@dataclass(frozen=True, repr=False)
class ClaimEvidence:
    """One claim of Proposition 4 on an ensemble: in how many draws it holds.

    Attributes
    ----------
    claim : str
        ``"more pinned nodes"``, ``"smaller tau_r"`` or ``"smaller mean degree, tau_r = <t>"``.
    sweep : str
        The key of its :class:`EnsembleSweep` in :attr:`Prop4Ensembles.sweeps`.
    sign : int
        ``+1``: the claim says the rate rises along the sweep's values; ``-1``: it falls.
    values : ndarray
        The sweep's values.
    paired : float
        The fraction of draws in which the exact rate moves as claimed at every step (the same
        graph and pinned order; along the mean degree, the same nodes and pinned set with links
        added).
    reversed : float
        The fraction of draws in which it moves the other way at every step.
    steps : ndarray
        The paired fraction (as claimed) of each step.
    different_draws : ndarray
        Per step, the fraction of pairs of different draws in which the rate moves as claimed
        (the distributions compared).
    first_order, second_order : float
        The paired fraction of the first- and second-order predictions.
    median : ndarray
        The median exact rate at each value.
    median_change : float
        The median over the draws of :meth:`EnsembleSweep.relative_change` (``> 0``: as claimed).
    """

    claim: str
    sweep: str
    sign: int
    values: np.ndarray
    paired: float
    reversed: float
    steps: np.ndarray
    different_draws: np.ndarray
    first_order: float
    second_order: float
    median: np.ndarray
    median_change: float

    __repr__ = short_repr

    @property
    def verdict(self) -> str:
        """Where the claim holds, paired: ``"every draw"``, ``"most draws"`` (>= 90 %), ``"reversed in every
        draw"``, ``"reversed in most draws"`` (>= 90 % the other way) or ``"mixed"``."""
        if self.paired == 1.0:
            return "every draw"
        if self.reversed == 1.0:
            return "reversed in every draw"
        if self.paired >= 0.9:
            return "most draws"
        if self.reversed >= 0.9:
            return "reversed in most draws"
        return "mixed"


@dataclass(frozen=True, repr=False)
class Prop4Ensembles:
    """Proposition 4's claims on ensembles of random graphs: the result of :func:`prop4_ensembles`.

    Attributes
    ----------
    n, size, seed : int
        Nodes per graph, draws per point, seed of the plan.
    c, tau_p : float
    base : dict
        The base point ``m``, ``tau_r``, ``mean_degree`` (nominal) that the sweeps share.
    sweeps : dict of str -> EnsembleSweep
        ``"m"``, ``"tau_r"`` and ``"mean_degree, tau_r = <t>"`` for each ``t`` of the mean-degree
        sweeps (:func:`prop4_ensembles`' ``degree_tau_r``).
    claims : tuple of ClaimEvidence
        (i) ``"m"``, (ii) ``"tau_r"``, (iii) each mean-degree sweep.
    pin_seed : ndarray of int, shape (size,)
        The pin seed of each draw.
    points, roots : int
        Distinct points of the plan and the certified dominant roots computed (``points * size``).
    """

    n: int
    size: int
    seed: int
    c: float
    tau_p: float
    base: dict
    sweeps: dict
    claims: tuple
    pin_seed: np.ndarray
    points: int
    roots: int

    __repr__ = short_repr

    @property
    def all_certified(self) -> bool:
        """Whether every dominant root of every sweep is certified."""
        return all(bool(s.certified.all()) for s in self.sweeps.values())

    def claim(self, sweep: str) -> ClaimEvidence:
        """The claim measured on sweep ``sweep``."""
        for x in self.claims:
            if x.sweep == sweep:
                return x
        raise ParameterError(f"sweep: expected one of {tuple(self.sweeps)}, got {sweep!r}")

    def table(self) -> str:
        """The claims as a text table: values, median rates, the paired and different-draw fractions."""
        head = ("claim", "values", "median decay rate", "1st order (median)", "paired: as claimed / reversed",
                "different draws", "1st / 2nd order paired")
        rows = []
        for x in self.claims:
            s = self.sweeps[x.sweep]
            rows.append((x.claim, ", ".join(_g(v) for v in s.values), ", ".join(_g(v) for v in x.median),
                         ", ".join(_g(v) for v in s.median("first_order")),
                         f"{_pct(x.paired)} / {_pct(x.reversed)} ({x.verdict})",
                         ", ".join(_pct(f) for f in x.different_draws),
                         f"{_pct(x.first_order)} / {_pct(x.second_order)}"))
        return _format_rows(head, rows)

    def relative_errors(self, what: str = "first_order") -> np.ndarray:
        """``(prediction - rate) / rate`` of every root of the plan, once each (``what``:
        ``"first_order"`` or ``"second_order"``)."""
        if what not in _WHAT[1:]:
            raise ParameterError(f"what: expected 'first_order' or 'second_order', got {what!r}")
        seen = {}
        for s in self.sweeps.values():
            for i, v in enumerate(s.values):
                at = dict(s.fixed, **{s.parameter: float(v)})
                key = (at["m"], at["tau_r"], at["mean_degree"])
                seen[key] = (getattr(s, what)[i] - s.rate[i]) / s.rate[i]
        return np.concatenate([seen[k] for k in sorted(seen)])

    def record(self, prefix: str = "") -> dict:
        """The numbers of a notebook's record: per claim its fractions, per point its median rate.

        Parameters
        ----------
        prefix : str
            Put in front of every key.

        Returns
        -------
        dict
        """
        out = {f"{prefix}n": self.n, f"{prefix}draws per point": self.size, f"{prefix}c": self.c,
               f"{prefix}tau_p": self.tau_p, f"{prefix}certified dominant roots": self.roots,
               f"{prefix}all certified": self.all_certified}
        for x in self.claims:
            key = f"{prefix}{x.claim}"
            out[f"{key}: paired fraction"] = x.paired
            out[f"{key}: different-draw fraction"] = float(np.min(x.different_draws))
            out[f"{key}: 1st-order paired fraction"] = x.first_order
            out[f"{key}: 2nd-order paired fraction"] = x.second_order
            out[f"{key}: median relative change %"] = 100 * x.median_change
        for what, name in (("first_order", "1st"), ("second_order", "2nd")):
            err = np.abs(self.relative_errors(what))
            out[f"{prefix}{name} order: median |relative error|"] = float(np.median(err))
            out[f"{prefix}{name} order: max |relative error|"] = float(err.max())
        for s in self.sweeps.values():          # one entry per distinct point (the base is in every sweep)
            for v, med, first in zip(s.values, s.median(), s.median("first_order")):
                at = dict(s.fixed, **{s.parameter: float(v)})
                point = ", ".join(_label(k, at[k]) for k in ("m", "tau_r", "mean_degree"))
                out[f"{prefix}median decay rate, {point}"] = float(med)
                out[f"{prefix}median 1st order, {point}"] = float(first)
        return out

    def plot(self, sweep: str, ax: object = None, **kw) -> object:
        """Draw sweep ``sweep`` (:meth:`EnsembleSweep.plot`, keywords passed on); returns ``ax``."""
        if sweep not in self.sweeps:
            raise ParameterError(f"sweep: expected one of {tuple(self.sweeps)}, got {sweep!r}")
        return self.sweeps[sweep].plot(ax, **kw)

    def plot_changes(self, ax: object = None) -> object:
        """Each claim's paired relative changes (``> 0``: as claimed): the draws, their median and
        10--90 % range; returns ``ax``."""
        import matplotlib.pyplot as plt

        from ..plotting import COLORS

        ax = plt.gca() if ax is None else ax
        data = [100 * self.sweeps[x.sweep].relative_change(x.sign) for x in self.claims]
        for j, (x, d) in enumerate(zip(self.claims, data), start=1):
            ax.scatter(d, np.full(d.shape, j) + _jitter(d.size, j), s=3, color=COLORS["estimate"], alpha=0.35,
                       lw=0, zorder=2)
            lo, hi = np.quantile(d, BAND)
            ax.plot([lo, hi], [j, j], color=COLORS["exact"], lw=3.0, solid_capstyle="butt", zorder=3)
            ax.plot([np.median(d)], [j], "|", color="white", ms=9, mew=2.0, zorder=4)
        ax.axvline(0.0, color=COLORS["simulation"], lw=1.0)
        ax.set_yticks(range(1, len(self.claims) + 1))
        ax.set_yticklabels([f"{x.claim}\n(as claimed in {_pct(x.paired)})".replace("tau_r", r"$\tau_r$")
                            for x in self.claims], fontsize=7)
        ax.set_ylim(0.4, len(self.claims) + 0.6)
        ax.invert_yaxis()
        ax.set_xscale("symlog", linthresh=1.0)
        lo, hi = min(float(d.min()) for d in data), max(float(d.max()) for d in data)
        ax.set_xlim(min(3.0 * lo, -3.0), max(3.0 * hi, 3.0))     # half a decade beyond the draws
        ax.set_xlabel("paired change of the decay rate, % (> 0: as claimed)")
        return ax


def prop4_ensembles(n: int = 24, *, c: float = FIG_SMALL_C["c"], tau_p: float = FIG_SMALL_C["tau_p"],
                    base: dict | None = None, pinned: Sequence[int] = (2, 7), tau_r: Sequence[float] = (0.0, 0.1),
                    mean_degree: Sequence[float] = (3.4, 8.0), degree_tau_r: Sequence[float] | None = None,
                    size: int = 200, seed: int = 0, executor: Executor | str | None = None) -> Prop4Ensembles:
    """Proposition 4's small-``c`` claims on ``size`` paired draws of ``G(n, d / (n - 1))`` per point.

    The plan: a base point ``(m, tau_r, d)`` and the sweeps through it -- the pinned count ``m``
    along ``pinned``, ``tau_r`` along ``tau_r``, and the nominal mean degree ``d`` along
    ``mean_degree`` at each ``tau_r`` of ``degree_tau_r`` -- the others at the base.  Every draw
    ``k`` is the same at every point (see the module's "Pairing"): nested pinned sets, one
    graph seed (:func:`nested_seeds` of the sparsest mean degree), nested graphs.  Each distinct
    point's ``size`` draws are tasks of plain data (:class:`Draw`), computed by
    :func:`draw_rate` through :func:`pinsym.parallel.map_tasks`: the certified dominant root and
    Proposition 4's coefficients.

    Parameters
    ----------
    n : int
        Nodes per graph, ``>= 3``.
    c : float
        Pinning strength, ``> 0`` (small: Proposition 4's regime; Fig. Fig4_small_c's 0.1).
    tau_p : float
        Pinning delay, ``>= 0``.
    base : dict, optional
        ``{"m": int, "tau_r": float, "mean_degree": float}``; ``"f"`` (a fraction) may stand for
        ``"m"`` (``m = round(f n)``).  Default :data:`DEFAULT_BASE` (Fig. Fig4_small_c's caption).
    pinned : sequence of int
        The pinned counts of sweep (i), increasing, in ``1 .. n``.
    tau_r : sequence of float
        The transmission delays of sweep (ii), increasing, ``>= 0``.
    mean_degree : sequence of float
        The nominal mean degrees ``(n - 1) p`` of the sweeps (iii), increasing, in ``(0, n - 1]``.
    degree_tau_r : sequence of float, optional
        The transmission delays at which the mean degree is swept, one sweep each, increasing,
        ``>= 0`` (default: those of ``tau_r``).  A value outside ``tau_r`` and the base adds
        points of its own.
    size : int
        Draws per point, ``>= 2``.
    seed : int
        Seed of the plan, ``>= 0`` (graph seeds from ``SEED_STRIDE * (size * seed + k)``, pin
        seeds ``size * seed + k``).
    executor : concurrent.futures.Executor, "serial" or "processes", optional
        Where the tasks run (:func:`pinsym.parallel.map_tasks`; default: a process pool when the
        work pays for it).  The tasks are independent and deterministic: the result does not
        depend on it.

    Returns
    -------
    Prop4Ensembles

    Raises
    ------
    ParameterError
        For an argument out of range, a sequence of fewer than two values or not increasing, or
        a mean degree below the connectivity threshold of ``G(n, p)``.

    See Also
    --------
    pinsym.paper.audit.prop4_ensemble : notebook 07's smaller ensemble (12 draws, each mean
        degree its own graphs).
    """
    n = _v.integer("n", n, minimum=3)
    c = _v.real("c", c, minimum=0.0, strict=True)
    tau_p = _v.real("tau_p", tau_p, minimum=0.0)
    size = _v.integer("size", size, minimum=2)
    seed = _v.integer("seed", seed, minimum=0)
    ms = [_v.integer("pinned", x, minimum=1) for x in _increasing("pinned", pinned)]
    if ms[-1] > n:
        raise ParameterError(f"pinned: at most n = {n} nodes, got {ms[-1]}")
    taus = [_v.real("tau_r", x, minimum=0.0) for x in _increasing("tau_r", tau_r)]
    if degree_tau_r is None:
        degree_taus = list(taus)
    else:
        degree_taus = [_v.real("degree_tau_r", x, minimum=0.0)
                       for x in _increasing("degree_tau_r", degree_tau_r, at_least=1)]
    degrees = [float(x) for x in _increasing("mean_degree", mean_degree)]
    for d in degrees:
        _degree_to_p("mean_degree", d, n)
    b = _base(base, n)
    d_min = min(degrees + [b["mean_degree"]])
    graph_seeds = nested_seeds(n, d_min, size, seed)
    pin_seeds = [size * seed + k for k in range(size)]

    def row(m=b["m"], t=b["tau_r"], d=b["mean_degree"]):
        p = float(d) / (n - 1)
        return [Draw(n, p, g, q, int(m), c, float(t), tau_p) for g, q in zip(graph_seeds, pin_seeds)]

    plan = {"m": ("m", ms, [row(m=m) for m in ms], {"tau_r": b["tau_r"], "mean_degree": b["mean_degree"]}),
            "tau_r": ("tau_r", taus, [row(t=t) for t in taus], {"m": b["m"], "mean_degree": b["mean_degree"]})}
    for t in degree_taus:
        plan[f"mean_degree, tau_r = {t:g}"] = ("mean_degree", degrees, [row(t=t, d=d) for d in degrees],
                                              {"m": b["m"], "tau_r": t})
    unique = list(dict.fromkeys(task for _par, _vals, rows, _fix in plan.values() for r in rows for task in r))
    got = dict(zip(unique, map_tasks(draw_rate, unique, executor)))
    sweeps, claims = {}, []
    for name, (parameter, values, rows, fixed) in plan.items():
        res = [[DrawRate(*got[task]) for task in r] for r in rows]
        arr = lambda f, dtype=float: np.array([[getattr(x, f) for x in r] for r in res], dtype=dtype)  # noqa: E731
        l1, l2 = arr("lambda1"), arr("lambda2")
        s = EnsembleSweep(name=name, parameter=parameter, values=np.array(values, dtype=float), fixed=dict(fixed),
                          rate=-arr("re"), imag=arr("im"), certified=arr("certified", bool),
                          mean_degree=arr("mean_degree"), first_order=-l1 * c, second_order=-(l1 * c + l2 * c * c),
                          graph_seed=arr("graph_seed", np.int64))
        sweeps[name] = s
        text, sign = _CLAIMS[parameter]
        if parameter == "mean_degree":
            text = f"{text}, tau_r = {fixed['tau_r']:g}"
        claims.append(ClaimEvidence(
            claim=text, sweep=name, sign=sign, values=s.values, paired=s.paired_fraction(sign),
            reversed=s.paired_fraction(-sign),
            steps=s.step_fractions(sign), different_draws=s.different_draws(sign),
            first_order=s.paired_fraction(sign, "first_order"), second_order=s.paired_fraction(sign, "second_order"),
            median=s.median(), median_change=float(np.median(s.relative_change(sign)))))
    return Prop4Ensembles(n=n, size=size, seed=seed, c=c, tau_p=tau_p, base=b, sweeps=sweeps, claims=tuple(claims),
                          pin_seed=np.array(pin_seeds, dtype=np.int64), points=len(unique) // size,
                          roots=len(unique))


# =============================================================================== helpers
def _sign(sign):
    if sign not in (1, -1) or isinstance(sign, bool):
        raise ParameterError(f"sign: expected +1 or -1, got {sign!r}")
    return int(sign)


def _moves(a, b, sign):
    """Whether ``b`` differs from ``a`` with ``sign`` by more than :data:`TIE_RTOL` relative."""
    return _sign(sign) * (b - a) > TIE_RTOL * np.maximum(np.abs(a), np.abs(b))


def _degree_to_p(name, d, n):
    d = _v.real(name, d, minimum=0.0, strict=True)
    if d > n - 1:
        raise ParameterError(f"{name}: a mean degree of G({n}, p) is at most n - 1 = {n - 1}, got {d!r}")
    return d / (n - 1)


def _increasing(name, values, at_least=2):
    if isinstance(values, (str, bytes)):
        raise ParameterError(f"{name}: expected a sequence of numbers, got {values!r}")
    try:
        values = list(values)
    except TypeError:
        raise ParameterError(f"{name}: expected a sequence of numbers, got {type(values).__name__}") from None
    for x in values:
        _v.real(name, x)
    if len(values) < at_least or any(b <= a for a, b in zip(values, values[1:])):
        what = "at least two increasing values" if at_least == 2 else "increasing values (at least one)"
        raise ParameterError(f"{name}: expected {what}, got {values!r}")
    return values


def _base(base, n):
    """The base point as ``{"m", "tau_r", "mean_degree"}``, checked."""
    if not isinstance(base, (dict, type(None))):
        raise ParameterError(f"base: expected a dict with m (or f), tau_r and mean_degree, got {base!r}")
    b = dict(DEFAULT_BASE if base is None else base)
    unknown = set(b) - {"m", "f", "tau_r", "mean_degree"}
    if unknown or ("m" in b) == ("f" in b) or not {"tau_r", "mean_degree"} <= set(b):
        raise ParameterError(f"base: expected the keys m (or f), tau_r and mean_degree, got {sorted(b)}")
    if "f" in b:
        f = _v.real("base", b.pop("f"), minimum=0.0, strict=True)
        if f > 1:
            raise ParameterError(f"base: the pinned fraction f must be in (0, 1], got {f!r}")
        b["m"] = max(1, int(round(f * n)))
    m = _v.integer("base", b["m"], minimum=1)
    if m > n:
        raise ParameterError(f"base: m must be at most n = {n}, got {m}")
    _degree_to_p("base", b["mean_degree"], n)
    return {"m": m, "tau_r": _v.real("base", b["tau_r"], minimum=0.0), "mean_degree": float(b["mean_degree"])}


def _jitter(k, j):
    """Deterministic vertical jitter of the points of row ``j``."""
    return np.random.default_rng(j).uniform(-0.18, 0.18, k)


def _label(parameter, value):
    name = {"mean_degree": "mean degree", "m": "m", "tau_r": "tau_r"}[parameter]
    return f"{name} = {_g(value)}"


def _g(x):
    x = float(x)
    return "-" if math.isnan(x) else f"{x:.6g}"


def _pct(x):
    return f"{100 * float(x):.4g} %"


def _format_rows(head, rows):
    widths = [max(len(str(h)), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(head)]
    line = lambda cells: " | ".join(f"{c:<{w}}" for c, w in zip(cells, widths)).rstrip()  # noqa: E731
    return "\n".join([line(head)] + [line(r) for r in rows])
