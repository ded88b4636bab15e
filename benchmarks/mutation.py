"""Mutation testing of pinadapt's core with mutmut, one module at a time, and its kill rate.

Usage (from the repository root, venv active, about 5-40 min per module on one core)::

    python benchmarks/mutation.py                      # the core modules, in order
    python benchmarks/mutation.py regressor plant      # some of them
    python benchmarks/mutation.py --report             # only the table of the last runs
    python benchmarks/mutation.py --jobs 2 controller  # two mutants at a time
    python benchmarks/mutation.py gradient --mutant 'pinadapt.*rates__mutmut_3'  # rerun some
    python benchmarks/mutation.py composite --recheck  # survivors against tests added since
    python benchmarks/mutation.py loop --sample 100    # 100 random unchecked mutants

mutmut's configuration (which files may be mutated, which test files run) is the
``[tool.mutmut]`` table of ``pyproject.toml``. mutmut records which tests reach each
function and runs only those (fastest first, stopping at the first failure), so each module's
mutants are checked by the tests of that module and of the code that calls it. Results stay in
``mutants/`` (git-ignored) and are reused by later runs of unchanged functions.

Surviving mutants are judged by hand: each one is either killed by a new test or listed in
``benchmarks/mutation_equivalent.toml`` with the reason it cannot change any result. The kill
rate is killed / (mutants - judged equivalent); survivors that are not judged are printed.

``--recheck`` tests the survivors of a finished run against the tests added or changed since
that run (test functions whose code differs from the run's commit): mutmut resets every
verdict of a function when a test file that reaches it changes, so a plain rerun after new
tests costs the whole module again. A survivor passed every older test, so only a new or
changed test can kill it; each one runs in its own pytest process on mutmut's mutated copy
(``MUTANT_UNDER_TEST``), and the verdicts go to ``mutants/<module>/rechecks.json``, which
the report counts.
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

from _harness import begin, load, table, write

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENT = ROOT / "benchmarks" / "mutation_equivalent.toml"
WORK = ROOT / "mutants"  # git-ignored

#: The core, in the order to mutate (what the others depend on first): module, and the test
#: files that run on its mutants (its own tests and those of its nearest callers).
MODULES = {
    "regressor": (
        "pinadapt.model.regressor",
        ["test_regressor.py", "test_parameterization.py", "test_controller.py"],
    ),
    "base_parameters": (
        "pinadapt.model.base_parameters",
        ["test_base_parameters.py", "test_parameterization.py"],
    ),
    "plant": ("pinadapt.simulation.plant", ["test_plant.py", "test_simulation.py"]),
    "controller": (
        "pinadapt.control.controller",
        [
            "test_controller.py",
            "test_simulation.py",
            "test_actuators.py",
            "test_digital.py",
            "test_compiled.py",
        ],
    ),
    "loop": (
        "pinadapt.simulation.loop",
        [
            "test_simulation.py",
            "test_experiment.py",
            "test_sampled.py",
            "test_adaptation_laws.py",
            "test_bregman.py",
            "test_actuators.py",
        ],
    ),
    "result": (
        "pinadapt.simulation.result",
        ["test_simulation.py", "test_output.py", "test_sampled.py"],
    ),
    "gradient": (
        "pinadapt.control.adaptation.gradient",
        [
            "test_adaptation_laws.py",
            "test_adaptation_robust.py",
            "test_controller.py",
            "test_simulation.py",
        ],
    ),
    "none": ("pinadapt.control.adaptation.none", ["test_adaptation_laws.py"]),
    "robust": (
        "pinadapt.control.adaptation.robust",
        ["test_adaptation_robust.py", "test_adaptation_laws.py", "test_bregman.py"],
    ),
    "base": (
        "pinadapt.control.adaptation.base",
        [
            "test_adaptation_laws.py",
            "test_adaptation_robust.py",
            "test_adaptation_composite.py",
            "test_controller.py",
        ],
    ),
    "composite": (
        "pinadapt.control.adaptation.composite",
        ["test_adaptation_composite.py", "test_adaptation_laws.py"],
    ),
    "bregman": (
        "pinadapt.control.adaptation.bregman",
        ["test_bregman.py", "test_adaptation_laws.py"],
    ),
}

#: Modules whose code is in no compiled form (the C loop is built from the trajectory, the
#: parameterisation, the plant, the controller and the law): their mutants cannot change a
#: compiled loop, so their runs keep one cache of compiled loops for every mutant instead of
#: compiling afresh in each (``PINADAPT_TEST_CACHE_DIR``, read by ``tests/conftest.py``).
SHARED_CACHE = {"base_parameters", "loop", "result"}

#: Tests left out of every mutation run: each takes minutes and checks long-run bookkeeping
#: (log size over an hour) that the faster tests of the same code already reach.
SLOW = ["tests/test_simulation.py::test_one_hour_run_keeps_the_log_bounded"]

#: mutmut's verdicts of a mutant that no listed test killed (what --recheck tries again).
UNKILLED = ("survived", "no tests")

_LINE = re.compile(r"^\s*(pinadapt\.[\w.ǁ]+): (.+)$")


def _environment(short: str | None = None) -> dict[str, str]:
    """The environment for mutmut, without PYTHONPATH (mutmut puts its mutated copy first)."""
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    env.pop("PINADAPT_TEST_CACHE_DIR", None)
    if short in SHARED_CACHE:
        env["PINADAPT_TEST_CACHE_DIR"] = str(WORK / short / "compiled-cache")
    return env


def workspace(short: str, *, fresh: bool) -> Path:
    """A folder for one module's run: links to src/tests/robots and its own mutmut config.

    The config is ``pyproject.toml``'s ``[tool.mutmut]`` with ``only_mutate`` narrowed to the
    module and the test selection set to the module's test files.
    """
    module, tests = MODULES[short]
    folder = WORK / short
    if fresh and folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("src", "tests", "robots"):
        link = folder / name
        if not link.exists():
            link.symlink_to(ROOT / name, target_is_directory=True)
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    config = tomllib.loads(text)["tool"]["mutmut"]
    config["only_mutate"] = ["src/" + module.replace(".", "/") + ".py"]
    config["pytest_add_cli_args_test_selection"] = [f"tests/{name}" for name in tests]
    config["pytest_add_cli_args"] = [*config.get("pytest_add_cli_args", [])] + [
        arg for test in SLOW for arg in ("--deselect", test)
    ]
    lines = ["[tool.mutmut]"]
    lines += [f"{key} = {json.dumps(value)}" for key, value in config.items()]
    (folder / "pyproject.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


def run(short: str, jobs: int, *, fresh: bool, only: list[str] | None = None) -> None:
    """Run mutmut on every mutant of one module (or those matching ``only``), in its workspace."""
    folder = workspace(short, fresh=fresh)
    command = ["mutmut", "run", "--max-children", str(jobs), *(only or [])]
    print(f"$ cd {folder.relative_to(ROOT)} && {' '.join(command)}", flush=True)
    subprocess.run(command, cwd=folder, env=_environment(short), check=False)


def sample(short: str, size: int, seed: int, jobs: int, patterns: list[str] | None = None) -> None:
    """Run a random sample of ``size`` mutants among those of ``short`` not checked yet.

    The first call on a module only generates its mutants and runs the clean tests (a
    pattern that matches no mutant); the sample is drawn, seeded, from the unchecked ones
    (those matching one of ``patterns``, fnmatch, if given).
    """
    import fnmatch
    import random

    if not results(short):
        run(short, jobs, fresh=False, only=["pinadapt.no-such-mutant"])
    unchecked = sorted(
        k
        for k, v in results(short).items()
        if v == "not checked" and (not patterns or any(fnmatch.fnmatch(k, p) for p in patterns))
    )
    chosen = random.Random(seed).sample(unchecked, min(size, len(unchecked)))
    print(f"{short}: {len(chosen)} of {len(unchecked)} unchecked mutants (seed {seed})")
    if chosen:
        run(short, jobs, fresh=False, only=sorted(chosen))


def results(short: str) -> dict[str, str]:
    """Status of every mutant of one module (``killed``, ``survived``, ``no tests``, ...)."""
    folder = WORK / short
    if not (folder / "pyproject.toml").is_file():
        return {}
    out = subprocess.run(
        ["mutmut", "results", "--all", "true"],
        cwd=folder,
        env=_environment(),
        capture_output=True,
        text=True,
        check=False,
    ).stdout
    return {m.group(1): m.group(2) for m in map(_LINE.match, out.splitlines()) if m}


def changed_tests(commit: str, files: list[str], ran: set[str]) -> list[str]:
    """Node ids of the test functions in ``files`` that are new or changed since ``commit``.

    Every test of a file that was not among the run's test files (``ran``) counts as new.
    """
    ids = []
    for name in files:
        path = ROOT / "tests" / name
        old = (
            subprocess.run(
                ["git", "show", f"{commit}:tests/{name}"],
                cwd=ROOT,
                capture_output=True,
                text=True,
                check=False,
            ).stdout
            if f"tests/{name}" in ran
            else ""
        )
        before = {f.name: ast.dump(f) for f in _test_functions(old)}
        for function in _test_functions(path.read_text(encoding="utf-8")):
            if before.get(function.name) != ast.dump(function):
                ids.append(f"tests/{name}::{function.name}")
    return ids


def _test_functions(source: str) -> list[ast.FunctionDef]:
    """The module-level ``test_*`` functions of a test file's source ([] if it does not parse)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []
    return [
        node
        for node in tree.body
        if isinstance(node, ast.FunctionDef) and node.name.startswith("test_")
    ]


