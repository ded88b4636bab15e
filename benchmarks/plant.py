"""The plant is not the model: the Panda URDF controls an MJCF Panda with other inertials.

The README's example. The controller's model is example-robot-data's Panda URDF; the simulated
arm is ``robots/panda_plant.xml`` (written by ``benchmarks/make_panda_plant.py``: masses and
inertias ±30 %, centres of mass shifted, armature 0.1 kg·m² and viscous damping 1 N·m·s/rad
on every joint). The loop is a robot's: 1 kHz control through the deployable
``DigitalController`` with 1e-4 rad position noise and a 50 Hz velocity filter; a 1 kg payload
at 4 s; 10 s (``--quick``: 6 s). Every case runs as ``pinadapt run`` does (``run_scenario``
on the settings table), e.g.::

    pinadapt run panda --plant robots/panda_plant.xml --engine mujoco --control-rate 1000 \\
        --position-noise 1e-4 --velocity-filter 50 --payload-mass 1 --t-final 10

Cases: the plant simulated by Pinocchio (RK4 with armature and damping added) and by MuJoCo
(its RK4), each with the adaptive law (gradient, base parameters), without adaptation
(``--law none``) and adapting armature and friction too (``--adapt-armature
--adapt-friction``). Per case: the worst joint's RMS tracking error over the last 2 s [rad]
and its ratio to the adaptive run's.

    python benchmarks/plant.py [--quick] [CASE ...]
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from _harness import ROOT, Target, main, table

PLANT = ROOT / "robots" / "panda_plant.xml"
BASE = {
    "robot": "panda",
    "plant": str(PLANT),
    "control_rate": 1000.0,
    "position_noise": 1e-4,
    "velocity_filter": 50.0,
    "payload_mass": 1.0,
}
#: The controllers compared: label → settings added to :data:`BASE`.
CONTROLLERS = {
    "adaptive": {},
    "none": {"law": "none"},
    "armature+friction": {"adapt_armature": True, "adapt_friction": True},
}
ENGINES = ("pinocchio", "mujoco")
TARGETS = (
    Target(
        "MuJoCo plant, adaptive: worst joint's RMS, last 2 s", "mujoco.adaptive", "<=", 0.01, "rad"
    ),
    Target("MuJoCo plant: --law none / adaptive", "mujoco.none_ratio", ">=", 2.0, "×"),
    Target(
        "MuJoCo plant: adaptive / --adapt-armature --adapt-friction",
        "mujoco.extended_ratio",
        ">=",
        1.0,
        "×",
    ),
)


def tail_rms(settings: dict[str, Any], t_final: float) -> float | str:
    """The worst joint's RMS error over the run's last 2 s [rad], or why there is none."""
    from pinadapt.scenario import run_scenario
    from pinadapt.simulation.statistics import window_statistics

    outcome = run_scenario({**settings, "t_final": t_final})
    if outcome.status != "ok" or outcome.result is None:
        return f"{outcome.status}: {outcome.message}"
    (window,) = window_statistics(outcome.result, [(t_final - 2.0, t_final)])
    return float(np.max(window.rms))


def _engine(engine: str, quick: bool) -> dict[str, Any]:
    t_final = 6.0 if quick else 10.0
    out: dict[str, Any] = {"t_final": t_final}
    for label, extra in CONTROLLERS.items():
        out[label] = tail_rms({**BASE, "engine": engine, **extra}, t_final)
    adaptive, none, extended = out["adaptive"], out["none"], out["armature+friction"]
    numbers = all(isinstance(v, float) for v in (adaptive, none, extended))
    out["none_ratio"] = none / adaptive if numbers else None
    out["extended_ratio"] = adaptive / extended if numbers else None
    return out


def pinocchio(quick: bool) -> dict[str, Any]:
    """The plant simulated by Pinocchio (RK4, armature and damping added)."""
    return _engine("pinocchio", quick)


def mujoco(quick: bool) -> dict[str, Any]:
    """The plant simulated by MuJoCo (its RK4)."""
    from _harness import NotAvailable

    try:
        import mujoco as _  # noqa: F401
    except ImportError as error:
        raise NotAvailable("mujoco is not installed (pip install 'pinadapt[mujoco]')") from error
    return _engine("mujoco", quick)


CASES = {"pinocchio": pinocchio, "mujoco": mujoco}


def render(cases: dict[str, Any]) -> str:
    """The comparison table: engines × controllers, worst joint's RMS over the last 2 s."""
    labels = {
        "adaptive": "adaptive (gradient, base parameters)",
        "none": "`--law none`",
        "armature+friction": "`--adapt-armature --adapt-friction`",
    }
    rows = []
    for label, text in labels.items():
        row: list[Any] = [text]
        for engine in ENGINES:
            value = cases.get(engine, {}).get(label, "n/a")
            row.append(value)
        rows.append(row)
    header = ["controller", "Pinocchio plant [rad]", "MuJoCo plant [rad]"]
    t_final = next((c["t_final"] for c in cases.values() if isinstance(c, dict)), 10.0)
    return table(header, rows) + (
        f"\n\nWorst joint's RMS tracking error over the last 2 s of {t_final:g} s."
    )


if __name__ == "__main__":
    sys.exit(main())
