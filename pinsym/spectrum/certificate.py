"""The certificate: an argument-principle count of the roots right of a line.

Private module of :mod:`pinsym.spectrum`.  Every root with ``Re lam >= alpha`` lies in the box
``[alpha, X] x [-Y, Y]`` of :meth:`pinsym._delta.CharacteristicMatrix.box`; the winding of
``det Delta`` around it (:mod:`~pinsym.spectrum.winding`), divided by a normaliser with known
zeros (:mod:`~pinsym.spectrum.normalisers`, or the low-rank determinant lemma of
:mod:`~pinsym.spectrum.lowrank`) and by the roots already known (:class:`_Deflation`), counts
the roots inside.  The search (:mod:`~pinsym.spectrum.search`) compares the count with the
roots it found.

===============================  ==================================================================
:class:`Certificate`             the counts of one network; owns its low-rank factorisation
:meth:`Certificate.count`        the count right of ``alpha`` (a :class:`Count` record)
:func:`_count`                   the same for a one-off count
:func:`_count_axis`              a count that steps around an exact zero root at ``alpha = 0``
:class:`_Deflation`              known roots divided out of ``det Delta``, and their principal parts
:func:`_count_box`               the counting box right of ``alpha``, slightly enlarged
===============================  ==================================================================

Examples
--------
Two roots of ``y' = -2 y(t - 1)`` lie right of the imaginary axis (``2 > pi / 2``):

>>> from pinsym._delta import CharacteristicMatrix
>>> from pinsym.model import PinnedNetwork
>>> prob = CharacteristicMatrix.from_network(PinnedNetwork([[0.0]], pinned=[0], c=2.0, tau_p=1.0))
>>> c = _count(prob, 0.0)
>>> c.count, c.normaliser, c.count == c.normaliser_zeros + c.known_inside + c.winding
(2, 'modal', True)
>>> _count(prob, 0.0, normaliser="low-rank").count   # the determinant lemma agrees
2
"""

from __future__ import annotations

import numpy as np

from .. import _run
from .. import _delta
from ..errors import ConvergenceError
from .lowrank import _count_lowrank, _LowRank
from .normalisers import _DelayFreeNormaliser, _DiagonalNormaliser, _ModalNormaliser
from .results import CertificateTooCostly, Count, Root
from .winding import _inside, _winding

__all__ = ["VERIFY_MAX_N", "Certificate", "_count", "_count_axis", "_Deflation", "_count_box"]

#: ``verify=None`` certifies networks of at most this many nodes: the certificate samples
#: the contour at O(n) points (the phase of ``det Delta`` moves with every nearby root), each
#: a factorisation, so it costs O(n) times the search above a few thousand nodes.
VERIFY_MAX_N = 2000

#: networks of at most this many nodes sample the contour in stacked batches
#: (:func:`_batched_sampler`): one LAPACK call per chunk of points instead of one per point
#: (a 60-leaf star: 0.9 s against 3.0 s; at n = 200 the two are even)
BATCH_MAX_N = 128

#: dense networks of at least this many nodes (and below :data:`pinsym._run.ONE_THREAD_BELOW`,
#: where the engine runs BLAS on one thread) evaluate their contour samples two at a time in
#: two threads (LAPACK releases the GIL; one factorisation of ``Delta`` per sample, 0.2 s at
#: n = 1000, where two threads did 16 samples 1.9 times faster than one); smaller or sparse
#: networks gained nothing measurable (0.9-1.1 times)
SAMPLE_THREADS_MIN_N = 800
#: ... and undirected ones (the symmetric factorisation, run without the GIL:
#: :func:`pinsym._delta._zsytrf_nogil`) from this many nodes on, at any size, with BLAS held to
#: one thread during the walk from :data:`pinsym._run.ONE_THREAD_BELOW` on.  Per factorisation,
#: one thread / two samples at once / one sample on two BLAS threads: n = 500 9.1 / 6.4 / 6.7 ms,
#: n = 2000 391 / 164 / 227 ms (``getrf`` at n = 2000: 608 / 284 / 287 ms)
SYMMETRIC_SAMPLE_THREADS_MIN_N = 400

