"""Tests of pinsym.reproduce: the records of the notebooks, the closing table, the canonical list,
the parameters cells and where a notebook writes.

The canonical notebooks are executed by nbval (``python -m pytest notebooks``); here two edited
copies of the fastest notebook (03) run in tmp_path, to show that a copy with other parameters
writes where it is told and never into the repository's ``figures/``, and that a failing check
says what failed before anything is written.  The committed figures/*.json are checked against
pinsym.paper.REPRODUCED, so a misspelt quantity name in a notebook shows up here.
"""

import ast
import importlib.util
import json
import math
import os
import shutil

import nbformat
import numpy as np
import pytest

from pinsym import _env, paper, plotting, reproduce
from pinsym.cli import main
from pinsym.errors import ParameterError, PinsymError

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
    assert [c.strip() for c in lines[0].split("|")] == ["quantity", "paper", "this run", "note"]
    assert lines[2] == STEM
    body = [[c.strip() for c in ln.split("|")] for ln in lines[3:]]
    assert body == [["limit", "1.5708", "1.5708"], ["claim", "o(1)", "-0.946912"],
                    ["not run", "3.4", reproduce.MISSING], ["extra", reproduce.MISSING, "2"],
                    ["ok", reproduce.MISSING, "no"]]                     # no instance row: no mark, no footnote
    with pytest.raises(ParameterError, match="stems"):
        reproduce.summary_rows(["99-nothing"], directory=tmp_path, paper=ref)


def test_table_marks_the_papers_instance_numbers(tmp_path):
    # quantities that pinsym.paper.REPRODUCED marks "(instance)" are numbers of the paper's own random
    # network: the table marks them and explains the mark, so they do not read as a failed reproduction
    stem = "02-single-node-pinning"
    reproduce.record(stem, {"tau_p^M at c = 4.48 (instance)": 1.13160643667, "verdict at 0.9 tau_p^M": "stable",
                            "graph seed": 44}, directory=tmp_path)
    rows = reproduce.summary_rows([stem], directory=tmp_path)
    text = reproduce.format_table(rows)
    lines = text.splitlines()
    cells = {ln.split("|")[0].strip(): [c.strip() for c in ln.split("|")] for ln in lines if "|" in ln}
    assert cells["tau_p^M at c = 4.48 (instance)"] == ["tau_p^M at c = 4.48 (instance)", "0.8582", "1.13161",
                                                       "instance *"]
    assert cells["stable star 0.9 tau_p^M (instance)"][3] == "instance *"           # missing here, marked still
    assert len(cells["verdict at 0.9 tau_p^M"]) == 3 or cells["verdict at 0.9 tau_p^M"][3] == ""
    assert len(cells["graph seed"]) == 3 or cells["graph seed"][3] == ""
    assert lines[-1] == f"* {reproduce.INSTANCE_NOTE}" and "does not give" in lines[-1]
    # the committed records: every instance quantity of the paper's side is marked, and only those
    committed = reproduce.summary_rows()
    marked = {q for _s, q, _p, _r in committed if reproduce.is_instance(q)}
    assert marked >= {q for ref in paper.REPRODUCED.values() for q in ref if "(instance)" in q}
    full = reproduce.format_table(committed)
    for ln in full.splitlines():
        if "|" in ln and ln.startswith("  "):
            assert ln.rstrip().endswith("instance *") == ("(instance)" in ln.split("|")[0]), ln


def test_committed_records_cover_the_papers_quantities():
    # every quantity the paper prints for a notebook is recorded by it (names match exactly)
    for stem, ref in paper.REPRODUCED.items():
        assert stem in reproduce.notebook_stems()
        got = reproduce.read_record(stem)
        assert got is not None, f"figures/{stem}.json missing: run `pinsym reproduce --only {stem}`"
        assert set(ref) <= set(got), (stem, sorted(set(ref) - set(got)))


# ------------------------------------------------------------------ the claims audit (notebook 07)
def _audit_claims():
    from pinsym.paper import audit

    return [audit.Claim(id="one", where="eq. (F)", statement="s", verdict=audit.HOLDS, condition=None,
                        evidence="0 roots with Re > 0", values={"x": 1.5}),
            audit.Claim(id="two", where="Prop. 5", statement="t", verdict=audit.CONDITIONAL, condition="tau_r > 0",
                        evidence="2 roots", values={"n": 3})]


