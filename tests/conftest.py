"""Shared fixtures: precision and figure hygiene (see STYLE.md)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import mpmath as mp  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _restore_mpmath_precision():
    prec = mp.mp.prec
    yield
    mp.mp.prec = prec


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(autouse=True)
def _fresh_memo():
    """Each test computes its roots itself: the results kept between calls on the same network
    (pinsym.spectrum.memo) are forgotten before it (tests of the memo itself say so)."""
    from pinsym.spectrum import cache_clear

    cache_clear()
    yield
