"""The documentation (docs/): it builds with warnings as errors, and its images are drawn."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import make_images  # noqa: E402 - docs/ is not a package

pytestmark = pytest.mark.slow  # builds the Sphinx site

#: Pages that show images: the README and the documentation's pages.
PAGES = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+\.png)\)|```\{(?:figure|image)\} (\S+\.png)")


@pytest.mark.slow  # Sphinx reads every module and writes the site: about 30 s on 2 cores
def test_docs_build_with_warnings_as_errors(tmp_path: Path) -> None:
    """``sphinx-build -W`` succeeds: no bad reST, dead page link or unknown directive."""
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    pytest.importorskip("furo")
    command = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-j", "1", "-q"]
    command += ["-b", "html", "-d", str(tmp_path / "doctrees"), str(DOCS), str(tmp_path / "html")]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run(command, capture_output=True, text=True, env=env, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-4000:]
    assert (tmp_path / "html" / "api" / "pinadapt.control.html").is_file()


def _shown() -> dict[Path, set[Path]]:
    """Each image the pages show, with the pages that show it."""
    shown: dict[Path, set[Path]] = {}
    for page in PAGES:
        for match in IMAGE.finditer(page.read_text(encoding="utf-8")):
            image = (page.parent / (match[1] or match[2])).resolve()
            shown.setdefault(image, set()).add(page)
    return shown


def test_every_image_is_shown_and_drawn_by_its_stated_command() -> None:
    """docs/'s images are those the pages show; each page names the command that draws it."""
    drawn = {
        (DOCS / image).resolve(): name
        for name, (_, files) in make_images.IMAGES.items()
        for image in files.values()
    }
    shown = _shown()
    assert set(shown) == set(drawn)
    assert set(drawn) == {p.resolve() for p in DOCS.rglob("*.png") if "_build" not in p.parts}
    for image, pages in shown.items():
        for page in pages:
            command = f"python docs/make_images.py {drawn[image]}"
            assert command in page.read_text(encoding="utf-8"), f"{page.name}: {image.name}"


def test_make_images_lists_its_commands(capsys: pytest.CaptureFixture[str]) -> None:
    """``docs/make_images.py --list`` names each image with the command that draws it."""
    assert make_images.main(["--list"]) == 0
    out = capsys.readouterr().out
    for name, (command, _) in make_images.IMAGES.items():
        assert command.format(out="DIR") in out, name
    assert make_images.main(["nope"]) == 2
