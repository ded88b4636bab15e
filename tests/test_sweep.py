"""Sweeps on a real Dask cluster: rows equal to ``pinadapt run``, resuming, failures, Ctrl-C.

One local cluster of 2 worker processes serves the module (the machine has 2 cores); the
scenarios are 0.3 s of the planar 2R. The test that kills a worker comes last (its nanny
restarts it, but not necessarily before the module ends). Waits are on conditions; the
deadlines only stop a broken test from hanging.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("distributed")

import pinadapt
from pinadapt.cli.main import main
from pinadapt.scenario import FIGURES
from pinadapt.sweeps.runner import execute, local_client
from pinadapt.sweeps.spec import SweepSpec

pytestmark = pytest.mark.slow  # starts local Dask clusters

GRID = """robot = "planar_2r"
t_final = 0.3
payload_time = 0.1

[grid]
payload_mass = [0.2, 0.5]
adaptation_rate = [0.5, 2.0]
"""
#: Only this figure differs between identical runs.
TIMED = "wall_time_s"
#: Generous bound on a condition wait, so that a broken test fails instead of hanging.
HANG = 600.0


def _call(argv: list[str]) -> tuple[int, str, str]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def _rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "sweep.csv").open(encoding="utf-8", newline="") as file:
        return list(csv.DictReader(file))


def _untimed(row: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in row.items() if k != TIMED}


def _wait(condition: Any, what: str) -> None:
    deadline = time.monotonic() + HANG
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.05)


def _env() -> dict[str, str]:
    src = str(Path(pinadapt.__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": src}


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    """A local cluster of 2 worker processes (the default kind of ``pinadapt sweep``)."""
    with local_client(2) as own:
        own.wait_for_workers(2)
        yield own


@pytest.fixture(scope="module")
def grid_sweep(client: Any, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The 2 x 2 grid run by ``pinadapt sweep --scheduler`` on the shared cluster."""
    folder = tmp_path_factory.mktemp("grid")
    sweep_file = folder / "grid.toml"
    sweep_file.write_text(GRID, encoding="utf-8")
    out = folder / "out"
    code, _, stderr = _call(
        ["sweep", str(sweep_file), "--scheduler", client.scheduler.address, "--out", str(out),
         "--keep-runs", "--quiet"]
    )  # fmt: skip
    assert code == 0, stderr
    return sweep_file, out


def test_grid_rows_equal_pinadapt_run(grid_sweep: tuple[Path, Path], tmp_path: Path) -> None:
    """Each of the 4 rows is what `pinadapt run` gives with its settings, to the last bit."""
    _, out = grid_sweep
    rows = _rows(out)
    assert len(rows) == 4
    assert {(r["payload_mass"], r["adaptation_rate"]) for r in rows} == {
        (m, g) for m in ("0.2", "0.5") for g in ("0.5", "2.0")
    }
    for row in rows:
        assert row["status"] == "ok", row["message"]
        settings = json.loads(row["settings"])
        robot = settings.pop("robot")
        config = tmp_path / f"{row['id']}.toml"
        config.write_text("".join(f"{k} = {v!r}\n" for k, v in settings.items()), "utf-8")
        run_out = tmp_path / row["id"]
        code, _, stderr = _call(
            ["run", robot, "--config", str(config), "--out", str(run_out), "--quiet"]
        )
        assert code == 0, stderr
        summary = json.loads((run_out / "summary.json").read_text(encoding="utf-8"))
        for name in FIGURES:
            if name != TIMED:
                value = float(row[name]) if row[name] else math.nan  # unknown: an empty cell
                expected = summary["figures"][name]  # unknown: null
                expected = math.nan if expected is None else expected
                assert value == expected or (math.isnan(value) and math.isnan(expected)), name
        kept = out / "runs" / row["id"]
        assert (kept / "results.csv").read_bytes() == (run_out / "results.csv").read_bytes()
        kept_summary = json.loads((kept / "summary.json").read_text(encoding="utf-8"))
        for data in (summary, kept_summary):
            data.pop("wall_time_s")
            data["figures"].pop(TIMED)
        # `run` adds keys of its own (law, windows, excitation, backend, robot options); every
        # key the kept run writes is `run`'s, with the same value.
        assert {key: summary[key] for key in kept_summary} == kept_summary


