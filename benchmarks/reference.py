"""Against the lesson's reference programs (Chapter 25, Lesson 1): whole process, simulation, C++.

The lesson's programs are not part of this repository: set ``LESSON_DIR`` to a folder holding
``Chapter25_Lesson1.py`` (and ``Chapter25_Lesson1.cpp`` for the C++ case), or holding the
lesson's ``extract.sh``, which then extracts them into a temporary folder. Without it every
case is ``n/a``. Cases:

- ``process``: ``python -m pinadapt replay --out TMP --quiet`` (simulation, ``results.csv``,
  two plots, ``summary.json``) against ``python Chapter25_Lesson1.py`` in a fresh copy of its
  folder (simulation, its CSV, its two plots), both with ``MPLBACKEND=Agg``, interpreter
  start-up and imports included; one warm-up each, then alternated; ``ratio`` is the median of
  the per-pair ratios lesson / ours (CPU: the children's user + system time).
- ``simulation``: the lesson module's ``simulate()`` (imported from its folder) against our
  ``simulate()`` on the θ-space setup and on the 2R through Pinocchio, alternated in one
  process, with the default backend (compiled where a C compiler exists: the targets) and
  with the Python loop (``*_python_*`` keys: the fallback, reported); ``max_abs_diff`` compares
  our θ-space log with the lesson's array (the same arithmetic: about 1e-14).
- ``cpp``: the lesson's C++ program compiled once with ``g++ -std=c++17 -O2``, its whole run
  as a subprocess (simulation and CSV), against our θ-space simulation alone (both backends).

Three rounds (``--quick``: one; five for the C++ program).

    LESSON_DIR=DIR python benchmarks/reference.py [--quick] [process simulation cpp]
"""

from __future__ import annotations

import atexit
import functools
import importlib.util
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from _harness import NotAvailable, Target, main, run_process, table, timed
from _setups import lesson_setup, pin2r_setup

#: Our backends in the simulation case, and the suffix of their keys: the default (what
#: ``simulate()`` runs: compiled where a C compiler exists), then the Python loop.
BACKENDS = {"auto": "", "python": "_python"}
PROGRAM = "Chapter25_Lesson1.py"
CPP = "Chapter25_Lesson1.cpp"
TARGETS = (
    Target(
        "`pinadapt replay` whole process vs the lesson's Python program",
        "process.ratio",
        ">=",
        3.0,
        "× faster",
    ),
    Target(
        "θ-space simulation (default backend) vs the lesson's `simulate()`",
        "simulation.theta_ratio",
        ">=",
        8.0,
        "× faster",
    ),
    Target(
        "2R through Pinocchio simulation (default backend) vs the lesson's `simulate()`",
        "simulation.pin2r_ratio",
        ">=",
        3.0,
        "× faster",
    ),
    Target(
        "θ-space simulation (default backend) vs the lesson's C++ whole run",
        "cpp.ours_over_cpp",
        "<=",
        5.0,
        "× slower",
    ),
)


@functools.cache
def lesson_folder() -> Path:
    """The folder of the lesson's programs (``LESSON_DIR``, extracted if need be)."""
    given = os.environ.get("LESSON_DIR")
    if not given:
        raise NotAvailable("LESSON_DIR is not set (a folder with the lesson's programs)")
    folder = Path(given)
    if (folder / PROGRAM).is_file():
        return folder
    if not (folder / "extract.sh").is_file():
        raise NotAvailable(f"LESSON_DIR has neither {PROGRAM} nor extract.sh")
    target = Path(tempfile.mkdtemp(prefix="pinadapt-lesson-"))
    atexit.register(shutil.rmtree, target, ignore_errors=True)
    done = subprocess.run(
        ["bash", str(folder / "extract.sh"), str(target)],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0 or not (target / PROGRAM).is_file():
        raise NotAvailable(f"extract.sh failed: {done.stderr.strip()[-200:]}")
    return target


def _once(command: list[str], copy: Path | None = None) -> tuple[float, float]:
    with tempfile.TemporaryDirectory(prefix="pinadapt-ref-") as tmp:
        if copy is not None:
            shutil.copy(copy, Path(tmp) / copy.name)
        wall, cpu, done = run_process(command, Path(tmp))
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()[-300:]}")
    return wall, cpu


def _pairs(lesson: list[tuple[float, float]], ours: list[tuple[float, float]]) -> dict:
    """Medians of alternated (wall, CPU) runs and of the per-pair ratios lesson / ours."""
    return {
        "lesson_s": statistics.median(r[0] for r in lesson),
        "lesson_cpu_s": statistics.median(r[1] for r in lesson),
        "ours_s": statistics.median(r[0] for r in ours),
        "ours_cpu_s": statistics.median(r[1] for r in ours),
        "ratio": statistics.median(a[0] / b[0] for a, b in zip(lesson, ours, strict=True)),
        "ratio_cpu": statistics.median(a[1] / b[1] for a, b in zip(lesson, ours, strict=True)),
    }


def process(quick: bool) -> dict[str, Any]:
    program = lesson_folder() / PROGRAM
    lesson = [sys.executable, PROGRAM]
    ours = [sys.executable, "-m", "pinadapt", "replay", "--out", "out", "--quiet"]
    _once(lesson, program), _once(ours)  # warm-up (imports, disk cache)
    runs = [(_once(lesson, program), _once(ours)) for _ in range(1 if quick else 3)]
    return _pairs([r[0] for r in runs], [r[1] for r in runs])


