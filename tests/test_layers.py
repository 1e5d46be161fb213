"""The import rule: pinsym's layers point one way (docs: DESIGN.md, "Layers point one way").

Every module under ``pinsym/`` is parsed with :mod:`ast`; every import in it counts, at module
level or inside a function, absolute (``import pinsym.paper``, ``from pinsym import paper``) or
relative (``from ..paper import network``), and so do ``importlib.import_module("pinsym...")``
and ``__import__("pinsym...")`` with a literal name.

* The library (every module but the top layer: ``pinsym/paper/*``, ``reproduce``, ``cli``, the
  ``sweeps`` shim and ``pinsym/__init__``) never imports the top layer.
* The foundation (``_env``, ``errors``, ``_validate``, ``_run``) imports no other pinsym module,
  except that ``_validate`` and ``_run`` raise the errors of ``errors``.
* ``plotting`` takes results and imports no engine module: only the foundation.

A violation is reported as ``path:line: what it imports (the rule)``.  The rule checker is
tested on synthetic sources too, so a checker that finds nothing cannot pass unnoticed.
"""

import ast
from pathlib import Path

import pytest

import pinsym

PACKAGE = Path(pinsym.__file__).resolve().parent
#: The top layer: may import anything; the library never imports it.
TOP = ("pinsym.paper", "pinsym.reproduce", "pinsym.cli", "pinsym.sweeps")
#: Modules importable by every layer, which themselves import no pinsym module but errors.
FOUNDATION = ("pinsym._env", "pinsym.errors", "pinsym._validate", "pinsym._run", "pinsym._repr")
#: What a foundation module may import: itself, and the errors it raises.
FOUNDATION_MAY_IMPORT = {"pinsym._env": (), "pinsym.errors": (), "pinsym._validate": ("pinsym.errors",),
                         "pinsym._run": ("pinsym.errors",), "pinsym._repr": ()}
#: Exempt from the library rule (besides TOP): the package's public namespace.
NAMESPACE = ("pinsym",)


def module_name(path):
    """``pinsym/paper/panels.py`` -> ``("pinsym.paper.panels", False)``; ``__init__.py`` -> package."""
    parts = list(path.resolve().relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


def imported_names(source, module, is_package=False):
    """``[(line, absolute name)]`` of every import in ``source``, the text of module ``module``.

    For ``from X import a, b`` the names are ``X.a`` and ``X.b`` (``a`` may be a submodule or
    an attribute; the rules match prefixes, so either way ``X`` is covered).
    """
    package = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            found += [(node.lineno, f"{mod}.{alias.name}") for alias in node.names]
        elif isinstance(node, ast.Call) and _is_dynamic_import(node):
            found.append((node.lineno, node.args[0].value))
    return sorted(found)


def violations(source, module, is_package=False):
    """``[(line, imported name, rule)]`` of the imports in ``source`` that break a rule."""
    out = []
    for line, name in imported_names(source, module, is_package):
        if not _within(name, ("pinsym",)):
            continue
        if module in FOUNDATION and not _within(name, (module,) + FOUNDATION_MAY_IMPORT[module]):
            out.append((line, name, "the foundation (_env, errors, _validate) imports no other pinsym "
                                    "module (_validate: errors only)"))
        elif module == "pinsym.plotting" and not _within(name, FOUNDATION):
            out.append((line, name, "plotting imports no engine module, only _env, errors, _validate"))
        elif module not in NAMESPACE and not _within(module, TOP) and _within(name, TOP):
            out.append((line, name, "the library never imports pinsym.paper, reproduce, cli or sweeps"))
    return out


def _within(name, prefixes):
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def _is_dynamic_import(node):
    f = node.func
    named = (isinstance(f, ast.Name) and f.id == "__import__") or (
        isinstance(f, ast.Attribute) and f.attr == "import_module")
    return named and bool(node.args) and isinstance(node.args[0], ast.Constant) \
        and isinstance(node.args[0].value, str)


# ------------------------------------------------------------------------------ the package
MODULES = sorted(PACKAGE.rglob("*.py"))


def test_every_module_is_seen():
    names = {module_name(p)[0] for p in MODULES}
    assert {"pinsym", "pinsym._env", "pinsym.parallel", "pinsym.charts", "pinsym.plotting",
            "pinsym.paper", "pinsym.paper.panels", "pinsym.sweeps"} <= names


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE.parent)))
def test_module_respects_the_layers(path):
    module, is_package = module_name(path)
    bad = violations(path.read_text(encoding="utf-8"), module, is_package)
    where = path.relative_to(PACKAGE.parent)
    assert not bad, "\n".join(f"{where}:{line}: imports {name} ({rule})" for line, name, rule in bad)


