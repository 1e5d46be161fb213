"""Pinning a single node (Section IV of Lu & Atay [1]_): Proposition single_pin_thm1
(Proposition single_pin_thm2 is in :mod:`pinsym.criteria.lambert`).

=================================  ==========================================================
:func:`single_pin_delay_bound`     Proposition single_pin_thm1: ``tau_p^M``, ``omega``, ``Z``
:func:`single_pin_delay_curve`     the same for many ``c`` (modal data computed once)
:func:`single_pin_modal_weights`   eigenvalues ``theta_i`` and weights ``xi_i zeta_i`` of (chsing)
:class:`SinglePinBound`            one ``tau_p^M`` with its secular roots, in ``dps`` digits
:class:`SinglePinCurve`            ``tau_p^M(c)`` as float arrays
=================================  ==========================================================


References
----------
.. [1] W. Lu, F. M. Atay, "Local pinning of networks of multi-agent systems with
   transmission and pinning delays", IEEE Trans. Automat. Control.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import math

import mpmath as mp
import numpy as np

from .. import _validate as _v
from ..errors import AssumptionError, ConvergenceError, ParameterError, PinnedSetError, PinsymError
from ._common import dense_L, left_perron

__all__ = ["SinglePinBound", "SinglePinCurve", "single_pin_delay_bound", "single_pin_delay_bounds",
           "single_pin_delay_curve", "single_pin_modal_weights"]

if TYPE_CHECKING:
    from collections.abc import Iterable

    from ..model import PinnedNetwork


#: Eigenvalues of ``L`` closer than ``GROUP_RTOL * max(1, max theta)`` are one mode of (chsing).
GROUP_RTOL = 1e-9


#: Modal weights below this (they sum to 1) are modes that vanish on the pinned node.
WEIGHT_ATOL = 1e-13


#: ``max |Im theta| / max(1, max |theta|)`` above which ``L`` has no real spectrum.
REAL_SPECTRUM_RTOL = 1e-9


#: Condition number of the eigenvector matrix above which ``L`` is taken as not diagonalisable.
DIAGONALISABLE_COND = 1e12


@dataclass(frozen=True)
class SinglePinBound:
    """Result of :func:`single_pin_delay_bound`.

    Attributes
    ----------
    tau_p : mpmath.mpf
        ``tau_p^M``: the smallest pinning delay at which (chsing) has a root ``j omega``,
        ``min(taus)``.  By Proposition single_pin_thm1 the system is stable for every pinning
        delay below it.
    omega : mpmath.mpf
        The crossing frequency ``sqrt(z) > 0`` at ``tau_p``.
    Z : tuple of mpmath.mpf
        All positive roots ``z = omega**2`` of (eqnx2)/(eqnx3), ascending.
    taus : tuple of mpmath.mpf
        For each ``z`` in ``Z``, the smallest ``tau > 0`` solving (TT):
        ``omega tau = atan2(b, -a) mod 2 pi`` (``= acos(-a)`` when ``b > 0``).
    tau_p_paper : mpmath.mpf
        Eq. (tauPP) as printed: ``acos(-a(sqrt(max Z))) / sqrt(max Z)``.
    max_z_is_min : bool
        Whether the paper's "take ``max Z``" step gives ``tau_p`` (to ``10**(8 - dps)``).
    unique_root_proved : bool
        ``True`` when all partial-fraction coefficients ``gammas >= 0``: then ``a**2 + b**2``
        decreases strictly on ``z > 0`` and ``Z`` has exactly one element (see Notes of
        :func:`single_pin_delay_bound`).
    thetas, weights : tuple of mpmath.mpf
        Distinct eigenvalues of ``L`` (``thetas[0] = 0``) with nonzero modal weight and the
        summed weights ``xi_i zeta_i`` used in (AB).
    gammas : tuple of mpmath.mpf
        ``a**2 + b**2 = c**2 sum_k gammas[k] / (z + thetas[k]**2)``.
    pinned, c, reading, dps
        The pinned node, pinning strength, weight reading and precision used.
    """

    tau_p: object
    omega: object
    Z: tuple
    taus: tuple
    tau_p_paper: object
    max_z_is_min: bool
    unique_root_proved: bool
    thetas: tuple
    weights: tuple
    gammas: tuple
    pinned: int
    c: float
    reading: str
    dps: int

    def __repr__(self):
        return (f"SinglePinBound(tau_p={float(self.tau_p):.10g}, omega={float(self.omega):.10g}, "
                f"|Z|={len(self.Z)}, pinned={self.pinned}, c={self.c:g}, reading={self.reading!r}, "
                f"dps={self.dps})")


@dataclass(frozen=True, repr=False)
class SinglePinCurve:
    """Result of :func:`single_pin_delay_curve`: ``tau_p^M(c)`` as float arrays.

    Attributes
    ----------
    c, tau_p, omega, tau_p_paper : ndarray of float
        The pinning strengths and, for each, ``tau_p^M``, its crossing frequency and eq.
        (tauPP) as printed (see :class:`SinglePinBound`).
    max_z_is_min, unique_root_proved : ndarray of bool
    pinned : int
    reading : str
    dps : int
    bounds : tuple of SinglePinBound
        The full results in ``dps`` digits; the curve is also a sequence of them
        (``curve[i]``, ``len(curve)``, iteration), as it was a list before.
    """

    c: np.ndarray
    tau_p: np.ndarray
    omega: np.ndarray
    tau_p_paper: np.ndarray
    max_z_is_min: np.ndarray
    unique_root_proved: np.ndarray
    pinned: int
    reading: str
    dps: int
    bounds: tuple

    @classmethod
    def from_bounds(cls, bounds, pinned, reading, dps):
        """The curve of a sequence of :class:`SinglePinBound`."""
        def arr(name, dtype=float):
            return np.array([getattr(b, name) for b in bounds], dtype=dtype)

        return cls(c=arr("c"), tau_p=arr("tau_p"), omega=arr("omega"), tau_p_paper=arr("tau_p_paper"),
                   max_z_is_min=arr("max_z_is_min", bool), unique_root_proved=arr("unique_root_proved", bool),
                   pinned=int(pinned), reading=reading, dps=int(dps), bounds=tuple(bounds))

    def __len__(self):
        return len(self.bounds)

    def __getitem__(self, i):
        return self.bounds[i]

    def __iter__(self):
        return iter(self.bounds)

    def __repr__(self):
        if not len(self):
            return f"SinglePinCurve(empty, pinned={self.pinned})"
        return (f"SinglePinCurve({len(self)} points, c in [{self.c.min():g}, {self.c.max():g}], "
                f"tau_p^M in [{self.tau_p.min():.6g}, {self.tau_p.max():.6g}], pinned={self.pinned}, "
                f"reading={self.reading!r})")

    def plot(self, ax=None, **kwargs):
        """Draw ``tau_p^M`` against ``c`` on ``ax`` (default: the current axes); returns ``ax``."""
        import matplotlib.pyplot as plt

        ax = plt.gca() if ax is None else ax
        kwargs.setdefault("label", r"$\tau_p^M$")
        ax.plot(self.c, self.tau_p, **kwargs)
        return ax


def single_pin_modal_weights(net: PinnedNetwork, reading: str = "derived",
                             eig_dps: int | None = None) -> tuple[np.ndarray | list, np.ndarray | list]:
    """Eigenvalues ``theta_i`` of ``L`` and the weights ``xi_i zeta_i`` of (chsing).

    Parameters
    ----------
    net : PinnedNetwork
        Exactly one pinned node ``q`` (``tau_r`` is not used here).
    reading : {"derived", "printed"}
        ``"derived"`` (default): the residues of ``u_q^T (lam I + L)^{-1} u_q`` at
        ``lam = -theta_i``, i.e. ``w_i = V[q, i] (V^{-1})[i, q]`` (``q``-th components of the
        ``i``-th right and left eigenvectors), so that (chsing) equals (eqnx1).
        ``"printed"``: the paper's wording of (eqnx11) and Proposition single_pin_thm1,
        ``zeta`` = the left eigenvector of the zero eigenvalue with ``sum zeta = 1`` and
        ``xi`` = the right one (``= 1``), so ``w_i = zeta_i``, paired with the eigenvalues
        sorted ascending and the zero moved to position ``q`` ("sorted so that
        ``theta_q = 0``").  For undirected graphs this is ``w_i = 1/n`` (the paper's example).
    eig_dps : int, optional
        Compute the eigen-decomposition with mpmath at this precision (slow; for references).

    Returns
    -------
    theta, weights : numpy arrays (float), or lists of ``mpf`` when ``eig_dps`` is given

    Raises
    ------
    AssumptionError
        If not exactly one node is pinned, ``L`` has non-real eigenvalues, or ``L`` is not
        diagonalisable.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.path_graph(3), pinned=[1])
    >>> th, wt = single_pin_modal_weights(net)
    >>> np.round(th, 12).tolist(), np.round(wt, 12).tolist()
    ([0.0, 1.0, 3.0], [0.333333333333, 0.0, 0.666666666667])
    """
    if net.m != 1:
        raise AssumptionError(f"exactly one pinned node is needed; got pinned = {list(net.pinned)}")
    _v.choice("reading", reading, ("derived", "printed"))
    q = net.pinned[0]
    L = dense_L(net)
    if eig_dps is not None:
        return _modal_weights_mp(L, q, reading, _v.dps(eig_dps, default=30))
    return _node_weights(_eigen(L), q, reading, L)


def _eigen(L):
    """``(theta, V, Vi)``: the eigen-decomposition ``L = V diag(theta) Vi`` (LAPACK), real
    spectrum and diagonalisability checked, eigenvalues ascending."""
    if np.array_equal(L, L.T):
        th, V = np.linalg.eigh(L)
        return th, V, V.T
    th, V = np.linalg.eig(L)
    scale = max(1.0, float(np.abs(th).max()))
    if np.abs(th.imag).max() > REAL_SPECTRUM_RTOL * scale:
        raise AssumptionError("L must have a real spectrum (Proposition single_pin_thm1); got an "
                              f"eigenvalue {th[np.argmax(np.abs(th.imag))]:.6g}")
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > DIAGONALISABLE_COND:
        raise AssumptionError("L must be diagonalisable (Proposition single_pin_thm1); its "
                              f"eigenvector matrix has condition number {cond:.3g}")
    order = np.argsort(th.real)
    th, V = th.real[order], V[:, order]
    return th, V, np.linalg.inv(V)


def _node_weights(eigen, q, reading, L):
    """The modal weights of node ``q`` as the single pinned node (see
    :func:`single_pin_modal_weights`), from :func:`_eigen`."""
    th, V, Vi = eigen
    wt = np.real(V[q, :] * Vi[:, q])
    order = np.argsort(th)
    th, wt = th[order], wt[order]
    if reading == "printed":
        psi = left_perron(L)
        rest = list(th[1:])
        th = np.array(rest[:q] + [th[0]] + rest[q:])
        wt = psi
    return th, wt


def single_pin_delay_bound(net: PinnedNetwork, dps: int = 30, reading: str = "derived",
                           eig_dps: int | None = None) -> SinglePinBound:
    """Proposition single_pin_thm1: the pinning-delay bound ``tau_p^M`` for one pinned node.

    Parameters
    ----------
    net : PinnedNetwork
        Exactly one pinned node, ``tau_r = 0``, ``c > 0``, ``L`` irreducible, diagonalisable,
        with real spectrum.  ``net.tau_p`` is not used.
    dps : int
        Decimal digits of the secular-equation solve (default 30).
    reading : {"derived", "printed"}
        Modal weights; see :func:`single_pin_modal_weights`.
    eig_dps : int, optional
        Also compute the eigen-decomposition at this precision (else: LAPACK, double).

    Returns
    -------
    SinglePinBound

    Raises
    ------
    AssumptionError
        Naming the hypothesis of Proposition single_pin_thm1 that fails.
    ParameterError
        If ``c == 0`` or ``dps`` is invalid.

    Notes
    -----
    With the modal weights ``W_k`` of the distinct eigenvalues ``theta_k`` (``theta_0 = 0``),
    (AB) gives ``a - j b = c sum_k W_k / (j omega + theta_k)``, and the partial fractions
    (:func:`pinsym.symbolic.secular_partial_fractions`)
    ``a**2 + b**2 = c**2 [W_0**2 / z + sum_{k>=1} gamma_k / (z + theta_k**2)]``,
    ``gamma_k = 2 theta_k W_k sum_l W_l / (theta_k + theta_l)``, all poles at ``z <= 0``.

    If every ``gamma_k >= 0`` -- always for undirected graphs (``W_k >= 0``) -- the left
    side decreases strictly from ``+inf`` to 0 on ``z > 0``, so ``Z`` has exactly one
    element; it lies in ``[c**2 W_0**2, c**2]`` (``sum_k gamma_k = (sum_k W_k)**2 = 1``) and a
    safeguarded Newton iteration finds it (``unique_root_proved``).  Otherwise the roots lie
    in a proved interval ``[z_lo, z_hi]``, and the candidates are the positive real
    eigenvalues of the ``m x m`` diagonal-plus-rank-one matrix
    ``-diag(theta_k**2) + c**2 gamma 1^T`` (its characteristic polynomial is the secular
    polynomial, degree ``m`` = number of modes, not ``2n``) together with the sign changes of
    a 4000-point log scan of that interval; each is polished at ``dps`` and duplicates are
    merged.  (:func:`mpmath.polyroots` on the degree-100 polynomial of an ``n = 100`` graph
    did not converge in 100 steps and took 20 s, hence this route.)  The eigen-data come from
    LAPACK unless ``eig_dps`` is given, so for large ``n`` the result is accurate to about
    ``1e-13`` relative (times the conditioning of the eigenvectors) whatever ``dps``.

    For each ``z``, (TT) fixes ``omega tau`` modulo ``2 pi``; the smallest crossing delay is
    ``min_z tau(z)``.  The paper takes ``max Z`` and ``acos(-a)``: both agree with the minimum
    when all ``W_k >= 0`` (``a`` decreases in ``z``, ``b > 0``); ``max_z_is_min`` reports it.
    The paper's remark that ``tau_p^M`` does not depend on the pinned node holds for the
    ``"printed"`` weights on undirected graphs (all ``1/n``) but not for the derived ones.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.path_graph(2), pinned=[0], c=2.0)
    >>> r = single_pin_delay_bound(net, dps=25)
    >>> r.Z     # c**2 (z + 1) = z (z + 4)  ->  z = 2 (c = 2)
    (mpf('2.0'),)
    >>> print(mp.nstr(r.tau_p, 15), r.unique_root_proved, r.max_z_is_min)
    1.35102171771208 True True
    """
    _check_single_pin(net)
    th, wt = single_pin_modal_weights(net, reading=reading, eig_dps=eig_dps)
    dps = _v.dps(dps, default=30)
    prep = _single_pin_prepare(_group_modes(th, wt), dps)
    return _single_pin_solve(prep, net.c, dps, net.pinned[0], reading)


def single_pin_delay_bounds(net: PinnedNetwork, nodes: Iterable[int] | None = None, dps: int | None = 15,
                            reading: str = "derived") -> list[SinglePinBound]:
    """:func:`single_pin_delay_bound` for each of ``nodes`` as the single pinned node.

    One eigen-decomposition of ``L`` serves every node (only the modal weights depend on the
    node), and the partial-fraction coefficients ``gammas`` are formed in double precision
    (from double-precision eigen-data, as :func:`single_pin_delay_bound` does by default), so
    a column of ``tau_p^M`` over all 100 nodes of the paper's network takes a fraction of a
    second.  The results agree with :func:`single_pin_delay_bound` to about ``1e-13``
    relative (``tests/test_design.py``).

    Parameters
    ----------
    net : PinnedNetwork
        As in :func:`single_pin_delay_bound`, except that its pinned set is not used.
    nodes : iterable of int, optional
        Node indices (default: every node).
    dps : int or None
        Digits of the secular-equation solve (default 15).  ``None``: double precision
        throughout (the fields are floats, not ``mpf``), for nodes whose ``gammas`` are all
        ``>= 0`` (undirected graphs); the others are solved at 15 digits.
    reading : {"derived", "printed"}

    Returns
    -------
    list of SinglePinBound
        In the order of ``nodes``.

    Raises
    ------
    AssumptionError, ParameterError
        As :func:`single_pin_delay_bound`.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.path_graph(3), c=2.0)
    >>> [round(float(b.tau_p), 10) for b in single_pin_delay_bounds(net)]   # ends alike
    [1.2525657581, 2.3827546223, 1.2525657581]
    """
    nodes = list(range(net.n)) if nodes is None else [int(q) for q in nodes]
    if not nodes:
        return []
    for q in nodes:
        if not 0 <= q < net.n:
            raise PinnedSetError(f"nodes: {q} is not a node index in 0..{net.n - 1}")
    _check_single_pin(net.replace(pinned=[nodes[0]]))
    _v.choice("reading", reading, ("derived", "printed"))
    fast = dps is None
    dps = 15 if fast else _v.dps(dps, default=15)
    L = dense_L(net)
    eigen = _eigen(L)
    out = []
    for q in nodes:
        if fast:
            b = _float_bound(*_node_weights(eigen, q, reading, L), net.c, q, reading)
            if b is not None:
                out.append(b)
                continue
        modes = _group_modes(*_node_weights(eigen, q, reading, L))
        prep = _single_pin_prepare(modes, dps, exact=False)
        out.append(_single_pin_solve(prep, net.c, dps, q, reading, guess=_float_secular_root(prep, net.c)))
    return out


def _float_bound(th, wt, c, q, reading):
    """:class:`SinglePinBound` in double precision when every ``gamma >= 0`` (else ``None``):
    the same steps as :func:`_single_pin_solve` -- modes grouped, (eqnx3)'s unique root, (TT)."""
    th, wt = np.asarray(th, dtype=float), np.asarray(wt, dtype=float)
    scale = max(1.0, float(np.abs(th).max()))
    order = np.argsort(th)
    th, wt = th[order], wt[order]
    brk = np.flatnonzero(np.diff(th) > GROUP_RTOL * scale) + 1
    starts = np.concatenate([[0], brk])
    thk = np.add.reduceat(th, starts) / np.diff(np.append(starts, th.size))
    Wk = np.add.reduceat(wt, starts)
    if abs(thk[0]) > 1e-8 * scale:
        raise PinsymError(f"L: expected a zero eigenvalue, the smallest is {float(thk[0])!r}")
    thk[0] = 0.0
    keep = np.concatenate([[True], np.abs(Wk[1:]) > WEIGHT_ATOL])
    thk, Wk = thk[keep], Wk[keep]
    with np.errstate(divide="ignore"):
        C = 1.0 / (thk[:, None] + thk[None, :])
    gam = np.concatenate([[Wk[0] ** 2], 2 * thk[1:] * Wk[1:] * (C[1:, :] @ Wk)])
    if (gam < 0).any():
        return None
    z = _float_secular_root((None, None, gam, thk ** 2), c)
    if z is None:
        return None
    wz = math.sqrt(z)
    S = np.sum(Wk / (1j * wz + thk))
    a, b = c * S.real, -c * S.imag
    ph = math.atan2(b, -a)
    if ph <= 0:
        ph += 2 * math.pi
    tau = ph / wz
    paper = math.acos(max(-1.0, min(1.0, -a))) / wz
    return SinglePinBound(tau_p=tau, omega=wz, Z=(z,), taus=(tau,), tau_p_paper=paper,
                          max_z_is_min=bool(abs(paper - tau) <= 1e-8 * abs(tau)), unique_root_proved=True,
                          thetas=tuple(thk.tolist()), weights=tuple(Wk.tolist()), gammas=tuple(gam.tolist()),
                          pinned=int(q), c=float(c), reading=reading, dps=None)


