"""Chebyshev collocation of the infinitesimal generator, and its shift-invert operator.

Private module of :mod:`pinsym.spectrum` (the search, :mod:`~pinsym.spectrum.search`, explores
it with shift-invert Arnoldi).  The delay equation
``y' = -K y + A y(t - tau_r) - c D y(t - tau_p)`` has, on the state space
``C([-tau, 0], R^n)`` with ``tau = max(tau_r, tau_p)``, the infinitesimal generator
``(A phi)(theta) = phi'(theta)`` with the domain condition
``phi'(0) = -K phi(0) + A phi(-tau_r) - c D phi(-tau_p)``.  Its eigenvalues are the
characteristic roots.  Collocating at the ``N + 1`` Chebyshev points
``theta_j = tau (x_j - 1) / 2``, ``x_j = cos(j pi / N)`` (Breda, Maset & Vermiglio,
SIAM J. Sci. Comput. 27 (2005) 482-495) gives a matrix of order ``n (N + 1)`` whose
rightmost eigenvalues converge spectrally to the rightmost roots.

The derivative block is ``Dtheta (x) I_n`` with a scalar ``N x N`` core, so the
shift-invert operator ``(A_N - sigma I)^{-1}`` costs one factorisation of the
``n x n`` matrix ``S(sigma) = sigma I + K - e_r(sigma) A + c e_p(sigma) D`` per shift,
where ``e_k(sigma)`` is the collocation approximation of ``exp(-sigma tau_k)``, plus
``O(n N)`` work per application.  This is what makes large sparse networks feasible.

===============================  ==================================================================
:class:`Collocation`             the collocated generator of one network with ``N`` intervals
:meth:`Collocation.dense_matrix` its full matrix of order ``n (N + 1)``
:meth:`Collocation.shift_invert` ``(A_N - sigma I)^{-1}`` as a function, and ``S(sigma)``'s LU
:meth:`Collocation.rightward`    the rightmost eigenvalues, by Arnoldi on a Runge--Kutta step
:func:`cheb`                     Chebyshev points and differentiation matrix
:func:`lagrange_row`             the Lagrange basis on Chebyshev points at one point
===============================  ==================================================================

Examples
--------
Without delays the collocation is the matrix ``-(L + c D)`` itself (``N = 0``):

>>> import numpy as np
>>> from pinsym._delta import CharacteristicMatrix
>>> kit = CharacteristicMatrix.from_arrays([1.0, 1.0], np.array([[0., 1.], [1., 0.]]), d=[1.0, 0.0], c=1.0)
>>> Collocation(kit, 8).dense_matrix().tolist()
[[-2.0, 1.0], [1.0, -1.0]]
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .. import _run
from .._delta import _times

__all__ = ["Collocation", "cheb", "lagrange_row"]


def cheb(N):
    """Chebyshev points ``x_j = cos(j pi / N)`` and the differentiation matrix (Trefethen, *Spectral Methods in MATLAB*)."""
    if N == 0:
        return np.zeros((1, 1)), np.ones(1)
    j = np.arange(N + 1)
    x = np.cos(np.pi * j / N)
    cw = np.ones(N + 1)
    cw[0] = cw[-1] = 2.0
    cw *= (-1.0) ** j
    X = x[:, None] - x[None, :]
    Dm = np.outer(cw, 1.0 / cw) / (X + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    return Dm, x


#: most restarts of ARPACK in :meth:`Collocation.rightward`
RIGHTWARD_MAXITER = 1000

#: Arnoldi steps of the fallback of :meth:`Collocation.rightward` when ARPACK converges to nothing
RITZ_STEPS = 60


def _ritz(apply, v0, m, nev):
    """The ``nev`` Ritz values of largest modulus, and their Ritz vectors, of ``m`` steps of
    Arnoldi (modified Gram-Schmidt, reorthogonalised once) on ``apply`` from ``v0``: estimates
    whether converged or not."""
    size = v0.size
    Q = np.zeros((m + 1, size))
    H = np.zeros((m + 1, m))
    Q[0] = v0 / np.linalg.norm(v0)
    j = 0
    for j in range(m):
        w = np.asarray(apply(Q[j]), dtype=float).ravel()
        for _ in range(2):
            c = Q[: j + 1] @ w
            w -= c @ Q[: j + 1]
            H[: j + 1, j] += c
        H[j + 1, j] = np.linalg.norm(w)
        if H[j + 1, j] <= 1e-14 * np.abs(H[: j + 2, j]).max():
            j += 1
            break
        Q[j + 1] = w / H[j + 1, j]
    else:
        j = m
    theta, Y = np.linalg.eig(H[:j, :j])
    order = np.argsort(-np.abs(theta), kind="stable")[:nev]
    return theta[order], Q[:j].T @ Y[:, order]


def lagrange_row(x, xstar):
    """Values at ``xstar`` of the Lagrange basis on Chebyshev points ``x`` (barycentric formula)."""
    N = x.size - 1
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = xstar - x
    hit = np.flatnonzero(np.abs(diff) < 1e-15)
    if hit.size:
        row = np.zeros(N + 1)
        row[hit[0]] = 1.0
        return row
    t = w / diff
    return t / t.sum()


class Collocation:
    """The collocated generator of a network with ``N`` intervals.

    Parameters
    ----------
    prob : CharacteristicMatrix
        The network's kit (:class:`pinsym._delta.CharacteristicMatrix`).
    N : int
        Number of collocation intervals (0 without delays).
    """

    #: a delay with ``tau * scale`` below this is treated as zero by the *search* (the
    #: rightmost roots move by O(tau * scale) relative, and the other roots have real parts
    #: of order log(tau * scale) / tau); the polish always uses the true delays.
    NEGLIGIBLE = 1e-10

    def __init__(self, prob, N):
        self.prob = prob
        scale = prob.scale()
        self.tau_r = prob.tau_r if prob.tau_r * scale > self.NEGLIGIBLE else 0.0
        self.tau_p = prob.tau_p if prob.tau_p * scale > self.NEGLIGIBLE else 0.0
        self.tau = max(self.tau_r, self.tau_p)
        if self.tau == 0.0:
            N = 0
        self.N = N
        Dx, x = cheb(N)
        self.x = x
        self.Dt = (2.0 / self.tau) * Dx if N else Dx
        # interpolation rows at -tau_r and -tau_p (only for positive delays)
        self.ell = {}
        for name, t in (("r", self.tau_r), ("p", self.tau_p)):
            if t > 0.0:
                self.ell[name] = lagrange_row(x, 1.0 - 2.0 * t / self.tau)

    @property
    def size(self):
        return self.prob.n * (self.N + 1)

    # ---------------------------------------------------------------- dense matrix
    def dense_matrix(self):
        """The full collocation matrix of order ``n (N + 1)`` (small problems and tests only)."""
        p, n, N = self.prob, self.prob.n, self.N
        A = p.A_dense()
        negcD = np.diag(-p.c * p.d)
        K = np.diag(p.k)
        M = np.zeros(((N + 1) * n, (N + 1) * n))
        blk0 = -K.copy()
        if self.tau_r == 0.0:
            blk0 += A
        if self.tau_p == 0.0:
            blk0 += negcD
        for j in range(N + 1):
            B = blk0.copy() if j == 0 else np.zeros((n, n))
            if "r" in self.ell:
                B += self.ell["r"][j] * A
            if "p" in self.ell:
                B += self.ell["p"][j] * negcD
            M[:n, j * n:(j + 1) * n] = B
        if N:
            M[n:, :] = np.kron(self.Dt[1:, :], np.eye(n))
        return M

    # ---------------------------------------------------------------- shift-invert
    def shift_invert(self, sigma):
        """Return ``(apply, S_factor)``: ``apply(w) = (A_N - sigma I)^{-1} w``."""
        p, n, N = self.prob, self.prob.n, self.N
        sigma = complex(sigma)
        e = {"r": 1.0, "p": 1.0}
        h = {}
        if N:
            core = self.Dt[1:, 1:] - sigma * np.eye(N)
            lu = sla.lu_factor(core, check_finite=False)
            Md0 = sla.lu_solve(lu, self.Dt[1:, 0].astype(complex), check_finite=False)
            for name, row in self.ell.items():
                e[name] = row[0] - row[1:] @ Md0
                # h = row[1:] @ M  ->  M^T h = row[1:]
                h[name] = sla.lu_solve(lu, row[1:].astype(complex), trans=1, check_finite=False)
            # the N x N core is small: apply its inverse (one matrix product per application
            # instead of a LAPACK call on N x n)
            core_inv = sla.lu_solve(lu, np.eye(N, dtype=complex), check_finite=False)
        else:
            lu = Md0 = core_inv = None
        S = p.solver(sigma, er=e["r"], ep=e["p"])
        cd = p.c * p.d
        A = p.Aop

        def apply(w):
            _run.tick(0)  # the time budget is checked at each Arnoldi step
            w = np.asarray(w, dtype=complex).ravel()
            rhs = w[:n].copy()
            if N:
                W = w[n:].reshape(N, n)
                if "r" in h:
                    rhs -= _times(A, h["r"] @ W)  # (a dense real A is not copied to complex)
                if "p" in h:
                    rhs += cd * (h["p"] @ W)
            u0 = -S.solve(rhs)
            if not N:
                return u0
            out = np.empty(n * (N + 1), dtype=complex)
            out[:n] = u0
            out[n:] = (core_inv @ W - Md0[:, None] * u0[None, :]).ravel()
            return out

        return apply, S

    # ---------------------------------------------------------------- the rightmost eigenvalues
    def _generator(self):
        """``f(U, out)``: ``out = A_N U`` for real states ``U`` of shape ``(N + 1, n)`` (row ``j``
        the value at ``theta_j``, row 0 at ``theta = 0``): ``O(n N^2 + nnz A)`` per product."""
        p = self.prob
        A, k, cd = p.Aop, p.k, p.c * p.d
        D1 = self.Dt[1:]
        rows = [self.ell[name] for name in ("r", "p") if name in self.ell]
        R = np.array(rows) if rows else None
        ir = 0 if "r" in self.ell else None
        ip = (1 if ir is not None else 0) if "p" in self.ell else None

        def f(U, out):
            np.matmul(D1, U, out=out[1:])
            Z = R @ U if R is not None else None
            ur = Z[ir] if ir is not None else U[0]
            up = Z[ip] if ip is not None else U[0]
            out[0] = _times(A, ur)
            out[0] -= k * U[0]
            out[0] -= cd * up

        return f

    def step_bound(self):
        """An estimate ``rho`` of the spectral radius of ``A_N``: the scalar core's (the spurious
        eigenvalues, of order ``N^2 / tau``) plus a Gershgorin bound of the network's row, with
        the Lebesgue sums of the interpolation rows."""
        p = self.prob
        core = float(np.max(np.abs(np.linalg.eigvals(self.Dt[1:, 1:])))) if self.N else 0.0
        lr = float(np.abs(self.ell["r"]).sum()) if "r" in self.ell else 1.0
        lp = float(np.abs(self.ell["p"]).sum()) if "p" in self.ell else 1.0
        absrow = np.asarray(abs(p.A).sum(axis=1)).ravel()
        net = float(np.max(p.k + absrow * lr + p.c * p.d * lp, initial=0.0))
        return core + net

    def rightward(self, nev, tol=1e-6, seed=2024, ncv=None, steps=1):
        """The ``nev`` rightmost eigenvalues of ``A_N``, whatever their imaginary parts.

        Shift-invert Arnoldi finds the eigenvalues nearest a shift; a large network has so many
        roots near the origin that a complex pair farther up but farther right is not among
        them.  The exponential orders by real part: ``|e^{h lam}| = e^{h Re lam}``.  Arnoldi
        (ARPACK, largest modulus) runs on one classical Runge--Kutta step ``R(h A_N)`` of
        ``e^{h A_N}`` with ``h = 2.5 / rho`` (:meth:`step_bound`), inside the method's stability
        region for every eigenvalue, so the spurious ones far left are damped and
        ``|R(h lam)| = e^{h Re lam} (1 + O((h |lam|)^5))`` keeps the order of the rightmost.  Each
        Ritz vector's Rayleigh quotient on ``A_N`` is the estimate.  If a Ritz value is not
        the Runge--Kutta image of its estimate, or the image exceeds ``e^{h Re lam}`` by more
        than 1 % (an eigenvalue outside the stability region, where the bound was too small,
        grows fastest), the step is halved and the run repeated.  When ARPACK converges to
        nothing (the rightmost eigenvalues crowd at nearly equal real parts), the Ritz values of
        :data:`RITZ_STEPS` unrestarted Arnoldi steps are the estimates.

        Parameters
        ----------
        nev : int
            Eigenvalues asked for.
        tol : float
            ARPACK's relative tolerance on the Ritz values of the step (the search uses
            ``pinsym.spectrum.search.RIGHTWARD_TOL = 1e-3``).
        seed : int
            Of the random start vector (the run is deterministic).
        ncv : int or None
            Arnoldi vectors kept between restarts (default ``max(2 nev + 1, 20)``).
        steps : int
            Runge--Kutta steps per application (1: the fewest products per Krylov dimension;
            2 and 4 measured no faster at 1e4 and 1e5 nodes).

        Returns ``(values, vectors, residuals)``, rightmost first: the estimates, their vectors'
        first ``n`` components (the value at ``theta = 0``) as columns, and the residual norms
        ``||A_N v - lam v||`` of the unit Ritz vectors; fewer than ``nev`` when ARPACK stops
        early.
        """
        import scipy.sparse.linalg as spla
        from threadpoolctl import threadpool_limits

        # the products have a core of N + 1 rows: with two OpenBLAS threads each took 7 times
        # as long (1e4 nodes: 1.9 ms against 0.29 ms; the run 7.9 s against 2.3 s)
        with threadpool_limits(limits=1, user_api="blas"):
            return self._rightward(nev, tol, seed, ncv, steps, spla)

    def _rightward(self, nev, tol, seed, ncv, steps, spla):
        n, N = self.prob.n, self.N
        size = self.size
        nev = min(nev, size - 2)
        f = self._generator()
        h = 2.5 / max(self.step_bound(), 1e-300)
        rng = np.random.default_rng(seed)
        v0 = rng.standard_normal(size)
        K1, K2, W = (np.empty((N + 1, n)) for _ in range(3))

        for _attempt in range(4):
            def rk4(x, h=h):
                # x + h/6 (k1 + 2 k2 + 2 k3 + k4) with two work arrays
                f(x, K1)
                acc = x + (h / 6.0) * K1
                np.multiply(K1, 0.5 * h, out=W)
                np.add(W, x, out=W)
                f(W, K2)
                acc += (h / 3.0) * K2
                np.multiply(K2, 0.5 * h, out=W)
                np.add(W, x, out=W)
                f(W, K1)
                acc += (h / 3.0) * K1
                np.multiply(K1, h, out=W)
                np.add(W, x, out=W)
                f(W, K2)
                acc += (h / 6.0) * K2
                return acc

            def step(x):
                _run.tick(0)
                x = np.asarray(x, dtype=float).reshape(N + 1, n)
                for _ in range(steps):
                    x = rk4(x)
                return x.ravel()

            op = spla.LinearOperator((size, size), matvec=step, dtype=float)
            ncv = min(size, ncv or max(2 * nev + 1, 20))
            try:
                mu, V = spla.eigs(op, k=nev, which="LM", ncv=ncv, v0=v0, tol=tol, maxiter=RIGHTWARD_MAXITER)
            except spla.ArpackNoConvergence as exc:
                mu, V = exc.eigenvalues, exc.eigenvectors
                if mu.size == 0:
                    # nothing converged: the rightmost eigenvalues crowd on a curve of nearly
                    # equal real parts (a directed ring's modes, 2e-5 apart), which no restart
                    # separates.  The Ritz values of one unrestarted Arnoldi run still show where
                    # they are, which is all a shift needs
                    mu, V = _ritz(step, v0, min(size - 1, RITZ_STEPS), nev)
            lam = np.empty(mu.size, dtype=complex)
            res = np.empty(mu.size)
            AV = np.empty((N + 1, n))
            ok = True
            for j in range(mu.size):
                v = V[:, j] / np.linalg.norm(V[:, j])
                # A_N is real: its product with a complex vector, by parts
                f(np.ascontiguousarray(v.real).reshape(N + 1, n), AV)
                w = AV.ravel().copy()
                f(np.ascontiguousarray(v.imag).reshape(N + 1, n), AV)
                w = w + 1j * AV.ravel()
                lam[j] = np.vdot(v, w)
                res[j] = np.linalg.norm(w - lam[j] * v)
                z = h * lam[j]
                r = (1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24) ** steps
                # the Ritz value is the image of the estimate, and the image is (to 1 %) the
                # exponential's: otherwise the estimate lies where the step does not follow
                # e^{h lam} (outside the stability region, |R| > 1 far left), and the largest
                # images are not the rightmost eigenvalues
                if not (abs(abs(r) - abs(mu[j])) <= 1e-3 * max(abs(mu[j]), 1.0)
                        and abs(r) <= 1.01 * np.exp(min(z.real * steps, 700.0))):
                    ok = False
            if ok:
                break
            h /= 2.0
        order = np.argsort(-lam.real, kind="stable")
        return lam[order], V[:n, order], res[order]
