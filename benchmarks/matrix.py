"""The scenario matrix: every adaptation law × loop × example arm, with the defaults, checked.

The ``matrix`` case runs the sweep file ``benchmarks/matrix.toml`` (5 laws × 6 loops × 9 arms
= 270 scenarios of 10 s, the defaults of ``pinadapt run`` with a payload at 4 s) on the
project's sweep machinery (:func:`pinadapt.sweeps.runner.execute` on a local Dask cluster of
:data:`WORKERS` processes; each cell is a :func:`pinadapt.run_scenario`, the code path of
``pinadapt run``), then applies the checks of ``benchmarks/matrix_checks.toml`` to every
cell (a cell is ``arm/law/loop``, named by the sweep file's variants). A failed check that the
checks file lists as expected (a physical reason, or a claim that does not apply) is shown
as such; any other failed check fails the cell, and ``python benchmarks/matrix.py`` exits 1.

``--quick``: the arms planar_2r and panda, 3 s (60 cells). The rows go to
``pinadapt-runs/matrix[-quick]-<tree of src/>/sweep.csv``; a run stopped part-way resumes
there (the sweep skips finished rows; another ``src/`` starts afresh). Writes
``benchmarks/results/matrix.json`` (every cell's figures and checks, the wall time of the
whole matrix) and ``benchmarks/results/matrix.png`` (the heat map: arms × (law, loop),
colour the after-payload RMS, each cell's verdict).

    python benchmarks/matrix.py [--quick] [matrix]
"""

from __future__ import annotations

import fnmatch
import math
import subprocess
import sys
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

from _harness import RESULTS, ROOT, Target, fmt, load, main, table

HERE = Path(__file__).resolve().parent
SWEEP = HERE / "matrix.toml"
CHECKS = HERE / "matrix_checks.toml"
IMAGE = RESULTS / "matrix.png"
#: Worker processes of the local cluster (the machine's two cores).
WORKERS = 2
QUICK_ARMS = ("planar_2r", "panda")
QUICK_T_FINAL = 3.0
#: The figures a cell keeps in the results file.
KEPT = (
    "rms_after",
    "parameter_error",
    "final_error",
    "peak_tau",
    "torque_limit_ratio",
    "saturated_fraction",
    "consistent_fraction",
    "wall_time_s",
)
#: What "runs" needs finite.
FINITE = ("rms_after", "final_error", "peak_tau", "parameter_error")
ADAPTIVE = ("gradient", "composite", "bregman_standard", "bregman_payload")

TARGETS = (Target("scenario matrix: cells that fail a check", "matrix.counts.FAIL", "<=", 0, ""),)


class Expected(NamedTuple):
    """A check some cells cannot pass: ``arm``, ``law``, ``loop`` patterns and the reason."""

    arm: str
    law: str
    loop: str
    check: str
    reason: str

    def covers(self, cell: str, check: str) -> bool:
        """Whether this entry covers ``check`` of ``cell`` (``arm/law/loop``)."""
        patterns = (self.arm, self.law, self.loop)
        parts = cell.split("/")
        return check == self.check and all(map(fnmatch.fnmatchcase, parts, patterns))


class Check(NamedTuple):
    """One check of one cell: its value against its bound, and ``pass``, ``FAIL``, ``n/a``."""

    name: str
    value: Any
    op: str
    bound: Any
    status: str


# ----------------------------------------------------------------------------- the sweep
def sweep_spec(arms: Iterable[str] | None = None, t_final: float | None = None) -> Any:
    """The sweep of ``matrix.toml``, with only ``arms`` and another ``t_final`` if given."""
    from pinadapt import SweepSpec
    from pinadapt._files import read_toml

    data = read_toml(SWEEP)
    if arms is not None:
        chosen = set(arms)
        data["variants"]["arm"] = {k: v for k, v in data["variants"]["arm"].items() if k in chosen}
    if t_final is not None:
        data["t_final"] = t_final
    return SweepSpec.from_mapping(data, source=str(SWEEP.relative_to(ROOT)))


def source_stamp() -> str:
    """What the rows depend on: the tree of ``src/`` at HEAD, ``-dirty`` with changes there."""
    git = ["git", "-C", str(ROOT)]
    tree = subprocess.run([*git, "rev-parse", "--short", "HEAD:src"], capture_output=True,
                          text=True, check=False).stdout.strip()  # fmt: skip
    changes = subprocess.run([*git, "status", "--porcelain", "src"], capture_output=True,
                             text=True, check=False).stdout.strip()  # fmt: skip
    return (tree or "unknown") + ("-dirty" if changes else "")


