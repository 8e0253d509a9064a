"""The content-addressed file store: bytes and whole files in, verified bytes out."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

from quizgen.errors import NotFoundError
from quizgen.filestore import FileStore


def test_a_file_is_moved_in_under_the_sha256_of_its_bytes(tmp_path: Path) -> None:
    store = FileStore(tmp_path / "store")
    data = os.urandom(3 << 20)  # several read blocks
    src = tmp_path / "print.pdf"
    src.write_bytes(data)
    digest = store.put_file(src)
    assert digest == hashlib.sha256(data).hexdigest()
    assert not src.exists()
    assert store.get(digest) == data
    kept = store.path(digest)
    assert kept == tmp_path / "store" / digest[:2] / digest[2:4] / digest
    assert kept.stat().st_mode & 0o777 == 0o644
    assert [p.name for p in kept.parent.iterdir()] == [digest]  # no temporary file left


def test_the_same_bytes_twice_leave_one_copy(tmp_path: Path) -> None:
    store = FileStore(tmp_path / "store")
    digest = store.put(b"same bytes")
    src = tmp_path / "again"
    src.write_bytes(b"same bytes")
    assert store.put_file(src) == digest
    assert not src.exists()
    assert len([p for p in (tmp_path / "store").rglob("*") if p.is_file()]) == 1


def test_a_torn_copy_in_the_store_is_replaced_by_the_whole_file(tmp_path: Path) -> None:
    store = FileStore(tmp_path / "store")
    data = b"whole file " * 1000
    digest = store.put(data)
    store.path(digest).write_bytes(data[:100])  # a crash left half of it
    with pytest.raises(NotFoundError):
        store.get(digest)
    src = tmp_path / "again"
    src.write_bytes(data)
    assert store.put_file(src) == digest
    assert store.get(digest) == data


def test_a_file_on_another_file_system_is_copied(tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    store = FileStore(tmp_path / "store")
    src = tmp_path / "out.csv"
    src.write_bytes(b"a,b\n1,2\n")
    real_replace = os.replace

    def cross_device(a: str | Path, b: str | Path) -> None:
        if Path(a) == src:
            raise OSError(18, "Invalid cross-device link")
        real_replace(a, b)

    monkeypatch.setattr(os, "replace", cross_device)
    digest = store.put_file(src)
    assert store.get(digest) == b"a,b\n1,2\n" and not src.exists()
