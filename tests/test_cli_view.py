"""``pinadapt view``: a `run` folder rebuilt from its CSV and exported as offline HTML."""

from __future__ import annotations

import contextlib
import io
import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import pinadapt
from _browser import changed_fraction, line_points, needs_chromium, scene_commands, screenshot
from _chains import load_example
from _processes import alive, children
from pinadapt.cli.main import main
from pinadapt.cli.output import read_result_csv
from pinadapt.cli.view import result_from_columns

pytestmark = pytest.mark.slow  # serves scenes to a headless browser


def _call(argv: list[str]) -> tuple[int, str, str]:
    """Run ``main(argv)``, returning the exit code, stdout and stderr."""
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def _block(columns: dict[str, np.ndarray], prefix: str, n: int) -> np.ndarray:
    return np.column_stack([columns[f"{prefix}{i + 1}"] for i in range(n)])


def _tip_positions(angles: np.ndarray) -> np.ndarray:
    """World position of planar_2r's ``tip`` frame at each row of joint angles."""
    robot = load_example("planar_2r")
    model, data = robot.model, robot.model.createData()
    frame = model.getFrameId("tip")
    points = []
    for row in angles:
        pin.forwardKinematics(model, data, robot.configuration(row))
        points.append(pin.updateFramePlacement(model, data, frame).translation.copy())
    return np.array(points)


