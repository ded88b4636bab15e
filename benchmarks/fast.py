"""Fast everywhere: every law and loop compiled, the deployable step in C, a plain install fast.

Cases:

- ``runs``: simulated seconds per wall second (real-time factor) of the compiled loop, each
  run as ``pinadapt run`` does with its defaults (``run_scenario``: the designed motion, V
  logged), compiled beforehand (the compile is timed apart): the 2R through Pinocchio (8 s,
  gradient), the Panda with the gradient law (10 s),
  the composite law (10 s), bregman adapting the payload (10 s), and the sampled loop
  (1 kHz, 1e-4 rad noise, a 50 Hz filter, the URDF's torque limits; 10 s), each with a
  1 kg payload, the fastest of :data:`REPEATS` timed runs; and ``replay --physical --law
  composite`` compiled against the Python loop.
- ``digital``: the Panda's deployable step at 1 kHz with a 50 Hz filter,
  ``DigitalController(backend="compiled").step`` from Python, and the exported C's
  ``pinadapt_step`` timed inside C (10⁴ calls built with ``cc -O2``; the best of 7 runs).
- ``process``: whole processes: ``pinadapt replay`` warm and ``pinadapt run panda`` cold (an
  empty cache: the compile included). Against the lesson's own program: ``reference.py``.

    python benchmarks/fast.py [--quick] [runs digital process]
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
from _harness import ROOT, NotAvailable, Target, main, per_call_us, run_process, table
from _setups import fresh_cache

TARGETS = (
    Target("Panda, composite, 10 s", "runs.panda_composite_rt", ">=", 20.0, "× real time"),
    Target("Panda, bregman payload", "runs.panda_bregman_rt", ">=", 20.0, "× real time"),
    Target("Panda, sampled loop", "runs.panda_sampled_rt", ">=", 50.0, "× real time"),
    Target(
        "replay --physical composite: Python / compiled", "runs.replay_speedup", ">=", 20.0, "×"
    ),
    Target("Panda compiled DigitalController.step (Python)", "digital.python_us", "<=", 10.0, "µs"),
    Target("Panda pinadapt_step inside C", "digital.c_us", "<=", 3.0, "µs"),
    Target("pinadapt replay, whole process, warm", "process.replay_s", "<=", 3.0, "s"),
    Target("pinadapt run panda, cold (compile included)", "process.cold_run_s", "<=", 15.0, "s"),
)
PAYLOAD = {"payload_mass": 1.0}
#: The runs: label → (settings, simulated seconds).
RUNS: dict[str, tuple[dict[str, Any], float]] = {
    "pin2r": ({"robot": "planar_2r", **PAYLOAD, "payload_mass": 0.5}, 8.0),
    "panda_gradient": ({"robot": "panda", **PAYLOAD}, 10.0),
    "panda_composite": ({"robot": "panda", "law": "composite", **PAYLOAD}, 10.0),
    "panda_bregman": ({"robot": "panda", "law": "bregman", "adapt": "payload", **PAYLOAD}, 10.0),
    "panda_sampled": (
        {
            "robot": "panda",
            "control_rate": 1000.0,
            "position_noise": 1e-4,
            "velocity_filter": 50.0,
            "torque_limits": "urdf",
            **PAYLOAD,
        },
        10.0,
    ),
}


#: Timed runs of each scenario after the one that compiles: the fastest is reported (what the
#: code costs; a VM's speed drifts by up to 2 x between runs a minute apart).
REPEATS = 3


def _scenario(settings: dict[str, Any], t_final: float, repeats: int) -> Any:
    """The summaries of one compiled scenario: the compiling run, and the fastest timed one."""
    from pinadapt.scenario import run_scenario

    full = {**settings, "t_final": t_final, "backend": "compiled"}
    first = run_scenario(full)
    if first.status != "ok" or first.result is None:
        raise RuntimeError(f"{settings}: {first.status}: {first.message}")
    summaries = []
    for _ in range(repeats):
        timed = run_scenario(full)
        assert timed.result is not None
        summaries.append(timed.result.summary)
    return first.result.summary, min(summaries, key=lambda summary: summary.wall_time_s)


def runs(quick: bool) -> dict[str, Any]:
    """Real-time factors of the compiled loop, and the physical replay's speed-up."""
    out: dict[str, Any] = {}
    with fresh_cache():  # each run's first use compiles what it needs: timed, and its size
        folder = Path(os.environ["PINADAPT_CACHE_DIR"])
        for label, (settings, t_final) in RUNS.items():
            t_final = min(t_final, 3.0) if quick else t_final
            before = _size_mb(folder)
            first, summary = _scenario(settings, t_final, 1 if quick else REPEATS)
            out[f"{label}_rt"] = t_final / summary.wall_time_s
            out[f"{label}_compile_s"] = first.compile_time_s
            out[f"{label}_cache_mb"] = _size_mb(folder) - before
    out.update(_replay_speedup(quick))
    return out


def _size_mb(folder: Path) -> float:
    """The size of the files below ``folder`` [MB]."""
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file()) / 1e6


def _replay_speedup(quick: bool) -> dict[str, Any]:
    """``replay --physical --law composite``: the Python loop's wall time over the compiled."""
    from pinadapt.lesson.experiment import physical_lesson_experiment

    t_final = 2.0 if quick else 8.0
    setup = physical_lesson_experiment(t_final=t_final, law="composite")
    setup.run(backend="compiled")
    compiled = setup.run(backend="compiled")
    python = setup.run(backend="python")
    difference = float(np.max(np.abs(compiled.theta_hat - python.theta_hat)))
    return {
        "replay_compiled_s": compiled.summary.wall_time_s,
        "replay_python_s": python.summary.wall_time_s,
        "replay_speedup": python.summary.wall_time_s / compiled.summary.wall_time_s,
        "replay_theta_difference": difference,
    }