#: power steps of the factorised sampler's estimate of the spectral radius of ``Y``
#: (:func:`_sampler`): a root much nearer than the others dominates after one or two steps; when
#: none is, the estimate is of the size of the nearest poles' ``1 / distance`` either way
POWER_STEPS = 2

#: networks of at most this many nodes prefer the batched generic count to the low-rank one
LOWRANK_MIN_N = 48


class Certificate:
    """Argument-principle counts for one network (see :func:`pinsym.spectrum.count_roots_right_of`).

    Parameters
    ----------
    prob : CharacteristicMatrix

    Attributes
    ----------
    lowrank_applies : bool
        Whether ``"auto"`` counts use the low-rank determinant lemma (:class:`_LowRank`), whose
        factorisation is built on the first such count and kept for the later ones (networks of
        more than :data:`LOWRANK_MIN_N` nodes where it applies).
    """

    def __init__(self, prob):
        self.prob = prob
        # small networks count faster with the batched generic sampler (stacked n x n LAPACK
        # calls) than with the low-rank secular function, whose b-zeros and per-point m x m work
        # dominate when the box is tall (a 10-ring with tau = 10 right of -0.5: 5 s against minutes)
        self.lowrank_applies = bool(_LowRank.applies(prob)) and prob.n > LOWRANK_MIN_N
        self._lowrank = None

    def lowrank(self):
        """The low-rank factorisation of the network, built on first use."""
        if self._lowrank is None:
            self._lowrank = _LowRank(self.prob)
        return self._lowrank

    def refusal(self, normaliser="auto"):
        """The :class:`CertificateTooCostly` a count would raise before its first sample (a
        network too large for one LU per sample: :attr:`~pinsym._delta.CharacteristicMatrix.iterative`),
        or ``None``."""
        prob = self.prob
        if prob.iterative and not (normaliser in ("auto", "low-rank") and self.lowrank_applies):
            # one sparse LU per contour sample, and at this size the LU of a random graph fills
            # like a dense block: refused at once rather than run for hours
            return CertificateTooCostly(
                f"count_roots_right_of: n = {prob.n} nodes: the count needs a sparse LU of Delta at "
                f"every contour sample, and from pinsym._delta.ITERATIVE_MIN_N = {_delta.ITERATIVE_MIN_N} nodes "
                f"on (from {_delta.SPARSE_FILL_MAX_N} with pinsym._delta.ITERATIVE_MIN_DEGREE = "
                f"{_delta.ITERATIVE_MIN_DEGREE:g} links per node or more; this network: {prob.degree:.3g}) "
                f"one LU alone can take minutes (a random graph of 3e4 nodes: 41 s, of 1e5: "
                f"unfinished after 10 min; of 5000 nodes and mean degree 10: 50 s); the search's "
                f"roots are not certified at this size.  Raise those limits to walk the contour anyway",
                {"n": prob.n, "ITERATIVE_MIN_N": _delta.ITERATIVE_MIN_N, "degree": prob.degree})
        return None

    def count(self, alpha, *, known=(), max_points=50000, normaliser="auto", max_seconds=None):
        """Argument-principle count of roots with ``Re lam > alpha``.

        The contour is the boundary of the box of :func:`_count_box` (only its upper half is
        walked: the phase is conjugate-symmetric).

        Parameters
        ----------
        alpha : float
        known : sequence of Root or complex
            Roots already found, divided out of the determinant (:class:`_Deflation`).
        max_points : int
            Most contour samples (factorisations) allowed; the low-rank count allows 20 times
            more of its cheaper samples.
        normaliser : str
            ``"low-rank"``, ``"delay-free"``, ``"diagonal"`` or ``"auto"`` (low-rank where it
            applies, else delay-free up to ``VERIFY_MAX_N`` nodes).
        max_seconds : float or None
            Refuse (``CertificateTooCostly``) a contour predicted, from its first grid, to take
            longer (:func:`~pinsym.spectrum.winding._winding`).

        Returns
        -------
        Count

        Raises
        ------
        CertificateTooCostly
            If the contour would need more than ``max_points`` samples, or more than
            ``max_seconds``, or the network is too large for an LU per sample
            (:meth:`refusal`).
        ConvergenceError
            If a root lies on (or within rounding of) the contour.
        """
        prob = self.prob
        box = _count_box(prob, alpha)
        if box is None:
            return Count(0)
        refusal = self.refusal(normaliser)
        if refusal is not None:
            raise refusal
        if normaliser == "auto" and self.lowrank_applies:
            normaliser = "low-rank"
        if normaliser == "low-rank":
            return _count_lowrank(self.lowrank(), box, max_points, known, max_seconds=max_seconds)
        if normaliser == "auto":
            normaliser = ("modal" if _ModalNormaliser.applies(prob) else "delay-free") if prob.n <= VERIFY_MAX_N else "diagonal"
        _, Xb, Yb = box
        hmax = ((Xb - alpha) + 2 * Yb) / 24.0  # of the length of the walked path
        hmin = 1e-9 * prob.scale()
        norm = (_DelayFreeNormaliser(prob, box) if normaliser == "delay-free"
                else _ModalNormaliser(prob, box) if normaliser == "modal"
                else _DiagonalNormaliser(prob, box, hmax))
        defl = _Deflation(prob, known, box)
        if hasattr(norm, "pair"):
            norm.pair(defl.r, defl.m)
        _run.stage(f"counting the roots right of Re = {alpha:.4g} (box height {Yb:.3g}, {norm.name} normaliser)")
        if prob.n <= BATCH_MAX_N:
            # small networks: all samples of a refinement round in one stacked LAPACK call, and
            # twenty times more of them allowed (they cost microseconds, not a factorisation each)
            evaluate = _batched_sampler(prob, alpha, norm, defl, hmax, hmin)
            w, npts = _winding(evaluate, box, hmax, hmin, 20 * max_points, batch=True, max_seconds=max_seconds)
        else:
            evaluate = _sampler(prob, alpha, norm, defl, hmax, hmin)
            w, npts = _winding(evaluate, box, hmax, hmin, max_points, batch=False, max_seconds=max_seconds)
        count = norm.zero_count + defl.inside + w
        if count < 0:
            raise ConvergenceError("count_roots_right_of: negative count", {"alpha": alpha, "count": count})
        return Count(count, npts, norm.name, norm.zero_count, defl.inside, w)


