"""Item analysis checked against statistics computed here by other routes.

Point-biserials come from ``scipy.stats.pointbiserialr`` on the rest score, α from the
covariance matrix (k/(k−1)·(1 − tr C / ΣC)), KR-20 from Σpq with population variances, the
27 % groups from a sort written here, the variant test from scipy on a table counted here.
The simulated sitting is a real paper (shipped bank + a generator, four sets with their own
variants) answered by students of known ability.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats
from tests.exam_support import REPO, manifest_from_paper, mixed_paper
from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.exam.analysis import Analysis, OptionInfo, Responses, UnitInfo, analyse
from quizgen.exam.analysis_input import from_lms, from_marking, unit_key
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.marking import mark
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet
from quizgen.results.lms_reports import parse_lms_report

LMS = REPO / "tests" / "fixtures" / "lms"
N_STUDENTS = 80


def _answer(q, rng: np.random.Generator, ability: float, force: str | None) -> QuestionResponse:
    """A student's answer: right with a probability rising with ability."""
    right = rng.random() < 1 / (1 + np.exp(-(ability - 0.2)))
    if force == "right":
        right = True
    elif force == "wrong":
        right = False
    n = q.number
    if q.kind in ("single", "multiple"):
        key = [o for o in q.options if o.fraction > 0]
        wrong = [o for o in q.options if o.fraction <= 0]
        if q.kind == "multiple":
            picks = key if right else [wrong[0], key[0]]
            return QuestionResponse(number=n, status="read", labels=tuple(o.label for o in picks))
        if not right and rng.random() < 0.15:
            return QuestionResponse(number=n, status="blank")
        best = max(key, key=lambda o: o.fraction)
        o = best if right else wrong[int(rng.integers(len(wrong)))]
        return QuestionResponse(number=n, status="read", labels=(o.label,))
    if q.kind == "numeric":
        return QuestionResponse(number=n, status="read",
                                value=q.numeric.value if right else "0.0001")
    if q.kind == "matching":
        rows = tuple(r.key if right else next(x for x in r.labels if x != r.key)
                     for r in q.matching)
        return QuestionResponse(number=n, status="read", rows=rows)
    return QuestionResponse(number=n, status="read", score=float(round(q.marks * right)))


@pytest.fixture(scope="module")
def sitting() -> tuple[ExamManifest, ResponseSet]:
    paper = mixed_paper(sets=4, seed=5)
    manifest = manifest_from_paper(paper, students=N_STUDENTS)
    rng = np.random.default_rng(2026)
    copies = []
    for copy in manifest.copies:
        ability = rng.normal(0, 1.3)
        qs = []
        for q in copy.questions:
            force = None
            if q.generator:  # the variant of set A is easy, the others hard
                force = "right" if copy.set_letter == "A" else "wrong"
            qs.append(_answer(q, rng, ability, force))
        copies.append(CopyResponses(copy_id=copy.copy_id, questions=tuple(qs)))
    return manifest, ResponseSet(paper_id=manifest.paper_id, copies=tuple(copies))


@pytest.fixture(scope="module")
def result(sitting: tuple[ExamManifest, ResponseSet]) -> tuple[Responses, Analysis]:
    manifest, rs = sitting
    data = from_marking(manifest, mark(manifest, rs), rs)
    return data, analyse(data)


def _matrix(manifest: ExamManifest, rs: ResponseSet) -> tuple[dict[str, dict[str, float]],
                                                              dict[str, float]]:
    """unit → student → marks, and student → total, read from the marking's results."""
    report = mark(manifest, rs)
    per: dict[str, dict[str, float]] = {}
    totals = {}
    for r in report.results:
        copy = manifest.copy_by_id(r.copy_id)
        for q, m in zip(copy.questions, r.questions, strict=True):
            per.setdefault(unit_key(q), {})[r.student_id or ""] = m.marks
        totals[r.student_id or ""] = sum(m.marks for m in r.questions)
    return per, totals


