"""Individual papers: rosters, copy seeds, print.pdf, students.csv, the exam manifest, and
chunked builds that join to the same bytes as one build."""

from __future__ import annotations

import csv
import io
import json
import re
from decimal import Decimal
from pathlib import Path

import pytest
from pypdf import PdfReader
from tests.golden.papers.paper_fixtures import BANK, ITEMS, FakeGenerator, FakeRegistry, by_id

from quizgen.assemble import PaperSet, assemble_copy, select_shared
from quizgen.domain import MultipleChoiceItem, SingleChoiceItem, item_content_hash
from quizgen.errors import AssemblyError, ParseError, ValidationError
from quizgen.exam.copies import copy_id, copy_seed, numeric_key, paper_id, plan_copies
from quizgen.exam.manifest import ExamManifest
from quizgen.papers.individual import (
    build_copies,
    build_individual,
    copy_ids,
    join_copies,
    part_names,
)
from quizgen.papers.roster import parse_roster
from quizgen.papers.spec import PaperSpec, load_spec, parse_spec

REG = FakeRegistry(FakeGenerator())
STUDENTS = [{"id": f"S{n:03d}", "name": f"Student Number {n}", "extra": {"group": "AB"[n % 2]}}
            for n in (7, 3, 12, 5, 1)]  # roster order is not id order


def spec_data(**overrides: object) -> dict[str, object]:
    data: dict[str, object] = {
        "title": "Mechanics Quiz", "institution": "Test University", "paper_code": "PHY101",
        "seed": 7, "vary": "variants", "negative_marking": {"fraction": 0.25},
        "roster": STUDENTS,
        "sections": [
            {"title": "Objective", "bank": BANK, "count": len(ITEMS), "marks": 1},
            {"title": "Problems", "generator": "fake.drop", "count": 2, "marks": 2},
        ],
    }
    data.update(overrides)
    return data


def spec(**overrides: object) -> PaperSpec:
    return PaperSpec.model_validate(spec_data(**overrides))


def pdf_pages(path: Path | bytes) -> list[str]:
    data = path if isinstance(path, bytes) else path.read_bytes()
    return [p.extract_text() or "" for p in PdfReader(io.BytesIO(data), strict=True).pages]


def squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("class")
    build_individual(spec(), out, candidates={BANK: ITEMS}, generators=REG, keep_parts=True)
    return out


# --- roster and spec --------------------------------------------------------------------------


def test_roster_csv_keeps_extra_columns_and_accepts_bom_and_semicolons() -> None:
    students = parse_roster("\ufeffName;ID;Group\nAda Lovelace;A1;x\n\nAlan Turing;A2;y\n")
    assert [(s.id, s.name, s.extra) for s in students] == [
        ("A1", "Ada Lovelace", {"Group": "x"}), ("A2", "Alan Turing", {"Group": "y"})]


def test_roster_problems_are_reported_with_their_lines() -> None:
    with pytest.raises(ParseError) as err:
        parse_roster("id,name\nA1,Ada\n,Nobody\nA1,Again\n", source="class.csv")
    text = str(err.value)
    assert "class.csv:3: empty student id" in text
    assert "class.csv:4: student id 'A1' is already listed on line 2" in text
    with pytest.raises(ParseError, match="class.csv:1: the roster needs an 'id' column"):
        parse_roster("name\nAda\n", source="class.csv")


def test_spec_reads_the_roster_relative_to_itself(tmp_path: Path) -> None:
    (tmp_path / "lists").mkdir()
    (tmp_path / "lists" / "c.csv").write_text("id,name\nX9,Xavier\n", encoding="utf-8")
    data = spec_data(roster="lists/c.csv")
    (tmp_path / "spec.json").write_text(json.dumps(data), encoding="utf-8")
    loaded = load_spec(tmp_path / "spec.json")
    assert isinstance(loaded.roster, list) and [s.id for s in loaded.roster] == ["X9"]
    (tmp_path / "lists" / "c.csv").write_text("id,name\nX9,A\nX9,B\n", encoding="utf-8")
    with pytest.raises(ParseError, match=r"c\.csv:3: student id 'X9'"):
        load_spec(tmp_path / "spec.json")


