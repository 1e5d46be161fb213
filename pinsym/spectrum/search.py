"""The global search: collocation eigenvalues by shift-invert Arnoldi, clustered and polished.

Private module of :mod:`pinsym.spectrum`.  :class:`_Search` finds the ``k`` rightmost roots of
one network in steps that hand each other records:

1. :meth:`_Search._converge` doubles the number ``N`` of collocation intervals
   (:mod:`~pinsym.spectrum.collocation`) until an :meth:`_Search._explore` of it returns polished
   roots that agree with their collocation estimates;
2. :meth:`_Search._explore` runs Arnoldi at the shifts (:class:`_ArnoldiRuns`, one
   :class:`ArnoldiRun` each), groups the collocation eigenvalues and polishes the rightmost
   groups (:mod:`~pinsym.spectrum.polish`), and returns an :class:`Exploration`;
3. :meth:`_Search._certify` compares the argument-principle count
   (:class:`~pinsym.spectrum.certificate.Certificate`) right of a line in the gap below the
   roots with the roots found there, and explores more shifts until they agree; without the
   certificate :meth:`_Search._uncovered` places a few more discs over the root box instead.

===============================  ==================================================================
:class:`_Search`                 the search of one network: :meth:`~_Search.rightmost`
:class:`Exploration`             the result of one exploration (roots, estimates, discs, ...)
:class:`ArnoldiRun`              the collocation eigenvalues of one shift, and its factorisation
:class:`_ArnoldiRuns`            the Arnoldi runs of one search, keyed on ``(N, shift, nev)``
:func:`_gap_alpha`               the counting line in the gap left of the returned roots
:func:`_cluster`                 polished roots merged, with multiplicities
:func:`_cluster_eig`             eigenvalues merged (the delay-free case)
:func:`_take`                    the first ``k`` roots, with the partner of a split pair
:func:`rightmost_from`           the rightmost root from a known one, by the rightward check alone
===============================  ==================================================================
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from .. import _run
from .._delta import LU
from ..errors import ConvergenceError
from .certificate import Certificate
from .collocation import Collocation
from .polish import _RII_MIN_N, _polish, _polish_rii
from .results import CertificateTooCostly, CertificateWarning, Root

__all__ = ["_Search", "Exploration", "ArnoldiRun", "_ArnoldiRuns", "GEOMETRIC_MAX_N", "rightmost_from"]

#: networks below this size get the uncertified search's extra discs if asked
#: (:meth:`_Search._uncovered`; :data:`pinsym.spectrum.UNCERTIFIED_EXTRA_DISCS`)
EXTRA_DISCS_MAX_N = 3000

#: fewest Arnoldi vectors kept between restarts
ARNOLDI_NCV_MIN = 20

#: most restarts of one shift-invert Arnoldi run (the tests' runs take at most 44, a 64 x 64
#: torus; a run that converges to nothing in 2000 took 317 s on a directed ring of 600 nodes,
#: whose roots near the shift lie at distances equal to 1e-4)
ARNOLDI_MAXITER = 300

#: eigenvalues asked of the disc placed where the rightmost collocation eigenvalues are, when
#: no disc converged (:meth:`_Search._explore`)
FALLBACK_NEV = 24

#: ARPACK's relative tolerance for the rightmost eigenvalues (:meth:`Collocation.rightward`)
#: that the uncertified search checks its roots against: estimates, not roots
#: (1e-3: the dominant root of the 1e5-node benchmark network to 4e-4, in 22 s; 1e-4: to
#: 1e-5, in 82 s)
RIGHTWARD_TOL = 1e-3

#: the collocation intervals of that check (at most those of the search): the dominant roots
#: of a delay equation lie on the first branches, ``|Im lam| tau < pi`` or so, which 6
#: Chebyshev intervals resolve to far better than a disc needs; its cost grows faster than
#: ``N^2`` (the step follows the stiffness ``N^2 / tau``, and ARPACK's restarts the step's
#: separation of the rightmost eigenvalues): the benchmark network of 1e5 nodes at
#: ``tau_p = 0.95``, where complex roots crowd 0.005 left of the axis, took 820 s on 8
#: intervals, 53 s on 6 (estimate within 2e-5 of the polished root), 38 s on 4 (1.3e-3 off)
RIGHTWARD_N = 6

#: whether the search without certificate checks its roots against the rightmost collocation
#: eigenvalues (:meth:`_Search._rightward`): on ``benchmarks/bench_coverage.py``'s random
#: networks it missed no dominant root where the four extra discs missed one in 40 networks of
#: 100-400 nodes, at half their time (read at each search, so that the benchmark can unset it)
RIGHTWARD_CHECK = True

#: the second polish of a large network's root (when the first, with the shift's
#: factorisation, strays or stalls) factorises ``Delta`` this far (relative to the scale)
#: right of the estimate
RII_RESHIFT = 1e-3

#: up to this size the multiplicity of a root found more than once is checked against the
#: number of singular values of ``Delta(lam)`` at the rounding level (one dense SVD)
GEOMETRIC_MAX_N = 600


@dataclass(frozen=True)
class ArnoldiRun:
    """The collocation eigenvalues found by shift-invert Arnoldi at one shift.

    Attributes
    ----------
    values : ndarray
        The eigenvalues.
    vectors : ndarray
        Their eigenvectors' first ``n`` components (the value at ``theta = 0``), as columns.
    radius : float
        Every collocation eigenvalue within this distance of the shift is among ``values``
        (``inf``: all of them, from a dense eigen-decomposition).
    factor : LU
        The factorisation of ``S(sigma)`` behind the shift-invert operator.
    """

    values: np.ndarray
    vectors: np.ndarray
    radius: float
    factor: LU


@dataclass(frozen=True)
class Exploration:
    """What one exploration of a collocation found.

    Attributes
    ----------
    roots : tuple of Root
        The polished roots, clustered, sorted by decreasing real part.
    converged : bool
        Whether the first ``k`` polished roots agree with their collocation estimates.
    discs : tuple of (complex, float)
        The Arnoldi shifts and the radii of their discs.
    estimates : tuple of Root
        Collocation estimates (not polished) of roots left of the ``k``-th one.
    below : tuple of float
        Real parts of roots and estimates left of the ``k``-th root.
    coll : Collocation
        The collocation explored.
    nev : int
        Eigenvalues asked of each Arnoldi run.
    """

    roots: tuple
    converged: bool
    discs: tuple
    estimates: tuple
    below: tuple
    coll: Collocation
    nev: int


@dataclass(frozen=True)
class _Group:
    """Collocation eigenvalues that agree to ``1e-9`` relative: the first one's value and vector,
    and how many each Arnoldi run found."""

    est: complex
    vector: np.ndarray
    runs: dict


class _ArnoldiRuns:
    """The Arnoldi runs of one search, computed once per ``(N, shift, nev)`` (the collocation
    matrix depends on ``N`` alone): the certificate's retries explore the same shifts again."""

    def __init__(self, prob):
        self.prob = prob
        self._runs = {}

    def get(self, coll, sigma, nev):
        """The :class:`ArnoldiRun` of ``coll`` at shift ``sigma`` asking for ``nev`` eigenvalues."""
        key = (coll.N, complex(sigma), nev)
        if key not in self._runs:
            self._runs[key] = self._run(coll, sigma, nev)
        return self._runs[key]

    def rightward(self, coll, nev):
        """``coll``'s ``nev`` rightmost eigenvalues (:meth:`Collocation.rightward`), computed once:
        ``(values, vectors, residuals)``."""
        key = (coll.N, "rightward", nev)
        if key not in self._runs:
            self._runs[key] = coll.rightward(nev, tol=RIGHTWARD_TOL)
        return self._runs[key]

    def _run(self, coll, sigma, nev):
        apply, S = coll.shift_invert(sigma)
        size = coll.size
        if size <= max(3 * nev, 200) or (size <= 1500 and nev >= 30):
            # small: dense eigen-decomposition of the collocation matrix, which depends on N
            # alone (the certificate's retries asked for it again at each shift: 52 times,
            # 65 s, for a complete graph of 80 nodes)
            key = (coll.N, "dense")
            if key not in self._runs:
                ev, V = np.linalg.eig(coll.dense_matrix())
                self._runs[key] = (ev, V[: self.prob.n, :])
            ev, V = self._runs[key]
            return ArnoldiRun(ev, V, np.inf, S)
        nev = min(nev, size - 2)
        op = spla.LinearOperator((size, size), matvec=apply, dtype=complex)
        ncv = min(size, max(2 * nev + 1, ARNOLDI_NCV_MIN))
        rng = np.random.default_rng(2024)
        v0 = rng.standard_normal(size) + 0j
        try:
            # tol bounds |d nu| / |nu|, i.e. |d lam| <= tol |lam - sigma|: far below what the
            # polish and the 1e-6 convergence test need
            nu, V = spla.eigs(op, k=nev, which="LM", ncv=ncv, v0=v0, tol=1e-10, maxiter=ARNOLDI_MAXITER)
        except spla.ArpackNoConvergence as exc:
            nu, V = exc.eigenvalues, exc.eigenvectors
            if nu.size == 0:  # no disc: the caller looks elsewhere (or says so)
                return ArnoldiRun(np.zeros(0, dtype=complex), np.zeros((self.prob.n, 0), dtype=complex), 0.0, S)
        lam = sigma + 1.0 / nu
        radius = float(np.max(np.abs(lam - sigma))) if nev < size - 2 else np.inf
        return ArnoldiRun(lam, V[: self.prob.n, :], radius, S)


