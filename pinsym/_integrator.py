"""The integrator behind :mod:`pinsym.simulate`: the classical fourth-order Runge--Kutta method of
steps for eq. (pintransdelayM), ``y' = -K y(t) + A y(t - tau_r) - c D y(t - tau_p)``.

=========================  ==================================================================
:class:`History`           the initial function ``phi`` on ``[-max delay, 0]`` and its values
:class:`Stepper`           RK4 steps on a uniform grid, keeping only the history window
                           that the delays need; delayed values between grid points by
                           cubic Hermite interpolation
=========================  ==================================================================
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .errors import ParameterError

__all__ = ["History", "Stepper", "GRID_RTOL"]

#: Relative tolerance for deciding that a delay is an integer multiple of ``dt`` (or that
#: a delayed time falls on the grid): rounding of ``tau / dt`` stays far below it.
GRID_RTOL = 1e-9

#: most entries (steps x nodes) advanced per block of steps: 2^19 keeps a block of a 10^5-node
#: network within the cache (t_end = 5 there: 2.2-2.5 s, against 3.0-3.7 s with 2^20 and 3.4 s
#: with 2^17); smaller networks are limited by the delay instead
BLOCK_ENTRIES = 2 ** 19

#: sparse networks of at least this many nodes are integrated in reverse Cuthill-McKee order
REORDER_MIN_N = 20000


class History:
    """The initial function in ``y = x - s``; callable on ``t <= 0``."""

    def __init__(self, history, n, s, default):
        self.n = n
        self.factor = 1.0
        if history is None:
            history = s + default
        if callable(history):
            self.func = history
            self.const = None
            self.s = s
            self.const0 = self._eval(0.0)
        else:
            try:
                v = np.array(history, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(f"history: expected a number, an array of shape ({n},) or a "
                                     f"callable, got {history!r}") from None
            if v.ndim == 0:
                v = np.full(n, float(v))
            if v.shape != (n,):
                raise ParameterError(f"history: expected a scalar or shape ({n},), got shape {v.shape}")
            if not np.all(np.isfinite(v)):
                raise ParameterError(f"history: values must be finite, got {v!r}")
            self.func = None
            self.const = v - s
            self.const0 = self.const

    def _eval(self, t):
        try:
            v = np.asarray(self.func(t), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"history: phi({t!r}) cannot be read as a float vector ({exc})") from None
        if v.ndim == 0:
            v = np.full(self.n, float(v))
        if v.shape != (self.n,):
            raise ParameterError(f"history: phi({t!r}) has shape {v.shape}, expected ({self.n},)")
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"history: phi({t!r}) is not finite: {v!r}")
        return v - self.s

    def __call__(self, t):
        if self.func is None:
            return self.factor * self.const
        return self.factor * self._eval(t)

class Stepper:
    """RK4 method of steps for ``y' = -M0 y + sum_q B_q y(t - tau_q)``.

    The stored window is a linear buffer (rows ``j - base`` for grid index ``j``) that is
    shifted back to its start when full, so every delayed lookup is a contiguous slice.
    """

    def __init__(self, net, dt, hist):
        n = net.n
        h = dt
        self.n, self.h, self.hist = n, h, hist
        self.perm = self.order = None
        if net.is_sparse and n >= REORDER_MIN_N:
            # nodes in reverse Cuthill-McKee order inside the stepper: the delayed products
            # read y at a node's neighbours, and this ordering keeps those reads near in memory
            # (E-R n = 10^5, mean degree 3.4: 21-column product 27 ms -> 11 ms).  The output
            # (:meth:`external`) is in the caller's order.
            from scipy.sparse.csgraph import reverse_cuthill_mckee

            from .model import PinnedNetwork

            L = sp.csr_matrix(net.L)
            pattern = (abs(L) + abs(L.T)).tocsr()
            p = np.asarray(reverse_cuthill_mckee(pattern, symmetric_mode=True), dtype=np.intp)
            inv = np.empty_like(p)
            inv[p] = np.arange(n)
            self.perm, self.order = p, inv
            net = PinnedNetwork(L[p][:, p].tocsr(), pinned=np.sort(inv[np.asarray(net.pinned, dtype=np.intp)]),
                                c=net.c, tau_r=net.tau_r, tau_p=net.tau_p)
        c = net.c if net.m else 0.0
        d = np.asarray(net.pinned_mask)
        idx = np.asarray(net.pinned, dtype=np.intp)
        tr, tp = net.tau_r, net.tau_p
        # undelayed part M0 (y' = -M0 y + ...)
        if tr > 0:
            m0 = np.asarray(net.degrees, dtype=float).copy()
            if tp == 0:
                m0 = m0 + c * d
            self.mode, self.M0 = "diag", m0
        else:
            M0 = net.L + c * net.D if tp == 0 and c else net.L
            if net.is_sparse:
                self.mode, self.M0 = "stage", sp.csr_matrix(M0)
            else:
                self.M0 = np.array(M0, dtype=float)
                self.mode = "dense" if n <= 1000 else "stage"
        # delayed groups: (tau, kind, operator)
        groups = []
        A = net.A
        has_A = (A.nnz > 0) if sp.issparse(A) else bool(np.any(A))
        if tr > 0 and tp > 0 and tr == tp:
            op = A - c * net.D if c else A
            groups.append((tr, "mat", sp.csr_matrix(op) if sp.issparse(op) else np.array(op)))
        else:
            if tr > 0 and has_A:
                groups.append((tr, "mat", A))
            if tp > 0 and c and idx.size:
                groups.append((tp, "pin", idx))
        self.c = c
        # interpolation data per group and stage offset (0 and 1/2)
        self.groups = []
        B = 1024
        back = 1
        for tau, kind, op in groups:
            offs = []
            for s_off in (0.0, 0.5):
                u = s_off - tau / h
                i0 = math.floor(u)
                sig = u - i0
                if sig < GRID_RTOL * max(1.0, tau / h):
                    sig = 0.0
                elif sig > 1 - GRID_RTOL * max(1.0, tau / h):
                    sig, i0 = 0.0, i0 + 1
                top = i0 + (1 if sig > 0 else 0)    # largest relative index used
                limit = -top if s_off == 0.0 else 1 - top
                B = min(B, limit)
                back = max(back, -i0)
                w = _hermite(sig)
                offs.append((i0, sig, (w[0], w[1] * h, w[2], w[3] * h)))
            opT = op.T if kind == "mat" and not sp.issparse(op) else op
            self.groups.append((kind, op, opT, offs))
        if B < 1:
            raise ParameterError(f"dt: {dt!r} exceeds the smallest positive delay")
        B = max(1, min(B, BLOCK_ENTRIES // max(n, 1)))
        self.block = B
        self.back = back
        self.cap = cap = 2 * (back + B + 2) + 16
        self.Ybuf = np.zeros((cap, n))
        self._work = np.empty((2, n))
        self.Fbuf = np.zeros((cap, n))
        self.base = -back          # grid index of buffer row 0
        self.k = 0
        # RK4 step operators
        if self.mode == "diag":
            m0 = self.M0
            self.P, self.C0, self.Ch, self.C1 = _rk4_operators(lambda v: m0 * v, np.ones(n), np.zeros(n), h)
        elif self.mode == "dense":
            M0 = self.M0
            ops = _rk4_operators(lambda v: M0 @ v, np.eye(n), np.zeros((n, n)), h)
            self.P, self.C0T, self.ChT, self.C1T = ops[0], ops[1].T, ops[2].T, ops[3].T
        # history in the buffer: y_j for j = -back .. 0 (y'_j, j < 0, is never used; nor is y_j
        # for j h < -max_delay, which only off-grid delays reach, so phi is not called there)
        tmin = -net.max_delay
        for j in range(-back, 1):
            self.Ybuf[j - self.base] = self._history(max(j * h, tmin))
        y0 = self.Ybuf[-self.base].copy()
        G0, _ = self._forcing(0, 0)
        self.Fbuf[-self.base] = G0[0] - self._apply_M0(y0[None, :])[0]
        self.y = y0

    # -------------------------------------------------------------- pieces
    def _history(self, t):
        """The history at ``t <= 0`` in the stepper's node order."""
        v = self.hist(t)
        return v if self.perm is None else v[self.perm]

    def external(self, Y):
        """States ``Y`` (rows, or one vector) in the caller's node order (a copy when reordered)."""
        return Y if self.order is None else Y[..., self.order]

    def _apply_M0(self, Y):
        """Rows of ``Y`` times ``M0^T`` (i.e. ``M0 @ y`` for each row ``y``)."""
        if self.mode == "diag":
            return Y * self.M0
        if sp.issparse(self.M0):
            return np.asarray((self.M0 @ Y.T).T)
        return Y @ self.M0.T

    def _delayed(self, k, rows, off, cols):
        """Delayed values ``y((j + s_off) h - tau)`` for ``j = k .. k + rows - 1``, a new array."""
        i0, sig, w = off
        r = k + i0 - self.base
        Yb, Fb = self.Ybuf, self.Fbuf
        if cols is None:
            if sig == 0.0:
                V = Yb[r:r + rows]          # a view: the callers copy (concatenate)
            else:
                V = w[0] * Yb[r:r + rows]
                V += w[1] * Fb[r:r + rows]
                V += w[2] * Yb[r + 1:r + 1 + rows]
                V += w[3] * Fb[r + 1:r + 1 + rows]
        else:
            if sig == 0.0:
                V = Yb[r:r + rows, cols]
            else:
                V = (w[0] * Yb[r:r + rows, cols] + w[1] * Fb[r:r + rows, cols]
                     + w[2] * Yb[r + 1:r + 1 + rows, cols] + w[3] * Fb[r + 1:r + 1 + rows, cols])
        if sig > 0 and k + i0 < 0:
            # before t = 0: the history itself (the stored y'_0 is y'(0+), not phi'(0-))
            for q in range(min(rows, -(k + i0))):
                v = self._history((k + i0 + q + sig) * self.h)
                V[q] = v if cols is None else v[cols]
        return V

    def _forcing(self, k, b):
        """Delayed forcing ``g`` at ``t_j`` (``j = k .. k + b``) and at ``t_j + h/2`` (``j < k + b``)."""
        G0 = Gh = None
        for kind, op, opT, (o0, oh) in self.groups:
            if kind == "pin":
                if G0 is None:
                    G0, Gh = np.zeros((b + 1, self.n)), np.zeros((b, self.n))
                G0[:, op] -= self.c * self._delayed(k, b + 1, o0, op)
                if b:
                    Gh[:, op] -= self.c * self._delayed(k, b, oh, op)
                continue
            V = np.concatenate((self._delayed(k, b + 1, o0, None), self._delayed(k, b, oh, None)))
            # rows contiguous: the steps read G row by row (the transpose of a sparse product
            # is a strided view, and every elementwise pass over it would miss the cache)
            G = np.ascontiguousarray((op @ V.T).T) if sp.issparse(op) else V @ opT
            if G0 is None:
                G0, Gh = G[:b + 1], G[b + 1:]
            else:
                G0 += G[:b + 1]
                Gh += G[b + 1:]
        if G0 is None:
            G0, Gh = np.zeros((b + 1, self.n)), np.zeros((b, self.n))
        return G0, Gh

    def scale(self, factor):
        """Multiply the stored window (and the history) by ``factor``."""
        self.Ybuf *= factor
        self.Fbuf *= factor
        self.y = self.Ybuf[self.k - self.base]
        self.hist.factor *= factor

    def step(self, b):
        """Advance ``b <= block`` steps; return ``y`` at the new grid points, shape (b, n).

        The result is a view into the buffer, valid until the next call of ``step`` or ``scale``.
        """
        k, h = self.k, self.h
        if k + 1 + b - self.base > self.cap:
            lo = k - self.back - self.base            # keep grid indices k - back .. k
            keep = self.back + 1
            self.Ybuf[:keep] = self.Ybuf[lo:lo + keep]
            self.Fbuf[:keep] = self.Fbuf[lo:lo + keep]
            self.base = k - self.back
            self.y = self.Ybuf[self.back]
        G0, Gh = self._forcing(k, b)
        r = k + 1 - self.base
        Y = self.Ybuf[r:r + b]
        y = self.y
        if self.mode == "diag":
            # row by row, with one work vector: no (b, n) temporaries (at n = 10^5 their
            # allocation and passes over memory cost more than the arithmetic)
            # (the sums in the order P y + ((C0 g0 + Ch gh) + C1 g1), as a block would add them)
            P, C0, Ch, C1 = self.P, self.C0, self.Ch, self.C1
            f, t = self._work
            for j in range(b):
                yj = Y[j]
                np.multiply(C0, G0[j], out=f)
                np.multiply(Ch, Gh[j], out=t)
                f += t
                np.multiply(C1, G0[j + 1], out=t)
                f += t
                np.multiply(P, y, out=yj)
                yj += f
                y = yj
        elif self.mode == "dense":
            F = G0[:-1] @ self.C0T
            F += Gh @ self.ChT
            F += G0[1:] @ self.C1T
            P = self.P
            for j in range(b):
                yj = Y[j]
                np.matmul(P, y, out=yj)
                yj += F[j]
                y = yj
        else:
            M0 = self.M0
            for j in range(b):
                g0, gh, g1 = G0[j], Gh[j], G0[j + 1]
                k1 = g0 - M0 @ y
                k2 = gh - M0 @ (y + (0.5 * h) * k1)
                k3 = gh - M0 @ (y + (0.5 * h) * k2)
                k4 = g1 - M0 @ (y + h * k3)
                Y[j] = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
                y = Y[j]
        Fd = self.Fbuf[r:r + b]
        if self.mode == "diag":
            np.multiply(Y, self.M0, out=Fd)
            np.subtract(G0[1:], Fd, out=Fd)
        else:
            np.subtract(G0[1:], self._apply_M0(Y), out=Fd)
        self.y = Y[-1]
        self.k = k + b
        return Y

def _rk4_operators(apply, I, Z, h):
    """``P, C0, Ch, C1`` with RK4 step ``y+ = P y + C0 g0 + Ch gh + C1 g1`` for ``y' = -M0 y + g``.

    ``I`` and ``Z`` are the identity and zero (matrices, or ones and zeros vectors for a
    diagonal ``M0``); by linearity the step applied to them gives the operators.
    """

    def step(y, g0, gh, g1):
        k1 = g0 - apply(y)
        k2 = gh - apply(y + (0.5 * h) * k1)
        k3 = gh - apply(y + (0.5 * h) * k2)
        k4 = g1 - apply(y + h * k3)
        return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    return step(I, Z, Z, Z), step(Z, I, Z, Z), step(Z, Z, I, Z), step(Z, Z, Z, I)

def _hermite(s):
    """Cubic Hermite weights ``(h00, h10, h01, h11)`` at ``s in [0, 1)``."""
    s2, s3 = s * s, s * s * s
    return (2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2)