def _float_secular_root(prep, c):
    """The root of (eqnx3) in double precision when all ``gammas >= 0`` (else ``None``):
    bisection on the logarithm of ``z``, then Newton, both safeguarded by the bracket
    ``[c**2 W_0**2, c**2]``; a starting point for the multiprecision solve."""
    g = np.array([float(x) for x in prep[2]])
    d = np.array([float(x) for x in prep[3]])
    if (g < 0).any():
        return None
    c2 = float(c) ** 2
    lo, hi = c2 * g[0], c2
    if not 0 < lo < hi:
        return None
    f = lambda z: c2 * np.sum(g / (z + d)) - 1  # noqa: E731
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if f(mid) > 0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-6 * hi:
            break
    z = math.sqrt(lo * hi)
    for _ in range(20):
        step = f(z) / (-c2 * np.sum(g / (z + d) ** 2))
        zn = z - step
        if not lo <= zn <= hi:
            break
        z = zn
        if abs(step) <= 1e-15 * z:
            break
    return z


def single_pin_delay_curve(net: PinnedNetwork, cs: Iterable[float], dps: int = 30, reading: str = "derived",
                           eig_dps: int | None = None) -> SinglePinCurve:
    """:func:`single_pin_delay_bound` for every ``c`` in ``cs`` (the eigen-data are computed once).

    Parameters
    ----------
    net : PinnedNetwork
        As in :func:`single_pin_delay_bound` (its ``c`` is not used).
    cs : iterable of float
        Pinning strengths, each ``> 0``.
    dps, reading, eig_dps
        As in :func:`single_pin_delay_bound`.

    Returns
    -------
    SinglePinCurve
        Float arrays ``c``, ``tau_p``, ``omega``, ...; also a sequence of the
        :class:`SinglePinBound` of each ``c``.

    Raises
    ------
    AssumptionError, ParameterError
        As :func:`single_pin_delay_bound`, for the network or any ``c`` in ``cs``.

    See Also
    --------
    single_pin_delay_bound : one value of ``c``.
    pinsym.delay_margin : the exact first crossing, to compare with.

    Examples
    --------
    >>> import networkx as nx
    >>> from pinsym import PinnedNetwork
    >>> net = PinnedNetwork.from_graph(nx.path_graph(4), pinned=[0], c=1.0)
    >>> curve = single_pin_delay_curve(net, [0.5, 1.0, 2.0])
    >>> np.round(curve.tau_p, 6).tolist()
    [13.038554, 3.845478, 1.23376]
    >>> curve
    SinglePinCurve(3 points, c in [0.5, 2], tau_p^M in [1.23376, 13.0386], pinned=0, reading='derived')
    """
    _check_single_pin(net)
    th, wt = single_pin_modal_weights(net, reading=reading, eig_dps=eig_dps)
    dps = _v.dps(dps, default=30)
    prep = _single_pin_prepare(_group_modes(th, wt), dps)
    out = []
    for cval in cs:
        cval = _v.real("c", cval, minimum=0, strict=True, keep_mpf=True)
        out.append(_single_pin_solve(prep, cval, dps, net.pinned[0], reading))
    return SinglePinCurve.from_bounds(out, net.pinned[0], reading, dps)


