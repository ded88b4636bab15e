"""The physically consistent estimate: every body physical, as good a fit, clear without cvxpy."""

from __future__ import annotations

import sys

import numpy as np
import pinocchio as pin
import pytest

from _identification import clean_log
from pinadapt import MissingDependencyError, Robot, identify, is_physically_consistent
from pinadapt.identification import IdentificationModel
from pinadapt.identification.physical import is_physical, prior_pseudo_inertias


@pytest.fixture(scope="module")
def noisy(planar_2r: Robot) -> object:
    """A noisy 10 s log of the 2R arm with friction."""
    return clean_log(
        planar_2r, 10.0, viscous=0.3, coulomb=0.1, torque_noise=0.05, position_noise=1e-4, seed=5
    )


def test_the_estimate_is_physical_and_fits_as_well(planar_2r: Robot, noisy: object) -> None:
    """Every body's pseudo-inertia is positive definite; the fit is as good as least squares'."""
    fit = identify(planar_2r, noisy, friction="both", physical=True)
    assert fit.physical is True
    assert fit.standard is not None
    assert is_physically_consistent(fit.standard.reshape(-1, 10))
    np.testing.assert_allclose(fit.base, fit.model.base.from_standard(fit.standard), atol=1e-9)
    assert np.all(fit.term("viscous") >= 0)
    assert np.all(fit.term("coulomb") >= 0)
    assert fit.unconstrained is not None
    physical, unconstrained = fit.validate(noisy), fit.unconstrained.validate(noisy)  # type: ignore[arg-type]
    assert np.all(physical.rms <= 1.1 * unconstrained.rms)


def test_is_physical(planar_2r: Robot) -> None:
    """The URDF's own base parameters are physical; a negative inertia about an axis is not."""
    model = IdentificationModel(planar_2r)
    theta = model.true_parameters(planar_2r)
    assert is_physical(model, theta)
    names = model.base.names
    k = next(i for i, name in enumerate(names) if name.startswith("link2.Izz"))
    wrong = theta.copy()
    wrong[k] = -abs(wrong[k]) - 0.1
    assert not is_physical(model, wrong)
    friction = IdentificationModel(planar_2r, friction="viscous")
    with_negative = np.concatenate([theta, [-0.1, 0.2]])
    assert not is_physical(friction, with_negative)


def test_degenerate_urdf_bodies_get_a_prior(planar_2r: Robot) -> None:
    """A massless body's prior pseudo-inertia is raised to positive definite."""
    model = pin.Model(planar_2r.model)
    model.inertias[2] = pin.Inertia.Zero()
    massless = Robot(model, name="massless")
    for J in prior_pseudo_inertias(IdentificationModel(massless)):
        assert np.linalg.eigvalsh(J)[0] > 0


def test_without_cvxpy(planar_2r: Robot, noisy: object, monkeypatch: pytest.MonkeyPatch) -> None:
    """physical=True without cvxpy names the extra; the plain fit says 'unknown' (None)."""
    monkeypatch.setitem(sys.modules, "cvxpy", None)  # import cvxpy now fails
    with pytest.raises(MissingDependencyError) as caught:
        identify(planar_2r, noisy, physical=True)
    assert str(caught.value) == (
        "the physically consistent estimate (physical=True) needs the 'cvxpy' package; install "
        "it with pip install 'pinadapt[identify]'"
    )
    assert identify(planar_2r, noisy).physical is None
