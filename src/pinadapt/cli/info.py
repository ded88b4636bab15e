"""``pinadapt info``: a robot's joints, links and base parameters."""

from __future__ import annotations

import argparse
import math
from typing import Any

from .common import load_robot, robot_options
from .flags import add_setting_flags


def add_parser(commands: Any) -> argparse.ArgumentParser:
    """Register ``info``: a robot (or ``--list``) and the robot flags."""
    info: argparse.ArgumentParser = commands.add_parser(
        "info", help="describe a robot: joints, links, base parameters"
    )
    info.add_argument("robot", nargs="?", help="URDF path or example name")
    info.add_argument("--list", action="store_true", help="list the example robots")
    add_setting_flags(info, "info")
    return info


def execute(args: argparse.Namespace) -> int:
    """Run ``pinadapt info``: describe a robot or list the examples; the exit code."""
    from ..model.base_parameters import BaseParameters
    from ..model.examples import EXAMPLES

    if args.list or args.robot is None:
        print("Example robots:")
        for name in sorted(EXAMPLES):
            print(f"  {name:10s} {EXAMPLES[name].description}")
        return 0
    robot = load_robot(args.robot, **robot_options(args))
    print(f"{robot.name}: nq = {robot.nq}, nv = {robot.nv}, bodies = {robot.n_bodies}")
    print(f"gravity: {robot.gravity.tolist()} m/s²")
    print("joints:")
    for joint in robot.joints:
        limits = (
            f"[{joint.lower:.4g}, {joint.upper:.4g}]" if math.isfinite(joint.lower) else "unlimited"
        )
        print(f"  {joint.name:24s} {joint.kind:10s} {limits}")
    print("joint armature [kg·m²], damping [N·m·s/rad], friction loss [N·m]:")
    for joint, *values in zip(
        robot.joints, robot.armature, robot.damping, robot.friction_loss, strict=True
    ):
        print(f"  {joint.name:24s} " + " ".join(f"{v:<10.4g}" for v in values).rstrip())
    print("links (moving bodies, with their mass):")
    for body, inertia in zip(robot.body_names, list(robot.model.inertias)[1:], strict=True):
        print(f"  {body:24s} {inertia.mass:.6g} kg")
    print(f"total moving mass: {robot.total_mass():.6g} kg")
    print(f"all links and frames: {', '.join(robot.frame_names)}")
    print(f"payload link by default (end of the serial chain): {robot.end_link}")
    base = BaseParameters.from_robot(robot)
    print(f"base parameters: {base.rank} of {base.n_standard} standard")
    for i, name in enumerate(base.names, start=1):
        print(f"  {i:3d}. {name}")
    return 0
