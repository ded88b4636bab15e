"""Run the benchmark suite, each benchmark in its own process, then render the README's tables.

    python benchmarks/all.py [--quick] [NAME ...]    # default: every benchmark of SUITE

Each benchmark writes ``benchmarks/results/<name>.json``; ``readme.py`` then renders them into
``benchmarks/README.md``. A benchmark that fails is reported and the others go on (exit code 1).
Not in the suite: ``mutation.py`` (hours per module) and ``designs.py`` (it rewrites the
designs shipped in ``src/``).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SUITE = (
    "steps",
    "loop",
    "digital",
    "scaling",
    "memory",
    "compiled",
    "fast",
    "replay",
    "reference",
    "hardware_loop",
    "matrix",
    "laws",
    "composite_kappa",
    "bregman",
    "excitation",
    "sweep",
    "identification",
    "mujoco_plant",
    "plant",
)


def main(argv: list[str]) -> int:
    quick = ["--quick"] if "--quick" in argv else []
    names = [a for a in argv if a != "--quick"] or [
        n for n in SUITE if (HERE / f"{n}.py").is_file()
    ]
    unknown = [n for n in names if not (HERE / f"{n}.py").is_file()]
    if unknown:
        print(f"no benchmark {', '.join(unknown)}; the suite: {', '.join(SUITE)}")
        return 2
    failed, start = [], time.perf_counter()
    for name in names:
        tic = time.perf_counter()
        print(f"== {name}", flush=True)
        done = subprocess.run([sys.executable, str(HERE / f"{name}.py"), *quick], check=False)
        print(f"== {name}: {time.perf_counter() - tic:.0f} s, exit {done.returncode}", flush=True)
        if done.returncode != 0:
            failed.append(name)
    subprocess.run([sys.executable, str(HERE / "readme.py")], check=False)
    print(f"suite: {time.perf_counter() - start:.0f} s; failed: {', '.join(failed) or 'none'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
