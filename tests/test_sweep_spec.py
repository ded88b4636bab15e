"""Sweep files: grids, random draws, stable ids and every kind of bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pinadapt import ConfigError, SweepSpec
from pinadapt.scenario import scenario_id

BASE = {"robot": "planar_2r", "t_final": 0.3}


def test_grid_is_the_cartesian_product_in_file_order() -> None:
    """A 2 x 3 grid gives 6 scenarios, the last key varying fastest, base settings in each."""
    spec = SweepSpec.from_mapping({**BASE, "grid": {"payload_mass": [0.1, 0.2], "seed": [1, 2, 3]}})
    scenarios = spec.scenarios()
    assert len(spec) == len(scenarios) == 6
    assert [(s["payload_mass"], s["seed"]) for s in scenarios] == [
        (m, k) for m in (0.1, 0.2) for k in (1, 2, 3)
    ]
    assert all(s["robot"] == "planar_2r" and s["t_final"] == 0.3 for s in scenarios)
    assert spec.swept == ("payload_mass", "seed")


def test_random_draws_follow_their_distributions_and_seed() -> None:
    """Draws are numpy's default_rng(seed) in sorted key order, per grid point."""
    data = {
        **BASE,
        "grid": {"payload_mass": [0.0, 1.0]},
        "random": {
            "seed": 7,
            "count": 50,
            "adaptation_rate": {"log_uniform": [0.1, 10.0]},
            "bandwidth": {"uniform": [3, 8]},
            "initial_scale": {"normal": [1.0, 0.1]},
            "harmonics": {"choice": [2, 3]},
        },
    }
    spec = SweepSpec.from_mapping(data)
    scenarios = spec.scenarios()
    assert len(scenarios) == 100
    first = scenarios[:50]
    assert [s["adaptation_rate"] for s in first] == [s["adaptation_rate"] for s in scenarios[50:]]
    rng = np.random.default_rng(7)
    expected = np.exp(rng.uniform(math.log(0.1), math.log(10.0), size=50))
    assert [s["adaptation_rate"] for s in first] == expected.tolist()
    assert all(3 <= s["bandwidth"] <= 8 for s in first)
    assert {s["harmonics"] for s in first} == {2, 3}
    assert all(isinstance(s["harmonics"], int) for s in first)
    reordered = dict(reversed(list(data["random"].items())))  # type: ignore[union-attr]
    again = SweepSpec.from_mapping({**data, "random": reordered})
    assert again.ids() == spec.ids()


def test_random_seed_setting_is_a_distribution_when_a_table() -> None:
    """In [random], a table named seed draws trajectory seeds; a number seeds the sampler."""
    spec = SweepSpec.from_mapping({**BASE, "random": {"count": 4, "seed": {"choice": [5, 6]}}})
    assert {s["seed"] for s in spec.scenarios()} <= {5, 6}
    assert spec.swept == ("seed",)


def test_variants_combine_named_settings_with_the_grid() -> None:
    """Each grid point takes one variant of each dimension, the last dimension fastest."""
    data = {
        **BASE,
        "grid": {"seed": [1, 2]},
        "variants": {
            "law": {"gradient": {}, "bregman": {"law": "bregman", "adapt": "standard"}},
            "loop": {"ideal": {}, "sampled": {"control_rate": 500, "velocity_filter": 40}},
        },
    }
    spec = SweepSpec.from_mapping(data)
    labelled = spec.labelled()
    assert len(spec) == len(labelled) == 8
    assert [names for names, _ in labelled[:4]] == [
        {"law": law, "loop": loop}
        for law in ("gradient", "bregman")
        for loop in ("ideal", "sampled")
    ]
    names, settings = labelled[3]
    assert names == {"law": "bregman", "loop": "sampled"}
    assert settings == {
        **BASE,
        "seed": 1,
        "law": "bregman",
        "adapt": "standard",
        "control_rate": 500.0,
        "velocity_filter": 40.0,
    }
    assert labelled[0][1] == {**BASE, "seed": 1}  # the empty variants: the base's settings
    assert spec.scenarios() == [s for _, s in labelled]
    arms = {"a": {"robot": "ur5"}, "b": {"robot": "panda", "payload_mass": 0.5}}
    by_arm = SweepSpec.from_mapping({"t_final": 0.3, "variants": {"arm": arms}}).scenarios()
    assert by_arm == [{"t_final": 0.3, "robot": "ur5"}, {"t_final": 0.3, **arms["b"]}]
    assert spec.swept == ("seed", "law", "adapt", "control_rate", "velocity_filter")
    assert len(set(spec.ids())) == 8


def test_a_sweep_without_variants_keeps_its_scenarios() -> None:
    """Grid and draws alone give the scenarios in the same order, each with no variant names."""
    spec = SweepSpec.from_mapping(
        {**BASE, "grid": {"dt": [0.001, 0.002]}, "random": {"count": 2, "seed": {"choice": [4]}}}
    )
    assert spec.labelled() == [
        ({}, {**BASE, "dt": dt, "seed": 4}) for dt in (0.001, 0.001, 0.002, 0.002)
    ]


def test_ids_are_the_scenario_ids() -> None:
    """Each id is the hash of the resolved settings."""
    spec = SweepSpec.from_mapping({**BASE, "grid": {"dt": [0.001, 0.002]}})
    assert spec.ids() == [scenario_id({**BASE, "dt": dt}) for dt in (0.001, 0.002)]


