"""The ``pinadapt`` command: replay, run, compare, excite, identify, sweep, info, view, export.

Exit codes: 0 success, 1 error (one line on stderr), 2 usage error, 130 interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .._interrupts import interrupted, watch_sigint
from ..exceptions import DivergenceError, PinadaptError, SimulationInterrupted
from ..settings import LOG_RATE
from .compare import _compare
from .compare import add_parser as add_compare_parser
from .excite import _excite
from .excite import add_parser as _add_excite_parser
from .export import _export
from .export import add_parser as _add_export_parser
from .flags import add_setting_flags
from .identify import _identify
from .identify import add_parser as _add_identify_parser
from .info import _info
from .laws import add_law_option
from .replay import _replay
from .run import _run
from .run import add_parser as add_run_parser
from .sweep import _sweep, add_sweep_parser
from .view import _view

__all__ = ["LOG_RATE", "build_parser", "main"]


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

    replay = commands.add_parser(
        "replay",
        help="replay the lesson's 2R payload experiment",
        description="Replay the lesson's two-link payload experiment exactly (θ-space closed "
        "form), or with --physical on robots/planar_2r.urdf through Pinocchio with a physical "
        "0.5 kg payload at the tip.",
    )
    replay.add_argument(
        "--out",
        type=Path,
        help="output folder, replacing an earlier run's files in it (default a new folder "
        "pinadapt-runs/replay/<date-time>, pointed at by pinadapt-runs/replay/latest)",
    )
    replay.add_argument(
        "--physical", action="store_true", help="run on the URDF arm with a physical payload"
    )
    replay.add_argument("--no-payload", action="store_true", help="never change the true arm")
    replay.add_argument("--t-final", type=float, default=8.0, help="duration [s] (default 8)")
    replay.add_argument("--dt", type=float, default=1e-3, help="RK4 step [s] (default 0.001)")
    add_setting_flags(replay, "replay")
    add_law_option(replay)
    _add_common(replay)

    run = add_run_parser(commands)
    _add_common(run)

    compare = add_compare_parser(commands)

    info = commands.add_parser("info", help="describe a robot: joints, links, base parameters")
    info.add_argument("robot", nargs="?", help="URDF path or example name")
    info.add_argument("--list", action="store_true", help="list the example robots")
    add_setting_flags(info, "info")

    excite = _add_excite_parser(commands)
    identify = _add_identify_parser(commands)
    add_setting_flags(identify, "identify")

    view = commands.add_parser("view", help="replay a finished run in meshcat")
    view.add_argument("run_dir", type=Path, help="a folder written by 'replay' or 'run'")
    view.add_argument("--html", type=Path, help="write an offline HTML file instead of serving")
    sweep = add_sweep_parser(commands)
    export = _add_export_parser(commands)
    for sub_parser in (replay, run, compare, info, view, excite, identify, sweep, export):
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


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--html", type=Path, help="also write an offline meshcat HTML animation")
    parser.add_argument("--view", action="store_true", help="show the run in a live meshcat viewer")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, less output")
    parser.add_argument(
        "--window",
        type=float,
        nargs=2,
        action="append",
        metavar=("START", "END"),
        help="RMS and max |e| over [START, END] [s] in summary.json (repeatable; default the "
        "last second)",
    )
    parser.add_argument(
        "--log-error", action="store_true", help="plot the tracking error as |e| on a log scale"
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    with watch_sigint():  # Ctrl-C always ends the command, even if some library swallowed it
        code = _main(argv)
        if code == 0 and interrupted():
            print("pinadapt: interrupted", file=sys.stderr)
            return 130
        return code


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    debug = "--debug" in (sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        handler: Callable[[argparse.Namespace], int] = {
            "replay": _replay,
            "run": _run,
            "compare": _compare,
            "info": _info,
            "view": _view,
            "excite": _excite,
            "identify": _identify,
            "sweep": _sweep,
            "export": _export,
        }[args.command]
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
