"""One bank namespace: the CLI sees the server's database banks beside the shipped ones and
``--path`` folders, with one rule on a name clash (``--path`` > database > shipped)."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.settings import get_settings
from tests.integration.conftest import Api
from tests.support import REPO

SEED = REPO / "banks" / "classical-mechanics" / "source" / "000_177a6ea2e813786c.txt"
TINY = REPO / "tests" / "fixtures" / "banks" / "tiny"


@pytest.fixture
def cli_db(db_url: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    monkeypatch.setenv("QUIZGEN_DATABASE_URL", db_url)
    monkeypatch.setenv("QUIZGEN_DATA_DIR", str(tmp_path / "data"))
    get_settings.cache_clear()
    yield db_url
    get_settings.cache_clear()


def run(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(app, list(args))
    return r.exit_code, r.stdout, r.stderr


def _spec(tmp: Path, bank: str, count: int = 2) -> Path:
    spec = {"title": "T", "sets": 1, "seed": 1,
            "sections": [{"bank": bank, "count": count, "types": ["single_choice"]}]}
    path = tmp / "spec.yaml"
    path.write_text(yaml.safe_dump(spec), encoding="utf-8")
    return path


def test_a_bank_imported_into_the_database_is_seen_by_every_command(
        cli_db: str, tmp_path: Path) -> None:
    code, _, err = run("import", "text", str(SEED), "--into", "newbank")
    assert code == 0, err
    code, out, err = run("bank", "list", "--json")
    assert code == 0, err
    rows = {r["name"]: r for r in json.loads(out)}
    assert rows["newbank"]["items"] == 21 and rows["newbank"]["source"] == "database"
    assert rows["classical-mechanics"]["source"] == "shipped"
    code, out, err = run("bank", "show", "newbank", "--json")
    assert code == 0, err
    assert len(json.loads(out)) == 21
    code, out, err = run("bank", "validate", "newbank")
    assert code == 0, err
    assert "ok" in out and "21 items" in out
    target = tmp_path / "nb.gift"
    code, _, err = run("export", "gift", "--bank", "newbank", "-o", str(target))
    assert code == 0, err
    assert target.read_text(encoding="utf-8").count("{") >= 21
    code, out, err = run("paper", "build", str(_spec(tmp_path, "newbank")), "--out",
                         str(tmp_path / "out"), "--no-html", "--json")
    assert code == 0, err
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text(encoding="utf-8"))
    assert {q["bank"] for q in manifest["sets"][0]["questions"]} == {"newbank"}


def test_on_a_name_clash_path_beats_database_beats_shipped(cli_db: str, tmp_path: Path) -> None:
    # a database bank called like the shipped bank, and a --path folder called like it too
    assert run("import", "text", str(SEED), "--into", "classical-mechanics")[0] == 0
    code, out, err = run("bank", "show", "classical-mechanics", "--json")
    assert code == 0, err
    assert len(json.loads(out)) == 21  # the database bank, not the shipped 98 items
    code, out, _ = run("bank", "list", "--json")
    (row,) = [r for r in json.loads(out) if r["name"] == "classical-mechanics"]
    assert row["source"] == "database" and row["hides"] == ["shipped"]

    folder = tmp_path / "mine" / "cm"
    shutil.copytree(TINY, folder)
    meta = folder / "bank.yaml"
    meta.write_text(meta.read_text(encoding="utf-8").replace("name: tiny",
                                                            "name: classical-mechanics"),
                    encoding="utf-8")
    code, out, err = run("bank", "show", "classical-mechanics", "--path",
                         str(tmp_path / "mine"), "--json")
    assert code == 0, err
    assert len(json.loads(out)) == 3  # the folder named with --path wins
    code, out, _ = run("bank", "list", "--path", str(tmp_path / "mine"), "--json")
    (row,) = [r for r in json.loads(out) if r["name"] == "classical-mechanics"]
    assert row["source"] == "path" and row["hides"] == ["database", "shipped"]
    target = tmp_path / "x.txt"
    code, _, err = run("export", "aiken", "--bank", "classical-mechanics", "--path",
                       str(tmp_path / "mine"), "-o", str(target))
    assert code == 0, err


def test_the_cli_lists_the_banks_the_server_serves(cli_db: str, tmp_path: Path) -> None:
    assert run("import", "text", str(SEED), "--into", "newbank")[0] == 0
    api = Api(cli_db, tmp_path)  # loads the shipped banks, as `quizgen serve` does
    try:
        with api.client:
            served = {b["name"]: b["items"] for b in
                      api.client.get("/v1/banks", headers=api.h("admin")).json()["banks"]}
    finally:
        api.repo.engine.dispose()
    code, out, err = run("bank", "list", "--json")
    assert code == 0, err
    listed = {r["name"]: r["items"] for r in json.loads(out)}
    assert listed == served
    assert {r["source"] for r in json.loads(out)} == {"database"}


def test_paper_build_finds_banks_only_in_named_places(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("QUIZGEN_DATA_DIR", str(tmp_path / "data"))
    monkeypatch.delenv("QUIZGEN_DATABASE_URL", raising=False)
    get_settings.cache_clear()
    try:
        banks = tmp_path / "banks"
        shutil.copytree(TINY, banks / "tiny")
        papers = banks / "tiny" / "papers"
        papers.mkdir()
        spec = _spec(tmp_path, "tiny", count=1).rename(papers / "spec.yaml")
        code, _, err = run("paper", "build", str(spec), "--out", str(tmp_path / "o"), "--no-html")
        assert code != 0
        assert "no bank named 'tiny'" in err and "Traceback" not in err
        code, _, err = run("paper", "build", str(spec), "--out", str(tmp_path / "o"),
                           "--no-html", "--path", str(banks))
        assert code == 0, err
        assert not (tmp_path / "data" / "quizgen.sqlite3").exists()  # reading creates no db
    finally:
        get_settings.cache_clear()


def test_the_cli_names_banks_by_the_api_rule(cli_db: str, tmp_path: Path) -> None:
    """Two owners' banks ``x``: listed as ``alice/x`` and ``bob/x``; a bare ``x`` is an
    error naming both; the qualified names work in every command, ``--into`` included."""
    from quizgen.bank import service as svc
    from quizgen.bank.sql import SqlRepository

    repo = SqlRepository.from_url(cli_db)
    try:
        for who in ("alice", "bob"):
            owner, _ = svc.create_user(repo, who, "instructor")
            repo.create_bank("x", f"{who}'s x", owner.id)
    finally:
        repo.engine.dispose()
    code, out, err = run("import", "text", str(SEED), "--into", "alice/x")
    assert code == 0, err
    code, out, err = run("bank", "list", "--json")
    assert code == 0, err
    rows = {r["name"]: r["items"] for r in json.loads(out)}
    assert rows["alice/x"] == 21 and rows["bob/x"] == 0 and "x" not in rows
    for args in (("bank", "show", "x"), ("export", "gift", "--bank", "x", "-o",
                                         str(tmp_path / "x.gift")),
                 ("import", "text", str(SEED), "--into", "x"), ("bank", "validate", "x"),
                 ("paper", "build", str(_spec(tmp_path, "x")), "--out", str(tmp_path / "o"))):
        code, out, err = run(*args)
        assert code != 0 and "Traceback" not in err, args
        assert "ambiguous" in err and "alice/x" in err and "bob/x" in err, (args, err)
    assert not (tmp_path / "x.gift").exists() and not (tmp_path / "o").exists()
    code, out, err = run("bank", "show", "alice/x", "--json")
    assert code == 0 and len(json.loads(out)) == 21, err
    code, out, err = run("bank", "validate", "bob/x")
    assert code == 0 and "ok    bob/x: 0 items" in out, err
    code, _, err = run("paper", "build", str(_spec(tmp_path, "alice/x")), "--out",
                       str(tmp_path / "out"), "--no-html")
    assert code == 0, err
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text(encoding="utf-8"))
    assert {q["bank"] for q in manifest["sets"][0]["questions"]} == {"alice/x"}
    target = tmp_path / "from-manifest.gift"
    code, _, err = run("export", "gift", "--paper", str(tmp_path / "out" / "manifest.json"),
                       "-o", str(target))
    assert code == 0, err
    code, _, err = run("bank", "dump", "alice/x", "-o", str(tmp_path / "dumped"))
    assert code == 0, err
    assert (tmp_path / "dumped").is_dir()
