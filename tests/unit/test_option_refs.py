"""Option references in explanations and feedback follow the options in every set and export.

The expected letter is computed here, independently of assembly's permutation: the option an
explanation means is found in the bank (``{{opt:N}}`` = the bank's N-th option, or a literal
"(c)" = the bank's third option in an unmigrated bank), and its printed letter is where an
option with the same text stands in the printed question.
"""

from __future__ import annotations

import io
import json
import re
import zipfile
from functools import cache
from pathlib import Path
from typing import Any

import pytest

from quizgen.assemble import Paper, assemble
from quizgen.bank.files import load_bank, validate_bank
from quizgen.domain import Item, parse_item
from quizgen.domain.option_refs import literal_letter_refs, with_letters, with_quoted_texts
from quizgen.exporters.base import ExportOptions
from quizgen.exporters.registry import exporter_names, get_exporter
from quizgen.papers.build import build_manifest
from quizgen.papers.spec import load_spec

REPO = Path(__file__).resolve().parents[2]
BANK_DIR = REPO / "banks" / "classical-mechanics"
PAPERS = sorted((BANK_DIR / "papers").glob("*.yaml"))
ABC = "abcdefghij"

_MATH = re.compile(r"\$\$.*?\$\$|\$[^$\n]+?\$", re.DOTALL)
_SYMBOLIC = re.compile(r"\{\{opt:(\w[\w-]*)\}\}")
_LETTER = re.compile(r"\(([a-h])\)")


def _outside_math(text: str) -> str:
    return _MATH.sub(lambda m: " " * len(m.group(0)), text)


def intended(text: str, item: Item) -> list[int]:
    """Bank option indices the source text names, in order (symbolic or literal)."""
    ids = [o.id for o in item.options]  # type: ignore[union-attr]
    out: list[int] = []
    pattern = re.compile(_SYMBOLIC.pattern + "|" + _LETTER.pattern)
    for m in pattern.finditer(_outside_math(text)):
        if m.group(1) is not None:
            tok = m.group(1)
            out.append(ids.index(tok) if tok in ids else int(tok) - 1)
        elif ABC.index(m.group(2)) < len(ids):
            out.append(ABC.index(m.group(2)))
    return out


def printed_letters(text: str, n: int) -> list[int]:
    return [ABC.index(c) for c in _LETTER.findall(_outside_math(text)) if ABC.index(c) < n]


def _norm(text: str) -> str:
    return re.sub(r"\(\s*[a-h]\s*\)|\{\{opt:[^}]*\}\}", "#", " ".join(text.split()))


def position_of(source_option_text: str, printed: Item) -> int:
    """Where the option with this text stands in the printed item (found by its text)."""
    texts = [_norm(o.text) for o in printed.options]  # type: ignore[union-attr]
    assert texts.count(_norm(source_option_text)) == 1
    return texts.index(_norm(source_option_text))


def explained_texts(item: Item) -> list[tuple[str, str]]:
    out = [("explanation", item.explanation), ("general_feedback", item.general_feedback)]
    out += [(f"feedback {k}", o.feedback) for k, o in enumerate(item.options)]  # type: ignore[union-attr]
    return out


@cache
def shipped_paper(path: Path) -> Paper:
    bank = load_bank(BANK_DIR)
    return assemble(load_spec(path), {bank.name: bank.items})


@pytest.mark.parametrize("spec_path", PAPERS, ids=[p.stem for p in PAPERS])
def test_printed_references_name_the_option_meant_in_every_set(spec_path: Path) -> None:
    paper = shipped_paper(spec_path)
    checked = 0
    for pset in paper.sets:
        for q in pset.questions:
            if not hasattr(q.source, "options"):
                continue
            for (field, src_text), (_, shown_text) in zip(
                explained_texts(q.source), explained_texts(q.item), strict=True
            ):
                meant = intended(src_text, q.source)
                shown = printed_letters(shown_text, len(q.item.options))  # type: ignore[union-attr]
                assert "{{opt:" not in shown_text
                assert len(shown) == len(meant), (q.source.id, field, shown_text)
                for k, j in zip(meant, shown, strict=True):
                    want = position_of(q.source.options[k].text, q.item)  # type: ignore[union-attr]
                    assert j == want, (
                        f"set {pset.letter} Q{q.number} ({q.source.id}) {field}: prints "
                        f"({ABC[j]}) for the option printed as ({ABC[want]})"
                    )
                    checked += 1
    assert checked >= 3  # every shipped paper cites options in its solutions (the short
    # class paper three times; the lettered papers many more)


