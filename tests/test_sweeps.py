"""Tests of the deprecated pinsym.sweeps: every old name still works, with a DeprecationWarning.

References: the objects at their new homes (pinsym.parallel, pinsym.paper) and, for
er_network, the old construction written out here (connected G(n, mean_degree / (n - 1)),
pin_random, nodes 0 .. n - 1).
"""

import subprocess
import sys
import warnings

import numpy as np
import pytest

import pinsym
from pinsym import PinnedNetwork, connected_gnp, paper, parallel, pin_random, sweeps

MOVED = {"map_tasks": parallel.map_tasks, "POOL_STARTUP_SECONDS": parallel.POOL_STARTUP_SECONDS,
         "small_c_panel": paper.small_c_panel, "large_c_panel": paper.large_c_panel,
         "SmallCPanel": paper.SmallCPanel, "LargeCPanel": paper.LargeCPanel,
         "SMALL_C_PARAMETERS": paper.SMALL_C_PARAMETERS, "loglog_slope": paper.loglog_slope}


@pytest.mark.parametrize("name", sorted(MOVED))
def test_moved_names_warn_and_are_the_new_objects(name):
    with pytest.warns(DeprecationWarning, match=f"pinsym.sweeps.{name} is deprecated") as rec:
        obj = getattr(sweeps, name)
    assert obj is MOVED[name]
    assert len(rec) == 1 and rec[0].filename == __file__          # attributed to the caller


def test_from_import_warns():
    with pytest.warns(DeprecationWarning, match="pinsym.parallel.map_tasks"):
        from pinsym.sweeps import map_tasks
    assert map_tasks is parallel.map_tasks


def test_er_network_keeps_its_old_signature_and_default():
    with pytest.warns(DeprecationWarning, match="pinsym.paper.network"):
        er_network = sweeps.er_network
    net, seed = er_network()                                       # old default: mean degree 3.4
    G, s = connected_gnp(100, 3.4 / 99, seed=0)
    ref = PinnedNetwork.from_graph(G, pinned=pin_random(100, 0.3, seed=0), c=0.1, tau_r=0.1, tau_p=0.1,
                                   nodelist=range(100))
    assert seed == s and net.pinned == ref.pinned
    np.testing.assert_array_equal(net.L, ref.L)
    assert 2 * G.number_of_edges() / 100 == pytest.approx(3.6, rel=1e-15)
    net2, _ = er_network(40, 3.0, 0.25, c=0.2, tau_r=0.1, tau_p=0.3)
    new, _ = paper.network(40, mean_degree=3.0, f=0.25, c=0.2, tau_r=0.1, tau_p=0.3)
    assert np.array_equal(net2.L, new.L) and net2.pinned == new.pinned


def test_unknown_name_raises_attribute_error():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(AttributeError, match="no_such_name"):
            sweeps.no_such_name  # noqa: B018
    assert set(sweeps.__all__) == set(MOVED) | {"er_network"}
    # dir() lists no moved name, so tools that walk a module (pytest's collection) do not warn
    assert not set(sweeps.__all__) & set(dir(sweeps))


def test_importing_pinsym_does_not_warn_and_loads_its_modules():
    assert pinsym.sweeps is sweeps
    # a fresh interpreter: `import pinsym` alone makes these attributes (the notebooks use them)
    code = "import pinsym; pinsym.sweeps, pinsym.paper, pinsym.parallel, pinsym.reproduce, pinsym.plotting"
    run = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