# ------------------------------------------------------------------------ the rule checker
@pytest.mark.parametrize("module, source, line, name", [
    ("pinsym.charts", "import numpy\n\ndef f():\n    from .paper import network\n", 4, "pinsym.paper.network"),
    ("pinsym.charts", "from . import reproduce\n", 1, "pinsym.reproduce"),
    ("pinsym.spectrum", "import pinsym.cli as cli\n", 1, "pinsym.cli"),
    ("pinsym.margins", "from pinsym.sweeps import map_tasks\n", 1, "pinsym.sweeps.map_tasks"),
    ("pinsym.margins", "import importlib\nm = importlib.import_module('pinsym.paper')\n", 2, "pinsym.paper"),
    ("pinsym.spectrum.search", "from ..paper.panels import loglog_slope\n", 1, "pinsym.paper.panels.loglog_slope"),
    ("pinsym._env", "from .model import PinnedNetwork\n", 1, "pinsym.model.PinnedNetwork"),
    ("pinsym.errors", "import pinsym\n", 1, "pinsym"),
    ("pinsym._validate", "def f():\n    from . import _env\n", 2, "pinsym._env"),
    ("pinsym._validate", "from .model import PinnedNetwork\n", 1, "pinsym.model.PinnedNetwork"),
    ("pinsym.errors", "from ._validate import real\n", 1, "pinsym._validate.real"),
    ("pinsym.plotting", "from .spectrum import Root\n", 1, "pinsym.spectrum.Root"),
    ("pinsym.plotting", "from .parallel import map_tasks\n", 1, "pinsym.parallel.map_tasks"),
])
def test_rule_checker_catches_a_violation(module, source, line, name):
    found = violations(source, module)
    assert [(ln, nm) for ln, nm, _rule in found] == [(line, name)]


@pytest.mark.parametrize("module, is_package, source", [
    ("pinsym.charts", False, "from .parallel import map_tasks\nfrom .errors import ParameterError\n"),
    ("pinsym.charts", False, "import numpy as np\nfrom scipy import linalg\n"),
    ("pinsym.plotting", False, "from ._env import FIGURES\nfrom .errors import ParameterError\n"),
    ("pinsym.paper", True, "from ..spectrum import dominant_root\nfrom .panels import small_c_panel\n"),
    ("pinsym.paper.panels", False, "from ..reproduce import record\nfrom . import ER_NETWORK\n"),
    ("pinsym.reproduce", False, "def f():\n    from .paper import REPRODUCED\n"),
    ("pinsym", True, "from . import paper, sweeps\n"),
    ("pinsym._env", False, "import os\nfrom pathlib import Path\n"),
    ("pinsym._validate", False, "import numpy as np\nfrom .errors import ParameterError\n"),
])
def test_rule_checker_passes_allowed_imports(module, is_package, source):
    assert violations(source, module, is_package) == []


def test_relative_imports_resolve_from_modules_and_packages():
    assert imported_names("from .panels import x\nfrom .. import errors\n", "pinsym.paper", True) == [
        (1, "pinsym.paper.panels.x"), (2, "pinsym.errors")]
    assert imported_names("from . import ER_NETWORK\nfrom ..model import M\n", "pinsym.paper.panels") == [
        (1, "pinsym.paper.ER_NETWORK"), (2, "pinsym.model.M")]


def test_import_pinsym_does_not_import_sympy():
    # sympy takes about 0.7 s to import; a command-line call that needs no derivation skips it,
    # and pinsym.symbolic still loads on first use
    import subprocess
    import sys

    code = ("import sys, pinsym; assert 'sympy' not in sys.modules, 'sympy imported by import pinsym'; "
            "pinsym.symbolic.lambdified; assert 'sympy' in sys.modules; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
