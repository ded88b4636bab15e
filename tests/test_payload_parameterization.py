"""The payload parameterisation: Y θ + b is the dynamics of the arm carrying the payload."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinadapt import InvalidValueError, Robot, UnknownLinkError
from pinadapt.control.payload_parameterization import (
    PayloadParameterization,
    physical_body,
    sphere,
)
from pinadapt.model.payload import Payload
from pinadapt.model.pseudo_inertia import is_physically_consistent

#: A 1 kg body with an offset centre of mass and an inertia that is not diagonal.
_INERTIA = np.array([[2e-3, 1e-4, 0.0], [1e-4, 3e-3, -2e-4], [0.0, -2e-4, 4e-3]])


def _payload(link: str) -> Payload:
    return Payload(mass=1.0, link=link, com=np.array([0.02, 0.01, 0.05]), inertia=_INERTIA)


@pytest.mark.parametrize("link", ["panda_link8", "panda_hand", "panda_link5"])
def test_affine_regressor_is_rnea_with_the_payload(panda: Robot, link: str) -> None:
    """Y θ + b equals pin.rnea of the arm with the payload, and the C v form of its regressor."""
    param = PayloadParameterization(panda, link)
    carrying = panda.with_payload(_payload(link))
    theta = param.true_parameters(carrying)
    data = carrying.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(3):
        q, (qdot, v, a) = rng.uniform(-1, 1, 7), rng.normal(size=(3, 7))
        tau = param(q, qdot, qdot, a) @ theta + param.known_torque(q, qdot, qdot, a)
        np.testing.assert_allclose(tau, pin.rnea(carrying.model, data, q, qdot, a), atol=1e-10)
        full = carrying.regressor(q, qdot, v, a) @ carrying.standard_parameters().values
        np.testing.assert_allclose(
            param(q, qdot, v, a) @ theta + param.known_torque(q, qdot, v, a), full, atol=1e-10
        )
        np.testing.assert_allclose(
            param.split(q, 0.5 * (qdot + v), 0.5 * (qdot - v), a), param(q, qdot, v, a), atol=1e-12
        )


@pytest.mark.parametrize("link", ["panda_link8", "panda_hand"])
def test_true_parameters_give_the_physical_payload_back(panda: Robot, link: str) -> None:
    """The payload's parameters in the frame's coordinates read back as its mass, COM, inertia."""
    param = PayloadParameterization(panda, link)
    payload = _payload(link)
    estimate = param.physical(param.true_parameters(panda.with_payload(payload)))
    assert estimate.mass == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(estimate.com, payload.com, atol=1e-12)
    np.testing.assert_allclose(estimate.inertia, payload.inertia, atol=1e-12)
    assert set(estimate.as_dict()) == {"mass", "com", "inertia"}
    np.testing.assert_allclose(param.true_parameters(panda), np.zeros(10), atol=1e-12)


def test_a_robot_changed_elsewhere_is_refused(panda: Robot) -> None:
    """A true arm that differs from the model away from the payload's body has no θ here."""
    param = PayloadParameterization(panda, "panda_link8")
    with pytest.raises(InvalidValueError, match="panda_link8"):
        param.true_parameters(panda.with_payload(_payload("panda_link3")))


def test_bodies_names_and_unknown_link(panda: Robot) -> None:
    """One body of 10 named parameters; an unknown frame lists the valid ones."""
    param = PayloadParameterization(panda, "panda_link8")
    assert param.bodies == (("payload at panda_link8", slice(0, 10)),)
    assert param.names[0] == "panda_link8.payload.m"
    assert len(param.names) == 10
    with pytest.raises(UnknownLinkError, match="panda_hand"):
        PayloadParameterization(panda, "gripper")


def test_sphere_prior() -> None:
    """A uniform sphere is physically consistent and reads back as itself."""
    theta = sphere(0.5, 0.1, (0.0, 0.0, 0.03))
    assert is_physically_consistent(theta)
    body = physical_body(theta)
    assert body.mass == 0.5
    np.testing.assert_allclose(body.com, [0.0, 0.0, 0.03], atol=1e-15)
    np.testing.assert_allclose(body.inertia, 0.4 * 0.5 * 0.01 * np.eye(3), atol=1e-15)
    assert np.all(np.isnan(physical_body(np.zeros(10)).com))
    with pytest.raises(InvalidValueError):
        sphere(0.0, 0.1)


def test_momentum_regressors_are_the_carrying_arms(panda: Robot) -> None:
    """Y_p θ + b_p = M q̇ and Y_r θ + b_r = g − Cᵀq̇ of the arm carrying the payload."""
    link = "panda_hand"
    param = PayloadParameterization(panda, link)
    carrying = panda.with_payload(_payload(link))
    theta = param.true_parameters(carrying)
    model, data = carrying.model, carrying.model.createData()
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qdot = rng.uniform(-1, 1, 7), rng.normal(size=7)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, qdot)
        g = pin.computeGeneralizedGravity(model, data, q)
        terms = param.momentum_regressors(q, qdot)
        assert terms.momentum_known is not None
        assert terms.rest_known is not None
        np.testing.assert_allclose(
            terms.momentum @ theta + terms.momentum_known, M @ qdot, atol=1e-11
        )
        rest = terms.rest @ theta + terms.rest_known
        np.testing.assert_allclose(rest, g - C.T @ qdot, atol=1e-10)
