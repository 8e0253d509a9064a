"""The README's examples run as printed and print what the README shows.

Every ``console`` block of README.md is a transcript: ``$ command`` lines (continued by a
trailing backslash) followed by the output the command prints (stdout, then stderr). ``…``
stands for any text within a line, or for any number of lines when it is a line of its own.
A shown line starting with ``error:`` means the command must fail; every other command must
exit 0. The blocks run in README order in one working folder holding links to the
checkout's ``banks`` and ``tests``, with a fresh data dir; the blocks that talk to
``127.0.0.1:8000`` get a ``quizgen serve`` started on a free port (the only change made to
a command: that port).
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tests.support import REPO, require

README = REPO / "README.md"
DEFAULT = "127.0.0.1:8000"
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
# fenced blocks that are not examples to run, and why
NOT_RUN = {
    "pip install . && quizgen serve": "installs the package and serves forever (CI's wheel "
                                      "check runs the install; the serve test starts it)",
    "pip install -e '.[test]' && python -m pytest -q -n 2": "the test command itself",
    "python benchmarks/": "benchmarks take minutes; their figures are measured, not asserted",
    "QUIZGEN_DATABASE_URL=": "a worker on another machine, forever (tests/integration/"
                             "test_jobs.py starts real workers)",
}


@dataclass
class Example:
    command: str
    line: int
    shown: list[str] = field(default_factory=list)

    @property
    def must_fail(self) -> bool:
        return any(s.startswith("error:") for s in self.shown)


def _blocks(text: str) -> list[tuple[str, int, list[str]]]:
    """(info string, first line number, lines) of every fenced block."""
    out: list[tuple[str, int, list[str]]] = []
    lines = text.splitlines()
    k = 0
    while k < len(lines):
        m = re.match(r"^```(\S*)\s*$", lines[k])
        if m:
            end = k + 1
            while end < len(lines) and lines[end] != "```":
                end += 1
            out.append((m.group(1), k + 2, lines[k + 1:end]))
            k = end
        k += 1
    return out


def _examples(lines: list[str], first: int) -> list[Example]:
    out: list[Example] = []
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("$ "):
            cmd, start = line[2:], first + k
            while cmd.endswith("\\") and k + 1 < len(lines):
                k += 1
                cmd += "\n" + lines[k]
            out.append(Example(cmd, start))
        else:
            assert out, f"README.md:{first + k}: output before any command"
            out[-1].shown.append(line)
        k += 1
    return out


def readme_examples() -> list[list[Example]]:
    """The console blocks' examples, block by block, in README order."""
    blocks = []
    for info, first, lines in _blocks(README.read_text(encoding="utf-8")):
        if info == "console":
            blocks.append(_examples(lines, first))
    return blocks


def _pattern(shown: list[str]) -> re.Pattern[str]:
    parts = []
    for line in shown:
        if line.strip() == "…":
            parts.append(r"(?:[^\n]*\n)*?")
        else:
            parts.append(".*?".join(re.escape(p) for p in line.rstrip().split("…")) + r"\n")
    return re.compile("".join(parts))


def matches(shown: list[str], output: str) -> bool:
    """Whether ``output`` is what ``shown`` shows (``…`` as described in the module doc;
    trailing spaces and blank lines at the end do not count)."""
    text = "".join(line.rstrip() + "\n" for line in output.rstrip().splitlines())
    return _pattern(shown).fullmatch(text) is not None


# ---------------------------------------------------------------- checks on the README itself


def test_every_command_block_is_a_checked_transcript() -> None:
    """No example hides in a block the test does not run."""
    for info, first, lines in _blocks(README.read_text(encoding="utf-8")):
        if info == "console":
            continue
        body = "\n".join(lines)
        if not re.search(r"^\s*(?:\$ )?(?:quizgen |curl |python )", body, re.M):
            continue
        assert any(body.startswith(k) for k in NOT_RUN), (
            f"README.md:{first}: commands outside a ```console block are not checked")


def test_the_tour_has_the_main_commands() -> None:
    joined = "\n".join(e.command for block in readme_examples() for e in block)
    for cmd in ("bank list", "bank show", "bank validate", "import text", "--into", "generate ",
                "paper build", "export ", "formats", "curl -s", "tag=atwood-machine"):
        assert cmd in joined