def test_copies_are_not_lettered_sets() -> None:
    many = spec(roster=None, copies=40)
    assert len(plan_copies(many)) == 40 and many.sets == 1
    with pytest.raises(ValidationError, match="either a 'roster' or a number of 'copies'"):
        parse_spec(spec_data(copies=3))
    with pytest.raises(ValidationError, match="not lettered sets"):
        parse_spec(spec_data(sets=2))
    with pytest.raises(ValidationError, match="listed twice"):
        parse_spec(spec_data(roster=[{"id": "a"}, {"id": "a"}]))


def test_a_copy_depends_only_on_the_spec_seed_and_the_student() -> None:
    plans = {p.key: p for p in plan_copies(spec())}
    more = spec(roster=[*STUDENTS, {"id": "S999", "name": "Late Joiner"}])
    for p in plan_copies(more):
        if p.key in plans:
            assert (p.copy_id, p.seed) == (plans[p.key].copy_id, plans[p.key].seed)
    assert paper_id(more) == paper_id(spec())  # the roster is not part of the paper's id
    assert copy_id(7, "S001") != copy_id(8, "S001") and copy_seed(7, "S001") != copy_seed(7, "S003")
    assert all(re.fullmatch(r"[0-9A-HJKMNP-TV-Z]{8}", p.copy_id) for p in plans.values())


# --- the built files ----------------------------------------------------------------------------


def test_print_pdf_holds_every_paper_in_roster_order_padded_for_duplex(built: Path) -> None:
    rows = list(csv.DictReader((built / "students.csv").open(encoding="utf-8")))
    assert [r["student_id"] for r in rows] == [s["id"] for s in STUDENTS]
    assert [r["group"] for r in rows] == [s["extra"]["group"] for s in STUDENTS]  # type: ignore[index]
    pages = pdf_pages(built / "print.pdf")
    manifest = ExamManifest.model_validate_json((built / "manifest.json").read_text("utf-8"))
    expected_first = 1
    for row, copy in zip(rows, manifest.copies, strict=True):
        first, count = int(row["first_page"]), int(row["pages"])
        assert first == expected_first and count % 2 == 0
        expected_first += count
        assert row["copy_id"] == copy.copy_id and row["student_id"] == copy.student_id
        own = pages[first - 1 : first - 1 + count]
        assert row["name"] in own[0] and copy.copy_id in own[0]
        assert all(copy.copy_id in p for p in own if p.strip())  # every printed page says whose
        paper = (copy.paper_pages or 0) + (copy.paper_pages or 0) % 2
        assert count == paper + copy.sheet_pages + copy.sheet_pages % 2
        assert "ANSWER SHEET" in own[paper]  # the sheet starts on its own leaf
    assert len(pages) == expected_first - 1


def test_students_get_their_own_orders_and_variants(built: Path) -> None:
    manifest = ExamManifest.model_validate_json((built / "manifest.json").read_text("utf-8"))
    orders = {tuple(q.item_id for q in c.questions) for c in manifest.copies}
    assert len(orders) == len(STUDENTS)
    variants = [{q.variant_id for q in c.questions if q.variant_id} for c in manifest.copies]
    assert len({frozenset(v) for v in variants}) > 1
    assert all(len(v) == 2 for v in variants)
    same = spec(vary="order")
    shared = {frozenset(q.source.id for q in pset.questions) for pset in _assembled(same)}
    assert len(shared) == 1  # vary: order — the same questions for everyone, in other orders


def _assembled(s: PaperSpec) -> list[PaperSet]:

    shared = select_shared(s, {BANK: ITEMS}, generators=REG)
    return [assemble_copy(s, shared, p.seed, p.copy_id, generators=REG)[1] for p in plan_copies(s)]


