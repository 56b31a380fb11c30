"""Mechanical checks of the public API's docstrings, in the manner of python-control's
``test_docstrings``: every parameter of every public function, class and method is
documented in its numpydoc ``Parameters`` (or ``Other Parameters``) section, a
dataclass's fields in ``Parameters`` or ``Attributes``, and no documented parameter is
one the signature no longer has.

The public API is what a user imports: the names in ``__all__`` of :mod:`insdesign.api`
and of every package (``insdesign.design``, ``insdesign.models.rotation``,
``insdesign.optimization``, ...), and the public methods of those classes.
"""

import dataclasses
import importlib
import inspect
import pkgutil
import warnings

import pytest

import insdesign

numpydoc = pytest.importorskip("numpydoc.docscrape")

PACKAGES = ["insdesign.api"] + sorted(
    m.name for m in pkgutil.walk_packages(insdesign.__path__, "insdesign.") if m.ispkg)


def _public_api():
    seen, out = set(), []
    for name in PACKAGES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr)
            if id(obj) in seen or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            seen.add(id(obj))
            out.append((f"{name}.{attr}", obj))
            if inspect.isclass(obj):
                for meth, f in vars(obj).items():
                    if not meth.startswith("_") and inspect.isfunction(f):
                        out.append((f"{name}.{attr}.{meth}", f))
    return out


API = _public_api()


def _names(doc, section: str) -> set[str]:
    return {n.strip().lstrip("*") for p in doc[section] for n in p.name.split(",")}


def _documented(obj) -> tuple[set[str], set[str]]:
    """(names documented as parameters, as attributes) in a numpydoc docstring."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        doc = (numpydoc.ClassDoc(obj, config={"show_class_members": False})
               if inspect.isclass(obj) else numpydoc.FunctionDoc(obj))
    return (_names(doc, "Parameters") | _names(doc, "Other Parameters"),
            _names(doc, "Attributes"))


def _parameters(obj) -> list[str]:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):      # a builtin's signature: nothing to check
        return []
    return [p.name for p in sig.parameters.values() if p.name not in ("self", "cls")]


def test_the_public_api_is_found():
    """A check of the checker: the API it walks holds what a user imports."""
    names = {q for q, _ in API}
    assert {"insdesign.api.simulate", "insdesign.design.load_design",
            "insdesign.models.rotation.register_law",
            "insdesign.optimization.optimize_design"} <= names
    assert len(API) > 100


@pytest.mark.parametrize("qual,obj", API, ids=[q for q, _ in API])
def test_every_parameter_is_documented(qual, obj):
    params = _parameters(obj)
    if not params:
        return
    documented, attributes = _documented(obj)
    if dataclasses.is_dataclass(obj):
        documented |= attributes
    missing = [p for p in params if p not in documented]
    assert not missing, f"{qual}: parameters {missing} are not in its docstring"
    extra = sorted(documented - set(params) - attributes)
    assert not extra or any(p in ("args", "kwargs") for p in params) or \
        inspect.signature(obj).parameters[params[-1]].kind is inspect.Parameter.VAR_KEYWORD, \
        f"{qual}: its docstring documents {extra}, which it does not take"


def test_the_check_finds_an_undocumented_parameter():
    def f(a, b):
        """Something.

        Parameters
        ----------
        a : float
            One.
        """
    documented, _ = _documented(f)
    assert [p for p in _parameters(f) if p not in documented] == ["b"]
