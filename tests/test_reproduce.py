"""Tests of pinsym.reproduce: the records of the notebooks and the closing table.

No notebook is executed here (nbval runs them from pytest); records are written to tmp_path.
The committed figures/*.json are checked against pinsym.paper.REPRODUCED, so a misspelt
quantity name in a notebook shows up here.
"""

import json
import math

import numpy as np
import pytest

from pinsym import paper, reproduce
from pinsym.errors import ParameterError

STEM = "05-large-pinning-strength"


def test_record_round_trip(tmp_path):
    values = {"b": 0.123456789, "a": 7, "flag": np.True_, "verdict": "stable", "x": np.float64(2.0) / 3}
    got = reproduce.record(STEM, values, directory=tmp_path)
    assert list(got) == ["a", "b", "flag", "verdict", "x"]                 # sorted
    assert got == {"a": 7, "b": 0.123457, "flag": True, "verdict": "stable", "x": 0.666667}
    assert reproduce.read_record(STEM, directory=tmp_path) == got
    text = (tmp_path / f"{STEM}.json").read_text(encoding="utf-8")
    assert json.loads(text) == {"stem": STEM, "significant_digits": reproduce.RECORD_DIGITS, "values": got}
    assert text.endswith("\n") and "time" not in text
    reproduce.record(STEM, dict(reversed(list(values.items()))), directory=tmp_path)
    assert (tmp_path / f"{STEM}.json").read_text(encoding="utf-8") == text   # byte-stable


def test_record_rounds_to_significant_digits(tmp_path):
    x = 1.13160643667
    got = reproduce.record(STEM, {"x": x, "y": -x * 1e-7, "z": x * 1e9}, digits=4, directory=tmp_path)
    assert got == {"x": 1.132, "y": -1.132e-07, "z": 1.132e9}
    # BLAS-level perturbations (1e-13 relative) do not change the record
    again = reproduce.record(STEM, {"x": x * (1 + 1e-13), "y": -x * 1e-7 * (1 - 1e-13),
                                    "z": x * 1e9 * (1 + 1e-13)}, digits=4, directory=tmp_path)
    assert again == got
    assert reproduce.record(STEM, {"n": 30}, directory=tmp_path) == {"n": 30}   # ints kept exact


@pytest.mark.parametrize("kwargs, match", [
    ({"stem": "99-no-such-notebook"}, "stem"),
    ({"stem": "05-large-pinning-strength.ipynb"}, "stem"),
    ({"stem": 5}, "stem"),
    ({"values": {"z": 1 + 2j}}, "real and imaginary"),
    ({"values": {"z": math.nan}}, "finite"),
    ({"values": {"z": [1.0]}}, "'z'"),
    ({"values": {3: 1.0}}, "names"),
    ({"values": [("a", 1.0)]}, "values"),
    ({"digits": 0}, "digits"),
])
def test_record_bad_input_raises_parameter_error(tmp_path, kwargs, match):
    args = {"stem": STEM, "values": {"a": 1.0}, **kwargs}
    with pytest.raises(ParameterError, match=match):
        reproduce.record(args["stem"], args["values"], digits=kwargs.get("digits", 6), directory=tmp_path)
    assert not (tmp_path / f"{STEM}.json").exists()


def test_summary_rows_and_table_on_a_fixture(tmp_path):
    ref = {STEM: {"limit": 1.5707963267948966, "claim": "o(1)", "not run": 3.4},
           "04-small-pinning-strength": {"m": 30}}
    reproduce.record(STEM, {"limit": 1.57079632679, "claim": -0.946912, "extra": 2, "ok": False},
                     directory=tmp_path)
    rows = reproduce.summary_rows([STEM, "04-small-pinning-strength"], directory=tmp_path, paper=ref)
    # paper quantities first in their order, then the other recorded ones sorted; no record for 04
    assert rows == [(STEM, "limit", 1.5707963267948966, 1.5708), (STEM, "claim", "o(1)", -0.946912),
                    (STEM, "not run", 3.4, None), (STEM, "extra", None, 2), (STEM, "ok", None, False)]
    lines = reproduce.format_table(rows).splitlines()
    assert [c.strip() for c in lines[0].split("|")] == ["quantity", "paper", "this run"]
    assert lines[2] == STEM
    body = [[c.strip() for c in ln.split("|")] for ln in lines[3:]]
    assert body == [["limit", "1.5708", "1.5708"], ["claim", "o(1)", "-0.946912"],
                    ["not run", "3.4", reproduce.MISSING], ["extra", reproduce.MISSING, "2"],
                    ["ok", reproduce.MISSING, "no"]]
    with pytest.raises(ParameterError, match="stems"):
        reproduce.summary_rows(["99-nothing"], directory=tmp_path, paper=ref)


def test_committed_records_cover_the_papers_quantities():
    # every quantity the paper prints for a notebook is recorded by it (names match exactly)
    for stem, ref in paper.REPRODUCED.items():
        assert stem in reproduce.notebook_stems()
        got = reproduce.read_record(stem)
        assert got is not None, f"figures/{stem}.json missing: run `pinsym reproduce --only {stem}`"
        assert set(ref) <= set(got), (stem, sorted(set(ref) - set(got)))
