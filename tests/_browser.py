"""Test helpers for pages rendered in headless Chromium and for meshcat's static HTML.

Chromium (software WebGL, SwiftShader) is driven over its DevTools pipe, and every wait is on
a condition in the page (the scene commands handled, a frame rendered, the animation's own
clock), never on wall-clock time, so a loaded machine only makes the tests slower. The one
timeout, ``HANG_GUARD_S``, only catches a browser that stopped answering for good.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import re
import select
import shutil
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")

#: Seconds after which a Chromium that has not exited counts as hung (not a speed budget).
HANG_GUARD_S = 600.0

#: How meshcat's static HTML embeds each scene command.
_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)')


def scene_commands(page: str) -> list[dict[str, Any]]:
    """The meshcat commands embedded in a static HTML page, decoded."""
    umsgpack = pytest.importorskip("umsgpack")
    return [umsgpack.unpackb(base64.b64decode(data)) for data in _COMMAND.findall(page)]


def line_points(command: dict[str, Any]) -> np.ndarray:
    """The vertices (k x 3, float32) of a meshcat ``set_object`` command drawing a line."""
    [geometry] = command["object"]["geometries"]
    array = geometry["data"]["attributes"]["position"]["array"]
    return np.frombuffer(array.data, dtype=np.float32).reshape(-1, 3)


#: Runs before the page's scripts: counts the scene commands meshcat has handled.
_HOOK = """(() => {
  window.__pinadaptHandled = 0;
  let library;
  Object.defineProperty(window, "MeshCat", {
    configurable: true,
    get() { return library; },
    set(value) {
      library = value;
      const proto = value.Viewer.prototype;
      const handle = proto.handle_command_bytearray;
      proto.handle_command_bytearray = function (...args) {
        const out = handle.apply(this, args);
        window.__pinadaptHandled += 1;
        return out;
      };
    },
  });
})();"""

#: Resolves after two animation frames: the scene as it is now has been rendered.
_RENDERED = "new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(true))))"


class _DevTools:
    """Headless Chromium driven over ``--remote-debugging-pipe`` (NUL-separated JSON)."""

    def __init__(self, profile: Path) -> None:
        assert CHROMIUM is not None
        to_chrome, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome = os.pipe()

        def child_fds() -> None:  # Chromium reads commands on fd 3 and answers on fd 4
            read, write = os.dup(to_chrome), os.dup(from_chrome)
            os.dup2(read, 3)
            os.dup2(write, 4)

        command = [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--remote-debugging-pipe",
            f"--user-data-dir={profile}",
            "--window-size=800,600",
            "about:blank",
        ]
        self.process = subprocess.Popen(
            command,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            preexec_fn=child_fds,
            pass_fds=(3, 4),
        )
        os.close(to_chrome)
        os.close(from_chrome)
        self._buffer = b""
        self._id = 0
        self.session: str | None = None

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        """Send one command (to the page once attached) and wait for its answer."""
        self._id += 1
        message: dict[str, Any] = {"id": self._id, "method": method, "params": params}
        if self.session is not None and not method.startswith("Target."):
            message["sessionId"] = self.session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" not in self._buffer:
                ready, _, _ = select.select([self._from_chrome], [], [], HANG_GUARD_S)
                if not ready:
                    pytest.fail(f"chromium hung: no answer to {method} in {HANG_GUARD_S:g} s")
                chunk = os.read(self._from_chrome, 1 << 20)
                if not chunk:
                    pytest.fail(f"chromium exited while answering {method}")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            answer = json.loads(raw)
            if answer.get("id") == self._id:
                if "error" in answer:
                    pytest.fail(f"chromium refused {method}: {answer['error']}")
                return dict(answer.get("result", {}))

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (promises awaited)."""
        result = self.call(
            "Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True
        )
        return result.get("result", {}).get("value")

    def wait_until(self, expression: str) -> None:
        """Poll ``expression`` until it is true (no time limit: the hang guard is per call)."""
        while not self.evaluate(expression):
            time.sleep(0.05)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            os.write(self._to_chrome, b'{"id": 0, "method": "Browser.close"}\0')
        try:
            self.process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)  # chromium and its helper processes
            self.process.wait()
        os.close(self._to_chrome)
        os.close(self._from_chrome)


def screenshot(page: Path, png: Path, *, play_s: float | None = None) -> np.ndarray:
    """Render a meshcat page in headless Chromium (800x600) and return its pixels.

    Waits for conditions, not for time: every scene command embedded in the page handled and
    a frame rendered after that. With ``play_s``, the animation is paused and moved to its
    time ``play_s`` [s] (as its time slider does) before that frame.
    """
    pytest.importorskip("PIL")
    from PIL import Image

    commands = len(_COMMAND.findall(page.read_text(encoding="utf-8")))
    browser = _DevTools(png.parent / (png.stem + "-profile"))
    try:
        target = browser.call("Target.createTarget", url="about:blank")["targetId"]
        browser.session = browser.call("Target.attachToTarget", targetId=target, flatten=True)[
            "sessionId"
        ]
        browser.call("Page.enable")
        browser.call("Page.addScriptToEvaluateOnNewDocument", source=_HOOK)
        browser.call("Page.navigate", url=page.resolve().as_uri())
        browser.wait_until(
            f"document.readyState === 'complete' && window.__pinadaptHandled >= {commands}"
        )
        if play_s is not None:  # the animation's own clock, not the machine's
            browser.evaluate(
                f"viewer.animator.pause(), viewer.animator.seek({play_s}), viewer.set_dirty(), true"
            )
        browser.evaluate(_RENDERED)
        data = browser.call("Page.captureScreenshot", format="png")["data"]
    finally:
        browser.close()
    png.write_bytes(base64.b64decode(data))
    with Image.open(png) as image:
        return np.asarray(image.convert("RGB"), dtype=np.int16)


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """Fraction of pixels whose colour differs clearly between two screenshots."""
    assert a.shape == b.shape
    return float(np.mean(np.any(np.abs(a - b) > 24, axis=2)))
