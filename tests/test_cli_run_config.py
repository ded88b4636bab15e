"""``pinadapt run`` driven by a TOML config: every setting reaches the experiment."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from _chains import load_example
from pinadapt.cli.main import main
from pinadapt.cli.output import read_result_csv
from pinadapt.scenario import experiment_options
from pinadapt.simulation.experiment import arm_experiment
from pinadapt.simulation.options import PayloadOptions

TUNING = {
    "amplitude": 0.3,
    "base_frequency": 0.8,
    "harmonics": 2,
    "bandwidth": 4.0,
    "damping_rate": 15.0,
    "adaptation_rate": 2.0,
    "initial_scale": 0.9,
    "seed": 3,
}


def test_toml_config_sets_every_run_option(tmp_path: Path) -> None:
    """A run from a TOML with every key equals the same arm_experiment run through the API."""
    pytest.importorskip("meshcat")
    out, page = tmp_path / "out", tmp_path / "run.html"
    lines = [
        f'out = "{out}"',
        "t_final = 0.3",
        "dt = 0.002",
        "payload_mass = 1.5",
        'payload_link = "link2"',
        "payload_com = [0.2, 0.0, 0.0]",
        "payload_time = 0.1",
        f'html = "{page}"',
        "log_every = 5",
        "quiet = true",
        *(f"{key} = {value}" for key, value in TUNING.items()),
    ]
    config = tmp_path / "run.toml"
    config.write_text("\n".join(lines) + "\n", encoding="utf-8")
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["run", "planar_2r", "--config", str(config)])
    assert code == 0, stderr.getvalue()
    assert "wall time" not in stdout.getvalue()  # quiet
    assert page.is_file()
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["payload"] == {"mass": 1.5, "link": "link2", "com": [0.2, 0.0, 0.0], "time": 0.1}
    assert (summary["dt"], summary["steps"]) == (0.002, 150)
    columns = read_result_csv(out / "results.csv")
    ex = arm_experiment(
        load_example("planar_2r"),
        t_final=0.3,
        dt=0.002,
        **experiment_options(TUNING),
        payload=PayloadOptions(mass=1.5, link="link2", com=(0.2, 0.0, 0.0), time=0.1),
    )
    names, rows = ex.run(log_every=5).table()
    assert list(columns) == names
    assert rows.shape[0] == 31
    np.testing.assert_allclose(np.column_stack(list(columns.values())), rows, rtol=1e-12, atol=0)
