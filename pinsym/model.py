"""The pinned network with transmission and pinning delays.

The model is eq. (pintransdelayM) of the paper,

    y'(t) = -K y(t) + A y(t - tau_r) - c D y(t - tau_p),

with ``L = K - A`` a (weighted, possibly directed) Laplacian: ``L_ij < 0`` for a
link from node ``j`` to node ``i`` and ``L_ii = -sum_{j != i} L_ij``; ``D`` is the
0/1 diagonal matrix of pinned nodes and ``c >= 0`` the pinning strength.

:class:`PinnedNetwork` validates and holds these parameters.  It is immutable:
:meth:`PinnedNetwork.replace` returns a modified copy.  A dense ``L`` stays a
read-only :class:`numpy.ndarray`; a :mod:`scipy.sparse` ``L`` stays sparse (CSR).

Examples
--------
>>> import networkx as nx
>>> from pinsym.model import PinnedNetwork
>>> net = PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0], c=1.0, tau_r=0.1, tau_p=0.2)
>>> net.n, net.pinned, net.degrees.tolist()
(4, (0,), [1.0, 2.0, 2.0, 1.0])
>>> net.satisfies_H()
True
>>> net.replace(c=2.5).c
2.5
"""

from __future__ import annotations

import numbers
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from typing import TYPE_CHECKING

from . import _validate as _v
from .errors import HypothesisViolation, LaplacianError, ParameterError, PinnedSetError

__all__ = ["PinnedNetwork", "LAPLACIAN_RTOL"]

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    import networkx as nx
    from numpy.typing import ArrayLike

#: Relative tolerance for the zero row sums of a Laplacian: a row may sum to at most
#: ``LAPLACIAN_RTOL * max(1, max_i |L_ii|)`` in absolute value (rounding of weights
#: that were added up in floating point stays far below it).
LAPLACIAN_RTOL = 1e-9

_FIELDS = ("L", "pinned", "c", "tau_r", "tau_p")


