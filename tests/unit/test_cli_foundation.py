"""CLI: bank list/show/validate, schema, import — JSON on stdout, reports on stderr, exit codes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from tests.support import REPO
from typer.testing import CliRunner

from quizgen.bank import load_bank, load_items_text
from quizgen.cli import app, schema_cmd

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"
TINY = FIXTURES / "banks" / "tiny"
BROKEN = FIXTURES / "banks" / "broken"
SEED = REPO / "banks" / "classical-mechanics" / "source" / "000_177a6ea2e813786c.txt"

runner = CliRunner()


def run(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def no_traceback(*streams: str) -> None:
    for s in streams:
        assert "Traceback" not in s


# ---------------------------------------------------------------- help


@pytest.mark.parametrize(
    "args",
    [
        ["--help"],
        ["bank", "--help"],
        ["bank", "list", "--help"],
        ["bank", "show", "--help"],
        ["bank", "validate", "--help"],
        ["schema", "--help"],
        ["import", "--help"],
    ],
)
def test_help_everywhere(args: list[str]) -> None:
    code, out, _ = run(*args)
    assert code == 0 and "Usage" in out


# ---------------------------------------------------------------- bank list / show


def test_bank_list_json_includes_the_shipped_bank() -> None:
    code, out, err = run("bank", "list", "--json")
    assert code == 0, err
    rows = json.loads(out)
    assert isinstance(rows, list)
    cm = [r for r in rows if r["name"] == "classical-mechanics"]
    assert len(cm) == 1
    assert set(cm[0]) == {"name", "title", "items", "source", "location", "hides"}
    assert cm[0]["items"] == len(load_bank(REPO / "banks" / "classical-mechanics").items)
    assert cm[0]["items"] >= 21  # at least the seed questions


def test_bank_list_with_extra_path_and_a_broken_bank(tmp_path: Path) -> None:
    shutil.copytree(TINY, tmp_path / "tiny")
    code, out, err = run("bank", "list", "--json", "--path", str(tmp_path))
    assert code == 0, err
    rows = {r["name"]: r for r in json.loads(out)}
    assert (rows["tiny"]["title"], rows["tiny"]["items"], rows["tiny"]["source"]) == (
        "Tiny test bank", 3, "path")
    shutil.copytree(BROKEN, tmp_path / "broken")
    code, out, err = run("bank", "list", "--json", "--path", str(tmp_path))
    assert code == 1
    names = [r["name"] for r in json.loads(out)]  # still one JSON document
    assert "tiny" in names and "broken" not in names
    assert "broken" in err
    no_traceback(out, err)


def test_bank_list_human_output() -> None:
    code, out, _ = run("bank", "list", "--path", str(TINY))
    assert code == 0
    assert any(line.startswith("tiny") and "3 items" in line for line in out.splitlines())


def test_bank_show_json_is_the_native_model() -> None:
    code, out, err = run("bank", "show", "tiny", "--path", str(FIXTURES / "banks"), "--json")
    assert code == 0, err
    items = json.loads(out)
    assert [i["type"] for i in items] == ["single_choice", "true_false", "numeric"]
    assert items[1]["id"] == "tf-no"
    text = "schema: quizgen-items/1\nitems: " + json.dumps(items) + "\n"
    assert load_items_text(text) == load_bank(TINY).items


def test_bank_show_by_path_and_unknown_bank() -> None:
    code, out, _ = run("bank", "show", str(TINY))
    assert code == 0 and "(3 items)" in out and "* (b) linear momentum" in out
    code, out, err = run("bank", "show", "no-such-bank", "--json")
    assert code != 0 and out == ""
    assert "no bank named 'no-such-bank'" in err
    no_traceback(out, err)


# ---------------------------------------------------------------- validate


def test_validate_shipped_banks_passes() -> None:
    code, out, err = run("bank", "validate")
    assert code == 0, err
    assert "ok    classical-mechanics" in out


def test_validate_reports_every_problem_as_file_line() -> None:
    code, out, err = run("bank", "validate", str(BROKEN), str(TINY))
    assert code == 1
    assert "FAIL  broken: 9 problems" in out and "ok    tiny: 3 items" in out
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 9
    for ln in lines:
        file, line, *_ = ln.split(":")
        assert file.endswith(".yaml") and line.isdigit(), ln
    no_traceback(out, err)


def test_validate_json() -> None:
    code, out, _ = run("bank", "validate", "--json", str(FIXTURES / "banks"))
    assert code == 1
    report = {r["name"]: r for r in json.loads(out)}
    assert report["tiny"]["ok"] and report["tiny"]["items"] == 3
    assert not report["broken"]["ok"] and len(report["broken"]["problems"]) == 9
    assert all(p["line"] >= 1 for p in report["broken"]["problems"])


def test_validate_a_non_bank(tmp_path: Path) -> None:
    code, out, err = run("bank", "validate", str(tmp_path))
    assert code == 1 and "not a bank" in err
    no_traceback(out, err)


# ---------------------------------------------------------------- schema


@pytest.mark.parametrize("name", ["bank", "item"])
def test_schema_prints_one_json_document(name: str) -> None:
    code, out, _ = run("schema", name)
    assert code == 0
    schema = json.loads(out)
    assert schema["$schema"].startswith("https://json-schema.org/")


def test_schema_default_is_bank_and_unknown_fails() -> None:
    assert json.loads(run("schema")[1])["title"] == "quizgen bank files"
    code, out, err = run("schema", "nope")
    assert code != 0 and out == "" and "known schemas: " in err and "bank" in err


def test_schema_registry_hook(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(schema_cmd.SCHEMAS, "demo", lambda: {"title": "demo"})
    assert json.loads(run("schema", "demo")[1]) == {"title": "demo"}


# ---------------------------------------------------------------- import


def test_import_seed_json() -> None:
    code, out, err = run("import", "text", str(SEED), "--json")
    assert code == 0, err
    items = json.loads(out)
    assert len(items) == 21
    assert [i["source"]["position"] for i in items] == list(range(1, 22))
    assert "skipped" in err and "lines of prose" in err


def test_import_writes_a_bank_items_file(tmp_path: Path) -> None:
    out_file = tmp_path / "seed.yaml"
    code, out, err = run(
        "import", "text", str(SEED), "-o", str(out_file), "--topic", "classical-mechanics"
    )
    assert code == 0, err
    assert out == ""
    items = load_items_text(out_file.read_text(encoding="utf-8"))
    assert len(items) == 21 and all(i.topic == "classical-mechanics" for i in items)
    # the file drops into a bank folder as is
    bank = tmp_path / "b"
    shutil.copytree(TINY, bank)
    shutil.copy(out_file, bank / "items" / "30-imported.yaml")
    assert len(load_bank(bank).items) == 3 + 21


def test_import_malformed_prints_good_items_and_fails() -> None:
    code, out, err = run("import", "text", str(FIXTURES / "text" / "malformed.txt"), "--json")
    assert code == 1
    assert len(json.loads(out)) == 2
    assert "malformed.txt:10: expected" not in err  # message carries the question label
    assert "malformed.txt:10: question 2: expected at least two options" in err
    assert "info: skipped 2 lines of prose" in err
    no_traceback(out, err)


def test_import_summary_without_json() -> None:
    code, out, _ = run("import", "text", str(FIXTURES / "text" / "key_at_end.md"))
    assert code == 0
    assert "4 options, key (c)" in out and "3 options, key (b)" in out


def test_import_strict_turns_warnings_into_failure() -> None:
    path = str(FIXTURES / "text" / "cp1252_key.txt")
    assert run("import", "text", path, "--json")[0] == 0
    code, out, err = run("import", "text", path, "--json", "--strict")
    assert code == 1 and len(json.loads(out)) == 3 and "Windows-1252" in err


def test_import_refusals_have_messages_not_tracebacks(tmp_path: Path) -> None:
    junk = tmp_path / "junk.bin"
    junk.write_bytes(bytes(range(256)) * 16)
    for args in (
        ["import", "text", str(junk), "--json"],
        ["import", "text", str(tmp_path / "missing.txt")],
        ["import", "text", str(tmp_path)],
        ["import", "no-such-format", str(SEED)],
    ):
        code, out, err = run(*args)
        assert code != 0, args
        assert err.startswith("error: ") or "\nerror: " in err, (args, err)
        assert out == ""
        no_traceback(out, err)


def test_import_into_without_the_storage_module(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    real = importlib.import_module

    def fake(name: str, package: str | None = None) -> object:
        if name == "quizgen.bank.service":
            raise ModuleNotFoundError(name=name)
        return real(name, package)

    monkeypatch.setattr(importlib, "import_module", fake)
    code, out, err = run("import", "text", str(SEED), "--into", "cm")
    assert code != 0
    assert "storing into a database bank needs the storage module" in err
    no_traceback(out, err)


def test_import_into_calls_the_storage_hook(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys
    import types

    calls: list[tuple[str, int]] = []
    fake = types.ModuleType("quizgen.bank.service")

    def import_into(bank: str, items: list[object]) -> str:
        calls.append((bank, len(items)))
        return "21 new"

    fake.import_into = import_into  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "quizgen.bank.service", fake)
    code, out, err = run("import", "text", str(SEED), "--into", "cm")
    assert code == 0, err
    assert calls == [("cm", 21)]
    assert "stored 21 items into bank cm: 21 new" in err
    assert out == ""


def test_validate_survives_an_alias_bomb(tmp_path: Path) -> None:
    bank = tmp_path / "bomb"
    shutil.copytree(TINY, bank)
    text = 'a0: &a0 ["lol"]\n' + "".join(
        f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 9)}]\n" for k in range(1, 9)
    )
    (bank / "items" / "99-bomb.yaml").write_text(text)
    code, out, err = run("bank", "validate", str(bank))
    assert code == 1
    assert "99-bomb.yaml:" in err and "alias bomb" in err
    no_traceback(out, err)