def test_manifest_keys_match_what_each_copy_prints(built: Path) -> None:
    manifest = ExamManifest.model_validate_json((built / "manifest.json").read_text("utf-8"))
    parts = built / ".parts"
    checked = 0
    for copy in manifest.copies:
        text = squash("".join(pdf_pages(parts / part_names(copy.copy_id)[0])))
        for q in copy.questions:
            objective = q.generator is not None or by_id(q.item_id).type in (
                "single_choice", "multiple_choice", "true_false")
            assert q.penalty == (0.25 * q.marks if objective else 0.0)
            if q.generator is not None:
                assert q.variant_seed is not None and q.variant_id and q.version
                continue
            item = by_id(q.item_id)
            assert q.version == item_content_hash(item) and q.bank == BANK
            if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
                assert q.kind == ("single" if isinstance(item, SingleChoiceItem) else "multiple")
                for opt in q.options:
                    source = item.options[int(opt.option_id) - 1]
                    assert (opt.fraction > 0) == source.correct
                    plain = source.text
                    if "$" not in plain and "<" not in plain and "(" not in plain:
                        # the label the manifest gives is the one printed before that text
                        assert squash(f"({opt.label.lower()}){plain}") in text, (plain, opt)
                        checked += 1
            elif item.type == "true_false":
                assert [o.fraction for o in q.options] == [100.0, 0.0]  # the item is True
            elif item.type == "numeric":
                key = q.numeric
                assert key is not None and q.kind == "numeric"
                v = Decimal("19.6")
                assert (Decimal(key.lower), Decimal(key.upper)) == (v - v / 100, v + v / 100)
                assert key.int_digits == 2 and key.frac_digits >= 1 and not key.sign
            elif item.type == "matching":
                assert q.kind == "matching" and len(q.matching) == 3
                assert sorted(r.key for r in q.matching) == ["A", "B", "C"]
            else:
                assert q.kind == "hand" and q.hand_max == 1
    assert checked >= 20


def test_numeric_grids_fit_the_shown_precision() -> None:
    from quizgen.domain.items import NumericAnswer

    key = numeric_key(NumericAnswer(value=-3.0, tolerance_rel=0.02, sig_figs=2))
    assert key is not None and key.sign and (key.lower, key.upper) == ("-3.06", "-2.94")
    assert (key.int_digits, key.frac_digits) == (1, 1)
    assert numeric_key(NumericAnswer(value=1.602e-9, tolerance_rel=0.01)) is None  # by hand
    exact = numeric_key(NumericAnswer(value=12.25))
    assert exact is not None and (exact.lower, exact.upper, exact.frac_digits) == (
        "12.25", "12.25", 2)


# --- rebuilding and chunking --------------------------------------------------------------------


def test_a_lost_paper_rebuilt_alone_is_identical(built: Path, tmp_path: Path) -> None:
    ids = copy_ids(spec())
    lost = ids[3]
    build_copies(spec(), [lost], tmp_path, candidates={BANK: ITEMS}, generators=REG)
    for name in part_names(lost):
        assert (tmp_path / name).read_bytes() == (built / ".parts" / name).read_bytes(), name
    # and those are the pages print.pdf holds for that student
    row = next(r for r in csv.DictReader((built / "students.csv").open(encoding="utf-8"))
               if r["copy_id"] == lost)
    first = int(row["first_page"])
    alone = pdf_pages(tmp_path / part_names(lost)[0])
    assert pdf_pages(built / "print.pdf")[first - 1 : first - 1 + len(alone)] == alone


@pytest.mark.parametrize("sheets", ["inline", "separate"])
def test_chunks_joined_are_byte_identical_to_one_build(tmp_path: Path, sheets: str) -> None:
    s = spec(answer_sheets=sheets)
    one = tmp_path / "one"
    result = build_individual(s, one, candidates={BANK: ITEMS}, generators=REG)
    ids = copy_ids(s)
    chunks = [ids[3:], ids[:1], ids[1:3]]  # built out of order, each in its own folder
    dirs = []
    for k, chunk in enumerate(chunks):
        d = tmp_path / f"chunk{k}"
        build_copies(s, chunk, d, candidates={BANK: ITEMS}, generators=REG)
        dirs.append(d)
    joined = join_copies(s, dirs, tmp_path / "joined")
    names = sorted(p.name for p in result.files)
    assert names == sorted(p.name for p in joined.files)
    assert ("sheets.pdf" in names) == (sheets == "separate")
    for name in names:
        assert (one / name).read_bytes() == (tmp_path / "joined" / name).read_bytes(), name
    assert not (one / ".parts").exists()
    if sheets == "separate":
        sheet_pages = pdf_pages(one / "sheets.pdf")
        assert len(sheet_pages) == 2 * len(STUDENTS)
        assert all("ANSWER SHEET" in sheet_pages[2 * k] for k in range(len(STUDENTS)))
        assert not any("ANSWER SHEET" in p for p in pdf_pages(one / "print.pdf"))