def read_checks() -> tuple[dict[str, float], list[Expected]]:
    """The bounds and the expected failures of ``matrix_checks.toml``."""
    from pinadapt._files import read_toml

    data = read_toml(CHECKS)
    return dict(data["checks"]), [Expected(**entry) for entry in data.get("expected", [])]


def run_sweep(spec: Any, out: Path) -> tuple[list[dict[str, str]], dict[str, Any]]:
    """The rows of ``spec`` (run on a local cluster, resumed from ``out``) and how long."""
    from pinadapt.sweeps.runner import execute, local_client, unfinished

    start, done = time.perf_counter(), [0]
    todo = unfinished(spec, out)

    def progress(row: Mapping[str, str]) -> None:
        done[0] += 1
        print(f"[matrix] {done[0]}/{todo} {row['id']} {row['status']}", file=sys.stderr)

    if todo:
        with local_client(WORKERS) as client:
            outcome = execute(spec, client, out=out, plot=False, on_row=progress)
    else:
        outcome = execute(spec, None, out=out, plot=False)
    timing = {
        "workers": WORKERS,
        "sweep_wall_s": time.perf_counter() - start,
        "rows_run": todo,
        "rows_resumed": outcome.skipped,
    }
    return outcome.rows, timing


def cells_of(spec: Any, rows: list[dict[str, str]]) -> dict[str, dict[str, Any]]:
    """Each row as a cell ``arm/law/loop``: its status, message and kept figures."""
    from pinadapt.scenario import scenario_id

    by_id = {row["id"]: row for row in rows}
    out: dict[str, dict[str, Any]] = {}
    for names, settings in spec.labelled():
        row = by_id.get(scenario_id(settings))
        if row is None:
            continue
        figures = {k: float(row[k]) if row[k] else math.nan for k in KEPT}
        cell = f"{names['arm']}/{names['law']}/{names['loop']}"
        out[cell] = {"status": row["status"], "message": row["message"][:300], **figures}
    return out


# ----------------------------------------------------------------------------- checks
def _compare(name: str, value: float, op: str, bound: float) -> Check:
    if not (math.isfinite(value) and math.isfinite(bound)):
        return Check(name, value, op, bound, "n/a")
    ok = value <= bound if op == "<=" else value >= bound
    return Check(name, value, op, bound, "pass" if ok else "FAIL")


def _ratio(cell: Mapping[str, Any], other: Mapping[str, Any] | None, key: str) -> float:
    """``cell[key] / other[key]``; NaN where ``other`` did not run or is not positive."""
    if other is None or other["status"] != "ok" or not other[key] > 0:
        return math.nan
    return float(cell[key] / other[key])


def runs(cell: Mapping[str, Any]) -> Check:
    """``runs``: status ok and every figure of :data:`FINITE` finite."""
    finite = all(math.isfinite(cell[k]) for k in FINITE)
    value = cell["status"] if cell["status"] != "ok" or finite else "not finite"
    return Check("runs", value, "=", "ok", "pass" if value == "ok" else "FAIL")


def loop_checks(key: str, cells: Mapping[str, Any], bounds: Mapping[str, float]) -> list[Check]:
    """``within_limits`` where limited, then ``ideal_rms`` or ``loop_rms``."""
    arm, law, loop = key.split("/")
    cell, out = cells[key], []
    if math.isfinite(cell["torque_limit_ratio"]):
        limit = bounds["torque_limit_ratio"]
        out.append(_compare("within_limits", cell["torque_limit_ratio"], "<=", limit))
    if loop == "ideal":
        out.append(_compare("ideal_rms", cell["rms_after"], "<=", bounds["ideal_rms"]))
    else:
        ratio = _ratio(cell, cells.get(f"{arm}/{law}/ideal"), "rms_after")
        out.append(_compare("loop_rms", ratio, "<=", bounds["loop_rms_ratio"]))
    return out


