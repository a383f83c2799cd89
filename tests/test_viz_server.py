"""The live viewer: every socket it listens on is on 127.0.0.1, and it stops cleanly."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from viz_helpers import chain_urdf, generic_q, write_chain

from ftpin.arm import Arm
from ftpin.errors import FtpinError
from ftpin.viz import FailureScene, LocalMeshcatServer, listening_addresses

pytestmark = pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc")


def _wait_gone(pid: int, timeout: float = 10.0) -> bool:
    end = time.time() + timeout
    while time.time() < end:
        try:
            with open(f"/proc/{pid}/stat") as fh:
                if fh.read().split(") ")[-1].startswith("Z"):
                    return True  # exited, not yet reaped by its parent
        except OSError:
            return True
        time.sleep(0.05)
    return False


def _children(pid: int) -> list[str]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    if path.exists():
        return path.read_text().split()
    out = []  # kernels without CONFIG_PROC_CHILDREN: scan the parent pids
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(stat.parent.name)
    return out


def test_listening_addresses_sees_all_interfaces_binding() -> None:
    # control for the check itself: a socket bound to 0.0.0.0 is reported as such
    import socket

    s = socket.socket()
    s.bind(("0.0.0.0", 0))
    s.listen()
    try:
        port = s.getsockname()[1]
        assert ("0.0.0.0", port) in listening_addresses(os.getpid())
    finally:
        s.close()


def test_listening_addresses_of_a_finished_process_is_an_error() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        check=True,
        capture_output=True,
        text=True,
    )
    pid = int(done.stdout)
    with pytest.raises(FtpinError, match=f"cannot list the sockets of process {pid}"):
        listening_addresses(pid)


def test_live_server_binds_localhost_only_and_stops() -> None:
    arm = Arm.from_urdf(chain_urdf(), tip="tool")
    scene = FailureScene(arm, generic_q(8), locked=["joint2"], animate=False)
    server = LocalMeshcatServer()
    try:
        socks = listening_addresses(server.pid)
        assert len(socks) >= 2  # ZMQ and web
        assert all(addr == "127.0.0.1" for addr, _ in socks), socks
        web_port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        assert ("127.0.0.1", web_port) in socks
        assert server.web_url.startswith("http://127.0.0.1:")
        scene.send_to(server)
        panel = json.loads(urllib.request.urlopen(server.web_url + "panel", timeout=10).read())
        assert "chain: locked joint2" in panel["html"]
        page = urllib.request.urlopen(server.web_url, timeout=10).read().decode()
        assert "MeshCat.Viewer" in page
        # the server holds the scene: its own snapshot replays at least every object we set
        snapshot = server.static_html()
        assert snapshot.count("data:application/octet-binary;base64,") >= len(scene.object_paths())
        proc = server.process
    finally:
        server.stop()
    assert proc is not None and proc.poll() is not None
    assert not server.running
    server.stop()  # idempotent


def test_cli_live_viewer_stops_its_server_on_interrupt(tmp_path: Path) -> None:
    urdf = write_chain(tmp_path)
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    env.pop("DISPLAY", None)
    cli = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ftpin",
            "view",
            str(urdf),
            "--tip",
            "tool",
            "--lock",
            "joint2",
            "--no-animation",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        text=True,
        # a test run started in the background (`pytest &`, CI runners) inherits SIGINT
        # ignored, and Python then never raises KeyboardInterrupt: give the CLI the
        # terminal's default so the Ctrl-C below is a real one
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        url = ""
        end = time.time() + 60
        assert cli.stdout is not None
        seen: list[str] = []
        while time.time() < end:
            line = cli.stdout.readline()
            seen.append(line)
            if not line:
                break
            if "live view" in line:
                url = line.split(" at ")[1].split()[0]
            if "serving until Ctrl-C" in line:
                break
        assert url.startswith("http://127.0.0.1:"), "no URL printed"
        children = _children(cli.pid)
        assert children, "the CLI started no server process"
        server_pid = int(children[0])
        socks = listening_addresses(server_pid)
        assert socks and all(addr == "127.0.0.1" for addr, _ in socks), socks
        cli.send_signal(signal.SIGINT)  # Ctrl-C
        out, err = cli.communicate(timeout=30)
        assert cli.returncode == 0, err
        assert "viewer stopped" in out
        assert any("no display here" in line for line in seen)  # says how to open it
        assert _wait_gone(server_pid)
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.wait()


def test_server_stops_when_its_parent_is_killed(tmp_path: Path) -> None:
    # a parent killed with SIGKILL runs no atexit hook: the server must notice by itself
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1])
    code = (
        "import time\n"
        "from ftpin.viz import LocalMeshcatServer\n"
        "server = LocalMeshcatServer()\n"
        "print(server.pid, flush=True)\n"
        "time.sleep(120)\n"
    )
    parent = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, env=env, text=True
    )
    server_pid = 0
    try:
        assert parent.stdout is not None
        server_pid = int(parent.stdout.readline())
        assert listening_addresses(server_pid)
        parent.kill()
        parent.wait(timeout=10)
        assert _wait_gone(server_pid, timeout=15), "the server outlived its parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        if server_pid and not _wait_gone(server_pid, timeout=0.1):
            os.kill(server_pid, signal.SIGKILL)


def test_server_whose_parent_died_first_does_not_start() -> None:
    # the parent can die between starting the server and the server's first look at it;
    # the server is told its parent's pid, so it does not mistake its adopter for it
    from ftpin.viz.server import server_command

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    command = server_command()
    assert command[-2:] == ["--parent-pid", str(os.getpid())]
    command[-1] = str(gone.pid)  # a process that is not the server's parent (it has ended)
    run = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "web_url=" not in run.stdout  # it never served


def test_live_page_policy_blocks_external_loads(tmp_path: Path) -> None:
    """The live page's Content-Security-Policy refuses a load from elsewhere (in Chromium)."""
    from ftpin.viz import find_chromium, screenshot_html

    if find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian: apt-get install chromium)")
    with LocalMeshcatServer() as server:
        head = urllib.request.urlopen(server.web_url, timeout=10)
        assert "default-src 'none'" in head.headers["Content-Security-Policy"]
        # an outside image in the panel, as a mesh texture naming a web address would be
        server.set_panel('<img src="https://example.invalid/x.png">')
        console: list[str] = []
        page = tmp_path / "live.html"  # a redirect to the live page, for screenshot_html
        page.write_text(f'<meta http-equiv="refresh" content="0; url={server.web_url}">')
        # headless Chromium now and then stalls on this live page (seen about once in five
        # loaded full-suite runs, never alone); one retry of the browser, same assertion
        for attempt in (1, 2):
            try:
                screenshot_html(
                    page,
                    tmp_path / "live.png",
                    width=320,
                    height=240,
                    console=console,
                    timeout=45,
                    force=True,
                )
                break
            except FtpinError as exc:
                if attempt == 2 or "did not finish" not in str(exc):
                    raise
                console.clear()
    assert any("Content Security Policy" in c and "example.invalid" in c for c in console), console