def recheck(short: str) -> None:
    """Test each unjudged survivor of a finished run against the tests added since the run."""
    folder = WORK / short
    stats = json.loads((folder / "mutants" / "mutmut-stats.json").read_text(encoding="utf-8"))
    config = tomllib.loads((folder / "pyproject.toml").read_text(encoding="utf-8"))["tool"]
    ran = set(config["mutmut"]["pytest_add_cli_args_test_selection"])
    tests = changed_tests(stats["git_commit"], MODULES[short][1], ran)
    judged = equivalent()
    done = _rechecks(short)
    survivors = [
        k
        for k, v in results(short).items()
        if v in UNKILLED and k not in judged and done.get(k) != "killed"
    ]
    print(f"{short}: {len(survivors)} survivors against {len(tests)} new or changed tests")
    if not tests:
        return
    env = _environment(short)
    env["PYTHONPATH"] = str(folder / "mutants" / "src")
    for name in survivors:
        env["MUTANT_UNDER_TEST"] = name
        code = subprocess.run(
            [
                sys.executable,
                "-m",
                "pytest",
                "-x",
                "-q",
                "-n",
                "0",
                "-p",
                "no:cacheprovider",
                *tests,
            ],
            cwd=ROOT,
            env=env,
            capture_output=True,
            check=False,
        ).returncode
        done[name] = {0: "survived", 1: "killed"}.get(code, f"pytest exit {code}")
        print(f"  {name}: {done[name]}", flush=True)
        (folder / "rechecks.json").write_text(json.dumps(done, indent=1), encoding="utf-8")


