"""Staged row files: what a forked row worker writes and a SQLite store copies in."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from quizgen.bank import service as svc
from quizgen.bank.staging import (
    STAGED_PAGE_SIZE,
    Batches,
    StagedRows,
    read_rows,
    write_rows,
)
from quizgen.domain.items import parse_item


def rows(n: int, start: int = 0) -> list[svc.NewItem]:
    return [svc.new_item(parse_item({
        "id": f"s{k:03d}", "type": "single_choice", "stem": f"Stem {k}: ü, ∑, \"quotes\"",
        "options": [{"text": "yes", "correct": True}, {"text": "no"}],
        "tags": [f"t{k % 3}", "all"] if k % 4 else [], "difficulty": None if k % 2 else 3,
    })) for k in range(start, start + n)]


def test_staged_rows_read_back_as_written(tmp_path: Path) -> None:
    batch = rows(9)
    path = tmp_path / "b.sqlite3"
    write_rows(path, batch)
    assert read_rows(path) == batch
    staged = StagedRows(path, [r.item_id for r in batch])
    assert len(staged) == 9 and list(staged) == batch and staged[3] == batch[3]
    assert list(staged[2:4]) == batch[2:4]
    with sqlite3.connect(path) as conn:  # the layout the store's INSERT … SELECT reads
        assert conn.execute("SELECT min(k), max(k), count(*) FROM rows").fetchone() == (0, 8, 9)
        assert conn.execute("SELECT count(*) FROM tags").fetchone() == (
            sum(len(r.tags) for r in batch),)
        # written in large pages: a batch is a few megabytes, written and read once
        assert conn.execute("PRAGMA page_size").fetchone() == (STAGED_PAGE_SIZE,)


def test_a_file_left_by_a_killed_writer_is_replaced(tmp_path: Path) -> None:
    path = tmp_path / "b.sqlite3"
    path.write_bytes(b"SQLite format 3\x00" + b"\x00" * 50)  # cut short
    write_rows(path, rows(3))
    assert read_rows(path) == rows(3)
    write_rows(path, rows(2, start=10))  # and a complete one too
    assert read_rows(path) == rows(2, start=10)


def test_rows_that_do_not_match_their_batch_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "b.sqlite3"
    write_rows(path, rows(3))
    with pytest.raises(RuntimeError, match="do not match"):
        list(StagedRows(path, ["s000", "s001", "other"]))


def test_batches_are_one_sequence(tmp_path: Path) -> None:
    path = tmp_path / "b.sqlite3"
    write_rows(path, rows(3, start=5))
    both = Batches([rows(5), [], StagedRows(path, [f"s{k:03d}" for k in range(5, 8)])])
    assert len(both) == 8 and len(both.parts) == 2
    assert list(both) == rows(8) and both[6] == rows(8)[6]
