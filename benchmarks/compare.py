"""Two stored runs of a benchmark side by side: every number of their cases, and B / A.

    python benchmarks/compare.py A.json B.json

For instance against the committed numbers after a change (both files hold their commit,
machine and load average, printed first; ratios mean most from the same machine and load)::

    git show HEAD:benchmarks/results/loop.json > /tmp/loop-before.json
    python benchmarks/loop.py && python benchmarks/compare.py /tmp/loop-before.json \\
        benchmarks/results/loop.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from _harness import table


def numbers(value: Any, prefix: str = "") -> dict[str, float]:
    """The numeric leaves of nested cases, by dotted path (list items by index)."""
    if isinstance(value, bool):
        return {}
    if isinstance(value, int | float):
        return {prefix: float(value)}
    if not isinstance(value, dict | list):
        return {}
    items = value.items() if isinstance(value, dict) else enumerate(value)
    out: dict[str, float] = {}
    for key, item in items:
        out |= numbers(item, f"{prefix}.{key}" if prefix else str(key))
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__)
        return 2
    runs = [json.loads(Path(p).read_text(encoding="utf-8")) for p in argv]
    for label, run in zip("AB", runs, strict=True):
        load = run.get("load_average") or {}
        print(
            f"{label}: {run['command']} at {run.get('commit')}, {run['machine'].get('date')},"
            f" load {load.get('start')} -> {load.get('end')}"
        )
    a, b = (numbers(run["cases"]) for run in runs)
    rows = [
        [key, a.get(key), b.get(key), b[key] / a[key] if a.get(key) and key in b else ""]
        for key in [*a, *(k for k in b if k not in a)]
    ]
    print(table(["number", "A", "B", "B / A"], rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
