"""The command line's loop options: flags, TOML keys, summary and CSV additions, errors."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from pinadapt.cli.main import main
from pinadapt.cli.output import read_result_csv

pytestmark = pytest.mark.slow  # runs the sampled loop through the command line


def _call(argv: list[str]) -> tuple[int, str, str]:
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(argv)
    return code, stdout.getvalue(), stderr.getvalue()


def test_run_with_loop_keys_in_toml(tmp_path: Path) -> None:
    """TOML loop keys reach the run; summary records them; measured columns come last."""
    config = tmp_path / "loop.toml"
    config.write_text(
        't_final = 0.3\ntrajectory = "sines"\n'
        "control_rate = 500\nposition_noise = 1e-4\nvelocity_filter = 40\n"
        "encoder_counts = 65536\ntorque_limits = {joint1 = 150.0}\nsaturation_aware = true\n"
        "friction = {joint2 = [0.1, 0.2]}\nadapt_friction = true\n",
        encoding="utf-8",
    )
    out = tmp_path / "o"
    code, _, stderr = _call(
        ["run", "planar_2r", "--config", str(config), "--out", str(out), "--quiet"]
    )
    assert code == 0, stderr
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    loop = summary["loop"]
    assert loop["control_rate"] == 500
    assert loop["encoder_counts"] == 65536
    assert loop["torque_limits"] == {"joint1": 150.0}
    assert loop["adapt_friction"] is True
    assert 0.0 <= summary["saturated_fraction"] <= 1.0
    assert len(summary["torque_noise_rms"]) == 2
    columns = list(read_result_csv(out / "results.csv"))
    assert columns[-4:] == ["qMeasured1", "qMeasured2", "qdotMeasured1", "qdotMeasured2"]
    assert columns[-5] == "V"


def test_run_records_every_gain_and_what_the_loop_rule_limited(tmp_path: Path) -> None:
    """A 1 kHz run with a 50 Hz filter prints the lowered κ; summary.json has Λ, K_D and why."""
    out = tmp_path / "g"
    argv = ["run", "planar_2r", "--t-final", "0.2", "--trajectory", "sines", "--out", str(out)]
    code, stdout, stderr = _call([*argv, "--control-rate", "1000", "--velocity-filter", "50"])
    assert code == 0, stderr
    gains = json.loads((out / "summary.json").read_text(encoding="utf-8"))["gains"]
    assert gains["limited"].startswith("damping_rate κ lowered from 200 to ")
    assert f"Gains: {gains['limited']}\n" in stdout
    assert len(gains["K_D"]) == len(gains["Lambda"]) == 2
    assert gains["bandwidth"] == 10.0
    assert gains["gain_margin"] >= 2.0 * 0.999
    assert gains["loop"] == "the 1000 Hz loop with a 50 Hz order-2 velocity filter"


def test_replay_physical_flags(tmp_path: Path) -> None:
    """`replay --physical` takes the loop flags; without them the CSV has no new columns."""
    out = tmp_path / "r"
    argv = ["replay", "--physical", "--t-final", "0.2", "--out", str(out), "--quiet"]
    code, _, stderr = _call([*argv, "--control-rate", "1000", "--torque-limits", "urdf", "--delay"])
    assert code == 0, stderr
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["loop"]["delay"] is True
    assert summary["loop"]["torque_limits"] == "urdf"
    assert summary["torque_noise_rms"] == [0.0, 0.0]
    assert list(read_result_csv(out / "results.csv"))[-1] == "tau2"


@pytest.mark.parametrize(
    ("flags", "fragment"),
    [
        (["--control-rate", "300"], "dt = 0.001 s"),
        (["--control-rate", "1000", "--velocity-filter", "700"], "Nyquist"),
        (["--control-rate", "1000", "--position-noise", "-1"], ">= 0"),
        (["--delay"], "'delay' needs a control rate"),
        (["--delay", "--position-noise", "1e-4"], "'delay', 'position_noise' need a control rate"),
    ],
)
def test_bad_loop_flags_exit_1_with_one_line(
    tmp_path: Path, flags: list[str], fragment: str
) -> None:
    """Each bad loop setting is one stderr line and exit code 1."""
    argv = ["replay", "--physical", "--t-final", "0.01", "--out", str(tmp_path), "--quiet"]
    code, _, stderr = _call([*argv, *flags])
    assert code == 1
    assert fragment in stderr
    assert stderr.count("\n") == 1


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("friction = {elbow = [0.1, 0.2]}\n", "elbow"),
        ("torque_limits = {elbow = 3.0}\n", "elbow"),
        ('torque_limits = "max"\n', "'torque_limits'"),
        ("friction = [0.1]\n", "[viscous, coulomb]"),
    ],
)
def test_bad_loop_keys_in_toml(tmp_path: Path, text: str, fragment: str) -> None:
    """Unknown joint names and malformed loop keys in TOML exit 1 with one line."""
    config = tmp_path / "bad.toml"
    config.write_text('t_final = 0.01\ntrajectory = "sines"\n' + text, encoding="utf-8")
    code, _, stderr = _call(
        ["run", "planar_2r", "--config", str(config), "--out", str(tmp_path / "o"), "--quiet"]
    )
    assert code == 1
    assert fragment in stderr
    assert stderr.count("\n") == 1


def test_lesson_replay_refuses_loop_flags(tmp_path: Path) -> None:
    """The exact lesson replay has no loop options (they apply to --physical)."""
    code, _, stderr = _call(["replay", "--control-rate", "1000", "--out", str(tmp_path)])
    assert code == 1
    assert "'--control-rate' applies only to 'replay --physical'" in stderr
    code, _, stderr = _call(["replay", "--law", "composite", "--delay", "--out", str(tmp_path)])
    assert code == 1
    assert "'--law', '--delay' apply only to 'replay --physical'" in stderr
