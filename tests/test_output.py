"""Output files: atomic writes, full-precision CSV, JSON, plots, and unwritable folders."""

from __future__ import annotations

import errno
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from pinadapt import OutputError, _files
from pinadapt.cli import output as out
from pinadapt.lesson.experiment import lesson_experiment
from pinadapt.simulation.loop import SimulationResult


@pytest.fixture(scope="module")
def short_run() -> SimulationResult:
    """Half a second of the lesson's run."""
    return lesson_experiment(t_final=0.5).run()


def _only(folder: Path, *names: str) -> None:
    """``folder`` holds exactly ``names`` (no temporary files left over)."""
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)


def test_write_csv_round_trips_exactly(tmp_path: Path) -> None:
    """write_csv writes a header and '%.17g' numbers that read back bit for bit."""
    rng = np.random.default_rng(3)
    rows = np.column_stack([np.arange(5) * 0.1, rng.standard_normal((5, 2)) * 1e-7, [1e300] * 5])
    path = out.write_csv(tmp_path / "table.csv", ["t", "a", "b", "c"], rows)
    assert path == tmp_path / "table.csv"
    assert path.read_text(encoding="utf-8").splitlines()[0] == "t,a,b,c"
    columns = out.read_result_csv(path)
    assert list(columns) == ["t", "a", "b", "c"]
    np.testing.assert_array_equal(np.column_stack(list(columns.values())), rows)
    _only(tmp_path, "table.csv")


def test_write_result_csv(tmp_path: Path, short_run: SimulationResult) -> None:
    """A run's table is written with or without the V column and reads back exactly."""
    with_v = out.read_result_csv(out.write_result_csv(tmp_path / "a.csv", short_run))
    without = out.read_result_csv(
        out.write_result_csv(tmp_path / "b.csv", short_run, lyapunov=False)
    )
    assert list(with_v)[-1] == "V"
    assert "V" not in without
    assert list(without) == short_run.table(lyapunov=False)[0]
    for name, column in short_run.columns().items():
        np.testing.assert_array_equal(with_v[name], column)
    _only(tmp_path, "a.csv", "b.csv")


def test_atomic_open_replaces_and_cleans_up(tmp_path: Path) -> None:
    """atomic_open replaces an existing file and leaves no temporary file behind."""
    target = tmp_path / "file.txt"
    target.write_text("old", encoding="utf-8")
    with out.atomic_open(target) as file:
        file.write("new")
        assert target.read_text(encoding="utf-8") == "old"  # not visible until done
    assert target.read_text(encoding="utf-8") == "new"
    with out.atomic_open(tmp_path / "blob.bin", "wb") as file:
        file.write(b"\x00\x01")
    assert (tmp_path / "blob.bin").read_bytes() == b"\x00\x01"
    _only(tmp_path, "file.txt", "blob.bin")


def test_files_get_the_usual_permissions(tmp_path: Path) -> None:
    """Written files get 0666 minus the umask (not mkstemp's private 0600)."""
    previous = os.umask(0o022)
    try:
        path = out.write_json(tmp_path / "s.json", {"a": 1})
    finally:
        os.umask(previous)
    assert path.stat().st_mode & 0o777 == 0o644


