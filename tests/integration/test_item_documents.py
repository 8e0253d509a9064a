"""``search_json`` gives the documents ``search`` + ``stored_item_json`` give, on every backend.

SQLite builds them inside the query (:data:`quizgen.bank.itemdoc.SQLITE_ITEM_JSON`); the
others render them in Python. Both must agree byte for byte on ordinary text and as JSON on
every text, including quotes, backslashes, control characters and non-ASCII.
"""

from __future__ import annotations

import json
from typing import Any

from sqlalchemy import select, update

from quizgen.bank import service as svc
from quizgen.bank.itemdoc import stored_item_json
from quizgen.bank.models import ItemRow
from quizgen.bank.repository import ItemQuery, Reader, Repository
from quizgen.bank.sql import SqlRepository
from tests.integration.test_storage_contract import make_item, setup_bank

NASTY = ['He said "x" \\ y', "line\nbreak\ttab\r\x7f\u2028\u0085", "é ∂ θ — 𝔼 $\\frac{1}{2}$",
         "</script><b>&amp;", "ends with a quote\""]


def _both(repo: Repository, query: ItemQuery) -> tuple[list[bytes], list[bytes]]:
    """Every page of the query, as (search_json documents, Python-rendered documents)."""
    fast: list[bytes] = []
    slow: list[bytes] = []
    cursor: str | None = None
    for _ in range(100):
        q = ItemQuery(**{**query.__dict__, "cursor": cursor})
        page, jpage = repo.search(q), repo.search_json(q)
        assert jpage.next_cursor == page.next_cursor
        fast += jpage.items
        slow += [stored_item_json(s) for s in page.items]
        cursor = page.next_cursor
        if cursor is None:
            return fast, slow
    raise AssertionError("pagination did not end")


def test_search_json_matches_python_rendering(repo: Repository) -> None:
    owner, bank = setup_bank(repo, "docs", visibility="public")
    items = [make_item(n) for n in range(12)]
    items += [make_item(100 + k, stem=text, explanation=text, tags=["t-all", "nasty"])
              for k, text in enumerate(NASTY)]
    repo.add_items(bank, [svc.new_item(i) for i in items], author_id=owner)
    changed = make_item(3, stem="edited once")
    repo.update_item(bank, "q0003", svc.new_item(changed), author_id=owner)  # version 2
    if isinstance(repo, SqlRepository):  # timestamps with no fraction
        with repo.engine.begin() as conn:
            value = conn.scalar(select(ItemRow.updated).where(ItemRow.item_id == "q0005"))
            conn.execute(update(ItemRow).where(ItemRow.item_id == "q0005")
                         .values(updated=value.replace(microsecond=0)))
            if repo.engine.dialect.name == "sqlite":  # as a driver may write it: no fraction
                conn.exec_driver_sql(
                    "UPDATE items SET updated = '2026-12-14 01:02:03' WHERE item_id = 'q0006'")
    user = repo.create_user("reader", "instructor").id
    queries: list[dict[str, Any]] = [
        {}, {"limit": 1}, {"limit": 5}, {"tags": ("t-all",), "limit": 4},
        {"tags": ("nasty",)}, {"topic": "classical-mechanics/particle"}, {"q": "quote"},
        {"bank_id": bank, "difficulty": 2}, {"tags": ("t-all", "t-mod1"), "limit": 2},
    ]
    for reader in (Reader(), Reader(user_id=user), Reader(admin=True)):
        for kw in queries:
            fast, slow = _both(repo, ItemQuery(reader=reader, **kw))
            assert [json.loads(b) for b in fast] == [json.loads(b) for b in slow], kw
            assert len(fast) > 0, kw
            plain = [(f, s) for f, s in zip(fast, slow, strict=True) if b"nasty" not in s]
            assert all(f == s for f, s in plain), kw  # ordinary text: the same bytes
    docs = [json.loads(b) for b in _both(repo, ItemQuery(reader=Reader(), limit=50))[0]]
    by_id = {d["id"]: d for d in docs}
    assert by_id["q0003"]["version"] == 2 and by_id["q0003"]["item"]["version"] == 2
    assert by_id["q0003"]["item"]["stem"] == "edited once"
    assert {by_id[f"q{100 + k:04d}"]["item"]["stem"] for k in range(len(NASTY))} == set(NASTY)
    if isinstance(repo, SqlRepository):
        assert "." not in by_id["q0005"]["updated"]
        if repo.engine.dialect.name == "sqlite":
            assert by_id["q0006"]["updated"] == "2026-12-14T01:02:03"


def test_topic_prefix_is_case_sensitive_everywhere(repo: Repository) -> None:
    owner, bank = setup_bank(repo, "case", visibility="public")
    repo.add_items(bank, [svc.new_item(make_item(1, topic="classical-mechanics/dalembert")),
                          svc.new_item(make_item(2, topic="Classical-Mechanics/dalembert"))],
                   author_id=owner)

    def ids(topic: str) -> set[str]:
        page = repo.search(ItemQuery(reader=Reader(), topic=topic))
        return {s.item_id for s in page.items}

    assert ids("classical-mechanics") == {"q0001"}
    assert ids("Classical-Mechanics") == {"q0002"}
    assert ids("classical-mechanics/dalembert") == {"q0001"}
    assert ids("classical-mechanics/dal") == set()  # by whole segments
