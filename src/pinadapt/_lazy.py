"""A package's public names, listed once in its stub and imported on first use.

A package's ``__init__.pyi`` is the one list of its public names: type checkers and IDEs read
it as they read any stub, and :func:`attach` reads the same imports at run time to load each
name when it is first used (the lazy loading of Scientific Python's SPEC 1,
https://scientific-python.org/specs/spec-0001/). ``__all__`` in the stub is what the package
documents; a name the stub imports but leaves out of ``__all__`` stays importable.
"""

from __future__ import annotations

import ast
import difflib
import importlib
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple


class Exports(NamedTuple):
    """What :func:`attach` gives a package: its ``__getattr__``, ``__dir__`` and ``__all__``."""

    getattr: Callable[[str], Any]
    dir: Callable[[], list[str]]
    all: list[str]


def stub_names(package: str, init_file: str) -> tuple[dict[str, tuple[str, str | None]], list[str]]:
    """The names the stub next to ``init_file`` imports, and its ``__all__``.

    Returns:
        ``{name: (module, attribute)}`` (attribute ``None``: the name is the module itself)
        and the stub's ``__all__``.
    """
    stub = Path(init_file).with_suffix(".pyi")
    tree = ast.parse(stub.read_text(encoding="utf-8"), filename=str(stub))
    table: dict[str, tuple[str, str | None]] = {}
    public: list[str] = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.level:
            anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
            module = f"{anchor}.{node.module}" if node.module else anchor
            for alias in node.names:
                name = alias.asname or alias.name
                if node.module:
                    table[name] = (module, alias.name)
                else:  # ``from . import submodule``
                    table[name] = (f"{module}.{alias.name}", None)
        elif isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            public = list(ast.literal_eval(node.value))
    return table, public


def attach(package: str, init_file: str) -> Exports:
    """Lazy ``__getattr__``, ``__dir__`` and ``__all__`` for ``package`` from its stub.

    Args:
        package: The package's ``__name__``.
        init_file: The package's ``__file__`` (its ``__init__.py``; the stub is beside it).
    """
    table, public = stub_names(package, init_file)

    def module_getattr(name: str) -> Any:
        where = table.get(name)
        if where is None:
            close = difflib.get_close_matches(name, table, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise AttributeError(f"module '{package}' has no attribute '{name}'{hint}")
        module, attribute = where
        value = importlib.import_module(module)
        if attribute is not None:
            value = getattr(value, attribute)
        setattr(sys.modules[package], name, value)
        return value

    def module_dir() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(public))

    return Exports(module_getattr, module_dir, public)
