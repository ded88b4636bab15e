"""``pinadapt replay`` as a user runs it: the whole process, per backend.

The command ``python -m pinadapt replay --out TMP --quiet`` (imports, simulation,
``results.csv``, two plots, ``summary.json``) with ``--backend python``, ``--backend
compiled`` on an empty cache (cold: the first run compiles the loop) and ``--backend
compiled`` on a warm cache; one warm-up, then 3 rounds alternated (``--quick``: one), medians
of wall and CPU time (the children's user + system). ``sim_s`` is the simulation's own
``wall_time_s`` from ``summary.json``. Cases:

- ``lesson``: ``pinadapt replay`` (the lesson's θ-space experiment);
- ``physical``: ``pinadapt replay --physical`` (the 2R through Pinocchio).

The compiled backend needs casadi and a C compiler (its columns are ``n/a`` without them).

    python benchmarks/replay.py [--quick] [lesson physical]
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

from _harness import Target, main, run_process, table

TARGETS = (
    Target(
        "`replay --physical` whole process, compiled (warm cache) vs Python",
        "physical.warm_ratio",
        ">=",
        2.0,
        "× faster",
    ),
)
BACKENDS = ("python", "cold", "warm")


def replay_once(arguments: list[str], backend: str, cache: Path) -> tuple[float, float, float]:
    """Wall and CPU seconds of one ``pinadapt replay`` process, and its simulation's."""
    with tempfile.TemporaryDirectory(prefix="pinadapt-replay-") as tmp:
        command = [
            sys.executable,
            "-m",
            "pinadapt",
            "replay",
            "--out",
            "out",
            "--quiet",
            *arguments,
            "--backend",
            "python" if backend == "python" else "compiled",
        ]
        env = {"PINADAPT_CACHE_DIR": str(cache), "PINADAPT_BACKEND": ""}
        wall, cpu, done = run_process(command, Path(tmp), env)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()[-300:]}")
        summary = json.loads((Path(tmp) / "out" / "summary.json").read_text(encoding="utf-8"))
    return wall, cpu, summary["wall_time_s"]


def processes(arguments: list[str]) -> Any:
    def measure(quick: bool) -> dict[str, Any]:
        with tempfile.TemporaryDirectory(prefix="pinadapt-cache-") as tmp:
            warm = Path(tmp) / "warm"
            replay_once(arguments, "warm", warm)  # warm-up; fills the warm cache
            runs: dict[str, list[tuple[float, float, float]]] = {b: [] for b in BACKENDS}
            for i in range(1 if quick else 3):  # alternated, so that a load drift hits all
                for backend in BACKENDS:
                    cache = Path(tmp) / f"cold{i}" if backend == "cold" else warm
                    runs[backend].append(replay_once(arguments, backend, cache))
        out: dict[str, Any] = {}
        for backend, samples in runs.items():
            for j, key in enumerate(("s", "cpu_s", "sim_s")):
                out[f"{backend}_{key}"] = statistics.median(s[j] for s in samples)
        out["cold_ratio"] = out["python_s"] / out["cold_s"]
        out["warm_ratio"] = out["python_s"] / out["warm_s"]
        return out

    return measure


CASES = {"lesson": processes([]), "physical": processes(["--physical"])}


def render(cases: dict[str, Any]) -> str:
    labels = {
        "python": "Python backend",
        "cold": "compiled, cold cache",
        "warm": "compiled, warm cache",
    }
    rows = []
    for name, c in cases.items():
        command = "`pinadapt replay" + (" --physical`" if name == "physical" else "`")
        for b in BACKENDS:
            ratio = 1.0 if b == "python" else c[f"{b}_ratio"]
            rows.append([command, labels[b], c[f"{b}_s"], c[f"{b}_cpu_s"], c[f"{b}_sim_s"], ratio])
    header = ["command", "backend", "wall [s]", "CPU [s]", "simulation [s]", "vs Python"]
    return table(header, rows)


if __name__ == "__main__":
    sys.exit(main())
