"""The equations of the fit: both formulations agree on clean data and recover the truth."""

from __future__ import annotations

import numpy as np
import pytest

from _identification import clean_log, truth, with_armature
from pinadapt import Identification, Robot, UnknownNameError, identify
from pinadapt.identification.rows import check_formulation


def _fit(robot: Robot, log: object, formulation: str, **options: object) -> Identification:
    return identify(robot, log, formulation=formulation, **options)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def rigid(panda: Robot) -> dict[str, Identification]:
    """The Panda (armature 0.05) identified from a clean 8 s log by each formulation."""
    log = clean_log(with_armature(panda, 0.05), 8.0, armature=0.05)
    return {f: _fit(panda, log, f, armature=True) for f in ("momentum", "acceleration")}


def test_the_two_formulations_agree_on_clean_data(rigid: dict[str, Identification]) -> None:
    """Momentum (no acceleration) and filtered-acceleration estimates coincide on clean data."""
    momentum, acceleration = rigid["momentum"], rigid["acceleration"]
    assert momentum.excited_error(acceleration.theta) < 1e-3
    np.testing.assert_allclose(momentum.term("armature"), acceleration.term("armature"), rtol=1e-3)


@pytest.mark.parametrize("formulation", ["momentum", "acceleration"])
def test_clean_data_gives_the_truth(
    formulation: str, rigid: dict[str, Identification], panda: Robot
) -> None:
    """On clean data each formulation recovers the base parameters and the armature."""
    fit = rigid[formulation]
    assert fit.excited_error(truth(fit, with_armature(panda, 0.05), {})) < 1e-3
    armature = fit.term("armature")
    np.testing.assert_allclose(armature[armature != 0], 0.05, rtol=2e-3)


def test_sharp_coulomb_friction_needs_the_momentum_formulation(planar_2r: Robot) -> None:
    """With Coulomb friction, filtering tanh(q̇/v_s) and not its argument is what is exact.

    The torque's Coulomb part goes through the filter as F[tanh(q̇/v_s)]; the momentum rows
    filter that very column, the acceleration rows use tanh(F[q̇]/v_s), which differs around
    every velocity reversal. Clean data: the first is exact, the second biased.
    """
    log = clean_log(planar_2r, 12.0, viscous=0.4, coulomb=0.2)
    options = {"friction": "both", "smoothing": 0.01}
    momentum = _fit(planar_2r, log, "momentum", **options)
    acceleration = _fit(planar_2r, log, "acceleration", **options)
    np.testing.assert_allclose(momentum.term("coulomb"), 0.2, rtol=2e-3)
    np.testing.assert_allclose(momentum.term("viscous"), 0.4, rtol=2e-3)
    assert np.max(np.abs(acceleration.term("coulomb") / 0.2 - 1)) > 5e-3


def test_unknown_formulation() -> None:
    """An unknown formulation is refused with the valid ones."""
    with pytest.raises(UnknownNameError, match="no formulation 'momentun' \\(did you mean"):
        check_formulation("momentun")
