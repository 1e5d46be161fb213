"""Exact rightmost characteristic roots of the delayed pinned network.

The characteristic matrix of eq. (pintransdelayM) is

    Delta(lam) = lam I + K - A exp(-lam tau_r) + c D exp(-lam tau_p),

eq. (chpintransdelay) of the paper.  The roots of ``det Delta`` are found in three
steps that check one another:

1. **Global location** (:mod:`~pinsym.spectrum.search`).  Chebyshev collocation of the
   infinitesimal generator (:mod:`~pinsym.spectrum.collocation`), explored by shift-invert Arnoldi: every shift
   ``sigma`` returns *all* collocation eigenvalues in a disc around it, and the
   discs are placed until they cover the region where the wanted roots can lie.
2. **Polish** (:mod:`~pinsym.spectrum.polish`).  Each candidate is refined by two-sided Rayleigh-functional Newton
   (nonlinear inverse iteration) on the exact ``Delta`` to full double precision.
   The number ``N`` of collocation intervals is doubled until the polished roots
   agree with their collocation estimates (the convergence test).
3. **Certificate** (:mod:`~pinsym.spectrum.certificate`).  The argument principle counts the roots with ``Re lam > alpha``
   in an a-priori box ``[alpha, X] x [-Y, Y]`` (from the numerical range of the
   characteristic equation, capped by Gershgorin's
   ``|lam| <= max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``); the count
   must equal the number of roots found there, so no root to the right of the reported
   ones can have been missed.  The phase of ``det Delta`` is normalised so that it varies
   slowly: for a symmetric ``A`` with ``tau_r = 0`` or equal degrees, by the matrix
   determinant lemma (``det Delta = prod_i b_i(lam) det(I_m + ...)``, an ``m x m``
   determinant for ``m`` pinned nodes, with the zeros of the ``b_i`` in closed form);
   otherwise by the same network without delays, or by the decoupled nodes (Lambert W).
   Roots already found are divided out exactly.

The characteristic matrix itself (``Delta``, its derivatives, factorisation, null vectors,
backward error and root box) is the kit :class:`pinsym._delta.CharacteristicMatrix`.

=====================================  ============================================================
:func:`characteristic_matrix`          ``Delta(lam)``, eq. (chpintransdelay)
:func:`root_bound`                     the Gershgorin radius of the roots right of ``alpha``
:func:`rightmost_roots`                the ``k`` rightmost roots, certified (a list of :class:`Root`)
:func:`dominant_root`                  the rightmost root
:func:`count_roots_right_of`           the number of roots right of ``alpha`` (argument principle)
:func:`is_stable`                      whether every root has ``Re lam < 0``
:func:`refine`                         a root to ``dps`` digits (mpmath)
:class:`Root`                          a root: value, residual, multiplicity, iterations, method
:data:`VERIFY_MAX_N`                   the largest network certified by default
:data:`UNCERTIFIED_EXTRA_DISCS`        extra Arnoldi discs of the search without certificate
:data:`CERTIFY_MAX_SECONDS`            the longest contour ``verify=None`` walks
:class:`CertificateWarning`            roots returned without certificate
:class:`CertificateTooCostly`          the certificate's contour would need too many samples
:class:`BudgetExceeded`                a call ran out of its ``max_seconds`` / ``max_evaluations``
:func:`cache_clear`                    forget the results kept between calls
=====================================  ============================================================

Results are kept between calls on the same network (:mod:`~pinsym.spectrum.memo`, keyed by a
digest of its arrays and parameters): ``is_stable(net)`` after a certified ``dominant_root(net)``
reads the verdict off the certified region instead of counting again, and a repeated call
returns at once.  :func:`cache_clear` forgets them (for timing a call from scratch).

Modules: :mod:`~pinsym.spectrum.search` (the search, :class:`~pinsym.spectrum.search._Search`),
:mod:`~pinsym.spectrum.collocation` (the collocated generator),
:mod:`~pinsym.spectrum.polish` (Newton, residual inverse iteration, the mpmath loop),
:mod:`~pinsym.spectrum.certificate` (the count), :mod:`~pinsym.spectrum.winding` (the contour
walk), :mod:`~pinsym.spectrum.normalisers`, :mod:`~pinsym.spectrum.lowrank` (the determinant
lemma), :mod:`~pinsym.spectrum.lambert` (closed-form zeros), :mod:`~pinsym.spectrum.results`
(:class:`Root`, :class:`~pinsym.spectrum.results.Count` and the exceptions).

Examples
--------
One pinned node alone is ``y' = -c y(t - tau)``, whose roots are ``W_k(-c tau)/tau``:

>>> import numpy as np
>>> from scipy.special import lambertw
>>> from pinsym.model import PinnedNetwork
>>> from pinsym.spectrum import dominant_root
>>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
>>> r = dominant_root(net)
>>> bool(abs(r.value - lambertw(-1.0, 0)) < 1e-13)
True
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from .. import _run
from .. import _validate as _v
from .._delta import CharacteristicMatrix
from .._run import BudgetExceeded
from ..errors import ParameterError
from . import blocks as _blocks
from . import memo as _memo
from . import search as _search_module
from .certificate import VERIFY_MAX_N, Certificate, _count_axis
from .memo import cache_clear
from .polish import _refine_mp
from .results import CertificateTooCostly, CertificateWarning, Root
from .search import _Search, _take

if TYPE_CHECKING:
    import mpmath
    import scipy.sparse

    from ..model import PinnedNetwork

__all__ = [
    "Root",
    "characteristic_matrix",
    "rightmost_roots",
    "dominant_root",
    "count_roots_right_of",
    "is_stable",
    "refine",
    "root_bound",
    "VERIFY_MAX_N",
    "UNCERTIFIED_EXTRA_DISCS",
    "CERTIFY_MAX_SECONDS",
    "REFINE_MAX_DPS",
    "CertificateWarning",
    "CertificateTooCostly",
    "BudgetExceeded",
    "cache_clear",
]


def characteristic_matrix(net: PinnedNetwork | CharacteristicMatrix,
                          lam: complex) -> np.ndarray | scipy.sparse.spmatrix:
    """``Delta(lam) = lam I + K - A e^{-lam tau_r} + c D e^{-lam tau_p}``, eq. (chpintransdelay).

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    lam : complex
        The point ``lambda``.

    Returns
    -------
    ndarray or scipy.sparse matrix
        A dense complex ``(n, n)`` array, or a scipy.sparse CSC matrix when ``net.L`` is sparse.

    Raises
    ------
    ParameterError
        If ``lam`` is not a finite complex number.

    >>> import numpy as np
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork(np.array([[1., -1.], [-1., 1.]]), pinned=[0], c=2.0, tau_r=0.0, tau_p=0.0)
    >>> characteristic_matrix(net, 0.0).real.tolist()
    [[3.0, -1.0], [-1.0, 1.0]]
    """
    lam = _v.complex_number("lam", lam)
    return _kit(net).matrix(lam)


def root_bound(net: PinnedNetwork | CharacteristicMatrix, alpha: float = 0.0) -> float:
    """A-priori bound ``R``: every root with ``Re lam >= alpha`` has ``|lam| <= R``.

    From Gershgorin's theorem applied to ``Sigma(lam) = -K + A e^{-lam tau_r} - c D e^{-lam tau_p}``,
    of which every root is an eigenvalue:
    ``R = max_i (L_ii (1 + e^{-alpha tau_r}) + c d_i e^{-alpha tau_p})``.

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    alpha : float
        The line ``Re lam = alpha`` right of which the roots are bounded.

    Returns
    -------
    float
        ``R`` (``inf`` when ``e^{-alpha tau}`` overflows, far left of the roots).

    Raises
    ------
    ParameterError
        If ``alpha`` is not a finite real number.
    """
    alpha = _v.real("alpha", alpha)
    return _kit(net).bound(alpha)


#: without the certificate (``verify=False``), networks of fewer than 3000 nodes get up to this
#: many more Arnoldi discs over the root box (see ``benchmarks/bench_coverage.py``): 0, since
#: the search checks its roots against the rightmost collocation eigenvalues instead
#: (``pinsym.spectrum.search.RIGHTWARD_CHECK``), which missed fewer dominant roots at less cost;
#: read at each call of :func:`rightmost_roots`, so that the benchmark can set it
UNCERTIFIED_EXTRA_DISCS = 0

#: with ``verify=None`` (the default) a certificate whose contour is predicted to take longer
#: than this many seconds is not walked: ``rightmost_roots`` and ``dominant_root`` return their
#: roots uncertified with a :class:`CertificateWarning`, ``is_stable`` raises
#: :class:`CertificateTooCostly`, each within the seconds of the contour's first grid of about
#: 30 samples; ``verify=True`` certifies whatever it costs.  The prediction is
#: :data:`pinsym.spectrum.winding.WALK_PER_ESTIMATE` times the a-priori number of samples at
#: the grid's time per sample.  Thirty seconds (sixty before the contour's steps were made
#: longer): with the search, a default call on a network of up to 5000 nodes then answers
#: within about half a minute, certified or saying why not (E-R, n = 2000, mean degree 10: a
#: 66 s contour, now declined after its first grid).  Read at each call.
CERTIFY_MAX_SECONDS = 30.0

#: the most digits :func:`refine` accepts (checked before any work)
REFINE_MAX_DPS = 10_000

# VERIFY_MAX_N (``verify=None`` certifies networks of at most this many nodes) is defined with
# the certificate, pinsym.spectrum.certificate, whose cost it bounds.


def rightmost_roots(net: PinnedNetwork | CharacteristicMatrix, k: int = 6, *, verify: bool | None = None,
                    max_seconds: float | None = None, max_evaluations: int | None = None,
                    progress: bool = False) -> list[Root]:
    """The ``k`` rightmost characteristic roots; each says whether it is certified.

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    k : int
        Number of roots wanted, counted with multiplicity (a conjugate pair counts two, a double
        root two); the root that reaches ``k`` is returned whole, and so is its conjugate
        partner.
    verify : bool or None
        ``True``: certify all ``k`` with the argument principle (no root right of the last one
        returned was missed), or raise.  ``None`` (default): certify what is cheap and always
        wanted, the *dominant* root (the count right of a line just left of it), when
        ``net.n <= VERIFY_MAX_N``; if even that is out of reach (or predicted to take more than
        :data:`CERTIFY_MAX_SECONDS`), warn with :class:`CertificateWarning`.  ``False``: the collocation search alone (shift-invert
        Arnoldi discs around the shifts), which can miss roots far up the imaginary axis (a
        result certified by an earlier call on the same network is returned as it was kept).
        Every :class:`Root` returned has ``certified`` set accordingly.
    max_seconds, max_evaluations : float or None
        Budget of the call (seconds; factorisations of ``Delta`` and contour samples); when it
        runs out, :class:`~pinsym._run.BudgetExceeded` says what was done.
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    list of Root
        Sorted by decreasing real part; of a conjugate pair, ``Im > 0`` first.

    Raises
    ------
    ParameterError
        If ``k`` is not an integer ``>= 1``, or a budget is not a number ``>= 0``.
    ConvergenceError
        If the search cannot reconcile the roots found with the root count, or finds fewer
        than ``k`` roots.
    CertificateTooCostly
        With ``verify=True``, if the certificate is out of reach.
    BudgetExceeded
        If the budget runs out.
    """
    k = _v.integer("k", k, minimum=1)
    kit = _kit(net)
    if verify is None:
        mode, scope = ("auto" if kit.n <= VERIFY_MAX_N else False), "dominant"
    else:
        mode, scope = ("strict" if verify else False), "all"
    return _rightmost(kit, int(k), mode, scope, "rightmost_roots",
                      dict(max_seconds=max_seconds, max_evaluations=max_evaluations, progress=progress))


def dominant_root(net: PinnedNetwork | CharacteristicMatrix, *, verify: bool | None = None,
                  max_seconds: float | None = None, max_evaluations: int | None = None,
                  progress: bool = False) -> Root:
    """The rightmost characteristic root (of a conjugate pair, the member with ``Im >= 0``).

    The count that certifies it is taken right of a line just left of the root, so its cost
    follows the root, not the bulk of the spectrum.

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    verify : bool or None
        ``True``: certify with the argument principle that no root lies to its right, or
        raise.  ``None`` (default): the same when ``net.n <= VERIFY_MAX_N``, with a
        :class:`CertificateWarning` when that is out of reach (or predicted to take more than
        :data:`CERTIFY_MAX_SECONDS`).  ``False``: the search alone.
    max_seconds, max_evaluations, progress
        Budget and progress bar, as in :func:`rightmost_roots`.

    Returns
    -------
    Root
        ``Root.certified`` says whether it is certified; ``-root.value.real`` is the decay
        rate.

    Raises
    ------
    ParameterError
        If a budget is not a number ``>= 0``.
    ConvergenceError
        If the search cannot reconcile the roots found with the root count.
    CertificateTooCostly
        With ``verify=True``, if the certificate is out of reach.
    BudgetExceeded
        If the budget runs out.

    >>> import numpy as np
    >>> from pinsym.model import PinnedNetwork
    >>> L = np.array([[1., -1.], [-1., 1.]])
    >>> r = dominant_root(PinnedNetwork(L, pinned=[0], c=1.0))   # no delay: eig(-(L + cD))
    >>> round(r.value.real, 12), r.multiplicity, r.certified
    (-0.381966011250, 1, True)
    """
    kit = _kit(net)
    mode = ("auto" if kit.n <= VERIFY_MAX_N else False) if verify is None else ("strict" if verify else False)
    roots = _rightmost(kit, 1, mode, "dominant", "dominant_root",
                       dict(max_seconds=max_seconds, max_evaluations=max_evaluations, progress=progress))
    return max(roots[:2], key=lambda r: (round(r.value.real, 12), r.value.imag))


def count_roots_right_of(net: PinnedNetwork | CharacteristicMatrix, alpha: float = 0.0, *,
                         max_seconds: float | None = None, max_evaluations: int | None = None,
                         progress: bool = False, certify_seconds: float | None = None) -> int:
    """Number of characteristic roots with ``Re lam > alpha``, with multiplicity.

    The argument principle on a box ``[alpha, X] x [-Y, Y]`` that contains every root with
    ``Re lam >= alpha`` (a numerical-range bound, inside the Gershgorin radius of
    :func:`root_bound`), applied to ``det Delta`` divided by a normaliser with known zeros so
    that the phase to track varies slowly: the low-rank factor ``prod_i b_i`` when ``A`` is
    symmetric and ``tau_r = 0`` or all degrees are equal (then each sample is an ``m x m``
    determinant, ``m`` = number of pinned nodes <= 64), else, for a symmetric network of at most
    2000 nodes, its delay-free eigenmodes with the delays put back (``prod_k q_k^T Delta(lam)
    q_k``, each factor's zeros counted by a Lipschitz walk), else the network without delays
    (``n <= VERIFY_MAX_N``) or the decoupled nodes ``lam + L_ii + c d_i e^{-lam tau_p}``
    (Lambert W zeros).  The phase is sampled adaptively: steps below ``(pi/6)`` over an
    estimate of the phase speed, and phase increments below ``pi/4``.

    ``lam = 0`` is an exact root when ``c = 0`` or hypothesis (H) fails (``Delta(0) = L + cD`` is
    singular, for every delay); at ``alpha = 0`` it is not counted (it is not right of 0), and
    the roots right of the axis are counted around it.

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    alpha : float
        The counting line.
    max_seconds, max_evaluations, progress
        Budget and progress bar, as in :func:`rightmost_roots`.
    certify_seconds : float or None
        Refuse, with :class:`CertificateTooCostly` and within the seconds of its first grid, a
        contour predicted to take longer than this (e.g. :data:`CERTIFY_MAX_SECONDS`, as
        ``is_stable`` does by default); ``None``: count whatever it costs.

    Returns
    -------
    int

    Raises
    ------
    ParameterError
        If ``alpha`` is not a finite real number, or a budget is not a number ``>= 0``.
    ConvergenceError
        If a root lies on (or within rounding of) the line ``Re lam = alpha``.
    CertificateTooCostly
        If the contour would need too many samples (far left of the roots the box grows like
        ``e^{-alpha tau}``).
    BudgetExceeded
        If the budget runs out.
    """
    alpha = _v.real("alpha", alpha)
    kit = _kit(net)
    if certify_seconds is not None:
        certify_seconds = _v.real("certify_seconds", certify_seconds, minimum=0.0)
    with _run.engine_call("count_roots_right_of", kit.n, max_seconds=max_seconds,
                          max_evaluations=max_evaluations, progress=progress):
        return _count(kit, alpha, certify_seconds)


def _count(kit, alpha, certify_seconds=None):
    """:func:`count_roots_right_of` of a kit: kept, summed over the factors of ``det Delta``
    (:func:`~pinsym.spectrum.blocks._factors`), or counted."""
    memo = _memo.entry(kit)
    known = memo.count_right_of(alpha, kit.scale()) if not kit.zero_root_multiplicity() else None
    if known is not None:
        return known
    factors = _blocks._factors(kit)
    if factors is None:
        count = _count_axis(Certificate(kit), alpha, max_seconds=certify_seconds).count
    else:
        count = sum(_blocks._scalar_count(f, alpha) if isinstance(f, _blocks._Scalar)
                    else f.mult * _count(f.kit, alpha, certify_seconds) if isinstance(f, _blocks._Repeated)
                    else _count(f, alpha, certify_seconds) for f in factors)
    memo.counts[alpha] = count
    return count


def is_stable(net: PinnedNetwork | CharacteristicMatrix, *, verify: bool | None = None,
              max_seconds: float | None = None, max_evaluations: int | None = None,
              progress: bool = False) -> bool:
    """Whether every characteristic root has ``Re lam < 0``.

    The verdict is certified: "stable" rests on an argument-principle count of zero roots
    right of the imaginary axis (the cheapest certificate there is: the box right of 0 is the
    smallest), "not stable" on a root found with ``Re lam >= 0`` (polished to a backward error
    near machine precision; a root within ``1e-12`` relative of the axis counts as not
    stable) or on a positive count; an exact zero root (``c = 0`` or (H) violated) is not
    stable.  If the count is out of reach the call raises rather than guess.

    Parameters
    ----------
    net : PinnedNetwork or CharacteristicMatrix
    verify : bool or None
        ``True``: certify as above, whatever it costs.  ``None`` (default): the same, but a
        count predicted to take more than :data:`CERTIFY_MAX_SECONDS` raises
        :class:`CertificateTooCostly` within the seconds of its first grid instead of running
        for minutes.  ``False``: the verdict of the collocation search alone (no count; faster,
        and not a guarantee).
    max_seconds, max_evaluations, progress
        Budget and progress bar, as in :func:`rightmost_roots`.

    Returns
    -------
    bool

    Raises
    ------
    ParameterError
        If a budget is not a number ``>= 0``.
    CertificateTooCostly
        If the count right of 0 is out of reach, or (``verify=None``) predicted to take more
        than :data:`CERTIFY_MAX_SECONDS` (``verify=True`` to run it anyway, ``verify=False``
        for the search's verdict).
    BudgetExceeded
        If the budget runs out.
    """
    kit = _kit(net)
    with _run.engine_call("is_stable", kit.n, max_seconds=max_seconds,
                          max_evaluations=max_evaluations, progress=progress):
        return _is_stable(kit, verify)


def _is_stable(kit, verify):
    """:func:`is_stable` of a kit: kept, factor by factor, or searched and counted."""
    if kit.zero_root_multiplicity():
        return False
    memo = _memo.entry(kit)
    known = memo.count_right_of(0.0, kit.scale())
    if known is not None:  # a certified region reaches 0 (e.g. dominant_root was called first)
        return known == 0
    factors = _blocks._factors(kit)
    if factors is not None:
        for f in factors:
            if isinstance(f, _blocks._Scalar):
                r = _blocks._scalar_roots(f, 1)[0]
                if r.value.real >= -1e-12 * max(1.0, abs(r.value)):
                    return False
            elif not _is_stable(f.kit if isinstance(f, _blocks._Repeated) else f, verify):
                return False
        return True
    kept = [v for v in memo.results.values() if v] if verify is not False else []
    if kept:
        # the count below decides: a kept search (dominant_root's, certified or not) is enough for
        # the early verdict and the deflated roots (a new search took 31 s of 39 at n = 2000)
        roots = list(max(kept, key=lambda v: (sum(r.certified for r in v), len(v))))
    else:
        roots = _rightmost(kit, 1, False, "all", "is_stable", {})
    r = max(roots, key=lambda x: x.value.real)
    if r.value.real >= -1e-12 * max(1.0, abs(r.value)):
        return False
    if verify is False:
        return True
    _run.stage("counting the roots right of 0")
    _run.note(dominant_root_uncertified=r.value)
    try:
        count = Certificate(kit).count(0.0, known=roots,
                                       max_seconds=CERTIFY_MAX_SECONDS if verify is None else None).count
    except CertificateTooCostly as exc:  # the search's answer, for what it is worth, goes with it
        raise CertificateTooCostly(
            f"{exc} [the search found no root right of 0: its dominant root, not certified, is "
            f"{r.value:.10g}; is_stable(net, verify=False) returns that verdict]",
            {**exc.diagnostics, "dominant_root_uncertified": r.value}) from None
    memo.counts[0.0] = count
    return count == 0


def refine(net: PinnedNetwork | CharacteristicMatrix, root: Root | complex, dps: int = 50, *, maxit: int = 50,
           enclosure: bool = False) -> mpmath.mpc | tuple[mpmath.mpc, mpmath.mpf | None]:
    """Refine a root to ``dps`` significant digits.

    The working precision is ``dps + 10`` digits; the entries of ``L``, ``c`` and the delays
    are taken as the exact binary numbers they are.  With python-flint (a dependency):
    Newton on the bordered system ``[Delta(lam) v; z^H v - 1] = 0`` with residuals in ball
    arithmetic and corrections from the double-precision inverse of its Jacobian
    (:mod:`pinsym.spectrum.highprec`; ``O(n^3)`` double-precision work once and
    ``O(n^2)`` per step: seconds at n = 1000); without it, the two-sided
    Rayleigh-functional Newton in mpmath (``O(n^3)`` multiprecision operations per step:
    minutes at n = 300).

    Digits guaranteed (python-flint).  Write ``tol = 10^-dps max(1, |z|)`` for the
    returned ``z``.  Either a Krawczyk test in ball arithmetic proves that an algebraically
    simple characteristic root lies within ``r <= tol`` of ``z`` (directly, or through a
    certified refinement at ``dps + 20`` digits that agrees with ``z``), or, when it cannot
    (a multiple or very ill-conditioned root), only the convergence criterion holds: the last
    Newton step was below ``10^{-dps-3} max(1, |z|)`` and a refinement at ``dps + 20``
    digits agrees with ``z`` to ``tol``.  The radius, or ``None`` in the second case, is
    returned with ``enclosure=True``.  Without python-flint only a step below
    ``10^{-dps-3} max(1, |z|)`` is checked (radius ``None``).

    Parameters
    ----------
    net : PinnedNetwork
    root : Root or complex
        Starting value, e.g. from :func:`dominant_root`.
    dps : int
        Decimal digits wanted.
    maxit : int
        Newton steps allowed.
    enclosure : bool
        Return ``(z, radius)``: a proved radius (``mpmath.mpf``) of a disc around ``z`` that holds
        a simple root, or ``None`` when the root could not be certified.

    Returns
    -------
    mpmath.mpc, or (mpmath.mpc, mpmath.mpf or None)

    Raises
    ------
    ParameterError
        If ``dps`` is not an integer in ``5..REFINE_MAX_DPS`` or ``root`` not a finite complex
        number.
    ConvergenceError
        If Newton does not reach ``dps`` digits in ``maxit`` steps, or (python-flint,
        uncertified root) the refinement at ``dps + 20`` digits disagrees.

    >>> import mpmath as mp
    >>> from pinsym.model import PinnedNetwork
    >>> net = PinnedNetwork([[0.0]], pinned=[0], c=1.0, tau_p=1.0)
    >>> with mp.workdps(40):
    ...     z = refine(net, dominant_root(net), dps=40)
    ...     abs(z - mp.lambertw(-1)) < mp.mpf(10) ** -38
    True
    """
    dps = _v.dps(dps, minimum=5)
    if dps > REFINE_MAX_DPS:
        raise ParameterError(f"dps: {dps} digits is more than pinsym.spectrum.REFINE_MAX_DPS = {REFINE_MAX_DPS} "
                             "(multiprecision work grows faster than the digits: 2000 digits take 0.5 s for "
                             "a 10-node ring); raise REFINE_MAX_DPS to go further")
    lam0 = root.value if isinstance(root, Root) else _v.complex_number("root", root)
    return _refine_mp(_kit(net), lam0, dps, maxit, enclosure=bool(enclosure))


def _rightmost(kit, k, mode, scope, what, run):
    """The search's ``k`` rightmost roots in ``mode`` and ``scope`` (see :func:`rightmost_roots`),
    or the same request's result kept from an earlier call; a request without certificate is
    also answered by a certified result of the same ``k``."""
    memo = _memo.entry(kit)
    key = (k, mode, scope if mode else "all", UNCERTIFIED_EXTRA_DISCS,  # (no certificate: no scope)
           _search_module.RIGHTWARD_CHECK)
    out = memo.results.get(key)
    if out is None and not mode:
        kept = [v for (kk, m, *_rest), v in memo.results.items() if kk == k and m and v[0].certified]
        out = max(kept, key=lambda v: sum(r.certified for r in v)) if kept else None
    if out is None:
        with _run.engine_call(what, kit.n, **run):
            if _blocks._factors(kit) is not None:
                out = tuple(_rightmost_blocks(kit, k, mode, scope, what, memo))
            else:
                out = tuple(_Search(kit, memo).rightmost(k, verify=mode, extra_discs=UNCERTIFIED_EXTRA_DISCS,
                                                         scope=scope, certify_seconds=CERTIFY_MAX_SECONDS))
        memo.results[key] = out
    return list(out)


def _rightmost_blocks(kit, k, mode, scope, what, memo):
    """:func:`_rightmost` of a network whose ``det Delta`` factors
    (:func:`~pinsym.spectrum.blocks._factors`: several strongly connected components, or
    twins): the rightmost roots of each factor (in closed form for one node), merged.  A
    factor of several nodes is asked for 1, 2, 4, ... up to ``k`` roots while its known roots
    stop right of the ``k``-th root of the merged list (a factor's further roots can lie far
    left, out of the collocation's reach, when other factors fill the ``k``).  A root is
    certified when its factor's is and every factor's certified roots reach down to it (then no
    factor has a root right of it that is not in the lists)."""
    factors = _blocks._factors(kit)
    lists, asked = [], []
    for f in factors:
        if isinstance(f, _blocks._Scalar):
            lists.append(_blocks._scalar_roots(f, k))
            asked.append(None)
        else:
            lists.append(_factor_roots(f, 1, mode, scope, what))
            asked.append(1)

    def reach(rs, kb):
        """Real part down to which the factor's roots are all in ``rs`` (-inf: all of them)."""
        return -np.inf if sum(r.multiplicity for r in rs) < kb else min(r.value.real for r in rs)

    while True:
        merged = _blocks._merge(lists)
        top = _take(merged, k)
        kth = min(r.value.real for r in top) if sum(r.multiplicity for r in top) >= k else -np.inf
        more = [i for i, kb in enumerate(asked) if kb is not None and kb < k and reach(lists[i], kb) > kth]
        if not more:
            break
        for i in more:
            asked[i] = min(2 * asked[i], k)
            lists[i] = _factor_roots(factors[i], asked[i], mode, scope, what)
    lines = []
    for f, rs, kb in zip(factors, lists, asked):
        cert = [r for r in rs if r.certified]
        if kb is None and _blocks._scalar_complete(f):
            lines.append(-np.inf)  # the one root of a factor without delay term
        elif len(cert) == len(rs) and sum(r.multiplicity for r in rs) < (k if kb is None else kb):
            lines.append(-np.inf)  # every root of the factor (one node unpinned, or no delay)
        else:
            lines.append(min((r.value.real for r in cert), default=np.inf))
    line = max(lines)
    if line < np.inf:
        memo.add_region(line, [r for r in merged if r.value.real > line or line == -np.inf])
    return [r if r.value.real >= line or not r.certified else replace(r, certified=False) for r in top]


def _factor_roots(f, kb, mode, scope, what):
    """The ``kb`` rightmost roots of a factor that is searched: a kit, or a
    :class:`~pinsym.spectrum.blocks._Repeated` one (its kit's roots, each ``mult`` times)."""
    if isinstance(f, _blocks._Repeated):
        return [replace(r, multiplicity=r.multiplicity * f.mult)
                for r in _rightmost(f.kit, max(1, -(-kb // f.mult)), mode, scope, what, {})]
    return _rightmost(f, kb, mode, scope, what, {})


def _kit(net):
    """The characteristic-matrix kit of ``net``: a :class:`~pinsym.model.PinnedNetwork`, or a
    :class:`~pinsym._delta.CharacteristicMatrix` already built from raw arrays (such as the
    reduced system of Proposition 5, which is not a network)."""
    return net if isinstance(net, CharacteristicMatrix) else CharacteristicMatrix.from_network(net)
