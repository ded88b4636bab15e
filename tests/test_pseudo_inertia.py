"""Pseudo-inertia, physical consistency and the log-Cholesky chart, checked against Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinadapt import DimensionError, Robot
from pinadapt.model.pseudo_inertia import (
    PSEUDO_INERTIA_BASIS,
    cholesky_factor,
    consistent_fraction,
    from_log_cholesky,
    inconsistent_bodies,
    inertia_matrix,
    is_physically_consistent,
    log_cholesky,
    log_cholesky_rate,
    log_det_metric,
    pseudo_inertia,
    smallest_eigenvalue,
    standard_from_pseudo_inertia,
)


def _random_bodies(count: int, seed: int = 0) -> np.ndarray:
    """Rigid bodies made of 6 random point masses each: J = Σ m_k [x_k; 1][x_k; 1]ᵀ ≻ 0."""
    rng = np.random.default_rng(seed)
    bodies = []
    for _ in range(count):
        total = pin.Inertia.Zero()
        for mass, point in zip(rng.uniform(0.1, 2.0, 6), rng.normal(size=(6, 3)), strict=True):
            total += pin.Inertia(mass, point, np.zeros((3, 3)))
        bodies.append(total.toDynamicParameters())
    return np.array(bodies)


def test_matches_pinocchio_and_inverts() -> None:
    """J(π) is Pinocchio's pseudo-inertia, batched, and the inverse map gives π back."""
    np.random.seed(0)  # noqa: NPY002 - pin.Inertia.Random draws from numpy's global generator
    pis = np.array([pin.Inertia.Random().toDynamicParameters() for _ in range(20)])
    expected = np.array(
        [pin.Inertia.FromDynamicParameters(p).toPseudoInertia().toMatrix() for p in pis]
    )
    np.testing.assert_allclose(pseudo_inertia(pis), expected, atol=1e-14)
    np.testing.assert_allclose(pseudo_inertia(pis[3]), expected[3], atol=1e-14)
    np.testing.assert_allclose(standard_from_pseudo_inertia(expected), pis, atol=1e-13)
    np.testing.assert_allclose(pseudo_inertia(np.eye(10)), PSEUDO_INERTIA_BASIS, atol=0)


def test_inertia_matrix_is_pinocchios_order() -> None:
    """The 3 x 3 inertia about the origin reads Ixx, Ixy, Iyy, Ixz, Iyz, Izz as Pinocchio."""
    inertia = pin.Inertia.Random()
    origin = inertia.inertia + inertia.mass * pin.skew(inertia.lever).T @ pin.skew(inertia.lever)
    np.testing.assert_allclose(inertia_matrix(inertia.toDynamicParameters()), origin, atol=1e-14)


def test_rigid_motion_acts_by_congruence() -> None:
    """A placement moves J to T J Tᵀ (Wensing, Kim and Slotine 2018)."""
    inertia = pin.Inertia.FromDynamicParameters(_random_bodies(1)[0])
    placement = pin.SE3.Random()
    T = placement.homogeneous
    moved = pseudo_inertia(placement.act(inertia).toDynamicParameters())
    np.testing.assert_allclose(
        moved, T @ pseudo_inertia(inertia.toDynamicParameters()) @ T.T, atol=1e-13
    )


def test_consistency_of_bodies_and_degenerate_ones() -> None:
    """Rigid bodies are consistent; point masses, negative masses and triangle violators not."""
    assert is_physically_consistent(_random_bodies(10))
    point = pin.Inertia(1.0, np.array([0.1, 0.0, 0.0]), np.zeros((3, 3))).toDynamicParameters()
    assert not is_physically_consistent(point)  # rank one: on the boundary
    negative = pin.Inertia(1.0, np.zeros(3), np.eye(3)).toDynamicParameters() * -1.0
    assert not is_physically_consistent(negative)
    # Principal moments 1, 1, 3 violate the triangle inequality (3 > 1 + 1).
    triangle = pin.Inertia(1.0, np.zeros(3), np.diag([1.0, 1.0, 3.0])).toDynamicParameters()
    assert not is_physically_consistent(triangle)
    assert float(smallest_eigenvalue(triangle)) < 0.0


def test_fraction_and_names_over_bodies() -> None:
    """The fraction counts rows with every body consistent; the failing bodies are named."""
    good = _random_bodies(2)
    bad = good.copy()
    bad[1, 0] = -1.0
    bodies = (("a", slice(0, 10)), ("b", slice(10, 20)))
    rows = np.array([good.ravel(), bad.ravel(), good.ravel(), good.ravel()])
    assert consistent_fraction(rows, bodies) == 0.75
    assert inconsistent_bodies(bad.ravel(), bodies) == ["b"]
    assert np.isnan(consistent_fraction(np.zeros((0, 20)), bodies))


def test_urdf_bodies_are_consistent(panda: Robot) -> None:
    """Every body of the Panda's URDF is a physical rigid body."""
    bodies = tuple((n, slice(10 * i, 10 * i + 10)) for i, n in enumerate(panda.body_names))
    assert inconsistent_bodies(panda.standard_parameters().values, bodies) == []


def test_log_cholesky_chart_covers_the_physical_set() -> None:
    """Any z gives a consistent body, and the chart is a bijection with its inverse."""
    z = np.random.default_rng(1).normal(size=(200, 10))
    pis = from_log_cholesky(z)
    assert is_physically_consistent(pis)
    np.testing.assert_allclose(log_cholesky(pseudo_inertia(pis)), z, atol=1e-9)
    L = cholesky_factor(z)
    np.testing.assert_allclose(L @ np.swapaxes(L, -1, -2), pseudo_inertia(pis), atol=1e-9)


def test_log_cholesky_rate_is_the_chain_rule() -> None:
    """ż of a parameter rate matches a central difference of the chart."""
    rng = np.random.default_rng(2)
    pi, direction, h = _random_bodies(1, seed=3)[0], rng.normal(size=10), 1e-6
    z = log_cholesky(pseudo_inertia(pi))
    numeric = (
        log_cholesky(pseudo_inertia(pi + h * direction))
        - log_cholesky(pseudo_inertia(pi - h * direction))
    ) / (2.0 * h)
    analytic = log_cholesky_rate(cholesky_factor(z), direction)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-6)


def test_log_det_metric_is_the_hessian() -> None:
    """H is the Hessian of -log det J(π) (second central differences along random directions)."""
    pi = _random_bodies(1, seed=4)[0]
    H = log_det_metric(np.linalg.inv(pseudo_inertia(pi)))

    def phi(p: np.ndarray) -> float:
        return -float(np.linalg.slogdet(pseudo_inertia(p))[1])

    rng = np.random.default_rng(5)
    for _ in range(3):
        d, h = rng.normal(size=10), 1e-4
        second = (phi(pi + h * d) - 2.0 * phi(pi) + phi(pi - h * d)) / h**2
        assert d @ H @ d == pytest.approx(second, rel=1e-5)


def test_wrong_sizes_are_refused() -> None:
    """Parameter vectors must have 10 entries and pseudo-inertias be 4 x 4."""
    with pytest.raises(DimensionError):
        pseudo_inertia(np.zeros(9))
    with pytest.raises(DimensionError):
        standard_from_pseudo_inertia(np.eye(3))
