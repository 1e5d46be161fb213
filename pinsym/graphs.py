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

import os

import networkx as nx
import numpy as np

from . import _validate as _v
from .errors import GraphFormatError, ParameterError

__all__ = ["connected_gnp", "pin_every", "pin_random", "builtin_graph", "read_edgelist", "BUILTIN_GRAPHS"]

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


def connected_gnp(n: int, p: float, seed: int = 0, max_tries: int = 100_000) -> tuple[nx.Graph, int]:
    """A connected Erdos-Renyi graph ``G(n, p)``: the first draw, over seeds ``seed, seed + 1, ...``,
    that is connected.

    The paper's networks (E-R, n = 100, p = 0.03) are disconnected for most seeds, and an
    unpinned isolated node violates hypothesis (H); drawing connected instances this way
    keeps the distribution of G(n, p) conditioned on connectivity, and the returned seed
    reproduces the instance with ``nx.gnp_random_graph(n, p, seed=seed)``.

    Below the connectivity threshold this would take astronomically many draws, so the call
    refuses at once when the expected number of draws exceeds ``max_tries``: the number of
    isolated nodes of ``G(n, p)`` is close to Poisson with mean ``mu = n (1 - p)^(n - 1)``, so a
    draw is connected with probability about ``e^-mu`` and takes about ``e^mu`` draws (``mu = 4.9``
    and about 130 draws for the paper's ``G(100, 0.03)``; ``mu = 36.6``, ``10^16`` draws, for
    ``G(2000, 0.002)``).  The error names the smallest ``p`` that needs about 100 draws.

    Parameters
    ----------
    n : int
        Number of nodes, ``>= 1``.
    p : float
        Linking probability in ``[0, 1]``.
    seed : int
        First seed tried.
    max_tries : int
        Draws allowed.

    Returns
    -------
    (networkx.Graph, int)
        The graph and the seed that drew it.

    Raises
    ------
    ParameterError
        For ``n`` or ``p`` out of range, when ``e^mu > max_tries`` (refused before any draw),
        or when ``max_tries`` draws were all disconnected.
    """
    import math

    n = _v.integer("n", n, minimum=1)
    p = _v.real("p", p, minimum=0.0)
    max_tries = _v.integer("max_tries", max_tries, minimum=1)
    if p > 1.0:
        raise ParameterError(f"p: expected a probability in [0, 1], got {p!r}")
    mu = n * (1.0 - p) ** (n - 1) if n > 1 else 0.0
    if n > 1 and (p == 0.0 or mu > math.log(max_tries)):
        p100 = 1.0 - (math.log(100.0) / n) ** (1.0 / (n - 1))
        draws = "never connected" if p == 0.0 else f"about e^{mu:.1f} = {math.exp(min(mu, 700.0)):.2g} draws"
        raise ParameterError(
            f"p: G({n}, {p!r}) is below the connectivity threshold: it has on average mu = n (1 - p)^(n - 1) "
            f"= {mu:.3g} isolated nodes, so a connected draw takes {draws}, more than max_tries = "
            f"{max_tries}; p >= {p100:.3g} needs about 100 (or take the largest component of "
            f"nx.gnp_random_graph({n}, {p!r}, seed))")
    for s in range(int(seed), int(seed) + max_tries):
        G = nx.gnp_random_graph(int(n), float(p), seed=s)
        if nx.is_connected(G):
            return G, s
    raise ParameterError(f"p: no connected G({n}, {p}) in {max_tries} draws from seed {seed}; p is too small")


def pin_every(n: int, step: int, offset: int = 0) -> list[int]:
    """Every ``step``-th node, starting at ``offset``: ``[offset, offset + step, ...]``.

    Parameters
    ----------
    n : int
        Number of nodes, ``>= 0``.
    step : int
        Spacing, ``>= 1``.
    offset : int
        First node, ``>= 0``.

    Returns
    -------
    list of int

    Raises
    ------
    ParameterError
        If an argument is not an integer in its range.
    """
    step = _v.integer("step", step, minimum=1)
    return list(range(_v.integer("offset", offset, minimum=0), _v.integer("n", n, minimum=0), step))