def test_audit_record_is_its_own_table(tmp_path):
    from pinsym.paper import audit

    reproduce.record(reproduce.AUDIT_STEM, audit.audit_record(_audit_claims()), directory=tmp_path)
    reproduce.record(STEM, {"mu*_1": -0.35}, directory=tmp_path)
    # the quantity table leaves the audit's record out (its fields are no quantities of the paper) ...
    assert {row[0] for row in reproduce.summary_rows(directory=tmp_path)} == {STEM}
    # ... and audit_table formats it, one row per claim, from the JSON alone
    lines = reproduce.audit_table(tmp_path).splitlines()
    assert lines[0].startswith(f"claims of the paper, audited (notebook {reproduce.AUDIT_STEM}")
    assert [c.strip() for c in lines[3].split("|")] == ["1", "one", "eq. (F)", audit.HOLDS]
    assert [c.strip() for c in lines[5].split("|")] == ["2", "two", "Prop. 5", audit.CONDITIONAL]
    assert lines[6].strip() == "| condition: tau_r > 0"
    assert lines[-1] == "2 claims: 1 holds, 1 holds only under a condition, 0 fails"
    assert reproduce.audit_table(tmp_path / "elsewhere") is None


def test_reproduce_prints_the_audit_after_the_quantity_table(tmp_path, monkeypatch):
    from pinsym.paper import audit

    nbdir, figs = tmp_path / "notebooks", tmp_path / "figures"
    nbdir.mkdir()
    for stem in reproduce.CANONICAL:
        (nbdir / f"{stem}.ipynb").write_text("{}")
    reproduce.record(STEM, {"mu*_1": -0.35}, directory=figs)
    reproduce.record(reproduce.AUDIT_STEM, audit.audit_record(_audit_claims()), directory=figs)
    monkeypatch.setattr(reproduce, "NOTEBOOKS", nbdir)
    monkeypatch.setattr(reproduce, "FIGURES", figs)
    ran = []
    monkeypatch.setattr(reproduce, "execute", lambda path, **kw: ran.append(path.stem) or 0.0)   # no kernels here
    lines = []
    assert reproduce.run_notebooks(only=[reproduce.AUDIT_STEM], out=lines.append) == 0
    text = "\n".join(lines)
    assert ran == [reproduce.AUDIT_STEM]
    q, a = text.index("quantity "), text.index("claims of the paper, audited")
    assert q < a and "mu*_1" in text[q:a] and "one: verdict" not in text
    assert " 1 | one" in text[a:] and " 2 | two" in text[a:]
    # a run that did not execute notebook 07 prints no audit table; a missing record is no error
    lines.clear()
    (figs / f"{reproduce.AUDIT_STEM}.json").unlink()
    assert reproduce.run_notebooks(only=[STEM], out=lines.append) == 0
    assert "claims of the paper" not in "\n".join(lines) and "mu*_1" in "\n".join(lines)


def test_committed_audit_record_reads_back():
    # figures/07-claims-audit.json: one row per check, each with a verdict of the rule and the fields it needs
    from pinsym.paper import audit

    values = reproduce.read_record(reproduce.AUDIT_STEM)
    assert values is not None, "figures/07-claims-audit.json missing: run `pinsym reproduce --only 07-claims-audit`"
    claims = audit.claims_from_record(values)
    assert len(claims) == len(audit.CHECKS) and len({c.id for c in claims}) == len(claims)
    assert all(c.verdict in audit.VERDICTS and c.evidence and c.where and c.statement for c in claims)
    assert reproduce.audit_table().count(" | ") >= 3 * len(claims)


# ------------------------------------------------------------------ the canonical notebooks
def _notebook(stem):
    return nbformat.read(reproduce.NOTEBOOKS / f"{stem}.ipynb", as_version=4)


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def test_canonical_list_is_the_notebooks_directory():
    assert reproduce.CANONICAL == tuple(reproduce.CANONICAL_PARAMETERS)
    assert reproduce.notebook_stems() == list(reproduce.CANONICAL)
    assert set(paper.REPRODUCED) <= set(reproduce.CANONICAL)


