"""The paper's network: one constructor for every notebook, panel and test that draws it.

=============================  ==============================================================
:func:`network`                the first connected draw of E-R ``G(n, p)`` from a seed, with a
                               random fraction ``f`` (or a given set) of nodes pinned;
                               default the paper's ``n = 100``, ``p = 0.03``, ``f = 0.3``
:func:`edge_probability`       ``p`` from ``p`` or from a mean degree ``d``: ``p = d / (n - 1)``
=============================  ==============================================================

The paper draws its network of Sections IV and V from ``G(100, 0.03)`` and does not give the
instance; pinsym's instance is the first connected draw from seed 0 on
(:func:`pinsym.connected_gnp`), which is seed 44, with realised mean degree 3.24.  Fig. 4's
caption quotes a mean degree of 3.4 for the paper's own instance
(:data:`pinsym.paper.ER_NETWORK`); a panel that varies the mean degree ``d`` draws
``G(n, d / (n - 1))`` from the same seed.

Examples
--------
>>> net, seed = network()
>>> net.n, net.m, seed, round(float(net.degrees.mean()), 2)
(100, 30, 44, 3.24)
"""

from __future__ import annotations



from .. import _validate as _v
from ..errors import ParameterError
from ..graphs import connected_gnp, pin_random
from ..model import PinnedNetwork
from . import ER_NETWORK, FIG_SMALL_C

__all__ = ["network", "edge_probability"]


def network(n=ER_NETWORK["n"], p=None, *, mean_degree=None, f=None, pinned=None, c=FIG_SMALL_C["c"],
            tau_r=FIG_SMALL_C["tau_r"], tau_p=FIG_SMALL_C["tau_p"], graph_seed=0, pin_seed=0):
    """The paper's network: the first connected draw of E-R ``G(n, p)`` from ``graph_seed`` on.

    With the defaults this is the network of Sections IV and V as the paper's text states
    it: ``n = 100`` nodes, linking probability ``p = 0.03``, the first connected draw from
    seed 0 (seed 44; realised mean degree ``2 |E| / n = 3.24``, above the nominal
    ``p (n - 1) = 2.97`` because the draw is conditioned on connectivity), 30 % of the nodes
    pinned, ``c = tau_r = tau_p = 0.1`` (the fixed values of Fig. Fig4_small_c).

    Parameters
    ----------
    n : int
        Number of nodes, ``>= 2`` (default ``ER_NETWORK["n"] = 100``).
    p : float, optional
        Linking probability in ``[0, 1]`` (default ``ER_NETWORK["p"] = 0.03``).
    mean_degree : float, optional
        Instead of ``p``: the nominal mean degree ``d`` in ``[0, n - 1]``, ``p = d / (n - 1)``.
    f : float, optional
        Fraction of nodes pinned, drawn by :func:`pinsym.pin_random` ``(n, f, seed=pin_seed)``
        (default ``FIG_SMALL_C["f"] = 0.3``; ``round(f n)`` nodes).
    pinned : sequence of int, optional
        Instead of ``f``: the pinned nodes (e.g. ``[0]``, the first node, in Fig. single_region).
    c, tau_r, tau_p : float
        Pinning strength, transmission and pinning delays (default 0.1 each).
    graph_seed, pin_seed : int
        Seed from which the connected draw is searched, and seed of the pinned set.

    Returns
    -------
    (PinnedNetwork, int)
        The network (nodes ``0 .. n - 1`` in order) and the seed that drew the graph.

    Raises
    ------
    ParameterError
        If both ``p`` and ``mean_degree`` or both ``f`` and ``pinned`` are given, for ``p``
        outside ``[0, 1]``, ``mean_degree`` outside ``[0, n - 1]``, ``n < 2``, a negative
        seed, and as :class:`pinsym.PinnedNetwork` raises.

    See Also
    --------
    pinsym.connected_gnp : the draw.
    pinsym.paper.small_c_panel, pinsym.paper.large_c_panel : the Section V panels on it.

    Examples
    --------
    >>> import pinsym as ps
    >>> G, seed = ps.connected_gnp(100, 0.03, seed=0)
    >>> net, s = network(pinned=[0], c=4.48, tau_r=0.0, tau_p=0.0)   # Fig. single_region
    >>> s == seed, bool((net.L == ps.PinnedNetwork.from_graph(G).L).all()), net.pinned
    (True, True, (0,))
    >>> net, s = network(mean_degree=3.4)                # G(100, 3.4 / 99): another instance
    >>> s, round(float(net.degrees.mean()), 2)
    (44, 3.6)
    """
    n = _v.integer("n", n, minimum=2)
    prob = edge_probability(n, p, mean_degree)
    if f is not None and pinned is not None:
        raise ParameterError(f"pinned: give either f or pinned, not both (got f={f!r}, pinned={pinned!r})")
    G, seed = connected_gnp(n, prob, seed=_v.integer("graph_seed", graph_seed, minimum=0))
    if pinned is None:
        pinned = pin_random(n, _v.real("f", minimum=0, value=FIG_SMALL_C["f"] if f is None else f), seed=_v.integer("pin_seed", pin_seed, minimum=0))
    return PinnedNetwork.from_graph(G, pinned=pinned, c=c, tau_r=tau_r, tau_p=tau_p,
                                    nodelist=range(n)), seed


def edge_probability(n, p=None, mean_degree=None):
    """The linking probability of ``G(n, p)``: ``p``, or ``mean_degree / (n - 1)``.

    Parameters
    ----------
    n : int
        Number of nodes, ``>= 2``.
    p : float, optional
        A probability in ``[0, 1]``.
    mean_degree : float, optional
        A nominal mean degree in ``[0, n - 1]``.  Neither given: ``ER_NETWORK["p"]``.

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        If both are given or one is out of range.

    Examples
    --------
    >>> edge_probability(100), edge_probability(100, mean_degree=3.4) == 3.4 / 99
    (0.03, True)
    """
    n = _v.integer("n", n, minimum=2)
    if p is not None and mean_degree is not None:
        raise ParameterError(f"mean_degree: give either p or mean_degree, not both "
                             f"(got p={p!r}, mean_degree={mean_degree!r})")
    if mean_degree is not None:
        d = _v.real("mean_degree", minimum=0, value=mean_degree)
        if d > n - 1:
            raise ParameterError(f"mean_degree: expected a value in [0, n - 1] = [0, {n - 1}], got {mean_degree!r}")
        return d / (n - 1)
    prob = _v.real("p", minimum=0, value=ER_NETWORK["p"] if p is None else p)
    if prob > 1:
        raise ParameterError(f"p: expected a probability in [0, 1], got {p!r}")
    return prob