@pytest.mark.parametrize(("shown", "output", "ok"), [
    (["a", "b"], "a\nb\n", True),
    (["a", "b"], "a  \nb\n\n\n", True),
    (["a", "b"], "a\nb\nc\n", False),
    (["a", "…", "c"], "a\nx\ny\nc\n", True),
    (["a", "…", "c"], "a\nc\n", True),
    (["a…z"], "a middle z\n", True),
    (["a…z"], "a middle\nz\n", False),
    ([], "", True),
    ([], "something\n", False),
])
def test_the_transcript_matcher(shown: list[str], output: str, ok: bool) -> None:
    assert matches(shown, output) is ok


# ---------------------------------------------------------------- running them


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(env: dict[str, str], cwd: Path) -> tuple[subprocess.Popen[bytes], int]:
    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-c", "from quizgen.cli import main; main()", "serve", "--port",
         str(port), "--log-level", "warning"], cwd=cwd, env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(600):
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=2):
                return proc, port
        except OSError:
            if proc.poll() is not None:
                break
            time.sleep(0.5)
    proc.kill()
    pytest.fail("quizgen serve did not start")


def _run_block(block: list[Example], cwd: Path, env: dict[str, str], port: int | None,
               tmp: Path) -> list[tuple[Example, int, str]]:
    """Run a block's commands in one shell (variables carry over); each one's exit status,
    stdout and stderr."""
    script = ["set +e"]
    for n, ex in enumerate(block):
        cmd = ex.command if port is None else ex.command.replace(DEFAULT, f"127.0.0.1:{port}")
        script.append(f"{{ {cmd}\n}} >{tmp}/out{n} 2>{tmp}/err{n}; echo $? >{tmp}/rc{n}")
    subprocess.run(["bash", "-c", "\n".join(script)], cwd=cwd, env=env, timeout=1800,
                   check=False)
    results = []
    for n, ex in enumerate(block):
        out = ANSI.sub("", (tmp / f"out{n}").read_text(encoding="utf-8", errors="replace"))
        err = ANSI.sub("", (tmp / f"err{n}").read_text(encoding="utf-8", errors="replace"))
        if port is not None:
            out, err = (t.replace(f"127.0.0.1:{port}", DEFAULT) for t in (out, err))
        rc = int((tmp / f"rc{n}").read_text().strip() or "-1")
        results.append((ex, rc, (out + ("\n" if out and not out.endswith("\n") else "")) + err))
    return results


@pytest.mark.slow
def test_readme_examples_print_what_the_readme_shows(tmp_path: Path) -> None:
    require(shutil.which("quizgen") is not None, "the quizgen console script is not installed")
    require(shutil.which("curl") is not None and shutil.which("jq") is not None,
            "the README's API examples need curl and jq")
    work = tmp_path / "checkout"
    work.mkdir()
    for name in ("banks", "tests"):
        (work / name).symlink_to(REPO / name)
    env = {k: v for k, v in os.environ.items() if not k.startswith("QUIZGEN_")}
    env |= {"QUIZGEN_DATA_DIR": str(tmp_path / "data"), "COLUMNS": "200",
            "QUIZGEN_NODE_DIR": os.environ.get("QUIZGEN_NODE_DIR", "")}
    server: subprocess.Popen[bytes] | None = None
    port: int | None = None
    failures: list[str] = []
    try:
        for k, block in enumerate(readme_examples()):
            if port is None and any(DEFAULT in ex.command for ex in block):
                server, port = _serve(env, work)
            scratch = tmp_path / f"block{k}"
            scratch.mkdir()
            for ex, rc, output in _run_block(block, work, env, port, scratch):
                where = f"README.md:{ex.line}: {ex.command.splitlines()[0]}"
                if "Traceback" in output:
                    failures.append(f"{where}\n  printed a traceback:\n{output[-1500:]}")
                elif (rc != 0) != ex.must_fail:
                    failures.append(f"{where}\n  exit status {rc}:\n{output[-1500:]}")
                elif not matches(ex.shown, output):
                    failures.append(f"{where}\n  README shows:\n" + "\n".join(ex.shown)
                                    + f"\n  it printed:\n{output[:3000]}")
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=30)
    assert not failures, "\n\n".join(failures)
    assert (work / "exam" / "paper-A.pdf").is_file()
    assert not (work / "none.gift").exists()
