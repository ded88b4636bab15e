"""Scenarios: the settings table, ids, and one run to a status and figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinadapt import ConfigError
from pinadapt.scenario import (
    FIGURES,
    KEYS,
    Scenario,
    check_settings,
    figures,
    run_scenario,
    scenario_id,
)

TINY = {"robot": "planar_2r", "t_final": 0.3}


@pytest.mark.parametrize(
    ("settings", "fragments"),
    [
        (
            {"adaptaton_rate": 1.0},
            ["unknown key 'adaptaton_rate'", "did you mean 'adaptation_rate'"],
        ),
        (
            {"zzz": 1},
            [
                "unknown key 'zzz'",
                "keys are: adapt, adapt_armature, adapt_friction, adaptation_acceleration,",
            ],
        ),
        ({"t_final": "long"}, ["'t_final' must be a number"]),
        ({"harmonics": 2.5}, ["'harmonics' must be a whole number"]),
        ({"payload_mass": True}, ["'payload_mass' must be a number"]),
        ({"payload_com": [0.0, 1.0]}, ["'payload_com' must be a list of 3 numbers"]),
        ({"log_every": 0}, ["'log_every' must be >= 1"]),
    ],
)
def test_bad_settings_say_what_is_valid(settings: dict, fragments: list[str]) -> None:
    """Unknown keys list the valid ones and suggest the closest; wrong types say the type."""
    with pytest.raises(ConfigError) as caught:
        check_settings(settings, "here")
    message = str(caught.value)
    assert message.startswith("here: ")
    for fragment in fragments:
        assert fragment in message


def test_every_key_has_a_destination_and_a_label() -> None:
    """Each setting goes to the robot, the experiment or the run, and has a label."""
    for name, key in KEYS.items():
        assert key.goes_to in ("robot", "experiment", "run"), name
        assert key.label, name


def test_ids_ignore_key_order_and_int_against_float() -> None:
    """The id hashes the settings' values, not their order or 1 against 1.0."""
    a = scenario_id({"robot": "planar_2r", "t_final": 1, "seed": 2})
    b = scenario_id({"seed": 2, "t_final": 1.0, "robot": "planar_2r"})
    assert a == b
    assert len(a) == 12
    assert scenario_id({"robot": "planar_2r", "t_final": 1.5, "seed": 2}) != a


def test_a_scenario_is_arm_experiment_with_its_settings() -> None:
    """Prepare builds arm_experiment with the settings and the default log rate."""
    scenario = Scenario.prepare({**TINY, "dt": 0.002, "payload_mass": 0.3})
    setup = scenario.experiment
    assert setup.dt == 0.002
    assert setup.payload is not None
    assert setup.payload.payload.mass == 0.3
    assert scenario.run_options == {"log_every": 2}  # 200 Hz at dt = 2 ms


def test_no_robot_is_an_error() -> None:
    """A scenario without robot says how to give one."""
    with pytest.raises(ConfigError, match="no robot"):
        Scenario.prepare({"t_final": 0.3})


def test_ok_scenario_figures_come_from_its_summary() -> None:
    """An ok run's figures are the norms and peaks of its Summary."""
    outcome = run_scenario({**TINY, "payload_mass": 0.4, "payload_time": 0.1})
    assert outcome.status == "ok"
    assert outcome.message == ""
    assert outcome.result is not None
    s = outcome.result.summary
    f = outcome.figures
    assert set(f) == set(FIGURES)
    assert f["rms_before"] == float(np.linalg.norm(s.rms_before))
    assert s.rms_after is not None
    assert f["rms_after"] == float(np.linalg.norm(s.rms_after))
    assert f["peak_tau"] == float(np.max(s.peak_tau))
    assert s.theta_true_final is not None
    error = np.linalg.norm(s.theta_hat_final - s.theta_true_final)
    assert f["parameter_error"] == pytest.approx(error / np.linalg.norm(s.theta_true_final))
    assert f["t_end"] == pytest.approx(0.3)
    assert figures(outcome.result) | {"wall_time_s": 0} == dict(f) | {"wall_time_s": 0}


