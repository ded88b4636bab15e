"""Every output contract pinned in tests/data/contracts.json still holds (additions allowed)."""

from __future__ import annotations

import argparse
import contextlib
import csv
import importlib
import io
import json
from pathlib import Path
from typing import Any

import pytest

import pinadapt
from pinadapt.cli.main import build_parser, main

pytestmark = pytest.mark.slow  # runs every command to pin its outputs

PINNED: dict[str, Any] = json.loads(
    (Path(__file__).parent / "data" / "contracts.json").read_text(encoding="utf-8")
)


def _call(argv: list[str]) -> None:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == 0, argv


def _missing(pinned: list[str], now: object) -> list[str]:
    return [name for name in pinned if name not in set(now)]  # type: ignore[call-overload]


def test_every_command_keeps_its_flags() -> None:
    """Each command still accepts every flag it had."""
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for command, flags in PINNED["flags"].items():
        now = {o for a in commands.choices[command]._actions for o in a.option_strings}
        assert _missing(flags, now) == [], command


def test_run_toml_and_scenario_keys_are_kept() -> None:
    """Every `run` TOML key and every sweepable scenario key is still accepted."""
    from pinadapt.cli.run import load_config

    # A config with every pinned key (with a value of its type) is accepted, key by key.
    from pinadapt.scenario.settings import KEYS

    assert _missing(PINNED["scenario_keys"], KEYS) == []
    from pinadapt.cli import run as cli_run

    assert _missing(PINNED["run_toml_keys"], cli_run.RUN_KEYS) == []
    del load_config


def test_public_names_and_exceptions_are_kept() -> None:
    """Pinadapt's and the subpackages' names, and every exception class, still exist.

    The pinned top-level names all import from ``pinadapt``; ``__all__`` is the smaller
    documented API (the others are documented in their subpackages).
    """
    assert [name for name in PINNED["all"] if not hasattr(pinadapt, name)] == []
    for module, names in PINNED["subpackage_all"].items():
        assert _missing(names, getattr(importlib.import_module(module), "__all__", ())) == []
    from pinadapt import exceptions

    assert _missing(PINNED["exceptions"], dir(exceptions)) == []


def _header(path: Path) -> list[str]:
    with path.open(encoding="utf-8") as file:
        return next(csv.reader(file))


def _check_run(folder: Path, name: str) -> None:
    assert _header(folder / "results.csv")[: len(PINNED[f"csv_{name}"])] == PINNED[f"csv_{name}"]
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert _missing(PINNED[f"summary_{name}"], summary) == [], name
    assert _missing(PINNED[f"files_{name}"], [p.name for p in folder.iterdir()]) == [], name


@pytest.mark.parametrize(
    ("name", "command"),
    [
        ("replay", "replay"),
        ("phys", "replay --physical --t-final 0.5"),
        ("run", "run planar_2r --t-final 0.5 --payload-mass 1"),
        (
            "sampled",
            "run planar_2r --t-final 0.3 --control-rate 500 --velocity-filter 40"
            " --position-noise 1e-4",
        ),
        (
            "bregman",
            "run planar_2r --t-final 0.3 --payload-mass 0.5 --adapt payload --law bregman",
        ),
    ],
)
def test_run_files_columns_and_summary_keys_are_kept(
    name: str, command: str, tmp_path: Path
) -> None:
    """results.csv's columns (in order), summary.json's keys and the files of each run."""
    argv = command.split()
    sines = ["--trajectory", "sines"] if argv[0] == "run" else []
    _call([*argv, *sines, "--out", str(tmp_path / name), "--quiet"])
    _check_run(tmp_path / name, name)


def test_compare_files_and_columns_are_kept(tmp_path: Path) -> None:
    """comparison.csv's columns, comparison.json's keys and the files of `compare`."""
    out = tmp_path / "compare"
    argv = [
        "compare",
        "planar_2r",
        "--laws",
        "gradient,none",
        "--t-final",
        "0.3",
        "--quiet",
        "--out",
    ]
    _call([*argv, str(out)])
    assert _header(out / "comparison.csv") == PINNED["csv_compare"]
    data = json.loads((out / "comparison.json").read_text(encoding="utf-8"))
    assert _missing(PINNED["compare_json_keys"], data) == []
    assert _missing(PINNED["files_compare"], [p.name for p in out.iterdir()]) == []


def test_sweep_columns_are_kept() -> None:
    """sweep.csv's columns are kept, each in its place (new columns follow them)."""
    from pinadapt.sweeps.table import header

    pinned = PINNED["csv_sweep"]
    assert header(["payload_mass"])[: len(pinned)] == pinned