class PinnedNetwork:
    """A network of agents pinned at the nodes ``pinned``, with delays ``tau_r`` and ``tau_p``.

    Parameters
    ----------
    L : array_like or scipy.sparse matrix, shape (n, n)
        Laplacian: real, finite, off-diagonal entries ``<= 0``, rows summing to zero
        (within :data:`LAPLACIAN_RTOL`).  ``L_ij != 0`` means a link from ``j`` to ``i``.
    pinned : iterable of int
        Indices (0-based) of the pinned nodes, the set ``D`` of the paper.  No duplicates.
    c : float
        Pinning strength, ``c >= 0``.
    tau_r, tau_p : float
        Transmission and pinning delays, ``>= 0``.
    nodes : sequence, optional
        Labels of the nodes, in index order (:meth:`from_graph` sets the graph's labels);
        results and messages speak of nodes by these labels where they can.

    Raises
    ------
    LaplacianError
        If ``L`` is empty, not square, complex, not finite or not a Laplacian.
    PinnedSetError
        If ``pinned`` holds a non-integer, a duplicate or an index outside ``0..n-1``.
    ParameterError
        If ``c``, ``tau_r`` or ``tau_p`` is not a finite, non-negative real number.

    Notes
    -----
    The characteristic matrix of the model is
    ``Delta(lam) = lam I + K - A exp(-lam tau_r) + c D exp(-lam tau_p)``, eq.
    (chpintransdelay) of [1]_; see :func:`pinsym.spectrum.characteristic_matrix`.

    References
    ----------
    .. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
       transmission and pinning delays", IEEE Trans. Automat. Control.
    """

    __slots__ = ("_L", "_pinned", "_c", "_tau_r", "_tau_p", "_nodes", "__dict__")

    def __init__(self, L: ArrayLike | sp.spmatrix, pinned: Iterable[int] = (), c: float = 1.0,
                 tau_r: float = 0.0, tau_p: float = 0.0, *, nodes: Sequence | None = None) -> None:
        L = _validate_laplacian(L)
        n = L.shape[0]
        object.__setattr__(self, "_L", L)
        object.__setattr__(self, "_pinned", _validate_pinned(pinned, n))
        object.__setattr__(self, "_c", _v.real("c", c, minimum=0))
        object.__setattr__(self, "_tau_r", _v.real("tau_r", tau_r, minimum=0))
        object.__setattr__(self, "_tau_p", _v.real("tau_p", tau_p, minimum=0))
        if nodes is not None:
            nodes = tuple(nodes)
            if len(nodes) != n:
                raise ParameterError(f"nodes: expected {n} labels, got {len(nodes)}")
        object.__setattr__(self, "_nodes", nodes)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_graph(cls, G: nx.Graph, pinned: Iterable = (), c: float = 1.0, tau_r: float = 0.0,
                   tau_p: float = 0.0, *, weight: str | None = "weight", nodelist: Sequence | None = None,
                   sparse: bool | None = None) -> PinnedNetwork:
        """Build the network of a networkx ``Graph`` or ``DiGraph``.

        Parameters
        ----------
        G : networkx.Graph or networkx.DiGraph
            An edge ``u -> v`` of a DiGraph means that ``v`` receives from ``u``
            (``L_vu = -w``).  Self-loops do not enter a Laplacian and are ignored;
            parallel edges of a multigraph add up.
        pinned : iterable
            Node *labels* of ``G`` to pin.
        c, tau_r, tau_p : float
            As in :class:`PinnedNetwork`.
        weight : str or None
            Edge attribute holding the (non-negative) weight; ``None`` gives weight 1.
            Edges without the attribute have weight 1.
        nodelist : sequence, optional
            Order of the nodes (default ``list(G)``); index ``i`` of the network is
            ``nodelist[i]``.
        sparse : bool, optional
            Keep ``L`` as scipy.sparse CSR; default: sparse when ``n > 1000``.

        Returns
        -------
        PinnedNetwork
            With ``nodes`` the labels of ``G`` (in ``nodelist`` order).

        Raises
        ------
        ParameterError
            If ``G`` is not a networkx graph, ``nodelist`` is invalid, or ``c``, ``tau_r``,
            ``tau_p`` are invalid.
        LaplacianError
            If the graph has no nodes, or a weight is not a finite real number ``>= 0`` (the
            edge is named).
        PinnedSetError
            If a pinned label is not a node of ``G`` or is listed twice.

        Examples
        --------
        >>> import networkx as nx
        >>> D = nx.DiGraph([(0, 1), (1, 2)])          # 0 -> 1 -> 2
        >>> PinnedNetwork.from_graph(D, pinned=[0]).L.tolist()
        [[0.0, 0.0, 0.0], [-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]]
        """
        import networkx as nx

        if not isinstance(G, nx.Graph):
            raise ParameterError(f"G: expected a networkx Graph or DiGraph, got {type(G).__name__}")
        nodes = list(G) if nodelist is None else list(nodelist)
        if len(nodes) == 0:
            raise LaplacianError("G: the graph has no nodes")
        index = {u: i for i, u in enumerate(nodes)}
        if len(index) != len(nodes):
            seen = set()
            dup = next(u for u in nodes if u in seen or seen.add(u))
            raise ParameterError(f"nodelist: node {dup!r} is listed more than once")
        if weight is not None:
            _check_weights(G, weight)
        try:
            W = nx.to_scipy_sparse_array(G, nodelist=nodes, weight=weight, format="csr", dtype=float)
        except nx.NetworkXError as exc:
            raise ParameterError(f"nodelist: {exc}") from None
        W = sp.csr_matrix(W)
        W.setdiag(0.0)
        W.eliminate_zeros()
        Ain = W.T.tocsr() if G.is_directed() else W  # A[v, u] = weight of u -> v
        Lmat = sp.diags(np.asarray(Ain.sum(axis=1)).ravel()) - Ain
        n = len(nodes)
        if sparse is None:
            sparse = n > 1000
        Lmat = sp.csr_matrix(Lmat) if sparse else Lmat.toarray()
        pins, seen = [], set()
        for u in pinned if not isinstance(pinned, (str, bytes)) else [pinned]:
            try:
                known = u in index
            except TypeError:  # an unhashable label
                known = False
            if not known:
                raise PinnedSetError(f"pinned: node {u!r} is not in the graph")
            if index[u] in seen:
                raise PinnedSetError(f"pinned: node {u!r} is listed more than once")
            seen.add(index[u])
            pins.append(index[u])
        return cls(Lmat, pins, c, tau_r, tau_p, nodes=nodes)

    def replace(self, **changes: object) -> PinnedNetwork:
        """Return a copy with some of ``L, pinned, c, tau_r, tau_p`` replaced (validated again).

        Parameters
        ----------
        **changes
            New values of ``L``, ``pinned`` (indices), ``c``, ``tau_r``, ``tau_p``.  The node
            labels are kept unless ``L`` changes.

        Returns
        -------
        PinnedNetwork

        Raises
        ------
        ParameterError
            For an unknown name, or an invalid ``c``, ``tau_r`` or ``tau_p``.
        LaplacianError, PinnedSetError
            For an invalid ``L`` or ``pinned``, as in :class:`PinnedNetwork`.

        >>> import numpy as np
        >>> net = PinnedNetwork(np.array([[1., -1.], [-1., 1.]]), pinned=[0], c=1.0)
        >>> net.replace(tau_p=0.5).tau_p, net.tau_p
        (0.5, 0.0)
        """
        unknown = set(changes) - set(_FIELDS)
        if unknown:
            raise ParameterError(f"replace: unknown parameter(s) {sorted(unknown)}; known: {list(_FIELDS)}")
        kw = {f: getattr(self, f) for f in _FIELDS}
        kw.update(changes)
        nodes = self._nodes if "L" not in changes else None
        return type(self)(kw["L"], kw["pinned"], kw["c"], kw["tau_r"], kw["tau_p"], nodes=nodes)

    def __reduce__(self):
        # pickling (process pools, dask): rebuilt through the constructor, validated again
        return (_rebuild, (self._L, self._pinned, self._c, self._tau_r, self._tau_p, self._nodes))

    # ------------------------------------------------------------------ parameters
    def __setattr__(self, name, value):
        raise AttributeError("PinnedNetwork is immutable; use .replace(...)")

    def __delattr__(self, name):
        raise AttributeError("PinnedNetwork is immutable")

    @property
    def L(self):
        """The Laplacian, as given (read-only ndarray or CSR matrix)."""
        return self._L

    @property
    def pinned(self):
        """Sorted tuple of pinned node indices."""
        return self._pinned

    @property
    def c(self):
        """Pinning strength."""
        return self._c

    @property
    def tau_r(self):
        """Transmission delay."""
        return self._tau_r

    @property
    def tau_p(self):
        """Pinning delay."""
        return self._tau_p

    @property
    def nodes(self):
        """Node labels (from :meth:`from_graph`) or ``range(n)``."""
        return self._nodes if self._nodes is not None else tuple(range(self.n))

    @property
    def n(self):
        """Number of nodes."""
        return self._L.shape[0]

    @property
    def m(self):
        """Number of pinned nodes."""
        return len(self._pinned)

    @property
    def is_sparse(self):
        """Whether ``L`` is kept as a scipy.sparse matrix."""
        return sp.issparse(self._L)

    @property
    def max_delay(self):
        """``max(tau_r, tau_p)``, the length of the history the model needs."""
        return max(self._tau_r, self._tau_p)

    @cached_property
    def degrees(self):
        """Weighted in-degrees ``L_ii`` as a read-only vector."""
        d = np.asarray(self._L.diagonal(), dtype=float).copy()
        d.setflags(write=False)
        return d

    @cached_property
    def pinned_mask(self):
        """0/1 float vector ``d`` with ``d_i = 1`` for pinned nodes (the diagonal of ``D``)."""
        d = np.zeros(self.n)
        d[list(self._pinned)] = 1.0
        d.setflags(write=False)
        return d

    @cached_property
    def K(self):
        """Diagonal matrix of in-degrees (same storage kind as ``L``)."""
        return _diag(self.degrees, self.is_sparse)

    @cached_property
    def D(self):
        """Diagonal 0/1 matrix of pinned nodes (same storage kind as ``L``)."""
        return _diag(self.pinned_mask, self.is_sparse)

    @cached_property
    def A(self):
        """Weighted adjacency ``A = K - L`` (non-negative, zero diagonal)."""
        if self.is_sparse:
            A = (self.K - self._L).tocsr()
            A.eliminate_zeros()
            return A
        A = self.K - self._L
        np.fill_diagonal(A, 0.0)
        A.setflags(write=False)
        return A

    def __repr__(self):
        kind = "sparse" if self.is_sparse else "dense"
        return (f"PinnedNetwork(n={self.n}, {kind}, pinned={list(self._pinned)!r}, c={self._c!r}, "
                f"tau_r={self._tau_r!r}, tau_p={self._tau_p!r})")

    # ------------------------------------------------------------------ hypothesis (H)
    @property
    def has_labels(self):
        """Whether the nodes carry labels of their own (:meth:`from_graph`, or ``nodes=``)."""
        return self._nodes is not None

    def label(self, i):
        """The label of node index ``i`` (the index itself without labels)."""
        return self.nodes[int(i)]

    def source_components(self, *, labels=False):
        """Strongly connected components of the graph that receive no link from outside.

        Parameters
        ----------
        labels : bool
            Give the nodes by their labels (:attr:`nodes`) instead of their indices.

        Returns
        -------
        list of list
            Each component as a sorted list of node indices (or their labels, in the order of
            the indices), ordered by smallest index.
        """
        comps = self._source_components()
        return [[self.label(i) for i in comp] for comp in comps] if labels else comps

    def _source_components(self):
        n = self.n
        S = sp.coo_matrix(self._L)
        off = (S.row != S.col) & (S.data != 0)
        rows, cols = S.row[off], S.col[off]
        # link j -> i when L_ij != 0: a directed graph with edge (j, i)
        G = sp.csr_matrix((np.ones(rows.size), (cols, rows)), shape=(n, n))
        ncomp, labels = connected_components(G, directed=True, connection="strong")
        has_incoming = np.zeros(ncomp, dtype=bool)
        cross = labels[cols] != labels[rows]
        has_incoming[labels[rows[cross]]] = True
        comps = [np.flatnonzero(labels == k).tolist() for k in range(ncomp) if not has_incoming[k]]
        return sorted(comps, key=lambda comp: comp[0])

    def unpinned_source_components(self, *, labels=False):
        """Source components (see :meth:`source_components`) that contain no pinned node;
        ``labels=True`` gives their nodes by label."""
        pins = set(self._pinned)
        comps = [comp for comp in self._source_components() if not pins.intersection(comp)]
        return [[self.label(i) for i in comp] for comp in comps] if labels else comps

    def satisfies_H(self):
        """Whether hypothesis (H) holds: every source strongly connected component is pinned."""
        return not self.unpinned_source_components()

    def check_H(self):
        """Raise :class:`HypothesisViolation` unless hypothesis (H) holds.

        >>> import numpy as np
        >>> L = np.array([[1., -1., 0.], [-1., 1., 0.], [0., 0., 0.]])   # {0, 1} and {2}
        >>> PinnedNetwork(L, pinned=[0]).check_H()
        Traceback (most recent call last):
        ...
        pinsym.errors.HypothesisViolation: hypothesis (H) fails: 1 strongly connected component(s) without incoming links have no pinned node: [[2]]
        """
        bad = self.unpinned_source_components()
        if bad:
            named = self.unpinned_source_components(labels=self.has_labels)
            shown = named if len(named) <= 10 else named[:10] + ["..."]
            raise HypothesisViolation(
                f"hypothesis (H) fails: {len(bad)} strongly connected component(s) without "
                f"incoming links have no pinned node: {shown}", bad, labels=named)


