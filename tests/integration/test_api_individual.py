"""``POST /v1/papers`` with an inline roster: one paper per student, stored with the paper."""

from __future__ import annotations

import csv
import hashlib
import io
import json

from pypdf import PdfReader

from quizgen.exam.manifest import ExamManifest
from tests.integration.conftest import Api

ROSTER = [{"id": "R-1", "name": "Rosa Parks"}, {"id": "R-2", "name": "Ravi Shankar",
                                                "extra": {"group": "B"}},
          {"id": "R-3", "name": "Rin Tohsaka"}]


def test_a_roster_inline_builds_one_paper_per_student(api: Api) -> None:
    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec.update(sets=1, roster=ROSTER, answer_sheets="separate")
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 201, r.text
    paper = r.json()
    assert paper["copies"] == 3 and paper["sets"] == []
    assert {"print.pdf", "sheets.pdf", "students.csv", "manifest.json"} <= set(paper["files"])
    manifest = ExamManifest.model_validate(paper["manifest"])
    assert [cp.student_id for cp in manifest.copies] == ["R-1", "R-2", "R-3"]
    rows = list(csv.DictReader(io.StringIO(
        c.get(f"/v1/papers/{paper['id']}/files/students.csv", headers=alice).text)))
    assert [(row["student_id"], row["copy_id"], row["group"]) for row in rows] == [
        (cp.student_id, cp.copy_id, "B" if cp.student_id == "R-2" else "")
        for cp in manifest.copies]
    pdf = c.get(f"/v1/papers/{paper['id']}/files/print.pdf", headers=alice)
    pages = PdfReader(io.BytesIO(pdf.content)).pages
    assert len(pages) == sum(int(row["pages"]) for row in rows)
    assert "Rosa Parks" in (pages[0].extract_text() or "")
    # another owner sees nothing of it
    assert c.get(f"/v1/papers/{paper['id']}", headers=api.h("vic")).status_code == 404
    assert c.get(f"/v1/papers/{paper['id']}/files/print.pdf",
                 headers=api.h("vic")).status_code == 404


def test_the_api_takes_the_roster_inline_not_as_a_path(api: Api) -> None:
    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec.update(sets=1, roster="/etc/passwd")
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 422 and "inline" in r.text
    assert "root:" not in r.text
    spec.update(roster=None, copies=2, sets=3)
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 422 and "not lettered sets" in r.text


def test_a_class_is_stored_once_in_the_file_store_and_served_from_there(api: Api) -> None:
    """The built files live in the file store only: the paper's rows name their digests
    and hold no bytes, and the class's manifest is not copied into the paper's record."""
    from sqlalchemy import select

    from quizgen.bank.models import Document, DocumentFile
    from quizgen.filestore import file_store

    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec.update(sets=1, roster=ROSTER)
    r = c.post("/v1/papers", json=spec, headers=alice)
    assert r.status_code == 201, r.text
    paper = r.json()
    assert [cp["student_id"] for cp in paper["manifest"]["copies"]] == ["R-1", "R-2", "R-3"]
    with api.repo.engine.connect() as conn:
        rows = conn.execute(select(DocumentFile.name, DocumentFile.content, DocumentFile.digest)
                            .where(DocumentFile.doc_id == paper["id"])).all()
        body = json.loads(conn.execute(select(Document.body)
                                       .where(Document.id == paper["id"])).scalar_one())
    assert sorted(name for name, _, _ in rows) == sorted(paper["files"])
    assert "manifest" not in body and body["copies"] == 3
    store = file_store(api.settings)
    for name, content, digest in rows:
        assert content == b"" and digest is not None
        served = c.get(f"/v1/papers/{paper['id']}/files/{name}", headers=alice)
        assert served.status_code == 200
        assert hashlib.sha256(served.content).hexdigest() == digest
        assert store.get(digest) == served.content
    served = c.get(f"/v1/papers/{paper['id']}/files/manifest.json", headers=alice).json()
    assert served == paper["manifest"]


def test_a_paper_stored_with_its_bytes_and_manifest_in_the_record_is_still_served(
        api: Api) -> None:
    """Papers built before the file store held their files: bytes in the rows, the
    manifest in the record; the API and the marking read them as before."""
    from quizgen.bank.repository import FileRec

    c, alice = api.client, api.h("alice")
    spec = c.get("/v1/papers/example", headers=alice).json()
    spec.update(sets=1, roster=ROSTER[:2])
    built = c.post("/v1/papers", json=spec, headers=alice).json()
    files = {n: c.get(f"/v1/papers/{built['id']}/files/{n}", headers=alice).content
             for n in built["files"]}
    owner = api.repo.user_by_name("alice")
    assert owner is not None
    old = api.repo.add_doc("paper", owner.id, "", {
        "title": built["title"], "sets": [], "questions": built["questions"], "copies": 2,
        "manifest": built["manifest"], "job": "", "spec": spec,
    }, files=[FileRec(n, "application/octet-stream", data) for n, data in files.items()])
    got = c.get(f"/v1/papers/{old.id}", headers=alice).json()
    assert got["manifest"] == built["manifest"] and got["copies"] == 2
    for n, data in files.items():
        assert c.get(f"/v1/papers/{old.id}/files/{n}", headers=alice).content == data
    marks = c.get(f"/v1/papers/{old.id}/results", headers=alice)
    assert marks.status_code == 200, marks.text
    assert [row["copy_id"] for row in marks.json()["results"]] == [
        cp["copy_id"] for cp in built["manifest"]["copies"]]
