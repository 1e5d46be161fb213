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
in-degrees), has every root in closed form.  Undirected connected networks are one block and
take the generic path unchanged.

===============================  ==================================================================
:func:`_components`              the blocks of a kit (index arrays), or ``None`` if it is one block
:func:`_sub`                     the kit of one block
:func:`_singleton_roots`         the rightmost roots of a one-node block, in closed form
:func:`_singleton_count`         the roots of a one-node block right of a line
:func:`_merge`                   the roots of the blocks as the roots of the network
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
>>> _singleton_roots(kit, 1, 1)[0].value, _singleton_roots(kit, 0, 1)[0].value.real
((-1+0j), -11.183255915896...)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from ..errors import ConvergenceError
from .lambert import _lambertw_log, _scalar_zeros
from .results import Root

__all__ = ["_components", "_sub", "_singleton_roots", "_singleton_count", "_merge"]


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


def _scalar(kit, i):
    """``(k_i, c d_i, tau_p)`` of node ``i``'s factor ``lam + k_i + c d_i e^{-lam tau_p}``."""
    return float(kit.k[i]), float(kit.c * kit.d[i]), float(kit.tau_p)


def _residual(lam, kk, cd, tp):
    e = np.exp(-lam * tp)
    return float(abs(lam + kk + cd * e) / max(abs(lam) + abs(kk) + cd * abs(e), 1e-300))


def _singleton_roots(kit, i, count):
    """The ``count`` rightmost roots of node ``i``'s factor (fewer if it has fewer: an unpinned
    node has one), each a :class:`Root` marked certified (the Lambert W branches are all the
    roots; those not taken lie further left), sorted by decreasing real part, ``Im > 0`` first."""
    kk, cd, tp = _scalar(kit, i)
    if cd == 0.0 or tp == 0.0:
        lam = complex(-(kk + cd))
        return [Root(lam, 0.0, 1, 0, "exact", True)]
    from scipy.special import lambertw

    M = int(count) + 1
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
            out[-1] = replace(out[-1], multiplicity=out[-1].multiplicity + 1)
            continue
        out.append(Root(complex(lam), _residual(lam, kk, cd, tp), 1, 0, "lambert-w", True))
    total, taken = 0, []
    for r in out:
        if total >= count and not (taken and taken[-1].value.imag > 0
                                   and abs(r.value - taken[-1].value.conjugate()) <= 1e-12 * max(1.0, abs(r.value))):
            break
        taken.append(r)
        total += r.multiplicity
    return taken


def _singleton_count(kit, i, alpha):
    """How many roots of node ``i``'s factor lie right of ``alpha``; ``ConvergenceError`` if one
    lies within rounding of the line (as for a contour through a root), except the exact zero
    root of an unpinned node without in-links at ``alpha = 0`` (not counted, as in
    :func:`~pinsym.spectrum.certificate._count_axis`)."""
    kk, cd, tp = _scalar(kit, i)
    if cd == 0.0 or tp == 0.0:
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
    return int(np.count_nonzero(z.real > alpha))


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
