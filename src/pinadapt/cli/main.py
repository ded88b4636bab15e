"""The ``pinadapt`` command: replay, run, compare, excite, identify, sweep, info, view, export.

Exit codes: 0 success, 1 error (one line on stderr), 2 usage error, 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

from .._interrupts import interrupted, watch_sigint
from ..exceptions import DivergenceError, PinadaptError, SimulationInterrupted
from ..settings import LOG_RATE
from .output import plots_started

__all__ = ["COMMANDS", "LOG_RATE", "build_parser", "main"]

#: The commands' modules, in the order of ``pinadapt --help``. Each has
#: ``add_parser(commands)`` (registering its subcommand and flags) and ``execute(args)``
#: (running it; the exit code). They are imported when the parser is built, after
#: :func:`main` has started the plot worker (:func:`~pinadapt.cli.output.plots_started`).
_COMMAND_MODULES = (
    "replay",
    "run",
    "compare",
    "info",
    "excite",
    "identify",
    "view",
    "sweep",
    "export",
)


class _Commands(Mapping[str, Any]):
    """The commands by name: their modules, each imported when first looked up."""

    def __getitem__(self, name: str) -> Any:
        if name not in _COMMAND_MODULES:
            raise KeyError(name)
        return importlib.import_module(f".{name}", __package__)

    def __iter__(self) -> Iterator[str]:
        return iter(_COMMAND_MODULES)

    def __len__(self) -> int:
        return len(_COMMAND_MODULES)


#: The commands by name (their modules, imported on first use).
COMMANDS: Mapping[str, Any] = _Commands()


class _UsageError(Exception):
    """A command-line usage problem (exit code 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> Any:  # argparse would exit itself
        raise _UsageError(f"{self.prog}: error: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pinadapt``."""
    parser = _Parser(
        prog="pinadapt",
        description="Slotine–Li adaptive control of robot manipulators on Pinocchio.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for command in COMMANDS.values():
        sub_parser = command.add_parser(commands)
        # Also accepted after the command; main() reads it from argv either way.
        sub_parser.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return parser


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    print(f"pinadapt: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    with watch_sigint():  # Ctrl-C always ends the command, even if some library swallowed it
        with plots_started(sys.argv[1:] if argv is None else argv):
            code = _main(argv)
        if code == 0 and interrupted():
            print("pinadapt: interrupted", file=sys.stderr)
            return 130
        return code


def _main(argv: Sequence[str] | None) -> int:
    debug = "--debug" in (sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser()  # imports the commands: Ctrl-C here is an interruption too
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        handler: Callable[[argparse.Namespace], int] = COMMANDS[args.command].execute
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning  # one line, no source excerpt
            code = handler(args)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return code
    except _UsageError as error:
        print(str(error), file=sys.stderr)
        return 2
    except SimulationInterrupted as error:
        print(f"pinadapt: {error}; {_partial_note(error)}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("pinadapt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into `head`, which has read what it wanted
        _silence_stdout()
        return 0
    except DivergenceError as error:
        if debug:
            raise
        print(f"pinadapt: error: {error}; {_partial_note(error)}", file=sys.stderr)
        return 1
    except PinadaptError as error:
        if debug:
            raise
        print(f"pinadapt: error: {error}", file=sys.stderr)
        return 1
    except Exception as error:  # a bug: still one line unless --debug
        if debug:
            raise
        print(
            f"pinadapt: internal error: {type(error).__name__}: {error} (rerun with --debug)",
            file=sys.stderr,
        )
        return 1


def _partial_note(error: DivergenceError | SimulationInterrupted) -> str:
    folder = getattr(error, "output", None)
    if folder is None:
        return "no partial results were written"
    return f"partial results were written in {folder}/"


def _silence_stdout() -> None:
    """Point stdout at the null device, so that Python's final flush does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # not a real file descriptor (e.g. captured in tests)
        pass
    finally:
        os.close(devnull)


def _version() -> str:
    from .. import __version__

    return __version__


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