# ---------------------------------------------------------------------- validation helpers
def _validate_pinned(pinned, n):
    if isinstance(pinned, (str, bytes)) or not hasattr(pinned, "__iter__"):
        raise PinnedSetError(f"pinned: expected an iterable of node indices, got {pinned!r}")
    out = []
    for p in pinned:
        if isinstance(p, (bool, np.bool_)) or not isinstance(p, numbers.Integral):
            raise PinnedSetError(f"pinned: node indices must be integers, got {p!r} ({type(p).__name__})")
        p = int(p)
        if not 0 <= p < n:
            raise PinnedSetError(f"pinned: index {p} is out of range 0..{n - 1}")
        out.append(p)
    if len(set(out)) != len(out):
        counts = {}
        for p in out:
            counts[p] = counts.get(p, 0) + 1
        dup = sorted(p for p, k in counts.items() if k > 1)
        shown = sorted(out) if len(out) <= 20 else f"{len(out)} indices"
        raise PinnedSetError(f"pinned: duplicated node index {dup[0]} in {shown}")
    return tuple(sorted(out))


def _validate_laplacian(L):
    if sp.issparse(L):
        M = sp.csr_matrix(L, copy=True)
    else:
        try:
            M = np.array(L, copy=True)
        except (TypeError, ValueError) as exc:
            raise LaplacianError(f"L: cannot be read as a matrix ({exc})") from None
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise LaplacianError(f"L: expected a square matrix, got shape {M.shape}")
    if M.shape[0] == 0:
        raise LaplacianError("L: the matrix is empty (0 nodes)")
    if np.iscomplexobj(M):
        raise LaplacianError(f"L: expected real entries, got dtype {M.dtype}")
    if not (np.issubdtype(M.dtype, np.number) or M.dtype == bool):
        raise LaplacianError(f"L: expected numeric entries, got dtype {M.dtype}")
    M = M.astype(float)
    data = M.data if sp.issparse(M) else M
    if not np.all(np.isfinite(data)):
        raise LaplacianError("L: entries must be finite, found nan or inf")
    diag = np.asarray(M.diagonal(), dtype=float)
    if sp.issparse(M):
        C = M.tocoo()
        off = C.row != C.col
        bad = off & (C.data > 0)
        if bad.any():
            k = np.flatnonzero(bad)[0]
            raise LaplacianError(f"L: off-diagonal entries must be <= 0, got L[{C.row[k]}, {C.col[k]}] = {C.data[k]!r}")
        rowsum = np.asarray(M.sum(axis=1)).ravel()
        M.eliminate_zeros()
        M.sort_indices()
        for arr in (M.data, M.indices, M.indptr):
            arr.setflags(write=False)
    else:
        off = M - np.diag(diag)
        if (off > 0).any():
            i, j = np.argwhere(off > 0)[0]
            raise LaplacianError(f"L: off-diagonal entries must be <= 0, got L[{i}, {j}] = {M[i, j]!r}")
        rowsum = M.sum(axis=1)
        M.setflags(write=False)
    tol = LAPLACIAN_RTOL * max(1.0, float(np.abs(diag).max()))
    if np.abs(rowsum).max() > tol:
        i = int(np.argmax(np.abs(rowsum)))
        raise LaplacianError(f"L: rows of a Laplacian sum to zero, but row {i} sums to {rowsum[i]!r} "
                             f"(tolerance {tol:.3g})")
    return M