def test_file_reads_like_the_mapping(tmp_path: Path) -> None:
    """A TOML file gives the same spec as its mapping."""
    path = tmp_path / "s.toml"
    path.write_text(
        'robot = "planar_2r"\nt_final = 0.3\n[grid]\npayload_mass = [0.1, 0.2]\n',
        encoding="utf-8",
    )
    spec = SweepSpec.from_file(path)
    assert (
        spec.ids() == SweepSpec.from_mapping({**BASE, "grid": {"payload_mass": [0.1, 0.2]}}).ids()
    )
    assert spec.source == str(path)


@pytest.mark.parametrize(
    ("data", "fragments"),
    [
        ({**BASE, "t_finl": 1.0}, ["unknown key 't_finl'", "did you mean 't_final'", "keys are:"]),
        ({**BASE, "grid": {"payload_mas": [1.0]}}, ["[grid]", "did you mean 'payload_mass'"]),
        ({**BASE, "grid": {"payload_mass": []}}, ["'payload_mass' is empty"]),
        ({**BASE, "grid": {"payload_mass": 1.0}}, ["must be a list of values"]),
        ({**BASE, "grid": {"harmonics": [2, 2.5]}}, ["'harmonics' must be a whole number"]),
        ({**BASE, "grid": {"t_final": [1.0]}}, ["fixed in the base scenario too"]),
        ({**BASE, "grid": 3}, ["must be a table"]),
        ({"t_final": 0.3}, ["no robot"]),
        (
            {**BASE, "random": {"count": 2, "dt": {"uniform": [0.002, 0.001]}}},
            ["uniform needs low < high"],
        ),
        (
            {**BASE, "random": {"count": 2, "dt": {"log_uniform": [0.0, 0.001]}}},
            ["log_uniform needs 0 < low"],
        ),
        (
            {**BASE, "random": {"count": 2, "dt": {"normal": [0.001, -1.0]}}},
            ["standard deviation > 0"],
        ),
        ({**BASE, "random": {"count": 2, "dt": {"uniform": [0.1]}}}, ["two finite numbers"]),
        ({**BASE, "random": {"count": 2, "dt": {"gauss": [0.1, 0.2]}}}, ["unknown distribution"]),
        (
            {**BASE, "random": {"count": 2, "dt": {"uniformm": [0.1, 0.2]}}},
            ["did you mean 'uniform'", "distributions are: uniform, normal, log_uniform, choice"],
        ),
        ({**BASE, "random": {"count": 2, "seed": {"choice": []}}}, ["at least one value"]),
        ({**BASE, "random": {"count": 2, "harmonics": {"uniform": [1, 4]}}}, ["use", "choice"]),
        ({**BASE, "random": {"dt": {"uniform": [0.001, 0.002]}}}, ["needs count"]),
        (
            {**BASE, "random": {"count": 0, "dt": {"uniform": [0.001, 0.002]}}},
            ["'count' must be >= 1"],
        ),
        ({**BASE, "random": {"count": 3}}, ["no distribution"]),
        ({**BASE, "variants": {"law": {}}}, ["[variants.law]", "is empty"]),
        ({**BASE, "variants": {"law": {"a": {"lw": "none"}}}}, ["did you mean 'law'"]),
        ({**BASE, "variants": {"law": {"a": {"law": "nope"}}}}, ["'law' must be one of"]),
        ({**BASE, "variants": {"loop": {"a": {"t_final": 1.0}}}}, ["fixed in the base"]),
        (
            {**BASE, "grid": {"dt": [0.001]}, "variants": {"loop": {"a": {"dt": 0.002}}}},
            ["'dt' is in [grid] too"],
        ),
        (
            {**BASE, "variants": {"a": {"x": {"dt": 0.002}}, "b": {"y": {"dt": 0.001}}}},
            ["[variants.b]", "'dt' is in [variants.a] too"],
        ),
        (
            {
                **BASE,
                "variants": {"a": {"x": {"dt": 0.002}}},
                "random": {"count": 2, "dt": {"uniform": [0, 1]}},
            },
            ["'dt' is in [variants] too"],
        ),
        ({**BASE, "variants": {"law": {"a": 3}}}, ["must be a table"]),
        ({"variants": {"arm": {"a": {"robot": "ur5"}, "b": {"dt": 0.002}}}}, ["no robot"]),
        (
            {**BASE, "grid": {"dt": [0.001]}, "random": {"count": 2, "dt": {"uniform": [0, 1]}}},
            ["in [grid] too"],
        ),
    ],
)
def test_bad_sweeps_are_config_errors(data: dict, fragments: list[str]) -> None:
    """Unknown keys, empty grids, bad distributions and bounds are errors that say why."""
    with pytest.raises(ConfigError) as caught:
        SweepSpec.from_mapping(data)
    for fragment in fragments:
        assert fragment in str(caught.value)


def test_bad_toml_is_a_config_error(tmp_path: Path) -> None:
    """Invalid TOML and a missing file are config errors naming the file."""
    path = tmp_path / "bad.toml"
    path.write_text("robot = \n", encoding="utf-8")
    with pytest.raises(ConfigError, match="invalid TOML"):
        SweepSpec.from_file(path)
    with pytest.raises(ConfigError, match="cannot read"):
        SweepSpec.from_file(tmp_path / "missing.toml")
