"""The system C compiler: found, asked for the fastest flags it accepts, run into a cache.

``CC`` chooses the compiler (default ``cc``). Each source is compiled into a temporary file in
the target's folder and renamed into place (atomic), so that two processes compiling the same
key at once each finish and a reader only ever sees a complete library.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..exceptions import PinadaptError

__all__ = [
    "CFLAGS",
    "LEAN",
    "NATIVE",
    "CompileError",
    "CompilerMissingError",
    "compile_library",
    "compiler",
    "flags_key",
    "machine",
]

#: Compiler flags (``CC`` chooses the compiler, default ``cc``).
CFLAGS = ("-O2", "-fPIC", "-shared", "-std=c99")
#: Tried first, in this order, each falling back to the next set when the compiler refuses
#: it: code for this processor (AVX, FMA: about a third faster on the Panda; the cache key
#: then includes the processor, :func:`machine`, so that a cache folder shared between
#: machines never hands one another's code), and GCC's global CSE and partial-redundancy
#: passes off (CasADi's code is common-subexpression-free already: half the compile time of
#: a large arm, the same speed).
NATIVE = ("-march=native",)
LEAN = ("-fno-gcse", "-fno-tree-pre")


class CompileError(PinadaptError):
    """Generated code could not be compiled or loaded."""


class CompilerMissingError(CompileError):
    """No working C compiler."""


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


def flags_key(command: list[str]) -> tuple[str, ...]:
    """What the compiled code depends on besides its source: compiler, flags, processor."""
    return (*command, *CFLAGS, *NATIVE, *LEAN, machine())


def compile_library(
    source: str, target: Path, command: list[str], *, extra: tuple[str, ...] = ()
) -> None:
    """Compile C ``source`` into the shared library ``target`` (atomically).

    Tries the native flags, then without them, then the plain :data:`CFLAGS`.

    Raises:
        CompilerMissingError: The compiler cannot be run.
        CompileError: Every set of flags failed (the compiler's last lines are in the message).
    """
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".build-") as scratch:
        c_file = Path(scratch) / "source.c"
        c_file.write_text(source, encoding="utf-8")
        partial = Path(scratch) / target.name
        done = None
        for flags in ((*NATIVE, *LEAN, *CFLAGS), (*LEAN, *CFLAGS), CFLAGS):
            try:
                done = subprocess.run(
                    [*command, *flags, *extra, "-o", str(partial), str(c_file), "-lm"],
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
        assert done is not None
        if done.returncode != 0:
            tail = " | ".join(done.stderr.strip().splitlines()[-3:])
            raise CompileError(f"compiling generated code failed ({command[0]}): {tail}")
        os.chmod(partial, 0o700)
        os.replace(partial, target)
