"""The package namespaces: every name their stubs list imports lazily; ``__all__`` is sorted."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import pinadapt


def _dunder_all_key(name: str) -> tuple[int, str]:
    """Ruff's RUF022 order: SCREAMING_CASE first, then CamelCase, then everything else."""
    if name.isupper():
        return (0, name)
    if name[:1].isupper():
        return (1, name)
    return (2, name)


def test_every_public_name_imports():
    """`from pinadapt import <name>` gives the same object as attribute access, for all names."""
    module = importlib.import_module("pinadapt")
    missing, different = [], []
    for name in pinadapt.__all__:
        namespace: dict[str, object] = {}
        try:
            exec(f"from pinadapt import {name}", namespace)
        except ImportError:
            missing.append(name)
            continue
        if namespace[name] is not getattr(module, name):
            different.append(name)
    assert missing == []
    assert different == []
    assert len(pinadapt.__all__) > 20


def test_star_import_gives_all():
    """`from pinadapt import *` binds exactly the names of __all__."""
    namespace: dict[str, object] = {}
    exec("from pinadapt import *", namespace)
    assert set(namespace) - {"__builtins__"} == set(pinadapt.__all__)


def test_all_is_sorted_and_unique():
    """__all__ has no duplicates and is sorted (constants, then classes, then the rest)."""
    names = list(pinadapt.__all__)
    assert len(names) == len(set(names))
    assert names == sorted(names, key=_dunder_all_key)


def test_version():
    """__version__ is a non-empty dotted version string."""
    assert pinadapt.__version__.count(".") >= 1


#: The packages whose names are listed in an ``__init__.pyi`` and loaded by pinadapt._lazy.
LAZY = (
    "pinadapt",
    "pinadapt.control",
    "pinadapt.excitation",
    "pinadapt.model",
    "pinadapt.simulation",
    "pinadapt.sweeps",
)


@pytest.mark.parametrize("package", LAZY)
def test_every_stub_name_imports_and_all_is_listed(package: str) -> None:
    """Each name a package's stub imports resolves, and its ``__all__`` is among them, sorted."""
    from pinadapt._lazy import stub_names

    module = importlib.import_module(package)
    table, public = stub_names(package, module.__file__ or "")
    assert [name for name in table if getattr(module, name, None) is None] == []
    assert set(public) - set(table) <= {"__version__"}
    assert public == sorted(public, key=_dunder_all_key)
    assert list(module.__all__) == public


def test_an_unknown_name_suggests_the_closest() -> None:
    """A misspelt name raises AttributeError naming the closest public name."""
    with pytest.raises(AttributeError, match="did you mean 'Robot'"):
        _ = pinadapt.Robt


def test_import_loads_no_heavy_dependency() -> None:
    """``import pinadapt``, its subpackages and the command line import no heavy dependency.

    The command line's plot worker starts before the commands import Pinocchio.
    """
    code = (
        "import sys, pinadapt, pinadapt.model, pinadapt.control, pinadapt.simulation, "
        "pinadapt.cli.main; "
        "print(sorted(m for m in ('pinocchio', 'scipy', 'matplotlib', 'casadi', 'dask') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