def _check_single_pin(net):
    if net.m != 1:
        raise AssumptionError("Proposition single_pin_thm1 needs exactly one pinned node; got "
                              f"pinned = {list(net.pinned)}")
    if net.tau_r != 0:
        raise AssumptionError("Proposition single_pin_thm1 needs tau_r = 0 (no transmission delay); "
                              f"got tau_r = {net.tau_r!r}")
    if net.c <= 0:
        raise ParameterError(f"c: the pinning strength must be > 0, got {net.c!r}")
    comps = net.source_components()
    if len(comps) != 1 or len(comps[0]) != net.n:
        raise AssumptionError("Proposition single_pin_thm1 needs L irreducible (a strongly connected "
                              f"graph); the source components are {comps[:5]}")


def _group_modes(th, wt):
    """Merge equal eigenvalues (summing weights), drop zero weights; ``theta_0 = 0`` first."""
    use_mp = not isinstance(th, np.ndarray)
    thf = np.array([float(x) for x in th])
    order = np.argsort(thf)
    scale = max(1.0, float(np.abs(thf).max()))
    groups = []
    for i in order:
        if groups and thf[i] - thf[groups[-1][-1]] <= GROUP_RTOL * scale:
            groups[-1].append(i)
        else:
            groups.append([i])
    thetas, weights = [], []
    for g in groups:
        if use_mp:
            tk = mp.fsum(th[i] for i in g) / len(g)
            wk = mp.fsum(wt[i] for i in g)
        else:
            tk = mp.mpf(float(np.mean(thf[g])))
            wk = mp.mpf(float(np.sum([wt[i] for i in g])))
        thetas.append(tk)
        weights.append(wk)
    if abs(thetas[0]) > 1e-8 * scale:
        raise PinsymError(f"L: expected a zero eigenvalue, the smallest is {float(thetas[0])!r}")
    thetas[0] = mp.mpf(0)
    keep = [0] + [i for i in range(1, len(thetas)) if abs(weights[i]) > WEIGHT_ATOL]
    return [thetas[i] for i in keep], [weights[i] for i in keep]


