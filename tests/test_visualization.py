"""Visualisation: visual geometry, meshcat scenes and animations, HTML export, live server.

The browser tests render the exported HTML in headless Chromium (software WebGL) and skip
when ``chromium`` is not installed; everything else needs meshcat (the ``viz`` extra) but no
network: the meshcat servers listen on 127.0.0.1.
"""

from __future__ import annotations

import html.parser
import ipaddress
import os
import re
import subprocess
import sys
import urllib.parse
import urllib.request
import warnings
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from _browser import (
    CHROMIUM,
    HANG_GUARD_S,
    changed_fraction,
    needs_chromium,
    scene_commands,
    screenshot,
)
from pinadapt import (
    DimensionError,
    InvalidValueError,
    MissingDependencyError,
    OutputError,
    Robot,
    UnknownLinkError,
    URDFError,
    lesson,
)
from pinadapt import visualization as viz
from pinadapt.model.payload import PayloadEvent, point_mass
from pinadapt.simulation.loop import RunOptions

pytestmark = pytest.mark.slow  # starts meshcat servers and a headless browser


# --------------------------------------------------------------------------- helpers
class _References(html.parser.HTMLParser):
    """Collects every URL-valued attribute of the page's tags."""

    def __init__(self) -> None:
        super().__init__()
        self.found: list[tuple[str, str, str]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if name in {"src", "href", "data", "poster", "action", "srcset"} and value:
                self.found.append((tag, name, value))


def outside_references(page: str) -> list[tuple[str, str, str]]:
    """Tags that load something not inlined in the page (network or other files)."""
    parser = _References()
    parser.feed(page)
    parser.close()
    outside = [r for r in parser.found if not r[2].startswith(("data:", "#", "blob:"))]
    styles = re.findall(r"<style[^>]*>(.*?)</style>", page, flags=re.DOTALL | re.IGNORECASE)
    for style in styles:
        for url in re.findall(r"url\(\s*['\"]?([^'\")]+)", style) + re.findall(
            r"@import\s+['\"]([^'\"]+)", style
        ):
            if not url.startswith("data:"):
                outside.append(("style", "url", url))
    return outside


def fabricated_run(robot: Robot, duration: float, rows: int) -> SimpleNamespace:
    """A SimulationResult-like run: a smooth motion around the middle of the joint ranges."""
    t = np.linspace(0.0, duration, rows)
    middle = np.array(
        [0.5 * (j.lower + j.upper) if np.isfinite(j.lower) else 0.0 for j in robot.joints]
    )
    q = middle + np.outer(np.sin(3.0 * t), np.linspace(0.3, 0.6, robot.nv))
    return SimpleNamespace(t=t, q=q, q_d=q + 0.05, event_times=())


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets the process listens on (psutil, else /proc)."""
    try:
        import psutil
    except ImportError:
        psutil = None
    if psutil is not None:
        return [
            (c.laddr.ip, c.laddr.port)
            for c in psutil.Process(pid).net_connections(kind="inet")
            if c.status == psutil.CONN_LISTEN
        ]
    if not Path(f"/proc/{pid}/fd").is_dir():
        pytest.skip("neither psutil nor /proc is available to list sockets")
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    found = []
    for table in ("tcp", "tcp6"):
        path = Path("/proc/net") / table
        if not path.is_file():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A" or fields[9] not in inodes:  # 0A: LISTEN
                continue
            host, port = fields[1].split(":")
            raw = bytes.fromhex(host)  # 32-bit words in host (little-endian) order
            raw = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))
            found.append((str(ipaddress.ip_address(raw)), int(port, 16)))
    return found


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def meshcat() -> Any:
    """meshcat, or skip."""
    return pytest.importorskip("meshcat")


@pytest.fixture(scope="module")
def run_2r(planar_2r: Robot) -> tuple[Any, PayloadEvent]:
    """One simulated second of the lesson's setup on planar_2r, a 1 kg payload from 0.5 s."""
    from pinadapt.control.controller import SlotineLi
    from pinadapt.control.parameterization import BaseParameterization
    from pinadapt.lesson.trajectory import LessonTrajectory
    from pinadapt.simulation.loop import simulate
    from pinadapt.simulation.plant import PinocchioPlant

    event = PayloadEvent(0.5, point_mass(1.0, "tip"))
    parameterization = BaseParameterization(planar_2r)
    controller = SlotineLi(parameterization, Lambda=lesson.LAMBDA, K_D=lesson.K_D, Gamma=1.0)
    result = simulate(
        PinocchioPlant(planar_2r, [event]),
        controller,
        LessonTrajectory(),
        theta_hat0=parameterization.true_parameters(planar_2r),
        t_final=1.0,
        dt=1e-3,
        options=RunOptions(log_every=10),
    )
    return result, event


@pytest.fixture(scope="module")
def pages_2r(
    meshcat: Any,
    planar_2r: Robot,
    run_2r: tuple[Any, PayloadEvent],
    tmp_path_factory: pytest.TempPathFactory,
) -> dict[str, Path]:
    """The 2R run exported playing and paused (first frame), and an empty meshcat scene."""
    folder = tmp_path_factory.mktemp("pages")
    result, event = run_2r
    pages = {
        "playing": viz.export_html(planar_2r, result, folder / "playing.html", payload=event),
        "first": viz.export_html(
            planar_2r, result, folder / "first.html", payload=event, play=False
        ),
    }
    with viz.serve(timeout=HANG_GUARD_S) as live:
        (folder / "empty.html").write_text(live.visualizer.static_html(), encoding="utf-8")
    pages["empty"] = folder / "empty.html"
    return pages


@pytest.fixture(scope="module")
def live(meshcat: Any) -> Iterator[viz.LiveView]:
    """One meshcat server for the tests that draw into a live scene."""
    try:
        server = viz.serve(timeout=HANG_GUARD_S)
    except viz.ViewerError as error:
        pytest.skip(f"the meshcat server cannot start here: {error}")
    with server:
        yield server


# --------------------------------------------------------------------------- geometry
def test_visual_model_resolves_meshes_and_returns_copies(panda: Robot) -> None:
    """The panda's visuals load with every mesh found on disk, and each call gives a copy."""
    first = viz.visual_model(panda)
    assert first.ngeoms >= 10
    meshes = [o.meshPath for o in first.geometryObjects]
    assert all(Path(m).is_file() for m in meshes), meshes
    first.geometryObjects[0].meshColor = np.array([1.0, 0.0, 0.0, 1.0])
    second = viz.visual_model(panda)
    assert not np.allclose(second.geometryObjects[0].meshColor, [1.0, 0.0, 0.0, 1.0])


def test_visual_model_needs_the_urdf(planar_2r: Robot) -> None:
    """A robot built from a bare model (no URDF text) cannot be visualised: URDFError."""
    with pytest.raises(URDFError, match="no URDF"):
        viz.visual_model(Robot(pin.Model(planar_2r.model)))


def test_simplify_merges_vertices_of_dense_meshes() -> None:
    """Vertex clustering shrinks a dense mesh, keeps indices valid and vertices in its box."""
    n = 80
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    vertices = np.column_stack([x.ravel(), y.ravel(), np.sin(3 * x.ravel())])
    i = np.arange(n - 1)[:, None] * n + np.arange(n - 1)[None, :]
    faces = np.concatenate(
        [np.stack([i, i + 1, i + n], -1), np.stack([i + 1, i + n + 1, i + n], -1)]
    ).reshape(-1, 3)
    merged, kept = viz.arm._simplify(vertices, faces, cells=16)
    assert len(kept) < len(faces) / 4
    assert len(merged) < len(vertices) / 4
    assert kept.min() >= 0
    assert kept.max() < len(merged)
    assert np.all(merged >= vertices.min(0) - 1e-12)
    assert np.all(merged <= vertices.max(0) + 1e-12)
    small = faces[:100]
    assert viz.arm._simplify(vertices, small)[1] is small


# --------------------------------------------------------------------------- HTML export
def test_export_html_planar_2r_is_small_and_self_contained(pages_2r: dict[str, Path]) -> None:
    """The 2R export is one file under 5 MB that loads nothing from the network or disk."""
    page = pages_2r["playing"]
    assert 100_000 < page.stat().st_size < 5_000_000
    text = page.read_text(encoding="utf-8")
    assert outside_references(text) == []
    assert "<title>planar_2r - pinadapt</title>" in text
    assert "MeshCat.Viewer" in text  # meshcat's JavaScript is inlined
    assert not list(page.parent.glob(".playing.html.*"))  # no temporary file left


def test_exported_animation_runs_at_real_speed_with_payload_from_its_time(
    pages_2r: dict[str, Path],
) -> None:
    """A 1 s run gives 31 keys at 30 fps for arm and ghost; the payload shows from 0.5 s."""
    commands = scene_commands(pages_2r["playing"].read_text(encoding="utf-8"))
    [animation] = [c for c in commands if c["type"] == "set_animation"]
    assert animation["options"]["play"] is True
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    arm = [c for p, c in clips.items() if p.startswith("/meshcat/robot/arm/visuals/")]
    ghost = [c for p, c in clips.items() if p.startswith("/meshcat/robot/desired/visuals/")]
    assert len(arm) == len(ghost) == 6  # planar_2r has six visuals
    for clip in arm + ghost:
        assert clip["fps"] == 30
        for track in clip["tracks"]:
            times = [key["time"] for key in track["keys"]]
            assert len(times) == 31
            assert times[0] == 0.0
            assert times[-1] == pytest.approx(30.0)
    payload = clips["/meshcat/robot/payload"]
    [visible] = [t for t in payload["tracks"] if t["name"] == ".visible"]
    shown = [key["time"] for key in visible["keys"] if key["value"]]
    hidden = [key["time"] for key in visible["keys"] if not key["value"]]
    assert min(shown) == pytest.approx(15.0)  # 0.5 s at 30 fps
    assert max(hidden) < 15.0
    drawn = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {"/meshcat/robot/tip_path", "/meshcat/robot/desired_tip_path"} <= drawn


def test_export_html_panda_inlines_meshes(meshcat: Any, panda: Robot, tmp_path: Path) -> None:
    """A short panda run exports with its Collada meshes inlined and nothing fetched."""
    path = viz.export_html(panda, fabricated_run(panda, 0.1, 11), tmp_path / "panda.html")
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size > 1_000_000
    assert outside_references(text) == []
    commands = scene_commands(text)
    arm = [
        c
        for c in commands
        if c["type"] == "set_object" and c["path"].startswith("/meshcat/robot/arm/visuals/")
    ]
    assert len(arm) == viz.visual_model(panda).ngeoms
    assert all(c["object"]["object"]["type"] == "_meshfile_object" for c in arm)


def test_every_example_arm_animates(example_robot: Robot, live: viz.LiveView) -> None:
    """Every example arm (meshes from example-robot-data, or the 2R's shapes) animates."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        viz.animate(example_robot, fabricated_run(example_robot, 0.1, 4), viewer=live)
    problems = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    assert problems == []


def test_export_html_without_meshcat_names_the_viz_extra(
    monkeypatch: pytest.MonkeyPatch,
    planar_2r: Robot,
    run_2r: tuple[Any, PayloadEvent],
    tmp_path: Path,
) -> None:
    """Without meshcat, export_html raises MissingDependencyError for the 'viz' extra."""
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(MissingDependencyError) as caught:
        viz.export_html(planar_2r, run_2r[0], tmp_path / "run.html")
    assert caught.value.extra == "viz"
    assert caught.value.package == "meshcat"
    assert "pinadapt[viz]" in str(caught.value)
    assert not (tmp_path / "run.html").exists()


def test_module_imports_without_meshcat() -> None:
    """pinadapt.visualization imports in a Python where meshcat cannot be imported."""
    code = (
        "import sys; sys.modules['meshcat'] = None\n"
        "import pinadapt.visualization as v\n"
        "assert callable(v.export_html)\n"
        "assert not [m for m in sys.modules if m.startswith('meshcat.')]\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=HANG_GUARD_S)
    assert done.returncode == 0, done.stderr.decode()


def test_bad_arguments_are_rejected_before_any_server_starts(
    meshcat: Any, planar_2r: Robot, run_2r: tuple[Any, PayloadEvent], tmp_path: Path
) -> None:
    """Bad fps, joint count, tip frame, payload link or output folder raise pinadapt errors."""
    result = run_2r[0]
    with pytest.raises(InvalidValueError, match="fps"):
        viz.animate(planar_2r, result, fps=0)
    wrong = SimpleNamespace(t=np.zeros(2), q=np.zeros((2, 3)), q_d=np.zeros((2, 3)))
    with pytest.raises(DimensionError):
        viz.animate(planar_2r, wrong)
    with pytest.raises(UnknownLinkError):
        viz.animate(planar_2r, result, tip_frame="no_such_frame")
    with pytest.raises(UnknownLinkError):
        viz.animate(planar_2r, result, payload=(point_mass(1.0, "no_such_link"), 0.5))
    with pytest.raises(OutputError):
        viz.export_html(planar_2r, result, tmp_path / "missing" / "run.html")
    with pytest.raises(DimensionError):
        viz.show(planar_2r, np.zeros(5))


# --------------------------------------------------------------------------- live viewer
def test_live_server_listens_on_localhost_only(live: viz.LiveView) -> None:
    """serve()'s HTTP and ZeroMQ sockets listen on 127.0.0.1 only, and the page is served."""
    url = urllib.parse.urlsplit(live.url)
    assert url.hostname == "127.0.0.1"
    sockets = listening_sockets(live.process.pid)
    ports = {port for _, port in sockets}
    assert url.port in ports
    assert int(live.zmq_url.rsplit(":", 1)[1]) in ports
    assert {address for address, _ in sockets} == {"127.0.0.1"}, sockets
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))
    with opener.open(live.url, timeout=HANG_GUARD_S) as response:
        assert response.status == 200
        assert b"meshcat" in response.read().lower()


