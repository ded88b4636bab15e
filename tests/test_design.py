"""Exciting-trajectory design: limits, rest, reproducibility, the 10x claim, clear errors."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from pinadapt import InvalidValueError, Robot
from pinadapt.control.fourier import FourierTrajectory
from pinadapt.control.parameterization import BaseParameterization
from pinadapt.control.trajectory import SumOfSines
from pinadapt.exceptions import NotExcitingError
from pinadapt.excitation.cache import cache_dir, cached_design
from pinadapt.excitation.design import POSITION_MARGIN, ExcitationWarning, excite
from pinadapt.excitation.diagnostics import trajectory_excitation
from pinadapt.simulation.experiment import DESIGN_PERIOD, exciting_amplitude, safe_posture

REPO = Path(__file__).resolve().parents[1]


def _assert_within_limits(robot: Robot, trajectory: FourierTrajectory, duration: float) -> None:
    """Position (with the margin) and velocity limits hold at every millisecond."""
    q, qdot, _ = trajectory.sample(np.arange(0.0, duration + 1e-9, 1e-3))
    velocity = np.asarray(robot.model.velocityLimit)
    for joint in robot.joints:
        i = joint.idx_v
        if np.isfinite(joint.lower):
            margin = POSITION_MARGIN * (joint.upper - joint.lower)
            assert q[:, i].min() >= joint.lower + margin - 1e-9
            assert q[:, i].max() <= joint.upper - margin + 1e-9
        assert np.abs(qdot[:, i]).max() <= velocity[i] + 1e-9
    limits = trajectory.design["velocity_limits"]
    assert np.all(np.abs(qdot).max(axis=0) <= np.asarray(limits) * (1 + 1e-9))


def _sines(robot: Robot) -> SumOfSines:
    """The former default of `run`: three sines per joint around the middle of the limits."""
    return SumOfSines.exciting(safe_posture(robot), exciting_amplitude(robot), base_frequency=0.6)


def test_planar_design_is_at_rest_within_limits_and_reproducible(planar_2r: Robot) -> None:
    """The 2R design starts and ends at rest, keeps its limits, and repeats with its seed."""
    trajectory = cached_design(planar_2r, duration=DESIGN_PERIOD)
    assert trajectory.at_rest
    assert trajectory.design["converged"]
    for t in (0.0, DESIGN_PERIOD):
        point = trajectory(t)
        np.testing.assert_allclose(point.qdot, 0.0, atol=1e-9)
        np.testing.assert_allclose(point.qddot, 0.0, atol=1e-9)
    _assert_within_limits(planar_2r, trajectory, DESIGN_PERIOD)
    fresh, again = (excite(planar_2r, duration=DESIGN_PERIOD) for _ in range(2))
    np.testing.assert_array_equal(again.sin, fresh.sin)  # the seed fixes the design
    np.testing.assert_array_equal(again.cos, fresh.cos)
    designed = trajectory_excitation(planar_2r, trajectory, DESIGN_PERIOD)
    former = trajectory_excitation(planar_2r, _sines(planar_2r), DESIGN_PERIOD)
    assert set(designed.unexcited) < set(former.unexcited)
    assert designed.condition_number == pytest.approx(
        trajectory.design["condition_number"], rel=0.05
    )


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_design_is_ten_times_better_conditioned(name: str, request: pytest.FixtureRequest) -> None:
    """On Panda and UR5, the design's condition number is >= 10x smaller than the sines'."""
    robot: Robot = request.getfixturevalue(name)
    parameterization = BaseParameterization(robot)
    trajectory = cached_design(robot, duration=DESIGN_PERIOD, parameterization=parameterization)
    _assert_within_limits(robot, trajectory, DESIGN_PERIOD)
    designed = trajectory_excitation(
        robot, trajectory, DESIGN_PERIOD, parameterization=parameterization
    )
    former = trajectory_excitation(
        robot, _sines(robot), DESIGN_PERIOD, parameterization=parameterization
    )
    assert designed.condition_number * 10 <= former.condition_number
    assert len(designed.unexcited) < len(former.unexcited)


@pytest.mark.filterwarnings("ignore::pinadapt.excitation.design.ExcitationWarning")
def test_cache_is_reused_and_kept_in_the_cache_dir(planar_2r: Robot) -> None:
    """A second request reads the cached file, which lives under PINADAPT_CACHE_DIR."""
    moon = Robot.from_urdf(planar_2r.source, gravity=(0.0, 0.0, -1.62), name="moon_2r")
    first = cached_design(moon, duration=DESIGN_PERIOD)  # no shipped design: designed now
    files = list((cache_dir() / "trajectories").glob("moon_2r-*.toml"))
    assert len(files) == 1
    stamp = files[0].stat().st_mtime_ns
    second = cached_design(moon, duration=DESIGN_PERIOD)
    assert files[0].stat().st_mtime_ns == stamp
    np.testing.assert_array_equal(first.sin, second.sin)


@pytest.mark.filterwarnings("ignore::pinadapt.excitation.design.ExcitationWarning")
def test_example_arms_ship_their_designs() -> None:
    """Every example arm's default design ships with pinadapt, at rest and within its limits.

    A failure here means the design, an example URDF or the version changed: run
    ``python benchmarks/designs.py`` and commit the files.
    """
    from pinadapt.excitation.cache import SHIPPED, design_file_name
    from pinadapt.model.examples import EXAMPLES

    for name in sorted(EXAMPLES):
        robot = Robot.from_example(name)
        path = SHIPPED / design_file_name(robot, {"duration": DESIGN_PERIOD})
        assert path.is_file(), f"{name}: {path.name} is not shipped"
        trajectory = cached_design(robot, duration=DESIGN_PERIOD)
        assert trajectory.nv == robot.nv
        assert trajectory.at_rest
        _assert_within_limits(robot, trajectory, DESIGN_PERIOD)
    files = {p.name for p in SHIPPED.glob("*.toml")}
    assert len(files) == len(EXAMPLES), sorted(files)  # no stale designs left beside them


def test_a_shipped_unconverged_design_is_called_shipped(
    kinova: Robot, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The kinova's shipped design (converged = false) warns as 'shipped', not 'cached'."""
    monkeypatch.setenv("PINADAPT_CACHE_DIR", str(tmp_path))  # nothing cached: the shipped file
    with pytest.warns(ExcitationWarning) as caught:
        cached_design(kinova, duration=DESIGN_PERIOD)
    [message] = [str(w.message) for w in caught]
    assert message.startswith("the shipped exciting trajectory of kinova is the best feasible")