def test_facility_point_biserial_and_upper_lower_per_unit(
        sitting: tuple[ExamManifest, ResponseSet], result: tuple[Responses, Analysis]) -> None:
    manifest, rs = sitting
    _, analysis = result
    per, totals = _matrix(manifest, rs)
    maxm = {unit_key(q): q.marks for c in manifest.copies for q in c.questions}
    assert {u.key for u in analysis.units} == set(per)
    checked = 0
    for u in analysis.units:
        students = sorted(per[u.key])
        x = np.array([per[u.key][s] for s in students])
        tot = np.array([totals[s] for s in students])
        assert u.n == len(students)
        credit = np.clip(x, 0, maxm[u.key])  # penalties count as no credit in p and D
        assert u.facility == pytest.approx(credit.mean() / maxm[u.key])
        assert 0 <= u.facility <= 1 and -1 <= u.discrimination_27 <= 1
        if np.ptp(x) > 0:
            want = stats.pointbiserialr((x >= maxm[u.key]).astype(int), tot - x).statistic \
                if set(x) <= {0.0, maxm[u.key]} else stats.pearsonr(x, tot - x).statistic
            assert u.point_biserial == pytest.approx(want, abs=1e-9), u.key
            checked += 1
        # upper-lower 27 %, by a sort written here (ties: the order students are listed in)
        listed = [r.student_id for r in mark(manifest, rs).results if r.student_id in per[u.key]]
        order = sorted(range(len(listed)), key=lambda i: -totals[listed[i]])
        g = round(0.27 * len(listed))
        top = np.mean([max(0.0, per[u.key][listed[i]]) for i in order[:g]]) / maxm[u.key]
        bottom = np.mean([max(0.0, per[u.key][listed[i]]) for i in order[-g:]]) / maxm[u.key]
        assert u.discrimination_27 == pytest.approx(top - bottom)
    assert checked >= 10
    # the students' abilities make most questions discriminate positively
    assert np.median([u.point_biserial for u in analysis.units if u.point_biserial]) > 0.2


def test_alpha_kr20_mean_and_sd(sitting: tuple[ExamManifest, ResponseSet],
                                result: tuple[Responses, Analysis]) -> None:
    manifest, rs = sitting
    data, analysis = result
    per, totals = _matrix(manifest, rs)
    students = [r.student_id for r in mark(manifest, rs).results]
    common = [k for k, col in per.items() if len(col) == len(students)]
    assert analysis.alpha_units == len(common) >= 2
    m = np.array([[per[k][s] for k in common] for s in students])
    c = np.cov(m, rowvar=False)
    k = len(common)
    assert analysis.alpha == pytest.approx(k / (k - 1) * (1 - np.trace(c) / c.sum()))
    t = np.array([totals[s] for s in students])
    assert analysis.mean == pytest.approx(t.mean())
    assert analysis.sd == pytest.approx(np.sqrt(((t - t.mean()) ** 2).sum() / (len(t) - 1)))
    assert analysis.kr20 is None  # partial credit and negative marks: not dichotomous
    # KR-20 on a dichotomous sub-matrix: Σpq with population variance
    keep = [j for j, u in enumerate(data.units) if u.kind == "single"
            and not np.isnan(data.scores[:, j]).any()]
    d = (data.scores[:, keep] >= np.array([data.units[j].max_marks for j in keep])).astype(float)
    units = [UnitInfo(key=str(j), item_id=None, generator=None, kind="single", max_marks=1.0)
             for j in keep]
    sub = analyse(Responses(students=data.students, units=units, scores=d,
                            totals=d.sum(axis=1), choices=[[None] * len(keep)] * len(d)))
    p = d.mean(axis=0)
    kk = len(keep)
    want = kk / (kk - 1) * (1 - (p * (1 - p)).sum() / d.sum(axis=1).var())
    assert sub.kr20 == pytest.approx(want)


def test_option_rates_carry_misconceptions_and_the_variant_test(
        sitting: tuple[ExamManifest, ResponseSet], result: tuple[Responses, Analysis]) -> None:
    manifest, rs = sitting
    _, analysis = result
    gen = next(u for u in analysis.units if u.generator)
    assert gen.options and any(o.misconception for o in gen.options if not o.correct)
    vt = gen.variant_test
    assert vt is not None and vt.variants == 4
    # the table counted here: set A's variant always right, the others always wrong
    right, wrong = {}, {}
    for copy, cr in zip(manifest.copies, rs.copies, strict=True):
        q = next(q for q in copy.questions if q.generator)
        ok = mark(manifest, ResponseSet(paper_id="P-TEST", copies=(cr,))).results[
            manifest.copies.index(copy)].questions[q.number - 1].marks == q.marks
        right[q.variant_id] = right.get(q.variant_id, 0) + ok
        wrong[q.variant_id] = wrong.get(q.variant_id, 0) + (not ok)
    table = np.array([[right[v], wrong[v]] for v in sorted(right)])
    want = stats.chi2_contingency(table, correction=False)
    assert vt.test == "chi2" and vt.p_value == pytest.approx(want.pvalue)
    assert any(f.startswith("variants differ") for f in gen.flags)
    # choice rates: counted here from the raw responses for one bank item
    item = next(u for u in analysis.units if u.kind == "single" and not u.generator
                and len(u.options) == 4 and u.n == N_STUDENTS)
    counts: dict[str, int] = {}
    for copy, cr in zip(manifest.copies, rs.copies, strict=True):
        q = next(q for q in copy.questions if q.item_id == item.item_id)
        r = next(r for r in cr.questions if r.number == q.number)
        for o in q.options:
            counts[o.option_id] = counts.get(o.option_id, 0) + (o.label in r.labels)
    for o in item.options:
        assert o.chosen == counts[o.option_id] and o.rate == pytest.approx(o.chosen / N_STUDENTS)


