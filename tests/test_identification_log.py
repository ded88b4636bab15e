"""Reading logs: formats, column names and maps, repeated times, gaps, and every bad input."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from _identification import clean_log, write_csv
from pinadapt import LogError, Robot, arm_experiment, read_log
from pinadapt.cli.output import write_result_csv
from pinadapt.exceptions import ConfigError
from pinadapt.identification import ColumnMap, Log, combine


@pytest.fixture(scope="module")
def log2r(planar_2r: Robot) -> Log:
    """A short clean log of the 2R arm with velocities."""
    return clean_log(planar_2r, 1.0, rate=200.0)


def _text(path: Path, header: str, rows: list[str]) -> Path:
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _same(a: Log, b: Log) -> None:
    np.testing.assert_allclose(a.t, b.t)
    np.testing.assert_allclose(a.q, b.q)
    np.testing.assert_allclose(a.tau, b.tau)
    if a.qdot is None:
        assert b.qdot is None
    else:
        np.testing.assert_allclose(a.qdot, b.qdot)


def test_reads_a_pinadapt_run(planar_2r: Robot, tmp_path: Path) -> None:
    """A ``pinadapt run`` results.csv (as the command writes it) is a valid log."""
    result = arm_experiment(planar_2r, t_final=2.0).run(log_every=5, backend="python")
    write_result_csv(tmp_path / "results.csv", result)  # what `pinadapt run` writes
    log = read_log(tmp_path / "results.csv", planar_2r)
    np.testing.assert_allclose(log.t, result.t)
    np.testing.assert_allclose(log.q, result.q)
    np.testing.assert_allclose(log.qdot, result.qdot)
    np.testing.assert_allclose(log.tau, result.tau)
    assert log.segments == ((0, result.t.size),)
    assert log.joint_names == planar_2r.joint_names


@pytest.mark.slow  # `pinadapt run` draws its plots: about 15 s
def test_reads_the_output_of_the_run_command(planar_2r: Robot, tmp_path: Path) -> None:
    """`pinadapt run planar_2r --t-final 2 --out DIR` writes a results.csv that read_log reads."""
    from pinadapt.cli.main import main

    assert main(["run", "planar_2r", "--t-final", "2", "--out", str(tmp_path), "--quiet"]) == 0
    log = read_log(tmp_path / "results.csv", planar_2r)
    assert log.qdot is not None
    assert log.t[-1] == pytest.approx(2.0)
    assert log.segments == ((0, log.samples),)


@pytest.mark.parametrize("kind", ["csv", "tsv", "txt", "gz", "npz", "npz2d"])
def test_formats_give_the_same_log(kind: str, log2r: Log, planar_2r: Robot, tmp_path: Path) -> None:
    """CSV, TSV, whitespace text, gzip and both .npz layouts read to the same samples."""
    if kind == "npz":
        path = tmp_path / "log.npz"
        columns = {"t": log2r.t} | {f"q{i + 1}": log2r.q[:, i] for i in range(2)}
        columns |= {f"qdot{i + 1}": log2r.qdot[:, i] for i in range(2)}  # type: ignore[index]
        columns |= {f"tau{i + 1}": log2r.tau[:, i] for i in range(2)}
        np.savez(path, **columns)
    elif kind == "npz2d":
        path = tmp_path / "log.npz"
        np.savez(path, t=log2r.t, q=log2r.q, qdot=log2r.qdot, tau=log2r.tau)
    elif kind == "gz":
        plain = write_csv(tmp_path / "plain.csv", log2r)
        path = tmp_path / "log.csv.gz"
        path.write_bytes(gzip.compress(plain.read_bytes()))
    else:
        delimiter = {"csv": ",", "tsv": "\t", "txt": "  "}[kind]
        path = write_csv(tmp_path / f"log.{kind}", log2r, delimiter=delimiter)
    _same(log2r, read_log(path, planar_2r))


def test_joint_name_columns(log2r: Log, planar_2r: Robot, tmp_path: Path) -> None:
    """Columns named ``<joint>`` (positions), ``<joint>.qdot`` and ``<joint>.tau`` are found."""
    names = ["time", "joint1", "joint2.q", "joint1.qdot", "joint2.qdot", "joint1.tau", "joint2.tau"]
    path = write_csv(tmp_path / "log.csv", log2r, names=names)
    _same(log2r, read_log(path, planar_2r))


def test_column_map(log2r: Log, planar_2r: Robot, tmp_path: Path) -> None:
    """A column map names the time (in ms), patterns and lists of other names."""
    names = ["stamp_ms", "pos_0", "pos_1", "tau_J0", "tau_J1"]
    path = _text(
        tmp_path / "log.csv",
        ",".join(names),
        [
            ",".join(repr(float(v)) for v in (1e3 * t, *q, *tau))
            for t, q, tau in zip(log2r.t, log2r.q, log2r.tau, strict=True)
        ],
    )
    mapping = tmp_path / "columns.toml"
    mapping.write_text(
        'time = "stamp_ms"\ntime_unit = "ms"\nq = "pos_{i0}"\ntau = ["tau_J0", "tau_J1"]\n',
        encoding="utf-8",
    )
    log = read_log(path, planar_2r, columns=mapping)
    np.testing.assert_allclose(log.t, log2r.t)
    np.testing.assert_allclose(log.q, log2r.q)
    np.testing.assert_allclose(log.tau, log2r.tau)
    assert log.qdot is None


def test_repeated_timestamps_are_averaged(planar_2r: Robot, tmp_path: Path) -> None:
    """Rows of the same time become one sample, their mean."""
    rows = ["0,0,0,1,1", "0.01,1,2,3,4", "0.01,3,4,5,6", "0.02,5,6,7,8"]
    log = read_log(_text(tmp_path / "log.csv", "t,q1,q2,tau1,tau2", rows), planar_2r)
    np.testing.assert_array_equal(log.t, [0.0, 0.01, 0.02])
    np.testing.assert_array_equal(log.q[1], [2.0, 3.0])
    np.testing.assert_array_equal(log.tau[1], [4.0, 5.0])


def test_gaps_split_the_log_into_segments(planar_2r: Robot, tmp_path: Path) -> None:
    """A step longer than 20 median steps (or ``gap``) starts a new segment."""
    times = [0.0, 0.01, 0.02, 0.03, 1.0, 1.01, 1.02]
    rows = [f"{t},0,0,0,0" for t in times]
    path = _text(tmp_path / "log.csv", "t,q1,q2,tau1,tau2", rows)
    assert read_log(path, planar_2r).segments == ((0, 4), (4, 7))
    assert read_log(path, planar_2r, gap=2.0).segments == ((0, 7),)


def test_continuous_joints_are_unwrapped(mixed_chain: Robot, tmp_path: Path) -> None:
    """A continuous joint's angle that wraps at ±π is unwrapped."""
    t = np.linspace(0.0, 1.0, 50)
    angle = np.angle(np.exp(1j * 8.0 * t))  # wraps twice
    columns = {"t": t} | {f"q{i + 1}": angle for i in range(mixed_chain.nv)}
    columns |= {f"tau{i + 1}": 0 * t for i in range(mixed_chain.nv)}
    np.savez(tmp_path / "log.npz", **columns)
    log = read_log(tmp_path / "log.npz", mixed_chain)
    continuous = [j.kind == "continuous" for j in mixed_chain.joints]
    for k, is_continuous in enumerate(continuous):
        expected = 8.0 * t if is_continuous else angle
        np.testing.assert_allclose(log.q[:, k], expected, atol=1e-12)


