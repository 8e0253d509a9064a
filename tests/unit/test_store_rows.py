"""The rows every stored item is turned into are the same as their definitions give.

Content hashes are defined over ``json.dumps(sort_keys=True, separators=(",", ":"),
ensure_ascii=False)`` (quizgen.domain.identity); the search columns over NFKD, dropped
combining marks, lower case and letter/digit runs (quizgen.bank.fulltext). The store computes
both by faster routes; these tests recompute them from the definitions, independently.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import re
import struct
import tempfile
import typing
import unicodedata
from enum import Enum, StrEnum
from pathlib import Path
from typing import Any

import pydantic
import pytest

from quizgen.bank import service as svc
from quizgen.bank.files import load_bank, shipped_banks
from quizgen.bank.fulltext import search_fields, words
from quizgen.domain.identity import canonical_json, canonical_json_bytes, content_hash
from quizgen.domain.items import Item, item_to_json_dict, parse_item
from quizgen.domain.limits import MAX_INT, MAX_TEXT_CHARS, check_texts, text_problem
from quizgen.errors import ConflictError
from quizgen.generators.registry import generate_variants, list_generators


def reference_json(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def reference_words(text: str) -> list[str]:
    if not text.isascii():
        folded = unicodedata.normalize("NFKD", text)
        if folded != text:
            text = "".join(c for c in folded if not unicodedata.combining(c))
    return re.findall(r"[^\W_]+", text.lower())


def random_floats(n: int, seed: int) -> list[float]:
    rng = random.Random(seed)
    out = [1e-5, -1e-5, 1e-7, 0.0001, 0.00012, 1e15, 1e16, 1e22, 5e-324, -0.0, 0.1, 100.0,
           9999999999999998.0, 1.7976931348623157e308, float("nan"), float("inf"),
           float("-inf")]
    for e in range(-323, 308):
        out += [10.0 ** e, -1.5 * 10.0 ** e, 9.99 * 10.0 ** e]
    while len(out) < n:
        out.append(struct.unpack("d", struct.pack("Q", rng.getrandbits(64)))[0])
        out.append(round(rng.uniform(-1e3, 1e3), rng.randrange(8)))
    return out


def test_canonical_json_equals_its_definition_for_floats() -> None:
    for x in random_floats(60_000, 1):
        for data in ({"a": x}, [x, "q-5e0f", None], {"id": "q-1e05", "v": {"p": [x], "n": None}},
                     {"s": "a,1e5", "t": "x: 0.00001", "x": [1, x]},
                     {"E": "b,1E5", "n": [x, -x], "z": ":0E7"}):
            assert canonical_json_bytes(data) == reference_json(data).encode(), data


def test_canonical_json_equals_its_definition_for_every_character() -> None:
    chars = [chr(c) for c in range(0x110000) if not 0xD800 <= c <= 0xDFFF]
    for k in range(0, len(chars), 512):
        data = {"t": "".join(chars[k:k + 512]), "k": chars[k:k + 8]}
        assert canonical_json_bytes(data) == reference_json(data).encode()


class Colour(Enum):
    RED = "red"


class Level(StrEnum):
    HIGH = "high"


@pytest.mark.parametrize("data", [
    {"big": 2 ** 70}, {"neg": -(2 ** 64)}, {1: "int key"}, {"t": (1, 2.5)}, {"e": Level.HIGH},
    {"nested": [[[{"z": 1, "a": None, "m": True}]]]}, {"u": "é\u2028\x7f\x1f\"\\"},
])
def test_canonical_json_edge_values(data: Any) -> None:
    assert canonical_json_bytes(data) == reference_json(data).encode()
    assert canonical_json(data) == reference_json(data)


def test_canonical_json_refuses_what_json_refuses() -> None:
    with pytest.raises(TypeError):
        canonical_json({"c": Colour.RED, "s": {1, 2}})
    lone = {"s": "\ud800"}
    assert canonical_json(lone) == reference_json(lone)  # text, as before; bytes cannot hold it
    with pytest.raises(UnicodeEncodeError):
        canonical_json_bytes(lone)


def test_words_equal_their_definition() -> None:
    alphabet = [chr(c) for c in range(128)] + list(
        "éÉ\u0301\u0308\u0327θΣσςΑΩ–—’\u00a0\u2003\u3000\u0085ﬁ①㎏…İıẞßǅ\u212a\u2126Åñ中"
        "ǰ\u0345\ud800\U0001d400²½\u2160\u0903\u1100\uac00\u0f73ẛſ₁−√∂πω")
    rng = random.Random(3)
    for _ in range(60_000):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randrange(1, 25)))
        assert words(text) == reference_words(text), repr(text)
    for c in range(0x80, 0x110000, 7):
        ch = chr(c)
        for text in (f"a{ch}b", f"x {ch}Y.", f"é{ch}\u0301x", f"AΣ{ch}", f"\u0301{ch}"):
            assert words(text) == reference_words(text), hex(c)


def sample_items() -> list[Any]:
    items: list[Any] = []
    for folder in shipped_banks():
        items.extend(load_bank(folder).items)
    for gen in list_generators():
        for form in gen.forms:
            items.extend(generate_variants(gen.id, 7, 1, form))
    return items


def test_stored_rows_equal_their_definitions() -> None:
    """Every shipped item and generated variant: the stored JSON, content hash and search
    columns computed from the definitions."""
    items = sample_items()
    assert len(items) > 100 and any(i.variant for i in items) and any(i.figure for i in items)
    for item in items:
        row = svc.new_item(item)
        data = item_to_json_dict(item)
        for key in ("version", "created", "updated"):
            data.pop(key, None)
        assert json.loads(row.data) == data
        body = {k: v for k, v in data.items() if k != "id"}
        assert row.content_hash == hashlib.sha256(reference_json(body).encode()).hexdigest()
        assert row.content_hash == content_hash(data)
        main, more = search_fields(item)
        assert (row.search_main, row.search_more) == (main, more)
        assert main.split() == reference_words(" ".join(
            [item.stem, *[o.text for o in getattr(item, "options", [])]]
            + ([t for p in item.answer.pairs for t in (p.prompt, p.match)]
               if item.type == "matching" else [])))


def test_item_json_is_model_dump() -> None:
    for item in sample_items():
        expected = {"id": item.id, "type": item.type,
                    **item.model_dump(mode="json", exclude_defaults=True)}
        if item.figure is not None:
            expected["figure"] = item.figure.model_dump(mode="json")
        if item.variant is not None:
            expected["variant"] = item.variant.model_dump(mode="json")
        assert item_to_json_dict(item) == expected


def reference_check(data: dict[str, Any]) -> str | None:
    """What check_texts must report: text_problem of each top-level text and list entry,
    and of each param name and value (the definition, one text at a time)."""
    for key, value in data.items():
        texts = ([(key, value)] if isinstance(value, str) else
                 [(f"{key}[{i}]", e) for i, e in enumerate(value) if isinstance(e, str)]
                 if isinstance(value, list) else [])
        for where, text in texts:
            why = text_problem(text)
            if why:
                return f"{where} {why}"
        if key == "params" and isinstance(value, dict):
            for name, entry in value.items():
                for text in (name, entry):
                    why = text_problem(text) if isinstance(text, str) else None
                    if isinstance(text, int) and abs(text) > MAX_INT:
                        why = "is an integer too large to store"
                    if why:
                        return f"params[{repr(name)[:40]}] {why}"
    return None


def test_check_texts_reports_what_text_problem_finds() -> None:
    rng = random.Random(5)
    alphabet = [chr(c) for c in range(128)] + list("\\\\bfu0é\ud800\udfff\ufffe\uffff\ufffd中😀")

    def text() -> str:
        return "".join(rng.choice(alphabet) for _ in range(rng.randrange(7)))

    def value(depth: int = 0) -> Any:
        r = rng.random()
        if r < 0.45:
            return text()
        if r < 0.65:
            return [text(), 3, text()]
        if r < 0.8 and depth < 2:
            return {text(): value(depth + 1) for _ in range(rng.randrange(3))}
        return rng.choice([2 ** 70, -5, 1.5, True, None, float("nan")])

    cases: list[dict[str, Any]] = [
        {"a": "x" * MAX_TEXT_CHARS}, {"a": "x" * (MAX_TEXT_CHARS + 1)},
        {"a": "\\" * MAX_TEXT_CHARS}, {"a": ["é" * (MAX_TEXT_CHARS + 1)]},
        {"a": "x" * (MAX_TEXT_CHARS // 2), "b": "y" * (MAX_TEXT_CHARS // 2 + 5)},
        {"a": "\\beta \\frac"}, {"a": "\\\\\x08"}, {"a": "ok", "n": {"deep": "\x01"}},
    ]
    for _ in range(60_000):
        data = {f"k{k}": value() for k in range(rng.randrange(4))}
        if rng.random() < 0.1:
            data["params"] = {text(): rng.choice([text(), 2 ** 70, -(2 ** 64), 5, 1.5])}
        cases.append(data)
    for data in cases:
        try:
            check_texts(data)
            found = None
        except ValueError as exc:
            found = str(exc)
        assert found == reference_check(data), repr(data)[:200]


def serial_rows(items: list[Any]) -> list[Any]:
    """The rows' definition: :func:`new_item` of each item in turn, and the first refused
    item or repeated id, in item order, raising."""
    rows, seen = [], set()
    for item in items:
        row = svc.new_item(item)
        if row.item_id in seen:
            raise ConflictError(f"duplicate item id {row.item_id!r}")
        seen.add(row.item_id)
        rows.append(row)
    return rows


@pytest.fixture
def from_workers(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Rows prepared by forked workers even for a few items, in batches of 7; the list
    counts the batches a worker handed over. Forking is allowed although the test process
    may run other threads (a browser driver's, left by earlier tests in the same worker)."""
    from quizgen import forkmap

    monkeypatch.setattr(forkmap, "can_fork", lambda: True)
    monkeypatch.setattr(svc, "PARALLEL_AFTER", 1)
    monkeypatch.setattr(svc, "ROWS_PER_BATCH", 7)
    monkeypatch.setattr(svc, "STAGED_ROWS_PER_BATCH", 7)
    handed: list[int] = []
    for name in ("_decode_rows", "_decode_staged"):
        decode = getattr(svc, name)

        def counted(data: bytes, decode: Any = decode) -> Any:
            handed.append(len(data))
            return decode(data)

        monkeypatch.setattr(svc, name, counted)
    return handed


