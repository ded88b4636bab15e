"""Render the benchmarks' tables into ``benchmarks/README.md`` from ``benchmarks/results/``.

The README holds, per benchmark ``NAME``, a block ``<!-- results: NAME -->`` … ``<!-- end
results -->`` that this script fills with the stamp of the stored run (command, date, commit,
load average) and the benchmark's tables (its ``render`` of the stored cases), and one block
``<!-- targets -->`` … ``<!-- end targets -->`` with every benchmark's targets checked
against its stored numbers; the project's README holds blocks ``<!-- benchmark: NAME -->`` …
``<!-- end benchmark -->`` with a benchmark's tables alone. So the numbers in both READMEs
are what the data files hold.

    python benchmarks/readme.py           # rewrite the blocks
    python benchmarks/readme.py --check   # exit 1 if the README is not what the data says
"""

from __future__ import annotations

import importlib.util
import re
import sys
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _harness as h  # noqa: E402 - after the path of the benchmarks
from all import SUITE  # noqa: E402

README = HERE / "README.md"
#: The project's README (its benchmark blocks: the tables only).
PROJECT_README = HERE.parent / "README.md"
TABLES = re.compile(r"(<!-- benchmark: (\w+) -->\n).*?(<!-- end benchmark -->)", re.DOTALL)
BLOCK = re.compile(r"(<!-- results: (\w+) -->\n).*?(<!-- end results -->)", re.DOTALL)
TARGETS = re.compile(r"(<!-- targets -->\n).*?(<!-- end targets -->)", re.DOTALL)


@cache
def module(name: str) -> ModuleType:
    """The benchmark module ``benchmarks/<name>.py`` (imported under a private name)."""
    spec = importlib.util.spec_from_file_location(f"_benchmark_{name}", HERE / f"{name}.py")
    assert spec is not None
    assert spec.loader is not None
    loaded = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(loaded)
    return loaded


def stamp(data: dict[str, Any]) -> str:
    """One line on how the stored numbers were measured."""
    m, load = data.get("machine", {}), data.get("load_average") or {}
    text = f"`{data['command']}` on {m.get('date', '?')}, commit {data.get('commit', '?')}"
    if m.get("cpu"):
        text += f"; {m['cpu']}, {m['cores']} cores, Python {m['python']}, numpy {m['numpy']}"
        text += f", Pinocchio {m['pinocchio']}"
    if "wall_s" in data:
        text += f"; {data['wall_s']:.0f} s"
    if load.get("start") and load.get("end"):
        text += f"; load average {load['start'][0]:g} at start, {load['end'][0]:g} at end"
    if data.get("quick"):
        text += "; **quick run** (shorter runs, fewer repetitions)"
    return f"*{text}.*" + (
        f" {data['note'][0].upper()}{data['note'][1:]}." if "note" in data else ""
    )


def block(name: str) -> str:
    data = h.load(name)
    if data is None:
        return f"Not measured yet: `python benchmarks/{name}.py`."
    if "cases" not in data or not hasattr(module(name), "render"):  # not on the harness yet
        return f"The numbers are in `benchmarks/results/{name}.json` (no table rendered)."
    return f"{stamp(data)}\n\n{h.report(module(name), data['cases'])}"


def targets() -> str:
    rows = []
    for name in (n for n in SUITE if (HERE / f"{n}.py").is_file()):
        data = h.load(name) or {}
        for target in getattr(module(name), "TARGETS", ()):
            value, status = target.check(data.get("cases", {}))
            measured = "n/a" if value is None else f"{h.fmt(value)} {target.unit}".strip()
            op = {">=": "≥", "<=": "≤"}[target.op]
            goal = f"{op} {h.fmt(target.goal)} {target.unit}".strip()
            mark = "quick " if data.get("quick") else ""
            rows.append(
                [
                    target.label,
                    goal,
                    measured,
                    f"**{status}**" if status == "FAIL" else status,
                    f"`{name}` ({mark}{data.get('commit', 'not run')})",
                ]
            )
    return h.table(["target", "goal", "measured", "status", "benchmark (commit)"], rows)


def render(text: str) -> str:
    text = BLOCK.sub(lambda m: f"{m[1]}{block(m[2])}\n{m[3]}", text)
    text = TARGETS.sub(lambda m: f"{m[1]}{targets()}\n{m[2]}", text)
    return render_tables(text)


def render_tables(text: str) -> str:
    """``text`` with each ``<!-- benchmark: NAME -->`` block the stored run's tables."""

    def tables(name: str) -> str:
        data = h.load(name)
        if data is None or "cases" not in data:
            return f"Not measured yet: `python benchmarks/{name}.py`."
        return h.report(module(name), data["cases"])

    return TABLES.sub(lambda m: f"{m[1]}{tables(m[2])}\n{m[3]}", text)


def main(argv: list[str]) -> int:
    stale = []
    for path, rendering in ((README, render), (PROJECT_README, render_tables)):
        text = path.read_text(encoding="utf-8")
        rendered = rendering(text)
        if rendered != text:
            stale.append(path.relative_to(HERE.parent).as_posix())
            if "--check" not in argv:
                path.write_text(rendered, encoding="utf-8")
    if "--check" in argv and stale:
        print(f"{', '.join(stale)}: not what benchmarks/results/ holds: run readme.py")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