def test_flags_on_a_designed_item() -> None:
    rng = np.random.default_rng(1)
    n = 40
    ability = np.sort(rng.normal(size=n))
    opts = (OptionInfo("1", "A", True), OptionInfo("2", "B", False, "sign-error"),
            OptionInfo("3", "C", False), OptionInfo("4", "D", False))
    units = [UnitInfo(key=f"u{k}", item_id=f"u{k}", generator=None, kind="single",
                      max_marks=1.0, options=opts) for k in range(4)]
    scores = np.zeros((n, 4))
    choices: list[list[tuple[str, ...] | None]] = [[None] * 4 for _ in range(n)]
    for i in range(n):
        strong = ability[i] > 0
        for k in range(3):  # ordinary items, the strong students right
            ok = strong or rng.random() < 0.3
            scores[i, k] = float(ok)
            choices[i][k] = ("1",) if ok else (("2",) if rng.random() < 0.5 else ("3",))
        # item 3: the weak students choose the key, the strong ones B (a wrong key?)
        choices[i][3] = ("2",) if strong else ("1",)
        scores[i, 3] = 0.0 if strong else 1.0
    data = Responses(students=[str(i) for i in range(n)], units=units, scores=scores,
                     totals=scores.sum(axis=1), choices=choices)
    a = analyse(data)
    flags = {u.key: u.flags for u in a.units}
    assert "negative discrimination" in flags["u3"]
    assert any("wrong option B chosen more than the key" in f for f in flags["u3"])
    assert any("distractor D chosen by nobody" in f for f in flags["u0"])
    assert not any("negative" in f for f in flags["u0"])
    b = next(o for o in a.units[3].options if o.label == "B")
    assert b.misconception == "sign-error" and b.rate == pytest.approx((ability > 0).mean())


