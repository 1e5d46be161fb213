"""Networks used by the paper and by the command line, and pinning-set helpers.

Every random draw takes an explicit seed, so every network here is reproducible.

Examples
--------
>>> G, seed = connected_gnp(100, 0.03, seed=0)
>>> nx.is_connected(G), G.number_of_nodes(), seed
(True, 100, 44)
>>> pin_every(10, 5)
[0, 5]
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from . import _validate as _v
from .errors import ParameterError

__all__ = ["connected_gnp", "pin_every", "pin_random", "builtin_graph", "BUILTIN_GRAPHS"]

#: Names accepted by :func:`builtin_graph` (and ``pinsym analyze --graph``).
BUILTIN_GRAPHS = {
    "ring:N": "cycle on N nodes",
    "path:N": "path on N nodes",
    "star:N": "star with hub 0 and N leaves",
    "complete:N": "complete graph on N nodes",
    "grid:RxC": "R x C grid, nodes numbered row by row",
    "karate": "Zachary's karate club (34 nodes, weighted)",
    "er:N:p:seed": "connected Erdos-Renyi G(N, p): the first seed >= `seed` whose draw is connected",
}


def connected_gnp(n, p, seed=0, max_tries=100_000):
    """A connected Erdos-Renyi graph ``G(n, p)``: the first draw, over seeds ``seed, seed + 1, ...``,
    that is connected.

    The paper's networks (E-R, n = 100, p = 0.03) are disconnected for most seeds, and an
    unpinned isolated node violates hypothesis (H); drawing connected instances this way
    keeps the distribution of G(n, p) conditioned on connectivity, and the returned seed
    reproduces the instance with ``nx.gnp_random_graph(n, p, seed=seed)``.

    Returns
    -------
    (networkx.Graph, int)
        The graph and the seed that drew it.
    """
    n = _v.integer("n", n, minimum=1)
    p = _v.real("p", p, minimum=0.0)
    if p > 1.0:
        raise ParameterError(f"p: expected a probability in [0, 1], got {p!r}")
    for s in range(int(seed), int(seed) + max_tries):
        G = nx.gnp_random_graph(int(n), float(p), seed=s)
        if nx.is_connected(G):
            return G, s
    raise ParameterError(f"p: no connected G({n}, {p}) in {max_tries} draws from seed {seed}; p is too small")


def pin_every(n, step, offset=0):
    """Every ``step``-th node, starting at ``offset``: ``[offset, offset + step, ...]``."""
    step = _v.integer("step", step, minimum=1)
    return list(range(_v.integer("offset", offset, minimum=0), _v.integer("n", n, minimum=0), step))


def pin_random(n, fraction, seed=0):
    """``round(fraction * n)`` distinct nodes drawn uniformly with ``numpy.random.default_rng(seed)``, sorted."""
    n = _v.integer("n", n, minimum=0)
    if not 0.0 <= _v.real("fraction", fraction) <= 1.0:
        raise ParameterError(f"fraction: expected a number in [0, 1], got {fraction!r}")
    m = int(round(float(fraction) * n))
    rng = np.random.default_rng(seed)
    return sorted(int(i) for i in rng.choice(n, size=m, replace=False))


def builtin_graph(spec):
    """Build a graph from a name of :data:`BUILTIN_GRAPHS`, e.g. ``"ring:20"`` or ``"er:100:0.03:0"``.

    >>> builtin_graph("star:3").number_of_edges()
    3
    """
    parts = str(spec).split(":")
    name, args = parts[0].lower(), parts[1:]

    def integer(s, what):
        try:
            v = int(s)
        except ValueError:
            raise ParameterError(f"graph: {what} must be an integer in {spec!r}") from None
        if v < 1:
            raise ParameterError(f"graph: {what} must be >= 1 in {spec!r}")
        return v

    try:
        if name in ("ring", "cycle") and len(args) == 1:
            return nx.cycle_graph(integer(args[0], "N"))
        if name == "path" and len(args) == 1:
            return nx.path_graph(integer(args[0], "N"))
        if name == "star" and len(args) == 1:
            return nx.star_graph(integer(args[0], "N"))
        if name == "complete" and len(args) == 1:
            return nx.complete_graph(integer(args[0], "N"))
        if name == "grid" and len(args) == 1 and "x" in args[0]:
            r, c = args[0].split("x", 1)
            G = nx.grid_2d_graph(integer(r, "R"), integer(c, "C"))
            return nx.convert_node_labels_to_integers(G, ordering="sorted")
        if name == "karate" and not args:
            return nx.karate_club_graph()
        if name == "er" and len(args) == 3:
            p = float(args[1])
            return connected_gnp(integer(args[0], "N"), p, seed=int(args[2]))[0]
    except ValueError as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f"graph: cannot read {spec!r} ({exc})") from None
    raise ParameterError(f"graph: unknown built-in {spec!r}; known: {', '.join(BUILTIN_GRAPHS)}")
