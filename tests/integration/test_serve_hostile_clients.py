"""A real ``quizgen serve`` on a free port, probed with raw sockets: clients that send their
headers or body slowly are cut off, ordinary clients are served, and the server's temporary
files (spooled uploads, matplotlib's cache) stay inside its data dir."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

HEADER_S, IDLE_S, TOTAL_S = 1.0, 2.0, 6.0


@dataclass
class Server:
    port: int
    proc: subprocess.Popen[bytes]
    data: Path
    system_tmp: Path
    home: Path
    key: str

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.port}{path}"

    def connect(self) -> socket.socket:
        s = socket.create_connection(("127.0.0.1", self.port), timeout=15)
        return s


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    root = tmp_path_factory.mktemp("serve")
    data, system_tmp, home = root / "data", root / "system-tmp", root / "home"
    system_tmp.mkdir()
    home.mkdir()
    env = {**os.environ, "QUIZGEN_DATA_DIR": str(data), "TMPDIR": str(system_tmp),
           "HOME": str(home), "QUIZGEN_HEADER_TIMEOUT_SECONDS": str(HEADER_S),
           "QUIZGEN_BODY_IDLE_TIMEOUT_SECONDS": str(IDLE_S),
           "QUIZGEN_BODY_TIMEOUT_SECONDS": str(TOTAL_S)}
    for name in ("QUIZGEN_DATABASE_URL", "MPLCONFIGDIR", "SQLITE_TMPDIR"):
        env.pop(name, None)
    cli = [sys.executable, "-c", "from quizgen.cli import main; main()"]
    subprocess.run([*cli, "db", "upgrade"], env=env, check=True, capture_output=True)
    made = subprocess.run([*cli, "user", "create", "alice", "--role", "instructor"], env=env,
                          check=True, capture_output=True, text=True)
    key = made.stdout.strip().splitlines()[-1]
    port = _free_port()
    proc = subprocess.Popen([*cli, "serve", "--port", str(port), "--log-level", "warning"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    srv = Server(port, proc, data, system_tmp, home, key)
    try:
        for _ in range(300):
            try:
                urllib.request.urlopen(srv.url("/healthz"), timeout=1).read()
                break
            except OSError:
                if proc.poll() is not None:
                    pytest.fail(proc.stderr.read().decode() if proc.stderr else "exited")
                time.sleep(0.2)
        else:
            pytest.fail("server did not start")
        yield srv
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def _closed_within(s: socket.socket, seconds: float, trickle: bytes = b"") -> bytes:
    """Read until the server closes the connection (sending ``trickle`` a byte at a time
    meanwhile); fail if it is still open after ``seconds``."""
    s.settimeout(0.25)
    got = b""
    end = time.monotonic() + seconds
    sent = 0
    while time.monotonic() < end:
        if sent < len(trickle):
            try:
                s.sendall(trickle[sent:sent + 1])
            except OSError:
                return got
            sent += 1
        try:
            chunk = s.recv(65536)
        except TimeoutError:
            continue
        except OSError:
            return got
        if not chunk:
            return got
        got += chunk
    pytest.fail(f"the connection was still open after {seconds} s: {got[:200]!r}")


def test_a_client_that_sends_nothing_is_cut_off(server: Server) -> None:
    with server.connect() as s:
        answer = _closed_within(s, HEADER_S + 10)
    assert answer.startswith(b"HTTP/1.1 408"), answer


def test_slow_headers_are_cut_off(server: Server) -> None:
    with server.connect() as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        answer = _closed_within(s, HEADER_S + 10, trickle=b"X-Slow: " + b"a" * 200)
    assert answer.startswith(b"HTTP/1.1 408"), answer


def test_a_body_that_stops_is_cut_off(server: Server) -> None:
    with server.connect() as s:
        s.sendall(b"POST /v1/banks HTTP/1.1\r\nHost: x\r\ncontent-type: application/json\r\n"
                  b"authorization: Bearer " + server.key.encode() +
                  b"\r\ncontent-length: 1000\r\n\r\n{\"name\": ")
        answer = _closed_within(s, IDLE_S + 10)
    assert answer.startswith(b"HTTP/1.1 408"), answer
    assert b"request-timeout" in answer


def test_a_trickling_body_is_cut_off_at_the_total_deadline(server: Server) -> None:
    with server.connect() as s:
        s.sendall(b"POST /v1/imports HTTP/1.1\r\nHost: x\r\ncontent-type: multipart/form-data; "
                  b"boundary=b\r\ncontent-length: 100000\r\n\r\n")
        # one byte every 0.25 s never pauses past the idle limit, but never ends either
        answer = _closed_within(s, TOTAL_S + 10, trickle=b"--b\r\n" + b"x" * 400)
    assert answer.startswith(b"HTTP/1.1 408"), answer


def test_ordinary_requests_are_served_after_all_that(server: Server) -> None:
    health = json.loads(urllib.request.urlopen(server.url("/healthz"), timeout=5).read())
    assert health["status"] == "ok"
    req = urllib.request.Request(server.url("/v1/banks"), method="POST",
                                 data=json.dumps({"name": "fine", "title": "F"}).encode(),
                                 headers={"Authorization": f"Bearer {server.key}",
                                          "Content-Type": "application/json"})
    assert urllib.request.urlopen(req, timeout=10).status == 201


def _open_files(pid: int) -> list[str]:
    out = []
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            out.append(os.readlink(fd))
        except OSError:
            continue
    return out


def test_temporary_files_stay_in_the_data_dir(server: Server) -> None:
    if not Path(f"/proc/{server.proc.pid}/fd").is_dir():
        pytest.skip("needs /proc to see the server's open files")
    # an upload large enough to be spooled to disk, held open mid-body
    head = (b"--b\r\nContent-Disposition: form-data; name=\"file\"; filename=\"q.gift\"\r\n"
            b"Content-Type: text/plain\r\n\r\n")
    with server.connect() as s:
        s.sendall(b"POST /v1/imports HTTP/1.1\r\nHost: x\r\nauthorization: Bearer " +
                  server.key.encode() + b"\r\ncontent-type: multipart/form-data; boundary=b\r\n"
                  b"content-length: 9000000\r\n\r\n" + head + b"x" * 3_000_000)
        end = time.monotonic() + TOTAL_S - 1
        while True:  # keep the body coming (no idle pause) until the spool file shows
            files = _open_files(server.proc.pid)
            spooled = [f for f in files if f.startswith(str(server.data / "tmp"))]
            if spooled or time.monotonic() > end:
                break
            s.sendall(b"x" * 10_000)
            time.sleep(0.2)
    assert spooled, files
    assert not [f for f in files if f.startswith(str(server.system_tmp))], files
    # an item with a formula: matplotlib lays it out (and writes its font cache)
    req = urllib.request.Request(server.url("/v1/banks"), method="POST",
                                 data=json.dumps({"name": "formulas", "title": "F"}).encode(),
                                 headers={"Authorization": f"Bearer {server.key}",
                                          "Content-Type": "application/json"})
    assert urllib.request.urlopen(req, timeout=10).status == 201
    req = urllib.request.Request(server.url("/v1/banks/formulas/items"), method="POST",
                                 data=json.dumps({"type": "essay", "stem": "$x^2$"}).encode(),
                                 headers={"Authorization": f"Bearer {server.key}",
                                          "Content-Type": "application/json"})
    assert urllib.request.urlopen(req, timeout=30).status == 201
    assert list(server.system_tmp.iterdir()) == []
    assert not (server.home / ".config" / "matplotlib").exists()
    assert not (server.home / ".cache" / "matplotlib").exists()
    assert (server.data / "cache" / "matplotlib").is_dir()
