"""CasADi functions as C: one translation unit, the functions' own names, work sizes.

CasADi's generated code needs no CasADi library: each function ``name`` is a C function
``int name(const double** arg, double** res, long long* iw, double* w, int mem)`` with its
work sizes in ``name_work``; dense matrices are column-major.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from .cache import file_stamp

__all__ = [
    "CODE_VERSION",
    "FunctionGroup",
    "FunctionSizes",
    "LoadedFunction",
    "c_source",
    "dense_function",
    "group_functions",
    "group_request",
    "load_group",
    "sizes",
    "sources_digest",
]


class FunctionSizes(NamedTuple):
    """Work a generated function needs: argument and result pointers, integers, doubles."""

    arg: int
    res: int
    iw: int
    w: int


def sizes(function: Any) -> FunctionSizes:
    """The work sizes of a CasADi ``function``."""
    return FunctionSizes(
        int(function.sz_arg()), int(function.sz_res()), int(function.sz_iw()), int(function.sz_w())
    )


def dense_function(name: str, inputs: Sequence[Any], outputs: Sequence[Any]) -> Any:
    """A CasADi ``Function`` with dense outputs and common subexpressions eliminated.

    Dense: its C then writes every entry, zeros included, where the engine reads them.
    """
    import casadi as ca

    dense = [ca.densify(output) for output in outputs]
    return ca.Function(name, list(inputs), dense, {"cse": True})


def c_source(functions: Sequence[Any], *, stem: str = "pinadapt_functions") -> str:
    """The C code of ``functions`` (CasADi ``Function`` s), in one translation unit.

    ``stem`` prefixes CasADi's internal helpers (distinct stems keep two units apart when
    they are concatenated).
    """
    import casadi as ca

    generator = ca.CodeGenerator(f"{stem}.c", {"with_header": False})
    for function in functions:
        generator.add(function)
    return str(generator.dump())


#: Bumped whenever generated functions change for the same key (the sources of the
#: components that build them are part of the key too, see :func:`sources_digest`).
CODE_VERSION = 5


@dataclass(frozen=True)
class FunctionGroup:
    """Generated functions compiled as one library: ``pinadapt_<role>`` for each role.

    Attributes:
        kind: The library's file name prefix (``trajectory``, ``plant``, ...).
        key: Everything the code depends on (``repr``-stable): the components' structure.
        roles: The functions' roles, in the order ``make`` returns them.
        make: Builds the CasADi functions (only called when the library must be compiled).
        what: What it is, for the first-use message.
    """

    kind: str
    key: object
    roles: tuple[str, ...]
    make: Callable[[], Sequence[Any]] = field(compare=False)
    what: str = ""


class LoadedFunction(NamedTuple):
    """A generated function in a loaded library: its address and work sizes."""

    address: int
    sizes: FunctionSizes


def load_group(
    group: FunctionGroup, status: Callable[[str], None] | None = None
) -> tuple[dict[str, LoadedFunction], float | None]:
    """The functions of ``group``, compiled on first use (cached), by role.

    Returns:
        The functions and the seconds spent generating and compiling them (``None``: cached).

    Raises:
        CompileError: Compiling or loading failed.
    """
    from .cache import load_libraries

    (library,), seconds = load_libraries([group_request(group)], status=status)
    return group_functions(group, library), seconds


def group_request(group: FunctionGroup) -> Any:
    """The :class:`~pinadapt.codegen.cache.Request` of ``group``'s library."""
    from .cache import Request
    from .compiler import CompileError

    def source() -> str:
        functions = list(group.make())
        names = tuple(str(f.name()) for f in functions)
        expected = tuple(f"pinadapt_{role}" for role in group.roles)
        if names != expected:
            raise CompileError(f"the generated functions {names} are not {expected}")
        return c_source(functions, stem=f"pinadapt_{group.kind}")

    key = repr(("functions", CODE_VERSION, group.kind, group.key, group.roles))
    return Request(group.kind, key, source, group.what)


def group_functions(group: FunctionGroup, library: Any) -> dict[str, LoadedFunction]:
    """The addresses and work sizes of ``group``'s functions in its loaded ``library``."""
    import ctypes

    from .compiler import CompileError

    out: dict[str, LoadedFunction] = {}
    long = ctypes.c_longlong
    for role in group.roles:
        name = f"pinadapt_{role}"
        try:
            function, work = getattr(library, name), getattr(library, f"{name}_work")
        except AttributeError:
            raise CompileError(f"the library of {group.kind} has no {name}") from None
        sizes = [long(0) for _ in range(4)]
        work.restype = ctypes.c_int
        work(*(ctypes.byref(s) for s in sizes))
        address = ctypes.cast(function, ctypes.c_void_p).value
        assert address is not None
        out[role] = LoadedFunction(address, FunctionSizes(*(int(s.value) for s in sizes)))
    return out


_DIGESTS: dict[tuple[tuple[str, int, int, int], ...], str] = {}


def sources_digest(classes: Sequence[type], files: Sequence[Path] = ()) -> str:
    """SHA-256 of the pinadapt source files of ``classes`` (their MROs) and ``files``.

    Remembered per file stamp (:func:`.cache.file_stamp`) in this process. Part of a
    library's key, so that an edited component compiles anew.
    """
    found = {str(file) for file in files}
    for cls in classes:
        found.update(_class_files(cls))
    stamp = tuple((file, *file_stamp(file)) for file in sorted(found))
    if stamp not in _DIGESTS:
        digest = hashlib.sha256()
        for file in sorted(found):
            digest.update(Path(file).read_bytes())
        _DIGESTS[stamp] = digest.hexdigest()[:32]
    return _DIGESTS[stamp]


@functools.cache
def _class_files(cls: type) -> frozenset[str]:
    """The pinadapt source files of ``cls`` and its bases (a class's file does not move)."""
    found = set()
    for klass in cls.__mro__:
        try:
            path = inspect.getsourcefile(klass) if klass.__module__ != "builtins" else None
        except TypeError:
            path = None
        if path and "pinadapt" in path:
            found.add(path)
    return frozenset(found)