def _export_text(fmt: str, items: list[Item]) -> str:
    out = io.BytesIO()
    get_exporter(fmt).export(items, out, ExportOptions())
    data = out.getvalue()
    if data[:2] == b"PK":
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            return "\n".join(z.read(n).decode("utf-8", "replace") for n in z.namelist()
                             if n.endswith((".xml", ".dat", ".txt", ".json")))
    return data.decode("utf-8")


def _refs_item(shuffle: bool = True, **extra: Any) -> Item:
    return parse_item({
        "id": "refs-1", "type": "single_choice", "stem": "Pick the lightest.", "shuffle": shuffle,
        "options": [{"text": "alpha"}, {"text": "bravo", "correct": True},
                    {"text": "charlie", "feedback": "Heavier than {{opt:2}}."},
                    {"text": "delta", "id": "heavy"}],
        "explanation": "Option {{opt:3}} is close; {{opt:heavy}} is far.", **extra,
    })


@pytest.mark.parametrize("fmt", exporter_names())
def test_every_exporter_resolves_references_for_its_lms(fmt: str) -> None:
    text = _export_text(fmt, [_refs_item()])
    if fmt == "json":  # lossless: the markup travels and reads back to the same item
        data = json.loads(text)
        assert data["items"][0]["explanation"] == _refs_item().explanation
        return
    assert "{{opt" not in text
    assert "(c)" not in text and "(d)" not in text  # the LMS shuffles: no letter is right
    if not get_exporter(fmt).capabilities.feedback:  # Aiken, Blackboard: no explanation
        return
    assert re.search(r"Option\s+“charlie”\s+is close;\s+“delta”\s+is far", text), text[:2000]


def test_moodle_writes_letters_where_it_keeps_the_order() -> None:
    text = _export_text("moodle-xml", [_refs_item(shuffle=False)])
    assert "<shuffleanswers>false</shuffleanswers>" in text
    answers = re.findall(r"<answer fraction=\"[^\"]*\"[^>]*>\s*<text>(?:<!\[CDATA\[)?([a-z]+)", text)
    assert answers == ["alpha", "bravo", "charlie", "delta"]  # Moodle numbers them a, b, c, d
    assert "Option (c) is close; (d) is far." in text
    assert "Heavier than (b)." in text


def _manifest_items(paper: Paper, letter: str) -> list[Item]:
    manifest = build_manifest(paper)
    pset = next(s for s in manifest["sets"] if s["letter"] == letter)
    return [parse_item(q["item"]) for q in pset["questions"]]


@pytest.mark.parametrize("spec_path", PAPERS, ids=[p.stem for p in PAPERS])
def test_exports_of_every_set_name_the_option_meant(spec_path: Path) -> None:
    """A paper's set exported to an LMS: each reference resolves to the option meant, by
    its text for the shuffling formats, by the letter of the exported order for Moodle."""
    paper = shipped_paper(spec_path)
    for pset in paper.sets:
        items = _manifest_items(paper, pset.letter)
        for q, exported in zip(pset.questions, items, strict=True):
            assert exported.id == q.source.id
            if not hasattr(q.source, "options"):
                continue
            quoted = with_quoted_texts(exported)
            lettered = with_letters(exported)
            for (_, src), (_, qt), (_, lt) in zip(explained_texts(q.source),
                                                  explained_texts(quoted),
                                                  explained_texts(lettered), strict=True):
                meant = [q.source.options[k].text for k in intended(src, q.source)]  # type: ignore[union-attr]
                assert re.findall(r"“([^”]*)”", qt)[: len(meant)] == [
                    " ".join(t.split()) for t in meant
                ]
                shown = printed_letters(lt, len(exported.options))  # type: ignore[union-attr]
                assert [exported.options[j].text for j in shown] == meant  # type: ignore[union-attr]
        for fmt in exporter_names():
            assert "{{opt" not in _export_text(fmt, items) or fmt == "json", fmt


