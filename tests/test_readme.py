"""The README's claims hold: its code runs, its numbers are what the code gives, its links exist.

Code blocks run with sybil (a maintained runner of the examples in documentation): it reads
Markdown and MyST alike, runs a document's blocks in one namespace, in order, as a reader
would type them, checks the output of ``>>>`` examples as doctest does, and skips a block
preceded by a ``skip: next`` comment (the blocks that need a cluster, a browser or a robot).
"""

from __future__ import annotations

import doctest
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from _replays import physical_replay_run
from pinadapt.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import readme_results  # noqa: E402 - docs/ is not a package

pytestmark = pytest.mark.slow  # reruns the README's experiments and its code blocks

#: Pages whose Python blocks run: the README and every page of the guide.
PAGES = ["README.md", *sorted(str(p.relative_to(ROOT)) for p in DOCS.rglob("*.md"))]
#: The quick start's printed numbers against a fresh replay: relative tolerance (they are
#: printed to 8-10 significant digits; a run repeats them to round-off).
REPLAY_RTOL = 1e-6
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")
#: Markdown links and images, and the paths of MyST's figure/include directives.
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)|```\{(?:figure|literalinclude|include)\} (\S+)")


def _sybil(page: str):  # type: ignore[no-untyped-def]
    from sybil import Sybil
    from sybil.parsers import markdown, myst

    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    if page == "README.md":
        parsers = [markdown.PythonCodeBlockParser(doctest_optionflags=flags), markdown.SkipParser()]
    else:
        parsers = [myst.PythonCodeBlockParser(doctest_optionflags=flags), myst.SkipParser()]
    return Sybil(parsers=parsers)


@pytest.mark.parametrize("page", PAGES)
def test_python_blocks_run(page: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Each Python block of the page runs, in order, and prints what the page says."""
    pytest.importorskip("sybil")
    monkeypatch.chdir(tmp_path)  # a block that writes files writes them here
    document = _sybil(page).parse(ROOT / page)
    for example in document.examples():
        example.evaluate()


def _quick_start_output() -> list[str]:
    block = re.search(r"```text\n(Writing to .*?)```", README.read_text(encoding="utf-8"), re.S)
    assert block is not None, "the README shows the output of pinadapt replay"
    return block[1].splitlines()


def test_quick_start_replay_prints_the_readme_numbers(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """``pinadapt replay`` prints the README's lines, each number within REPLAY_RTOL."""
    assert main(["replay", "--out", str(tmp_path / "replay")]) == 0
    printed = capsys.readouterr().out.splitlines()
    stated = _quick_start_output()
    assert len(printed) == len(stated)
    for said, got in zip(stated, printed, strict=True):
        if said.startswith(("Writing to", "Wrote")) or "wall time" in said:
            assert said.split()[:2] == got.split()[:2]  # folders and times differ
            continue
        assert NUMBER.sub("#", said) == NUMBER.sub("#", got)
        a = np.array([float(x) for x in NUMBER.findall(said)])
        b = np.array([float(x) for x in NUMBER.findall(got)])
        np.testing.assert_allclose(b, a, rtol=REPLAY_RTOL, atol=0.0, err_msg=said)


def test_results_table_is_what_the_runs_give() -> None:
    """The README's table of laws equals a fresh run of each to readme_results.RTOL."""
    text = README.read_text(encoding="utf-8")
    stated = readme_results.read(text)
    computed = {
        label: readme_results.figures(physical_replay_run(law, gamma))
        for label, (_, law, gamma) in readme_results.CASES.items()
    }
    assert readme_results.differences(stated, computed) == []
    block = readme_results.BLOCK.search(text)
    assert block is not None
    assert block[2] == readme_results.render(stated), "the ratios are the table's"


def test_readme_is_at_most_200_lines() -> None:
    """The README keeps the overview, the quick start and links; the guide has the rest."""
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 200


@pytest.mark.parametrize("page", PAGES)
def test_local_links_exist(page: str) -> None:
    """Every link, image and included file of the page that is not a URL exists."""
    path = ROOT / page
    for match in LINK.finditer(path.read_text(encoding="utf-8")):
        target = (match[1] or match[2]).split("#")[0]
        if target and not re.match(r"[a-z]+:", target):  # not a URL, not an anchor alone
            assert (path.parent / target).exists(), f"{page}: {target}"


def test_readme_states_how_things_are() -> None:
    """The README says how things are, not how they came to be."""
    text = README.read_text(encoding="utf-8")
    history = r"\b(?:used to|no longer|formerly|former|previously|now [a-z]+s|was|were)\b"
    assert re.findall(history, text, re.IGNORECASE) == []