def _count(prob, alpha, *, known=(), max_points=50000, normaliser="auto"):
    """Argument-principle count of roots with ``Re lam > alpha`` (see count_roots_right_of):
    :meth:`Certificate.count` of a new :class:`Certificate`.  Returns a :class:`Count`."""
    return Certificate(prob).count(alpha, known=known, max_points=max_points, normaliser=normaliser)


def _count_axis(cert, alpha, *, known=(), max_points=50000, max_seconds=None):
    """:meth:`Certificate.count` right of ``alpha``, and at ``alpha = 0`` around an exact zero root.

    ``lam = 0`` is a root of multiplicity ``m0`` for every delay when ``c = 0`` or (H) fails
    (:meth:`~pinsym._delta.CharacteristicMatrix.zero_root_multiplicity`).  Then the roots with
    ``Re lam > 0`` are counted right of ``+delta`` and, as a check that the strip ``|Re lam| < delta``
    holds no root but the zero one, right of ``-delta`` with the zero root divided out:
    ``count(-delta) - m0 == count(+delta)``, for ``delta = 1e-7 scale`` and, failing that, a
    hundred times less; a root that stays within the strip raises ``ConvergenceError``."""
    prob = cert.prob
    if alpha != 0.0 or not prob.zero_root_multiplicity():
        return cert.count(alpha, known=known, max_points=max_points, max_seconds=max_seconds)
    m0 = prob.zero_root_multiplicity()
    zero = Root(0j, 0.0, m0, 0, "exact")
    known = [r for r in known if abs(r.value if isinstance(r, Root) else complex(r)) > 0] + [zero]
    delta = 1e-7 * prob.scale()
    for _ in range(2):
        right = cert.count(delta, known=known, max_points=max_points, max_seconds=max_seconds)
        left = cert.count(-delta, known=known, max_points=max_points, max_seconds=max_seconds)
        if left.count - m0 == right.count:
            return right
        delta *= 1e-2
    raise ConvergenceError(
        f"count_roots_right_of: lam = 0 is an exact root of multiplicity {m0} (c = 0 or hypothesis (H) "
        f"fails), and other roots lie within {delta * 100:.3g} of the imaginary axis",
        {"alpha": alpha, "zero_multiplicity": m0, "left": left.count, "right": right.count})