def test_the_shipped_bank_cites_no_option_by_letter() -> None:
    bank, problems = validate_bank(BANK_DIR)
    assert bank is not None
    assert [str(p) for p in problems] == []
    refs = sum(("{{opt:" in t) for it in bank.items for _, t in
               (explained_texts(it) if hasattr(it, "options") else []))
    assert refs >= 8


def test_validate_reports_a_literal_letter_at_its_line(tmp_path: Path) -> None:
    bank = tmp_path / "b"
    (bank / "items").mkdir(parents=True)
    (bank / "bank.yaml").write_text("schema: quizgen-bank/1\nname: b\ntitle: B\n")
    (bank / "items" / "x.yaml").write_text(
        "schema: quizgen-items/1\nitems:\n"
        "  - id: x1\n    type: single_choice\n    stem: S\n    options:\n"
        "      - text: one\n        correct: true\n      - text: two\n"
        "        feedback: Unlike option a, this one\n      - text: three\n"
        "    explanation: |-\n      First line with $F^{(b)}$ in a formula.\n"
        "      Option (b) is wrong, (e) is no option.\n"
    )
    loaded, problems = validate_bank(bank)
    assert loaded is not None
    where = sorted((p.location.line, p.message.split("'")[1]) for p in problems)
    assert where == [(10, "option a"), (14, "(b)")]
    assert all(p.location.file.endswith("x.yaml") for p in problems)
    assert "{{opt:2}}" in next(p.message for p in problems if "(b)" in p.message)


def test_literal_letters_outside_math_only() -> None:
    assert literal_letter_refs("$F^{(a)}$ and `(b)` but (c) and choice D", 4) == [
        (24, "(c)", 2), (32, "choice D", 3)]
    assert literal_letter_refs("(e) is beyond four options", 4) == []


def test_references_must_name_an_option() -> None:
    with pytest.raises(ValueError, match=r"\{\{opt:5\}\} names no option"):
        _refs_item(explanation="See {{opt:5}}.")
    with pytest.raises(ValueError, match="names no option"):
        parse_item({"type": "true_false", "stem": "S", "answer": {"value": True},
                    "explanation": "As {{opt:1}} says."})
    with pytest.raises(ValueError, match="option id"):
        parse_item({"type": "single_choice", "stem": "S",
                    "options": [{"text": "a", "correct": True, "id": "12"}, {"text": "b"}]})


def test_imported_letters_stay_literal_and_are_warned() -> None:
    from quizgen.importers.registry import get_importer

    gift = "::q1:: Pick one {=right#Unlike (b), yes ~wrong#See option a}\n"
    result = get_importer("gift").read(gift.encode(), filename="x.gift")
    item = result.items[0]
    assert "(b)" in item.options[0].feedback  # type: ignore[union-attr]
    assert any("letter" in p.message and p.severity == "warning" for p in result.problems)



def test_each_explaining_text_is_named_in_the_warning_by_its_field() -> None:
    from quizgen.domain.option_refs import explained_by_letter

    item = parse_item({"type": "single_choice", "stem": "Pick (a)?", "shuffle": False,
                       "explanation": "Not (c), see option b.",
                       "general_feedback": "Choice a is tempting.",
                       "options": [{"text": "x", "correct": True, "feedback": "Unlike (b)."},
                                   {"text": "y", "feedback": "As $f(a)$ says, (e) is off."},
                                   {"text": "z", "feedback": "Alternative A."}]})
    assert explained_by_letter(item) == [
        ("explanation", "(c)", 2), ("explanation", "option b", 1),
        ("general feedback", "Choice a", 0),
        ("feedback of option 1", "(b)", 1),
        ("feedback of option 3", "Alternative A", 0),
    ]
    plain = parse_item({"type": "single_choice", "stem": "S", "explanation": "(a) (b)",
                        "options": [{"text": "x", "correct": True}, {"text": "y"}]})
    assert [k for _, _, k in explained_by_letter(plain)] == [0, 1]
    assert explained_by_letter(parse_item({"type": "essay", "stem": "(a)",
                                           "explanation": "(a)"})) == []

