"""Identify a Panda from its log, validate it on held-out data, write the prior of a run.

With ``--log`` the script reads your log (columns ``t, q1..q7, [qdot1..qdot7,] tau1..tau7``,
or a column map with ``--columns``). Without, it first writes a synthetic one to
``OUT/panda_log.csv``: the Panda's designed exciting motion, with viscous and Coulomb
friction, a rotor inertia on every joint, torque-sensor offsets, 1e-4 rad encoder noise,
0.05 N·m torque noise and timestamps jittered by ±30 % around 1 ms. The first half is fitted
(friction, offset and armature, physically consistent), the second half held out; the script
prints the per-joint torque error on both and writes ``identified.toml``, ``identified.urdf``
and the plots in OUT. Then ``pinadapt run panda --prior OUT/identified.toml`` starts an
adaptive controller from the identified model.

    python examples/identify_panda.py [--log LOG] [--columns MAP.toml] [--out DIR]
        [--duration T] [--figure PNG]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pinadapt import Robot, identify, read_log
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.excitation.cache import cached_design
from pinadapt.identification import Sampling, plot, synthetic_log, write_identified, write_urdf


def synthetic_panda_log(robot: Robot, path: Path, duration: float) -> Path:
    """Write a realistic synthetic log of the Panda (see the module docstring) as CSV."""
    motion = cached_design(robot, duration=10.0, parameterization=BaseParameterization(robot))
    sampling = Sampling(jitter=0.3, position_noise=1e-4, torque_noise=0.05, seed=1)
    offsets = [0.3, -0.5, 0.2, 0.4, -0.1, 0.05, -0.02]
    log = synthetic_log(
        robot, motion, duration, sampling, viscous=0.5, coulomb=0.3, armature=0.05, offset=offsets
    )
    names = ["t"] + [f"q{i}" for i in range(1, 8)] + [f"tau{i}" for i in range(1, 8)]
    rows = np.column_stack([log.t, log.q, log.tau])
    np.savetxt(path, rows, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", type=Path, help="your log (default: write a synthetic one)")
    parser.add_argument("--columns", type=Path, help="column map (TOML) of your log")
    parser.add_argument("--out", type=Path, default=Path("pinadapt-runs/example-identify"))
    parser.add_argument("--duration", type=float, default=40.0, help="synthetic log [s]")
    parser.add_argument("--figure", type=Path, help="also draw torques.png to this file")
    args = parser.parse_args(argv)

    args.out.mkdir(parents=True, exist_ok=True)
    robot = Robot.from_example("panda")
    path = args.log or synthetic_panda_log(robot, args.out / "panda_log.csv", args.duration)
    fit, held = read_log(path, robot, columns=args.columns).split(0.5)
    model = identify(robot, fit, friction="both", offset=True, armature=True, physical=True)

    print(f"{path}: {fit.samples} samples fitted, {held.samples} held out")
    print(
        f"physically consistent: {model.physical}; least squares alone: "
        f"{model.unconstrained.physical if model.unconstrained else None}"
    )
    print(f"{len(model.poorly_identified)} of {len(model.names)} parameters poorly identified")
    validations = [("fit", model.validate(fit)), ("held out", model.validate(held))]
    for label, validation in validations:
        print(f"torque error after the {model.cutoff:g} Hz filter, {label}:")
        print(validation.report())
    print("viscous friction [N·m·s/rad]:", np.round(model.term("viscous"), 3))
    print("Coulomb friction [N·m]:      ", np.round(model.term("coulomb"), 3))
    print(
        "armature [kg·m²]:            ",
        np.round(model.term("armature"), 4),
        "(0: absorbed into the base parameters)",
    )

    write_identified(args.out / "identified.toml", model, validations=validations)
    write_urdf(args.out / "identified.urdf", model)
    logs = [("fit", fit), ("held out", held)]
    plot.plot_torques(args.out / "torques.png", model, logs)
    plot.plot_residuals(args.out / "residuals.png", model, logs)
    plot.plot_parameters(args.out / "parameters.png", model)
    if args.figure is not None:
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        plot.plot_torques(args.figure, model, logs)
    print(f"Wrote identified.toml, identified.urdf and the plots in {args.out}/")
    print(f"Next: pinadapt run panda --prior {args.out / 'identified.toml'}")


if __name__ == "__main__":
    main()
