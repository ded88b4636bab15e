"""Draw the documentation's images: each by the command its caption states.

    python docs/make_images.py                # every image
    python docs/make_images.py panda compare  # some of them
    python docs/make_images.py --list         # the images and their commands

Run from anywhere with pinadapt installed (the commands run in the repository's root, each in
a fresh temporary output folder; the files it draws are copied into ``docs/``). The compiled
backend, where installed, makes the runs faster and draws the same figures.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

#: Name -> (the command, with ``{out}`` its output folder; drawn file -> image in docs/).
IMAGES: dict[str, tuple[str, dict[str, str]]] = {
    "replay": (
        "pinadapt replay --quiet --out {out}",
        {"tracking.png": "replay_tracking.png", "parameters.png": "replay_parameters.png"},
    ),
    "panda": (
        "pinadapt run panda --t-final 3 --payload-mass 1 --log-error --quiet --out {out}",
        {"tracking.png": "panda_tracking_log.png", "parameters.png": "panda_parameters.png"},
    ),
    "compare": (
        "pinadapt compare --replay --laws gradient,gradient:Gamma=1,composite,none --out {out}",
        {"comparison.png": "compare_replay.png"},
    ),
    "discrete_gain": (
        "python examples/discrete_gain.py --out {out}",
        {"discrete_gain.png": "discrete_gain.png"},
    ),
    "sweep": (
        "pinadapt sweep examples/sweep_2r.toml --quiet --out {out}",
        {"sweep.png": "sweep-2r.png"},
    ),
    "identification": (
        "python examples/identify_panda.py --out {out}",
        {"torques.png": "guide/img/identification_torques.png"},
    ),
}


def draw(name: str) -> None:
    """Run the command of image ``name`` and copy what it drew into ``docs/``."""
    command, files = IMAGES[name]
    with tempfile.TemporaryDirectory(prefix=f"pinadapt-docs-{name}-") as out:
        line = command.format(out=out)
        print(f"{name}: {line}", flush=True)
        subprocess.run(line, shell=True, cwd=ROOT, check=True)
        for drawn, image in files.items():
            shutil.copyfile(Path(out) / drawn, DOCS / image)
            print(f"  wrote docs/{image}")


def main(argv: list[str]) -> int:
    if "--list" in argv:
        for name, (command, files) in IMAGES.items():
            print(f"{name:15} {', '.join(files.values())}: {command.format(out='DIR')}")
        return 0
    names = argv or list(IMAGES)
    unknown = [n for n in names if n not in IMAGES]
    if unknown:
        print(f"unknown images {', '.join(unknown)}; choose from {', '.join(IMAGES)}")
        return 2
    for name in names:
        draw(name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