def _count_box(prob, alpha):
    """``(alpha, X, Y)``: the box of :meth:`~pinsym._delta.CharacteristicMatrix.box` enlarged by
    rounding margins (and made at least a tenth as high as wide: a flat box would graze real
    roots), or ``None`` if it is empty."""
    X, Y = prob.box(alpha)
    if not (np.isfinite(X) and np.isfinite(Y)):
        raise CertificateTooCostly(
            f"count_roots_right_of: the box of the roots right of alpha = {alpha:.6g} is beyond "
            f"floating-point range (it grows like e^(-alpha tau) with tau = {prob.tau_max:g}); count "
            f"right of a line further right", {"alpha": alpha, "X": X, "Y": Y})
    if alpha >= X:
        return None
    scale = prob.scale()
    Xb = X + 1e-3 * (X - alpha) + 1e-9 * scale
    Yb = max(Y * (1 + 1e-3) + 1e-9 * scale, 0.1 * (Xb - alpha))
    return (alpha, Xb, Yb)


def _batched_sampler(prob, alpha, norm, defl, hmax, hmin, chunk=256):
    """:func:`_sampler` for small networks (``n <= BATCH_MAX_N``): the same phase at a whole array
    of points, from stacked ``Delta`` matrices (``slogdet`` and ``solve`` broadcast over the
    points, in chunks of ``chunk``).  The step is the more cautious one of Hutchinson estimates,
    ``(pi/6) / (|tr Y| + ||Y||_F + g)`` from four Rademacher probes (``E z^H Y z = tr Y``,
    ``E ||Y z||^2 = ||Y||_F^2``), which sums the poles of all the roots around: these samples
    cost microseconds, and numpy's stacked ``solve`` keeps no factorisation for the power
    steps of :func:`_sampler`."""
    rng = np.random.default_rng(99)
    probes = rng.choice([-1.0, 1.0], size=(prob.n, 4)).astype(complex)
    A = prob.A_dense().astype(complex)
    k, cd = prob.k, prob.c * prob.d

    def block(z):
        _run.tick(z.size)
        er, ep = np.exp(-z * prob.tau_r), np.exp(-z * prob.tau_p)
        M = -er[:, None, None] * A[None, :, :]
        idx = np.arange(prob.n)
        M[:, idx, idx] += z[:, None] + k[None, :] + ep[:, None] * cd[None, :]
        sign, logabs = np.linalg.slogdet(M)
        bad = ~np.isfinite(logabs)
        if np.any(bad):
            lam = complex(z[np.flatnonzero(bad)[0]])
            raise ConvergenceError(
                f"count_roots_right_of: a characteristic root lies on the contour at lam = {lam:.6g} "
                f"(alpha = {alpha!r}); choose another alpha", {"alpha": alpha, "lam": lam})
        dP = (prob.tau_r * er)[:, None, None] * (A @ probes)[None, :, :] \
            + (1.0 - prob.tau_p * ep[:, None] * cd[None, :])[:, :, None] * probes[None, :, :]
        nph, nprobe, ndlog = norm.batch(z, probes)
        with np.errstate(over="ignore", invalid="ignore"):
            Ym = np.linalg.solve(M, dP) - nprobe - defl.principal_many(z, probes)
            fro = np.sqrt(np.mean(np.sum(np.abs(Ym) ** 2, axis=1), axis=1))
            tr = np.abs(np.mean(np.sum(probes.conj()[None, :, :] * Ym, axis=1), axis=1) - ndlog)
        speed = np.where(np.isfinite(fro), fro + tr, np.inf) + norm.speed_many(z, hmin)
        with np.errstate(divide="ignore"):
            h = np.where(speed > 0, (np.pi / 6) / speed, hmax)
        ph = np.angle(sign) - nph - defl.phase_many(z)
        return ph, np.clip(h, hmin, hmax)

    def evaluate(z):
        z = np.asarray(z, dtype=complex)
        parts = [block(z[i:i + chunk]) for i in range(0, z.size, chunk)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    return evaluate


def _sampler(prob, alpha, norm, defl, hmax, hmin):
    """``evaluate(z)`` for :func:`_winding`: phase of ``f = det Delta / (N prod (lam - r_j))`` and
    a safe step at each point, one factorisation of ``Delta`` per point.

    Step control: ``f'/f = tr Y`` with ``Y = Delta^{-1} Delta' - N^{-1} N' - sum_j P_j / (lam - r_j)``;
    near a root ``r`` that neither ``N`` nor the known roots account for, ``Y`` has an
    eigenvalue of about ``1 / (lam - r)``.  The step is kept below ``(pi/6) / (2 rho + g)``, with
    ``rho`` the spectral radius of ``Y`` estimated by :data:`POWER_STEPS` steps of the power
    method on four Rademacher probes (solves with the factorisation at hand, ``O(n^2)`` each
    against the ``O(n^3)`` factorisation) and ``g`` the normaliser's own guard: no sample step
    reaches a quarter of the way to such a root, so two of them cannot hide between two samples.
    It is also kept below ``(pi/2) / t``, ``t`` the probes' estimate of ``|tr Y|`` (the phase
    speed) less two standard errors of their mean: the phase speed of many roots together where
    the probes agree on it.  The rest is left to the walk, which bisects every interval whose
    phase moves by more than pi/4, or by more than pi/4 at the speed of a neighbouring interval
    (:func:`~pinsym.spectrum.winding._refine_edge`).  (The bound used before, Hutchinson
    estimates of ``|tr Y| + ||Y||_F`` with no allowance for their noise, sums the poles of every
    root around: on an E-R network of 1000 nodes and mean degree 10 it asked for steps of
    0.03-0.2 along a counting line where the phase moved at 1-3 rad per unit, 336 samples; this
    control takes 92, and the same count.)"""
    rng = np.random.default_rng(99)
    probes = rng.choice([-1.0, 1.0], size=(prob.n, 4)).astype(complex)

    def phase(lam):
        """Phase of f at lam (mod 2 pi) and a safe step from lam."""
        F = prob.factor(lam)
        if F.singular:
            raise ConvergenceError(
                f"count_roots_right_of: a characteristic root lies on the contour at lam = {lam:.6g} "
                f"(alpha = {alpha!r}); choose another alpha", {"alpha": alpha, "lam": lam})
        ph, _ = F.phase_logabs(prob.parity_cache)
        nph, nop, ndlog = norm.at(lam, F)

        def Y(Z):
            return F.solve(prob.d_lam(lam, Z)) - nop(Z) - defl.principal(lam, Z)

        with np.errstate(over="ignore", invalid="ignore"):  # huge near a root: a tiny step
            YZ = Y(probes)
            rho = _spectral_radius(Y, YZ)
            # the trace, where the probes agree on it: what is left of it after two standard
            # errors of their mean (the off-diagonal of Y makes each probe's z^H Y z noisy)
            t = np.sum(probes.conj() * YZ, axis=0) - ndlog
            tr = max(0.0, abs(np.mean(t)) - 2.0 * np.std(t, ddof=1) / np.sqrt(t.size))
        # no step reaches half-way to a root unaccounted for, nor lets the probes' trace move
        # the phase by more than pi/2 (the walk then bisects what moves by more than pi/4)
        speed = max(2.0 * rho + norm.speed(lam, hmin), tr / 3.0) if np.isfinite(tr) else np.inf
        h = (np.pi / 6) / speed if speed > 0 else hmax
        return ph - nph - defl.phase(complex(lam)), float(np.clip(h, hmin, hmax))

    lanes = _sample_lanes(prob)
    from .._run import ONE_THREAD_BELOW

    one_blas_thread = lanes > 1 and prob.n >= ONE_THREAD_BELOW  # (below, the engine call holds it to one)

    def evaluate(z):
        if lanes > 1 and len(z) > 1:
            if one_blas_thread:
                from threadpoolctl import threadpool_limits

                with threadpool_limits(limits=1, user_api="blas"):
                    out = _map_threads(phase, z, lanes)
            else:
                out = _map_threads(phase, z, lanes)
        else:
            out = [phase(lam) for lam in z]
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])

    evaluate.lanes = lanes
    return evaluate


