"""The scenario matrix's CI subset: the cells that catch what the full matrix was built to catch.

The planar 2R and the Panda for 3 s (the payload at 1.2 s), each cell the row a sweep of
``benchmarks/matrix.toml`` stores (:func:`pinadapt.sweeps.runner.run_task`, which runs
:func:`pinadapt.run_scenario`), judged by ``benchmarks/matrix.py``'s checks and the bounds of
``benchmarks/matrix_checks.toml``, nothing listed as expected.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import matrix  # noqa: E402 - the benchmarks' folder is not a package

from pinadapt.scenario import scenario_id  # noqa: E402
from pinadapt.sweeps.runner import run_task  # noqa: E402

pytestmark = pytest.mark.slow  # runs cells of the scenario matrix

T_FINAL = 3.0
BOUNDS, _ = matrix.read_checks()
_ROWS: dict[str, dict[str, str]] = {}


def _cells(*keys: str) -> dict[str, Any]:
    """The matrix's cells ``arm/law/loop`` of ``keys``, each run once per session."""
    arms = {key.split("/")[0] for key in keys}
    spec = matrix.sweep_spec(arms, T_FINAL)
    for names, settings in spec.labelled():
        key = f"{names['arm']}/{names['law']}/{names['loop']}"
        if key in keys and key not in _ROWS:
            _ROWS[key] = run_task(settings, scenario_id(settings), spec.swept, None)
    return matrix.cells_of(spec, list(_ROWS.values()))


def _passes(key: str, *names: str, compared: tuple[str, ...] = ()) -> None:
    """Cell ``key`` runs and passes the checks ``names`` (against the cells ``compared``)."""
    cells = _cells(key, *compared)
    verdict = matrix.verdict(key, cells, BOUNDS, [])
    checks = {check[0]: check for check in verdict["checks"]}
    assert checks["runs"][4] == "pass", (key, checks["runs"], cells[key]["message"])
    for name in names:
        assert checks[name][4] == "pass", (key, checks[name])


def test_the_sampled_loop_with_a_velocity_filter_tracks_with_the_default_gains() -> None:
    """Panda at 1 kHz with noise and a 50 Hz filter: bounded, within 3 x the ideal RMS."""
    _passes("panda/gradient/filtered", "loop_rms", compared=("panda/gradient/ideal",))


def test_the_realistic_loop_is_bounded_within_the_urdf_limits() -> None:
    """Panda with noise, filter and URDF torque limits: |τ| within them, RMS within 3 x ideal."""
    _passes(
        "panda/gradient/limited", "within_limits", "loop_rms", compared=("panda/gradient/ideal",)
    )


def test_the_ideal_loop_tracks_the_payload_within_the_target() -> None:
    """The gradient law on both arms, continuous loop: after-payload RMS within 0.02 rad."""
    for arm in ("planar_2r", "panda"):
        _passes(f"{arm}/gradient/ideal", "ideal_rms")


def test_composite_converges_three_times_closer_than_gradient() -> None:
    """The 2R's composite estimate ends within a third of the gradient law's error."""
    _passes(
        "planar_2r/composite/ideal", "composite_parameters", compared=("planar_2r/gradient/ideal",)
    )


@pytest.mark.slow  # two Panda composite runs of 3 s (about 10 s with the Python loop)
def test_composite_recovers_from_the_payload_in_both_loops() -> None:
    """Panda, continuous and 1 kHz: composite tracks after the payload at least as gradient."""
    for loop in ("ideal", "zoh"):
        _passes(
            f"panda/composite/{loop}",
            "composite_rms",
            "composite_parameters",
            compared=(f"panda/gradient/{loop}",),
        )


def test_composite_in_the_noisy_filtered_loop_tracks_as_well_as_gradient() -> None:
    """Panda at 1 kHz with noise and a 50 Hz filter: composite's after-payload RMS ≤ gradient's.

    The first-order regressor filter passed the measured velocity's noise to the prediction
    error (4.3 x gradient's RMS in this cell, 4.6 x in the 10 s matrix); the second-order one
    rolls it off (0.86 x here).
    """
    _passes("panda/composite/filtered", "composite_rms", compared=("panda/gradient/filtered",))


def test_the_noisy_loop_does_not_drift_kinova_s_wrist_unstable() -> None:
    """kinova, gradient, 1 kHz with noise and a 50 Hz filter, 5 s: bounded, within 3 x ideal.

    The law's regressor takes the desired acceleration where positions are noisy: with the
    reference one, its noisy :math:`-\\Lambda \\dot e` and :math:`s` share the filter's noise,
    the mean of their product drives the inertia estimates of the weakly excited wrist (the
    largest gains), and the run diverges at 3.8 s.
    """
    spec = matrix.sweep_spec({"kinova"}, 5.0)
    keys = ("kinova/gradient/filtered", "kinova/gradient/ideal")
    rows = [
        run_task(settings, scenario_id(settings), spec.swept, None)
        for names, settings in spec.labelled()
        if f"{names['arm']}/{names['law']}/{names['loop']}" in keys
    ]
    cells = matrix.cells_of(spec, rows)
    verdict = matrix.verdict(keys[0], cells, BOUNDS, [])
    checks = {check[0]: check for check in verdict["checks"]}
    assert checks["runs"][4] == "pass", cells[keys[0]]["message"]
    assert checks["loop_rms"][4] == "pass", checks["loop_rms"]