class _Search:
    """Collocation + Arnoldi exploration, polish and certification for one network.

    Parameters
    ----------
    prob : CharacteristicMatrix
    memo : pinsym.spectrum.memo._Entry or None
        Where the certified regions (a line and every root right of it) are recorded.
    """

    N0 = 8
    NMAX = 256

    def __init__(self, prob, memo=None):
        self.prob = prob
        self.memo = memo  # a pinsym.spectrum.memo._Entry: certified regions are recorded there
        self.scale = prob.scale()
        self.certificate = Certificate(prob)
        self.runs = _ArnoldiRuns(prob)
        # the generic certificate divides the polished roots out of the count (fewer samples),
        # so it wants the roots next to the counting line polished; the low-rank one does not,
        # nor does a network too large for any count (Krylov solves), where the roots below
        # the k-th would only be polished to be left unused -- and in the bulk of the
        # spectrum they polish slowly or not at all (E-R, n = 5000, mean degree 30: a root
        # at -0.0425 isolated, then seven estimates in a crowd near -4.6, each given 60
        # residual inverse iterations, twice, with solves next to the crowd: 73 of the
        # search's 77 s)
        self.polish_below = not self.certificate.lowrank_applies and self.certificate.refusal() is None

    def rightmost(self, k, verify=True, extra_discs=0, scope="all", certify_seconds=None):
        """The ``k`` rightmost roots (see :func:`pinsym.spectrum.rightmost_roots`).

        ``verify`` is ``"strict"`` (certify or raise), ``"auto"`` (certify, or warn with
        :class:`CertificateWarning` if that is too costly) or false; without it the roots are
        checked against the rightmost collocation eigenvalues (:meth:`_rightward`) and up to
        ``extra_discs`` more Arnoldi discs are placed over the root box.  ``scope`` is ``"all"``
        (certify the ``k`` roots: the count right of a line in the gap below the ``k``-th) or
        ``"dominant"`` (the count right of a line just left of the first root and its
        partner); each :class:`Root` returned says whether it is certified.  With
        ``certify_seconds`` (``"auto"`` only), a count predicted to take longer is not walked
        (:class:`CertificateTooCostly`, hence a warning)."""
        p = self.prob
        refusal = self.certificate.refusal() if verify == "strict" else None
        if refusal is not None:
            raise refusal  # before the search, which would be spent for nothing
        if p.delay_free():
            roots = self._no_delay_roots()
            if roots is not None:
                return _take(roots, k)
        _run.stage("searching (collocation + Arnoldi)")
        state = self._converge(k)
        if state.discs and state.discs[0][1] == 0.0 and state.roots:
            # (radius 0: the run at the origin converged to nothing, a fallback disc was placed)
            state = self._climb(state, k)
        out = _take(state.roots, k)
        _run.note(roots_found=len(out))
        if not verify and RIGHTWARD_CHECK and state.coll.N and all(np.isfinite(r) for _s, r in state.discs):
            # (a disc of infinite radius: every collocation eigenvalue was computed)
            state, out = self._rightward(state, k, out)
        if not verify and extra_discs and state.coll.N and p.n < EXTRA_DISCS_MAX_N:
            # without the certificate, cover the root box right of the k-th root with up to four
            # more Arnoldi discs: insurance, not a guarantee (on 150 random networks the search
            # alone missed the dominant root 15 times, with the discs 3 times).  Not for large
            # networks, where the discs are tiny and each costs seconds.
            extra = self._uncovered(out, state.discs, max_extra=extra_discs)
            if extra:  # (with the shifts explored before: the rightward check's)
                state = self._explore(state.coll, k, state.nev,
                                      extra_shifts=[sh for sh, _r in state.discs[1:]] + extra)
                out = _take(state.roots, k)
        if verify:
            try:
                out = self._certify(out, state, k, scope,
                                    max_seconds=certify_seconds if verify != "strict" else None)
            except CertificateTooCostly as exc:
                if verify == "strict":
                    raise
                warnings.warn(f"rightmost_roots: returned without certificate: {exc}", CertificateWarning,
                              stacklevel=3)
        return out

    # -- eigenvalue case: no delays
    def _no_delay_roots(self):
        p = self.prob
        if p.n <= 2000:
            M = -(np.diag(p.k) - p.A_dense() + np.diag(p.c * p.d))
            return _cluster_eig(M, self.scale)
        return None

    def _converge(self, k):
        """Explore collocations of ``N = 8, 16, ...`` intervals until the polished roots agree with
        their estimates and at least ``k`` are found; the last :class:`Exploration`."""
        p = self.prob
        N = self.N0 if p.n < _RII_MIN_N else 8
        nev = min(max(2 * k + 6, 8), 60)  # estimates of the next roots also speed up the certificate
        while True:
            _run.stage(f"searching: collocation of N = {N} intervals")
            coll = Collocation(p, N)
            state = self._explore(coll, k, nev)
            enough = sum(r.multiplicity for r in state.roots) >= k
            if (state.converged and enough) or coll.N == 0:
                return state
            if N >= self.NMAX:
                if not enough:
                    raise ConvergenceError(
                        f"rightmost_roots: found {sum(r.multiplicity for r in state.roots)} of the k = {k} "
                        f"roots asked for with N = {N} collocation intervals (the most tried): the next "
                        f"roots lie too far left for the collocation to resolve them; ask for fewer",
                        {"N": N, "found": sum(r.multiplicity for r in state.roots), "k": k})
                return state
            N *= 2

    def _rightward(self, state, k, out):
        """Without the certificate: the rightmost collocation eigenvalues whatever their
        imaginary parts (:meth:`_estimates`), against the roots found near the shift.  A large
        network has so many roots near the origin that the shift's disc is small,
        and a complex pair farther up but farther right is not in it (an E-R network of 4981
        nodes, ``tau_p = 2``: -0.0981 found, 0.2354 + 0.9940j the dominant root).  An estimate
        right of the ``k``-th root that is none of the roots found (farther from each than its
        residual) becomes the shift of one more Arnoldi disc, whose roots are polished as
        usual; at most three such discs.  Returns the last :class:`Exploration` and its first
        ``k`` roots."""
        coll = state.coll
        _run.stage("searching: the rightmost eigenvalues (Arnoldi on a Runge-Kutta step)")
        lam, res = self._estimates(coll, k)
        before = [sh for sh, _r in state.discs[1:]]
        shifts = []
        for _ in range(3):
            alpha = min(r.value.real for r in out)
            new = [(complex(lam[i]), r) for i, r in _unmatched(lam, res, [r.value for r in state.roots], alpha, self.scale)]
            new = [(e, r) for e, r in new if all(abs(e - s) > 2 * r for s in shifts)]
            if not new:
                break
            # right of the estimate by its residual (at least 1e-3 of the scale): in a cluster
            # (a torus's modes: a simple root 1.1e-3 right of a fourfold one, and more such
            # groups left of it) the disc's nearest eigenvalues are then its rightmost ones
            e, r = new[0]
            shifts.append(e + max(r, 1e-3 * self.scale))
            _run.stage(f"searching: a root near {e:.4g} right of the roots found: one more disc")
            state = self._explore(coll, k, state.nev, extra_shifts=before + shifts)
            out = _take(state.roots, k)
        return state, out

    def _climb(self, state, k, steps=6):
        """After a disc placed by :meth:`_rightward_shift` (no disc at the origin converged): the
        roots crowd on a curve, and the disc at the coarse estimate may hold its side rather than
        its rightmost point (a directed 600-ring: 0.0103 left of it).  Another disc just right of
        the rightmost root found, while that moves right, at most ``steps`` times."""
        for _ in range(steps):
            top = state.roots[0].value
            shift = complex(top.real, abs(top.imag)) + 1e-3 * self.scale
            before = [sh for sh, _r in state.discs[1:]]
            if any(abs(shift - sh) <= 1e-6 * self.scale for sh in before):
                break
            _run.stage(f"searching: one more disc right of {top:.4g} (the roots crowd there)")
            new = self._explore(state.coll, k, max(state.nev, FALLBACK_NEV), extra_shifts=before + [shift])
            if not new.roots or new.roots[0].value.real <= top.real + 1e-12 * self.scale:
                return new if new.roots else state
            state = new
        return state

    def _estimates(self, coll, k):
        """``(values, residuals)``: estimates of the ``k + 3`` rightmost collocation eigenvalues
        (at most 12), rightmost first, on at most :data:`RIGHTWARD_N` intervals
        (:meth:`Collocation.rightward`, computed once per search)."""
        check = coll if coll.N <= RIGHTWARD_N else Collocation(self.prob, RIGHTWARD_N)
        lam, _V, res = self.runs.rightward(check, min(k + 3, 12))
        return lam, res

    def _rightward_shift(self, coll, k):
        """A shift ``1e-3`` of the scale right of the rightmost collocation eigenvalue's estimate
        (:meth:`_estimates`; not by its residual, which is coarse when ARPACK converged to
        nothing), with ``Im >= 0``, or None if there is none."""
        _run.stage("searching: no disc converged; the rightmost eigenvalues (Arnoldi on a Runge-Kutta step)")
        lam, _res = self._estimates(coll, k)
        if not lam.size:
            return None
        # in the upper half-plane, where the groups are taken: the first estimate can be the
        # lower one of a pair (an undirected ring of 400 nodes, all pinned: its disc found only
        # conjugates, and the search none of the roots)
        return complex(lam[0].real, abs(lam[0].imag)) + 1e-3 * self.scale

    def _uncovered(self, out, discs, max_extra):
        """Shifts for up to ``max_extra`` more Arnoldi discs over the root box right of the last
        root in ``out``, given the ``discs`` explored.  A disc of radius r around sigma holds every
        collocation eigenvalue there; the candidates are the points of a grid of spacing 1.5 r
        over the box (r of the first disc, which a new one is assumed to match), and the
        uncovered one nearest the first shift is taken first, so that the searched region grows
        outward from where the rightmost roots usually are."""
        discs = list(discs)
        if not discs or not np.isfinite(discs[0][1]) or discs[0][1] <= 0:
            return []
        alpha = min(r.value.real for r in out)
        X, Y = self.prob.box(alpha)
        if not (np.isfinite(X) and np.isfinite(Y)) or X <= alpha:
            return []
        s0, r0 = discs[0]
        step = 1.5 * r0
        nx_, ny_ = (min(int(np.ceil((X - alpha) / step)) + 1, 40), min(int(np.ceil(Y / step)) + 1, 40))
        grid = (np.linspace(alpha, X, nx_)[:, None] + 1j * np.linspace(0.0, Y, ny_)[None, :]).ravel()
        shifts = []
        for _ in range(max_extra):
            gap = np.min([np.abs(grid - c) - r for c, r in discs], axis=0)
            open_ = np.flatnonzero(gap > 0)
            if not open_.size:
                break
            i = open_[np.argmin(np.abs(grid[open_] - s0))]
            shifts.append(complex(grid[i]))
            discs.append((grid[i], r0))
        return shifts

    def _explore(self, coll, k, nev, extra_shifts=()):
        """Arnoldi runs at the shifts, clustering of the collocation eigenvalues, and the
        polish of the rightmost clusters (``k`` roots and two more distinct real parts).
        Returns an :class:`Exploration`."""
        shifts = [1e-3 * self.scale, *extra_shifts]
        runs = [self.runs.get(coll, s, nev) for s in shifts]
        if not any(run.values.size for run in runs):
            # no disc converged: the roots near the shifts lie at nearly equal distances (a
            # directed ring's modes on a curve around the origin).  A shift right of the
            # rightmost collocation eigenvalues' estimate has them at distances that differ
            sh = self._rightward_shift(coll, k)
            if sh is not None:
                # (more eigenvalues: the estimate is coarse, and the roots there crowd)
                shifts.append(sh)
                runs.append(self.runs.get(coll, sh, max(nev, FALLBACK_NEV)))
            if not runs[-1].values.size:
                raise ConvergenceError(
                    f"rightmost_roots: Arnoldi converged at none of the shifts {[complex(s) for s in shifts]} "
                    f"(N = {coll.N} collocation intervals; {ARNOLDI_MAXITER} restarts each)",
                    {"shifts": [complex(s) for s in shifts], "N": coll.N})
        groups = self._groups(runs)
        polished, estimates, below = self._polish_groups(groups, k, [run.factor for run in runs])
        roots = self._multiplicities(_cluster(polished, self.scale), k)
        # convergence test: polished roots agree with their collocation estimates
        converged = bool(roots) and all(
            abs(lam - est) <= 1e-6 * self.scale * max(1.0, abs(lam) / self.scale)
            for lam, _r, _i, _m, est, _e in polished[: max(k, 1)])
        discs = tuple((complex(s), run.radius) for s, run in zip(shifts, runs))
        return Exploration(tuple(roots), converged, discs, tuple(estimates), tuple(below), coll, nev)

    def _multiplicities(self, roots, k):
        """The multiplicities of the first roots raised to their geometric multiplicity where an
        Arnoldi run may have seen only some copies: a run returns ``nev`` eigenvalues, so a root of
        multiplicity 59 (the leaves of a star) shows as 5 of the 8.  For ``n <= GEOMETRIC_MAX_N``
        and roots found more than once, the singular values of ``Delta(lam)`` below ``1e-10`` of
        the largest count the independent null vectors (a semisimple root: all its copies; a
        Jordan chain keeps the larger count of the runs)."""
        p = self.prob
        if p.n > GEOMETRIC_MAX_N:
            return roots
        out, total = [], 0
        for r in roots:
            if total < k + 2 and r.multiplicity >= 2 and r.value.imag >= 0:
                with np.errstate(over="ignore", invalid="ignore"):
                    M = p.matrix(r.value).toarray() if p.sparse else p.matrix(r.value)
                if np.all(np.isfinite(M)):  # (far left, e^{-lam tau} overflows: no count)
                    sv = np.linalg.svd(M, compute_uv=False)
                    g = int(np.count_nonzero(sv <= 1e-10 * max(sv[0], self.scale)))
                    if g > r.multiplicity:
                        r = replace(r, multiplicity=g)
            elif r.value.imag < 0 and out and out[-1].value == r.value.conjugate():
                r = replace(r, multiplicity=out[-1].multiplicity)
            out.append(r)
            total += r.multiplicity
        return out

    def _groups(self, runs):
        """The collocation eigenvalues of the runs (``Im >= 0``), rightmost first, grouped when
        they agree to ``1e-9`` relative: a list of :class:`_Group`."""
        cand = []  # (lam_col, v, run)
        for i, run in enumerate(runs):
            lam, V = run.values, run.vectors
            for j in range(lam.size):
                if np.isfinite(lam[j]) and lam[j].imag >= -1e-9 * self.scale:
                    cand.append((complex(lam[j]), V[:, j], i))
        cand.sort(key=lambda t: -t[0].real)
        groups = []
        # the same collocation eigenvalue seen by two Arnoldi runs agrees to ~1e-10 |lam - sigma|;
        # distinct roots can be much closer than 1e-6 of the scale (weights 1e4 and 1e-4 in one
        # graph), and the copies of a Jordan chain split by ~1e-8: those are polished apart and
        # merged by _cluster, which knows their condition numbers
        tol = 1e-9 * self.scale
        for lam0, v0, i in cand:
            for g in groups:
                if abs(g.est - lam0) <= tol * max(1.0, abs(lam0) / self.scale):
                    g.runs[i] = g.runs.get(i, 0) + 1
                    break
            else:
                groups.append(_Group(lam0, v0, {i: 1}))
        return groups

    def _polish_groups(self, groups, k, factors):
        """Polish the groups from the right until ``k`` roots and two more distinct real parts
        are found (with the low-rank certificate, groups left of the ``k``-th root keep their
        estimates).  Returns the polished roots ``(lam, residual, iterations, runs, estimate)``,
        the estimates as :class:`Root` records and the real parts left of the ``k``-th root."""
        p = self.prob
        polished, estimates, below = [], [], []
        nroots, kth_real = 0, None
        for g in groups:
            if kth_real is not None and len(below) >= 2 and self.polish_below:
                break
            est = g.est
            with np.errstate(over="ignore"):
                gersh = p.bound(est.real)
            if not abs(est) <= 1.5 * gersh + self.scale:
                continue  # outside every Gershgorin region: a spurious collocation eigenvalue
            if (kth_real is not None and not self.polish_below
                    and est.real < kth_real - 1e-5 * self.scale * max(1.0, abs(est) / self.scale)):
                # left of the k-th root: its estimate is enough to place the counting line
                # (and, for the low-rank certificate, to divide it out of the count)
                below.append(est.real)
                e = complex(est.real, 0.0) if abs(est.imag) <= 1e-6 * max(self.scale, abs(est)) else est
                estimates.append(Root(e, np.nan, max(g.runs.values()), 0, "collocation"))
                continue
            if p.n >= _RII_MIN_N:  # with the factorisation of the shift whose disc found it
                r = _polish_rii(p, est, g.vector, factors[min(g.runs)])
                if not r.converged or abs(r.value - est) > 1e-3 * self.scale * max(1.0, abs(r.value) / self.scale):
                    # far from the shift, with other roots nearer to it than to the estimate,
                    # the iteration drifts to one of those (a directed network's third root
                    # pair, 0.16 from the fourth and 0.77 from the shift): again with a
                    # factorisation next to the estimate, whose rate is that distance over
                    # the gap to the next root
                    r = _polish_near(p, est, g.vector, self.scale)
            else:
                r = _polish(p, est, g.vector)
            lam = r.value
            if not r.converged or abs(lam - est) > 1e-3 * self.scale * max(1.0, abs(lam) / self.scale):
                continue  # no convergence, or Newton strayed to another root than the estimate's
            polished.append((lam, r.residual, r.iterations, dict(g.runs), est, r.error))
            if kth_real is None:
                nroots += max(g.runs.values()) * (1 if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)) else 2)
                if nroots >= k:
                    kth_real = lam.real
            elif lam.real < kth_real - 1e-9 * self.scale:
                below.append(lam.real)
        return polished, estimates, below

    def _certify(self, out, state, k, scope="all", max_seconds=None):
        """Check with the argument principle that ``out`` are the rightmost roots (``scope``
        ``"all"``) or that the first of them is (``"dominant"``), exploring more shifts (and after
        three attempts a finer collocation) while the count disagrees with the roots of ``state``
        (an :class:`Exploration`) right of the counting line.  Returns ``out`` with the roots
        right of the line marked certified."""
        for attempt in range(6):
            if scope == "dominant":
                alpha = _gap_alpha(_take(out, 1), state.roots, self.scale, state.below,
                                   tight=self.prob.tau_max)
            else:
                alpha = _gap_alpha(out, state.roots, self.scale, state.below)
            expected = sum(r.multiplicity for r in state.roots if r.value.real > alpha)
            _run.stage(f"certifying: counting the roots right of Re = {alpha:.4g}")
            counted = self.certificate.count(alpha, known=list(state.roots) + list(state.estimates),
                                             max_seconds=max_seconds).count
            if counted == expected:
                if self.memo is not None:
                    self.memo.add_region(alpha, [r for r in state.roots if r.value.real > alpha])
                return [replace(r, certified=True) if r.value.real > alpha else r for r in out]
            # missed roots: explore more shifts up the imaginary axis and more eigenvalues
            coll = state.coll
            R = self.prob.box(alpha)[1]
            ms = 4 * (attempt + 1)
            shifts = [complex(max(alpha, 0.0) + 1e-3 * self.scale, R * (j + 1) / ms) for j in range(ms)]
            nev = min(state.nev * 2, 200)
            _run.stage(f"the count right of Re = {alpha:.4g} is {counted}, {expected} roots found there: "
                       f"exploring {ms} more shifts")
            state = self._explore(coll, k, nev, extra_shifts=shifts)
            if counted > expected and attempt >= 2:
                coll = Collocation(self.prob, min(coll.N * 2, self.NMAX))
                state = self._explore(coll, k, nev, extra_shifts=shifts)
            out = _take(state.roots, k)
        raise ConvergenceError(
            f"rightmost_roots: {counted} roots counted right of Re = {alpha:.6g}, {expected} found",
            {"alpha": alpha, "counted": counted, "found": expected})