def test_failure_while_writing_keeps_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An OS error inside atomic_open raises OutputError and leaves the old file intact."""
    target = tmp_path / "results.csv"
    target.write_text("previous results\n", encoding="utf-8")

    def full_disk(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(_files.os, "fsync", full_disk)
    with pytest.raises(OutputError) as info:
        out.write_csv(target, ["t", "x"], np.ones((10, 2)))
    assert info.value.path == target
    assert "No space left" in str(info.value)
    assert target.read_text(encoding="utf-8") == "previous results\n"
    _only(tmp_path, "results.csv")


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt()])
def test_exception_inside_atomic_open_propagates(tmp_path: Path, error: BaseException) -> None:
    """Any other exception (even Ctrl-C) propagates unchanged and discards the partial file."""
    target = tmp_path / "summary.json"
    target.write_text("{}", encoding="utf-8")

    def write_then_fail() -> None:
        with out.atomic_open(target) as file:
            file.write('{"partial": ')
            raise error

    with pytest.raises(type(error)):
        write_then_fail()
    assert target.read_text(encoding="utf-8") == "{}"
    _only(tmp_path, "summary.json")


def test_atomic_open_in_a_missing_folder(tmp_path: Path) -> None:
    """Writing into a folder that does not exist raises OutputError."""
    with pytest.raises(OutputError):
        out.write_json(tmp_path / "missing" / "s.json", {})


def test_prepare_directory(tmp_path: Path) -> None:
    """prepare_directory creates nested folders and accepts existing ones, leaving them empty."""
    folder = out.prepare_directory(tmp_path / "a" / "b")
    assert folder.is_dir()
    assert folder == tmp_path / "a" / "b"
    assert out.prepare_directory(str(folder)) == folder
    _only(folder)


def test_prepare_directory_under_a_file(tmp_path: Path) -> None:
    """A folder path under a regular file cannot be created: OutputError names the path."""
    blocker = tmp_path / "plain-file"
    blocker.write_text("x", encoding="utf-8")
    for path in (blocker / "sub", blocker):
        with pytest.raises(OutputError) as info:
            out.prepare_directory(path)
        assert info.value.path == path
        assert str(path) in str(info.value)


def test_write_json_is_strict_json(tmp_path: Path) -> None:
    """NaN and inf become null; NumPy arrays, scalars and paths become plain JSON."""
    data = {
        "nan": math.nan,
        "inf": np.float64(np.inf),
        "array": np.array([1.5, np.nan]),
        "int": np.int64(3),
        "nested": {"t": (1, 2.0)},
        "path": tmp_path,
        "none": None,
    }
    path = out.write_json(tmp_path / "s.json", data)
    text = path.read_text(encoding="utf-8")
    assert "NaN" not in text
    assert "Infinity" not in text
    assert json.loads(text) == {
        "nan": None,
        "inf": None,
        "array": [1.5, None],
        "int": 3,
        "nested": {"t": [1, 2.0]},
        "path": str(tmp_path),
        "none": None,
    }


def test_read_result_csv_errors(tmp_path: Path) -> None:
    """Missing, malformed or inconsistent tables raise OutputError."""
    with pytest.raises(OutputError):
        out.read_result_csv(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x\n0,abc\n", encoding="utf-8")
    with pytest.raises(OutputError):
        out.read_result_csv(bad)
    mismatch = tmp_path / "mismatch.csv"
    mismatch.write_text("t,x,y\n0,1\n1,2\n", encoding="utf-8")
    with pytest.raises(OutputError, match="disagree"):
        out.read_result_csv(mismatch)


def test_plots_are_pngs(tmp_path: Path, short_run: SimulationResult) -> None:
    """The tracking and parameter plots are written as PNG files, atomically."""
    tracking = out.plot_tracking(tmp_path / "tracking.png", short_run, title="t")
    parameters = out.plot_parameters(tmp_path / "parameters.png", short_run)
    for path in (tracking, parameters):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    _only(tmp_path, "tracking.png", "parameters.png")


def test_plot_thinning() -> None:
    """Plots keep at most about PLOT_POINTS points per curve and always the last one."""
    from pinadapt.plots.style import thin

    for size in (1, 10, out.PLOT_POINTS, out.PLOT_POINTS + 1, 8001, 10**6):
        index = thin(size)
        assert index[0] == 0
        assert index[-1] == size - 1
        assert index.size <= out.PLOT_POINTS + 1
        assert np.all(np.diff(index) > 0)


def test_a_run_log_unpickles_without_pinocchio(short_run: SimulationResult) -> None:
    """What the plot worker receives loads where neither Pinocchio nor the simulation is."""
    import pickle
    import subprocess
    import sys

    from pinadapt.plots.run import RunLog

    log = RunLog.of(short_run)
    np.testing.assert_array_equal(log.e, short_run.e)
    assert log.nv == short_run.nv
    assert RunLog.of(log) is log
    code = (
        "import pickle, sys; log = pickle.loads(sys.stdin.buffer.read()); "
        "print(log.theta_hat.shape, 'pinocchio' in sys.modules, "
        "'pinadapt.simulation.loop' in sys.modules)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], input=pickle.dumps(log), capture_output=True, check=True
    )
    assert done.stdout.decode().split() == ["(501,", "5)", "False", "False"]


#: A single-threaded process for the worker's tests: pytest-xdist's workers run threads, in
#: which the plot worker does not fork (see PlotWorker).
FRESH = """
import functools, pickle, sys, time
from pathlib import Path
from pinadapt.cli import output as out
run, folder = pickle.loads(Path(sys.argv[1]).read_bytes()), Path(sys.argv[2])
"""


def _in_a_fresh_process(tmp_path: Path, run: SimulationResult, code: str) -> list[str]:
    """``code`` run after :data:`FRESH` in a new interpreter (``run``, ``folder`` given)."""
    import pickle
    import subprocess
    import sys

    data = tmp_path / "run.pickle"
    data.write_bytes(pickle.dumps(run))
    command = [sys.executable, "-c", FRESH + code, str(data), str(tmp_path)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the plot worker needs fork")
def test_the_worker_draws_what_this_process_draws(
    tmp_path: Path, short_run: SimulationResult
) -> None:
    """The worker's figures, drawn side by side, are this process's; its failure raises here."""
    code = """
