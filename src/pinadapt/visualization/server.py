"""The viewer: the local meshcat server (on 127.0.0.1 only), and the lazy meshcat import.

meshcat 0.3.2's own server (``meshcat.Visualizer()``) serves HTTP on every interface (tornado's
``listen`` without an address); :func:`serve` starts the same server in a child process with
its HTTP and ZeroMQ sockets both bound to 127.0.0.1.

``visualizer`` gives the visualiser a drawing function draws into (starting a server when none
is given), and ``viewer_errors`` turns the server's silence into :class:`ViewerError`.

meshcat (the ``viz`` extra) is imported only by ``import_meshcat``, which every function of the
package calls through this module, at call time.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import queue
import subprocess
import sys
import tempfile
import threading
import time
import webbrowser
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

from .._validation import as_positive_float
from ..exceptions import InvalidValueError, MissingDependencyError, ViewerError

#: Seconds to wait for a meshcat server to start.
SERVER_TIMEOUT = 20.0
_SERVER_REPLY_TIMEOUT_MS = 60_000

# Runs meshcat's server with tornado's HTTP socket bound to 127.0.0.1 (its ZeroMQ socket
# already is). Arguments are passed through to meshcat's command line. The server exits when
# the process that started it (PINADAPT_SERVER_PARENT) is gone, however that one ended
# (SIGKILL included): a server in its own session gets no signal from its parent's terminal.
_SERVER_SCRIPT = """\
import os
import sys
import threading
import time
import tornado.web


def _watch_parent(parent):
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(0)


_parent = int(os.environ.get("PINADAPT_SERVER_PARENT", "0"))
if _parent:
    threading.Thread(target=_watch_parent, args=(_parent,), daemon=True).start()

_listen = tornado.web.Application.listen


def _listen_local(self, port, address=None, **kwargs):
    return _listen(self, port, "127.0.0.1", **kwargs)


tornado.web.Application.listen = _listen_local
sys.argv = ["meshcat-server", *sys.argv[1:]]
from meshcat.servers.zmqserver import main

main()
"""


def import_meshcat() -> ModuleType:
    """Import meshcat and the submodules used here, or raise MissingDependencyError."""
    from .._interrupts import deferred_sigint

    try:
        with deferred_sigint():
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.visualizer
    except ImportError:
        raise MissingDependencyError("meshcat", "viz", "visualisation") from None
    return meshcat


@dataclass(frozen=True)
class LiveView:
    """A meshcat server started by :func:`serve`, and a visualiser connected to it.

    Both sockets of the server (HTTP/WebSocket and ZeroMQ) listen on 127.0.0.1 only. The
    server is stopped by :meth:`close`, on leaving a ``with`` block, or at interpreter exit;
    it also exits by itself within a second once the process that started it is gone.

    Attributes:
        visualizer: The ``meshcat.Visualizer`` drawing into the server's scene.
        url: The page to open in a browser, e.g. ``http://127.0.0.1:7000/static/``.
        zmq_url: The server's ZeroMQ address.
        process: The server process.
    """

    visualizer: Any
    url: str
    zmq_url: str
    process: subprocess.Popen[bytes] = field(repr=False)

    def close(self) -> None:
        """Stop the server (idempotent)."""
        with contextlib.suppress(Exception):
            self.visualizer.window.zmq_socket.close(linger=0)
        if self.process.poll() is None:
            self.process.kill()
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=5.0)
        atexit.unregister(self.close)

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __str__(self) -> str:
        return self.url


def serve(*, open_browser: bool = False, timeout: float = SERVER_TIMEOUT) -> LiveView:
    """Start a meshcat server on 127.0.0.1 and connect a visualiser to it.

    Args:
        open_browser: Open the viewer page in the default browser.
        timeout: Seconds to wait for the server to start.

    Returns:
        The running server; call :meth:`LiveView.close` (or use ``with``) to stop it.

    Raises:
        MissingDependencyError: meshcat is not installed.
        ViewerError: The server did not start in time or exited.
    """
    meshcat = import_meshcat()
    import zmq

    timeout = as_positive_float("timeout", timeout)
    env = dict(os.environ)
    # The child must import the same meshcat, wherever it was found.
    site = str(Path(str(meshcat.__file__)).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (site, env.get("PYTHONPATH")) if p)
    env["PINADAPT_SERVER_PARENT"] = str(os.getpid())
    # The server's stderr goes to a file (read if it fails); its stdout is drained by a thread.
    with tempfile.TemporaryFile() as stderr:
        try:
            process = subprocess.Popen(
                [sys.executable, "-u", "-c", _SERVER_SCRIPT],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=stderr,
                env=env,
                start_new_session=True,
            )
        except OSError as error:
            raise ViewerError(f"cannot start the server ({error})") from None
        try:
            zmq_url, web_url = _read_server_urls(process, stderr, timeout)
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
                visualizer = meshcat.Visualizer(zmq_url=zmq_url)
        except BaseException:
            process.kill()
            process.wait()
            raise
    visualizer.window.server_proc = process
    # A dead server must not block the caller forever.
    visualizer.window.zmq_socket.setsockopt(zmq.RCVTIMEO, _SERVER_REPLY_TIMEOUT_MS)
    live = LiveView(
        visualizer=visualizer, url=visualizer.url() or web_url, zmq_url=zmq_url, process=process
    )
    atexit.register(live.close)
    if open_browser:
        webbrowser.open(live.url, new=2)
    return live


def _read_server_urls(
    process: subprocess.Popen[bytes], stderr: Any, timeout: float
) -> tuple[str, str]:
    """Wait for the server's ``zmq_url=`` and ``web_url=`` lines, then keep draining stdout."""
    lines: queue.Queue[str | None] = queue.Queue()

    def pump() -> None:
        assert process.stdout is not None
        for raw in process.stdout:
            lines.put(raw.decode("utf-8", "replace").strip())
        lines.put(None)

    threading.Thread(target=pump, name="meshcat-server-stdout", daemon=True).start()
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(urls) < 2:
        try:
            line = lines.get(timeout=max(deadline - time.monotonic(), 0.0))
        except queue.Empty:
            line, what = None, f"did not start within {timeout:g} s"
        else:
            what = "exited"
        if line is None:
            process.kill()
            process.wait()
            stderr.seek(0)
            tail = stderr.read()[-500:].decode("utf-8", "replace").strip()
            raise ViewerError(f"the server {what}" + (f": {tail}" if tail else ""))
        for key in ("zmq_url", "web_url"):
            if line.startswith(key + "="):
                urls[key] = line.removeprefix(key + "=")
    return urls["zmq_url"], urls["web_url"]


def visualizer(viewer: Any) -> tuple[Any, LiveView | None]:
    """The meshcat visualiser to draw into, and the server if one was started for it."""
    if viewer is None:
        live = serve()
        return live.visualizer, live
    if isinstance(viewer, LiveView):
        return viewer.visualizer, None
    if not hasattr(viewer, "set_object") or not hasattr(viewer, "window"):
        raise InvalidValueError(
            "viewer", f"must be a meshcat.Visualizer or LiveView, got {type(viewer).__name__}"
        )
    return viewer, None


@contextlib.contextmanager
def viewer_errors() -> Iterator[None]:
    """Turn the viewer's communication errors into :class:`ViewerError`."""
    import zmq

    try:
        yield
    except zmq.ZMQError as error:
        raise ViewerError(f"the server did not answer ({error})") from None
