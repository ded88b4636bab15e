"""identified.toml written and read back as a prior; the URDF of a physical estimate."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from _identification import clean_log, with_armature
from pinadapt import ConfigError, Identification, Robot, identify, read_identified
from pinadapt._files import read_toml
from pinadapt.identification import write_identified, write_urdf
from pinadapt.identification.files import identified_text


@pytest.fixture(scope="module")
def fit(planar_2r: Robot) -> Identification:
    """The 2R arm with friction, offset and armature, physically consistent."""
    rotor = with_armature(planar_2r, 0.05)
    log = clean_log(
        rotor, 8.0, viscous=0.3, coulomb=0.2, offset=[0.1, -0.2], armature=0.05, torque_noise=0.01
    )
    return identify(planar_2r, log, friction="both", offset=True, armature=True, physical=True)


def test_round_trip_as_a_prior(fit: Identification, planar_2r: Robot, tmp_path: Path) -> None:
    """read_identified gives back the base parameters, friction, offset and armature."""
    path = write_identified(
        tmp_path / "identified.toml", fit, validations=[("fit", fit.validate(fit_log(planar_2r)))]
    )
    prior = read_identified(path, planar_2r)
    assert prior.names == fit.model.base.names
    np.testing.assert_allclose(prior.base, fit.base)
    for kind in ("viscous", "coulomb", "offset", "armature"):
        np.testing.assert_allclose(getattr(prior, kind), fit.term(kind))
    np.testing.assert_allclose(prior.smoothing, fit.model.smoothing)
    assert prior.armature[0] == 0.0  # absorbed into the base parameters
    assert prior.friction == "both"
    assert prior.physical is True
    np.testing.assert_allclose(prior.standard, fit.standard)
    data = read_toml(path)
    assert data["armature"]["joint1"] == {"absorbed": "link1.Izz + 2.46364·link2.m"}
    assert set(data["validation"]["fit"]) >= {"rms", "relative", "unfiltered_rms"}
    assert data["model"]["unconstrained_physical"] in (True, False)


def fit_log(robot: Robot) -> object:
    """A short log of the 2R arm (for a validation entry)."""
    return clean_log(with_armature(robot, 0.05), 3.0, armature=0.05)


def test_refuses_another_arm(fit: Identification, ur5: Robot, tmp_path: Path) -> None:
    """A prior identified on other joints is refused, naming both."""
    path = write_identified(tmp_path / "identified.toml", fit)
    with pytest.raises(ConfigError, match="identified for the joints joint1, joint2; 'ur5' has"):
        read_identified(path, ur5)


def test_refuses_an_unknown_base_parameter(
    fit: Identification, planar_2r: Robot, tmp_path: Path
) -> None:
    """A base parameter of another base is named with the closest of this robot's."""
    text = identified_text(fit).replace('"link1.Izz + 2.46364·link2.m" =', '"link1.Iz" =', 1)
    path = tmp_path / "identified.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        read_identified(path, planar_2r)
    assert str(caught.value) == (
        f"{path}: base parameter 'link1.Iz' (did you mean 'link2.Izz'?) is not one of this "
        "robot's (identified for another arm or base?)"
    )


def test_refuses_other_files(planar_2r: Robot, tmp_path: Path) -> None:
    """A TOML file that is not an identified model says so."""
    path = tmp_path / "other.toml"
    path.write_text("x = 1\n", encoding="utf-8")
    with pytest.raises(ConfigError, match='not an identified model \\(no format = "pinadapt-'):
        read_identified(path, planar_2r)


def test_urdf_has_the_identified_inertials(
    fit: Identification, planar_2r: Robot, tmp_path: Path
) -> None:
    """The written URDF loads with exactly the identified standard parameters."""
    path = write_urdf(tmp_path / "identified.urdf", fit)
    loaded = Robot.from_urdf(path)
    np.testing.assert_allclose(loaded.standard_parameters().values, fit.standard, atol=1e-12)


def test_urdf_of_an_arm_with_merged_links(panda: Robot, tmp_path: Path) -> None:
    """Links merged into a body (the Panda's hand and locked fingers) lose their inertials."""
    log = clean_log(panda, 1.5, rate=200.0)
    fit = identify(panda, log, cutoff=10.0)
    standard = 1.1 * panda.standard_parameters().values
    path = write_urdf(tmp_path / "panda.urdf", dataclasses.replace(fit, standard=standard))
    fingers = ["panda_finger_joint1", "panda_finger_joint2"]
    loaded = Robot.from_urdf(path, package_dirs=panda.package_dirs, locked_joints=fingers)
    np.testing.assert_allclose(loaded.standard_parameters().values, standard, atol=1e-12)


def test_urdf_needs_a_physical_estimate(planar_2r: Robot, tmp_path: Path) -> None:
    """A least-squares estimate has no standard parameters to write."""
    fit = identify(planar_2r, clean_log(planar_2r, 3.0))
    with pytest.raises(ValueError, match="has no standard parameters \\(physical=True\\)"):
        write_urdf(tmp_path / "x.urdf", fit)


def test_a_run_starts_from_the_identified_model(
    fit: Identification, planar_2r: Robot, tmp_path: Path
) -> None:
    """A run from identified.toml starts at its base parameters, with its other terms known.

    With --adapt-friction and --adapt-armature, those start at their identified values.
    """
    from pinadapt import arm_experiment
    from pinadapt.control.known import KnownTorque
    from pinadapt.simulation.options import LoopOptions

    path = write_identified(tmp_path / "identified.toml", fit)
    ex = arm_experiment(planar_2r, t_final=0.2, trajectory="sines", prior=str(path))
    np.testing.assert_allclose(
        ex.theta_hat0, np.clip(fit.base, ex.controller.lower, ex.controller.upper)
    )
    known = ex.controller.parameterization
    assert isinstance(known, KnownTorque)
    np.testing.assert_allclose(known.viscous, fit.term("viscous"))
    np.testing.assert_allclose(known.offset, fit.term("offset"))
    adapted = arm_experiment(
        planar_2r, t_final=0.2, trajectory="sines", prior=str(path),
        loop=LoopOptions(adapt_friction=True, adapt_armature=True),
    )  # fmt: skip
    n, p = 2, len(fit.base)
    np.testing.assert_allclose(adapted.theta_hat0[p : p + n], fit.term("armature"))
    np.testing.assert_allclose(adapted.theta_hat0[p + n : p + 2 * n], fit.term("viscous"))
    np.testing.assert_allclose(adapted.theta_hat0[p + 2 * n :], fit.term("coulomb"))
    assert adapted.controller.parameterization.rigid.rigid.viscous.tolist() == [0.0, 0.0]
    result = adapted.run(log_every=20)
    assert np.all(np.isfinite(result.theta_hat))
