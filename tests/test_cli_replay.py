"""``pinadapt replay`` as a real process: a real SIGINT during the simulation."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from _processes import alive, children
from pinadapt.cli.output import read_result_csv

#: The CLI in a child process that prints one line when its simulation reports progress.
_CHILD = textwrap.dedent(
    """
    import dataclasses
    import sys
    import pinadapt.simulation.experiment as experiment
    from pinadapt.cli.main import main

    real = experiment.simulate

    def simulate(*args, **kwargs):
        report = kwargs["options"].progress

        def progress(done, steps):
            if report is not None:
                report(done, steps)
            if not progress.told:
                progress.told = True
                print("simulating", flush=True)

        progress.told = False
        kwargs["options"] = dataclasses.replace(kwargs["options"], progress=progress)
        return real(*args, **kwargs)

    experiment.simulate = simulate
    sys.exit(main(sys.argv[1:]))
    """
)


def test_real_sigint_stops_cleanly(tmp_path: Path) -> None:
    """A real SIGINT to a long `replay` process, sent once it simulates, exits 130 with a log."""
    process = subprocess.Popen(
        [
            *(sys.executable, "-c", _CHILD, "replay", "--t-final", "3600"),
            *("--dt", "0.001", "--out", str(tmp_path), "--quiet"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None
    line = process.stdout.readline()  # waits until the simulation runs (imports are done)
    assert line.strip() == "simulating", process.communicate()
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=600)  # a guard against a hang, not a budget
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["partial"] is True
    assert summary["reason"] == "interrupted"
    columns = read_result_csv(tmp_path / "results.csv")
    rows = np.column_stack(list(columns.values()))
    assert 0.0 <= rows[-1, 0] < 3600.0
    assert np.all(np.isfinite(rows))


def _shown(line: str) -> str:
    """``line`` as a terminal shows it: combining marks (θ̂'s hat) take no column."""
    import unicodedata

    return "".join(c for c in line if not unicodedata.combining(c))


def test_physical_side_by_side_columns_line_up(tmp_path: Path) -> None:
    """Every row of `replay --physical`'s table, θ̂'s included, starts its columns alike."""
    import contextlib
    import io

    from pinadapt.cli.main import main

    stdout = io.StringIO()
    argv = ["replay", "--physical", "--t-final", "3.2", "--dt", "0.004", "--out", str(tmp_path)]
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == 0
    lines = [_shown(x) for x in stdout.getvalue().splitlines()]
    start = next(i for i, x in enumerate(lines) if "lesson (exact, θ-space)" in x)
    header, rows = lines[start], lines[start + 1 : start + 6]
    assert rows[-1].startswith("final θ (lesson coords)")
    left, right = header.index("lesson"), header.index("physical")
    for row in rows:
        assert row[left - 1] == " " != row[left], row
        assert row[right - 1] == " " != row[right], row


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
def test_sigterm_ends_replay_and_its_plot_worker(tmp_path: Path) -> None:
    """SIGTERM ends `pinadapt replay` with 143 and takes its plot worker along."""
    process = subprocess.Popen(
        [sys.executable, "-m", "pinadapt", "replay", "--t-final", "60", "--out", str(tmp_path)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 30
        while not workers and time.monotonic() < deadline:
            workers = children(process.pid)
            time.sleep(0.05)
        assert workers, "no plot worker started"
        time.sleep(1.0)  # the command is simulating now
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=30) == 143
        deadline = time.monotonic() + 10
        while any(map(alive, workers)) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(map(alive, workers)), "the plot worker outlived `pinadapt replay`"
    finally:
        for pid in [process.pid, *workers]:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        process.communicate()