@pytest.fixture(scope="module")
def viewed_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A soft `run` of planar_2r with a 3 kg payload at 0.1 s, then `view --html` of its folder."""
    pytest.importorskip("meshcat")
    folder = tmp_path_factory.mktemp("view")
    run_dir, page = folder / "run", folder / "view.html"
    run_argv = ["run", "planar_2r", "--t-final", "0.6", "--out", str(run_dir), "--quiet"]
    run_argv += ["--damping-rate", "20", "--bandwidth", "5"]  # soft: the paths clearly differ
    payload = ["--payload-mass", "3", "--payload-time", "0.1", "--payload-com", "0.1", "0", "0"]
    code, _, stderr = _call([*run_argv, *payload])
    assert code == 0, stderr
    code, stdout, stderr = _call(["view", str(run_dir), "--html", str(page)])
    assert code == 0, stderr
    return {"run": run_dir, "page": page, "stdout": stdout}


def test_view_html_draws_the_logged_and_desired_motion(viewed_run: dict[str, Any]) -> None:
    """The HTML's tip paths are the tip positions of the CSV's q and qd columns (float32)."""
    page: Path = viewed_run["page"]
    assert viewed_run["stdout"].strip() == f"Wrote {page}"
    columns = read_result_csv(viewed_run["run"] / "results.csv")
    q, q_d = _block(columns, "q", 2), _block(columns, "qd", 2)
    assert np.max(np.abs(q - q_d)) > 5e-3  # the payload makes them clearly differ
    paths = {
        c["path"]: line_points(c)
        for c in scene_commands(page.read_text(encoding="utf-8"))
        if c["type"] == "set_object" and c["path"].endswith("tip_path")
    }
    actual, desired = _tip_positions(q), _tip_positions(q_d)
    assert np.max(np.linalg.norm(actual - desired, axis=1)) > 1e-2
    np.testing.assert_allclose(paths["/meshcat/robot/tip_path"], actual, rtol=0, atol=1e-5)
    np.testing.assert_allclose(paths["/meshcat/robot/desired_tip_path"], desired, rtol=0, atol=1e-5)


def test_view_html_animates_at_real_speed(viewed_run: dict[str, Any]) -> None:
    """A 0.6 s run gives 19 keys at 30 fps for arm and ghost, ending at frame 18."""
    page: Path = viewed_run["page"]
    text = page.read_text(encoding="utf-8")
    assert "<title>planar_2r - pinadapt</title>" in text
    [animation] = [c for c in scene_commands(text) if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    ghost = [c for p, c in clips.items() if p.startswith("/meshcat/robot/desired/visuals/")]
    arm = [c for p, c in clips.items() if p.startswith("/meshcat/robot/arm/visuals/")]
    assert len(arm) == len(ghost) > 0
    for clip in arm + ghost:
        for track in clip["tracks"]:
            times = [key["time"] for key in track["keys"]]
            assert len(times) == 19
            assert times[-1] == pytest.approx(18.0)


def test_rebuilt_result_matches_the_csv(viewed_run: dict[str, Any]) -> None:
    """The result `view` rebuilds has every logged block of the CSV in its own field."""
    run_dir: Path = viewed_run["run"]
    columns = read_result_csv(run_dir / "results.csv")
    summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    result = result_from_columns(columns, summary)
    p = len(summary["parameter_names"])
    for field, prefix, width in (
        ("q", "q", 2),
        ("q_d", "qd", 2),
        ("e", "e", 2),
        ("qdot", "qdot", 2),
        ("theta_hat", "thetaHat", p),
        ("theta_true", "thetaTrue", p),
        ("tau", "tau", 2),
    ):
        np.testing.assert_array_equal(getattr(result, field), _block(columns, prefix, width))
    np.testing.assert_array_equal(result.t, columns["t"])
    np.testing.assert_array_equal(result.lyapunov, columns["V"])
    assert result.event_times == (pytest.approx(0.1),)
    assert result.parameter_names == tuple(summary["parameter_names"])


def test_view_of_a_folder_without_a_run(tmp_path: Path) -> None:
    """`view` on a folder without summary.json is a one-line error, exit 1."""
    code, _, stderr = _call(["view", str(tmp_path), "--html", str(tmp_path / "x.html")])
    assert code == 1
    assert stderr.startswith("pinadapt: error: ")
    assert "not a run folder" in stderr


@needs_chromium
def test_view_html_renders_the_arm_in_chromium(viewed_run: dict[str, Any], tmp_path: Path) -> None:
    """Opened in headless Chromium, the exported page shows more than an empty meshcat scene."""
    from pinadapt import visualization as viz

    empty = tmp_path / "empty.html"
    with viz.serve() as live:
        empty.write_text(live.visualizer.static_html(), encoding="utf-8")
    rendered = screenshot(viewed_run["page"], tmp_path / "view.png")
    blank = screenshot(empty, tmp_path / "empty.png")
    assert changed_fraction(blank, rendered) > 0.005


def _wait_for_line(process: subprocess.Popen[str], prefix: str, timeout: float) -> str:
    """The first stdout line of ``process`` starting with ``prefix``."""
    assert process.stdout is not None
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([process.stdout], [], [], 0.5)
        if ready:
            line = process.stdout.readline()
            if line.startswith(prefix):
                return line
            if not line:
                break
    raise AssertionError(f"no {prefix!r} line; stderr: {process.stderr.read()}")  # type: ignore[union-attr]


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
@pytest.mark.parametrize(
    ("signum", "code"),
    [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGKILL, -signal.SIGKILL)],
    ids=["SIGTERM", "SIGINT", "SIGKILL"],
)
def test_a_stopped_view_leaves_no_meshcat_server(
    viewed_run: dict[str, Any], signum: int, code: int
) -> None:
    """`pinadapt view` ended by SIGTERM, Ctrl-C or even SIGKILL takes its meshcat server along."""
    source = str(Path(pinadapt.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([source, os.environ.get("PYTHONPATH", "")])}
    process = subprocess.Popen(
        [sys.executable, "-m", "pinadapt", "view", str(viewed_run["run"])],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=env,
    )  # fmt: skip
    servers: list[int] = []
    try:
        line = _wait_for_line(process, "meshcat viewer at http://127.0.0.1:", timeout=120)
        assert line.rstrip().endswith("(Ctrl-C to stop)")
        servers = children(process.pid)
        assert servers, "no meshcat server child"
        process.send_signal(signum)
        assert process.wait(timeout=30) == code
        deadline = time.monotonic() + 10
        while any(map(alive, servers)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(map(alive, servers)), "a meshcat server outlived `pinadapt view`"
    finally:
        for pid in [process.pid, *servers]:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        process.communicate()
