"""``POST /v1/papers`` with an inline roster: one paper per student, stored with the paper."""

from __future__ import annotations

import csv
import io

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