def test_server_that_cannot_start_says_why(monkeypatch: pytest.MonkeyPatch) -> None:
    import ftpin.viz.server as server_module
    from ftpin.viz import ServerError

    # an interpreter that cannot run the server module: it exits at once with a message
    fake = type("FakeSys", (), {"executable": "/bin/sh", "path": sys.path})()
    monkeypatch.setattr(server_module, "sys", fake)
    start = time.time()
    with pytest.raises(ServerError, match=r"exited with code \d+.*\n.*ftpin\.viz\._meshcat_server"):
        LocalMeshcatServer(startup_timeout=20)
    assert time.time() - start < 10  # not the whole startup timeout


def test_server_imports_nothing_from_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # a json.py (imported by the server module) and a tornado.py in the working directory
    # would run in the server if the working directory were on its import path
    marker = tmp_path / "imported.txt"
    for name in ("json", "tornado", "runpy"):
        (tmp_path / f"{name}.py").write_text(
            f"open({str(marker)!r}, 'a').write({name!r} + '\\n')\n"
        )
    monkeypatch.chdir(tmp_path)
    with LocalMeshcatServer() as server:
        page = urllib.request.urlopen(server.web_url, timeout=10).read().decode()
        assert "MeshCat.Viewer" in page
    assert not marker.exists(), marker.read_text()


def _http(port: int, host: str, path: str = "/ftpin/", *, websocket: bool = False) -> str:
    import socket

    head = [f"GET {path} HTTP/1.1", f"Host: {host}", "Connection: close"]
    if websocket:
        head += [
            "Upgrade: websocket",
            "Connection: Upgrade",
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
            "Sec-WebSocket-Version: 13",
            f"Origin: http://{host}",
        ]
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(head) + "\r\n\r\n").encode())
        data = b""
        while b"\r\n" not in data:
            chunk = s.recv(4096)
            if not chunk:
                break
            data += chunk
    return data.split(b"\r\n", 1)[0].decode()


def test_server_answers_only_to_its_own_host_names() -> None:
    from ftpin.viz._meshcat_server import host_allowed

    assert host_allowed("localhost:80", 80) and host_allowed("[::1]:80", 80)
    assert not host_allowed("localhost", 80) and not host_allowed("127.0.0.1:81", 80)
    with LocalMeshcatServer() as server:
        port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        for good in (f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}"):
            assert " 200 " in _http(port, good), good
            assert " 200 " in _http(port, good, "/ftpin/panel"), good
            assert " 101 " in _http(port, good, "/", websocket=True), good
        # DNS rebinding: the attacker's name (or another port) arrives as Host
        for bad in (
            f"evil.example:{port}",
            "evil.example",
            f"127.0.0.1:{port + 1}",
            "127.0.0.1",
            f"localhost.evil.example:{port}",
            "",
        ):
            for path in ("/ftpin/", "/ftpin/panel", "/static/main.min.js"):
                assert " 403 " in _http(port, bad, path), (bad, path)
            assert " 403 " in _http(port, bad, "/", websocket=True), bad
        # the live page frames the arm with the exported page's own script (one framing)
        from ftpin.viz.html import FRAME_FUNCTION_JS, LIVE_FRAMING_JS

        page = urllib.request.urlopen(server.web_url, timeout=10).read().decode("utf-8")
        assert FRAME_FUNCTION_JS in page and LIVE_FRAMING_JS in page