def _rechecks(short: str) -> dict[str, str]:
    """Verdicts of ``--recheck`` for one module's survivors (``killed``, ``survived``, ...)."""
    path = WORK / short / "rechecks.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def equivalent() -> dict[str, str]:
    """Mutants judged equivalent, with the reason (``benchmarks/mutation_equivalent.toml``)."""
    if not EQUIVALENT.is_file():
        return {}
    table = tomllib.loads(EQUIVALENT.read_text(encoding="utf-8"))
    return {name: str(reason) for name, reason in table.get("equivalent", {}).items()}


def wilson(successes: int, trials: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson's 95 % score interval of a proportion (E. B. Wilson, JASA 22, 1927)."""
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
    return centre - half / (1 + z * z / trials), centre + half / (1 + z * z / trials)


def row(short: str) -> dict[str, Any] | None:
    """The kill-rate figures of one module's last run (``None`` if it has not run)."""
    mine = results(short)
    if not mine:
        return None
    judged = equivalent()
    rechecked = 0
    for name, verdict in _rechecks(short).items():
        if mine.get(name) in UNKILLED and verdict == "killed":
            mine[name] = "killed"
            rechecked += 1
    checked = {k: v for k, v in mine.items() if v != "not checked"}
    killed = sum(1 for v in checked.values() if v == "killed")
    eq = sum(1 for k, v in checked.items() if k in judged and v != "killed")
    survivors = sorted(k for k, v in checked.items() if v != "killed" and k not in judged)
    real = len(checked) - eq
    out = {
        "module": MODULES[short][0].removeprefix("pinadapt.").replace(".", "/") + ".py",
        "scope": "whole" if len(checked) == len(mine) else "random sample",
        "mutants": len(mine),
        "checked": len(checked),
        "killed": killed,
        "killed_by_new_tests": rechecked,
        "equivalent": eq,
        "unjudged": [f"{k}: {checked[k]}" for k in survivors],
        "kill_rate": killed / real if real else None,
    }
    if real and len(checked) < len(mine):  # a sample: its 95 % interval
        out["kill_rate_95"] = list(wilson(killed, real))
    return out


def report(modules: list[str]) -> int:
    """Print the kill-rate table, update ``benchmarks/results/mutation.json``; 1 if unjudged."""
    stored = load("mutation") or {}
    stamp = begin("mutation", ["--report", *modules])
    cases = dict(stored.get("cases", {}))
    found = {short: figures for short in modules if (figures := row(short)) is not None}
    for short, figures in found.items():  # the modules that ran here replace their stored rows
        cases = {k: v for k, v in cases.items() if k.split(" ")[0] != short}
        cases[short] = figures | {
            "recorded": stamp["machine"]["date"][:10],
            "commit": stamp["commit"],
        }
    if found:
        write(stamp, cases)
    print(render(cases))
    unjudged = [line for c in cases.values() for line in c["unjudged"]]
    for line in unjudged:
        print("not judged:", line)
    return 1 if unjudged else 0


def render(cases: dict[str, Any]) -> str:
    """The kill-rate table of the stored rows."""
    rows = []
    for c in cases.values():
        rate = "n/a" if c["kill_rate"] is None else f"{100 * c['kill_rate']:.1f} %"
        if "kill_rate_95" in c:
            low, high = c["kill_rate_95"]
            rate += f" (95 %: {100 * low:.0f}–{100 * high:.0f} %)"
        killed = f"{c['killed']} ({c['killed_by_new_tests']})"
        rows.append(
            [
                f"{c['module']}: {c['scope']}",
                c["mutants"],
                c["checked"],
                killed,
                c["equivalent"],
                len(c["unjudged"]),
                rate,
                f"{c['recorded']} @ {c['commit']}",
            ]
        )
    header = ["module", "mutants", "checked", "killed (by tests written for survivors)"]
    header += ["judged equivalent", "surviving, not judged", "kill rate", "recorded"]
    return table(header, rows)


def main() -> int:
    """Run the selected modules' mutants, then report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("modules", nargs="*", help=f"some of {', '.join(MODULES)} (default all)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants tested at once (default 1)")
    parser.add_argument("--report", action="store_true", help="only print the last results")
    parser.add_argument(
        "--fresh", action="store_true", help="forget earlier results (after the code changed)"
    )
    parser.add_argument(
        "--mutant",
        action="append",
        metavar="PATTERN",
        help="rerun only these mutants (fnmatch, one module); with --sample: draw from them",
    )
    parser.add_argument(
        "--sample",
        type=int,
        metavar="N",
        help="run N random unchecked mutants of each module (an estimate of its kill rate)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    parser.add_argument(
        "--recheck",
        action="store_true",
        help="test the survivors of the last runs against the tests added since (see above)",
    )
    args = parser.parse_args()
    modules = args.modules or list(MODULES)
    unknown = sorted(set(modules) - set(MODULES))
    if unknown:
        parser.error(f"unknown module(s) {unknown}; choose from {', '.join(MODULES)}")
    if args.mutant and len(modules) != 1 and not args.sample:
        parser.error("--mutant needs exactly one module")
    if args.recheck:
        for short in modules:
            recheck(short)
    elif args.sample:
        for short in modules:
            sample(short, args.sample, args.seed, args.jobs, args.mutant)
    elif not args.report:
        for short in modules:
            run(short, args.jobs, fresh=args.fresh, only=args.mutant)
    return report(modules)


if __name__ == "__main__":
    sys.exit(main())
