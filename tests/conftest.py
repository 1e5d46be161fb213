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


class _Run:
    """What ``subprocess.run`` would report of one ``pinsym`` command run in this process."""

    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


@pytest.fixture
def cli_here():
    """``pinsym ARGS`` through :func:`pinsym.cli.main` in this process, without the start-up of
    a fresh interpreter (about 2 s): for the command line's error paths, whose output and
    exit codes do not depend on the process.  The tests that check the console script itself
    and its complete runs keep ``subprocess``."""
    import contextlib
    import io

    from pinsym import cli

    def run(*argv):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = cli.main([str(a) for a in argv])
            except SystemExit as exc:           # argparse's own exit (--help, usage errors)
                code = exc.code if isinstance(exc.code, int) else 2
        return _Run(code, out.getvalue(), err.getvalue())

    return run
