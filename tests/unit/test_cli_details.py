"""CLI details: help screens, export of an empty selection, export file permissions."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from quizgen.cli import app

runner = CliRunner()


def _all_commands() -> list[list[str]]:
    """Every command path of the app (groups and leaves), found from the click tree."""
    root = typer.main.get_command(app)
    out: list[list[str]] = [[]]

    def walk(cmd: object, path: list[str]) -> None:
        for name, sub in (getattr(cmd, "commands", None) or {}).items():
            out.append([*path, name])
            walk(sub, [*path, name])

    walk(root, [])
    return out


@pytest.mark.parametrize("path", _all_commands(), ids=lambda p: " ".join(p) or "quizgen")
def test_help_shows_flags_without_a_value_type(path: list[str]) -> None:
    res = runner.invoke(app, [*path, "--help"], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert "<bool>" not in res.stdout
    assert "--help" in res.stdout


def test_help_still_shows_value_types_of_options_that_take_values() -> None:
    res = runner.invoke(app, ["export", "--help"], terminal_width=200)
    assert "<str>" in res.stdout or "TEXT" in res.stdout


def test_export_of_an_empty_selection_fails_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "x.gift"
    res = runner.invoke(app, ["export", "gift", "--bank", "classical-mechanics",
                              "--topic", "no/such/topic", "-o", str(out)])
    assert res.exit_code != 0
    assert "nothing to export" in res.stderr and "no/such/topic" in res.stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary file left either


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_export_file_gets_the_mode_of_a_normal_new_file(tmp_path: Path, umask: int) -> None:
    out = tmp_path / "x.txt"
    old = os.umask(umask)
    try:
        res = runner.invoke(app, ["export", "aiken", "--bank", "classical-mechanics",
                                  "--topic", "classical-mechanics/lagrange", "-o", str(out)])
    finally:
        os.umask(old)
    assert res.exit_code == 0, res.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
