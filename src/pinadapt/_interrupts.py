"""Ctrl-C that third-party code cannot swallow.

Some libraries import their optional dependencies inside ``try: ... except BaseException:``
(trimesh, which yourdfpy imports, does so about 140 times), so a ``KeyboardInterrupt`` raised
while they import is caught and forgotten: the program carries on as if Ctrl-C had never been
pressed. Two remedies:

- :func:`deferred_sigint` holds SIGINT while such an import runs and delivers it to the
  handler that was in place as soon as the block ends;
- :func:`watch_sigint` (used by the command line) records every SIGINT, so a caller can tell
  that one arrived even if some code swallowed the ``KeyboardInterrupt`` it raised.

SIGTERM (``kill``, a service manager) ends Python at once by default: no ``finally`` block and
no ``atexit`` handler runs, so a child process such as the meshcat server outlives it.
:func:`sigterm_exits` turns it into :class:`SystemExit` for the commands that own one.
"""

from __future__ import annotations

import contextlib
import importlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType, ModuleType
from typing import Any

#: SIGINTs received while :func:`watch_sigint` was active (reset when it starts).
_received = 0


def _replaceable(signum: int) -> Any:
    """The handler of ``signum`` if this thread may replace it and it is not ignored, else None."""
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = signal.getsignal(signum)
    return None if previous is signal.SIG_IGN else previous


@contextlib.contextmanager
def deferred_sigint() -> Iterator[None]:
    """Hold SIGINT during the block; deliver it to the previous handler when the block ends.

    Outside the main thread (where Python cannot set handlers), or when SIGINT is ignored,
    the block runs unchanged.
    """
    previous = _replaceable(signal.SIGINT)
    if previous is None:
        yield
        return
    held: list[FrameType | None] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        held.append(frame)

    signal.signal(signal.SIGINT, hold)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if held:
            if callable(previous):
                previous(signal.SIGINT, held[-1])  # the default raises KeyboardInterrupt
            else:  # SIG_DFL: terminate as the signal would have
                signal.raise_signal(signal.SIGINT)


def import_deferred(name: str) -> ModuleType:
    """``importlib.import_module(name)`` with SIGINT held until the import is complete."""
    with deferred_sigint():
        return importlib.import_module(name)


def _record(signum: int, frame: FrameType | None) -> Any:
    global _received
    _received += 1
    raise KeyboardInterrupt


@contextlib.contextmanager
def watch_sigint() -> Iterator[None]:
    """Make SIGINT raise ``KeyboardInterrupt`` (also when it was ignored) and count it.

    Use :func:`interrupted` inside the block to learn whether one arrived.
    """
    global _received
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received = 0
    previous = signal.signal(signal.SIGINT, _record)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def interrupted() -> bool:
    """Whether a SIGINT arrived since :func:`watch_sigint` started."""
    return _received > 0


def check_interrupt() -> None:
    """Raise ``KeyboardInterrupt`` if a SIGINT arrived that some code swallowed."""
    if interrupted():
        raise KeyboardInterrupt


@contextlib.contextmanager
def sigterm_exits() -> Iterator[None]:
    """Make SIGTERM raise ``SystemExit(143)`` during the block, so that clean-ups run.

    ``finally`` blocks, ``with`` exits and ``atexit`` handlers (which stop the meshcat server)
    then run as on any other exit; 143 = 128 + SIGTERM, the status a shell reports. Outside
    the main thread, or when SIGTERM is ignored, the block runs unchanged.
    """
    previous = _replaceable(signal.SIGTERM)
    if previous is None:
        yield
        return

    def exit_(signum: int, frame: FrameType | None) -> Any:
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, exit_)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def default_sigterm() -> Iterator[None]:
    """SIGTERM's default action during the block (a process forked in it ends on SIGTERM).

    A fork copies this process's Python handlers, which run in the child until it sets its
    own: under :func:`sigterm_exits` a SIGTERM there raises ``SystemExit`` into the child's copy
    of this process's stack, and the copy goes on running its code. Outside the main thread,
    or when SIGTERM is ignored, the block runs unchanged.
    """
    previous = _replaceable(signal.SIGTERM)
    if previous is None:
        yield
        return
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
