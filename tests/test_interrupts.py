"""Ctrl-C is never lost: the SIGINT helpers, and real SIGINTs to `pinadapt` at several moments."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from pinadapt import _interrupts

# Signals to subprocesses.
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="needs POSIX signals"),
]


def _sigint_self() -> None:
    """Send SIGINT to this process and let Python run its handler."""
    os.kill(os.getpid(), signal.SIGINT)
    for _ in range(1000):  # the handler runs between bytecodes
        pass


def test_deferred_sigint_delivers_after_the_block() -> None:
    """A SIGINT inside deferred_sigint raises KeyboardInterrupt only when the block ends."""
    reached_end_of_block = []

    def block() -> None:
        with _interrupts.deferred_sigint():
            _sigint_self()
            reached_end_of_block.append(True)

    with pytest.raises(KeyboardInterrupt):
        block()
    assert reached_end_of_block == [True]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_deferred_sigint_survives_code_that_swallows_it() -> None:
    """Code catching BaseException (as trimesh's imports do) cannot swallow a held SIGINT."""

    def swallowing() -> None:
        with _interrupts.deferred_sigint():
            try:
                _sigint_self()
            except BaseException:  # what the third-party code does
                pytest.fail("the SIGINT should have been held")

    with pytest.raises(KeyboardInterrupt):
        swallowing()


def test_deferred_sigint_respects_an_ignored_sigint() -> None:
    """With SIGINT ignored, deferred_sigint changes nothing and raises nothing."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with _interrupts.deferred_sigint():
            _sigint_self()
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


def test_import_deferred_imports() -> None:
    """import_deferred returns the module, as importlib.import_module does."""
    assert _interrupts.import_deferred("json") is json


def test_watch_sigint_counts_swallowed_interrupts() -> None:
    """watch_sigint remembers a SIGINT whose KeyboardInterrupt was swallowed, and restores."""
    with _interrupts.watch_sigint():
        assert not _interrupts.interrupted()
        with contextlib.suppress(KeyboardInterrupt):
            _sigint_self()
        assert _interrupts.interrupted()
        with pytest.raises(KeyboardInterrupt):
            _interrupts.check_interrupt()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


# --------------------------------------------------------------------------- real SIGINTs
#: The child: pinadapt's main, with a hook that prints a marker at a chosen moment and then
#: blocks reading stdin, so that the parent's SIGINT arrives exactly there.
_DRIVER = textwrap.dedent(
    """
    import sys

    moment, argv = sys.argv[1], sys.argv[2:]

    def pause():
        print("MARK", flush=True)
        sys.stdin.readline()  # the SIGINT arrives while this waits

    if moment == "trimesh":
        # Inside trimesh's `try: from . import path / except BaseException`, imported
        # through yourdfpy when a URDF is edited (loading one no longer imports it): where a
        # Ctrl-C used to vanish.
        class Finder:
            def find_spec(self, name, path=None, target=None):
                if name == "trimesh.path":
                    sys.meta_path.remove(self)
                    pause()
                return None

        sys.meta_path.insert(0, Finder())
        from pinadapt.model.urdf import parse_urdf

        try:
            parse_urdf('<robot name="r"><link name="a"/></robot>')
        except KeyboardInterrupt:
            print("pinadapt: interrupted", file=sys.stderr)
            sys.exit(130)
        sys.exit(0)  # the SIGINT was lost
    elif moment == "setup":
        import pinadapt.simulation.experiment as experiment

        original = experiment.suggest_gains

        def suggest_gains(*args, **kwargs):
            pause()
            return original(*args, **kwargs)

        experiment.suggest_gains = suggest_gains
    elif moment == "simulation":
        import pinadapt.simulation.records as records

        original = records.Statistics.add
        calls = [0]

        def add(self, *args):
            calls[0] += 1
            if calls[0] == 50:
                pause()
            return original(self, *args)

        records.Statistics.add = add
    elif moment == "writing":
        import pinadapt.cli.output as output

        original = output.write_result_csv

        def write_result_csv(*args, **kwargs):
            pause()
            return original(*args, **kwargs)

        output.write_result_csv = write_result_csv

    from pinadapt.cli.main import main

    sys.exit(main(argv))
    """
)


def _interrupt_at(moment: str, out: Path) -> tuple[int, str]:
    """Run `pinadapt run planar_2r` in a child, SIGINT it at ``moment``; (exit code, stderr)."""
    argv = ["run", "planar_2r", "--t-final", "0.3", "--out", str(out), "--quiet"]
    process = subprocess.Popen(
        [sys.executable, "-c", _DRIVER, moment, *argv],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None
    assert process.stdin is not None
    seen = []
    for line in process.stdout:  # wait for the marker: no fixed sleep
        seen.append(line)
        if line.strip() == "MARK":
            break
    else:
        _, stderr = process.communicate(timeout=600)
        pytest.fail(f"the child never reached '{moment}': {''.join(seen)} {stderr}")
    process.send_signal(signal.SIGINT)
    process.stdin.write("go\n")
    process.stdin.flush()
    _, stderr = process.communicate(timeout=600)
    return process.returncode, stderr


def test_loading_an_arm_does_not_import_trimesh() -> None:
    """`pinadapt run planar_2r` never imports yourdfpy's trimesh (seconds of start-up)."""
    code = (
        "import sys, tempfile\n"
        "from pinadapt.cli.main import main\n"
        "out = tempfile.mkdtemp()\n"
        "assert main(['run', 'planar_2r', '--t-final', '0.05', '--out', out, '--quiet']) == 0\n"
        "print(sorted(m for m in ('trimesh', 'yourdfpy') if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("moment", ["trimesh", "setup", "simulation", "writing"])
def test_a_real_sigint_at_any_moment_exits_130(tmp_path: Path, moment: str) -> None:
    """A real SIGINT while loading (inside trimesh), setting up, simulating or writing exits 130."""
    code, stderr = _interrupt_at(moment, tmp_path)
    assert code == 130, stderr
    assert "interrupted" in stderr
    assert "Traceback" not in stderr
    if moment in ("trimesh", "setup"):  # stopped there, not after a whole run
        assert not (tmp_path / "results.csv").exists()
    if moment == "simulation":  # partial results, and where they are
        assert f"partial results were written in {tmp_path}/" in stderr
        summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
        assert summary["partial"] is True
        assert summary["reason"] == "interrupted"


def _terminated_inside(cleaned: list[bool]) -> None:
    """SIGTERM to this process inside sigterm_exits, recording that the finally block ran."""
    with _interrupts.sigterm_exits():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):  # the handler runs between bytecodes
                pass
        finally:
            cleaned.append(True)


def test_sigterm_exits_runs_the_clean_ups_and_restores_the_handler() -> None:
    """SIGTERM inside sigterm_exits is SystemExit(143) (finally blocks run); after, as before."""
    previous = signal.getsignal(signal.SIGTERM)
    cleaned: list[bool] = []
    with pytest.raises(SystemExit) as info:
        _terminated_inside(cleaned)
    assert info.value.code == 143
    assert cleaned == [True]
    assert signal.getsignal(signal.SIGTERM) is previous
