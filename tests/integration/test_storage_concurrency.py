"""20 concurrent writers × 50 writes each: no errors, no lost rows (SQLite and PostgreSQL).

On SQLite this holds because writes start with ``BEGIN IMMEDIATE`` and wait on the busy
timeout; a deferred BEGIN would fail with "database is locked" when two read-then-write
transactions upgrade their locks at once.
"""

from __future__ import annotations

import threading

from quizgen.bank import service as svc
from quizgen.bank.repository import ItemQuery, Reader
from quizgen.bank.sql import SqlRepository
from quizgen.domain.items import parse_item

WRITERS = 20
WRITES = 50


def test_concurrent_writers_lose_nothing(sql_repo: SqlRepository) -> None:
    owner = sql_repo.create_user("writer", "instructor")
    bank = sql_repo.create_bank("busy", "Busy", owner.id)
    errors: list[BaseException] = []
    start = threading.Barrier(WRITERS)

    def writer(w: int) -> None:
        try:
            start.wait()
            for k in range(WRITES):
                item = parse_item({"id": f"w{w:02d}-{k:03d}", "type": "numeric",
                                   "stem": f"writer {w} write {k}", "answer": {"value": k},
                                   "tags": [f"w{w}"]})
                sql_repo.put_item(bank.id, svc.new_item(item), author_id=owner.id)
                if k % 10 == 0:  # read-then-write: the pattern that deadlocks deferred BEGIN
                    cur = sql_repo.get_item(bank.id, f"w{w:02d}-{k:03d}")
                    assert cur is not None
                    edited = parse_item({**item.model_dump(mode="json"), "stem": "edited"})
                    sql_repo.update_item(bank.id, cur.item_id, svc.new_item(edited),
                                         author_id=owner.id, expected_version=1)
        except BaseException as exc:  # collected and asserted below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(w,)) for w in range(WRITERS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert errors == []
    assert sql_repo.count_items(bank.id) == WRITERS * WRITES
    got = 0
    cursor = None
    while True:
        page = sql_repo.search(ItemQuery(reader=Reader(admin=True), bank_id=bank.id, limit=200,
                                         cursor=cursor))
        got += len(page.items)
        cursor = page.next_cursor
        if cursor is None:
            break
    assert got == WRITERS * WRITES
    edited = sql_repo.versions(bank.id, "w07-010")
    assert [v.version for v in edited] == [1, 2]
    assert len(sql_repo.search(ItemQuery(reader=Reader(admin=True), tags=("w3",),
                                         limit=200)).items) == WRITES
