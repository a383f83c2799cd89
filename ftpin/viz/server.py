"""A live MeshCat server on 127.0.0.1 only, stopped by its process handle.

:class:`LocalMeshcatServer` starts ``ftpin.viz._meshcat_server`` (MeshCat's bridge
with the web server pinned to 127.0.0.1, as MeshCat's own server listens on every interface,
and answering only requests whose ``Host`` is this server), reads the URLs it prints, talks
ZMQ to it, and stops it with
``terminate()``/``kill()`` on :meth:`~LocalMeshcatServer.stop`, on leaving a ``with`` block,
and at interpreter exit. :func:`listening_addresses` lists the TCP sockets a process listens
on (with psutil), which is how the tests check the binding.

The subprocess runs isolated (``python -I``) with its import path set, before any import,
to the folder holding ftpin and the absolute folders of this interpreter's own path, minus
the working directory: nothing in the working directory (a stray ``json.py``, say) is ever
imported by the server.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import subprocess
import sys
import threading
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import umsgpack

from ftpin.errors import FtpinError
from ftpin.viz.errors import ServerError

__all__ = [
    "SERVER_MODULE",
    "LocalMeshcatServer",
    "listening_addresses",
    "server_command",
]


def listening_addresses(pid: int) -> list[tuple[str, int]]:
    """The (address, port) of every TCP socket in LISTEN state owned by process ``pid``
    (``psutil``, which reads ``/proc`` on Linux).

    Addresses are dotted IPv4 or IPv6 text, e.g. ``("127.0.0.1", 7000)`` or
    ``("0.0.0.0", 7000)`` for all interfaces.

    Raises:
        FtpinError: The process's sockets cannot be read (no such process, no permission,
            or a system psutil does not support).
    """
    import psutil

    try:
        sockets = psutil.Process(pid).net_connections(kind="tcp")
    except (psutil.Error, NotImplementedError) as exc:
        raise FtpinError(f"cannot list the sockets of process {pid}: {exc}") from None
    return sorted({(s.laddr.ip, s.laddr.port) for s in sockets if s.status == psutil.CONN_LISTEN})


SERVER_MODULE = "ftpin.viz._meshcat_server"
"""The module the server subprocess runs as ``__main__``."""


def server_command() -> list[str]:
    """The command line that starts the server subprocess, safe from the working directory.

    ``python -I -u -c CODE``: isolated mode ignores ``PYTHON*`` variables and the user's site
    folder and does not put the working directory on the import path; ``CODE`` sets
    ``sys.path`` (``sys`` is built in, so nothing is imported from a path before that) to the
    folder holding ftpin, then the absolute entries of this interpreter's ``sys.path`` that
    are not the working directory, and runs ``ftpin.viz._meshcat_server`` as ``__main__``
    with ``--parent-pid`` this process's id (the server stops when this process is gone).
    """
    root = Path(__file__).resolve().parents[2]
    cwd = Path.cwd().resolve()
    path = [str(root)]
    for entry in sys.path:
        if not entry or not os.path.isabs(entry):
            continue
        try:
            resolved = Path(entry).resolve()
        except OSError:
            continue
        if resolved == cwd and resolved != root:
            continue
        if entry not in path:
            path.append(entry)
    code = (  # the first line names the module, for process listings and error output
        f"{SERVER_MODULE!r}\nimport sys\nsys.path[:] = {path!r}\nimport runpy\n"
        f"runpy.run_module({SERVER_MODULE!r}, run_name='__main__', alter_sys=True)\n"
    )
    return [sys.executable, "-I", "-u", "-c", code, "--parent-pid", str(os.getpid())]


class LocalMeshcatServer:
    """A MeshCat server subprocess listening on 127.0.0.1 only.

    Use as a context manager, or call :meth:`stop` (also registered with ``atexit``)::

        with LocalMeshcatServer() as server:
            print(server.web_url)
            server.send_commands(scene.commands)

    Attributes:
        process: The server's ``subprocess.Popen`` handle.
        zmq_url: ``tcp://127.0.0.1:PORT`` for commands.
        web_url: ``http://127.0.0.1:PORT/ftpin/``: the viewer page with the scenario panel.
        log: The server's last 50 lines of output.
    """

    HOST = "127.0.0.1"

    def __init__(self, *, startup_timeout: float = 30.0, command_timeout: float = 30.0) -> None:
        self.process: subprocess.Popen[bytes] | None = None
        self.zmq_url = ""
        self.web_url = ""
        self._timeout_ms = int(command_timeout * 1000)
        self._socket: Any = None
        self._context: Any = None
        self.log: list[str] = []
        self._start(startup_timeout)

    # ------------------------------------------------------------------ lifecycle
    def _start(self, timeout: float) -> None:
        try:
            self.process = subprocess.Popen(
                server_command(),
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                start_new_session=True,
            )
        except OSError as exc:
            raise ServerError(f"could not start the MeshCat server: {exc}") from None
        atexit.register(self.stop)
        lines: list[str] = []
        proc = self.process

        def read() -> None:
            assert proc.stdout is not None
            while len(lines) < 2:
                raw = proc.stdout.readline()
                if not raw:
                    return
                text = raw.decode("utf-8", "replace").strip()
                if text.startswith(("zmq_url=", "web_url=")):
                    lines.append(text)

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        reader.join(timeout)
        if len(lines) < 2:
            try:  # stdout closed early: the process is ending, give it a moment
                code: int | None = proc.wait(0.0 if reader.is_alive() else 2.0)
            except subprocess.TimeoutExpired:
                code = None
                proc.kill()
                proc.wait(5.0)
            err = ""  # the process is gone: its stderr reads to the end without blocking
            assert proc.stderr is not None  # a pipe: Popen above
            with contextlib.suppress(OSError, ValueError):
                err = proc.stderr.read().decode("utf-8", "replace")[-2000:]
            self.stop()
            what = (
                f"did not start within {timeout:g} s"
                if code is None
                else f"exited with code {code} before it was ready"
            )
            raise ServerError(f"the MeshCat server {what}" + (f":\n{err}" if err else ""))
        urls = dict(text.split("=", 1) for text in lines)
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        # keep reading the server's output so a full pipe can never block it; the last
        # lines of stderr are kept for error messages
        for stream in (proc.stdout, proc.stderr):
            threading.Thread(target=self._drain, args=(stream,), daemon=True).start()
        import zmq

        self._context = zmq.Context.instance()
        self._connect()

    def _drain(self, stream: Any) -> None:
        try:
            for raw in iter(stream.readline, b""):
                self.log.append(raw.decode("utf-8", "replace").rstrip())
                del self.log[:-50]
        except (OSError, ValueError):
            return

    def _connect(self) -> None:
        import zmq

        if self._socket is not None:
            self._socket.close(linger=0)
        sock = self._context.socket(zmq.REQ)
        sock.setsockopt(zmq.RCVTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.LINGER, 0)
        sock.connect(self.zmq_url)
        self._socket = sock

    @property
    def pid(self) -> int:
        """Process id of the server."""
        if self.process is None:
            raise ServerError("the server is not running")
        return int(self.process.pid)

    @property
    def running(self) -> bool:
        """Whether the server process is alive."""
        return self.process is not None and self.process.poll() is None

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the server process (SIGTERM, then SIGKILL after ``timeout`` s). Idempotent."""
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None
        proc = self.process
        if proc is None:
            return
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
        atexit.unregister(self.stop)

    def __enter__(self) -> LocalMeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ------------------------------------------------------------------ commands
    def _request(self, frames: list[bytes]) -> bytes:
        import zmq

        if not self.running or self._socket is None:
            raise ServerError("the MeshCat server is not running")
        try:
            self._socket.send_multipart(frames)
            return bytes(self._socket.recv())
        except zmq.error.Again:
            self._connect()  # a REQ socket is stuck after a timeout
            raise ServerError("the MeshCat server did not answer") from None

    def send_lowered(self, data: dict[str, Any]) -> None:
        """Send one lowered MeshCat command dictionary."""
        reply = self._request(
            [data["type"].encode("utf-8"), data["path"].encode("utf-8"), umsgpack.packb(data)]
        )
        if reply.startswith(b"error"):
            raise ServerError(f"MeshCat server refused a {data['type']} command: {reply!r}")

    def send_commands(self, commands: Iterable[dict[str, Any]]) -> None:
        """Send lowered commands in order (e.g. ``FailureScene.commands``)."""
        for c in commands:
            self.send_lowered(c)

    def set_panel(self, html: str, camera_target: Iterable[float] | None = None) -> None:
        """Set the scenario panel (HTML) and camera target [m] of the page at :attr:`web_url`."""
        import json

        target = (
            b""
            if camera_target is None
            else json.dumps([float(v) for v in camera_target]).encode("utf-8")
        )
        self._request([b"ftpin_panel", html.encode("utf-8"), target])

    def static_html(self) -> str:
        """The server's own static snapshot of its scene (MeshCat ``get_scene``)."""
        return self._request([b"get_scene"]).decode("utf-8")

    def wait_until_stopped(self, poll: float = 0.5) -> None:
        """Block until the server process ends or Ctrl-C (then stop it)."""
        try:
            while self.running:
                time.sleep(poll)
        finally:
            self.stop()