def test_window_split_and_combine(log2r: Log) -> None:
    """Windows keep their samples, a split halves the time span, combining stacks segments."""
    first, second = log2r.split(0.5)
    assert first.t[-1] <= 0.5 < second.t[0]
    assert first.samples + second.samples == log2r.samples
    both = combine([first, second])
    assert both.segments == ((0, first.samples), (first.samples, log2r.samples))
    np.testing.assert_array_equal(both.q, log2r.q)
    assert both.summary()["segments"] == 2


# --------------------------------------------------------------------------- bad inputs
BAD = [
    (
        "T,q1,q2,tau1,tau2",
        ["0,0,0,0,0"] * 3,
        "has no time column: expected one named 't', 'time', 'timestamp' (did you mean 'T'?) "
        '(or name it in a column map: time = "...")',
    ),
    (
        "t,q1,q2,tau1,tau_2",
        ["0,0,0,0,0", "1,0,0,0,0", "2,0,0,0,0"],
        "has no torques for joint 'joint2': expected a column 'tau2' or 'joint2.tau' (did you "
        "mean 'tau_2'?) (or name them in a column map)",
    ),
    (
        "t,q1,q2,q3,tau1,tau2",
        ["0,0,0,0,0,0", "1,0,0,0,0,0", "2,0,0,0,0,0"],
        "has positions of 3 joints (q1..q3); 'planar_2r' has 2 joints (joint1, joint2)",
    ),
    (
        "t,q1,tau1",
        ["0,0,0", "1,0,0", "2,0,0"],
        "has positions of 1 joints (q1); 'planar_2r' has 2 joints (joint1, joint2)",
    ),
    (
        "t,q1,q2,tau1,tau2",
        ["0,0,0,0,0", "0.1,0,0,0,nan", "0.2,0,0,0,0"],
        "column 'tau2' is nan at row 2 (t = 0.1 s): not finite",
    ),
    (
        "t,q1,q2,tau1,tau2",
        ["0,0,0,0,0", "0.1,0,0,0,0", "0.2,inf,0,0,0"],
        "column 'q1' is inf at row 3 (t = 0.2 s): not finite",
    ),
    (
        "t,q1,q2,tau1,tau2",
        ["0,0,0,0,0", "0.1,0,0,0,0", "0.05,0,0,0,0", "0.2,0,0,0,0"],
        "time goes backwards at row 3 (t = 0.05 s after 0.1 s)",
    ),
    ("t,q1,q2,tau1,tau2", ["0,0,0,0,0", "0.1,0,0,0,0"], "has 2 rows; at least 3 are needed"),
    (
        "0,0,0,0,0",
        ["0.1,0,0,0,0", "0.2,0,0,0,0"],
        "has no header: its first line must name the columns (t, q1, ...)",
    ),
    (
        "t,q1,q2,tau1,tau2",
        ["0,0,0,0,0", "0.1,abc,0,0,0", "0.2,0,0,0,0"],
        "row 2, column 'q1': 'abc' is not a number",
    ),
    (
        "t,q1,q2,tau1,tau2",
        ["0,0,0,0,0", "0.1,0,0,0", "0.2,0,0,0,0"],
        "row 2 has 4 fields; the header names 5 columns",
    ),
    (
        "t,q1,q2,qdot1,tau1,tau2",
        ["0,0,0,0,0,0", "1,0,0,0,0,0", "2,0,0,0,0,0"],
        "has velocities for some joints but not for joint2: give all or none",
    ),
    (
        "t,q1,q1,tau1,tau2",
        ["0,0,0,0,0", "1,0,0,0,0", "2,0,0,0,0"],
        "column 'q1' appears more than once in the header",
    ),
]