def _check_weights(G, weight):
    """Every edge weight of ``G`` a finite real number ``>= 0`` (missing: 1), or a
    :class:`LaplacianError` that names the edge and the value."""
    import math

    arrow = "->" if G.is_directed() else "-"
    plain = (float, int)
    for u, v, w in G.edges(data=weight, default=1.0):
        if type(w) in plain and w >= 0 and w != math.inf:      # the usual case, at once (NaN fails >= 0)
            continue
        if isinstance(w, (bool, np.bool_)) or not isinstance(w, numbers.Real):
            raise LaplacianError(f"weight: edge {u!r} {arrow} {v!r} has {weight}={w!r} ({type(w).__name__}); "
                                 "expected a real number >= 0")
        if not (math.isfinite(float(w)) and float(w) >= 0):
            raise LaplacianError(f"weight: edge {u!r} {arrow} {v!r} has {weight}={float(w)!r}; "
                                 "edge weights must be finite and >= 0")


def _diag(v, sparse):
    if sparse:
        return sp.diags(v, format="csr")
    M = np.diag(v)
    M.setflags(write=False)
    return M


def _rebuild(L, pinned, c, tau_r, tau_p, nodes):
    """A pickled :class:`PinnedNetwork` (see its ``__reduce__``)."""
    return PinnedNetwork(L, pinned, c, tau_r, tau_p, nodes=nodes)
