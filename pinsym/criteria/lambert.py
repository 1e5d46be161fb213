"""Proposition single_pin_thm2 of Lu & Atay [1]_: the homogeneous case ``tau_r = tau_p``,
``L_ii = l``, where the characteristic roots are Lambert W numbers.

=================================  ==========================================================
:func:`lambert_w_roots`            ``lam = W_k(mu tau e^{l tau}) / tau - l``, ``mu`` in eig(A - cD)
=================================  ==========================================================

References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mpmath as mp
import numpy as np
import scipy.special

from .. import _validate as _v
from ..errors import AssumptionError
from ._common import dense_A

__all__ = ["lambert_w_roots"]

if TYPE_CHECKING:
    from collections.abc import Iterable

    from ..model import PinnedNetwork


def lambert_w_roots(net: PinnedNetwork, branches: Iterable[int] = range(-3, 4),
                    dps: int | None = None) -> np.ndarray:
    """Characteristic roots ``lam = W_k(mu tau e^{l tau}) / tau - l`` (Proposition single_pin_thm2).

    For ``tau_r = tau_p = tau`` and ``L_ii = l`` for all ``i``,
    ``Delta(lam) = (lam + l) I - (A - c D) e^{-lam tau}``, so ``det Delta = 0`` iff
    ``lam + l = mu e^{-lam tau}`` for an eigenvalue ``mu`` of ``A - c D``, i.e.
    ``tau (lam + l) e^{tau (lam + l)} = mu tau e^{l tau}``.  Works for any pinned set and any
    ``A - c D`` (triangularisation; no diagonalisability needed).  For one pinned node the
    numbers ``s = mu tau e^{l tau}`` are the solutions of (eqnx22): ``e^{-l tau} s / tau = mu``
    makes ``1 + c sum_k w_k / (mu + theta_k - l) = 0``, i.e. ``mu - l`` is an eigenvalue of
    ``-(L + c D)`` (modes vanishing at the pinned node drop out of (eqnx22) but remain roots).

    Parameters
    ----------
    net : PinnedNetwork
    branches : iterable of int
        Lambert-W branches ``k``.
    dps : int, optional
        Compute ``eig(A - c D)`` with :func:`mpmath.eig` and the roots with the lambdified
        :func:`pinsym.symbolic.lambert_root` at this precision (an object array of ``mpc``).

    Returns
    -------
    numpy.ndarray, complex (object of ``mpc`` with ``dps``), shape ``(len(branches), n)``
        ``roots[b, i]`` for branch ``branches[b]`` and ``mu_i`` (sorted by decreasing real part,
        then imaginary part).  The principal branch holds the rightmost root of each ``mu``.
        If ``tau = 0`` the roots are ``mu - l`` (branch-0 row; other rows ``nan``).  ``mu = 0``
        (e.g. a Laplacian mode vanishing on the pinned nodes) gives a root ``-l`` on branch 0
        only: the other rows are ``-inf``, or large negative finite numbers when rounding makes
        ``mu`` a tiny nonzero number (use ``dps`` to tell them apart).

    Raises
    ------
    AssumptionError
        If ``tau_r != tau_p`` or the in-degrees ``L_ii`` are not all equal.

    Examples
    --------
    >>> import numpy as np
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork(np.zeros((1, 1)), pinned=[0], c=1.0, tau_r=1.0, tau_p=1.0)
    >>> complex(lambert_w_roots(net, branches=[0])[0, 0])          # W_0(-1): y' = -y(t - 1)
    (-0.318131505204764...+1.33723570143068...j)
    """
    tau = net.tau_p
    if abs(net.tau_r - tau) > 1e-12 * max(1.0, tau):
        raise AssumptionError("Proposition single_pin_thm2 needs tau_r = tau_p; got "
                              f"tau_r = {net.tau_r!r}, tau_p = {tau!r}")
    deg = net.degrees
    l = float(deg.mean())
    if deg.max() - deg.min() > 1e-12 * max(1.0, abs(l)):
        raise AssumptionError("Proposition single_pin_thm2 needs a normalised Laplacian, L_ii = l for "
                              f"all i; got degrees from {deg.min()!r} to {deg.max()!r}")
    branches = [int(b) for b in branches]
    M = dense_A(net) - net.c * np.diag(net.pinned_mask)
    if dps is not None:
        return _lambert_w_roots_mp(M, l, tau, branches, _v.dps(dps, default=30))
    mus = np.linalg.eigvals(M).astype(complex)
    mus = mus[np.lexsort((-mus.imag, -mus.real))]
    out = np.full((len(branches), net.n), np.nan, dtype=complex)
    if tau == 0:
        for r, b in enumerate(branches):
            if b == 0:
                out[r] = mus - l
        return out
    arg = mus * tau * np.exp(l * tau)
    for r, b in enumerate(branches):
        with np.errstate(all="ignore"):
            out[r] = scipy.special.lambertw(arg, k=b) / tau - l
    return out


def _lambert_w_roots_mp(M, l, tau, branches, dps):
    from .. import symbolic as sy  # (imported when first needed: sympy costs 0.7 s of import pinsym)

    root = sy.lambdified("lambert_root")      # (mu, tau, l, k)
    with mp.workdps(dps):
        E = mp.eig(mp.matrix(M.tolist()), left=False, right=False)
        mus = sorted((mp.mpc(e) for e in E), key=lambda e: (-mp.re(e), -mp.im(e)))
        out = np.full((len(branches), len(mus)), mp.mpc(mp.nan), dtype=object)
        for r, b in enumerate(branches):
            for i, m_ in enumerate(mus):
                if tau == 0:
                    if b == 0:
                        out[r, i] = m_ - l
                else:
                    out[r, i] = mp.mpc(root(m_, mp.mpf(tau), mp.mpf(l), b))
        return out