def _single_pin_prepare(modes, dps, exact=True):
    """Partial-fraction data ``(thetas, W, gammas, thetas**2)`` of (eqnx3), independent of ``c``;
    ``exact=False`` forms ``gammas`` in double precision (one matrix product, not ``m**2``
    multiprecision divisions)."""
    th, W = modes
    m = len(th)
    if not exact:
        thf = np.array([float(x) for x in th])
        Wf = np.array([float(x) for x in W])
        with np.errstate(divide="ignore"):
            C = 1.0 / (thf[:, None] + thf[None, :])
        gf = 2 * thf[1:] * Wf[1:] * (C[1:, :] @ Wf)
        with mp.workdps(dps + 10):
            gam = [mp.mpf(W[0]) ** 2] + [mp.mpf(float(g)) for g in gf]
            th = [mp.mpf(x) for x in th]
            return th, [mp.mpf(x) for x in W], gam, [x * x for x in th]
    with mp.workdps(dps + 10):
        th = [mp.mpf(x) for x in th]
        W = [mp.mpf(x) for x in W]
        gam = [W[0] ** 2]
        for kk in range(1, m):
            Sk = mp.fsum(W[j] / (th[kk] + th[j]) for j in range(m))
            gam.append(2 * th[kk] * W[kk] * Sk)
        return th, W, gam, [x * x for x in th]