from pinadapt.plots.run import plot_run
from pinadapt import OutputError
here, there = folder / "here", folder / "there"
here.mkdir(); there.mkdir()
plot_run(here, run, "lesson", out.PlotInfo())
with out.PlotWorker() as worker:
    print(worker._pool is not None)
    worker.plot(there, run, "lesson")()
    try:
        worker.plot(folder / "missing", run, "lesson")()
    except OutputError:
        print("raised")
for name in ("tracking.png", "parameters.png"):
    print((there / name).read_bytes() == (here / name).read_bytes())
"""
    assert _in_a_fresh_process(tmp_path, short_run, code) == ["True", "raised", "True", "True"]


def test_plots_start_before_the_commands_that_draw_them() -> None:
    """The command line starts the plot worker for replay and run only, and hands it over."""
    started = out.plots_started(["--debug", "replay", "--quiet"])
    with started, out.plot_worker() as first, out.plot_worker() as second:
        assert first is second  # the started worker, not a new one
    with out.plots_started(["info", "panda"]), out.plot_worker() as worker:
        assert worker is not first


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the plot worker needs fork")
def test_extra_drawings_and_a_worker_that_did_not_start(
    tmp_path: Path, short_run: SimulationResult
) -> None:
    """Extra drawings are drawn beside the run's; a worker that failed to start draws here."""
    code = """
note = folder / "note.txt"
extra = [functools.partial(Path.write_text, note, "drawn")]
with out.PlotWorker(preload=("pinadapt.no_such_module",)) as broken:
    broken.plot(folder, run, "lesson", extra=extra)()
print(note.read_text(), sorted(p.name for p in folder.glob("*.png")))
"""
    found = _in_a_fresh_process(tmp_path, short_run, code)
    assert found == ["drawn", "['parameters.png',", "'tracking.png']"]


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the plot worker needs fork")
def test_closing_stops_a_busy_worker(tmp_path: Path, short_run: SimulationResult) -> None:
    """close() ends a worker that is still drawing (an interrupted command does not wait)."""
    code = """
worker = out.PlotWorker()
worker.plot(folder, run, "lesson", extra=[functools.partial(time.sleep, 60.0)])
processes = list(worker._pool._processes.values())
worker.close()
deadline = time.monotonic() + 10.0
while any(p.is_alive() for p in processes) and time.monotonic() < deadline:
    time.sleep(0.05)
print(len(processes), any(p.is_alive() for p in processes))
"""
    assert _in_a_fresh_process(tmp_path, short_run, code) == ["1", "False"]


def test_no_fork_beside_other_threads(tmp_path: Path, short_run: SimulationResult) -> None:
    """A process that runs another thread draws the plots itself (a fork could deadlock)."""
    import threading

    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        with out.PlotWorker() as worker:
            assert worker._pool is None
            worker.plot(tmp_path, short_run, "lesson")()
    finally:
        stop.set()
        other.join()
    _only(tmp_path, "tracking.png", "parameters.png")


def test_drawings_without_a_fork_are_drawn_here(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Where no process can be forked, every drawing is drawn in the calling process."""
    import functools

    def no_fork() -> int:
        raise BlockingIOError("no processes left")

    monkeypatch.setattr(os, "fork", no_fork)
    files = [tmp_path / f"{k}.txt" for k in range(3)]
    out._side_by_side([functools.partial(Path.write_text, f, "drawn") for f in files])
    assert [f.read_text() for f in files] == ["drawn"] * 3


def test_help_starts_no_worker() -> None:
    """``replay --help`` starts no plot worker (it plots nothing)."""
    with out.plots_started(["replay", "--help"]):
        assert not out._started


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the plot worker needs fork")
def test_a_worker_stopped_at_once_does_not_run_this_process_code(
    tmp_path: Path, short_run: SimulationResult
) -> None:
    """A worker stopped at once dies, not raising SystemExit in its copy of the command."""
    # A command catching SystemExit as pytest does: a copy that caught it would run on and print
    # (seen once in the suite, a copied xdist worker that outlived it; the race is narrow).
    code = """
from pinadapt._interrupts import sigterm_exits
with sigterm_exits():
    for _ in range(20):
        try:
            out.PlotWorker().close()
        except SystemExit:
            print("caught")
print("done")
"""
    assert _in_a_fresh_process(tmp_path, short_run, code) == ["done"]
