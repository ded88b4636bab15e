"""The hand-written engine (``c/*.c``): its source, its scratch, its context and its library."""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..._validation import FloatArray
from .forms import DIGITAL_PARTS, FUNCTIONS, INTS

#: The C files of the engine, in the order they are joined.
ENGINE_FILES = (
    "engine.h", "gradient.c", "composite.c", "bregman.c", "projection.c", "laws.c",
    "controller.c", "digital.c", "api.c",
)  # fmt: skip
#: The engine's loops are vectorised (GCC's -O2 vectorises almost nothing); the generated
#: functions are straight-line code, for which -O2 is as fast.
ENGINE_FLAGS = ("-O3",)


def engine_source(extra: Sequence[str] = ()) -> str:
    """The engine's C: ``linalg.c``, the controller's files, then ``extra`` (e.g. a loop)."""
    from ... import codegen

    parts = [
        "#include <math.h>\n#include <string.h>\n",
        "#ifndef PA_EXPORT\n#define PA_EXPORT\n#endif\n",
        codegen.source(codegen.__file__, "linalg.c"),
        *(codegen.source(__file__, name) for name in ENGINE_FILES),  # c/ of this package
        *extra,
    ]
    return "\n".join(parts)


def work_size(nq: int, n: int, p: int, nz: int) -> int:
    """The engine's scratch for these sizes (``pa_work_bound`` in ``c/engine.h``)."""
    w = n * (p + 1)
    return 12 * p * p + 12 * w + 4 * nz + 24 * (nq + n + p) + 16 * n * n + 512


class _Context(ctypes.Structure):
    _fields_ = [
        ("i", ctypes.c_longlong * len(INTS)),
        ("fn", ctypes.c_void_p * len(FUNCTIONS)),
        ("P", ctypes.c_void_p),
        ("fw", ctypes.c_void_p),
        ("fiw", ctypes.c_void_p),
        ("work", ctypes.c_void_p),
        ("work_size", ctypes.c_longlong),
        ("used", ctypes.c_longlong),
        ("prior", ctypes.c_void_p),
    ]


class Engine:
    """A loaded engine and one context bound to it: integers, functions, values, scratch.

    Args:
        library: The engine's library (``ctypes.CDLL``).
        ints: The integers by name (:data:`INTS`).
        functions: The loaded generated functions by role.
        values: ``P``.
        prior: The leakage's prior (kept alive here; ``None``: none).

    Raises:
        CompileError: The library's layout is not this module's.
    """

    def __init__(
        self,
        library: Any,
        ints: dict[str, int],
        functions: dict[str, Any],
        values: FloatArray,
        prior: FloatArray | None = None,
    ) -> None:
        from ...codegen import CompileError

        layout = library.pinadapt_layout
        layout.restype = ctypes.c_longlong
        layout.argtypes = [ctypes.c_int]
        expected = (ctypes.sizeof(_Context), len(INTS), len(FUNCTIONS), len(DIGITAL_PARTS))
        found = tuple(int(layout(i)) for i in range(4))
        if found != expected:
            raise CompileError(f"the engine's layout {found} is not {expected}")
        self.library = library
        self.P = np.ascontiguousarray(values, dtype=float)
        ints = {**ints, "NVALUES": self.P.size}
        fw = max((f.sizes.w for f in functions.values()), default=0)
        fiw = max((f.sizes.iw for f in functions.values()), default=0)
        if any(f.sizes.arg > 10 or f.sizes.res > 8 for f in functions.values()):
            raise CompileError("a generated function takes more arguments than the engine passes")
        self.fw, self.fiw = np.zeros(max(1, fw)), np.zeros(max(1, fiw), dtype=np.int64)
        size = work_size(ints["NQ"], ints["NV"], ints["NP"], ints["NZ"])
        self.work = np.zeros(size)
        self.prior = None if prior is None else np.ascontiguousarray(prior, dtype=float)
        ctx = _Context()
        for k, name in enumerate(INTS):
            ctx.i[k] = int(ints[name])
        for k, role in enumerate(FUNCTIONS):
            ctx.fn[k] = functions[role].address if role in functions else None
        ctx.P, ctx.fw, ctx.fiw = self.P.ctypes.data, self.fw.ctypes.data, self.fiw.ctypes.data
        ctx.work, ctx.work_size, ctx.used = self.work.ctypes.data, size, 0
        ctx.prior = None if self.prior is None else self.prior.ctypes.data
        self.ctx = ctx
        self.ints = ints

    def point_prior_at(self, array: FloatArray) -> None:
        """Keep the leakage's prior in ``array`` (the deployable controller's memory)."""
        self.ctx.prior = array.ctypes.data


def engine_request(extra: Sequence[str] = (), *, kind: str = "controller") -> Any:
    """The :class:`~pinadapt.codegen.cache.Request` of the engine (with ``extra`` C)."""
    import hashlib

    from ...codegen.cache import Request
    from ...codegen.functions import CODE_VERSION

    source = engine_source(extra)
    key = repr(("engine", CODE_VERSION, hashlib.sha256(source.encode()).hexdigest()))
    return Request(kind, key, lambda: source, f"the {kind} engine", ENGINE_FLAGS)


def load_engine(
    extra: Sequence[str] = (),
    *,
    kind: str = "controller",
    status: Callable[[str], None] | None = None,
) -> tuple[Any, float | None]:
    """The engine's library (with ``extra`` C appended), compiled on first use (cached).

    Returns:
        The library and the seconds spent compiling it (``None``: cached).
    """
    from ...codegen.cache import load_libraries

    (library,), seconds = load_libraries([engine_request(extra, kind=kind)], status=status)
    return library, seconds


def load_parts(
    groups: Sequence[Any], engine: Any, status: Callable[[str], None] | None = None
) -> tuple[dict[str, Any], Any, float | None]:
    """The generated functions of ``groups`` and the ``engine`` request's library.

    What is missing is compiled together (in parallel).

    Returns:
        The functions by role, the engine's library and the seconds spent compiling (``None``:
        all cached).
    """
    from ...codegen.cache import load_libraries
    from ...codegen.functions import group_functions, group_request

    libraries, seconds = load_libraries(
        [*(group_request(g) for g in groups), engine], status=status
    )
    functions: dict[str, Any] = {}
    for group, library in zip(groups, libraries, strict=False):
        functions.update(group_functions(group, library))
    return functions, libraries[-1], seconds
