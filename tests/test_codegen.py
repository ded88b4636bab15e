"""Generated C: a private cache that loads only trusted files, names only in escaped comments."""

from __future__ import annotations

import ctypes
import os
import stat
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pinadapt import Robot, arm_experiment
from pinadapt.codegen import CompileError, c_comment, private_folder
from pinadapt.codegen.functions import load_group
from pinadapt.lesson.trajectory import LessonTrajectory

pytest.importorskip("casadi")

HOSTILE = 'x*/ system("rm -rf ~"); /*'


def _group() -> object:
    from pinadapt.control.compiled import trajectory_functions

    return trajectory_functions(LessonTrajectory())[0]


@pytest.fixture
def fresh(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Path:
    """An empty cache folder, nothing loaded in this process."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(folder))
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    return folder


def _compile_once(fresh: Path) -> Path:
    _, seconds = load_group(_group())  # type: ignore[arg-type]
    assert seconds is not None
    (library,) = fresh.glob("trajectory-*.so")
    return library


def _reload(monkeypatch: pytest.MonkeyPatch) -> float | None:
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    return load_group(_group())[1]  # type: ignore[arg-type]


def test_the_cache_folder_is_created_private(fresh: Path) -> None:
    """A new cache folder (and its parents) is created with mode 0700."""
    _compile_once(fresh)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o700
    library = next(fresh.glob("*.so"))
    assert not stat.S_IMODE(library.stat().st_mode) & (stat.S_IWGRP | stat.S_IWOTH)


def test_a_group_writable_library_is_rebuilt(fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A cached library others may write to is compiled again, not loaded."""
    library = _compile_once(fresh)
    library.chmod(0o770)
    before = library.stat().st_ino
    assert _reload(monkeypatch) is not None  # compiled again
    assert library.stat().st_ino != before
    assert not stat.S_IMODE(library.stat().st_mode) & stat.S_IWGRP
    assert _reload(monkeypatch) is None  # the rebuilt one is trusted


def test_a_foreign_owned_library_is_rebuilt(fresh: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A cached library owned by another user is compiled again, not loaded."""
    library = _compile_once(fresh)
    if os.geteuid() == 0:
        os.chown(library, 65534, -1)  # nobody
    else:  # no chown without root: the check sees another owner
        real = os.fstat

        def foreign(fd: int) -> os.stat_result:
            info = list(real(fd))
            info[stat.ST_UID] = os.getuid() + 1
            return os.stat_result(info)

        monkeypatch.setattr("pinadapt.codegen.cache.os.fstat", foreign)
    assert _reload(monkeypatch) is not None
    assert library.stat().st_uid == os.getuid()


def test_a_corrupt_library_is_rebuilt(
    fresh: Path, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """A truncated cached file (not a library) under a library's name is compiled again."""
    name = _compile_once(fresh).name
    other = tmp_path / "other"  # a path this process never loaded
    other.mkdir(mode=0o700)
    (other / name).write_bytes(b"\x7fELF truncated")
    (other / name).chmod(0o700)
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(other))
    assert _reload(monkeypatch) is not None
    assert (other / name).stat().st_size > 1000


def test_a_folder_others_may_write_is_refused(tmp_path: Path) -> None:
    """Compiled code is not kept in a folder writable by others: the error says why."""
    folder = tmp_path / "shared"
    folder.mkdir()
    folder.chmod(0o777)
    with pytest.raises(CompileError, match="writable by other users"):
        private_folder(folder)


def test_auto_falls_back_where_the_cache_is_not_private(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """`auto` runs Python with the reason when the cache folder is not the user's alone."""
    from pinadapt.lesson.experiment import lesson_experiment

    folder = tmp_path / "shared"
    folder.mkdir()
    folder.chmod(0o777)
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(folder))
    monkeypatch.setattr("pinadapt.codegen.cache._LOADED", {})
    summary = lesson_experiment(t_final=0.02).run(backend="auto").summary
    assert summary.backend == "python"
    assert "writable by other users" in (summary.backend_reason or "")


def test_a_comment_cannot_be_escaped_from() -> None:
    """Names become one comment: no */, /*, //, backslash-newline or trigraph survives."""
    for text in (HOSTILE, "a\\\nb", "??/", "//x", "é*/"):
        comment = c_comment(text)
        inner = comment[3:-3]
        assert comment.startswith("/* ")
        assert comment.endswith(" */")
        for token in ("*/", "/*", "//", "\n", "??", "\\\n"):
            assert token not in inner


def _hostile_arm(folder: Path) -> Path:
    """A 2-link URDF whose robot, link and joint names are C code."""
    inertial = (
        '<inertial><mass value="1.0"/><origin xyz="0.25 0 0"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>'
    )
    links = "".join(
        f"<link name='{name}'>{inertial}</link>" for name in ("base", f"{HOSTILE}1", f"{HOSTILE}2")
    )
    joints = "".join(
        f"<joint name='{HOSTILE}j{k}' type='revolute'><parent link='{parent}'/>"
        f"<child link='{HOSTILE}{k}'/><origin xyz='{0.5 * (k - 1)} 0 0'/><axis xyz='0 0 1'/>"
        "<limit lower='-3' upper='3' effort='50' velocity='5'/></joint>"
        for k, parent in ((1, "base"), (2, f"{HOSTILE}1"))
    )
    path = folder / "hostile.urdf"
    path.write_text(f"<robot name='{HOSTILE}'>{links}{joints}</robot>", encoding="utf-8")
    return path


def test_names_from_a_robot_file_never_become_code(tmp_path: Path) -> None:
    """A robot whose names are C code: its loop compiles, its export has them only escaped."""
    from pinadapt.control.export import export_controller
    from pinadapt.simulation.options import LoopOptions

    robot = Robot.from_urdf(_hostile_arm(tmp_path))
    assert HOSTILE in robot.joint_names[0]
    loop = LoopOptions(control_rate=500.0, velocity_filter=40.0)
    ex = arm_experiment(robot, t_final=0.05, trajectory="sines", loop=loop)
    assert ex.run(backend="compiled").summary.backend == "compiled"
    files = export_controller(ex.controller, ex.trajectory, ex.sampling, ex.theta_hat0, tmp_path)
    for path in files:
        assert HOSTILE not in path.read_text(encoding="utf-8")
    header = files[0].read_text(encoding="utf-8")
    assert c_comment(f"joint 0: {robot.joint_names[0]}") in header
    command = ["cc", "-std=c99", "-Wall", "-o", str(tmp_path / "main"), str(files[2])]
    built = subprocess.run(
        [*command, str(files[1]), "-lm"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert built.returncode == 0, built.stderr
    assert (
        subprocess.run([str(tmp_path / "main")], capture_output=True, check=False).returncode == 0
    )


def test_the_smallest_eigenvalue_is_numpys(rng: np.random.Generator) -> None:
    """linalg.c's smallest eigenvalue of symmetric matrices (graded, indefinite) is eigvalsh's."""
    from pinadapt.control.compiled import load_engine

    library, _ = load_engine()
    function = library.pinadapt_min_eigenvalue
    function.restype = ctypes.c_double
    function.argtypes = [ctypes.c_longlong, ctypes.c_void_p, ctypes.c_void_p]
    for n in (1, 2, 6, 43):
        for scale in (1.0, 1e-3, 1e4):
            A = rng.normal(size=(n, n))
            A = A @ A.T + scale * np.diag(np.logspace(-3, 3, n))
            if n > 2 and scale == 1e4:
                A = A - 2e3 * np.eye(n)  # indefinite
            work = np.zeros(n * n + 4 * n)
            A = np.ascontiguousarray(A)
            found = function(n, A.ctypes.data, work.ctypes.data)
            expected = np.linalg.eigvalsh(A)[0]
            assert found == pytest.approx(expected, rel=1e-12, abs=1e-12 * np.abs(A).max())


def test_a_source_is_read_again_when_it_changes(tmp_path: Path) -> None:
    """codegen.source remembers a C file's text until the file changes."""
    from pinadapt import codegen

    (tmp_path / "c").mkdir()
    file = tmp_path / "c" / "part.c"
    file.write_text("int a;\n")
    module = str(tmp_path / "module.py")
    assert codegen.source(module, "part.c") == "int a;\n"
    file.write_text("int a, b;\n")
    assert codegen.source(module, "part.c") == "int a, b;\n"