def test_rows_from_workers_are_the_serial_rows(from_workers: list[int]) -> None:
    items = sample_items()
    items = list({i.id: i for i in items}.values())  # distinct ids
    expected = [svc.new_item(i) for i in items]
    batches = list(svc.prepared_batches(iter(items)))
    assert [len(b) for b in batches[:-1]] == [7] * (len(batches) - 1)
    assert len(from_workers) == len(batches)  # every batch came from a worker
    assert [row for b in batches for row in b] == expected
    assert svc.prepare_rows(items) == expected
    assert all(type(row) is type(expected[0]) for row in svc.prepare_rows(items))


def outcome(fn: Any, items: list[Any]) -> tuple[str, str] | list[Any]:
    try:
        return fn(items)  # type: ignore[no-any-return]
    except Exception as exc:  # noqa: BLE001 - compared below
        return type(exc).__name__, str(exc)


@pytest.mark.parametrize("invalid, repeated", [
    ((40,), ()), ((), ((3, 30),)), ((41,), ((2, 20),)), ((10,), ((5, 30),)),
    ((35,), ()), ((34,), ()), ((0,), ()), ((), ((13, 14),)), ((), ((50, 6),)),
])
def test_workers_report_the_serial_errors(from_workers: list[int], invalid: tuple[int, ...],
                                          repeated: tuple[tuple[int, int], ...]) -> None:
    """An item that cannot be stored and a repeated id: the same error, of the first one in
    item order, as the serial loop (whatever batch, or worker, it falls in)."""
    items = list({i.id: i for i in sample_items()}.values())[:60]
    for k in invalid:
        items[k] = items[k].model_copy(update={"topic": "x" * (svc.MAX_TOPIC + 1)})
    for source, at in repeated:
        items[at] = items[at].model_copy(update={"stem": "another stem", "id": items[source].id})
    expected = outcome(serial_rows, items)
    assert isinstance(expected, tuple)
    assert expected[0] in ("ValidationError", "ConflictError")
    assert outcome(svc.prepare_rows, items) == expected
    assert outcome(lambda i: list(svc.prepared_batches(i)), items) == expected
    assert from_workers  # batches came from workers
    from_workers.clear()
    with tempfile.TemporaryDirectory() as folder:  # batches left as files
        assert outcome(lambda i: list(svc.prepared_batches(i, stage=Path(folder))),
                       items) == expected
    assert from_workers


