"""Marking: every response to every question of a real paper against the item model's own rules.

Expected marks are worked out here from the printed items (``Question.item``: correct flags,
fractions, tolerance, matching pairs) with exact fractions, never from the manifest that
marking reads; the numeric probes are the ones the QTI exports are checked with.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
from decimal import Decimal, localcontext
from fractions import Fraction
from pathlib import Path

import pytest
from tests.exam_support import manifest_from_paper, mixed_paper
from tests.qti_scoring import numeric_probes
from typer.testing import CliRunner

from quizgen.assemble import LETTERS, Paper, Question
from quizgen.cli import app
from quizgen.domain import (
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.errors import ValidationError
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.marking import KeyFix, mark
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet


@pytest.fixture(scope="module")
def paper() -> Paper:
    return mixed_paper(sets=3)


@pytest.fixture(scope="module")
def manifest(paper: Paper) -> ExamManifest:
    return manifest_from_paper(paper, students=3)


def F(x: float) -> Fraction:  # noqa: N802 - reads like the maths
    return Fraction(Decimal(repr(x)))


def cases(q: Question) -> list[tuple[QuestionResponse, Fraction]]:
    """(response, expected marks) for every answer a student can give to ``q``."""
    item, m, pen = q.item, F(q.marks), F(q.negative_marks)
    n = q.number
    out: list[tuple[QuestionResponse, Fraction]] = []
    if isinstance(item, SingleChoiceItem):
        for k, o in enumerate(item.options):
            want = m if o.correct else m * F(o.fraction) / 100 if o.fraction else -pen
            out.append((QuestionResponse(number=n, status="read", labels=(LETTERS[k],)), want))
    elif isinstance(item, TrueFalseItem):
        for k, value in enumerate((True, False)):
            want = m if value == item.answer.value else -pen
            out.append((QuestionResponse(number=n, status="read", labels=("AB"[k],)), want))
    elif isinstance(item, MultipleChoiceItem):
        fr = [F(f) / 100 for f in item.fractions()]
        for r in range(1, len(item.options) + 1):
            for pick in itertools.combinations(range(len(item.options)), r):
                want = min(m, max(-pen, sum((m * fr[k] for k in pick), Fraction(0))))
                labels = tuple(LETTERS[k].upper() for k in pick)
                out.append((QuestionResponse(number=n, status="read", labels=labels), want))
    elif isinstance(item, NumericItem):
        for text, ok in numeric_probes(item.answer):
            out.append((QuestionResponse(number=n, status="read", value=text),
                        m if ok else -pen))
    elif isinstance(item, MatchingItem):
        pairs = [p.split("-") for p in q.key.split(", ")]
        right = [b.upper() for _, b in pairs]
        letters = [LETTERS[k].upper() for k in range(len(q.match_order))]
        for wrong_rows in range(len(right) + 1):
            rows = [next(x for x in letters if x != r) if k < wrong_rows else r
                    for k, r in enumerate(right)]
            out.append((QuestionResponse(number=n, status="read", rows=tuple(rows)),
                        m * (len(right) - wrong_rows) / len(right)))
    else:  # hand-marked: every score the marker can give
        for s in range(int(q.marks) + 1):
            out.append((QuestionResponse(number=n, status="read", score=float(s)), Fraction(s)))
    return out


def test_every_response_to_every_question_scores_as_the_item_defines(
        paper: Paper, manifest: ExamManifest) -> None:
    checked = 0
    kinds: set[str] = set()
    for c, copy in enumerate(manifest.copies):
        pset = paper.sets[c % len(paper.sets)]
        for q, cq in zip(pset.questions, copy.questions, strict=True):
            kinds.add(cq.kind)
            for response, want in cases(q):
                rs = ResponseSet(paper_id=manifest.paper_id, copies=(
                    CopyResponses(copy_id=copy.copy_id, questions=(response,)),))
                got = mark(manifest, rs).results[c].questions[q.number - 1]
                assert got.status in ("marked", "blank"), (q.source.id, response, got)
                assert Fraction(Decimal(repr(got.marks))) == want, (q.source.id, response, got)
                checked += 1
    assert kinds == {"single", "multiple", "numeric", "matching", "hand"}
    assert checked > 300


def test_totals_and_blank_rows(manifest: ExamManifest) -> None:
    copy = manifest.copies[0]
    qs = copy.questions
    responses = []
    want = Fraction(0)
    for q in qs:
        if q.kind in ("single", "multiple"):
            best = max(q.options, key=lambda o: o.fraction)
            responses.append(QuestionResponse(number=q.number, status="read",
                                              labels=(best.label,)))
            want += F(q.marks) * F(best.fraction) / 100
        else:
            responses.append(QuestionResponse(number=q.number, status="blank"))
    rs = ResponseSet(paper_id="P-TEST", copies=(CopyResponses(copy_id=copy.copy_id,
                                                              questions=tuple(responses)),))
    result = mark(manifest, rs).results[0]
    assert result.status == "complete"
    assert F(result.total) == want
    assert F(result.max_total) == sum((F(q.marks) for q in qs), Fraction(0))
    blank = [m for m in result.questions if m.status == "blank"]
    assert blank and all(m.marks == 0 for m in blank)  # a blank row loses nothing
    others = mark(manifest, rs).results[1:]
    assert [r.status for r in others] == ["absent", "absent"]


def test_review_missing_and_unreadable_answers_are_reported_not_marked(
        manifest: ExamManifest) -> None:
    copy = manifest.copies[0]
    single = next(q for q in copy.questions if q.kind == "single" and len(q.options) == 4)
    numeric = next(q for q in copy.questions if q.kind == "numeric")
    hand = next(q for q in copy.questions if q.kind == "hand")
    rs = ResponseSet(paper_id="P-TEST", copies=(CopyResponses(copy_id=copy.copy_id, questions=(
        QuestionResponse(number=single.number, status="read", labels=("A", "C")),
        QuestionResponse(number=numeric.number, status="read", value="12,5"),
        QuestionResponse(number=hand.number, status="read", score=hand.marks + 1),
        QuestionResponse(number=1, status="review", reason="light mark in row 1"),
        QuestionResponse(number=99, status="read", labels=("A",)),
    )),))
    report = mark(manifest, rs)
    result = report.results[0]
    assert result.status == "provisional"
    pending = {p.number: p.reason for p in report.pending}
    assert pending[single.number] == "2 marks in a single-answer row"
    assert "not a decimal" in pending[numeric.number]
    assert "outside" in pending[hand.number]
    assert pending[1] == "light mark in row 1"
    # every question with no response at all is listed too
    answered = {single.number, numeric.number, hand.number, 1}
    assert set(pending) == answered | {q.number for q in copy.questions} - answered
    assert result.total == 0
    assert any("does not print" in p for p in report.problems)
    # settled by the instructor as two marks: a wrong answer, with the penalty
    rs2 = ResponseSet(paper_id="P-TEST", copies=(CopyResponses(copy_id=copy.copy_id, questions=(
        QuestionResponse(number=single.number, status="settled", labels=("A", "C")),)),))
    got = mark(manifest, rs2).results[0].questions[single.number - 1]
    assert got.status == "marked" and got.marks == -single.penalty


def test_numeric_bounds_are_exact_decimals(manifest: ExamManifest) -> None:
    copy = manifest.copies[0]
    q = next(q for q in copy.questions if q.kind == "numeric")
    assert q.numeric is not None
    with localcontext() as ctx:
        ctx.prec = 80
        below = str(Decimal(q.numeric.lower) - Decimal("1e-30"))
        above = str(Decimal(q.numeric.upper) + Decimal("1e-30"))
    for value, ok in ((q.numeric.lower, True), (q.numeric.upper, True),
                      (below, False), (above, False),
                      ("\u2212" + q.numeric.value, float(q.numeric.value) == 0)):
        rs = ResponseSet(paper_id="P-TEST", copies=(CopyResponses(
            copy_id=copy.copy_id,
            questions=(QuestionResponse(number=q.number, status="read", value=value),)),))
        got = mark(manifest, rs).results[0].questions[q.number - 1]
        assert (got.marks == q.marks) is ok, value


def _answers_with(manifest: ExamManifest, item: str, option_id: str) -> ResponseSet:
    copies = []
    for copy in manifest.copies:
        q = next(q for q in copy.questions if q.item_id == item)
        label = next(o.label for o in q.options if o.option_id == option_id)
        copies.append(CopyResponses(copy_id=copy.copy_id, questions=(
            QuestionResponse(number=q.number, status="read", labels=(label,)),)))
    return ResponseSet(paper_id="P-TEST", copies=tuple(copies))


def test_key_fix_remarks_every_copy_by_option_not_letter(manifest: ExamManifest) -> None:
    q0 = next(q for q in manifest.copies[0].questions if q.kind == "single"
              and len(q.options) == 4 and q.generator is None)
    wrong = next(o for o in q0.options if o.fraction == 0)
    rs = _answers_with(manifest, q0.item_id, wrong.option_id)
    before = mark(manifest, rs)
    assert all(r.questions[_num(manifest, i, q0.item_id)].marks == -q0.penalty
               for i, r in enumerate(before.results))
    fix = KeyFix(item=q0.item_id, key=[wrong.option_id])
    after = mark(manifest, rs, [fix])
    assert all(r.questions[_num(manifest, i, q0.item_id)].marks == q0.marks
               for i, r in enumerate(after.results))
    accept = mark(manifest, rs, [KeyFix(item=q0.item_id, accept=[wrong.option_id])])
    assert all(r.questions[_num(manifest, i, q0.item_id)].marks == q0.marks
               for i, r in enumerate(accept.results))
    void = mark(manifest, ResponseSet(paper_id="P-TEST", copies=()),
                [KeyFix(item=q0.item_id, drop=True)])
    assert all(r.max_total == before.results[i].max_total - q0.marks
               for i, r in enumerate(void.results))
    with pytest.raises(ValidationError, match="no option"):
        mark(manifest, rs, [KeyFix(item=q0.item_id, key=["99"])])
    unused = mark(manifest, rs, [KeyFix(item="no-such-item", void=True)])
    assert any("matches no question" in p for p in unused.problems)


def _num(manifest: ExamManifest, copy_index: int, item: str) -> int:
    return next(k for k, q in enumerate(manifest.copies[copy_index].questions)
                if q.item_id == item)


def _read_csv(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))


def test_cli_mark_writes_results_gradebooks_and_feedback(tmp_path: Path,
                                                          manifest: ExamManifest) -> None:
    from pypdf import PdfReader

    copies = []
    for k, copy in enumerate(manifest.copies[:2]):
        qs = []
        for q in copy.questions:
            if q.kind in ("single", "multiple"):
                qs.append(QuestionResponse(number=q.number, status="read",
                                           labels=(q.options[k % len(q.options)].label,)))
            elif q.kind == "hand":
                qs.append(QuestionResponse(number=q.number, status="read", score=2))
            elif q.kind == "numeric":
                assert q.numeric is not None
                qs.append(QuestionResponse(number=q.number, status="read",
                                           value=q.numeric.value))
            else:
                qs.append(QuestionResponse(number=q.number, status="review",
                                           reason="two marks in row 2") if k else
                          QuestionResponse(number=q.number, status="blank"))
        copies.append(CopyResponses(copy_id=copy.copy_id, questions=tuple(qs)))
    rs = ResponseSet(paper_id="P-TEST", copies=tuple(copies))
    (tmp_path / "manifest.json").write_text(manifest.model_dump_json(), encoding="utf-8")
    (tmp_path / "responses.json").write_text(rs.model_dump_json(), encoding="utf-8")
    out = tmp_path / "marks"
    res = CliRunner().invoke(app, ["mark", str(tmp_path / "responses.json"), "--paper",
                                   str(tmp_path / "manifest.json"), "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert (data["complete"], data["provisional"], data["absent"]) == (1, 1, 1)
    assert "not marked: two marks in row 2" in res.stderr
    results = _read_csv(out / "results.csv")
    responses = _read_csv(out / "responses.csv")
    for row in results[:2]:  # the total is the sum of the long-form marks
        mine = [Fraction(r["marks"]) for r in responses if r["copy"] == row["copy"] and r["marks"]]
        assert Fraction(row["total"]) == sum(mine, Fraction(0))
    assert [r["status"] for r in results] == ["complete", "provisional", "absent"]
    canvas = list(csv.reader(io.StringIO((out / "gradebook-canvas.csv").read_text())))
    assert canvas[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section",
                         manifest.title]
    assert canvas[1][0] == "Points Possible"
    assert canvas[2][2] == "S001" and canvas[2][4] == "L1" and canvas[2][5] == results[0]["total"]
    assert canvas[3][5] == "" and canvas[4][5] == ""  # provisional and absent: left alone
    moodle = _read_csv(out / "gradebook-moodle.csv")
    assert moodle[0]["ID number"] == "S001" and moodle[0]["Email address"] == "s1@example.edu"
    assert moodle[0][manifest.title] == results[0]["total"]
    pdfs = sorted(p.name for p in (out / "feedback").iterdir())
    assert pdfs == ["S001.pdf", "S002.pdf"]
    text = "".join(p.extract_text() for p in PdfReader(out / "feedback" / "S001.pdf").pages)
    assert "Student 1" in text and "Student 2" not in text
    assert f"Total: {results[0]['total']}" in text
    # re-marking after a key correction: the same command with --key-fix
    q = next(q for q in manifest.copies[0].questions if q.kind == "single"
             and len(q.options) == 4 and q.options[0].fraction == 0)
    (tmp_path / "fixes.yaml").write_text(
        f"fixes:\n  - item: {q.item_id}\n    key: ['{q.options[0].option_id}']\n",
        encoding="utf-8")
    res2 = CliRunner().invoke(app, ["mark", str(tmp_path / "responses.json"), "--paper",
                                    str(tmp_path / "manifest.json"), "--out", str(out),
                                    "--key-fix", str(tmp_path / "fixes.yaml"), "--json",
                                    "--no-feedback"])
    assert res2.exit_code == 0, res2.output
    fixed = _read_csv(out / "results.csv")
    assert Fraction(fixed[0]["total"]) == (Fraction(results[0]["total"]) + F(q.marks)
                                           + F(q.penalty))
    bad = tmp_path / "bad.yaml"
    bad.write_text("fixes:\n  - item: x\n    colour: red\n", encoding="utf-8")
    res3 = CliRunner().invoke(app, ["mark", str(tmp_path / "responses.json"), "--paper",
                                    str(tmp_path / "manifest.json"), "--out", str(out),
                                    "--key-fix", str(bad)])
    assert res3.exit_code == 1 and "bad.yaml:3" in res3.stderr and "Traceback" not in res3.output