def test_rerun_does_no_work(grid_sweep: tuple[Path, Path], client: Any) -> None:
    """Running the same sweep again submits no task and leaves sweep.csv untouched."""
    sweep_file, out = grid_sweep
    before = (out / "sweep.csv").read_bytes()

    def transitions() -> int:
        return client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.transition_counter)

    count = transitions()
    code, stdout, stderr = _call(["sweep", str(sweep_file), "--out", str(out)])
    assert code == 0, stderr
    assert "4 scenarios already done; running the other 0" in stdout
    assert (out / "sweep.csv").read_bytes() == before
    assert transitions() == count
    table = pinadapt.sweep(sweep_file, client, out=out)
    assert transitions() == count
    assert sorted(table["id"]) == sorted(r["id"] for r in _rows(out))


def test_diverging_and_failing_scenarios_are_rows(client: Any, tmp_path: Path) -> None:
    """A huge adaptation rate is a diverged row, a negative one an error row; the rest run."""
    spec = {"robot": "planar_2r", "t_final": 0.3, "grid": {"adaptation_rate": [1.0, 1e6, -1.0]}}
    table = pinadapt.sweep(spec, client, out=tmp_path)
    status = dict(zip(table["adaptation_rate"], table["status"], strict=True))
    assert status == {1.0: "ok", 1e6: "diverged", -1.0: "error"}
    messages = dict(zip(table["status"], table["message"], strict=True))
    assert "diverged at t =" in messages["diverged"]
    assert "'adaptation_rate' must be > 0" in messages["error"]
    assert len(_rows(tmp_path)) == 3
    assert (tmp_path / "sweep.png").stat().st_size > 0


def test_parquet_with_pyarrow(grid_sweep: tuple[Path, Path], client: Any) -> None:
    """With pyarrow, sweep.parquet holds the same table as sweep.csv."""
    pq = pytest.importorskip("pyarrow.parquet")
    sweep_file, out = grid_sweep
    pinadapt.sweep(sweep_file, client, out=out)
    table = pq.read_table(out / "sweep.parquet").to_pydict()
    rows = _rows(out)
    assert sorted(table["id"]) == sorted(r["id"] for r in rows)
    by_id = {r["id"]: float(r["rms_after"]) for r in rows}
    assert dict(zip(table["id"], table["rms_after"], strict=True)) == by_id


def test_dry_run_prints_the_count_and_first_scenarios(tmp_path: Path) -> None:
    """--dry-run starts no cluster: it prints the count and the first resolved scenarios."""
    sweep_file = tmp_path / "grid.toml"
    sweep_file.write_text(GRID, encoding="utf-8")
    code, stdout, stderr = _call(["sweep", str(sweep_file), "--dry-run", "--out", str(tmp_path)])
    assert code == 0, stderr
    lines = stdout.splitlines()
    assert lines[0].startswith("4 scenarios (grid 2 × 2)")
    assert lines[1] == "swept: payload_mass, adaptation_rate"
    spec = SweepSpec.from_file(sweep_file)
    assert [line.split()[0] for line in lines[2:]] == spec.ids()
    assert not (tmp_path / "sweep.csv").exists()


def test_workers_and_scheduler_exclude_each_other(tmp_path: Path) -> None:
    """--workers (local cluster) with --scheduler is a usage error, exit 2."""
    code, _, stderr = _call(
        ["sweep", "x.toml", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]
    )
    assert code == 2
    assert "not allowed with argument" in stderr