def _unmatched(lam, res, found, alpha, scale):
    """The estimates ``lam`` (residuals ``res``) with ``Im >= 0``, right of ``alpha`` and none of
    the roots ``found`` (farther from each than the residual, at least ``1e-6`` of the scale):
    ``[(index, radius), ...]`` in the order of ``lam``."""
    out = []
    for i, (e, r) in enumerate(zip(lam, res)):
        r = max(float(r), 1e-6 * scale)
        if e.imag >= -1e-9 * scale and e.real > alpha and all(abs(e - f) > r for f in found):
            out.append((i, r))
    return out


def _polish_near(prob, est, vector, scale):
    """Residual inverse iteration from ``est`` with a factorisation (or Krylov solver)
    :data:`RII_RESHIFT` of the scale right of it: a large network's polish away from the
    Arnoldi shifts."""
    near = est + RII_RESHIFT * scale * max(1.0, abs(est) / scale)
    return _polish_rii(prob, est, vector, prob.solver(near))


def rightmost_from(prob, lam):
    """Without certificate and without a disc: the rightmost root of ``prob`` when ``lam`` is a
    root of it (polished; a delay margin's crossing root tracked to just below the crossing).

    The rightward check of the search (:meth:`_Search._rightward`: the rightmost collocation
    eigenvalues on :data:`RIGHTWARD_N` intervals, whatever their imaginary parts) alone: each
    estimate right of ``lam`` that is not ``lam`` (farther than its residual; the collocation's
    own error can exceed that) is polished from its Ritz vector, and the rightmost of ``lam``
    and those roots is returned.  The search's first disc, at the origin, is left out: it
    finds ``lam``, which is known.  Returns None when a polish fails or strays (the caller then
    runs the full search)."""
    s = _Search(prob)
    scale = s.scale
    check = Collocation(prob, RIGHTWARD_N)
    values, V, res = s.runs.rightward(check, 4)
    best = complex(lam)
    for i, _r in _unmatched(values, res, [best], best.real, scale):
        est = complex(values[i])
        r = _polish_near(prob, est, V[:, i], scale) if prob.n >= _RII_MIN_N else _polish(prob, est, V[:, i])
        if not r.converged or abs(r.value - est) > 1e-3 * scale * max(1.0, abs(r.value) / scale):
            return None
        value = complex(r.value.real, abs(r.value.imag))
        if value.real > best.real and abs(value - best) > 1e-9 * scale * max(1.0, abs(best) / scale):
            best = value
    return best