def _spectral_radius(Y, Z):
    """An estimate of the spectral radius of the operator ``Y`` (on blocks of columns): the
    largest column growth after :data:`POWER_STEPS` power steps from the columns of ``Z``
    (images under ``Y`` already); ``inf`` if a product is not finite."""
    rho = 0.0
    for _ in range(POWER_STEPS):
        norms = np.linalg.norm(Z, axis=0)
        if not np.all(np.isfinite(norms)):
            return np.inf
        if not np.any(norms > 0):
            return 0.0
        Z = Y(Z / np.where(norms > 0, norms, 1.0))
        rho = float(np.max(np.linalg.norm(Z, axis=0)))
    return rho if np.isfinite(rho) else np.inf


def _sample_lanes(prob):
    """How many contour samples to evaluate at once (threads): 2 on a machine of two cores or
    more for a dense undirected network of :data:`SYMMETRIC_SAMPLE_THREADS_MIN_N` nodes or more,
    or another dense one of :data:`SAMPLE_THREADS_MIN_N` to :data:`~pinsym._run.ONE_THREAD_BELOW`
    nodes, else 1."""
    import os

    from .._delta import _zsytrf_nogil
    from .._run import ONE_THREAD_BELOW

    if prob.sparse or (os.cpu_count() or 1) < 2:
        return 1
    if prob.hermitian and _zsytrf_nogil() is not None:
        return 2 if prob.n >= SYMMETRIC_SAMPLE_THREADS_MIN_N else 1
    return 2 if SAMPLE_THREADS_MIN_N <= prob.n < ONE_THREAD_BELOW else 1


