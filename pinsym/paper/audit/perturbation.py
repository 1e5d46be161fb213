"""The claims of Section V, small and large pinning strengths: Props. 4 and 5 and Figs. Fig4_small_c, Fig5."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ... import _validate as _v
from ...criteria import large_c_limit, small_c_estimate, small_c_slope
from ...errors import ParameterError
from ...margins import delay_margin
from ...model import PinnedNetwork
from ...spectrum import count_roots_right_of, dominant_root
from .. import ER_NETWORK, FIG_LARGE_C, LARGE_C_DELAY_LIMIT
from ..instance import network
from ..panels import loglog_slope
from .claims import ENSEMBLE_MAJORITY, Claim, _below, _claim, _g, _is
from .shared import DIRECTED_CHORDS_EDGES, Prop4Ensemble, _digraph_network, prop4_ensemble

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["check_psi_phi_swap", "check_prop4_first_order", "check_prop4_pinned", "check_prop4_tau_r",
           "check_prop4_mean_degree", "check_fig4_error_trends", "check_mean_degree", "check_prop5_pi_half",
           "check_prop5_limit", "check_i_n_minus_m", "check_fig5_caption"]


# ============================================================ Section V: small and large c
def check_psi_phi_swap(net: PinnedNetwork | None = None, h: float = 1e-4) -> Claim:
    """Section V: "psi^1 and phi^1 ... are, respectively, the right and left eigenvectors of L".

    The definition two sentences earlier makes ``phi^i`` the right and ``psi^i`` the left
    eigenvector of ``Sigma(0, sigma_i)``; ``Sigma(0, 0) = -L``.  On a digraph whose left null
    vector is not constant: which null vector is which, and eq. (lambda11) with the two roles
    swapped against the slope of the certified dominant root (Richardson of two differences).

    Parameters
    ----------
    net : PinnedNetwork, optional
        Strongly connected digraph (default: :data:`DIRECTED_CHORDS_EDGES`, node 0 pinned,
        ``tau_r = 0.5``, ``tau_p = 0.1``).
    h : float
        Step of the differences in ``c``.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.small_c_slope`.
    """
    import scipy.linalg as sla

    net = _digraph_network(DIRECTED_CHORDS_EDGES, [0], tau_r=0.5, tau_p=0.1) if net is None else net
    L = np.asarray(net.L.toarray() if net.is_sparse else net.L, dtype=float)
    A, D = np.diag(np.diag(L)) - L, np.diag(net.pinned_mask)
    one = np.ones(net.n)
    psi = sla.null_space(L.T)[:, 0]
    psi = psi / psi.sum()
    right_res = float(np.linalg.norm(L @ psi) / np.linalg.norm(psi))          # is psi a right null vector?
    slope_def = small_c_slope(net)
    # the swapped roles: psi' = phi^1 = 1 (right), phi' = psi^1 (left), psi'^T phi' = 1
    slope_swap = -(one @ D @ psi) / (1 + net.tau_r * (one @ A @ psi))
    r1 = dominant_root(net.replace(c=h)).value.real / h
    r2 = dominant_root(net.replace(c=2 * h)).value.real / (2 * h)
    exact = 2 * r1 - r2                       # Richardson: the O(h) term cancels
    e_def, e_swap = abs(slope_def / exact - 1), abs(slope_swap / exact - 1)
    ok = right_res <= 1e-10 and e_swap <= 1e-4
    role = "not a right eigenvector" if right_res > 1e-10 else "a right eigenvector too: the swap is harmless"
    evidence = (f"network of {net.n} nodes: ||L phi^1|| {_is(np.linalg.norm(L @ one), 1e-12)} for phi^1 = 1, the left "
                f"null vector psi^1 has ||L psi^1|| / ||psi^1|| {_is(right_res, 1e-12)} ({role}); "
                f"lambda_1^1 from (lambda11) as defined: {_g(slope_def, 6)}, with psi, phi swapped: "
                f"{_g(slope_swap, 6)}, slope of the exact root: {_g(exact, 6)} (relative error {_is(e_def, 1e-6)} as "
                f"defined, {_g(e_swap, 2)} swapped)")
    return _claim("psi-phi-swap", "Section V, before eq. (lambda11)",
                  "psi^1 and phi^1 (of sigma_1 = 0) are, respectively, the right and left eigenvectors of L "
                  "(against the definition: phi^i right, psi^i left eigenvector of Sigma(0, sigma_i) = -L at 0)",
                  ok, evidence, {"||L psi|| / ||psi||": _below(right_res, 1e-12), "slope as defined": slope_def,
                                 "slope swapped": float(slope_swap), "exact slope": float(exact)})


def check_prop4_first_order(net: PinnedNetwork | None = None, cs: Sequence[float] = (0.01, 0.02, 0.04)) -> Claim:
    """Prop. 4, eq. (approxc): for small ``c`` all roots have ``Re < 0`` and ``lambda_1 = lambda_1^1 c + o(c)``.

    Parameters
    ----------
    net : PinnedNetwork, optional
        Strongly connected, pinned nodes (default: the paper's network, 30 % pinned,
        ``tau_r = tau_p = 0.1``).
    cs : sequence of float
        Small pinning strengths (at least two).

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For fewer than two ``cs``.
    """
    net = network()[0] if net is None else net
    cs = np.asarray(cs, dtype=float)
    exact = np.array([dominant_root(net.replace(c=float(c))).value.real for c in cs])
    est = np.array([small_c_estimate(net.replace(c=float(c))) for c in cs])
    order, _ = loglog_slope(cs, est - exact)
    ok = bool(np.all(exact < 0)) and order > 1.5    # o(c): order > 1; 1.5 leaves room for the O(c^3) term
    evidence = (f"c = {', '.join(_g(c) for c in cs)}: Re lambda_1 = {', '.join(_g(x, 5) for x in exact)}, "
                f"|est - exact| = {', '.join(_g(abs(e - x), 3) for e, x in zip(est, exact))}: fitted order "
                f"{_g(order, 4)} (o(c) needs > 1; expected 2)")
    return _claim("prop4-first-order", "Prop. 4, eq. (approxc)",
                  "For sufficiently small c all characteristic roots have negative real parts and "
                  "lambda_1(c) = lambda_1^1 c + o(c)", ok, evidence,
                  {"fitted order of the error": order, "max Re lambda_1": float(exact.max())})


def _trend(sweep, sign, what, ens):
    """``(fraction of draws, mean moves, text)`` of a trend of ``sweep``."""
    frac, mean_ok = sweep.fraction(sign, what), sweep.mean_moves(sign, what)
    y = -sweep.exact if what == "rate" else np.abs(sweep.estimate - sweep.exact)
    text = (f"{ens.size} draws of G({ens.n}, d/(n-1)): {what} {'rises' if sign > 0 else 'falls'} at every step of "
            f"{sweep.parameter} = {', '.join(_g(v) for v in sweep.values)} in {_g(100 * frac, 3)} % of the draws; "
            f"ensemble mean {', '.join(_g(m, 3) for m in y.mean(axis=1))} "
            f"(sd {', '.join(_g(s, 2) for s in y.std(axis=1))})")
    return frac, mean_ok, text


def check_prop4_pinned(ensemble: Prop4Ensemble | None = None) -> Claim:
    """Prop. 4: "the convergence rate is improved if the number of pinned nodes is increased".

    Parameters
    ----------
    ensemble : Prop4Ensemble, optional
        Default :func:`prop4_ensemble` ``()``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        As :func:`prop4_ensemble`.
    """
    ens = prop4_ensemble() if ensemble is None else ensemble
    frac, mean_ok, text = _trend(ens.sweeps["f"], +1, "rate", ens)
    return _claim("prop4-pinned", "Prop. 4, text after eq. (approxc1)",
                  f"For small c ({_g(ens.fixed['c'])}) the convergence rate -Re lambda_1 improves when the number of "
                  f"pinned nodes increases. Reading: pinned sets nested, on an ensemble of graphs",
                  frac >= ENSEMBLE_MAJORITY and mean_ok, text,
                  {"fraction of draws": frac, "ensemble mean monotone": mean_ok, "draws": ens.size})


def check_prop4_tau_r(ensemble: Prop4Ensemble | None = None) -> Claim:
    """Prop. 4: "the convergence rate is improved if ... the transmission delay is reduced".

    Parameters
    ----------
    ensemble : Prop4Ensemble, optional
        Default :func:`prop4_ensemble` ``()``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        As :func:`prop4_ensemble`.
    """
    ens = prop4_ensemble() if ensemble is None else ensemble
    frac, mean_ok, text = _trend(ens.sweeps["tau_r"], -1, "rate", ens)
    return _claim("prop4-tau-r", "Prop. 4, text after eq. (approxc1)",
                  f"For small c ({_g(ens.fixed['c'])}) the convergence rate improves when tau_r is reduced (on an "
                  f"ensemble of graphs)",
                  frac >= ENSEMBLE_MAJORITY and mean_ok, text,
                  {"fraction of draws": frac, "ensemble mean monotone": mean_ok, "draws": ens.size})


def check_prop4_mean_degree(ensemble: Prop4Ensemble | None = None) -> Claim:
    """Prop. 4: "the convergence rate is improved if ... the mean degree is decreased", at ``tau_r > 0`` and ``= 0``.

    Parameters
    ----------
    ensemble : Prop4Ensemble, optional
        Default :func:`prop4_ensemble` ``()``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        As :func:`prop4_ensemble`.
    """
    ens = prop4_ensemble() if ensemble is None else ensemble
    on = ens.sweeps["mean_degree"]
    off = ens.sweeps["mean_degree at tau_r = 0"]
    f_on, m_on, t_on = _trend(on, -1, "rate", ens)
    f_off, m_off, _t = _trend(off, -1, "rate", ens)
    f_rev = off.fraction(+1, "rate")
    holds_on = f_on >= ENSEMBLE_MAJORITY and m_on
    holds_off = f_off >= ENSEMBLE_MAJORITY and m_off
    evidence = (f"tau_r = {_g(on.tau_r)}: {t_on}; tau_r = 0: the rate falls with d in {_g(100 * f_off, 3)} % of the "
                f"draws and rises in {_g(100 * f_rev, 3)} % "
                f"(mean {', '.join(_g(-m, 3) for m in off.exact.mean(axis=1))})")
    return _claim("prop4-mean-degree", "Prop. 4, text after eq. (approxc1)",
                  f"For small c ({_g(ens.fixed['c'])}) the convergence rate improves when the mean degree decreases "
                  f"(on an ensemble of graphs, each nominal mean degree its own draws)", holds_on and holds_off,
                  evidence,
                  {f"fraction of draws (tau_r = {_g(on.tau_r)})": f_on, "fraction of draws (tau_r = 0)": f_off,
                   "fraction reversed (tau_r = 0)": f_rev, "draws": ens.size},
                  condition=f"tau_r > 0 (here {_g(on.tau_r)}): at tau_r = 0, eq. (approxc1) does not depend on the "
                            f"mean degree, and the exact rate improves with it",
                  holds_under_condition=holds_on)


def check_fig4_error_trends(ensemble: Prop4Ensemble | None = None) -> Claim:
    """Section V, text of Fig. Fig4_small_c: how the error of eq. (est) moves with ``c``, ``f``, degree, ``tau_r``.

    Parameters
    ----------
    ensemble : Prop4Ensemble, optional
        Default :func:`prop4_ensemble` ``()``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        As :func:`prop4_ensemble`.
    """
    ens = prop4_ensemble() if ensemble is None else ensemble
    parts = {"c": +1, "f": +1, "mean_degree": -1, "tau_r": -1}
    res = {k: (ens.sweeps[k].fraction(s, "error"), ens.sweeps[k].mean_moves(s, "error")) for k, s in parts.items()}
    good = {k: f >= ENSEMBLE_MAJORITY and m for k, (f, m) in res.items()}
    evidence = (f"{ens.size} draws of G({ens.n}, d/(n-1)), |est - exact| "
                + "; ".join(f"{'rises' if parts[k] > 0 else 'falls'} with {k} in {_g(100 * f, 3)} % of the draws "
                            f"(mean monotone: {m})" for k, (f, m) in res.items())
                + f"; the parts that fail: {[k for k, g in good.items() if not g] or 'none'}")
    return _claim("fig4-error-trends", "Section V, text of Fig. Fig4_small_c",
                  "The error between eq. (est) and the true Re lambda_1 increases as c or f increases, or as the "
                  "mean degree or tau_r decreases. Reading: the certified dominant root as the true value (the "
                  "paper's simulation estimates it)", all(good.values()), evidence,
                  {f"fraction of draws ({k})": f for k, (f, _m) in res.items()})


def check_mean_degree(draws: int = 10_000, seed: int = 0, alpha: float = 0.05) -> Claim:
    """Figs. Fig4_small_c and Fig5: "mean degree = 3.4" for the E-R network ``G(100, 0.03)``.

    The mean degree ``2|E|/n`` of ``G(100, 0.03)``: exactly (``|E|`` is binomial), and by Monte
    Carlo conditioned on connectivity (``draws`` samples from ``numpy.random.default_rng(seed)``,
    each pair linked when a float32 uniform is below ``p``, the connected draws kept; about 0.7 %
    are).  3.4 is "a plausible draw" if at least ``alpha`` of the draws have a mean degree ``>= 3.4``.

    Parameters
    ----------
    draws : int
        Monte-Carlo samples of ``G(100, 0.03)``, ``>= 1000``.
    seed : int
        Their seed.
    alpha : float
        The one-sided tail below which 3.4 counts as implausible.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        For ``draws`` or ``alpha`` out of range.
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.stats import binom

    draws = _v.integer("draws", draws, minimum=1000)
    alpha = _v.real("alpha", alpha, minimum=0.0, strict=True)
    n, p, d_star = ER_NETWORK["n"], ER_NETWORK["p"], ER_NETWORK["mean_degree"]
    pairs = n * (n - 1) // 2
    e_star = math.ceil(d_star * n / 2 - 1e-9)
    tail = float(binom.sf(e_star - 1, pairs, p))          # P(2|E|/n >= 3.4) unconditioned
    iu, ju = np.triu_indices(n, 1)
    incidence = np.zeros((pairs, n), dtype=np.float32)           # pair x node
    incidence[np.arange(pairs), iu] = incidence[np.arange(pairs), ju] = 1.0
    rng = np.random.default_rng(_v.integer("seed", seed, minimum=0))
    conn = []
    for start in range(0, draws, 1000):
        M = rng.random((min(1000, draws - start), pairs), dtype=np.float32) < p
        deg = M.astype(np.float32) @ incidence                         # (draws, n) degrees, exact integers
        for k in np.flatnonzero(deg.min(axis=1) > 0):        # no isolated node: may be connected
            G = csr_matrix((np.ones(int(M[k].sum())), (iu[M[k]], ju[M[k]])), shape=(n, n))
            if connected_components(G, directed=False)[0] == 1:
                conn.append(float(deg[k].sum()) / n)
    conn = np.array(conn)
    mean_conn, sd_conn = (float(conn.mean()), float(conn.std())) if conn.size else (float("nan"), float("nan"))
    tail_conn = float(np.mean(conn >= d_star - 1e-12)) if conn.size else 0.0
    ours = float(network()[0].degrees.mean())
    evidence = (f"G({n}, {p}): nominal mean degree (n-1)p = {_g((n - 1) * p)}; P(mean degree >= {d_star}) = "
                f"{_g(tail, 3)} (binomial |E|); conditioned on connectivity ({conn.size} connected of {draws} draws): "
                f"mean {_g(mean_conn, 3)}, sd {_g(sd_conn, 2)}, P(>= {d_star}) = {_g(tail_conn, 3)}; pinsym's instance "
                f"(first connected draw from seed 0): {_g(ours, 3)}; "
                f"rule: plausible if P >= {_g(alpha)}")
    return _claim("mean-degree-3.4", "captions of Figs. Fig4_small_c and Fig5",
                  f"The E-R network G({n}, {p}) of the simulations has mean degree {d_star}. Reading: {d_star} is a "
                  f"plausible mean degree of such a draw", tail >= alpha, evidence,
                  {"nominal mean degree": (n - 1) * p, f"P(>= {d_star})": tail,
                   f"P(>= {d_star} | connected)": tail_conn, "connected draws": int(conn.size),
                   "mean degree | connected": mean_conn,
                   "pinsym instance mean degree": ours},
                  condition="the draw conditioned on connectivity (which the simulations need: an isolated unpinned "
                            "node violates (H))", holds_under_condition=tail_conn >= alpha)


def check_prop5_pi_half(c: float = 100.0, tau_pcs: tuple[float, float] = (1.4, 1.8)) -> Claim:
    """Before Prop. 5: every root of ``mu + exp(-mu tau)`` has ``Re < 0`` iff ``tau < pi/2``; so ``tau_p c < pi/2``.

    Parameters
    ----------
    c : float
        A large pinning strength for the network check.
    tau_pcs : (float, float)
        ``tau_p c`` below and above ``pi/2``.

    Returns
    -------
    Claim

    Raises
    ------
    ParameterError
        If ``tau_pcs`` are not on either side of ``pi/2``.
    """
    lo, hi = (float(x) for x in tau_pcs)
    if not lo < LARGE_C_DELAY_LIMIT < hi:
        raise ParameterError(f"tau_pcs: expected values on either side of pi/2, got {tau_pcs!r}")
    one = PinnedNetwork([[0.0]], pinned=[0], c=1.0)
    margin = delay_margin(one, method="sweep").value
    scalar_ok = (abs(margin / LARGE_C_DELAY_LIMIT - 1) <= 1e-12
                 and count_roots_right_of(one.replace(tau_p=0.99 * LARGE_C_DELAY_LIMIT)) == 0
                 and count_roots_right_of(one.replace(tau_p=1.01 * LARGE_C_DELAY_LIMIT)) > 0)
    net = network(tau_r=FIG_LARGE_C["tau_r"])[0]
    counts = [count_roots_right_of(net.replace(c=c, tau_p=t / c)) for t in (lo, hi)]
    ok = scalar_ok and counts[0] == 0 < counts[1]
    rel = margin / LARGE_C_DELAY_LIMIT - 1
    evidence = (f"delay margin of mu' = -mu(t - tau): {_g(margin, 12)} (relative to pi/2: {_is(rel, 1e-12)}), "
                f"counts at 0.99 and 1.01 pi/2 agree: {scalar_ok}; the paper's network (m = {net.m}, tau_r = "
                f"{_g(net.tau_r)}) at c = {_g(c)}: {counts[0]} root(s) with Re > 0 at tau_p c = {_g(lo)}, "
                f"{counts[1]} at tau_p c = {_g(hi)} (certified counts)")
    return _claim("prop5-pi-half", "Section V, before Prop. 5 (eq. large_tau_ch_esp_0)",
                  "All roots of mu + exp(-mu tau) have Re < 0 iff tau < pi/2; hence the condition tau_p c < pi/2 "
                  "(reading: needed for stability at large c)", ok, evidence,
                  {"scalar delay margin / (pi/2) - 1": _below(rel, 1e-12), "roots Re > 0 below pi/2": counts[0],
                   "roots Re > 0 above pi/2": counts[1]})


def check_prop5_limit(net: PinnedNetwork | None = None, cs: Sequence[float] = (10.0, 30.0, 100.0),
                      tau_pc: float = 1.0) -> Claim:
    """Prop. 5, eq. (lambda_large_c): ``lambda(c) = mu*_1 + o(1)`` as ``c -> inf`` with ``tau_p c`` fixed ``< pi/2``.

    Parameters
    ----------
    net : PinnedNetwork, optional
        Strongly connected, ``1 <= m < n`` (default: the paper's network, 30 % pinned,
        ``tau_r = 0.1``).
    cs : sequence of float
        Increasing large pinning strengths.
    tau_pc : float
        ``tau_p c`` (the text's 1).

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.large_c_limit`.
    """
    net = network(tau_r=FIG_LARGE_C["tau_r"])[0] if net is None else net
    cs = np.asarray(cs, dtype=float)
    mu = large_c_limit(net.replace(c=float(cs[0]), tau_p=tau_pc / cs[0])).real
    re = np.array([dominant_root(net.replace(c=float(c), tau_p=tau_pc / c)).value.real for c in cs])
    err = np.abs(re - mu)
    order, _ = loglog_slope(cs, err)
    ok = bool(np.all(np.diff(err) < 0) and np.all(re < 0) and order < -0.5)
    evidence = (f"mu*_1 = {_g(mu, 6)}; tau_p = {_g(tau_pc)}/c, c = {', '.join(_g(c) for c in cs)}: Re lambda_1 = "
                f"{', '.join(_g(x, 6) for x in re)}, |lambda_1 - mu*| = {', '.join(_g(e, 3) for e in err)} "
                f"(order {_g(order, 3)} in c)")
    return _claim("prop5-limit", "Prop. 5, eq. (lambda_large_c)",
                  "With tau_p c < pi/2, the dominant root tends to mu*_1, the dominant root of (large_c_equ), and "
                  "Re lambda(c) < 0 for all large c", ok, evidence,
                  {"mu*_1": mu, "fitted order": order, "last |lambda_1 - mu*|": float(err[-1])})


def check_i_n_minus_m(net: PinnedNetwork | None = None) -> Claim:
    """After Prop. 5: ``det(mu^1 I_m + K_2 - A_22 exp(-mu^1 tau_r)) = 0`` -- the identity should be ``I_{n-m}``.

    Parameters
    ----------
    net : PinnedNetwork, optional
        Default: the paper's network, 30 % pinned, ``tau_r = 0.1``.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.large_c_limit`.
    """
    net = network(tau_r=FIG_LARGE_C["tau_r"])[0] if net is None else net
    free = np.flatnonzero(net.pinned_mask == 0)
    L = np.asarray(net.L.toarray() if net.is_sparse else net.L, dtype=float)
    K2 = np.diag(np.diag(L)[free])
    A22 = K2 - L[np.ix_(free, free)]
    mu = large_c_limit(net.replace(c=1.0, tau_p=1.0)).real
    s = np.linalg.svd(mu * np.eye(len(free)) + K2 - A22 * np.exp(-mu * net.tau_r), compute_uv=False)
    ok = len(free) == net.m
    printed = ("so the printed sum is defined (I_m = I_(n-m) here)" if ok else "so the printed sum is undefined")
    evidence = (f"n = {net.n}, m = {net.m}: K_2 and A_22 are {len(free)} x {len(free)}, I_m is {net.m} x {net.m}, "
                f"{printed}; with I_(n-m), mu*_1 = {_g(mu, 6)} gives sigma_min / sigma_max {_is(s[-1] / s[0], 1e-12)}")
    return _claim("i-n-minus-m", "Section V, after Prop. 5",
                  "Re lambda_est = max{Re mu^1 : det(mu^1 I_m + K_2 - A_22 exp(-mu^1 tau_r)) = 0}", ok, evidence,
                  {"n - m": len(free), "m": net.m, "sigma ratio with I_(n-m)": _below(s[-1] / s[0], 1e-12)})


def check_fig5_caption(net: PinnedNetwork | None = None, cs: Sequence[float] = (5.0, 15.0, 16.0, 20.0),
                       tau_p: float = FIG_LARGE_C["tau_p_caption"]) -> Claim:
    """Fig. Fig5's caption (``tau_r = tau_p = 0.1``) against its text (``tau_p = 1/c``).

    Parameters
    ----------
    net : PinnedNetwork, optional
        Default: the paper's network, 30 % pinned, ``tau_r = 0.1``.
    cs : sequence of float
        Pinning strengths around ``pi / (2 tau_p)``.
    tau_p : float
        The caption's pinning delay.

    Returns
    -------
    Claim

    Raises
    ------
    AssumptionError
        As :func:`pinsym.large_c_limit`.
    """
    net = network(tau_r=FIG_LARGE_C["tau_r"])[0] if net is None else net
    mu = large_c_limit(net.replace(c=1.0, tau_p=1.0)).real
    counts = [count_roots_right_of(net.replace(c=float(c), tau_p=float(tau_p))) for c in cs]
    unstable = [float(c) for c, k in zip(cs, counts) if k > 0]
    ok = not unstable
    evidence = (f"tau_p = {_g(tau_p)}: c tau_p = pi/2 at c = {_g(LARGE_C_DELAY_LIMIT / tau_p, 4)}; roots with Re > 0 "
                f"(certified counts): " + ", ".join(f"{k} at c = {_g(c)}" for c, k in zip(cs, counts))
                + (f"; unstable for c >= {_g(min(unstable))} instead of approaching mu*_1 = {_g(mu, 4)}" if unstable
                   else "") + " (the text's tau_p = 1/c does: claim prop5-limit)")
    return _claim("fig5-caption", "caption of Fig. Fig5 against Section V's text",
                  f"Fig. Fig5 is computed with tau_r = tau_p = {_g(tau_p)} (caption; the text says tau_p = 1/c) and "
                  f"shows Re lambda_1 approaching Re lambda_est as c grows", ok, evidence,
                  {"c where c tau_p = pi/2": LARGE_C_DELAY_LIMIT / tau_p, "first unstable c": min(unstable) if unstable
                   else float("nan"), "mu*_1": mu})

