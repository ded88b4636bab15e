"""Tests of the benchmark suite's harness and README (benchmarks/_harness.py, readme.py)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import _harness  # noqa: E402 - the benchmarks' folder is not a package
import readme  # noqa: E402


def test_readme_tables_are_what_the_results_files_hold():
    """Both READMEs' generated blocks equal their rendering from benchmarks/results/."""
    text = readme.README.read_text(encoding="utf-8")
    assert readme.render(text) == text, "run python benchmarks/readme.py"
    project = readme.PROJECT_README.read_text(encoding="utf-8")
    assert readme.render_tables(project) == project, "run python benchmarks/readme.py"


def test_every_suite_benchmark_has_a_block_in_the_readme():
    """Each benchmark of the suite that exists has its results block in the README."""
    text = readme.README.read_text(encoding="utf-8")
    for name in readme.SUITE:
        if (BENCHMARKS / f"{name}.py").is_file():
            assert f"<!-- results: {name} -->" in text, name


def test_a_benchmark_run_writes_its_cases_stamped(tmp_path):
    """A benchmark's run stores each case's numbers, n/a and errors, with its stamp."""
    toy = tmp_path / "toy.py"
    toy.write_text(
        textwrap.dedent(
            f"""
            import sys
            sys.path.insert(0, {str(BENCHMARKS)!r})
            import _harness
            from pathlib import Path
            _harness.RESULTS = Path({str(tmp_path)!r})

            def absent(quick):
                raise _harness.NotAvailable("no such thing here")

            def broken(quick):
                raise ValueError("bad")

            CASES = {{"fast": lambda quick: {{"x_us": 1.5, "quick": quick}}, "absent": absent,
                      "broken": broken}}
            TARGETS = (_harness.Target("x", "fast.x_us", "<=", 2.0, "µs"),)

            def render(cases):
                return _harness.table(["case", "x"], [[k, c["x_us"]] for k, c in cases.items()])

            sys.exit(_harness.main())
            """
        ),
        encoding="utf-8",
    )
    done = subprocess.run([sys.executable, str(toy), "--quick"], capture_output=True, text=True)
    assert done.returncode == 1  # the broken case
    data = json.loads((tmp_path / "toy.json").read_text(encoding="utf-8"))
    assert data["quick"] is True
    assert data["command"] == "python benchmarks/toy.py --quick"
    assert len(data["load_average"]["start"]) == 3
    assert len(data["load_average"]["end"]) == 3
    assert data["cases"]["fast"] == {"x_us": 1.5, "quick": True}
    assert data["cases"]["absent"] == {"n/a": "no such thing here"}
    assert data["cases"]["broken"] == {"error": "ValueError: bad"}
    assert "| fast | 1.5 |" in done.stdout
    assert "- absent: no such thing here" in done.stdout
    target = _harness.Target("x", "fast.x_us", "<=", 2.0, "µs")
    assert target.check(data["cases"]) == (1.5, "pass")
    assert target.check({}) == (None, "n/a")


def test_unknown_case_is_refused_with_the_closest():
    """Naming a case a benchmark does not have lists its cases and suggests the closest."""
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / "steps.py"), "pand"], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "did you mean 'panda'?" in done.stdout
