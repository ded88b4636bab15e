"""The cache of compiled libraries: a private folder, keyed files, and only trusted ones loaded.

Artefacts live in ``PINADAPT_CACHE_DIR``, else ``$XDG_CACHE_HOME/pinadapt``, else
``~/.cache/pinadapt``, one shared library per key. A compiled library is code this process
runs, so

- the folder is created private to the user (mode 0700), and a library is looked for only in
  a folder the user owns that nobody else may write to;
- a library is loaded only if it is a regular file owned by the user and writable by nobody
  else; any other file under its name is rebuilt, never loaded.
"""

from __future__ import annotations

import ctypes
import os
import stat
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from .compiler import CompileError, compile_library, compiler, flags_key

__all__ = ["Request", "cache_dir", "load_libraries", "load_library", "private_folder", "untrusted"]


def file_stamp(path: str) -> tuple[int, int, int]:
    """What tells a file's change without reading it: modification time, change time, size.

    The change time also moves when a copy keeps the modification time (``rsync -t``).
    """
    info = os.stat(path)
    return info.st_mtime_ns, info.st_ctime_ns, info.st_size


def cache_dir() -> Path:
    """Where compiled libraries are kept (not created here)."""
    override = os.environ.get("PINADAPT_CACHE_DIR")
    if override:
        return Path(override)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pinadapt"


def untrusted(info: os.stat_result, *, folder: bool = False) -> str | None:
    """Why a file (or folder) with this ``stat`` must not be trusted, or ``None``.

    Trusted: owned by this user, writable by neither its group nor others, and a regular file
    (a directory for ``folder``).
    """
    kind = stat.S_ISDIR(info.st_mode) if folder else stat.S_ISREG(info.st_mode)
    if not kind:
        return "not a folder" if folder else "not a regular file"
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return f"owned by another user (uid {info.st_uid})"
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return "writable by other users"
    return None


def private_folder(folder: Path) -> Path:
    """``folder``, created with mode 0700 if missing, checked to be the user's alone.

    Raises:
        CompileError: It cannot be created, or another user could write to it.
    """
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        info = folder.stat()
    except OSError as error:
        raise CompileError(f"cannot create the cache folder {folder}: {error}") from None
    reason = untrusted(info, folder=True)
    if reason is not None:
        raise CompileError(
            f"the cache folder {folder} is {reason}: compiled code is not kept there"
            " (set PINADAPT_CACHE_DIR to a folder of your own)"
        )
    return folder


_LOADED: dict[str, ctypes.CDLL] = {}


class Request(NamedTuple):
    """A library to load: what :func:`load_libraries` needs to find or build it.

    Attributes:
        kind: File name prefix (``loop``, ``stage``, ...).
        key: The key of the code (without the compiler flags: they are added here).
        source: Gives the C source when it must be compiled.
        what: What it is, for the first-use message.
        extra: Compiler flags after the standard ones (part of the key).
    """

    kind: str
    key: str
    source: Callable[[], str]
    what: str = ""
    extra: tuple[str, ...] = ()


def load_library(
    kind: str,
    key: str,
    source: Callable[[], str],
    *,
    status: Callable[[str], None] | None = None,
    what: str = "",
    extra: tuple[str, ...] = (),
) -> tuple[ctypes.CDLL, float | None]:
    """The library ``kind-key.so``: from this process, the cache, or compiled now.

    Returns:
        The loaded library and the seconds spent generating and compiling it (``None``
        when it came from this process or the cache).

    Raises:
        CompilerMissingError: No C compiler.
        CompileError: Compilation failed, or the cache folder is not private.
    """
    (loaded,), seconds = load_libraries([Request(kind, key, source, what, extra)], status=status)
    return loaded, seconds


def load_libraries(
    requests: list[Request], *, status: Callable[[str], None] | None = None
) -> tuple[list[ctypes.CDLL], float | None]:
    """The libraries of ``requests``: from this process, the cache, or compiled now.

    The sources of the missing ones are generated one after the other, then compiled at
    once, one compiler per processor.

    Returns:
        The loaded libraries, in order, and the seconds spent generating and compiling them
        (``None`` when nothing was compiled).

    Raises:
        CompilerMissingError: No C compiler.
        CompileError: A compilation failed, or the cache folder is not private.
    """
    import hashlib
    from concurrent.futures import ThreadPoolExecutor

    command = compiler()
    out: list[ctypes.CDLL | None] = []
    missing: list[tuple[int, Path, Request]] = []
    folder: Path | None = None
    for request in requests:
        text = repr((request.key, flags_key(command), request.extra))
        digest = hashlib.sha256(text.encode()).hexdigest()[:24]
        library = _LOADED.get(digest)
        if library is None:
            folder = folder or private_folder(cache_dir())
            target = folder / f"{request.kind}-{digest}.so"
            library = _open_trusted(target)
            if library is None:
                missing.append((len(out), target, request))
            else:
                _LOADED[digest] = library
        out.append(library)
    if not missing:
        return out, None  # type: ignore[return-value]
    start = time.perf_counter()
    assert folder is not None
    jobs = []
    for index, target, request in missing:
        if status is not None and request.what:
            status(f"compiling {request.what} (first use; cached in {folder})...")
        jobs.append((index, target, request, request.source()))
    workers = max(1, min(len(jobs), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [
            pool.submit(compile_library, text, target, command, extra=request.extra)
            for _, target, request, text in jobs
        ]
        for future in futures:
            future.result()
    for index, target, _, _ in jobs:
        library = _open_trusted(target)
        if library is None:
            raise CompileError(f"the library just compiled, {target}, cannot be loaded")
        _LOADED[target.stem.partition("-")[2]] = library
        out[index] = library
    seconds = time.perf_counter() - start
    if status is not None and any(request.what for _, _, request, _ in jobs):
        status(f"compiled in {seconds:.1f} s")
    return out, seconds  # type: ignore[return-value]


def _open_trusted(target: Path) -> ctypes.CDLL | None:
    """The library at ``target`` if it exists and is trusted (:func:`untrusted`), else ``None``.

    The folder it is in was checked to be the user's alone (:func:`private_folder`), so the
    file checked is the file loaded: nobody else can replace it in between.
    """
    try:
        fd = os.open(target, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        if untrusted(os.fstat(fd)) is not None:
            return None
    finally:
        os.close(fd)
    try:
        return ctypes.CDLL(str(target))
    except OSError:
        return None  # a truncated or foreign file: rebuilt