def _load_lesson() -> Any:
    spec = importlib.util.spec_from_file_location("_lesson_program", lesson_folder() / PROGRAM)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def simulation(quick: bool) -> dict[str, Any]:
    lesson, theta, pin2r = _load_lesson(), lesson_setup(), pin2r_setup()
    t_final = float(lesson.T_FINAL)
    lesson.T_FINAL = 0.05  # warm-up of both (and the compiled loops' build)
    lesson.simulate()
    lesson.T_FINAL = t_final
    for backend in BACKENDS:
        theta.run(0.05, backend=backend), pin2r.run(0.05, backend=backend)
    runs: dict[str, list[tuple[float, float]]] = {"lesson": []}
    for _ in range(1 if quick else 3):
        *lesson_run, reference = timed(lesson.simulate)
        runs["lesson"].append(tuple(lesson_run))  # type: ignore[arg-type]
        for setup, key in ((theta, "theta"), (pin2r, "pin2r")):
            for backend, suffix in BACKENDS.items():
                *run, result = timed(lambda s=setup, b=backend: s.run(t_final, backend=b))
                runs.setdefault(key + suffix, []).append(tuple(run))  # type: ignore[arg-type]
                if key == "theta":
                    log = result.table(lyapunov=False)[1]
                    same = log.shape == reference.shape
                    diff = float(np.max(np.abs(log - reference))) if same else None
                    runs.setdefault("diff" + suffix, []).append((diff, 0.0))  # type: ignore[arg-type]
    out: dict[str, Any] = {}
    for key in ("theta", "pin2r"):
        for suffix in BACKENDS.values():
            pairs = _pairs(runs["lesson"], runs[key + suffix])
            out |= {f"{key}{suffix}_{k}": v for k, v in pairs.items()}
    for suffix in BACKENDS.values():
        diffs = [d for d, _ in runs["diff" + suffix]]
        out["max_abs_diff" + suffix] = None if None in diffs else max(diffs)
    return out


def cpp(quick: bool) -> dict[str, Any]:
    source, compiler = lesson_folder() / CPP, shutil.which("g++")
    if compiler is None or not source.is_file():
        raise NotAvailable("no g++" if compiler is None else f"no {CPP} in LESSON_DIR")
    with tempfile.TemporaryDirectory(prefix="pinadapt-cpp-") as tmp:
        binary = Path(tmp) / "lesson"
        subprocess.run(
            [compiler, "-std=c++17", "-O2", "-o", str(binary), str(source)],
            check=True,
            capture_output=True,
        )
        _once([str(binary)])
        whole = statistics.median(_once([str(binary)])[0] for _ in range(5))
    theta, out, rounds = lesson_setup(), {"cpp_whole_s": whole}, 1 if quick else 3
    for backend, suffix in BACKENDS.items():
        theta.run(0.05, backend=backend)
        runs = [timed(lambda b=backend: theta.run(8.0, backend=b))[0] for _ in range(rounds)]
        ours = statistics.median(runs)
        out |= {f"ours{suffix}_s": ours, f"ours{suffix}_over_cpp": ours / whole}
    return out


CASES = {"process": process, "simulation": simulation, "cpp": cpp}


def render(cases: dict[str, Any]) -> str:
    rows = []
    if "process" in cases:
        c = cases["process"]
        rows.append(
            [
                "whole process: `python Chapter25_Lesson1.py` vs `pinadapt replay`",
                c["lesson_s"],
                c["ours_s"],
                c["ratio"],
                f"{c['lesson_cpu_s']:.3g} / {c['ours_cpu_s']:.3g}",
                c["ratio_cpu"],
            ]
        )
    for key, label in (("theta", "θ-space"), ("pin2r", "2R through Pinocchio")):
        for backend, suffix in BACKENDS.items() if "simulation" in cases else ():
            c = cases["simulation"]
            c = {
                k[len(key + suffix) + 1 :]: v
                for k, v in c.items()
                if k.startswith(key + suffix + "_")
            }
            rows.append(
                [
                    f"simulation alone: lesson `simulate()` vs ours ({backend} backend), {label}",
                    c["lesson_s"],
                    c["ours_s"],
                    c["ratio"],
                    f"{c['lesson_cpu_s']:.3g} / {c['ours_cpu_s']:.3g}",
                    c["ratio_cpu"],
                ]
            )
    for backend, suffix in BACKENDS.items() if "cpp" in cases else ():
        c = cases["cpp"]
        rows.append(
            [
                f"the lesson's C++ whole run (-O2) vs our θ-space simulation ({backend} backend)",
                c["cpp_whole_s"],
                c[f"ours{suffix}_s"],
                c["cpp_whole_s"] / c[f"ours{suffix}_s"],
                "",
                "",
            ]
        )
    header = ["comparison", "lesson [s]", "ours [s]", "lesson / ours", "CPU [s] lesson / ours"]
    text = table([*header, "lesson / ours (CPU)"], rows)
    simulated = cases.get("simulation", {})
    found = {b: simulated.get("max_abs_diff" + s) for b, s in BACKENDS.items()}
    if any(diff is not None for diff in found.values()):
        diffs = [f"{'n/a' if d is None else f'{d:.2g}'} ({b})" for b, d in found.items()]
        text += f"\n\nSame work: max |ours − lesson| over the θ-space log = {', '.join(diffs)}."
    return text


if __name__ == "__main__":
    sys.exit(main())
