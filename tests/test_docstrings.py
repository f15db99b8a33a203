"""Every public function, method and class documents its arguments and what it returns in
numpydoc sections (after python-control's ``control/tests/docstrings_test.py``).

Checked for each public name defined in a module of the package (not starting with ``_``):

* it has a docstring;
* every argument of its signature (``*args``/``**kwargs`` by those names) appears in a
  ``Parameters`` section (for a class: ``Parameters``, ``Attributes`` or ``Other Parameters``
  of the class docstring, for its constructor);
* a function or method with a ``return <value>`` statement has a ``Returns`` section, a
  generator a ``Yields`` section.

Numba kernels (functions compiled by ``snakepath._jit.kernel``) are checked like functions,
through the Python function they compile (``py_func``).

A ``typing.Protocol`` class is an interface that is never instantiated: its constructor
(``(*args, **kwargs)`` from ``typing``) is not checked, its methods are.

Properties are documented as attributes of their class and are not checked separately. The
``snakepath.cli`` modules are the command line, documented by ``--help``, and are skipped.
"""

from __future__ import annotations

import ast
import enum
import importlib
import inspect
import pkgutil
import textwrap

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import snakepath

#: never checked: the command line (``--help`` documents it) and private modules
SKIPPED = ("snakepath.cli", "snakepath.__main__")


def _modules():
    names = ["snakepath"]
    for info in pkgutil.walk_packages(snakepath.__path__, prefix="snakepath."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        if info.name.startswith(SKIPPED):
            continue
        names.append(info.name)
    return sorted(names)


def _documented(doc, *sections) -> set[str]:
    names = set()
    for section in sections:
        for param in doc[section]:
            for name in param.name.split(","):
                names.add(name.strip().lstrip("*") if name.strip().startswith("*") else name.strip())
                names.add(name.strip())
    return names


def _returns_value(func) -> tuple[bool, bool]:
    """(has ``return <value>``, is a generator) for the function's own body."""
    source = textwrap.dedent(inspect.getsource(func))  # a public function of ours has a source
    tree = ast.parse(source)
    node = tree.body[0]
    returns = yields = False
    stack = list(node.body) if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) else []
    while stack:
        item = stack.pop()
        if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda | ast.ClassDef):
            continue  # nested definitions have their own returns
        if isinstance(item, ast.Return) and item.value is not None:
            if not (isinstance(item.value, ast.Constant) and item.value.value is None):
                returns = True
        if isinstance(item, ast.Yield | ast.YieldFrom):
            yields = True
        stack.extend(ast.iter_child_nodes(item))
    return returns, yields


def _arguments(func, skip_first: bool) -> list[str]:
    sig = inspect.signature(func)  # every public callable of the package has one
    names = []
    for k, (name, p) in enumerate(sig.parameters.items()):
        if skip_first and k == 0:
            continue
        if p.kind is p.VAR_POSITIONAL:
            names.append(f"*{name}")
        elif p.kind is p.VAR_KEYWORD:
            names.append(f"**{name}")
        else:
            names.append(name)
    return names


def _constructor_arguments(cls) -> list[str]:
    """The constructor's arguments; through ``__init__`` when a metaclass's ``__call__``
    hides them behind ``(*args, **kwargs)`` (the frozen built-in paths)."""
    names = _arguments(cls, skip_first=False)
    if names == ["*args", "**kwargs"] and type(cls).__call__ is not type.__call__:
        names = _arguments(cls.__init__, skip_first=True)
    return names


def _check_function(qualname, func, problems, skip_first=False):
    if not inspect.getdoc(func):
        problems.append(f"{qualname}: no docstring")
        return
    doc = FunctionDoc(func)
    documented = _documented(doc, "Parameters", "Other Parameters")
    for name in _arguments(func, skip_first):
        bare = name.lstrip("*")
        if name not in documented and bare not in documented:
            problems.append(f"{qualname}: argument {name!r} not in Parameters")
    returns, yields = _returns_value(func)
    if yields and not doc["Yields"]:
        problems.append(f"{qualname}: generator without a Yields section")
    elif returns and not yields and not doc["Returns"]:
        problems.append(f"{qualname}: returns a value but has no Returns section")


def _check_class(qualname, cls, problems):
    if not inspect.getdoc(cls):
        problems.append(f"{qualname}: no docstring")
        return
    protocol = getattr(cls, "_is_protocol", False)  # a typing.Protocol itself, not a class declaring it
    if not protocol and not issubclass(cls, BaseException | enum.Enum):  # standard constructors
        init = cls.__dict__.get("__init__")
        fields = getattr(cls, "__dataclass_fields__", None) or getattr(cls, "_fields", None)
        if init is not None or fields:
            doc = ClassDoc(cls, config={"show_class_members": False})
            documented = _documented(doc, "Parameters", "Attributes", "Other Parameters")
            for name in _constructor_arguments(cls):
                if name.lstrip("*") not in documented and name not in documented:
                    problems.append(f"{qualname}: constructor argument {name!r} not documented")
    for name, member in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(member, staticmethod):
            _check_function(f"{qualname}.{name}", member.__func__, problems)
        elif isinstance(member, classmethod):
            _check_function(f"{qualname}.{name}", member.__func__, problems, skip_first=True)
        elif inspect.isfunction(member):
            _check_function(f"{qualname}.{name}", member, problems, skip_first=True)


def _problems(module_name: str) -> list[str]:
    module = importlib.import_module(module_name)
    problems: list[str] = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module_name:
            continue
        if inspect.isclass(obj):
            _check_class(f"{module_name}.{name}", obj, problems)
        elif inspect.isfunction(obj):
            _check_function(f"{module_name}.{name}", obj, problems)
        elif inspect.isfunction(getattr(obj, "py_func", None)):  # a Numba kernel
            _check_function(f"{module_name}.{name}", obj.py_func, problems)
    return problems


@pytest.mark.parametrize("module_name", _modules())
def test_public_api_has_numpydoc_sections(module_name):
    problems = _problems(module_name)
    assert not problems, "\n".join(problems)


def _undocumented(a, b=1):
    """No sections."""
    return a + b


def _documented_well(a, b=1):
    """Sum.

    Parameters
    ----------
    a, b : float
        Terms.

    Returns
    -------
    float
    """
    return a + b


def _generator(n):
    """Counts.

    Parameters
    ----------
    n : int
        How far.
    """
    yield from range(n)


def test_the_checker_flags_what_it_should():
    """The check itself can fail: missing Parameters, Returns and Yields are reported."""
    problems: list[str] = []
    _check_function("f", _undocumented, problems)
    assert problems == ["f: argument 'a' not in Parameters", "f: argument 'b' not in Parameters",
                        "f: returns a value but has no Returns section"]  # fmt: skip
    problems = []
    _check_function("g", _documented_well, problems)
    assert problems == []
    _check_function("h", _generator, problems)
    assert problems == ["h: generator without a Yields section"]
    assert len(_modules()) > 30 and "snakepath.sim.result" in _modules()
