"""The package namespace: every name in ``__all__`` imports, and ``__all__`` is sorted."""

from __future__ import annotations

import importlib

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