def test_a_bulk_load_from_staged_files_equals_one_from_values(
        from_workers: list[int], tmp_path: Path) -> None:
    """``add_new_items`` on SQLite: the workers leave their batches as files beside the
    database, which SQLite copies in; the stored items, versions, tags and text index equal
    a load of the same rows as values, and the files are gone afterwards."""
    from quizgen.bank.repository import ItemQuery, Reader
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade

    items = list({i.id: i for i in sample_items()}.values())
    url = f"sqlite:///{tmp_path / 'rows.sqlite3'}"
    upgrade(url)
    repo = SqlRepository.from_url(url)
    try:
        owner = svc.system_user(repo)
        staged = repo.create_bank("staged", "Staged", owner.id)
        values = repo.create_bank("values", "Values", owner.id)
        assert svc.add_new_items(repo, staged.id, items, owner.id) == len(items)
        assert len(from_workers) == -(-len(items) // 7)  # every batch came as a file
        assert repo.add_items(values.id, [svc.new_item(i) for i in items],
                              author_id=owner.id) == len(items)
        assert repo.wait_for_search_index(timeout=30)

        def stored(bank: int) -> list[tuple[str, str, str]]:
            return [(s.item_id, s.data, s.content_hash) for s in repo.bank_items(bank)]

        assert stored(staged.id) == stored(values.id)
        assert [x[0] for x in stored(staged.id)] == [i.id for i in items]
        admin = Reader(admin=True)
        for query in ({"tags": (items[3].tags[0],)} if items[3].tags else {},
                      {"q": "mass"}, {"topic": items[0].topic}):
            pages = [[s.item_id for s in repo.search(
                ItemQuery(reader=admin, bank_id=b, limit=500, **query)).items]  # type: ignore[arg-type]
                for b in (staged.id, values.id)]
            assert pages[0] == pages[1] and pages[0]
        assert sorted(p.name for p in tmp_path.iterdir()
                      if not p.name.startswith("rows.sqlite3")) == []
    finally:
        repo.engine.dispose()


def test_few_rows_are_prepared_here(monkeypatch: pytest.MonkeyPatch) -> None:
    forks: list[int] = []
    monkeypatch.setattr(os, "fork", lambda: forks.append(1) or 0)
    items = list({i.id: i for i in sample_items()}.values())[:svc.PARALLEL_AFTER - 1]
    assert svc.prepare_rows(items) == [svc.new_item(i) for i in items]
    assert forks == []


def test_imports_from_staged_files(from_workers: list[int], tmp_path: Path,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """``import_into`` a new bank and ``sync_items`` into one that holds some of the items
    (one changed, one unchanged), with the rows left as files by forked workers: the bank
    holds what a load of the same rows as values holds, and the summary counts each kind."""
    from quizgen.bank.memory import MemoryRepository
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade

    copied: list[int] = []  # staged files SQLite copied in
    copy = SqlRepository._insert_staged

    def spy(self: Any, conn: Any, bank_id: int, staged: Any, *args: Any) -> Any:
        done = copy(self, conn, bank_id, staged, *args)
        copied.append(len(staged) if done is not None else 0)
        return done

    monkeypatch.setattr(SqlRepository, "_insert_staged", spy)
    items = list({i.id: i for i in sample_items()}.values())
    changed = items[5].model_copy(update={"stem": "An edited stem, stored as version 2"})
    url = f"sqlite:///{tmp_path / 'imports.sqlite3'}"
    upgrade(url)
    repos: list[Any] = [SqlRepository.from_url(url), MemoryRepository()]
    try:
        contents = []
        for repo in repos:
            first = svc.import_into("fresh", items, repo=repo)
            assert (first.added, first.changed, first.unchanged) == (len(items), 0, 0)
            owner = svc.system_user(repo)
            bank = repo.create_bank("partly", "Partly", owner.id)
            svc.sync_items(repo, bank, [items[4], items[5]], owner.id)
            again = svc.sync_items(repo, bank, [*items[:5], changed, *items[6:]], owner.id)
            assert (again.added, again.changed, again.unchanged) == (len(items) - 2, 1, 1)
            contents.append([[(s.item_id, s.data, s.content_hash, s.version)
                              for s in repo.bank_items(b.id)]
                             for b in (repo.get_bank("fresh", owner.id), bank)])
        assert from_workers  # batches came from workers
        # SQLite copied in every staged row it was given: the new bank's, and the files
        # of the second sync that held no stored id.
        assert len(items) < sum(copied) < 2 * len(items) and all(copied)
        assert contents[0] == contents[1]
        fresh, partly = contents[0]
        assert [x[0] for x in fresh] == [i.id for i in items]
        assert {x[0]: x[3] for x in partly}[items[5].id] == 2
        assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".quizgen-rows")] == []
    finally:
        repos[0].engine.dispose()


