"""Your own URDF, step by step: load it, look at its base parameters, run, plot.

The script writes a small 3-joint arm (revolute, prismatic, continuous) to a URDF file as a
stand-in for yours; pass ``--urdf my_arm.urdf`` to use your own.

    python examples/own_urdf.py [--urdf FILE] [--out DIR] [--t-final T]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pinadapt import BaseParameters, Robot, arm_experiment
from pinadapt.plots import plot_parameters, plot_tracking
from pinadapt.simulation.options import PayloadOptions

ARM = """<?xml version="1.0"?>
<robot name="three_joint_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="100" velocity="5"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="upper"/><child link="carriage"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.2" effort="200" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial><origin xyz="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="carriage"/><child link="tool"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0 0.05 0.02"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0015"/></inertial>
  </link>
</robot>
"""


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", type=Path, help="your URDF (default: a generated example)")
    parser.add_argument("--out", type=Path, default=Path("pinadapt-runs/example-own-urdf"))
    parser.add_argument("--t-final", type=float, default=6.0)
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    # 1. Load the arm. Errors (missing file, floating base, bad inertias) are PinadaptErrors
    #    with readable messages.
    path = args.urdf
    if path is None:
        path = out / "three_joint_arm.urdf"
        path.write_text(ARM, encoding="utf-8")
    robot = Robot.from_urdf(path)
    print(f"{robot.name}: nq = {robot.nq}, nv = {robot.nv}")
    for joint in robot.joints:
        print(f"  {joint.name:10s} {joint.kind:10s} [{joint.lower:g}, {joint.upper:g}]")

    # 2. Its base parameters: the combinations of masses and inertias the torques depend on.
    base = BaseParameters.from_robot(robot)
    print(f"{base.rank} base parameters of {base.n_standard} standard ones:")
    for name in base.names:
        print("  ", name)

    # 3. A run: an exciting trajectory, gains scaled to the arm, a 0.3 kg payload on the tool.
    experiment = arm_experiment(
        robot, t_final=args.t_final, payload=PayloadOptions(mass=0.3, link="tool")
    )
    result = experiment.run()
    print("RMS error before/after the payload [rad, m]:")
    print("  ", result.summary.rms_before, result.summary.rms_after)

    # 4. The results: a table with named columns and the two plots.
    result.write_csv(out / "results.csv")
    plot_tracking(out / "tracking.png", result)
    plot_parameters(out / "parameters.png", result)
    print(f"results.csv, tracking.png, parameters.png in {out}/")


if __name__ == "__main__":
    main()