@pytest.mark.parametrize(("header", "rows", "message"), BAD)
def test_bad_logs_are_refused(
    header: str, rows: list[str], message: str, planar_2r: Robot, tmp_path: Path
) -> None:
    """Each bad log gets one error naming its column, row or joint."""
    path = _text(tmp_path / "bad.csv", header, rows)
    with pytest.raises(LogError) as caught:
        read_log(path, planar_2r)
    assert str(caught.value) == f"log '{path}': {message}"


def test_missing_file(planar_2r: Robot, tmp_path: Path) -> None:
    """A file that does not exist is named."""
    with pytest.raises(LogError, match="no such file"):
        read_log(tmp_path / "none.csv", planar_2r)


def test_column_map_names_an_absent_column(log2r: Log, planar_2r: Robot, tmp_path: Path) -> None:
    """A mapped column the file lacks is named with the closest column and the columns."""
    path = write_csv(tmp_path / "log.csv", log2r)
    columns = ColumnMap(q=("q1", "q_2"))
    with pytest.raises(LogError) as caught:
        read_log(path, planar_2r, columns=columns)
    assert str(caught.value) == (
        f"log '{path}': no column 'q_2' for the positions of joint 'joint2' (did you mean "
        "'q2'?); columns are: t, q1, q2, qdot1, qdot2, tau1, tau2"
    )


def test_column_map_errors() -> None:
    """Unknown keys, wrong types and unknown time units of a column map are refused."""
    with pytest.raises(ConfigError) as caught:
        ColumnMap.from_mapping({"tua": "x"}, "map.toml")
    assert str(caught.value) == (
        "map.toml: unknown key 'tua' (did you mean 'tau'?); keys are: time, time_unit, q, qdot, tau"
    )
    with pytest.raises(ConfigError, match="'q' must be a pattern or a list of column names"):
        ColumnMap.from_mapping({"q": 3}, "map.toml")
    with pytest.raises(ConfigError, match="time_unit 'sec' is not one of s, ms, us, µs, ns"):
        ColumnMap.from_mapping({"time_unit": "sec"}, "map.toml")


def test_combine_refuses_other_joints(log2r: Log) -> None:
    """Logs of different joints are not combined."""
    other = Log(log2r.t, log2r.q, log2r.tau, None, ("a", "b"), log2r.segments, "other")
    with pytest.raises(LogError, match="its joints differ"):
        combine([log2r, other])