def test_liveview_close_stops_the_server(meshcat: Any) -> None:
    """Leaving the with block of serve() stops the server process."""
    with viz.serve(timeout=HANG_GUARD_S) as server:
        assert server.process.poll() is None
        assert str(server) == server.url
    assert server.process.poll() is not None


def test_serve_reports_a_server_that_exits_or_hangs(
    meshcat: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A server that exits or never reports its URLs gives ViewerError, and is not left running."""
    exits = "import sys; sys.stderr.write('boom'); sys.exit(3)"
    monkeypatch.setattr(viz.server, "_SERVER_SCRIPT", exits)
    with pytest.raises(viz.ViewerError, match="exited: boom"):
        viz.serve()
    started: list[subprocess.Popen[bytes]] = []
    popen = subprocess.Popen

    def record(*args: Any, **kwargs: Any) -> subprocess.Popen[bytes]:
        started.append(popen(*args, **kwargs))
        return started[-1]

    monkeypatch.setattr(viz.server, "_SERVER_SCRIPT", "import time; time.sleep(60)")
    monkeypatch.setattr(viz.server.subprocess, "Popen", record)
    with pytest.raises(viz.ViewerError, match=r"did not start within 0\.5 s"):
        viz.serve(timeout=0.5)
    assert started[0].poll() is not None


def test_joint_coordinates_become_configurations(kinova: Robot) -> None:
    """show() accepts joint coordinates (nv) for an arm with continuous joints (nq > nv)."""
    angles = np.linspace(0.1, 0.6, kinova.nv)
    q = viz.player._as_configuration(kinova, angles)
    assert q.shape == (kinova.nq,)
    np.testing.assert_allclose(kinova.angles(q), angles)
    np.testing.assert_array_equal(viz.player._as_configuration(kinova, q), q)


def test_show_places_the_visuals_at_the_configuration(planar_2r: Robot, live: viz.LiveView) -> None:
    """show() draws every visual, the red tip sphere at the tip frame's position."""
    q = np.array([0.3, -0.7])
    viz.show(planar_2r, q, viewer=live)
    commands = scene_commands(live.visualizer.static_html())
    drawn = {c["path"] for c in commands if c["type"] == "set_object"}
    geometry = viz.visual_model(planar_2r)
    assert {f"/meshcat/robot/arm/visuals/{o.name}" for o in geometry.geometryObjects} <= drawn
    transforms = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform"
    }
    data = planar_2r.model.createData()
    pin.framesForwardKinematics(planar_2r.model, data, q)
    tip = data.oMf[planar_2r.model.getFrameId("tip")].translation
    np.testing.assert_allclose(transforms["/meshcat/robot/arm/visuals/link2_2"][:3, 3], tip)


