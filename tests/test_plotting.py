"""Tests of the plotters of pinsym.plotting (Agg backend, see conftest.py): the artists exist,
the regions lie on the right side of the boundary, and plotting imports no engine module."""

import ast
import pathlib
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

import pinsym as ps
from pinsym import plotting
from pinsym.errors import ParameterError


def _boundary(order=None):
    x = np.geomspace(0.5, 8, 9)
    if order is not None:
        x = x[order]
    return SimpleNamespace(x=x, values=np.pi / (2 * x), parameter="tau_p")


def _contains(collection, point):
    return any(p.contains_point(point) for p in collection.get_paths())


@pytest.mark.parametrize("order", [None, np.random.default_rng(1).permutation(9)],
                         ids=["sorted", "shuffled"])
def test_stability_chart_regions_on_the_right_side(order):
    b = _boundary(order)
    ax = plotting.stability_chart(b, xscale="linear", yscale="linear")
    stable, unstable = ax.collections
    assert stable.get_label() == "stable (exact)" and unstable.get_label() == "unstable (exact)"
    for c in (0.7, 2.0, 5.0):            # ref: tau* = pi / (2 c); stable below, unstable above
        tau = np.pi / (2 * c)
        assert _contains(stable, (c, 0.9 * tau)) and not _contains(stable, (c, 1.1 * tau))
        assert _contains(unstable, (c, 1.1 * tau)) and not _contains(unstable, (c, 0.9 * tau))
    np.testing.assert_allclose(stable.get_facecolor()[0][:3],
                               plt.matplotlib.colors.to_rgb(plotting.COLORS["stable"]))
    (line,) = ax.lines
    assert np.all(np.diff(line.get_xdata()) > 0)                     # drawn sorted
    assert ax.get_ylabel() == r"pinning delay $\tau_p$"


def test_stability_chart_bounds_and_labels():
    b = _boundary()
    bounds = {"derived": (b.x, 0.9 * b.values), "printed": (b.x, 1.1 * b.values, {"color": "red"})}
    ax = plotting.stability_chart(b, bounds)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["stable (exact)", "unstable (exact)", r"exact boundary $\tau_p^*(c)$ (engine)",
                      "derived", "printed"]
    assert ax.lines[1].get_linestyle() == "--" and ax.lines[2].get_color() == "red"
    assert ax.get_xscale() == ax.get_yscale() == "log"


def test_stability_chart_non_crossing_points_and_tau_r():
    # inf (stable up to upper) and 0 (unstable at zero): edges of the plot, no marker
    b = SimpleNamespace(cs=np.array([1.0, 2.0, 3.0]), values=np.array([0.5, np.inf, 0.0]),
                        parameter="tau_r")
    ax = plotting.stability_chart(b, ylim=(0.1, 1.0), legend=False)
    assert len(ax.lines[0].get_xdata()) == 1 and ax.get_legend() is None
    assert ax.get_ylabel() == r"transmission delay $\tau_r$"
    with pytest.raises(ParameterError, match="boundary"):
        plotting.stability_chart(SimpleNamespace(x=[1.0, 2.0], values=[1.0], parameter="tau_p"))


def test_stability_chart_of_a_real_boundary():
    b = ps.stability_boundary(lambda c: ps.PinnedNetwork([[0.0]], pinned=[0], c=c), [4.0, 1.0, 2.0])
    fig, ax = plt.subplots()
    assert b.plot(ax=ax) is ax and len(ax.collections) == 2


def test_root_plot_artists_and_multiplicity():
    roots = [ps.Root(value=-1 + 2j, residual=0.0, multiplicity=2), ps.Root(value=-1 - 2j, residual=0.0,
             multiplicity=2), 0.25 + 1j, -0.5]
    ax = plotting.root_plot(roots, label="roots")
    (pts,) = ax.collections
    np.testing.assert_allclose(pts.get_offsets(), [[-1, 2], [-1, -2], [0.25, 1], [-0.5, 0]])
    np.testing.assert_allclose(pts.get_sizes(), [60, 60, 30, 30])
    assert [t.get_text() for t in ax.texts] == ["x2", "x2"]
    (axis,) = ax.lines                                                # the imaginary axis
    assert list(axis.get_xdata()) == [0, 0]
    colours = pts.get_facecolor() if len(pts.get_facecolor()) == 4 else pts.get_edgecolor()
    red = plt.matplotlib.colors.to_rgba(plotting.COLORS["simulation"])
    assert [tuple(c) == red for c in colours] == [False, False, True, False]


def test_root_plot_of_engine_roots():
    net = ps.PinnedNetwork([[1.0, -1.0], [-1.0, 1.0]], pinned=[0], c=1.0, tau_p=0.5)
    roots = ps.rightmost_roots(net, 4)
    ax = plotting.root_plot(roots)
    np.testing.assert_allclose(ax.collections[0].get_offsets()[:, 0], [r.value.real for r in roots])


def test_plotting_imports_no_engine_module():
    # plotting takes results duck-typed: its imports (at any level) are matplotlib, numpy,
    # IPython and the package's errors and paths only
    src = pathlib.Path(plotting.__file__).read_text()
    imported = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            imported.add(node.module)
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module.split(".")[0])
        elif isinstance(node, ast.Import):
            imported.update(a.name.split(".")[0] for a in node.names)
    engine = {"spectrum", "_delta", "_collocation", "margins", "boundaries", "charts", "criteria",
              "simulate", "model", "sweeps", "_crossing", "_march", "_sweep", "symbolic", "pinsym"}
    assert not imported & engine, imported & engine