@pytest.mark.parametrize("stem", reproduce.CANONICAL)
def test_parameters_cell_holds_the_canonical_values(stem):
    nb = _notebook(stem)
    tagged = [i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, f"{stem}: expected one cell tagged 'parameters', found {len(tagged)}"
    cell = nb.cells[tagged[0]]
    assert cell.cell_type == "code"
    namespace = {}
    exec(cell.source, {}, namespace)                      # literals only: no import, no pinsym
    assert reproduce.is_canonical(stem, namespace), (stem, namespace, reproduce.CANONICAL_PARAMETERS[stem])
    # the next code cells collect them and never overwrite a parameter
    later = "\n".join(c.source for c in nb.cells[tagged[0] + 1:] if c.cell_type == "code")
    assert "ps.reproduce.parameters(STEM, globals())" in later
    assigned = {t.id for node in ast.walk(ast.parse(later)) if isinstance(node, ast.Assign)
                for t in node.targets if isinstance(t, ast.Name)}
    assert not assigned & set(namespace), f"{stem}: parameters reassigned after the parameters cell: {assigned & set(namespace)}"


@pytest.mark.parametrize("stem", reproduce.CANONICAL)
def test_checks_carry_messages_and_outputs_follow_them(stem):
    cells = _code_cells(_notebook(stem))
    last = cells[-1].source
    for cell in cells:
        tree = ast.parse(cell.source)
        for node in ast.walk(tree):
            if isinstance(node, ast.Assert):
                assert node.msg is not None, f"{stem}: bare assert at `{ast.unparse(node.test)[:80]}`"
            if isinstance(node, ast.Call) and ast.unparse(node.func).endswith("assert_allclose"):
                assert any(k.arg == "err_msg" for k in node.keywords), f"{stem}: assert_allclose without err_msg"
        if cell is not cells[-1]:
            for banned in ("plotting.save(", "reproduce.record(", "show_saved("):
                assert banned not in cell.source, f"{stem}: {banned} before the final check cell"
    # in the final cell, the outputs are written after the last check, where output_dir says
    pos = {k: last.index(k) for k in ("ps.reproduce.output_dir(STEM, PARAMS)", "ps.plotting.save(fig, STEM, directory=out)",
                                      "ps.reproduce.record(STEM")}
    last_check = max(i for i in (last.rfind("assert "), last.rfind("assert_allclose(")) if i >= 0)
    assert last_check < pos["ps.reproduce.output_dir(STEM, PARAMS)"] < pos["ps.plotting.save(fig, STEM, directory=out)"]
    assert "directory=out)" in last[pos["ps.reproduce.record(STEM"]:]


# ------------------------------------------------------------------ where a notebook writes
@pytest.fixture
def clean_env(monkeypatch):
    for var in (_env.FIGURES_ENV, _env.NOTEBOOK_ENV, "JPY_SESSION_NAME"):
        monkeypatch.delenv(var, raising=False)
    return monkeypatch


def test_output_dir_is_figures_only_for_a_canonical_run(clean_env, tmp_path):
    stem = "02-single-node-pinning"
    canon = dict(reproduce.CANONICAL_PARAMETERS[stem])
    edited = dict(canon, PINNED=2, C_STAR=3.0)
    here = reproduce.NOTEBOOKS / f"{stem}.ipynb"
    copy = reproduce.NOTEBOOKS / f"{stem}-c6.ipynb"
    local = reproduce.NOTEBOOKS / _env.LOCAL_FIGURES
    assert reproduce.is_canonical(stem, dict(canon, C_RANGE=list(canon["C_RANGE"]), C_STAR=np.float64(4.48)))
    assert not reproduce.is_canonical(stem, edited) and not reproduce.is_canonical("99-mine", canon)
    assert reproduce.output_dir(stem, canon, notebook=here) == reproduce.FIGURES
    assert reproduce.output_dir(stem, edited, notebook=here) == local           # edited parameters
    shutil.copy(here, copy)                                                    # a copy in notebooks/
    try:
        assert reproduce.output_dir(stem, canon, notebook=copy) == local
    finally:
        copy.unlink()
    assert reproduce.output_dir(stem, canon, notebook=tmp_path / "x.ipynb") == tmp_path / _env.LOCAL_FIGURES
    assert reproduce.output_dir(stem, canon, notebook=here, directory=tmp_path) == tmp_path   # an argument wins
    # the kernel says which file it runs: $PINSYM_NOTEBOOK, or Jupyter's $JPY_SESSION_NAME
    clean_env.setenv(_env.NOTEBOOK_ENV, str(copy))
    assert reproduce.output_dir(stem, canon) == local
    clean_env.setenv(_env.NOTEBOOK_ENV, str(here))
    assert reproduce.output_dir(stem, canon) == reproduce.FIGURES
    clean_env.delenv(_env.NOTEBOOK_ENV)
    clean_env.chdir(reproduce.NOTEBOOKS)
    clean_env.setenv("JPY_SESSION_NAME", f"notebooks/{stem}-c6.ipynb")
    assert reproduce.output_dir(stem, canon) == local
    clean_env.delenv("JPY_SESSION_NAME")
    assert reproduce.output_dir(stem, canon) == reproduce.FIGURES              # unknown file: the directory
    clean_env.chdir(tmp_path)
    assert reproduce.output_dir(stem, canon) == tmp_path / _env.LOCAL_FIGURES
    # $PINSYM_FIGURES redirects everything but the canonical run
    clean_env.setenv(_env.FIGURES_ENV, str(tmp_path / "mine"))
    assert reproduce.output_dir(stem, edited, notebook=here) == tmp_path / "mine"
    assert reproduce.output_dir(stem, canon, notebook=here) == reproduce.FIGURES
    # without the repository's notebooks (a non-editable install) nothing is canonical
    clean_env.setattr(reproduce, "NOTEBOOKS", tmp_path / "site-packages" / "notebooks")
    assert reproduce.output_dir(stem, canon, notebook=here) == tmp_path / "mine"
    with pytest.raises(ParameterError, match="stem"):
        reproduce.output_dir("02-single-node-pinning.ipynb", canon)
    assert reproduce.display_path(reproduce.FIGURES) == "figures"


def test_save_and_record_without_a_directory_never_write_figures(clean_env, tmp_path):
    import matplotlib.pyplot as plt

    clean_env.chdir(tmp_path)
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    plt.close(fig)
    pdf, png = plotting.save(fig, STEM)                     # a notebook of the old style
    assert pdf.parent == tmp_path / _env.LOCAL_FIGURES
    assert plotting.show(fig).data == png.read_bytes()     # shown = saved, byte for byte
    reproduce.record(STEM, {"x": 1.0})
    assert (tmp_path / _env.LOCAL_FIGURES / f"{STEM}.json").exists()


# ------------------------------------------------------------------ collection and pinsym reproduce
def _conftest():
    spec = importlib.util.spec_from_file_location("_notebooks_conftest", reproduce.NOTEBOOKS / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_nbval_collects_the_canonical_notebooks_only(tmp_path):
    hook = _conftest()
    nbdir = reproduce.NOTEBOOKS
    for stem in reproduce.CANONICAL:
        assert hook.pytest_ignore_collect(nbdir / f"{stem}.ipynb", None) is None
    assert hook.pytest_ignore_collect(nbdir / "02-single-node-pinning-c6.ipynb", None) is True
    assert hook.pytest_ignore_collect(nbdir / "conftest.py", None) is None
    assert hook.pytest_ignore_collect(tmp_path / "02-single-node-pinning-c6.ipynb", None) is None  # elsewhere: pytest's rules
    # such a copy, saved in notebooks/: not collected
    copy = nbdir / "02-single-node-pinning-c6.ipynb"
    shutil.copy(nbdir / "02-single-node-pinning.ipynb", copy)
    try:
        assert hook.pytest_ignore_collect(copy, None) is True and not hook.is_collected(copy)
    finally:
        copy.unlink()


def test_reproduce_runs_the_canonical_notebooks_only(tmp_path, monkeypatch, capsys):
    nbdir = tmp_path / "notebooks"
    nbdir.mkdir()
    for stem in reproduce.CANONICAL + ("02-single-node-pinning-c6",):
        (nbdir / f"{stem}.ipynb").write_text("{}")
    monkeypatch.setattr(reproduce, "NOTEBOOKS", nbdir)
    assert reproduce.notebook_stems() == list(reproduce.CANONICAL)
    assert main(["reproduce", "--only", "02-single-node-pinning-c6"]) == 2
    err = capsys.readouterr().err
    assert "not a canonical notebook" in err and "02-single-node-pinning-c6" in err


def test_reproduce_without_a_checkout_exits_nonzero(tmp_path, monkeypatch, capsys):
    # pinsym installed into site-packages: no notebooks/ next to the package
    monkeypatch.setattr(reproduce, "NOTEBOOKS", tmp_path / "site-packages" / "notebooks")
    monkeypatch.setattr(reproduce, "FIGURES", tmp_path / "site-packages" / "figures")
    assert reproduce.notebook_stems() == []
    code = main(["reproduce"])
    err = capsys.readouterr().err
    assert code != 0
    assert "checkout of the pinsym repository" in err and "pip install -e" in err, err
    assert not (tmp_path / "site-packages" / "figures").exists()
    with pytest.raises(reproduce.NotACheckoutError, match="pip install -e"):
        reproduce.run_notebooks(only=["03-lambert-w-homogeneous"])
    assert issubclass(reproduce.NotACheckoutError, PinsymError)


# ------------------------------------------------------------------ edited copies, executed
LAMBERT = "03-lambert-w-homogeneous"


def _edited_copy(path, **values):
    """A copy of notebook 03 at ``path`` whose parameters cell assigns ``values`` (repr'd) instead."""
    nb = _notebook(LAMBERT)
    cell = next(c for c in nb.cells if "parameters" in c.metadata.get("tags", []))
    lines = cell.source.splitlines()
    for name, value in values.items():
        i = next(i for i, ln in enumerate(lines) if ln.startswith(f"{name} ="))
        lines[i] = f"{name} = {value!r}"
    cell.source = "\n".join(lines)
    nbformat.write(nb, path)
    return path


def _figures_state():
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(reproduce.FIGURES.iterdir())}


@pytest.fixture
def kernel_env(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in (_env.FIGURES_ENV, _env.NOTEBOOK_ENV, "JPY_SESSION_NAME")}
    env.update(reproduce.DETERMINISTIC_ENV)
    return env


def test_an_edited_copy_writes_where_configured_and_not_into_figures(tmp_path, kernel_env):
    before = _figures_state()
    work = tmp_path / "work"
    work.mkdir()
    path = _edited_copy(work / "03-lambert-w-homogeneous-small.ipynb", PINNED_SETS=[[0], ("every", 2)],
                        CASES=[(1.0, 0.5), (1.0, 2.0)], EXTRA_PANELS=[(1.0, 2.0, 1)], K_ENGINE=8)
    out = tmp_path / "out"
    reproduce.execute(path, timeout=300, env=dict(kernel_env, **{_env.FIGURES_ENV: str(out)}))
    assert _figures_state() == before                       # the repository's figures/: same bytes, same mtimes
    assert sorted(p.name for p in out.iterdir()) == [f"{LAMBERT}.{s}" for s in ("json", "pdf", "png")]
    assert reproduce.read_record(LAMBERT, directory=out) == {
        "Lambert-W verdict = engine verdict": "4 of 4", "networks": 4, "stable networks": 3}
    text = "".join(o.get("text", "") for c in nbformat.read(path, as_version=4).cells
                   for o in c.get("outputs", []))
    assert "not the canonical parameters" in text and "every 2nd" in text and str(out) in text
    assert not (work / _env.LOCAL_FIGURES).exists()


def test_a_failing_check_names_it_and_writes_nothing(tmp_path, kernel_env):
    from nbclient.exceptions import CellExecutionError

    before = _figures_state()
    path = _edited_copy(tmp_path / "03-copy.ipynb", PINNED_SETS=[[0]], CASES=[(1.0, 0.5)], EXTRA_PANELS=[],
                        BRANCHES=(0, 0))
    with pytest.raises(CellExecutionError) as info:
        reproduce.execute(path, timeout=300, env=kernel_env)     # output: pinsym-figures/ next to the copy
    message = reproduce._last_error(info.value)
    assert message.startswith("AssertionError: (1.0, 0.5, 'node 0'): an engine root is"), message
    assert "Lambert-W root of the branches 0..0" in message
    assert not (tmp_path / _env.LOCAL_FIGURES).exists()     # the check failed before anything was written
    assert _figures_state() == before
