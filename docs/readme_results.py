"""The README's table of results: the physical replay under each adaptation law.

Each row is ``pinadapt replay --physical`` (the lesson's two-link experiment on
``robots/planar_2r.urdf`` with a real 0.5 kg payload at the tip from t = 3 s) under one law,
with the largest joint's RMS tracking error after the payload [rad] and the final parameter
error ‖θ̂ − θ‖ at 8 s (base parameters, the units of ``summary.json``'s ``theta_hat_final``),
then the composite law's ratios to the gradient law's. The README holds them between
``<!-- results: laws -->`` and ``<!-- end results -->``.

    python docs/readme_results.py           # run the four cases, rewrite the README's table
    python docs/readme_results.py --check   # exit 1 if the README is off by more than RTOL

``tests/test_readme.py`` recomputes the cases and compares them with the README's table to
:data:`RTOL`, so a change of the code that moves a number fails the tests.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"(<!-- results: laws -->\n)(.*?)(<!-- end results -->)", re.DOTALL)

#: The rows: label -> (the ``replay --physical`` options, law, Γ = gamma·I or the lesson's).
CASES: dict[str, tuple[str, str, float | None]] = {
    "gradient": ("", "gradient", None),
    "gradient, Γ = I": ("--law-option Gamma=1", "gradient", 1.0),
    "composite": ("--law composite", "composite", None),
    "none": ("--law none", "none", None),
}
#: Relative tolerance of the README's numbers against a fresh run (they are printed to four
#: significant digits; runs repeat to round-off on one machine, to about 1e-9 across BLAS).
RTOL = 0.01


def experiment(law: str, gamma: float | None) -> Any:
    """The physical replay under ``law`` (``gamma``: Γ = gamma·I instead of the lesson's)."""
    from pinadapt.lesson.experiment import physical_lesson_experiment

    options = None if gamma is None else {"Gamma": gamma}
    return physical_lesson_experiment(law=law, law_options=options)


def figures(result: Any) -> tuple[float, float]:
    """Largest joint's RMS error after the payload [rad] and ‖θ̂ − θ‖ at the end."""
    s = result.summary
    return float(np.max(s.rms_after)), float(np.linalg.norm(s.theta_hat_final - s.theta_true_final))


def render(rows: dict[str, tuple[float, float]]) -> str:
    """The README's table of ``rows`` (label -> figures)."""
    lines = [
        "| `pinadapt replay --physical` | law | RMS after the payload [rad] | ‖θ̂ − θ‖ at 8 s |",
        "| --- | --- | --- | --- |",
    ]
    for label, (rms, error) in rows.items():
        options = CASES[label][0]
        command = f"`{options}`" if options else "(default)"
        lines.append(f"| {command} | {label} | {rms:.4g} | {error:.4g} |")
    (rms_g, error_g), (rms_c, error_c) = rows["gradient"], rows["composite"]
    lines += [
        "",
        f"The composite law tracks {rms_g / rms_c:.0f} times better than the gradient law after "
        "the payload",
        f"and its estimate ends {error_g / error_c:.0f} times closer to the truth.",
    ]
    return "\n".join(lines) + "\n"


def read(text: str) -> dict[str, tuple[float, float]]:
    """The rows of the table in the README ``text``."""
    block = BLOCK.search(text)
    if block is None:
        raise ValueError("README.md has no '<!-- results: laws -->' block")
    rows = {}
    for line in block[2].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        rows[cells[1]] = (float(cells[2]), float(cells[3]))
    return rows


def differences(
    stated: dict[str, tuple[float, float]], computed: dict[str, tuple[float, float]]
) -> list[str]:
    """Every number of ``stated`` farther than :data:`RTOL` from ``computed``, described."""
    out = []
    if set(stated) != set(computed):
        out.append(f"rows {sorted(stated)} in the README, {sorted(computed)} computed")
    for label in set(stated) & set(computed):
        for name, a, b in zip(
            ("RMS after", "‖θ̂ − θ‖"), stated[label], computed[label], strict=True
        ):
            if not np.isclose(a, b, rtol=RTOL, atol=0.0):
                out.append(f"{label}: {name} is {b:.4g}, the README says {a:.4g}")
    return out


def main(argv: list[str]) -> int:
    computed = {label: figures(experiment(law, gamma).run(lyapunov=False))
                for label, (_, law, gamma) in CASES.items()}  # fmt: skip
    text = README.read_text(encoding="utf-8")
    if "--check" in argv:
        problems = differences(read(text), computed)
        print("\n".join(problems) or "README.md's table holds")
        return 1 if problems else 0
    README.write_text(BLOCK.sub(lambda m: m[1] + render(computed) + m[3], text), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