def _single_pin_solve(prep, c, dps, q, reading, guess=None):
    th, W, gam, d = prep
    with mp.workdps(dps + 10):
        c = mp.mpf(c)
        c2 = c * c

        def f(zz):
            return c2 * mp.fsum(g / (zz + dk) for g, dk in zip(gam, d)) - 1

        def df(zz):
            return -c2 * mp.fsum(g / (zz + dk) ** 2 for g, dk in zip(gam, d))

        unique = all(g >= 0 for g in gam)
        if unique:
            lo, hi = c2 * W[0] ** 2, c2
            if guess is not None:       # a double-precision root: bracket it tightly
                glo, ghi = mp.mpf(guess) * (1 - mp.mpf(1e-12)), mp.mpf(guess) * (1 + mp.mpf(1e-12))
                if lo <= glo and ghi <= hi and f(glo) >= 0 >= f(ghi):
                    lo, hi = glo, ghi
            Z = [_newton_bracketed(f, df, lo, hi)]
        else:
            Z = _all_positive_roots(f, df, gam, d, c2)
        taus, paper = [], None
        for zz in Z:
            wz = mp.sqrt(zz)
            S = mp.fsum(Wk / (mp.mpc(0, wz) + tk) for Wk, tk in zip(W, th))
            a, b = c * mp.re(S), -c * mp.im(S)
            ph = mp.atan2(b, -a)
            if ph <= 0:
                ph += 2 * mp.pi
            taus.append(ph / wz)
            if zz == Z[-1]:
                paper = mp.acos(max(-1, min(1, -a))) / wz
        i = min(range(len(Z)), key=lambda j: taus[j])
        tol = mp.mpf(10) ** (8 - dps)
        max_z_is_min = abs(paper - taus[i]) <= tol * abs(taus[i])
    with mp.workdps(dps):
        rnd = lambda x: +x  # noqa: E731
        return SinglePinBound(
            tau_p=rnd(taus[i]), omega=rnd(mp.sqrt(Z[i])), Z=tuple(rnd(x) for x in Z),
            taus=tuple(rnd(x) for x in taus), tau_p_paper=rnd(paper), max_z_is_min=bool(max_z_is_min),
            unique_root_proved=bool(unique), thetas=tuple(rnd(x) for x in th),
            weights=tuple(rnd(x) for x in W), gammas=tuple(rnd(x) for x in gam), pinned=int(q),
            c=float(c), reading=reading, dps=dps)


