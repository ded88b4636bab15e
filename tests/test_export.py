"""The C export: self-contained C99 that the system compiler builds and that is the Python step."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pinadapt import DigitalController, Robot, arm_experiment
from pinadapt.control.adaptation.options import LawOptions
from pinadapt.control.export import EXPORT_FILES, export_controller
from pinadapt.simulation.experiment import Experiment
from pinadapt.simulation.options import LoopOptions

pytest.importorskip("casadi")
CC = shutil.which("cc")
# Compiles the exported C and runs it against Python.
pytestmark = [pytest.mark.slow, pytest.mark.skipif(CC is None, reason="no C compiler")]

ALL_OPTIONS = LoopOptions(
    control_rate=1000.0, discrete_update="rk4", delay=True, velocity_filter=50.0,
    torque_limits="urdf", saturation_aware=True,
)  # fmt: skip


def _export(
    robot: Robot, folder: Path, law: LawOptions, loop: LoopOptions
) -> tuple[Experiment, Any]:
    """Export the experiment's controller and load it (compiled with the system cc)."""
    ex = arm_experiment(robot, t_final=1.0, payload=1.0, law=law, trajectory="sines", loop=loop)
    files = export_controller(ex.controller, ex.trajectory, ex.sampling, ex.theta_hat0, folder)
    assert [f.name for f in files] == list(EXPORT_FILES)
    library = folder / "controller.so"
    flags = ["-std=c99", "-pedantic", "-Wall", "-Werror", "-O2", "-fPIC", "-shared"]
    built = subprocess.run(
        [CC, *flags, "-o", str(library), str(folder / "pinadapt_controller.c"), "-lm"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert built.returncode == 0, built.stderr[-2000:]
    lib = ctypes.CDLL(str(library))
    P = ctypes.c_void_p
    lib.pinadapt_step.argtypes = [ctypes.c_double, P, P]
    lib.pinadapt_step_measured.argtypes = [ctypes.c_double, P, P, P]
    lib.pinadapt_get_theta_hat.argtypes = [P]
    lib.pinadapt_set_theta_hat.argtypes = [P]
    lib.pinadapt_reset.argtypes = [P]
    assert lib.pinadapt_init() == 0
    return ex, lib


def _compare(ex: Experiment, lib: Any, steps: int) -> float:
    """Both controllers on the same readings: the largest torque difference (relative)."""
    robot = ex.robot
    assert robot is not None
    assert ex.sampling is not None
    python = DigitalController(
        ex.controller, ex.trajectory, theta_hat0=ex.theta_hat0, sampling=ex.sampling
    )
    rng = np.random.default_rng(0)
    tau = np.zeros(robot.nv)
    worst = scale = 0.0
    filtered = ex.sampling.velocity_filter is not None
    for k in range(steps):
        t = 1e-3 * k
        desired = ex.trajectory(t)
        angles = desired.q + 0.01 * np.sin(3.0 * t + np.arange(robot.nv))
        q = np.ascontiguousarray(robot.configuration(angles + 1e-4 * rng.standard_normal(robot.nv)))
        if filtered:
            assert lib.pinadapt_step(t, q.ctypes.data, tau.ctypes.data) == 0
            expected = python.step(t, q)
        else:
            qdot = np.ascontiguousarray(desired.qdot)
            assert (
                lib.pinadapt_step_measured(t, q.ctypes.data, qdot.ctypes.data, tau.ctypes.data) == 0
            )
            expected = python.step(t, q, qdot)
        worst = max(worst, float(np.max(np.abs(tau - expected))))
        scale = max(scale, float(np.max(np.abs(expected))))
    theta = np.zeros(ex.controller.n_params)
    lib.pinadapt_get_theta_hat(theta.ctypes.data)
    np.testing.assert_allclose(
        theta, python.theta_hat, rtol=0, atol=1e-12 * np.abs(python.theta_hat).max()
    )
    return worst / scale


def test_the_export_is_the_python_controller(planar_2r: Robot, tmp_path: Path) -> None:
    """10⁴ periods (RK4, delay, filter, URDF limits, saturation-aware): torques to 1e-12."""
    ex, lib = _export(planar_2r, tmp_path, LawOptions(), ALL_OPTIONS)
    assert _compare(ex, lib, 10_000) <= 1e-12


@pytest.mark.parametrize(
    "law",
    [
        LawOptions(law="composite"),
        LawOptions(law="bregman", adapt="payload"),
        LawOptions(leakage=0.1),
    ],
    ids=["composite", "bregman_payload", "leakage"],
)
def test_every_law_exports(planar_2r: Robot, tmp_path: Path, law: LawOptions) -> None:
    """The composite, bregman and leakage controllers, 2000 periods: torques to 1e-12."""
    ex, lib = _export(
        planar_2r, tmp_path, law, LoopOptions(control_rate=1000.0, velocity_filter=50.0)
    )
    assert _compare(ex, lib, 2000) <= 1e-12


def test_measured_velocity_reset_and_estimate(planar_2r: Robot, tmp_path: Path) -> None:
    """Without a filter the step takes a velocity; reset repeats; the estimate can be set."""
    ex, lib = _export(planar_2r, tmp_path, LawOptions(), LoopOptions(control_rate=1000.0))
    assert _compare(ex, lib, 200) <= 1e-12
    theta = np.zeros(ex.controller.n_params)
    lib.pinadapt_reset(None)
    lib.pinadapt_get_theta_hat(theta.ctypes.data)
    np.testing.assert_array_equal(theta, ex.controller.clip(np.asarray(ex.theta_hat0)))
    wide = np.full(theta.size, 1e9)
    lib.pinadapt_set_theta_hat(wide.ctypes.data)
    lib.pinadapt_get_theta_hat(theta.ctypes.data)
    np.testing.assert_array_equal(theta, ex.controller.upper)  # clipped into the box
    q = np.zeros(2)
    assert lib.pinadapt_step(0.0, q.ctypes.data, q.ctypes.data) < 0  # a velocity is needed


def test_the_example_main_builds_and_runs(planar_2r: Robot, tmp_path: Path) -> None:
    """The ten-line example main compiles with the controller (C99, -Wall) and runs."""
    ex = arm_experiment(planar_2r, t_final=1.0, trajectory="sines", loop=ALL_OPTIONS)
    export_controller(ex.controller, ex.trajectory, ex.sampling, ex.theta_hat0, tmp_path)
    main = tmp_path / "example_main.c"
    assert len(main.read_text(encoding="utf-8").splitlines()) <= 16
    built = subprocess.run(
        [CC, "-std=c99", "-Wall", "-Werror", "-O2", "-o", str(tmp_path / "example"), str(main),
         str(tmp_path / "pinadapt_controller.c"), "-lm"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert built.returncode == 0, built.stderr[-2000:]
    ran = subprocess.run([str(tmp_path / "example")], capture_output=True, text=True, check=False)
    assert ran.returncode == 0
    assert ran.stdout.startswith("tau[0] = ")


def test_the_header_documents_sizes_and_names(planar_2r: Robot, tmp_path: Path) -> None:
    """The header gives the sizes, the rate, the static memory and the names as comments."""
    ex = arm_experiment(planar_2r, t_final=1.0, trajectory="sines", loop=ALL_OPTIONS)
    export_controller(ex.controller, ex.trajectory, ex.sampling, ex.theta_hat0, tmp_path)
    header = (tmp_path / "pinadapt_controller.h").read_text(encoding="utf-8")
    for line in (
        "#define PINADAPT_NQ 2",
        "#define PINADAPT_NP 6",
        "#define PINADAPT_RATE_HZ 1000.0",
    ):
        assert line in header
    assert "PINADAPT_STATE_BYTES" in header
    assert f"/* joint 0: {planar_2r.joint_names[0]} */" in header
    source = (tmp_path / "pinadapt_controller.c").read_text(encoding="utf-8")
    assert "malloc" not in source
    assert "casadi.h" not in source