def test_too_few_harmonics_is_a_clear_error(planar_2r: Robot) -> None:
    """One harmonic cannot move and rest; the error says to use more."""
    with pytest.raises(NotExcitingError, match="at least 2"):
        excite(planar_2r, harmonics=1)


def test_zero_velocity_limit_is_a_clear_error(tmp_path: Path) -> None:
    """A joint whose URDF velocity limit is 0 cannot move: the error names it."""
    text = (REPO / "robots" / "planar_2r.urdf").read_text(encoding="utf-8")
    path = tmp_path / "frozen.urdf"
    path.write_text(text.replace('velocity="10"', 'velocity="0"', 1), encoding="utf-8")
    with pytest.raises(InvalidValueError, match="velocity limit 0"):
        excite(Robot.from_urdf(path))


def test_whole_number_of_periods_required(planar_2r: Robot) -> None:
    """A base frequency that does not fit the duration is refused with a suggestion."""
    with pytest.raises(InvalidValueError, match="whole number of periods"):
        excite(planar_2r, duration=10.0, base_frequency=1.0)


def test_stopped_optimiser_reports_and_stays_feasible(planar_2r: Robot) -> None:
    """One iteration: a warning, converged = false, and a trajectory within its limits."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        trajectory = excite(planar_2r, max_iterations=1)
    assert any(issubclass(w.category, ExcitationWarning) for w in caught)
    assert trajectory.design["converged"] is False
    assert "converged = false" in trajectory.to_toml()
    _assert_within_limits(planar_2r, trajectory, DESIGN_PERIOD)