def _gap_alpha(out, roots, scale, below=(), tight=None):
    """A vertical line just left of the returned roots, in the middle of the gap to the next root
    (from ``roots`` and the real parts ``below`` of estimates of the next ones).

    With ``tight`` (the largest delay), the line is at most ``0.1 / tight`` left of the last
    root: the box of the count grows like ``e^{-alpha tau}`` and takes in more of the bulk of
    the spectrum, so a line deep in a wide gap can cost orders of magnitude more than one next
    to the root, and certifies no more about it (E-R, n = 200, mean degree 10, two pinned
    nodes: 264 contour samples at 0.2 left of the root, 340 at 0.8)."""
    last = min(r.value.real for r in out)
    below = sorted({r.value.real for r in roots if r.value.real < last - 1e-9 * scale}
                   | {float(b) for b in below if b < last - 1e-9 * scale}, reverse=True)
    gap = (last - below[0]) if below else 0.2 * scale
    step = min(0.5 * gap, 0.1 * scale)
    if tight:
        step = min(step, 0.1 / tight)
    return last - step


def _cluster(polished, scale):
    """Merge polished roots ``(lam, residual, iterations, runs, estimate, error)``.

    Two values are one root when they are within ``1e-7`` of the scale *and* within a hundred
    times their forward-error estimates (``error``, from the condition number): the copies of a
    semisimple multiple root polish to the same value, those of a Jordan chain to values whose
    condition number is infinite, while two simple roots closer than the scale's ``1e-7``
    (weights 1e4 and 1e-4 in one graph) stay apart.  ``runs`` maps each Arnoldi run to the
    number of collocation eigenvalues of the group it found.  Groups that polish to one root
    add their counts run by run, and the multiplicity is the largest count of one run (a run
    finds every copy within its radius; different runs see the same eigenvalues again)."""
    tol = 1e-7 * scale
    groups = []
    for lam, res, its, runs, _est, err in sorted(polished, key=lambda t: (-t[0].real, -t[0].imag)):
        for g in groups:
            dist = abs(g["lam"] - lam)
            if dist <= tol * max(1.0, abs(lam) / scale) and dist <= 100.0 * (g["err"] + err):
                for r, m in runs.items():
                    g["runs"][r] = g["runs"].get(r, 0) + m
                g["err"] = max(g["err"], err)
                if res < g["res"]:
                    g["lam"], g["res"], g["its"] = lam, res, its
                break
        else:
            groups.append({"lam": lam, "res": res, "its": its, "runs": dict(runs), "err": err})
    roots = []
    for g in groups:
        lam, m = g["lam"], max(g["runs"].values())
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            roots.append(Root(complex(lam.real, 0.0), g["res"], m, g["its"]))
        else:
            lam = complex(lam.real, abs(lam.imag))
            roots.append(Root(lam, g["res"], m, g["its"]))
            roots.append(Root(lam.conjugate(), g["res"], m, g["its"]))
    roots.sort(key=lambda r: (-round(r.value.real, 12), -r.value.imag))
    return roots


