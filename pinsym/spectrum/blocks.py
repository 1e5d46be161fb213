"""Networks that fall apart: the roots of each strongly connected component on its own.

Private module of :mod:`pinsym.spectrum`.  ``Delta_ij(lam) != 0`` only where ``A_ij != 0`` (or
``i = j``), so ordering the nodes by the strongly connected components of the graph, sources
first, makes ``Delta`` block triangular, and

    det Delta(lam) = prod_B det Delta_BB(lam),
    Delta_BB(lam) = lam I + K_B - A_BB e^{-lam tau_r} + c D_B e^{-lam tau_p},

with ``K_B`` the full in-degrees of the block's nodes (links from other blocks included).  The
roots of the network are the roots of its blocks, with the multiplicities added; a count right
of a line is the sum of the blocks' counts.  A directed network is usually mostly blocks of one
node (a directed scale-free graph of 300 nodes: 289 blocks, the largest of 12 nodes), whose roots
are known in closed form:

* an unpinned node: ``lam = -k_i`` (one root: ``det`` of a block without delay terms);
* a pinned node: ``lam + k_i + c e^{-lam tau_p} = 0``, ``lam = -k_i + W_j(-c tau_p e^{k_i tau_p}) / tau_p``
  over the Lambert W branches ``j`` (all its roots, in order of real part).

So the search and the certificate run only on the blocks of two or more nodes, each a smaller,
irreducible problem; a directed path, whose ``Delta`` is triangular (a Jordan chain for equal
in-degrees), has every root in closed form.

An irreducible network (one block) can still fall apart by its **twins**: nodes ``i, j`` with the
same in-degree, the same pinning, and equal rows and equal columns of ``A`` (structurally
equivalent: the leaves of one hub, the two sides of a complete bipartite graph).  Then

    Delta(lam) (e_i - e_j) = (lam + k_i + c d_i e^{-lam tau_p}) (e_i - e_j),

and the vectors constant on each class of twins span an invariant subspace, on which ``Delta``
acts as the *quotient* ``lam I + K_C - B e^{-lam tau_r} + c D_C e^{-lam tau_p}`` with
``B_CD = sum_{j in D} A_ij`` (any ``i`` in ``C``).  In the basis of class indicators and
differences ``Delta`` is block diagonal, so

    det Delta(lam) = det Delta_quotient(lam) * prod_C (lam + k_C + c d_C e^{-lam tau_p})^{|C| - 1}:

a class of ``m`` twins gives the closed-form roots of one node, each ``m - 1`` times, and one
node of the quotient.  A star of 200 pinned leaves is a 2-node quotient and the Lambert W
roots of a leaf with multiplicity 199 (the generic engine resolves that cluster by a contour
that winds 199 times around each root).

**True twins** are linked to each other, with one weight ``a`` both ways, and have equal links
otherwise (the members of a clique with the same links outside it, :func:`_true_twins`); then
``A (e_i - e_j) = -a (e_i - e_j)`` and each class contributes
``(lam + k_C + c d_C e^{-lam tau_p} + a e^{-lam tau_r})^{|C| - 1}``, and a self-loop
``B_CC = (|C| - 1) a`` to the quotient (its links inside the class).  With one exponential left
(``tau_r = 0``, ``tau_r = tau_p``, an unpinned class, or ``tau_p = 0``) that is a Lambert W
factor; otherwise a one-node kit with the self-loop ``-a``, searched (:class:`_Repeated`).  A
complete graph of 80 nodes with two pinned: a 2-node quotient, the 78 unpinned in closed form
(77 times), the pinned pair's factor searched: 0.3 s for the certified dominant root, against
143 s on the whole matrix.  Undirected connected networks without twins are one block and take
the generic path unchanged.

===============================  ==================================================================
:func:`_factors`                 the factors of ``det Delta`` (kits and :class:`_Scalar`), or ``None``
:func:`_components`              the blocks of a kit (index arrays), or ``None`` if it is one block
:func:`_twins`                   the classes of twins of a kit (index arrays of two nodes or more)
:func:`_true_twins`              the classes of true twins (linked to each other) and their link weights
:class:`_Repeated`               a factor searched as a one-node kit, ``mult`` times
:func:`_quotient`                the kit of the quotient by the classes of twins
:func:`_sub`                     the kit of one block
:func:`_node_factor`             one node's factor ``lam + k_i + c d_i e^{-lam tau_p}``
:func:`_scalar_roots`            the rightmost roots of a one-node factor, in closed form
:func:`_scalar_count`            the roots of a one-node factor right of a line
:func:`_merge`                   the roots of the factors as the roots of the network
===============================  ==================================================================

Examples
--------
A directed path 0 -> 1 -> 2 with node 0 pinned: blocks {0}, {1}, {2}; nodes 1 and 2 (in-degree 1,
unpinned) give ``lam = -1`` twice, node 0 (in-degree 0, pinned) ``W_j(-c tau_p) / tau_p``:

>>> import numpy as np
>>> from pinsym._delta import CharacteristicMatrix
>>> A = np.array([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]])
>>> kit = CharacteristicMatrix.from_arrays(A.sum(axis=1), A, [1., 0., 0.], c=10.0, tau_r=0.5, tau_p=0.01)
>>> [b.tolist() for b in _components(kit)]
[[0], [1], [2]]
>>> _scalar_roots(_node_factor(kit, 1), 1)[0].value, _scalar_roots(_node_factor(kit, 0), 1)[0].value.real
((-1+0j), -11.183255915896...)

A star of four leaves, the leaves pinned: one class of four twins, a 2-node quotient (the leaf
class, then the hub: ``B`` = one link from the hub to a leaf, four from the leaves to the hub,
symmetrised to ``sqrt(4 * 1) = 2`` both ways) and the leaf's factor ``lam + 1 + e^{-lam}`` three
times:

>>> G = np.zeros((5, 5)); G[0, 1:] = G[1:, 0] = 1.0
>>> star = CharacteristicMatrix.from_arrays(G.sum(axis=1), G, [0., 1., 1., 1., 1.], c=1.0, tau_r=0.2, tau_p=1.0)
>>> [t.tolist() for t in _twins(star)]
[[1, 2, 3, 4]]
>>> q, leaf = _factors(star)
>>> q.n, q.A.tolist(), leaf
(2, [[0.0, 2.0], [2.0, 0.0]], _Scalar(kk=1.0, cd=1.0, tp=1.0, mult=3, node=1))
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ..errors import ConvergenceError
from .lambert import _lambertw_log, _scalar_zeros
from .results import Root

__all__ = ["_factors", "_Scalar", "_Repeated", "_components", "_twins", "_true_twins", "_quotient", "_sub", "_scalar_roots",
           "_scalar_count", "_node_factor", "_merge"]


class _Scalar(NamedTuple):
    """The factor ``(lam + kk + cd e^{-lam tp})^mult`` of ``det Delta`` (node ``node``: a block
    of one node, ``mult = 1``, or a class of ``mult + 1`` twins)."""

    kk: float
    cd: float
    tp: float
    mult: int
    node: int


class _Repeated(NamedTuple):
    """A factor ``det(Delta_kit)^mult`` whose roots the engine searches: a class of ``mult + 1``
    true twins (adjacent, link weight ``a``) gives ``(lam + k + c d e^{-lam tau_p}
    + a e^{-lam tau_r})^mult``, the one-node kit ``kit`` with the self-loop ``-a`` when both
    delays are positive and differ (no Lambert W form then)."""

    kit: object
    mult: int
    node: int


def _factors(kit):
    """The factors of ``det Delta``: the blocks (:func:`_components`; one node: a
    :class:`_Scalar`, else its kit), or for one block the quotient by its twins
    (:func:`_twins`, :func:`_quotient`) and one :class:`_Scalar` per class; ``None`` when ``Delta``
    does not factor (one block without twins).  Kept on the kit."""
    if getattr(kit, "_factors", False) is not False:
        return kit._factors
    blocks = _components(kit)
    if blocks is not None:
        out = [_node_factor(kit, b[0]) if _is_singleton(kit, b) else _sub(kit, b) for b in blocks]
    else:
        classes = _twins(kit)
        taken = np.zeros(kit.n, dtype=bool)
        for t in classes:
            taken[t] = True
        true = _true_twins(kit, taken)
        out = None
        if classes or true:
            out = ([_quotient(kit, classes + [t for t, _a in true], [0.0] * len(classes) + [a for _t, a in true])]
                   + [_node_factor(kit, t[0], t.size - 1) for t in classes]
                   + [_true_twin_factor(kit, t, a) for t, a in true])
    kit._factors = out
    return out


#: a row with more distinct link weights than this is not searched for true twins (each weight
#: is a candidate for the link to a twin, and costs one key per row)
TRUE_TWIN_WEIGHTS = 4


def _true_twins(kit, taken):
    """The classes of true twins among the nodes not ``taken``: nodes ``i``, ``j`` with equal ``k``
    and ``d``, linked both ways with one weight ``a``, and equal rows (and columns) of ``A``
    elsewhere, i.e. ``A_i + a e_i = A_j + a e_j``: the members of a clique with the same links
    outside it.  For such a class ``A (e_i - e_j) = -a (e_i - e_j)``, so each of its ``m - 1``
    difference vectors gives the factor ``lam + k + c d e^{-lam tau_p} + a e^{-lam tau_r}``.
    Returns ``[(indices, a), ...]`` in order of the first node."""
    n = kit.n
    if n < 3:
        return []
    A = sp.csr_matrix(kit.A)
    A.sum_duplicates()
    A.eliminate_zeros()
    if np.any(A.diagonal() != 0):
        return []
    A.sort_indices()
    C = A if kit.hermitian else sp.csr_matrix(A.T)
    C.sort_indices()

    def closed(M, i, a):
        # the row with a at the diagonal, as bytes (sorted indices)
        lo, hi = M.indptr[i], M.indptr[i + 1]
        idx, val = M.indices[lo:hi], M.data[lo:hi]
        p = int(np.searchsorted(idx, i))
        idx = np.insert(idx, p, i)
        val = np.insert(val, p, a)
        return idx.tobytes() + b"|" + val.tobytes()

    # candidates first, vectorised: equal k, d, degree and a hash of the closed neighbourhood
    # (a sum of random numbers over it, both directions); the exact keys below only for them
    # (1e5 nodes: 0.1 s instead of 4.8 s for the loop over every node)
    P = A.copy()
    P.data[:] = 1.0
    r = np.random.default_rng(12345).random(n)
    h = np.round((P @ r + r) * 1e9)
    hc = h if C is A else np.round((sp.csr_matrix(P.T) @ r + r) * 1e9)
    deg = np.diff(A.indptr)
    _, inv, cnt = np.unique(np.column_stack([kit.k, kit.d, deg, h, hc]), axis=0,
                            return_inverse=True, return_counts=True)
    cand = np.flatnonzero((cnt[inv.ravel()] > 1) & ~taken & (deg > 0))
    groups = {}
    for i in cand:
        lo, hi = A.indptr[i], A.indptr[i + 1]
        weights = np.unique(A.data[lo:hi])
        if weights.size == 0 or weights.size > TRUE_TWIN_WEIGHTS:
            continue
        for a in weights:
            key = (float(kit.k[i]), float(kit.d[i]), float(a), closed(A, i, a),
                   b"" if C is A else closed(C, i, a))
            groups.setdefault(key, []).append(i)
    out, used = [], np.zeros(n, dtype=bool)
    for key, g in sorted(groups.items(), key=lambda kv: kv[1][0]):
        g = [i for i in g if not used[i]]
        if len(g) > 1:
            used[g] = True
            out.append((np.array(g), key[2]))
    return out


def _true_twin_factor(kit, t, a):
    """The factor of a class ``t`` of true twins with link weight ``a`` (:func:`_true_twins`),
    ``(lam + k + c d e^{-lam tau_p} + a e^{-lam tau_r})^{|t| - 1}``: a :class:`_Scalar` when at
    most one exponential remains (``tau_r = 0``, ``tau_r = tau_p``, an unpinned class or
    ``tau_p = 0``), else a :class:`_Repeated` one-node kit."""
    from .._delta import CharacteristicMatrix

    i, m = int(t[0]), int(t.size - 1)
    kk, cd, tr, tp = float(kit.k[i]), float(kit.c * kit.d[i]), float(kit.tau_r), float(kit.tau_p)
    if tr == 0.0:
        return _Scalar(kk + a, cd, tp, m, i)
    if cd == 0.0:
        return _Scalar(kk, a, tr, m, i)
    if tp == 0.0:
        return _Scalar(kk + cd, a, tr, m, i)
    if tr == tp:
        return _Scalar(kk, cd + a, tp, m, i)
    one = CharacteristicMatrix.from_arrays([kk], np.array([[-a]]), [float(kit.d[i])], kit.c, tr, tp)
    return _Repeated(one, m, i)


def _twins(kit):
    """The classes of twins of ``kit`` (nodes with equal ``k``, ``d``, rows and columns of ``A``),
    as sorted index arrays of two nodes or more, in order of their first node; ``[]`` if none."""
    n = kit.n
    if n < 3:
        return []
    A = kit.A
    if sp.issparse(A):
        R = sp.csr_matrix(A, copy=True)
        R.sum_duplicates()
        R.eliminate_zeros()
        R.sort_indices()
        C = R if kit.hermitian else sp.csr_matrix(R.T)
        C.sort_indices()

        def key(M, i):
            a, b = M.indptr[i], M.indptr[i + 1]
            return M.indices[a:b].tobytes() + b"|" + M.data[a:b].tobytes()
    else:
        R = np.ascontiguousarray(A)
        C = R if kit.hermitian else np.ascontiguousarray(A.T)

        def key(M, i):
            return M[i].tobytes()
    groups = {}
    for i in range(n):
        kk = (float(kit.k[i]), float(kit.d[i]), key(R, i), b"" if C is R else key(C, i))
        groups.setdefault(kk, []).append(i)
    return [np.array(g) for g in sorted((g for g in groups.values() if len(g) > 1), key=lambda g: g[0])]


def _quotient(kit, classes, weights=None):
    """The kit of the quotient of ``kit`` by the classes of twins ``classes``: one node per class
    (its first node's ``k`` and ``d``) and per other node, ``B_CD = sum_{j in D} A_ij``.

    For a symmetric ``A`` every member of ``C`` links to every member of ``D`` with one weight
    ``a_CD``, so ``B_CD = |D| a_CD``, and ``S B S^{-1}`` with ``S = diag(sqrt|C|)`` is the
    symmetric ``sqrt(|C| |D|) a_CD``: the quotient is built in that form (the same
    determinant, ``S`` commutes with the diagonal terms), so it keeps the symmetric network's
    normalisers and certificates.  A class of true twins (``weights[q] = a > 0``, the weight of
    the links inside it, :func:`_true_twins`) keeps them as the self-loop
    ``B_CC = (|C| - 1) a`` (the directed form has it already: the sum over ``C`` of row ``C``)."""
    from .._delta import CharacteristicMatrix

    n = kit.n
    label = np.full(n, -1)
    for q, t in enumerate(classes):
        label[t] = q
    rest = np.flatnonzero(label < 0)
    label[rest] = len(classes) + np.arange(rest.size)
    reps = np.concatenate([np.array([t[0] for t in classes], dtype=int), rest])
    A = kit.A
    if kit.hermitian:
        size = np.concatenate([np.array([t.size for t in classes], dtype=float), np.ones(rest.size)])
        if sp.issparse(A):
            R = sp.csr_matrix(A)[reps][:, reps].tocoo()
            w = np.sqrt(size[R.row] * size[R.col])  # (a product of the two sizes: exactly symmetric)
            B = sp.csr_matrix((R.data * w, (R.row, R.col)), shape=(reps.size, reps.size))
        else:
            B = np.asarray(A)[np.ix_(reps, reps)] * np.sqrt(size[:, None] * size[None, :])
        loops = np.array([(t.size - 1) * (weights[q] if weights else 0.0) for q, t in enumerate(classes)]
                         + [0.0] * rest.size)
        if np.any(loops):  # a class of true twins: each member's links inside it, B_CC = (|C| - 1) a
            B = (sp.csr_matrix(B) + sp.diags(loops)).tocsr() if sp.issparse(B) else B + np.diag(loops)
    else:
        P = sp.csr_matrix((np.ones(n), (np.arange(n), label)), shape=(n, reps.size))
        B = (sp.csr_matrix(A)[reps] @ P) if sp.issparse(A) else np.asarray(np.asarray(A)[reps] @ P.toarray())
    return CharacteristicMatrix.from_arrays(kit.k[reps], B, kit.d[reps], kit.c, kit.tau_r, kit.tau_p)


def _components(kit):
    """The strongly connected components of the graph of ``A`` (link ``j -> i`` where
    ``A_ij != 0``) as sorted index arrays, largest first, or ``None`` when there is only one.
    Kept on the kit (the pattern of ``A`` does not change with the delays)."""
    if getattr(kit, "_components", False) is not False:
        return kit._components
    ncomp, labels = kit.strong_components()
    if ncomp <= 1:
        out = None
    else:
        order = np.argsort(labels, kind="stable")
        bounds = np.flatnonzero(np.diff(labels[order])) + 1
        out = sorted(np.split(order, bounds), key=lambda b: (-b.size, int(b[0])))
    kit._components = out
    return out


def _sub(kit, idx):
    """The kit of the block ``idx``: ``lam I + K_B - A_BB e^{-lam tau_r} + c D_B e^{-lam tau_p}``."""
    from .._delta import CharacteristicMatrix

    A = kit.A
    A_BB = (sp.csr_matrix(A)[idx][:, idx] if sp.issparse(A) else np.asarray(A)[np.ix_(idx, idx)])
    return CharacteristicMatrix.from_arrays(kit.k[idx], A_BB, kit.d[idx], kit.c, kit.tau_r, kit.tau_p)


def _is_singleton(kit, idx):
    """Whether ``idx`` is one node without a self-loop (closed-form roots)."""
    if idx.size != 1:
        return False
    i = int(idx[0])
    return float(kit.A[i, i]) == 0.0


def _node_factor(kit, i, mult=1):
    """Node ``i``'s factor ``(lam + k_i + c d_i e^{-lam tau_p})^mult`` as a :class:`_Scalar`."""
    return _Scalar(float(kit.k[i]), float(kit.c * kit.d[i]), float(kit.tau_p), int(mult), int(i))


def _residual(lam, kk, cd, tp):
    e = np.exp(-lam * tp)
    return float(abs(lam + kk + cd * e) / max(abs(lam) + abs(kk) + cd * abs(e), 1e-300))


def _scalar_complete(f):
    """Whether the factor has one root (no delay term): the list of its roots is complete."""
    return f.cd == 0.0 or f.tp == 0.0


def _scalar_roots(f, count):
    """The rightmost roots of the factor ``f`` (:class:`_Scalar`), with multiplicity ``f.mult``, until
    ``count`` are counted with multiplicity (fewer if it has fewer: an unpinned node has one),
    each a :class:`Root` marked certified (the Lambert W branches are all the roots; those not
    taken lie further left), sorted by decreasing real part, ``Im > 0`` first."""
    kk, cd, tp, m = f.kk, f.cd, f.tp, int(f.mult)
    if _scalar_complete(f):
        lam = complex(-(kk + cd))
        return [Root(lam, 0.0, m, 0, "exact", True)]
    from scipy.special import lambertw

    M = -(-int(count) // m) + 1
    branches = np.arange(-M - 1, M + 1)
    with np.errstate(over="ignore"):  # e^{k tp} overflows for k tp > 709: W from log x instead
        x = np.array([-cd * tp * np.exp(kk * tp)])
    logx = np.array([np.log(complex(-cd * tp)) + kk * tp])
    z = np.array([-kk + complex(_lambertw_log(x, logx, int(b), lambertw)[0]) / tp for b in branches])
    z = np.where(np.abs(z.imag) <= 1e-14 * np.maximum(1.0, np.abs(z)), z.real + 0j, z)
    order = np.lexsort((-z.imag, -z.real))
    out = []
    for lam in z[order]:
        if out and abs(lam - out[-1].value) <= 1e-13 * max(1.0, abs(lam)):
            # both real branches meet at the branch point c tp e^{k tp} = 1/e: a double root
            out[-1] = replace(out[-1], multiplicity=out[-1].multiplicity + m)
            continue
        out.append(Root(complex(lam), _residual(lam, kk, cd, tp), m, 0, "lambert-w", True))
    total, taken = 0, []
    for r in out:
        if total >= count and not (taken and taken[-1].value.imag > 0
                                   and abs(r.value - taken[-1].value.conjugate()) <= 1e-12 * max(1.0, abs(r.value))):
            break
        taken.append(r)
        total += r.multiplicity
    return taken


def _scalar_count(f, alpha):
    """How many roots of the factor ``f`` (:class:`_Scalar`) lie right of ``alpha``, with
    multiplicity; ``ConvergenceError`` if one lies within rounding of the line (as for a
    contour through a root), except the exact zero root of an unpinned node without in-links at
    ``alpha = 0`` (not counted, as in :func:`~pinsym.spectrum.certificate._count_axis`)."""
    kk, cd, tp, i = f.kk, f.cd, f.tp, f.node
    if _scalar_complete(f):
        z = np.array([-(kk + cd)], dtype=complex)
    else:
        z = _scalar_zeros(kk, cd, tp, alpha - 1e-6 * (1.0 + abs(alpha)))
    if alpha == 0.0:
        z = z[z != 0]  # the exact zero root of an unpinned source node: not right of 0 (see _count_axis)
    near = np.abs(z.real - alpha) <= 1e-12 * np.maximum(1.0, np.abs(z))
    if np.any(near):
        raise ConvergenceError(
            f"count_roots_right_of: a characteristic root lies on the line Re lam = {alpha!r} "
            f"(lam = {complex(z[near][0]):.6g}, of node {i} alone); choose another alpha", {"alpha": alpha})
    return int(f.mult) * int(np.count_nonzero(z.real > alpha))


def _merge(lists):
    """The roots of the blocks (lists of :class:`Root`) as one list: sorted by decreasing real
    part (``Im > 0`` first), equal roots (to ``1e-12`` relative: the same closed form, or one
    block repeated) merged with their multiplicities added."""
    allr = sorted((r for lst in lists for r in lst), key=lambda r: (-r.value.real, -r.value.imag))
    out = []
    for r in allr:
        tol = 1e-12 * max(1.0, abs(r.value))
        for j in range(len(out) - 1, -1, -1):
            q = out[j]
            if q.value.real - r.value.real > tol:
                out.append(r)  # (sorted: no earlier root is as far right)
                break
            if abs(q.value - r.value) <= tol:
                out[j] = replace(q, multiplicity=q.multiplicity + r.multiplicity,
                                 residual=max(q.residual, r.residual), certified=q.certified and r.certified)
                break
        else:
            out.append(r)
    return out