_POOL = None


def _map_threads(fn, items, lanes):
    """``[fn(x) for x in items]`` on a pool of ``lanes`` threads kept for the process, each task
    in a copy of the caller's context (the engine call's budget and progress bar)."""
    import contextvars
    from concurrent.futures import ThreadPoolExecutor

    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=lanes, thread_name_prefix="pinsym-sample")
    futures = [_POOL.submit(contextvars.copy_context().run, fn, x) for x in items]
    return [f.result() for f in futures]


class _Deflation:
    """Known roots divided out of ``det Delta``: ``f = det Delta / (N prod_j (lam - r_j)^{m_j})``.

    Dividing by the known factors is exact bookkeeping (the count adds the ``m_j`` of the
    ``r_j`` inside the contour), so it is valid whatever the ``r_j`` are.  It pays because
    the known roots are the ones next to the contour: with them divided out the phase of
    ``f`` varies slowly there.  For the step control the principal parts
    ``V_j S_j^{-1} W_j^H Delta'(r_j) / (lam - r_j)`` (``S_j = W_j^H Delta'(r_j) V_j``; the
    residue of ``Delta^{-1} Delta'`` at a semisimple root) are subtracted from
    ``Delta^{-1} Delta'``, so that a probe sees only the roots that are not known.  A root
    whose null bases do not give a well-conditioned ``S_j`` (a Jordan chain) keeps its pole
    in the step control, which is then merely cautious near it.

    Parameters
    ----------
    prob : CharacteristicMatrix
    known : sequence of Root or complex
    box : tuple
        ``(alpha, X, Y)``, the counting box.
    """

    def __init__(self, prob, known, box):
        pts, mult = [], []
        for r in known:
            lam, m = (r.value, r.multiplicity) if isinstance(r, Root) else (complex(r), 1)
            if lam.imag < 0:
                continue  # its conjugate partner is in the list (or is added below)
            pts.append(lam)
            mult.append(m)
        self.r = np.array(pts, dtype=complex)
        self.m = np.array(mult, dtype=float)
        self.inside = sum(int(m) * _inside([lam, lam.conjugate()] if lam.imag else [lam], box)
                          for lam, m in zip(pts, mult))
        self.V, self.U, self.rp = _principal_parts(prob, pts, mult, box)
        # both members of each pair, for the phase
        conj = self.r.imag != 0
        self.r_all = np.concatenate([self.r, self.r[conj].conj()])
        self.m_all = np.concatenate([self.m, self.m[conj]])

    def phase(self, lam):
        """``arg prod_j (lam - r_j)^{m_j}`` (both members of each pair)."""
        if not self.r_all.size:
            return 0.0
        return float(np.sum(self.m_all * np.angle(lam - self.r_all)))

    def phase_many(self, z):
        """:meth:`phase` at the points ``z`` at once."""
        if not self.r_all.size:
            return np.zeros(len(z))
        return np.sum(self.m_all[None, :] * np.angle(np.asarray(z)[:, None] - self.r_all[None, :]), axis=1)

    def principal_many(self, z, probes):
        """:meth:`principal` at the points ``z`` at once: ``(B, n, p)``."""
        if self.V is None:
            return 0.0
        up = self.U @ probes
        return self.V @ (up[None, :, :] / (np.asarray(z)[:, None] - self.rp[None, :])[:, :, None])

    def principal(self, lam, probes):
        """The principal parts of ``Delta^{-1} Delta'`` at the known roots, applied to ``probes``."""
        if self.V is None:
            return 0.0
        return self.V @ ((self.U @ probes) / (lam - self.rp)[:, None])