def test_view_result_loads_the_animation_and_returns_the_url(
    planar_2r: Robot, run_2r: tuple[Any, PayloadEvent], live: viz.LiveView
) -> None:
    """view_result() puts the run's animation in the live scene and returns its local URL."""
    result, event = run_2r
    url = viz.view_result(planar_2r, result, viewer=live, payload=event)
    assert url == live.url
    assert url.startswith("http://127.0.0.1:")
    commands = scene_commands(live.visualizer.static_html())
    assert sum(c["type"] == "set_animation" for c in commands) == 1


# --------------------------------------------------------------------------- browser
@pytest.fixture(scope="module")
def screenshots(
    pages_2r: dict[str, Path], tmp_path_factory: pytest.TempPathFactory
) -> dict[str, np.ndarray]:
    """Chromium renderings of the empty scene, the 2R's first frame, and the 2R at 0.5 s."""
    if CHROMIUM is None:
        pytest.skip("chromium is not installed")
    folder = tmp_path_factory.mktemp("screenshots")
    return {
        "empty": screenshot(pages_2r["empty"], folder / "empty.png"),
        "first": screenshot(pages_2r["first"], folder / "first.png"),
        "later": screenshot(pages_2r["playing"], folder / "later.png", play_s=0.5),
    }


@needs_chromium
def test_screenshot_shows_the_arm(screenshots: dict[str, np.ndarray]) -> None:
    """Rendered in Chromium, the exported 2R scene differs from an empty meshcat scene."""
    assert changed_fraction(screenshots["empty"], screenshots["first"]) > 0.005


@needs_chromium
def test_screenshot_later_in_the_animation_shows_the_arm_moved(
    screenshots: dict[str, np.ndarray],
) -> None:
    """At 0.5 s of its animation, the rendered arm has left its first frame."""
    assert changed_fraction(screenshots["first"], screenshots["later"]) > 0.005
