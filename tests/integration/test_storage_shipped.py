"""Shipped banks: loaded on first start owned by the system user and public; reloading adds
nothing; a changed file becomes a new version; ``bank dump`` writes the bank back to YAML."""

from __future__ import annotations

import shutil
from pathlib import Path

from quizgen.bank import service as svc
from quizgen.bank.files import load_bank, shipped_banks
from quizgen.bank.repository import SYSTEM_USER, Repository
from tests.support import REPO

TINY = REPO / "tests" / "fixtures" / "banks" / "tiny"


def test_shipped_banks_load_idempotently(repo: Repository, tmp_path: Path) -> None:
    folder = tmp_path / "tiny"
    shutil.copytree(TINY, folder)
    first = svc.load_shipped_banks(repo, [folder])
    n = len(load_bank(folder).items)
    assert [(s.added, s.changed, s.unchanged) for s in first] == [(n, 0, 0)]
    bank = repo.get_bank("tiny", svc.system_user(repo).id)
    assert bank is not None and bank.visibility == "public"
    owner = repo.get_user(bank.owner_id)
    assert owner is not None and owner.name == SYSTEM_USER
    again = svc.load_shipped_banks(repo, [folder])
    assert [(s.added, s.changed, s.unchanged) for s in again] == [(0, 0, n)]
    assert repo.count_items(bank.id) == n

    path = folder / "items" / "20-numeric.yaml"
    text = path.read_text()
    changed_id = load_bank(folder).items[-1].id
    path.write_text(text.replace("stem: ", "stem: (revised) ", 1))
    third = svc.load_shipped_banks(repo, [folder])
    assert third[0].changed >= 1 and third[0].added == 0
    assert repo.count_items(bank.id) == n
    versions = repo.versions(bank.id, changed_id)
    assert [v.version for v in versions] == [1, 2]


def test_the_seed_bank_loads(repo: Repository) -> None:
    (summary,) = svc.load_shipped_banks(repo, shipped_banks()[:1])
    fb = load_bank(shipped_banks()[0])
    assert summary.added == len(fb.items) > 20


def test_dump_round_trips(repo: Repository, tmp_path: Path) -> None:
    svc.load_shipped_banks(repo, [TINY])
    out = svc.bank_to_files(repo, "tiny", tmp_path / "out")
    back = load_bank(out)
    orig = load_bank(TINY)
    assert back.meta.name == "tiny" and back.meta.title == orig.meta.title
    assert {i.id: i.model_copy(update={"version": 1}) for i in back.items} == {
        i.id: i for i in orig.items}


def test_import_into_creates_a_private_bank(repo: Repository) -> None:
    items = load_bank(TINY).items
    first = svc.import_into("imported", list(items), repo=repo)
    assert first.added == len(items)
    bank = repo.get_bank("imported", svc.system_user(repo).id)
    assert bank is not None and bank.visibility == "private"
    assert svc.import_into("imported", list(items), repo=repo).unchanged == len(items)
