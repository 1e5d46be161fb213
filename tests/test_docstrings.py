"""Every public function says what it takes, gives and raises.

As python-control's ``docstrings_test.py`` does: the numpydoc ``Parameters`` section of each
public function of ``pinsym.__all__``, of ``pinsym.paper.audit`` and of ``pinsym.paper.charts``
(and of the model's constructors) is read and compared with its signature; every parameter is
documented, nothing documented is missing from the signature, and ``Returns`` (or ``Yields``) and
``Raises`` sections are present where the callable returns a value or validates input.  Type
hints are checked to be present on every parameter and on the return value."""

import inspect
import re

import pytest

import pinsym as ps

_HEAD = re.compile(r"^([A-Z][A-Za-z]+(?: [A-Z][a-z]+)?)\n-{3,}$", re.M)


def _sections(doc):
    """``{section title: body}`` of a numpydoc docstring (``inspect.getdoc``: dedented)."""
    out = {}
    heads = list(_HEAD.finditer(doc or ""))
    for h, nxt in zip(heads, heads[1:] + [None]):
        out[h.group(1)] = doc[h.end():nxt.start() if nxt else len(doc)]
    return out


def documented_parameters(doc):
    """Names in the ``Parameters`` section (``a, b : type`` gives both; ``*args`` as ``args``)."""
    body = _sections(doc).get("Parameters")
    if body is None:
        return None
    names = []
    for line in body.splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ")[0] if " : " in line else line.rstrip(":")
            names += [x.strip().lstrip("*") for x in head.split(",") if x.strip()]
    return names


#: methods held to the same standard as the functions (the constructors of the model)
METHODS = {"PinnedNetwork": ("__init__", "from_graph", "replace")}

#: companion modules whose public functions are held to the same standard (named ``module.function``)
MODULES = {"paper.audit": ps.paper.audit, "paper.charts": ps.paper.charts}


def _public_callables():
    """The functions of ``pinsym.__all__`` and of the :data:`MODULES`, and the methods of
    :data:`METHODS`.  Result classes (dataclasses) document their fields under ``Attributes`` instead."""
    for name in ps.__all__:
        obj = getattr(ps, name)
        if inspect.isfunction(obj):
            yield name, obj
    for prefix, module in MODULES.items():
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isfunction(obj):
                yield f"{prefix}.{name}", obj
    for cls, names in METHODS.items():
        for attr in names:
            member = vars(getattr(ps, cls))[attr]
            if isinstance(member, (classmethod, staticmethod)):
                member = member.__func__
            yield f"{cls}.{attr}", member


def _is_dataclass_init(cls):
    import dataclasses

    return dataclasses.is_dataclass(cls) and cls.__init__.__qualname__.endswith("__create_fn__.<locals>.__init__")


def _signature_names(fn):
    params = list(inspect.signature(fn).parameters.values())
    return [p.name for p in params if p.name not in ("self", "cls")]


CALLABLES = dict(_public_callables())


def _doc(name, fn):
    if name.endswith(".__init__"):
        cls = getattr(ps, name.split(".")[0])
        return inspect.getdoc(cls)  # numpydoc: the constructor's parameters in the class docstring
    return inspect.getdoc(fn)


@pytest.mark.parametrize("name", sorted(CALLABLES))
def test_documented_parameters_match_the_signature(name):
    fn = CALLABLES[name]
    sig = _signature_names(fn)
    doc = _doc(name, fn)
    documented = documented_parameters(doc)
    if not sig:
        return
    assert documented is not None, f"{name}: no Parameters section (parameters {sig})"
    missing = [p for p in sig if p not in documented]
    extra = [p for p in documented if p not in sig]
    assert not missing, f"{name}: parameters not documented: {missing}"
    assert not extra, f"{name}: documented but not in the signature: {extra}"


@pytest.mark.parametrize("name", sorted(n for n in CALLABLES if not n.endswith(".__init__")))
def test_returns_and_raises_sections(name):
    fn = CALLABLES[name]
    doc = _doc(name, fn)
    secs = _sections(doc)
    src = inspect.getsource(fn)
    if re.search(r"^\s+return \S", src, re.M) or re.search(r"^\s+yield\b", src, re.M):
        assert "Returns" in secs or "Yields" in secs, f"{name}: no Returns section"
    if _sig_has_inputs(fn):
        assert "Raises" in secs, f"{name}: no Raises section"


def _sig_has_inputs(fn):
    return bool(_signature_names(fn))


@pytest.mark.parametrize("name", sorted(n for n in CALLABLES if n.split(".")[0] not in METHODS))
def test_public_functions_have_type_hints(name):
    fn = CALLABLES[name]
    sig = inspect.signature(fn)
    unannotated = [p.name for p in sig.parameters.values() if p.annotation is inspect.Parameter.empty]
    assert not unannotated, f"{name}: parameters without a type hint: {unannotated}"
    assert sig.return_annotation is not inspect.Signature.empty, f"{name}: no return type hint"


def test_the_parser_reads_numpydoc():
    doc = inspect.cleandoc('''One line.

    Parameters
    ----------
    a, b : float
        Two numbers.
    *args
        More.

    Returns
    -------
    float
    ''')
    assert documented_parameters(doc) == ["a", "b", "args"]
    assert set(_sections(doc)) == {"Parameters", "Returns"}


def test_py_typed_is_shipped():
    from importlib.resources import files

    assert files("pinsym").joinpath("py.typed").is_file()
