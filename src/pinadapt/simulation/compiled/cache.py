"""Generated C: compiled with the system C compiler once, cached per structure, loaded by ctypes.

Artefacts live in ``PINADAPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/pinadapt``, else
``~/.cache/pinadapt``, one shared library per key (the components' structure, the row layout
and the compiler command). Two processes may compile the same key at once: each compiles into
its own temporary file and renames it into place (atomic), so a reader sees a complete file.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ...exceptions import PinadaptError
from .build import Layout, Parts, step_function

#: Compiler flags (``CC`` chooses the compiler, default ``cc``).
CFLAGS = ("-O2", "-fPIC", "-shared")
#: Tried first, in this order, each falling back to the next set when the compiler refuses
#: it: code for this processor (AVX, FMA: about a third faster on the Panda; the cache key
#: then includes the processor, :func:`machine`, so that a cache folder shared between
#: machines never hands one another's code), and GCC's global CSE and partial-redundancy
#: passes off (CasADi's code is common-subexpression-free already: half the compile time of
#: a large arm, the same speed).
NATIVE = ("-march=native",)
LEAN = ("-fno-gcse", "-fno-tree-pre")

_DRIVER = r"""
#include <string.h>
#include <math.h>

/* The loop around the generated step: `count` steps from step index k0. Every step's row
   goes to `row` (its squared errors, before or after step `event_k`, and its peak torques to
   `acc` = [sum e^2 before (NV), after (NV), max |tau| (NV), steps before, steps after]); the
   rows of steps k % every == 0 and of the last step are copied to `log`, row ceil(k/every).
   Stops at the first torque or state beyond the divergence limit (NaN included), as the
   Python loop: 1 = this step's torque (not counted), 2 = the state after the step. */
CASADI_SYMBOL_EXPORT long long pinadapt_layout(long long i) {
  const long long sizes[4] = {NX, NROW, NP, TAU};
  return (i >= 0 && i < 4) ? sizes[i] : -1;
}