def law_checks(key: str, cells: Mapping[str, Any], bounds: Mapping[str, float]) -> list[Check]:
    """The checks of the cell's law: composite against gradient, bregman physical, none."""
    arm, law, loop = key.split("/")
    cell = cells[key]
    if law == "composite":
        gradient = cells.get(f"{arm}/gradient/{loop}")
        parameters = _ratio(cell, gradient, "parameter_error")
        bound = bounds["composite_parameter_ratio"]
        return [
            _compare("composite_parameters", parameters, "<=", bound),
            _compare("composite_rms", _ratio(cell, gradient, "rms_after"), "<=",
                     bounds["composite_rms_ratio"]),
        ]  # fmt: skip
    if law.startswith("bregman"):
        limit = bounds["consistent_fraction"]
        return [_compare("physical", cell["consistent_fraction"], ">=", limit)]
    if law == "none":
        ran = [cells.get(f"{arm}/{name}/{loop}") for name in ADAPTIVE]
        rms = [c["rms_after"] for c in ran if c is not None and c["status"] == "ok"]
        best = {"status": "ok", "rms_after": min(rms, default=math.nan)}
        return [_compare("none_not_better", _ratio(cell, best, "rms_after"), ">=", 1.0)]
    return []


def verdict(
    key: str, cells: Mapping[str, Any], bounds: Mapping[str, float], expected: list[Expected]
) -> dict[str, Any]:
    """Cell ``key``'s checks and verdict: ``pass``, ``expected`` or ``FAIL``.

    A failed check an entry of ``expected`` covers is ``expected`` (with its reason); a
    covered check that passes is listed under ``unexpected_pass``.
    """
    checks = [runs(cells[key])]
    if checks[0].status == "pass":
        checks += loop_checks(key, cells, bounds) + law_checks(key, cells, bounds)
    reasons, surprises, out = [], [], []
    for check in checks:
        entry = next((e for e in expected if e.covers(key, check.name)), None)
        status = check.status
        if entry is not None and status == "FAIL":
            status = "expected"
            reasons.append(entry.reason)
        elif entry is not None and status == "pass":
            surprises.append(check.name)
        out.append([check.name, check.value, check.op, check.bound, status])
    statuses = {c[4] for c in out}
    status = "FAIL" if "FAIL" in statuses else "expected" if "expected" in statuses else "pass"
    return {"verdict": status, "checks": out, "reasons": reasons, "unexpected_pass": surprises}


def evaluate(
    cells: Mapping[str, Any], bounds: Mapping[str, float], expected: list[Expected]
) -> dict[str, dict[str, Any]]:
    """Every cell with its :func:`verdict`."""
    return {key: {**cell, **verdict(key, cells, bounds, expected)} for key, cell in cells.items()}


# ----------------------------------------------------------------------------- heat map
def _axes_of(cells: Mapping[str, Any]) -> tuple[list[str], list[tuple[str, str]]]:
    """The arms (rows) and the (law, loop) columns, in the sweep file's order."""
    arms = list(dict.fromkeys(key.split("/")[0] for key in cells))
    columns = list(dict.fromkeys(tuple(key.split("/")[1:]) for key in cells))
    return arms, columns  # type: ignore[return-value]


#: Short names of the checks in the heat map's cells.
SHORT = {
    "runs": "runs",
    "within_limits": "limits",
    "ideal_rms": "0.02 rad",
    "loop_rms": "3x ideal",
    "composite_parameters": "θ vs grad.",
    "composite_rms": "RMS vs grad.",
    "physical": "physical",
    "none_not_better": "none best",
}


def _annotation(cell: Mapping[str, Any]) -> str:
    """A cell's text: its after-payload RMS, its verdict, the checks that failed."""
    rms = cell["rms_after"]
    text = f"{rms:.1e}".replace("e-0", "e-") if math.isfinite(rms) else cell["status"]
    failed = [SHORT[c[0]] for c in cell["checks"] if c[4] in ("FAIL", "expected")]
    mark = {"pass": "ok", "FAIL": "FAIL", "expected": "exp."}[cell["verdict"]]
    return "\n".join([text, mark, *failed])


