"""PDF rendering: text layer (pypdf), math as text, page furniture, keys, reproducibility."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest
from pypdf import PdfReader
from tests.golden.papers.paper_fixtures import (
    BANK,
    ITEMS,
    FakeGenerator,
    FakeRegistry,
    small_spec_data,
)

from quizgen import markup
from quizgen.assemble import Paper, assemble
from quizgen.domain import SingleChoiceItem, parse_item
from quizgen.errors import RenderError
from quizgen.papers.build import build_paper
from quizgen.papers.spec import PaperSpec
from quizgen.render import pdf
from quizgen.render.mathtext import inline_style, layout, split_lines

REG = FakeRegistry(FakeGenerator())


def pages_text(data: bytes) -> list[str]:
    return [p.extract_text() or "" for p in PdfReader(io.BytesIO(data)).pages]


def squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


def math_glyphs(tex: str) -> str:
    """The glyphs of an inline formula as the PDF sets it (fractions slashed)."""
    return "".join(layout(inline_style(line), 10.5).text() for line in split_lines(tex))


def text_parts(text: str) -> list[str]:
    """The plain-text runs of Markdown+math (what must appear verbatim in the text layer)."""
    out = []
    for node in markup.iter_inlines(markup.parse(text)):
        if isinstance(node, markup.Text) and node.text.strip():
            out.append(node.text)
    return out


@pytest.fixture(scope="module")
def paper() -> Paper:
    spec = PaperSpec.model_validate(small_spec_data())
    return assemble(spec, {BANK: ITEMS}, generators=REG)


@pytest.fixture(scope="module")
def paper_a(paper: Paper) -> bytes:
    return pdf.question_paper_pdf(paper, "A")


def test_every_stem_and_option_is_in_the_text_layer(paper: Paper, paper_a: bytes) -> None:
    text = squash("".join(pages_text(paper_a)))
    for q in paper.sets[0].questions:
        for part in text_parts(q.item.stem):
            assert squash(part) in text, (q.number, part)
        for tex in markup.math_sources(q.item.stem):
            assert squash(math_glyphs(tex)) in text, (q.number, tex)
        if isinstance(q.item, SingleChoiceItem):
            for opt in q.item.options:
                parts = text_parts(opt.text)
                maths = markup.math_sources(opt.text)
                assert parts or maths
                for part in parts:
                    assert squash(part) in text, (q.number, part)
                for tex in maths:  # math options are typeset, not empty
                    glyphs = squash(math_glyphs(tex))
                    assert glyphs and glyphs in text, (q.number, tex)


def test_math_is_text_in_an_embedded_font_never_tex(paper_a: bytes) -> None:
    text = "".join(pages_text(paper_a))
    for symbol in "θ∂∇×∑":
        assert symbol in text, symbol
    for tex in ("\\frac", "\\ddot", "\\nabla", "$", "\\"):
        assert tex not in text
    reader = PdfReader(io.BytesIO(paper_a))
    fonts: set[str] = set()
    for page in reader.pages:
        for font in page["/Resources"]["/Font"].values():
            fonts.add(str(font.get_object()["/BaseFont"]))
    assert any("DejaVuSerif" in f for f in fonts)
    for page in reader.pages:  # no bitmaps anywhere: formulas are glyphs and rules
        xobjects = page["/Resources"].get("/XObject", {})
        assert not any(x.get_object().get("/Subtype") == "/Image" for x in xobjects.values())


def test_page_furniture(paper: Paper, paper_a: bytes) -> None:
    pages = pages_text(paper_a)
    assert len(pages) >= 2
    assert "SET A" in pages[0]
    assert "Test University" in pages[0] and "Maximum marks" in pages[0]
    assert f"Maximum marks: {paper.total_marks:g}" in pages[0]
    for n, page in enumerate(pages, 1):
        assert f"Page {n} of {len(pages)}" in page
        assert "PHY101 · Set A" in page
    assert "penalty of 0.25" in pages[0]


def test_student_view_has_no_answers(paper: Paper, paper_a: bytes) -> None:
    text = "".join(pages_text(paper_a))
    assert "Compare with" not in text  # explanation of t-theta
    assert "Needs virtual work" not in text  # essay grader info
    assert "ANSWER KEY" not in text and "Answer key" not in text
    assert "seed" not in text.lower()


def test_user_text_is_not_markup(paper_a: bytes) -> None:
    text = "".join(pages_text(paper_a))
    assert "<b>markup</b>" in text and "<font size=30>x</font>" in text
    assert "<i>one</i>" in text and "two & three" in text


def test_set_b_differs_and_carries_its_letter(paper: Paper) -> None:
    b = pages_text(pdf.question_paper_pdf(paper, "B"))
    assert "SET B" in b[0] and all("Set B" in p for p in b)


def test_pdfs_are_byte_identical_on_rebuild(paper: Paper) -> None:
    spec = PaperSpec.model_validate(small_spec_data())
    again = assemble(spec, {BANK: ITEMS}, generators=REG)
    assert pdf.question_paper_pdf(paper, "A") == pdf.question_paper_pdf(again, "A")
    assert pdf.key_pdf(paper, "B") == pdf.key_pdf(again, "B")
    assert pdf.solutions_pdf(paper) == pdf.solutions_pdf(again)


def test_key_and_solutions(paper: Paper) -> None:
    key = "".join(pages_text(pdf.key_pdf(paper, "A")))
    for q in paper.sets[0].questions:
        if q.key and q.is_choice:
            assert f"({q.key})" in key
    assert "19.6 N" in key and "True" in key
    sol = "".join(pages_text(pdf.solutions_pdf(paper)))
    assert "Compare with" in sol and "Needs virtual work" in sol
    assert "Set B: Q" in sol  # cross-references when sets share questions


def test_answer_sheet_has_a_page_per_set(paper: Paper) -> None:
    pages = pages_text(pdf.answer_sheet_pdf(paper))
    assert len(pages) == 2
    assert "SET A" in pages[0] and "SET B" in pages[1]
    assert "Roll number" in pages[0]


def test_bad_tex_raises_render_error_naming_the_item() -> None:
    bad = parse_item({"id": "bad-tex", "type": "true_false", "stem": "Is $\\frac{a$ fine?",
                      "answer": {"value": True}})
    spec = PaperSpec.model_validate(small_spec_data(sections=[{"bank": BANK, "count": 1}]))
    paper = assemble(spec, {BANK: [bad]}, generators=REG)
    with pytest.raises(RenderError, match="bad-tex"):
        pdf.question_paper_pdf(paper, "A")


def test_assets_only_from_the_bank_folder(tmp_path: Path) -> None:
    from PIL import Image

    bank = tmp_path / "bank"
    (bank / "img").mkdir(parents=True)
    Image.new("RGB", (20, 10), "red").save(bank / "img" / "a.png")
    Image.new("RGB", (20, 10), "blue").save(tmp_path / "secret.png")
    (bank / "img" / "link.png").symlink_to(tmp_path / "secret.png")
    assert pdf.safe_asset_path(bank, "img/a.png") == (bank / "img" / "a.png").resolve()
    for bad in ("../secret.png", "/etc/passwd", "http://x/y.png", "img/link.png", "img/none.png"):
        assert pdf.safe_asset_path(bank, bad) is None, bad
    item = parse_item({"id": "pic", "type": "true_false", "stem": "Look.",
                       "answer": {"value": True}, "assets": [{"path": "img/a.png"}]})
    spec = PaperSpec.model_validate(small_spec_data(sections=[{"bank": BANK, "count": 1}]))
    paper = assemble(spec, {BANK: [item]}, generators=REG)
    with_img = PdfReader(io.BytesIO(pdf.question_paper_pdf(paper, "A", roots={"pic": bank})))
    xobjects = with_img.pages[0]["/Resources"].get("/XObject", {})
    assert any(x.get_object().get("/Subtype") == "/Image" for x in xobjects.values())


def test_build_writes_every_file_reproducibly(tmp_path: Path) -> None:
    spec = PaperSpec.model_validate(small_spec_data(vary="variants"))
    steps: list[str] = []
    a = build_paper(spec, tmp_path / "a", answer_sheet=True, candidates={BANK: ITEMS},
                    generators=REG, progress=steps.append)
    names = sorted(p.name for p in a.files)
    assert names == sorted([
        "paper-A.pdf", "paper-B.pdf", "paper-A.html", "paper-B.html", "key-A.pdf", "key-B.pdf",
        "solutions.pdf", "answer-sheet.pdf", "keys.csv", "manifest.json",
    ])
    assert sorted(steps) == names
    b = build_paper(spec, tmp_path / "b", answer_sheet=True, candidates={BANK: ITEMS},
                    generators=REG)
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    assert b.manifest == a.manifest

    rows = list(csv.DictReader(io.StringIO((tmp_path / "a" / "keys.csv").read_text("utf-8"))))
    assert len(rows) == 2 * len(a.paper.sets[0].questions)
    assert set(rows[0]) == {"set", "question", "key", "answer", "marks", "negative_marks"}
    assert all("$" not in r["answer"] and "\\" not in r["answer"] for r in rows)

    manifest = json.loads((tmp_path / "a" / "manifest.json").read_text("utf-8"))
    assert [s["letter"] for s in manifest["sets"]] == ["A", "B"]
    gen = FakeGenerator()
    for s_data, pset in zip(manifest["sets"], a.paper.sets, strict=True):
        for rec, q in zip(s_data["questions"], pset.questions, strict=True):
            assert rec["item_id"] == q.source.id and rec["key"] == q.key
            assert rec["item"]["stem"] == q.item.stem and len(rec["version_hash"]) == 64
            if "variant" in rec:  # enough to regenerate the variant exactly
                v = rec["variant"]
                again = gen.generate(v["seed"], v["index"], v["form"])
                assert again.variant is not None and again.variant.variant_id == v["variant_id"]
                assert again.stem == q.source.stem
            else:
                assert rec["bank"] == BANK


def test_every_shipped_item_and_generator_variant_renders() -> None:
    """Every LaTeX construct of the shipped banks and generators typesets (no RenderError)."""
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.generators.registry import list_generators
    from quizgen.papers.build import paper_formulas
    from quizgen.render.formula_cache import prewarm

    candidates = {}
    sections = []
    for folder in shipped_banks():
        bank = load_bank(folder)
        candidates[bank.name] = bank.items
        sections.append({"bank": bank.name, "count": len(bank.items)})
    gens = list_generators()
    for g in gens:
        for form in g.forms:
            sections.append({"generator": g.id, "form": form, "count": 1})
    assert candidates and gens
    spec = PaperSpec.model_validate({"title": "Everything", "sets": 1, "seed": 3,
                                     "shuffle_questions": False, "sections": sections})
    paper = assemble(spec, candidates)
    prewarm(paper_formulas(paper))  # lay out the ~1000 distinct formulas on every core
    question_pages = pages_text(pdf.question_paper_pdf(paper, "A"))
    solution_pages = pages_text(pdf.solutions_pdf(paper))
    for text in ("".join(question_pages), "".join(solution_pages)):
        assert "\\frac" not in text and "\\ddot" not in text and "$" not in text
    assert len(question_pages) > 10


def test_a_question_longer_than_a_page_is_split_not_lost() -> None:
    stem = " ".join(f"Sentence {k} about the speed $v$ of the block." for k in range(400))
    item = parse_item({"id": "long", "type": "essay", "stem": stem})
    spec = PaperSpec.model_validate(small_spec_data(sections=[{"bank": BANK, "count": 1}]))
    paper = assemble(spec, {BANK: [item]}, generators=REG)
    pages = pages_text(pdf.question_paper_pdf(paper, "A"))
    assert len(pages) >= 3
    text = "".join(pages)
    assert "Sentence 0 about" in text and "Sentence 399 about" in text


def test_cli_builds_a_paper_and_reports_impossible_specs(tmp_path: Path) -> None:
    import yaml
    from typer.testing import CliRunner

    from quizgen.cli import app

    spec = {"title": "CLI paper", "sets": 2, "seed": 1,
            "sections": [{"title": "Lagrange", "bank": "classical-mechanics",
                          "topic": "classical-mechanics/lagrange", "count": 3}]}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(spec), encoding="utf-8")
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["paper", "build", str(tmp_path / "p.yaml"), "--out",
                                      str(out), "--answer-sheet", "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["sets"] == ["A", "B"] and summary["questions"] == 3
    for name in ("paper-A.pdf", "paper-B.pdf", "key-A.pdf", "paper-A.html", "keys.csv",
                 "solutions.pdf", "answer-sheet.pdf", "manifest.json"):
        assert (out / name).is_file(), name

    spec["sections"][0]["count"] = 150
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(spec), encoding="utf-8")
    result = CliRunner().invoke(app, ["paper", "build", str(tmp_path / "bad.yaml"), "--out",
                                      str(tmp_path / "bad")])
    assert result.exit_code == 1
    assert "section 1 ('Lagrange') asks for 150 items but only" in result.output
    assert "Traceback" not in result.output


def _glyph_positions(data: bytes) -> list[tuple[str, float, float]]:
    out: list[tuple[str, float, float]] = []

    def visit(text: str, cm: list[float], tm: list[float], font: object, size: float) -> None:
        if text.strip():
            out.append((text.strip(), tm[4] * cm[0] + cm[4], tm[5] * cm[3] + cm[5]))

    for page in PdfReader(io.BytesIO(data)).pages:
        page.extract_text(visitor_text=visit)
    return out


def test_inline_math_sits_on_the_baseline_and_display_math_is_centred() -> None:
    item = parse_item({"id": "pos", "type": "essay",
                       "stem": "Here θ-free words and $\\theta$ inline.\n\n$$\\sum_i m_i = M$$"})
    spec = PaperSpec.model_validate(small_spec_data(sections=[{"bank": BANK, "count": 1}]))
    paper = assemble(spec, {BANK: [item]}, generators=REG)
    glyphs = _glyph_positions(pdf.question_paper_pdf(paper, "A"))
    words = next(g for g in glyphs if g[0].startswith("Here"))
    theta = next(g for g in glyphs if g[0] == "θ")
    assert abs(theta[2] - words[2]) < 0.01  # same baseline
    sigma = next(g for g in glyphs if g[0] == "∑")
    body_left = pdf.MARGIN_X + pdf.NUM_W
    centre = body_left + (pdf.FRAME_W - pdf.NUM_W) / 2
    assert centre - 60 < sigma[1] < centre  # a ~50 pt formula centred in the column
    assert sigma[2] < words[2]  # below the paragraph


def test_formula_cache_persists_layouts_across_runs(tmp_path: Path) -> None:
    from quizgen.render.formula_cache import FormulaCache

    first = FormulaCache(tmp_path / "f.sqlite3")
    box = first.get_or_layout("\\frac{\\partial L}{\\partial \\dot q}", 10.5)
    again = first.get_or_layout("\\frac{\\partial L}{\\partial \\dot q}", 12.0)
    assert first.stats.misses == 1 and first.stats.memory_hits == 1  # one layout, two sizes
    assert abs(again.width / box.width - 12.0 / 10.5) < 1e-9
    first.flush()
    second = FormulaCache(tmp_path / "f.sqlite3")
    assert second.get_or_layout("\\frac{\\partial L}{\\partial \\dot q}", 10.5) == box
    assert second.stats.disk_hits == 1 and second.stats.misses == 0
    assert second.stats.hit_rate == 1.0
    assert "∂" in box.text()


def test_normalise_and_display_style() -> None:
    from quizgen.render.mathtext import display_style, normalise

    assert normalise("\\tfrac12 m v^2") == "\\frac{1}{2} m v^2"
    assert normalise("\\left\\lvert x \\right\\rvert \\le 1").split() == ["\\left|", "x", "\\right|", "\\leq", "1"]
    assert normalise("q\\,\\mathbf v") == "q\\,\\mathbf{v}"
    assert normalise("\\xrightarrow{a}") == "\\overset{a}{\\rightarrow}"
    assert display_style("\\frac{\\frac{a}{b}}{c} + x^{\\frac{1}{2}} + \\sqrt{\\frac{k}{m}}") == (
        "\\dfrac{\\frac{a}{b}}{c} + x^{\\frac{1}{2}} + \\sqrt{\\dfrac{k}{m}}"
    )


def _drawn_sizes(data: bytes) -> dict[str, list[float]]:
    """Every character drawn in the PDF with the font sizes it is drawn at."""
    out: dict[str, list[float]] = {}

    def visit(text: str, cm: list[float], tm: list[float], font: object, size: float) -> None:
        for ch in text.strip():
            out.setdefault(ch, []).append(size * abs(tm[0] or 1.0))

    for page in PdfReader(io.BytesIO(data)).pages:
        page.extract_text(visitor_text=visit)
    return out


def _unfracted(tex: str) -> str:
    """The formula with each ``\\frac{A}{B}`` written ``{A}{B}``: the same symbols, no fraction."""
    from quizgen.render.mathtext import _arg

    out, i = [], 0
    while i < len(tex):
        m = re.match(r"\\[dt]?frac(?![A-Za-z])", tex[i:])
        a = _arg(tex, i + len(m.group(0))) if m else None
        b = _arg(tex, a[1]) if a else None
        if m and a and b:
            out.append("{" + _unfracted(a[0]) + "}{" + _unfracted(b[0]) + "}")
            i = b[1]
        else:
            out.append(tex[i])
            i += 1
    return "".join(out)


INLINE_FRACTIONS = [r"\frac{a+b}{c}", r"\frac{1}{2}mv^2", r"\frac{g}{l}", r"\frac{3}{4}",
                    r"\ddot x = \frac{(m_1-m_2)g}{m_1+m_2}"]


def test_inline_fractions_in_options_print_at_body_size() -> None:
    """Fraction parts print no smaller than ~75 % of the body (here: as large as the symbols
    would be without the fraction), checked on the glyph sizes of the PDF."""
    options = [{"text": f"${tex}$", "correct": k == 0} for k, tex in enumerate(INLINE_FRACTIONS)]
    item = parse_item({"id": "fr", "type": "single_choice", "stem": "Pick one.",
                       "options": options})
    spec = PaperSpec.model_validate(small_spec_data(sections=[{"bank": BANK, "count": 1}]))
    paper = assemble(spec, {BANK: [item]}, generators=REG)
    sizes = _drawn_sizes(pdf.question_paper_pdf(paper, "A"))
    body = pdf.OPTION.size
    for ch in "abcgl+=34()":
        assert min(sizes[ch]) >= 0.75 * body, (ch, sizes[ch])


def test_inline_fractions_of_the_shipped_bank_are_not_shrunk() -> None:
    """Every inline fraction of the shipped items is drawn at the size of its symbols."""
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.render.pdf_text import OPTION, _atoms

    seen = 0
    for folder in shipped_banks():
        for it in load_bank(folder).items:
            texts = [it.stem, *(o.text for o in getattr(it, "options", ()))]
            for node in markup.iter_inlines([b for t in texts for b in markup.parse(t)]):
                if not isinstance(node, markup.Math) or "frac" not in node.tex:
                    continue
                drawn = [a for a in _atoms([node], OPTION, it.id) if hasattr(a, "box")]
                smallest = min(g[1] for a in drawn for g in a.box.glyphs)
                plain = layout(_unfracted(split_lines(node.tex)[0]), OPTION.size)
                assert smallest >= 0.99 * min(g[1] for g in plain.glyphs), (it.id, node.tex)
                seen += 1
    assert seen >= 20