def pin_random(n: int, fraction: float, seed: int | np.random.Generator = 0) -> list[int]:
    """``round(fraction * n)`` distinct nodes drawn uniformly with ``numpy.random.default_rng(seed)``, sorted.

    Parameters
    ----------
    n : int
        Number of nodes, ``>= 0``.
    fraction : float
        Fraction of the nodes to pin, in ``[0, 1]``.
    seed : int or numpy.random.Generator
        Seed of the draw.

    Returns
    -------
    list of int

    Raises
    ------
    ParameterError
        If ``n`` is not an integer ``>= 0`` or ``fraction`` is outside ``[0, 1]``.
    """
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


def read_edgelist(path: str | os.PathLike, *, directed: bool = False, delimiter: str | None = None,
                  weight: str | None = "weight", duplicates: str = "sum") -> nx.Graph:
    """Read a weighted edge list: one edge per line, ``u v [w] [{data}]``.

    Parameters
    ----------
    path : str or path-like
        The file.  ``#`` starts a comment; blank lines are skipped.  Each other line is two node
        labels, optionally a weight (a finite number ``>= 0``; default 1) and optionally the
        attribute dictionary that :func:`networkx.write_edgelist` writes (``{'weight': 2.0}``;
        its ``weight`` entry is the weight).
    directed : bool
        Read ``u v`` as the link ``u -> v`` (``v`` receives from ``u``); default: undirected.
    delimiter : str or None
        Separator of the fields; ``None`` (default): runs of whitespace.  Labels containing
        spaces need another delimiter (``"\\t"``, ``","``, ``";"``), as in
        ``nx.write_edgelist(G, path, delimiter="\\t")``.
    weight : str or None
        Name of the weight attribute in a data dictionary (and the attribute set on the edges);
        ``None``: every edge has weight 1 and a weight field is an error.
    duplicates : {"sum", "error"}
        An edge listed on several lines (for an undirected list, ``u v`` and ``v u`` too): add
        the weights (default; the rule for multigraphs in
        :meth:`~pinsym.model.PinnedNetwork.from_graph`), or refuse.  Summed duplicates are
        listed in ``G.graph["duplicate_edges"]`` as ``(u, v, [line numbers])``, and
        ``G.graph["reversed_duplicates"]`` counts those listed both ways (``u v`` and ``v u``:
        often a directed list read as undirected).

    Returns
    -------
    networkx.Graph or networkx.DiGraph
        Labels are strings, or integers when every label is an integer; nodes in order of first
        appearance; edge attribute ``weight`` (or ``"weight"`` when ``weight`` is ``None``).

    Raises
    ------
    GraphFormatError
        For a line that is not an edge (its file, line number and content are named), a weight
        that is not a finite number ``>= 0``, a self-loop, a file without edges, or (with
        ``duplicates="error"``) a duplicate edge.

    Examples
    --------
    >>> import tempfile, os
    >>> f = tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False)
    >>> _ = f.write("0 1\\n1 2 2.5\\n# a comment\\n2 1 0.5\\n"); f.close()
    >>> G = read_edgelist(f.name)
    >>> sorted(G.edges(data="weight")), G.graph["duplicate_edges"]
    ([(0, 1, 1.0), (1, 2, 3.0)], [(1, 2, [2, 4])])
    >>> os.unlink(f.name)
    """
    import ast
    import math

    if duplicates not in ("sum", "error"):
        raise ParameterError(f"duplicates: expected 'sum' or 'error', got {duplicates!r}")
    if delimiter is not None and (not isinstance(delimiter, str) or delimiter == ""):
        raise ParameterError(f"delimiter: expected a non-empty string or None, got {delimiter!r}")
    name = str(path)
    try:
        text = open(path, encoding="utf-8").read()
    except UnicodeDecodeError as exc:
        raise GraphFormatError(f"graph: {name!r} is not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    attr = weight or "weight"
    where = "a tab" if delimiter == "\t" else (f"{delimiter!r}" if delimiter else "whitespace")

    def bad(lineno, line, why):
        return GraphFormatError(f"graph: {name}, line {lineno}: {why}: {line.strip()!r}")

    edges = {}  # key -> [u, v, weight, [lines]]
    order = []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        data = None
        if line.endswith("}") and "{" in line:
            head, brace = line[:line.index("{")], line[line.index("{"):]
            try:
                data = ast.literal_eval(brace)
            except (ValueError, SyntaxError):
                raise bad(lineno, raw, "cannot read the attribute dictionary") from None
            if not isinstance(data, dict):
                raise bad(lineno, raw, "cannot read the attribute dictionary")
            line = head.rstrip()
            if delimiter is not None and delimiter.strip() and line.endswith(delimiter):
                line = line[: -len(delimiter)]
        fields = [t.strip() for t in (line.split(delimiter) if delimiter is not None else line.split())]
        if any(t == "" for t in fields):
            raise bad(lineno, raw, f"an empty field (fields separated by {where})")
        if len(fields) < 2:
            raise bad(lineno, raw, f"expected two node labels and an optional weight separated by {where}, "
                                   f"got {len(fields)} field")
        if len(fields) > 3 or (len(fields) == 3 and data is not None):
            raise bad(lineno, raw, f"expected two node labels and an optional weight separated by {where}, got "
                                   f"{len(fields)} fields (labels with spaces need another --delimiter)")
        u, v = fields[0], fields[1]
        w = 1.0
        if len(fields) == 3:
            if weight is None:
                raise bad(lineno, raw, "a weight field, but weights are not read (weight=None)")
            try:
                w = float(fields[2])
            except ValueError:
                raise bad(lineno, raw, f"the weight {fields[2]!r} is not a number "
                                       "(labels with spaces need another --delimiter)") from None
        elif data is not None and weight is not None and attr in data:
            w = data[attr]
            if isinstance(w, bool) or not isinstance(w, (int, float)):
                raise bad(lineno, raw, f"the weight {w!r} is not a real number")
            w = float(w)
        if not math.isfinite(w) or w < 0:
            raise bad(lineno, raw, f"edge {u} - {v}: the weight must be a finite number >= 0, got {w!r}")
        if u == v:
            raise bad(lineno, raw, f"a self-loop at node {u!r} (a Laplacian has none)")
        key = (u, v) if directed else tuple(sorted((u, v)))
        if key in edges:
            e = edges[key]
            flipped = (u, v) != (e[0], e[1])
            if duplicates == "error":
                raise bad(lineno, raw, f"edge {u} - {v} is already listed on line {e[3][0]}"
                          + (" as its reverse (in an undirected list u v and v u are one edge; "
                             "--directed reads u v as the link u -> v)" if flipped else ""))
            e[2] += w
            e[3].append(lineno)
            e[4] = e[4] or flipped
        else:
            edges[key] = [u, v, w, [lineno], False]
            order.append(key)
    if not edges:
        raise GraphFormatError(f"graph: {name!r} lists no edge")
    labels = []
    seen = set()
    for key in order:
        for x in edges[key][:2]:
            if x not in seen:
                seen.add(x)
                labels.append(x)
    try:
        as_int = {x: int(x) for x in labels}
        if len(set(as_int.values())) != len(labels) or any(str(i) != x for x, i in as_int.items()):
            raise ValueError
    except ValueError:
        as_int = {x: x for x in labels}
    G = nx.DiGraph() if directed else nx.Graph()
    G.add_nodes_from(as_int[x] for x in labels)
    for key in order:
        u, v, w, _lines, _flipped = edges[key]
        G.add_edge(as_int[u], as_int[v], **{attr: w})
    G.graph["duplicate_edges"] = [(as_int[edges[k][0]], as_int[edges[k][1]], edges[k][3])
                                  for k in order if len(edges[k][3]) > 1]
    G.graph["reversed_duplicates"] = sum(1 for k in order if edges[k][4])
    return G
