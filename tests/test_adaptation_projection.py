"""The box's tangent-cone projection in a gain's metric: feasible, closest, never raising V̇."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pinadapt.control.adaptation.projection import tangent_cone_projection


def _case(rng: np.random.Generator, p: int) -> tuple[np.ndarray, ...]:
    """A random metric R (and P = R⁻¹), update, and sets of components at lower/upper bounds."""
    A = rng.normal(size=(p, p))
    R = A @ A.T + 0.05 * np.eye(p)
    at_lower = rng.random(p) < 0.4
    at_upper = ~at_lower & (rng.random(p) < 0.5)
    return R, np.linalg.inv(R), 3.0 * rng.normal(size=p), at_lower, at_upper


def _brute_force(
    R: np.ndarray, update: np.ndarray, at_lower: np.ndarray, at_upper: np.ndarray
) -> np.ndarray:
    """The closest feasible update by enumerating every set of components held at 0."""
    P = np.linalg.inv(R)
    touching = np.flatnonzero(at_lower | at_upper)
    best, best_cost = None, np.inf
    for k in range(touching.size + 1):
        for held in itertools.combinations(touching.tolist(), k):
            held_ = list(held)
            candidate = update.copy()
            if held_:
                block = P[np.ix_(held_, held_)]
                candidate -= P[:, held_] @ np.linalg.solve(block, update[held_])
                candidate[held_] = 0.0
            tol = 1e-12 * (1.0 + np.abs(update).max())
            if np.any(candidate[at_lower] < -tol) or np.any(candidate[at_upper] > tol):
                continue
            cost = float((candidate - update) @ R @ (candidate - update))
            if cost < best_cost:
                best, best_cost = candidate, cost
    assert best is not None
    return best


@pytest.mark.parametrize("seed", range(40))
def test_projection_is_the_closest_update_in_the_cone(seed: int) -> None:
    """Δ' obeys the cone (≥ 0 at lower, ≤ 0 at upper bounds) and equals the brute-force QP."""
    rng = np.random.default_rng(seed)
    R, P, update, at_lower, at_upper = _case(rng, int(rng.integers(1, 7)))
    projected = tangent_cone_projection(update, P, at_lower, at_upper)
    assert np.all(projected[at_lower] >= 0.0)
    assert np.all(projected[at_upper] <= 0.0)
    expected = _brute_force(R, update, at_lower, at_upper)
    np.testing.assert_allclose(projected, expected, rtol=1e-9, atol=1e-9 * np.abs(update).max())


@pytest.mark.parametrize("seed", range(20))
def test_projection_never_raises_the_lyapunov_rate(seed: int) -> None:
    """θ̃ᵀRΔ' ≤ θ̃ᵀRΔ for any truth inside the box (θ̂ at its bounds where the sets say)."""
    rng = np.random.default_rng(100 + seed)
    R, P, update, at_lower, at_upper = _case(rng, 6)
    lower, upper = -np.ones(6), np.ones(6)
    theta_hat = rng.uniform(-0.9, 0.9, 6)
    theta_hat[at_lower], theta_hat[at_upper] = -1.0, 1.0
    projected = tangent_cone_projection(update, P, at_lower, at_upper)
    for truth in rng.uniform(lower, upper, size=(50, 6)):
        tilde = theta_hat - truth
        assert tilde @ R @ projected <= tilde @ R @ update + 1e-12 * np.abs(update).max()


def test_a_component_at_its_bound_moves_off_it() -> None:
    """An outward component at a lower bound leaves it when the metric's optimum points inward.

    Both components sit at their lower bound and both updates point out; holding the second
    at 0 turns the first inward (P₀₁/P₁₁ = 0.5), so the first moves off its bound, which
    zeroing both (or projecting with both held) would forbid.
    """
    P = np.array([[1.0, 0.5], [0.5, 1.0]])
    update = np.array([-0.1, -2.0])
    both, neither = np.array([True, True]), np.array([False, False])
    projected = tangent_cone_projection(update, P, both, neither)
    np.testing.assert_allclose(projected, [0.9, 0.0], rtol=1e-14)
    np.testing.assert_allclose(
        projected, _brute_force(np.linalg.inv(P), update, both, neither), atol=1e-12
    )


def test_inward_updates_pass_unchanged_and_fixed_components_are_held() -> None:
    """An update already in the cone is returned as is; lower == upper holds its component at 0."""
    rng = np.random.default_rng(7)
    R, P, _, _, _ = _case(rng, 5)
    at_lower = np.array([True, False, False, True, False])
    at_upper = np.array([False, True, False, True, False])
    inward = np.array([0.3, -0.2, 1.0, 0.0, -4.0])
    np.testing.assert_array_equal(tangent_cone_projection(inward, P, at_lower, at_upper), inward)
    update = rng.normal(size=5)
    held = tangent_cone_projection(update, P, at_lower, at_upper)
    assert held[3] == 0.0
    np.testing.assert_allclose(held, _brute_force(R, update, at_lower, at_upper), atol=1e-10)


def test_a_diagonal_metric_zeroes_the_outward_components() -> None:
    """With a diagonal gain the projection is the lesson's zeroing of outward components."""
    P = np.diag([1.0, 2.0, 0.5, 3.0])
    at_lower = np.array([True, True, False, False])
    at_upper = np.array([False, False, True, False])
    update = np.array([-1.0, 2.0, 3.0, -4.0])
    np.testing.assert_array_equal(
        tangent_cone_projection(update, P, at_lower, at_upper), [0.0, 2.0, 0.0, -4.0]
    )


def test_the_blocking_multiplier_leaves_exactly() -> None:
    """A component the active set blocks is let go exactly: it moves off its bound.

    Two components at a bound (the first at its lower, the second at its upper one), the
    second's multiplier entering first and later blocking: the optimum holds only the first,
    and the second moves into the box. A round-off remainder of the blocking multiplier (the
    C engine's fused multiply-add left one) kept it held; tests/test_control_compiled.py's
    10⁴ composite periods caught that in C.
    """
    H = np.array(
        [[0.10418969357710321, 0.18944504486359381], [0.1894450448635941, 0.4324339465894178]]
    )
    linear = np.array([-315.9702045642726, -491.4285167625293])
    sign = np.array([1.0, -1.0])
    gain = sign[:, None] * H * sign[None, :]  # H = D P D
    update = sign * linear
    out = tangent_cone_projection(update, gain, np.array([True, False]), np.array([False, True]))
    mu = -linear[0] / H[0, 0]  # the first held, its multiplier alone
    assert out[0] == 0.0
    np.testing.assert_allclose(out[1], update[1] + gain[1, 0] * mu, rtol=1e-12)
    assert out[1] < 0.0  # off the upper bound, into the box