def _cluster_eig(M, scale):
    """The eigenvalues of ``M`` as roots (method ``"eig"``, certified: the set is complete), the
    copies of a multiple eigenvalue merged with their number as multiplicity.

    Two eigenvalues are one when they are within ``1e-7`` of the scale and within a thousand
    times ``eps ||M|| (kappa_i + kappa_j)``, their first-order error bounds (``kappa`` the
    eigenvalue condition number ``1 / |y^H x|`` from the left and right eigenvectors): a
    semisimple multiple eigenvalue is computed to ``eps ||M||`` in each copy, a Jordan block's
    copies split by ``~ sqrt(eps)`` with ``kappa ~ 1 / sqrt(eps)``, and distinct eigenvalues
    stay apart however close they are relative to the scale."""
    ev, Y, X = sla.eig(M, left=True, right=True)
    with np.errstate(divide="ignore"):
        kappa = 1.0 / np.abs(np.sum(Y.conj() * X, axis=0))
    err = 1e3 * np.finfo(float).eps * max(np.linalg.norm(M, 1), np.finfo(float).tiny) * kappa
    order = np.argsort(-ev.real, kind="stable")
    ev, err = ev[order], err[order]
    tol = 1e-7 * scale
    roots, used = [], np.zeros(ev.size, dtype=bool)
    for i in range(ev.size):
        if used[i]:
            continue
        d = np.abs(ev - ev[i])
        same = np.flatnonzero(~used & (d <= tol) & (d <= err + err[i]))
        used[same] = True
        lam = complex(ev[same].mean())
        if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
            lam = complex(lam.real, 0.0)
        roots.append(Root(lam, 0.0, int(same.size), 0, "eig", certified=True))
    roots.sort(key=lambda r: (-round(r.value.real, 12), -r.value.imag))
    return roots


def _take(roots, k):
    """The rightmost roots up to ``k`` counted with multiplicity (the root that reaches ``k`` is
    taken whole), and the next one if it is the conjugate partner of the last."""
    out, total = [], 0
    for r in roots:
        if total >= k:
            break
        out.append(r)
        total += r.multiplicity
    rest = roots[len(out):]
    if out and rest and out[-1].value.imag > 0 and abs(rest[0].value - out[-1].value.conjugate()) < 1e-9 * (1 + abs(out[-1].value)):
        out.append(rest[0])
    return out
