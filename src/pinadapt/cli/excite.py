"""``pinadapt excite``: design an exciting trajectory for an arm, or check one."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

from ..exceptions import InvalidValueError
from .common import load_robot, slug


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """The ``excite`` sub-command's parser."""
    excite = commands.add_parser(
        "excite",
        help="design an exciting trajectory (or --check one): which parameters a motion excites",
        description="Design a rest-to-rest Fourier-series trajectory within the URDF's position "
        "and velocity limits that minimises the condition number of the base regressor "
        "(Swevers et al. 1997), or with --check report what a trajectory excites.",
    )
    excite.add_argument("robot", help="URDF path or example name (see 'pinadapt info --list')")
    excite.add_argument(
        "--out", type=Path, help="trajectory TOML to write (default <robot>-excite.toml)"
    )
    excite.add_argument(
        "--check",
        metavar="TRAJECTORY",
        help="report the excitation of a trajectory TOML (or 'sines', the former default) "
        "instead of designing",
    )
    excite.add_argument("--duration", type=float, default=10.0, help="length [s] (default 10)")
    excite.add_argument("--harmonics", type=int, default=5, help="harmonics per joint (default 5)")
    excite.add_argument(
        "--base-frequency", type=float, help="ω_f [rad/s] (default one period: 2π/duration)"
    )
    excite.add_argument(
        "--seed", type=int, default=0, help="seed of the starting point (default 0)"
    )
    excite.add_argument(
        "--velocity-scale",
        type=float,
        default=0.5,
        help="fraction of the URDF velocity limits to use (default 0.5)",
    )
    excite.add_argument(
        "--max-velocity", type=float, default=1.5, help="cap on joint speeds [rad/s] (default 1.5)"
    )
    excite.add_argument(
        "--max-acceleration", type=float, help="acceleration limit [rad/s²] (default none)"
    )
    excite.add_argument(
        "--iterations", type=int, default=100, help="optimiser iterations per round (default 100)"
    )
    excite.add_argument("--plot", type=Path, help="also draw the excitation to this PNG")
    return excite


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt excite``: design or check an exciting motion; the exit code."""
    from ..control.parameterization import BaseParameterization
    from ..excitation.diagnostics import trajectory_excitation

    robot = load_robot(args.robot)
    parameterization = BaseParameterization(robot)
    if args.check:
        trajectory = _load_trajectory(robot, args.check)
        duration = args.duration
        label = args.check
    else:
        from ..excitation.design import excite

        if args.iterations < 1:
            raise InvalidValueError("--iterations", f"must be >= 1, got {args.iterations}")
        trajectory = excite(
            robot,
            duration=args.duration,
            harmonics=args.harmonics,
            base_frequency=args.base_frequency,
            seed=args.seed,
            velocity_scale=args.velocity_scale,
            max_velocity=args.max_velocity,
            max_acceleration=args.max_acceleration,
            max_iterations=args.iterations,
            parameterization=parameterization,
        )
        out = args.out or Path(f"{slug(robot.name)}-excite.toml")
        trajectory.write(out)
        duration, label = args.duration, str(out)
        converged = trajectory.design.get("converged", True)
        print(
            f"Wrote {out}: {args.harmonics} harmonics, period {trajectory.period:g} s"
            + ("" if converged else " (best feasible; the optimiser did not converge)")
        )
    excitation = trajectory_excitation(
        robot, trajectory, duration, parameterization=parameterization
    )
    print(f"Excitation of {label} on {robot.name} over {duration:g} s:")
    print(excitation.report())
    if args.plot:
        from ..excitation.plot import plot_excitation

        plot_excitation(excitation, args.plot, title=f"{robot.name}: {label}")
        print(f"Wrote {args.plot}")
    message = excitation.warning(designed=bool(getattr(trajectory, "design", None)))
    if message:
        from ..excitation.design import ExcitationWarning

        warnings.warn(message, ExcitationWarning, stacklevel=1)
    return 0


def _load_trajectory(robot: Any, spec: str) -> Any:
    if spec == "sines":
        from ..control.trajectory import SumOfSines
        from ..simulation.experiment import exciting_amplitude, safe_posture

        return SumOfSines.exciting(
            safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6, harmonics=3
        )
    from ..exceptions import ConfigError
    from ..simulation.experiment import read_trajectory

    trajectory = read_trajectory(spec)
    if trajectory.nv != robot.nv:
        raise ConfigError(spec, f"has {trajectory.nv} joints; {robot.name} has {robot.nv}")
    return trajectory