def _newton_bracketed(f, df, lo, hi):
    """Root of a decreasing ``f`` with ``f(lo) >= 0 >= f(hi)``: Newton, bisection as a safeguard."""
    flo, fhi = f(lo), f(hi)
    if flo < 0 or fhi > 0:
        raise ConvergenceError("single_pin_delay_bound: the secular root is not bracketed",
                               {"lo": lo, "hi": hi, "f(lo)": flo, "f(hi)": fhi})
    x = lo
    tol = mp.mpf(10) ** (-mp.mp.dps + 5)
    for it in range(500):
        fx = f(x)
        if fx == 0:
            return x
        if fx > 0:
            lo = x
        else:
            hi = x
        step = fx / df(x)
        xn = x - step
        if not (lo < xn < hi):
            xn = mp.sqrt(lo * hi) if lo > 0 else (lo + hi) / 2
        if abs(xn - x) <= tol * abs(xn) or hi - lo <= tol * abs(hi):
            return xn
        x = xn
    raise ConvergenceError("single_pin_delay_bound: Newton on (eqnx3) did not converge",
                           {"iterations": 500, "bracket": (lo, hi)})


def _all_positive_roots(f, df, gam, d, c2):
    """All positive roots of ``c**2 sum gam_k / (z + d_k) = 1`` (``gam`` of mixed sign).

    Every root lies in ``[z_lo, z_hi]`` with ``z_hi = c**2 sum |gam_k|`` (beyond it the sum is
    ``< 1``) and ``z_lo = c**2 gam_0 / (1 + c**2 sum_{k>=1} |gam_k| / d_k)`` (below it the
    ``gam_0 / z`` term alone exceeds 1 plus the rest).  Candidates: the eigenvalues of
    ``-diag(d) + c**2 gam 1^T`` (the ``m`` roots of the secular polynomial, by a
    backward-stable eigensolver) and the sign changes of ``f`` on a log grid of
    ``[z_lo, z_hi]``; each is polished at the working precision and duplicates are merged.
    """
    gf = np.array([float(g) for g in gam])
    df_ = np.array([float(x) for x in d])
    cf2 = float(c2)
    z_hi = cf2 * np.abs(gf).sum()
    z_lo = cf2 * gf[0] / (1 + cf2 * np.sum(np.abs(gf[1:]) / df_[1:]))
    M = -np.diag(df_) + cf2 * np.outer(gf, np.ones(len(df_)))
    ev = np.linalg.eigvals(M)
    seeds = [("point", mp.mpf(float(e.real))) for e in ev
             if e.real > 0 and abs(e.imag) <= 1e-6 * max(1.0, abs(e))]
    zs = np.geomspace(z_lo * (1 - 1e-9), z_hi * (1 + 1e-9), 4000)
    with np.errstate(all="ignore"):
        fz = cf2 * (gf[None, :] / (zs[:, None] + df_[None, :])).sum(axis=1) - 1
    for i in np.flatnonzero(np.sign(fz[1:]) != np.sign(fz[:-1])):
        seeds.append(("bracket", (mp.mpf(zs[i]), mp.mpf(zs[i + 1]))))
    roots = []
    close = mp.mpf(10) ** (-mp.mp.dps // 2)
    for kind, seed in seeds:
        r = None
        if kind == "bracket":
            lo, hi = seed
            if f(lo) * f(hi) <= 0:
                sgn = 1 if f(lo) >= 0 else -1
                r = _newton_bracketed(lambda x: sgn * f(x), lambda x: sgn * df(x), lo, hi)
        else:
            try:
                r = mp.re(mp.findroot(f, seed, df=df, solver="newton"))
            except (ValueError, ZeroDivisionError):
                r = None
        if r is None or r <= 0 or abs(f(r)) > close:
            continue
        if all(abs(r - x) > close * r for x in roots):
            roots.append(r)
    if not roots:
        raise ConvergenceError("single_pin_delay_bound: no positive root of (eqnx3) was found "
                               "(there is always one: a**2 + b**2 -> inf as z -> 0)",
                               {"eigenvalues": ev.tolist(), "z_lo": z_lo, "z_hi": z_hi})
    return sorted(roots)


def _modal_weights_mp(L, q, reading, dps):
    with mp.workdps(dps):
        M = mp.matrix(L.tolist())
        n = L.shape[0]
        if np.array_equal(L, L.T):
            E, Q = mp.eigsy(M)
            th = [E[i] for i in range(n)]
            wt = [Q[q, i] ** 2 for i in range(n)]
        else:
            E, ER = mp.eig(M)
            if max(abs(mp.im(e)) for e in E) > mp.mpf(REAL_SPECTRUM_RTOL) * max(1, max(abs(e) for e in E)):
                raise AssumptionError("L must have a real spectrum (Proposition single_pin_thm1)")
            EL = mp.inverse(ER)
            th = [mp.re(E[i]) for i in range(n)]
            wt = [mp.re(ER[q, i] * EL[i, q]) for i in range(n)]
        order = sorted(range(n), key=lambda i: th[i])
        th, wt = [th[i] for i in order], [wt[i] for i in order]
        if reading == "printed":
            psi = [mp.mpf(float(x)) for x in left_perron(L)]
            rest = th[1:]
            th = rest[:q] + [th[0]] + rest[q:]
            wt = psi
        return th, wt
