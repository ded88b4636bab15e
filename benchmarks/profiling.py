"""Where a closed loop's time goes: pyinstrument (and cProfile for C-level calls) of one run.

Not a benchmark (it stores no numbers): a tool for finding what to optimise.

    python benchmarks/profiling.py panda [--seconds 4]   # lesson, pin2r, planar_2r, ur5, panda
    python benchmarks/profiling.py replay                 # the whole `pinadapt replay` process

Needs pyinstrument (in the ``dev`` extra) for the tree; cProfile alone without it.
"""

from __future__ import annotations

import cProfile
import io
import os
import pstats
import subprocess
import sys
import tempfile
from pathlib import Path

from _setups import ARMS, arm, lesson_setup, pin2r_setup

SETUPS = {"lesson": lesson_setup, "pin2r": pin2r_setup, **{a: (lambda a=a: arm(a)) for a in ARMS}}


def profile_replay() -> None:
    with tempfile.TemporaryDirectory(prefix="pinadapt-profile-") as tmp:
        report = Path(tmp) / "profile.txt"
        command = [sys.executable, "-m", "pyinstrument", "-i", "0.0005", "-r", "text"]
        command += ["-o", str(report), "-m", "pinadapt", "replay", "--out", "out", "--quiet"]
        subprocess.run(command, cwd=tmp, check=True, env={**os.environ, "MPLBACKEND": "Agg"})
        print(report.read_text(encoding="utf-8"))


def profile_loop(name: str, seconds: float) -> None:
    setup = SETUPS[name]()
    setup.run(0.05)
    try:
        from pyinstrument import Profiler
    except ImportError:
        print("pyinstrument is not installed (pip install -e '.[dev]'): cProfile only")
    else:
        profiler = Profiler(interval=0.0001)
        profiler.start()
        setup.run(seconds)
        profiler.stop()
        # The flat view first: rendering the tree processes the session's frames in place.
        flat = profiler.output_text(unicode=True, flat=True, time="percent_of_total")
        print(profiler.output_text(unicode=True, time="percent_of_total"))
        print("flat self time ('[self] file' sums a file's own lines):\n", flat)
    stats, cp = io.StringIO(), cProfile.Profile()
    cp.enable()
    setup.run(seconds)
    cp.disable()
    pstats.Stats(cp, stream=stats).sort_stats("tottime").print_stats(25)
    print("cProfile (tottime; its overhead inflates Python frames):\n", stats.getvalue())


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in (*SETUPS, "replay"):
        print(f"usage: profiling.py {{{','.join((*SETUPS, 'replay'))}}} [--seconds S]")
        return 2
    if argv[0] == "replay":
        profile_replay()
    else:
        seconds = float(argv[argv.index("--seconds") + 1]) if "--seconds" in argv else 4.0
        profile_loop(argv[0], seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