def heat_map(cells: Mapping[str, Any], path: Path, title: str) -> Path:
    """Draw the matrix into ``path``: arms × (law, loop), colour the after-payload RMS."""
    import numpy as np
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    arms, columns = _axes_of(cells)
    grid = np.full((len(arms), len(columns)), np.nan)
    for key, cell in cells.items():
        arm, law, loop = key.split("/")
        grid[arms.index(arm), columns.index((law, loop))] = cell["rms_after"]
    size = (3.0 + 0.72 * len(columns), 2.6 + 0.62 * len(arms))
    figure = Figure(figsize=size, dpi=100, layout="constrained")
    axes = figure.add_subplot()
    finite = grid[np.isfinite(grid) & (grid > 0)]
    norm = LogNorm(float(finite.min()), float(finite.max())) if finite.size else None
    axes.set_facecolor("0.85")  # cells without a figure
    image = axes.imshow(grid, cmap="viridis", norm=norm, aspect="auto")
    for key, cell in cells.items():
        arm, law, loop = key.split("/")
        i, j = arms.index(arm), columns.index((law, loop))
        value = grid[i, j]
        dark = norm is not None and math.isfinite(value) and float(norm(value)) < 0.6
        axes.text(j, i, _annotation(cell), ha="center", va="center", fontsize=6,
                  color="white" if dark else "black")  # fmt: skip
        _frame(axes, i, j, cell["verdict"])
    _label_axes(axes, arms, columns)
    colorbar = figure.colorbar(image, ax=axes, fraction=0.015, pad=0.005)
    colorbar.set_label("after-payload RMS tracking error [rad]")
    figure.legend(handles=_legend(), loc="outside lower center", ncol=4, fontsize=8)
    figure.suptitle(title, fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    return path


def _frame(axes: Any, i: int, j: int, status: str) -> None:
    """A red frame round a failing cell, a dashed orange one round an expected failure."""
    from matplotlib.patches import Rectangle

    style = {"FAIL": ("tab:red", "-"), "expected": ("tab:orange", "--")}
    if status in style:
        color, line = style[status]
        axes.add_patch(Rectangle((j - 0.45, i - 0.45), 0.9, 0.9, fill=False,
                                 edgecolor=color, linestyle=line, linewidth=2.0))  # fmt: skip


def _legend() -> list[Any]:
    from matplotlib.patches import Patch

    checks = ", ".join(f"{short} = {name}" for name, short in SHORT.items())
    return [
        Patch(facecolor="none", edgecolor="none", label="ok: every check passed"),
        Patch(facecolor="none", edgecolor="tab:red", linewidth=2,
              label="FAIL: the checks named in the cell failed"),
        Patch(facecolor="none", edgecolor="tab:orange", linestyle="--", linewidth=2,
              label="exp.: fails for the reason in matrix_checks.toml"),
        Patch(facecolor="0.85", label="no figure: the run stopped (error, diverged)"),
        Patch(facecolor="none", edgecolor="none", label=f"checks: {checks}"),
    ]  # fmt: skip


def _label_axes(axes: Any, arms: list[str], columns: list[tuple[str, str]]) -> None:
    """Arms on the left, loops below, laws above each group of loops, lines between laws."""
    axes.set_yticks(range(len(arms)), arms)
    axes.set_ylabel("arm")
    axes.set_xticks(range(len(columns)), [loop for _, loop in columns], rotation=45,
                    ha="right", rotation_mode="anchor", fontsize=8)  # fmt: skip
    axes.set_xlabel(
        "loop: ideal = continuous (RK4); zoh = 1 kHz, torque held; filtered = zoh + 1e-4 rad"
        " position noise + 50 Hz velocity filter; limited = filtered + URDF torque limits;"
        " friction = 0.5 N·m·s/rad, 0.3 N·m in the plant (adapted or not)",
        fontsize=8,
    )
    laws = list(dict.fromkeys(law for law, _ in columns))
    spans = {law: [j for j, (name, _) in enumerate(columns) if name == law] for law in laws}
    top = axes.secondary_xaxis("top")
    top.set_xticks([sum(js) / len(js) for js in spans.values()], [f"law: {w}" for w in laws])
    top.tick_params(length=0)
    for js in list(spans.values())[1:]:
        axes.axvline(js[0] - 0.5, color="white", linewidth=4)


# ----------------------------------------------------------------------------- the case
def counts(cells: Mapping[str, Any]) -> dict[str, int]:
    """Cells per verdict."""
    out = {"pass": 0, "expected": 0, "FAIL": 0}
    for cell in cells.values():
        out[cell["verdict"]] += 1
    return out


def matrix(quick: bool) -> dict[str, Any]:
    arms, t_final = (QUICK_ARMS, QUICK_T_FINAL) if quick else (None, None)
    spec = sweep_spec(arms, t_final)
    out = ROOT / "pinadapt-runs" / f"matrix{'-quick' * quick}-{source_stamp()}"
    rows, timing = run_sweep(spec, out)
    bounds, expected = read_checks()
    cells = evaluate(cells_of(spec, rows), bounds, expected)
    tally = counts(cells)
    seconds = float(spec.base["t_final"])
    title = (
        f"Scenario matrix ({seconds:g} s each, payload at 40 %): {len(cells)} cells, "
        f"{tally['pass']} ok, {tally['expected']} expected, {tally['FAIL']} FAIL"
    )
    heat_map(cells, IMAGE, title)
    return {
        "t_final": seconds,
        "cells": cells,
        "counts": tally,
        "expected": [entry._asdict() for entry in expected],
        "bounds": bounds,
        "compute_s": sum(
            c["wall_time_s"] for c in cells.values() if math.isfinite(c["wall_time_s"])
        ),
        **timing,
    }


CASES = {"matrix": matrix}


# ----------------------------------------------------------------------------- tables
def _entry(cell: Mapping[str, Any]) -> str:
    """A table entry: the after-payload RMS, marked with the checks that failed."""
    rms = cell["rms_after"]
    text = fmt(rms) if math.isfinite(rms) else "—"
    failed = [c[0] for c in cell["checks"] if c[4] == "FAIL"]
    expected = [c[0] for c in cell["checks"] if c[4] == "expected"]
    if failed:
        return f"**FAIL** {text} ({', '.join(failed)})"
    if expected:
        return f"*expected* {text} ({', '.join(expected)})"
    return text


def _check_text(check: list[Any]) -> str:
    name, value, op, bound, _ = check
    return f"{name} {fmt(value)} (needs {op} {fmt(bound)})"


def render(cases: dict[str, Any]) -> str:
    c = cases["matrix"]
    cells = c["cells"]
    arms, columns = _axes_of(cells)
    laws = list(dict.fromkeys(law for law, _ in columns))
    loops = list(dict.fromkeys(loop for _, loop in columns))
    n = c["counts"]
    lines = [
        f"{len(cells)} cells of {c['t_final']:g} s: **{n['pass']} pass, {n['expected']} expected"
        f" (physical reasons below), {n['FAIL']} fail**. The sweep took {c['sweep_wall_s']:.0f} s"
        f" on a local Dask cluster of {c['workers']} workers ({c['rows_run']} cells run,"
        f" {c['rows_resumed']} resumed; the cells' own wall times add up to"
        f" {c['compute_s']:.0f} s). Entries: after-payload RMS tracking error [rad].",
    ]
    rows = [
        [arm, law, *(_entry(cells[f"{arm}/{law}/{loop}"]) if f"{arm}/{law}/{loop}" in cells
                     else "" for loop in loops)]
        for arm in arms
        for law in laws
    ]  # fmt: skip
    lines.append(table(["arm", "law", *loops], rows))
    failed = [
        f"- `{key}`: " + "; ".join(_check_text(k) for k in cell["checks"] if k[4] == "FAIL")
        + (f" — {cell['message']}" if cell["message"] else "")
        for key, cell in cells.items()
        if cell["verdict"] == "FAIL"
    ]  # fmt: skip
    if failed:
        lines.append("Failing cells:\n\n" + "\n".join(failed))
    lines.append(_expected_text(c))
    return "\n\n".join(line for line in lines if line)


def _expected_text(c: Mapping[str, Any]) -> str:
    """The expected failures: each entry's reason and the cells it covers."""
    cells, out = c["cells"], []
    for entry in c["expected"]:
        where = f"{entry['arm']}/{entry['law']}/{entry['loop']}"
        covered = [key for key, cell in cells.items() if entry["reason"] in cell["reasons"]]
        out.append(f"- `{where}`, {entry['check']} ({len(covered)} cells): {entry['reason']}.")
    surprises = [
        f"`{key}` ({', '.join(cell['unexpected_pass'])})"
        for key, cell in cells.items()
        if cell["unexpected_pass"]
    ]
    if surprises:
        out.append("- Listed as expected but passed: " + ", ".join(surprises) + ".")
    return (
        "Expected failures (`benchmarks/matrix_checks.toml`):\n\n" + "\n".join(out) if out else ""
    )


def failing_cells() -> int:
    """Cells of the stored results that fail a check (1 when any, for the exit code)."""
    data = load("matrix") or {}
    case = data.get("cases", {}).get("matrix", {})
    return 1 if case.get("counts", {}).get("FAIL", 1) else 0


if __name__ == "__main__":
    sys.exit(main() or failing_cells())