def test_limit_and_consistency_figures_come_from_the_run_and_its_setup() -> None:
    """The torque limit ratio is peak |τ| over τ̄, the consistent share the pseudo-inertia's."""
    from pinadapt.model.pseudo_inertia import consistent_fraction

    limited = run_scenario({**TINY, "torque_limits": 5.0, "control_rate": 500.0})
    assert limited.result is not None
    s = limited.result.summary
    f = limited.figures
    assert f["torque_limit_ratio"] == float(np.max(s.peak_tau)) / 5.0
    assert f["torque_limit_ratio"] <= 1.0
    assert s.saturated_fraction is not None
    assert f["saturated_fraction"] == s.saturated_fraction > 0.0
    assert math.isnan(f["consistent_fraction"])  # base parameters are not whole bodies
    bodies = run_scenario({**TINY, "payload_mass": 0.5, "adapt": "payload", "law": "bregman"})
    assert bodies.result is not None
    assert bodies.scenario is not None
    parameterization = bodies.scenario.experiment.controller.parameterization
    expected = consistent_fraction(bodies.result.theta_hat, parameterization.bodies)
    assert bodies.figures["consistent_fraction"] == expected == 1.0
    assert math.isnan(bodies.figures["torque_limit_ratio"])  # no limits
    assert math.isnan(bodies.figures["saturated_fraction"])


def test_diverging_scenario_is_diverged_with_its_partial_figures() -> None:
    """A huge adaptation rate blows up: status diverged, figures of the partial run."""
    outcome = run_scenario({**TINY, "adaptation_rate": 1e6})
    assert outcome.status == "diverged"
    assert "diverged at t =" in outcome.message
    assert outcome.result is not None
    assert outcome.result.summary.partial
    assert outcome.figures["t_end"] < 0.3


@pytest.mark.parametrize(
    ("settings", "fragment"),
    [
        ({"adaptation_rate": -1.0}, "'adaptation_rate' must be > 0"),
        ({"payload_mass": 0.1, "payload_link": "nope"}, "no link 'nope'"),
        ({"bogus": 1}, "unknown key 'bogus'"),
    ],
)
def test_failing_scenario_is_an_error_row(settings: dict, fragment: str) -> None:
    """Bad values and unknown keys give status error with the message, and NaN figures."""
    outcome = run_scenario({**TINY, **settings})
    assert outcome.status == "error"
    assert fragment in outcome.message
    assert all(math.isnan(v) for v in outcome.figures.values())


def test_warnings_go_into_the_message() -> None:
    """A payload on its joint's axis warns; the warning is kept in the message of an ok run."""
    outcome = run_scenario({**TINY, "payload_mass": 0.1, "payload_link": "link1"})
    assert outcome.status == "ok"
    assert "warning:" in outcome.message


def test_a_dependencys_warning_stays_out_of_the_message(monkeypatch: pytest.MonkeyPatch) -> None:
    """Only pinadapt's warnings reach the message; a dependency's is issued again outside."""
    import tempfile

    real = Scenario.run

    def leaky(self: Scenario, progress: object = None) -> object:
        # as example-robot-data's cmeel does on import: the stdlib warns at the clean-up
        tempfile.TemporaryDirectory(prefix="cmeel-")
        return real(self, progress)  # type: ignore[arg-type]

    monkeypatch.setattr(Scenario, "run", leaky)
    with pytest.warns(ResourceWarning, match="Implicitly cleaning up"):
        outcome = run_scenario({**TINY, "payload_mass": 0.1, "payload_link": "link1"})
    assert outcome.status == "ok"
    assert outcome.message.startswith("warning: the 0.1 kg payload at 'link1'")
    assert "cmeel" not in outcome.message
    assert outcome.message.count("warning:") == 1
