"""A job's chunk keeps its copies' parts as one bundle in the file store; the join reads
bundles, and the one-file-per-part outputs of chunks run by an older worker, and writes the
bytes of a build that kept every part in a folder."""

from __future__ import annotations

import hashlib
import json
import os
import stat
from pathlib import Path

import pytest
from tests.golden.papers.paper_fixtures import BANK, ITEMS, FakeGenerator, FakeRegistry

from quizgen.errors import RenderError
from quizgen.exam.manifest import ExamCopy
from quizgen.filestore import FileStore
from quizgen.jobs.kinds.paper import StoredParts
from quizgen.papers.individual import (
    build_copies,
    build_individual,
    copy_ids,
    join_copies,
    part_names,
)
from quizgen.papers.parts import MAGIC, Bundle, bundle
from quizgen.papers.spec import PaperSpec

REG = FakeRegistry(FakeGenerator())


def _spec() -> PaperSpec:
    return PaperSpec.model_validate({
        "title": "Bundles", "seed": 11, "vary": "variants",
        "roster": [{"id": f"S{n}", "name": f"Student {n}"} for n in (4, 2, 9, 1, 6)],
        "sections": [{"title": "Objective", "bank": BANK, "count": len(ITEMS), "marks": 1},
                     {"title": "Problems", "generator": "fake.drop", "count": 2}],
    })


def test_a_bundle_gives_back_each_part_as_added() -> None:
    parts = [("a.pdf", b"%PDF-1.4 first"), ("b.json", '{"é":1}'.encode()), ("empty", b"")]
    data = bundle(parts)
    assert data.startswith(MAGIC)
    read = Bundle(data)
    assert read.names == ["a.pdf", "b.json", "empty"]
    assert [(n, read.read_part(n)) for n in read.names] == parts
    assert read.read_part("missing") is None


@pytest.mark.parametrize("damage", ["truncated", "longer", "magic", "index", "sizes"])
def test_a_damaged_bundle_is_refused(damage: str) -> None:
    data = bundle([("a", b"x" * 10), ("b", b"y" * 5)])
    head_end = data.index(b"]") + 1
    broken = {
        "truncated": data[:-1],
        "longer": data + b"z",
        "magic": b"quizgen-parts 9\n" + data[len(MAGIC):],
        "index": data[:head_end - 3] + b"!!!" + data[head_end:],
        "sizes": data.replace(b'["a",10]', b'["a",-1]'),
    }[damage]
    with pytest.raises(RenderError, match="damaged"):
        Bundle(broken)


def _store_chunks(tmp_path: Path, s: PaperSpec, chunks: list[list[str]],
                  bundled: list[bool]) -> tuple[FileStore, list[dict[str, object]]]:
    """Each chunk built as a job's chunk keeps it: one bundle, or (an older worker) one
    stored file per part, its record under the old name."""
    store = FileStore(tmp_path / "store")
    outputs: list[dict[str, object]] = []
    for k, (chunk, as_bundle) in enumerate(zip(chunks, bundled, strict=True)):
        got: list[tuple[str, bytes]] = []
        build_copies(s, chunk, tmp_path / f"scratch{k}", candidates={BANK: ITEMS},
                     generators=REG, sink=lambda name, data, got=got: got.append((name, data)))
        assert [n for n, _ in got] == [n for cid in chunk for n in part_names(cid)]
        if as_bundle:
            outputs.append({"bundle": store.put(bundle(got)), "names": [n for n, _ in got]})
            continue
        files = {}
        for name, data in got:
            if name.endswith(".line.json"):  # as an older build wrote the record
                name = name.removesuffix(".line.json") + ".json"
                data = ExamCopy.model_validate_json(data).model_dump_json().encode()
            files[name] = store.put(data)
        outputs.append({"parts": files})
    return store, outputs


def test_bundles_and_older_chunks_join_to_the_bytes_of_one_build(tmp_path: Path) -> None:
    s = _spec()
    one = tmp_path / "one"
    result = build_individual(s, one, candidates={BANK: ITEMS}, generators=REG)
    ids = copy_ids(s)
    store, outputs = _store_chunks(tmp_path, s, [ids[:2], ids[2:3], ids[3:]],
                                   [True, False, True])
    parts = StoredParts(store, outputs)
    joined = join_copies(s, parts, tmp_path / "joined")
    assert sorted(p.name for p in joined.files) == sorted(p.name for p in result.files)
    for p in result.files:
        assert p.read_bytes() == (tmp_path / "joined" / p.name).read_bytes(), p.name
    assert joined.used == result.used and joined.copies == len(ids)
    manifest = json.loads((tmp_path / "joined" / "manifest.json").read_text(encoding="utf-8"))
    assert [c["copy_id"] for c in manifest["copies"]] == ids


def test_a_damaged_bundle_fails_the_join_with_a_message(tmp_path: Path) -> None:
    s = _spec()
    ids = copy_ids(s)
    store, outputs = _store_chunks(tmp_path, s, [ids[:3], ids[3:]], [True, True])
    digest = str(outputs[1]["bundle"])
    path = store.location(digest)
    os.chmod(path, 0o644)
    path.write_bytes(path.read_bytes()[:-10])  # torn: its bytes no longer match its name
    with pytest.raises(Exception, match="damaged|no stored file"):
        join_copies(s, StoredParts(store, outputs), tmp_path / "joined")
    assert not (tmp_path / "joined" / "print.pdf").exists()


def test_a_record_part_that_is_not_a_manifest_line_is_refused(tmp_path: Path) -> None:
    s = _spec()
    ids = copy_ids(s)
    build_copies(s, ids, tmp_path / "parts", candidates={BANK: ITEMS}, generators=REG)
    line = tmp_path / "parts" / part_names(ids[2])[2]
    line.write_text(json.dumps(json.loads(line.read_text(encoding="utf-8")), indent=1),
                    encoding="utf-8")
    with pytest.raises(RenderError, match="manifest line"):
        join_copies(s, tmp_path / "parts", tmp_path / "out")
    line.write_text("{not json", encoding="utf-8")
    with pytest.raises(RenderError, match="manifest record"):
        join_copies(s, tmp_path / "parts", tmp_path / "out")


def test_stored_files_are_readable_by_everyone_whatever_the_umask(tmp_path: Path) -> None:
    store = FileStore(tmp_path / "store")
    old = os.umask(0o077)
    try:
        digest = store.put(b"some bytes")
        src = tmp_path / "src.bin"
        src.write_bytes(b"other bytes")
        moved = store.put_file(src)
    finally:
        os.umask(old)
    for d, data in ((digest, b"some bytes"), (moved, b"other bytes")):
        assert d == hashlib.sha256(data).hexdigest()
        assert store.get(d) == data
        assert stat.S_IMODE(store.location(d).stat().st_mode) == 0o644
    assert not src.exists()
    assert not [p for p in store.root.rglob(".part-*")]  # no temporary file left