def _panda_digital() -> tuple[Any, Any]:
    """The Panda's experiment at 1 kHz with a 50 Hz filter, and its readings."""
    import pinadapt
    from pinadapt.simulation.options import LoopOptions

    robot = pinadapt.Robot.from_example("panda")
    loop = LoopOptions(control_rate=1000.0, velocity_filter=50.0)
    ex = pinadapt.arm_experiment(robot, t_final=1.0, payload=1.0, loop=loop)
    readings = [np.asarray(ex.trajectory(1e-3 * k).q) for k in range(64)]
    return ex, readings


def digital(quick: bool) -> dict[str, Any]:
    """The deployable step compiled: from Python, and inside C (the exported controller)."""
    import pinadapt

    ex, readings = _panda_digital()
    step = pinadapt.DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=ex.sampling,
        backend="compiled",
    )  # fmt: skip
    counter = [0]

    def call() -> object:
        k = counter[0] = counter[0] + 1
        return step.step(1e-3 * k, readings[k % 64])

    return {"python_us": per_call_us(call, quick), "c_us": _c_step_us(ex, readings)}


_TIMER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "pinadapt_controller.h"
static const double readings[64][PINADAPT_NQ] = { %s };
int main(void) {
  double tau[PINADAPT_NV];
  struct timespec a, b;
  long k;
  if (pinadapt_init()) return 1;
  for (k = 0; k < 1000; ++k) pinadapt_step(1e-3 * k, readings[k %% 64], tau);
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (k = 1000; k < 11000; ++k) pinadapt_step(1e-3 * k, readings[k %% 64], tau);
  clock_gettime(CLOCK_MONOTONIC, &b);
  printf("%%.6f\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / 1e4 / 1e3);
  return 0;
}
"""


def _c_step_us(ex: Any, readings: list[Any]) -> float:
    """Microseconds per ``pinadapt_step`` of the exported controller, timed in C."""
    from pinadapt.codegen.compiler import CompilerMissingError, compiler
    from pinadapt.control.export import export_controller

    try:
        cc = compiler()
    except CompilerMissingError as error:
        raise NotAvailable(str(error)) from error
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        files = export_controller(ex.controller, ex.trajectory, ex.sampling, ex.theta_hat0, out)
        rows = ", ".join("{" + ", ".join(repr(float(x)) for x in q) + "}" for q in readings)
        (out / "timer.c").write_text(_TIMER % rows, encoding="utf-8")
        binary = out / "timer"
        source = next(f for f in files if f.name == "pinadapt_controller.c")
        command = [*cc, "-std=c99", "-O2", "-o", str(binary), str(out / "timer.c"), str(source)]
        built = subprocess.run([*command, "-lm"], capture_output=True, text=True, check=False)
        if built.returncode:
            raise RuntimeError(f"the timing program did not build: {built.stderr[-2000:]}")
        times = [float(subprocess.run([str(binary)], check=True, capture_output=True,
                                      text=True).stdout) for _ in range(7)]  # fmt: skip
    return min(times)  # the best of 7 runs: what the code costs, the machine's noise aside


def process(quick: bool) -> dict[str, Any]:
    """Whole processes: ``pinadapt replay`` warm, a cold ``pinadapt run panda``."""
    del quick
    with tempfile.TemporaryDirectory() as folder:
        replay = [sys.executable, "-m", "pinadapt", "replay", "--quiet", "--out", folder]
        run_process(replay, ROOT)
        out: dict[str, Any] = {"replay_s": run_process(replay, ROOT)[0]}
        with fresh_cache():
            command = [sys.executable, "-m", "pinadapt", "run", "panda", "--quiet", "--out",
                       str(Path(folder) / "cold")]  # fmt: skip
            out["cold_run_s"] = run_process(command, ROOT, env=dict(os.environ))[0]
    return out


CASES = {"runs": runs, "digital": digital, "process": process}


LABELS = {
    "pin2r": "2R through Pinocchio, gradient, 8 s",
    "panda_gradient": "Panda, gradient, 10 s",
    "panda_composite": "Panda, composite, 10 s",
    "panda_bregman": "Panda, bregman adapting the payload, 10 s",
    "panda_sampled": "Panda, 1 kHz, noise, 50 Hz filter, URDF limits, 10 s",
}


def render(cases: dict[str, Any]) -> str:
    """The runs (real-time factor, compile), then the targets: measured value and verdict."""
    runs_ = cases.get("runs", {})
    timed = [[text, *(runs_.get(f"{key}_{part}") for part in ("rt", "compile_s", "cache_mb"))]
             for key, text in LABELS.items()]  # fmt: skip
    header = ["`pinadapt run` defaults, 1 kg payload", "× real time", "first compile [s]",
              "added to the cache [MB]"]  # fmt: skip
    head = table(header, timed)
    rows = []
    for target in TARGETS:
        value, verdict = target.check(cases)
        rows.append([target.label, value if value is not None else "n/a", target.unit,
                     f"{target.op} {target.goal:g}", verdict])  # fmt: skip
    return (
        head
        + "\n\n"
        + table(["what", "measured", "unit", "target", ""], rows)
        + (
            "\n\nThe ideal loops of the 2R and the Panda on the setups of the earlier measurements"
            " (a sum of sines, every step logged): `compiled.py`."
        )
    )


if __name__ == "__main__":
    sys.exit(main())