_MOODLE_FIXED = """<?xml version="1.0" encoding="UTF-8"?>
<quiz><question type="multichoice"><name><text>q1</text></name>
<questiontext format="html"><text>Pick one</text></questiontext>
<generalfeedback format="html"><text>Unlike (b), (a) holds.</text></generalfeedback>
<single>true</single><shuffleanswers>{shuffle}</shuffleanswers><answernumbering>abc</answernumbering>
<answer fraction="100"><text>right</text></answer>
<answer fraction="0"><text>wrong</text></answer>
</question></quiz>"""


def test_letters_in_a_question_that_keeps_its_order_become_references() -> None:
    from quizgen.importers.registry import get_importer

    fixed = get_importer("moodle-xml").read(_MOODLE_FIXED.format(shuffle=0).encode(),
                                            filename="x.xml")
    item = fixed.items[0]
    assert item.shuffle is False  # type: ignore[union-attr]
    text = item.explanation + item.general_feedback
    assert "{{opt:2}}" in text and "{{opt:1}}" in text and "(b)" not in text
    assert not any("letter" in p.message for p in fixed.problems)
    assert "Unlike (b), (a) holds." in with_letters(item).explanation + with_letters(
        item).general_feedback
    shuffled = get_importer("moodle-xml").read(_MOODLE_FIXED.format(shuffle=1).encode(),
                                               filename="x.xml")
    item = shuffled.items[0]
    assert "(b)" in item.explanation + item.general_feedback
    assert any("letter" in p.message for p in shuffled.problems)


def _pdf_text(data: bytes) -> str:
    from pypdf import PdfReader

    return re.sub(r"\s+", "", "".join(p.extract_text() or "" for p in PdfReader(io.BytesIO(data)).pages))


def _word_paper(vary: str) -> Paper:
    from quizgen.papers.spec import PaperSpec

    item = _refs_item()
    spec = PaperSpec.model_validate({
        "title": "Refs", "sets": 3, "seed": 5, "vary": vary,
        "sections": [{"bank": "b", "ids": ["refs-1"], "count": 1}],
    })
    return assemble(spec, {"b": [item]})


def test_per_set_documents_print_each_sets_letters() -> None:
    from quizgen.render import pdf
    from quizgen.render.html import build_student_html

    paper = _word_paper("order")
    seen = set()
    for pset in paper.sets:
        q = pset.questions[0]
        letters = {o.text: ABC[j] for j, o in enumerate(q.item.options)}  # type: ignore[union-attr]
        want = f"Option ({letters['charlie']}) is close; ({letters['delta']}) is far."
        assert q.item.explanation == want
        seen.add(want)
        assert "{{opt" not in build_student_html(paper, pset.letter)
        assert "{{opt" not in _pdf_text(pdf.question_paper_pdf(paper, pset.letter))
        assert "{{opt" not in _pdf_text(pdf.key_pdf(paper, pset.letter))
    assert len(seen) > 1  # the sets do print other letters
    # one solutions document serves every set: it names the options by their text
    shared = _pdf_text(pdf.solutions_pdf(paper))
    assert "Option“charlie”isclose;“delta”isfar." in shared
    assert "{{opt" not in shared


def test_solutions_of_sets_with_their_own_variants_print_their_letters() -> None:
    from quizgen.render import pdf

    paper = shipped_paper(next(p for p in PAPERS if p.stem == "end-term-mixed"))
    assert paper.variants_differ
    text = _pdf_text(pdf.solutions_pdf(paper))
    found = 0
    for pset in paper.sets:
        for q in pset.questions:
            src = q.source.explanation
            m = re.search(r"Option \{\{opt:(\d)\}\}([^{$]*?)[.;,]", src)
            if m is None:
                continue
            j = position_of(q.source.options[int(m.group(1)) - 1].text, q.item)  # type: ignore[union-attr]
            assert re.sub(r"\s+", "", f"Option ({ABC[j]}){m.group(2)}") in text
            found += 1
    assert found >= 4
