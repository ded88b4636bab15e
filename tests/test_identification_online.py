"""The composite law's estimator along a log: it is the law, and it ends at the batch estimate."""

from __future__ import annotations

import numpy as np
import pytest

from _identification import clean_log
from pinadapt import Composite, Robot, identify
from pinadapt.control.adaptation import LawInput
from pinadapt.identification import online
from pinadapt.identification.signals import segments


def test_it_is_the_composite_law(planar_2r: Robot) -> None:
    """Integrating Composite.rates (no tracking term) along the log gives the same estimate."""
    log = clean_log(planar_2r, 1.5, rate=500.0, viscous=0.3)
    batch = identify(planar_2r, log, friction="viscous", cutoff=20.0)
    model, sizes = batch.model, batch.assessment.scales
    law = Composite(
        np.diag(0.05 * sizes**2), kappa=1.0, least_squares=True, forgetting=0.5, filter_order=1
    )
    start = 0.7 * model.true_parameters(planar_2r)
    estimate = online(batch, log, law=law, theta0=start, record_step=2e-3)
    (segment,) = segments(log, batch.cutoff)
    law.bind(model)
    theta = start.copy()
    state = law.initial_state(theta, segment.q[0], segment.qdot[0], model)
    zero_s, zero_Y = np.zeros(2), np.zeros((2, len(model.names)))
    for k in range(segment.t.size - 1):
        inputs = LawInput(
            segment.t[k], segment.q[k], segment.qdot[k], zero_s, zero_Y, segment.tau[k], model
        )
        update, rates = law.rates(inputs, theta, state)
        theta, state = theta + segment.step * update, state + segment.step * rates
    difference = (estimate.theta[-1] - theta) / sizes
    travelled = (estimate.theta[-1] - estimate.theta[0]) / sizes
    assert np.linalg.norm(difference) < 0.02 * np.linalg.norm(travelled)


def test_it_ends_at_the_batch_estimate(planar_2r: Robot) -> None:
    """With noise, the online estimate ends within 5 % of the batch one on excited directions."""
    log = clean_log(planar_2r, 10.0, viscous=0.3, coulomb=0.2, torque_noise=0.02, seed=7)
    batch = identify(planar_2r, log, friction="both")
    estimate = online(batch, log)
    assert batch.excited_error(estimate.final) < 0.05
    assert estimate.theta.shape == (estimate.t.size, len(batch.names))
    assert estimate.t[-1] == pytest.approx(log.t[-1] - log.t[0], abs=0.02)


def test_a_law_of_two_stages_runs_as_one_at_half_the_rate(planar_2r: Robot) -> None:
    """A law with filter_order 2 at λ_f runs as one first-order stage at λ_f / 2."""
    log = clean_log(planar_2r, 0.5, rate=500.0)
    batch = identify(planar_2r, log, cutoff=20.0)
    two = online(batch, log, law=Composite(1e-3, filter_rate=30.0), record_step=0.05)
    one = online(
        batch, log, law=Composite(1e-3, filter_rate=15.0, filter_order=1), record_step=0.05
    )
    np.testing.assert_array_equal(two.theta, one.theta)
    assert two.settings["filter_rate"] == 15.0