def test_join_names_a_missing_copy(tmp_path: Path) -> None:
    s = spec()
    build_copies(s, copy_ids(s)[:2], tmp_path / "parts", candidates={BANK: ITEMS},
                 generators=REG)
    with pytest.raises(Exception, match="build that copy first"):
        join_copies(s, tmp_path / "parts", tmp_path / "out")
    with pytest.raises(AssemblyError, match="no copy"):
        build_copies(s, ["NOSUCHID"], tmp_path / "parts", candidates={BANK: ITEMS},
                     generators=REG)


def test_anonymous_copies_print_blank_name_lines(tmp_path: Path) -> None:
    s = spec(roster=None, copies=2)
    build_individual(s, tmp_path, candidates={BANK: ITEMS}, generators=REG)
    rows = list(csv.DictReader((tmp_path / "students.csv").open(encoding="utf-8")))
    assert [r["student_id"] for r in rows] == ["", ""]
    first = pdf_pages(tmp_path / "print.pdf")[0]
    assert "Roll number:" in first and rows[0]["copy_id"] in first


# --- the command line ---------------------------------------------------------------------------

SHIPPED = Path(__file__).resolve().parents[2] / "banks" / "classical-mechanics" / "papers"


def test_cli_builds_the_class_and_reprints_one_student(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from quizgen.cli import app

    text = (SHIPPED / "class-individual.yaml").read_text(encoding="utf-8")
    (tmp_path / "spec.yaml").write_text(text, encoding="utf-8")
    (tmp_path / "class-list.csv").write_text(
        "id,name\nK1,Kim Lee\nK2,Kofi Mensah\nK3,Katya Petrova\n", encoding="utf-8")
    runner = CliRunner()
    res = runner.invoke(app, ["paper", "build", str(tmp_path / "spec.yaml"), "--out",
                              str(tmp_path / "class"), "--json"])
    assert res.exit_code == 0, res.stderr
    summary = json.loads(res.stdout)  # stdout is exactly one JSON document
    assert summary["copies"] == 3 and summary["files"] == ["print.pdf", "students.csv",
                                                            "manifest.json"]
    rows = list(csv.DictReader((tmp_path / "class" / "students.csv").open(encoding="utf-8")))
    res = runner.invoke(app, ["paper", "build", str(tmp_path / "spec.yaml"), "--out",
                              str(tmp_path / "lost"), "--student", "K2"])
    assert res.exit_code == 0, res.stderr
    k2 = rows[1]
    first, count = int(k2["first_page"]), int(k2["pages"])
    whole = PdfReader(tmp_path / "class" / "print.pdf").pages[first - 1 : first - 1 + count]
    again = PdfReader(tmp_path / "lost" / "print.pdf").pages
    assert len(again) == count
    assert [p.get_contents().get_data() if p.get_contents() else b"" for p in again] == [
        p.get_contents().get_data() if p.get_contents() else b"" for p in whole]
    lost_rows = list(csv.DictReader((tmp_path / "lost" / "students.csv").open(encoding="utf-8")))
    assert [(r["student_id"], r["copy_id"]) for r in lost_rows] == [("K2", k2["copy_id"])]

    (tmp_path / "class-list.csv").write_text("id,name\nK1,A\nK1,B\n", encoding="utf-8")
    res = runner.invoke(app, ["paper", "build", str(tmp_path / "spec.yaml"), "--out",
                              str(tmp_path / "bad")])
    assert res.exit_code != 0
    assert "class-list.csv:3: student id 'K1' is already listed on line 2" in res.stderr
    assert "Traceback" not in res.stderr