CASADI_SYMBOL_EXPORT int pinadapt_run(casadi_real* x, const casadi_real* P, long long k0,
                                      long long count, long long last, casadi_real limit_sq,
                                      long long every, long long event_k, casadi_real* log,
                                      casadi_real* row, casadi_real* acc, long long* done) {
  const casadi_real* arg[SZ_ARG];
  casadi_real* res[SZ_RES];
  casadi_int iw[SZ_IW > 0 ? SZ_IW : 1];
  casadi_real w[SZ_W > 0 ? SZ_W : 1];
  casadi_real xn[NX];
  casadi_real k;
  long long i, j;
  for (i = 0; i < count; ++i) {
    long long step = k0 + i;
    casadi_real sum = 0;
    casadi_real* sq = acc + (step < event_k ? 0 : NV);
    k = (casadi_real)step;
    arg[0] = x; arg[1] = &k; arg[2] = P;
    res[0] = xn; res[1] = row;
    if (pinadapt_step(arg, res, iw, w, 0)) { *done = i; return -1; }
    for (j = 0; j < NV; ++j) sum += row[TAU + j] * row[TAU + j];
    if (!(sum < limit_sq)) { *done = i; return 1; }
    for (j = 0; j < NV; ++j) {
      casadi_real a = fabs(row[TAU + j]);
      sq[j] += row[ERR + j] * row[ERR + j];
      if (!(a <= acc[2 * NV + j])) acc[2 * NV + j] = a;
    }
    acc[3 * NV + (step < event_k ? 0 : 1)] += 1;
    if (step % every == 0 || step == last)
      memcpy(log + ((step + every - 1) / every) * NROW, row, sizeof(casadi_real) * NROW);
    if (step == last) { *done = i + 1; return 0; }
    memcpy(x, xn, sizeof(casadi_real) * NX);
    sum = 0;
    for (j = 0; j < NX; ++j) sum += xn[j] * xn[j];
    if (!(sum < limit_sq)) { *done = i + 1; return 2; }
  }
  *done = count;
  return 0;
}
"""


class CompileError(PinadaptError):
    """The loop could not be compiled or loaded."""


class CompilerMissingError(CompileError):
    """No working C compiler."""


def cache_dir() -> Path:
    """Where compiled loops are kept."""
    override = os.environ.get("PINADAPT_CACHE_DIR")
    if override:
        return Path(override)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pinadapt"


def compiler() -> list[str]:
    """The C compiler command (``CC``, default ``cc``).

    Raises:
        CompilerMissingError: It is not found.
    """
    command = shlex.split(os.environ.get("CC", "") or "cc")
    if not command or _which(command[0], os.environ.get("PATH", "")) is None:
        raise CompilerMissingError(
            f"no C compiler: '{command[0] if command else ''}' (from CC) was not found"
            if os.environ.get("CC")
            else "no C compiler: 'cc' was not found (install gcc, or set CC)"
        )
    return command


@functools.lru_cache(maxsize=16)
def _which(name: str, path: str) -> str | None:
    """``shutil.which`` remembered per name and ``PATH`` (it walks ``PATH`` on every call)."""
    return shutil.which(name, path=path or None)


@functools.lru_cache(maxsize=1)
def machine() -> str:
    """The processor the native code is for: its model and instruction-set flags."""
    import platform

    text = f"{platform.machine()} {platform.processor()}"
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as info:
            for line in info:
                if line.startswith(("model name", "flags", "Features", "CPU part")):
                    text += line
                if line.strip() == "":  # the first processor is enough
                    break
    except OSError:
        pass
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class Library:
    """A loaded compiled loop."""

    def __init__(self, path: Path, layout: Layout) -> None:
        lib = ctypes.CDLL(str(path))
        self.layout, self.path = layout, path
        lib.pinadapt_layout.restype = ctypes.c_longlong
        lib.pinadapt_layout.argtypes = [ctypes.c_longlong]
        expected = (layout.nx, layout.nrow, layout.n_values, layout.column("tau").start)
        found = tuple(int(lib.pinadapt_layout(i)) for i in range(4))
        if found != expected:
            raise CompileError(f"the cached loop {path} does not match (layout {found})")
        double_p = ctypes.POINTER(ctypes.c_double)
        long = ctypes.c_longlong
        run = lib.pinadapt_run
        run.restype = ctypes.c_int
        run.argtypes = [double_p, double_p, long, long, long, ctypes.c_double, long, long]
        run.argtypes += [double_p, double_p, double_p, ctypes.POINTER(long)]
        self._run, self._lib = run, lib
        self._done = long(0)

    # mirrors the C entry point pinadapt_run argument for argument
    def run(
        self,
        x: np.ndarray,
        P: np.ndarray,
        k0: int,
        count: int,
        *,
        last: int,
        limit_sq: float,
        every: int,
        event_k: int,
        log: np.ndarray,
        row: np.ndarray,
        acc: np.ndarray,
    ) -> tuple[int, int]:
        """Advance ``x`` in place, fill ``log``'s rows and ``acc``; return ``(status, steps)``.

        ``log`` holds a row for every logged step of the run (C-contiguous, checked here: the
        C loop writes into it), ``row`` one row (the last step's), ``acc`` the statistics
        (``3 nv + 2``); see the driver's comment for the status codes.
        """
        layout = self.layout
        sizes = (layout.nx, layout.n_values, layout.nrow, 3 * layout.nv + 2)
        buffers = zip(("x", "P", "row", "acc"), (x, P, row, acc), sizes, strict=True)
        for name, array, size in buffers:
            if array.dtype != np.float64 or not array.flags.c_contiguous or array.size != size:
                raise CompileError(f"the compiled loop got a wrong {name} buffer")
        shape = ((last + every - 1) // every + 1, layout.nrow)
        if log.dtype != np.float64 or not log.flags.c_contiguous or log.shape != shape:
            raise CompileError("the compiled loop got a wrong log buffer")
        if not 0 <= k0 <= last or count < 0 or every < 1:
            raise CompileError(f"the compiled loop got wrong steps ({k0}, {count}, {every})")
        count = min(count, last + 1 - k0)
        double_p = ctypes.POINTER(ctypes.c_double)
        status = self._run(
            x.ctypes.data_as(double_p),
            P.ctypes.data_as(double_p),
            k0,
            count,
            last,
            limit_sq,
            every,
            event_k,
            log.ctypes.data_as(double_p),
            row.ctypes.data_as(double_p),
            acc.ctypes.data_as(double_p),
            ctypes.byref(self._done),
        )
        return int(status), int(self._done.value)


_LOADED: dict[str, Library] = {}


def load(
    parts: Parts, layout: Layout, *, name: str, status: Callable[[str], None] | None
) -> tuple[Library, float | None]:
    """The compiled loop of ``parts``: from this process, the cache, or compiled now.

    Returns:
        The loaded library and the time spent generating and compiling it [s] (``None``
        when it came from this process or the cache).

    Raises:
        CompilerMissingError: No C compiler.
        PinadaptError: Compilation failed (the compiler's last lines are in the message).
    """
    command = compiler()
    key = parts.digest(layout, (*command, *CFLAGS, *NATIVE, *LEAN, machine()))
    if key in _LOADED:
        return _LOADED[key], None
    folder = cache_dir()
    target = folder / f"loop-{key}.so"
    seconds = None
    if not target.exists():
        start = time.perf_counter()
        _compile(parts, layout, command, target, name=name, status=status)
        seconds = time.perf_counter() - start
    library = Library(target, layout)
    _LOADED[key] = library
    return library, seconds


def _compile(
    parts: Parts,
    layout: Layout,
    command: list[str],
    target: Path,
    *,
    name: str,
    status: Callable[[str], None] | None,
) -> None:
    import casadi as ca

    start = time.perf_counter()
    if status is not None:
        status(f"compiling the closed loop of {name} (first use; cached in {target.parent})...")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CompileError(f"cannot create the cache folder {target.parent}: {error}") from None
    step = step_function(parts, layout)
    generator = ca.CodeGenerator("pinadapt_loop.c", {"with_header": False})
    generator.add(step)
    sizes = {
        "NX": layout.nx,
        "NROW": layout.nrow,
        "NP": layout.n_values,
        "NV": layout.nv,
        "TAU": layout.column("tau").start,
        "ERR": layout.column("e").start,
        "SZ_ARG": step.sz_arg(),
        "SZ_RES": step.sz_res(),
        "SZ_IW": step.sz_iw(),
        "SZ_W": step.sz_w(),
    }
    defines = "".join(f"#define {k} {v}\n" for k, v in sizes.items())
    source = generator.dump() + defines + _DRIVER
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".build-") as scratch:
        c_file = Path(scratch) / "loop.c"
        c_file.write_text(source, encoding="utf-8")
        partial = Path(scratch) / target.name
        for flags in ((*NATIVE, *LEAN, *CFLAGS), (*LEAN, *CFLAGS), CFLAGS):
            try:
                done = subprocess.run(
                    [*command, *flags, "-o", str(partial), str(c_file), "-lm"],
                    capture_output=True,
                    text=True,
                    check=False,
                )
            except OSError as error:
                raise CompilerMissingError(
                    f"cannot run the C compiler {command[0]}: {error}"
                ) from None
            if done.returncode == 0:
                break
        if done.returncode != 0:
            tail = " | ".join(done.stderr.strip().splitlines()[-3:])
            raise CompileError(f"compiling the loop failed ({command[0]}): {tail}")
        os.replace(partial, target)
    if status is not None:
        status(f"compiled in {time.perf_counter() - start:.1f} s")