def _principal_parts(prob, pts, mult, box):
    """``(V, U, rp)``: the principal parts ``V_j U_j / (lam - r_j)`` of ``Delta^{-1} Delta'`` at
    the known roots ``pts`` near the contour (``U_j = S_j^{-1} W_j^H Delta'(r_j)``), stacked with
    the pole ``rp`` of each column; ``(None, None, None)`` if there is none."""
    alpha, Xb, Yb = box
    V_all, U_all, rr = [], [], []
    for lam, m in zip(pts, mult):
        # the step control needs the principal part only near the contour
        near = (lam.real > alpha - 0.5 * (Xb - alpha) - 0.1 * Yb and abs(lam.imag) < 1.5 * Yb)
        if not near:
            continue
        bases = prob.null_spaces(lam, int(m))
        if bases is None:
            continue
        V, W = bases
        dV = prob.d_lam(lam, V)
        S = W.conj().T @ dV
        if not np.all(np.isfinite(S)):
            continue
        smin = np.linalg.svd(S, compute_uv=False)[-1]
        if smin <= 1e-6 * np.linalg.norm(dV):
            continue  # W^H Delta' V (nearly) singular: a Jordan chain, no simple pole to remove
        U = np.linalg.solve(S, prob.d_lam(lam, W, adjoint=True).conj().T)  # S^{-1} W^H Delta'(lam)
        for VV, UU, rt in ([(V, U, lam)] if lam.imag == 0 else [(V, U, lam), (V.conj(), U.conj(), lam.conjugate())]):
            V_all.append(VV)
            U_all.append(UU)
            rr.append(np.full(VV.shape[1], rt))
    if not V_all:
        return None, None, None
    return np.hstack(V_all), np.vstack(U_all), np.concatenate(rr)