def test_without_dask_the_error_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without dask.distributed, a sweep says which extra installs it."""
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now fails
    with pytest.raises(pinadapt.MissingDependencyError, match=r"pinadapt\[sweep\]"):
        pinadapt.sweep({"robot": "planar_2r", "t_final": 0.3, "grid": {"seed": [1]}})


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_unreachable_scheduler_is_a_clear_error(tmp_path: Path) -> None:
    """A scheduler address where nothing listens fails after the timeout, with one line."""
    sweep_file = tmp_path / "grid.toml"
    sweep_file.write_text(GRID, encoding="utf-8")
    address = f"tcp://127.0.0.1:{_free_port()}"
    code, _, stderr = _call(
        ["sweep", str(sweep_file), "--scheduler", address, "--connect-timeout", "1",
         "--out", str(tmp_path / "out")]
    )  # fmt: skip
    assert code == 1
    assert stderr.startswith(
        f"pinadapt: error: Dask scheduler {address}: cannot connect within 1 s"
    )
    assert len(stderr.strip().splitlines()) == 1


def test_same_rows_on_dask_scheduler_and_workers(
    grid_sweep: tuple[Path, Path], tmp_path: Path
) -> None:
    """`dask scheduler` + two `dask worker` processes on 127.0.0.1 give the same rows."""
    sweep_file, local_out = grid_sweep
    scheduler_file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": _env()}
    processes = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(scheduler_file)],
            **quiet,
        )
    ]  # fmt: skip
    try:
        _wait(scheduler_file.exists, "the scheduler file")
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    [*dask, "worker", "--scheduler-file", str(scheduler_file), "--host",
                     "127.0.0.1", "--nthreads", "1", "--no-dashboard"],
                    **quiet,
                )
            )  # fmt: skip
        address = json.loads(scheduler_file.read_text(encoding="utf-8"))["address"]
        from distributed import Client

        with Client(address, set_as_default=False) as remote:
            remote.wait_for_workers(2)
        out = tmp_path / "out"
        code, _, stderr = _call(
            ["sweep", str(sweep_file), "--scheduler", address, "--out", str(out), "--quiet"]
        )
        assert code == 0, stderr
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
    local = sorted(map(_untimed, _rows(local_out)), key=lambda r: r["id"])
    remote_rows = sorted(map(_untimed, _rows(out)), key=lambda r: r["id"])
    assert remote_rows == local
    assert all(process.poll() is not None for process in processes)


def test_ctrl_c_keeps_rows_exits_130_and_resumes(client: Any, tmp_path: Path) -> None:
    """SIGINT mid-sweep: exit 130, only whole rows; the same sweep then does only the rest."""
    sweep_file = tmp_path / "long.toml"
    sweep_file.write_text(
        'robot = "planar_2r"\nt_final = 0.3\n[grid]\nseed = [' + ", ".join(map(str, range(10)))
        + "]\n",
        encoding="utf-8",
    )  # fmt: skip
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "pinadapt", "sweep", str(sweep_file), "--workers", "1",
         "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=_env(),
    )  # fmt: skip
    try:
        _wait(lambda: (out / "sweep.csv").exists() and len(_rows(out)) >= 1, "a first row")
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=HANG)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, stderr
    assert "sweep interrupted" in stderr
    assert (out / "sweep.csv").read_bytes().endswith(b"\n")
    first = _rows(out)
    assert 1 <= len(first) < 10
    done: list[str] = []
    table = execute(
        SweepSpec.from_file(sweep_file), client, out=out, on_row=lambda r: done.append(r["id"])
    ).table()
    assert len(done) == 10 - len(first)
    assert not set(done) & {r["id"] for r in first}
    assert sorted(table["id"]) == sorted(r["id"] for r in _rows(out))
    assert len(_rows(out)) == 10


def test_a_killed_worker_loses_and_duplicates_nothing(client: Any, tmp_path: Path) -> None:
    """SIGKILL of a worker busy with a scenario: its task reruns, every id is one row."""
    spec = SweepSpec.from_mapping(
        {"robot": "planar_2r", "t_final": 0.3, "grid": {"seed": list(range(6))}}
    )
    killed: list[int] = []

    def kill_a_busy_worker(row: Any) -> None:
        if killed:
            return
        busy = [address for address, keys in client.processing().items() if keys]
        if not busy:
            return
        pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    outcome = execute(spec, client, out=tmp_path, on_row=kill_a_busy_worker)
    assert killed, "no worker was busy when a row arrived"
    rows = _rows(tmp_path)
    assert sorted(r["id"] for r in rows) == sorted(spec.ids())  # each id once
    assert all(r["status"] == "ok" for r in rows), [r["message"] for r in rows]
    assert len(outcome.rows) == 6
    assert killed[0] not in client.run(os.getpid).values()