def _models_within(tp: Any, seen: set[type]) -> None:
    if isinstance(tp, type) and issubclass(tp, pydantic.BaseModel):
        if tp in seen:
            return
        seen.add(tp)
        for field in tp.model_fields.values():
            _models_within(field.annotation, seen)
    for arg in typing.get_args(tp):
        _models_within(arg, seen)


def test_every_model_in_an_item_refuses_nan() -> None:
    """new_item hashes a validated item without reading its JSON back for NaN
    (identity.item_body_hash): that holds only while every model an item holds refuses it."""
    seen: set[type] = set()
    _models_within(Item, seen)
    assert len(seen) > 10
    for model in seen:
        assert model.model_config.get("allow_inf_nan") is False, model

    def item(width: float, x: float) -> dict[str, Any]:
        return {"id": "n", "type": "numeric", "stem": "x", "answer": {"value": 1.0},
                "figure": {"width": 10, "height": 10, "elements": [
                    {"kind": "line", "start": [0, 0], "end": [x, 1], "width": width}]}}

    parse_item(item(1.0, 2.0))
    for width, x in ((float("nan"), 2.0), (1.0, float("nan")), (float("inf"), 2.0)):
        with pytest.raises(pydantic.ValidationError, match="finite"):
            parse_item(item(width, x))