def _cells(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_moodle_responses_report() -> None:
    text = (LMS / "moodle-responses.csv").read_text(encoding="utf-8")
    report = parse_lms_report(text, "moodle-responses.csv")
    assert report.source == "moodle-responses"
    rows = [r for r in _cells(LMS / "moodle-responses.csv") if r["State"] == "Finished"]
    assert [a.student for a in report.attempts] == [r["ID number"] for r in rows]
    a = analyse(from_lms(report))
    # facility of Q1: share of responses equal to the right answer, counted from the cells
    for k, u in enumerate(a.units, start=1):
        right = [r[f"Response {k}"] == r[f"Right answer {k}"] for r in rows]
        assert u.facility == pytest.approx(np.mean(right)), k
    q2 = a.units[1]
    six = next(o for o in q2.options if o.option_id == "Six")
    assert six.chosen == sum(r["Response 2"] == "Six" for r in rows) and not six.correct
    # the totals are the sums of the question scores, and match the report's own grades
    assert list(from_lms(report).totals) == [float(r["Grade/4.00"]) for r in rows]


def test_canvas_student_analysis_report() -> None:
    text = (LMS / "canvas-student-analysis.csv").read_text(encoding="utf-8")
    report = parse_lms_report(text, "canvas-student-analysis.csv")
    assert report.source == "canvas-student-analysis"
    assert [q.label for q in report.questions] == ["4101", "4102", "4103"]
    assert [q.points for q in report.questions] == [1.0, 1.0, 2.0]
    with (LMS / "canvas-student-analysis.csv").open(encoding="utf-8") as fh:
        raw = list(csv.reader(fh))
    head, body = raw[0], raw[1:]
    data = from_lms(report)
    a = analyse(data)
    for k, col in enumerate((9, 11, 13)):  # the points columns, as Canvas lays them out
        pts = np.array([float(r[col]) for r in body])
        assert a.units[k].facility == pytest.approx(pts.mean() / float(head[col]))
        rest = np.array([float(r[-1]) for r in body]) - pts
        assert a.units[k].point_biserial == pytest.approx(stats.pearsonr(pts, rest).statistic)
    # an escaped comma stays inside its choice
    assert report.split(body[3][12], multiple=True) == ("Energy, kinetic", "Momentum")


def test_cli_analyse_json_and_report(tmp_path: Path,
                                     sitting: tuple[ExamManifest, ResponseSet]) -> None:
    manifest, rs = sitting
    (tmp_path / "manifest.json").write_text(manifest.model_dump_json(), encoding="utf-8")
    (tmp_path / "responses.json").write_text(rs.model_dump_json(), encoding="utf-8")
    res = CliRunner().invoke(app, ["analyse", str(tmp_path / "responses.json"), "--paper",
                                   str(tmp_path / "manifest.json"), "--json", "--out",
                                   str(tmp_path / "an")])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["format"] == "quizgen-analysis/1" and doc["students"] == N_STUDENTS
    assert json.loads((tmp_path / "an" / "analysis.json").read_text()) == doc
    page = (tmp_path / "an" / "analysis.html").read_text()
    assert page.count("<svg") >= 3 and "variants differ" in page
    res2 = CliRunner().invoke(app, ["analyse", str(LMS / "canvas-student-analysis.csv")])
    assert res2.exit_code == 0, res2.output
    assert "4101" in res2.stdout and "alpha" in res2.stdout
    res3 = CliRunner().invoke(app, ["analyse", str(tmp_path / "responses.json")])
    assert res3.exit_code == 1 and "needs the paper's manifest" in res3.stderr


def test_lms_report_with_the_manifest_gets_option_ids_and_misconceptions(
        sitting: tuple[ExamManifest, ResponseSet]) -> None:
    """A Canvas report of the exported copy: choices matched to options by their text."""
    import io as _io

    manifest, _ = sitting
    copy = manifest.copies[0]
    singles = [q for q in copy.questions if q.kind == "single" and len(q.options) == 4]
    # the LMS quiz holds the copy's questions in order; the test writes only single-answer ones
    head = ["name", "id", "sis_id", "section", "section_id", "section_sis_id", "submitted",
            "attempt"]
    for k, q in enumerate(copy.questions):
        head += [f"{700 + k}: {q.stem or ''}", f"{q.marks:.1f}"]
    head += ["n correct", "n incorrect", "score"]
    rng = np.random.default_rng(9)
    rows, chosen = [], []
    for s in range(30):
        row = [f"S {s}", str(s), f"SIS{s}", "L1", "1", "L1", "2026-03-03", "1"]
        picks = {}
        for q in copy.questions:
            if q in singles:
                o = q.options[int(rng.integers(4))]
                picks[q.number] = o
                row += [f"<p>{o.text}</p>",
                        f"{q.marks * o.fraction / 100 if o.fraction > 0 else 0.0:.1f}"]
            else:
                row += ["", "0.0"]
        rows.append(row + ["", "", ""])
        chosen.append(picks)
    buf = _io.StringIO()
    csv.writer(buf).writerows([head, *rows])
    report = parse_lms_report(buf.getvalue(), "canvas.csv")
    a = analyse(from_lms(report, manifest))
    for q in singles:
        u = a.units[q.number - 1]
        assert u.item_id == q.item_id
        for o, st_ in zip(q.options, u.options, strict=True):
            assert st_.option_id == o.option_id and st_.misconception == o.misconception
            assert st_.chosen == sum(p[q.number].option_id == o.option_id for p in chosen)
        right = [p[q.number].fraction > 0 for p in chosen]
        assert u.facility == pytest.approx(np.mean(right))


def test_report_shows_hostile_labels_as_text() -> None:
    """Option texts from an LMS file are data: no HTML, and no mathtext in the plots."""
    from quizgen.results.analysis_report import analysis_html

    opts = (OptionInfo("a", "<script>x()</script>", False, "$\\frac{"),
            OptionInfo("b", "$x^{$", True))
    unit = UnitInfo(key="q$1<b>", item_id=None, generator=None, kind="single", max_marks=1.0,
                    options=opts, label="q$1<b>")
    n = 12
    scores = np.array([[0.0] if i % 3 else [1.0] for i in range(n)])
    choices: list[list[tuple[str, ...] | None]] = [[("b",) if s[0] else ("a",)] for s in scores]
    a = analyse(Responses(students=[str(i) for i in range(n)], units=[unit], scores=scores,
                          totals=scores[:, 0] + np.arange(n) / 10, choices=choices))
    assert a.units[0].flags  # the wrong option beats the key: its bars are drawn
    page = analysis_html(a, "<i>T</i> $x$")
    assert "<script>" not in page and "&lt;script&gt;" in page and "<i>T</i>" not in page
    assert page.count("<svg") == 3
