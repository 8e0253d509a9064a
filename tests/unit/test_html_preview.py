"""HTML preview: self-contained, MathML, inline SVG figures, escaped user text, no answers."""

from __future__ import annotations

import re

import pytest
from lxml import html as lxml_html
from tests.golden.papers.paper_fixtures import (
    BANK,
    ITEMS,
    FakeGenerator,
    FakeRegistry,
    small_spec_data,
)

from quizgen.assemble import Paper, assemble
from quizgen.domain import parse_item
from quizgen.papers.spec import PaperSpec
from quizgen.render.html import build_student_html, sanitise_mathml, tex_to_mathml

REG = FakeRegistry(FakeGenerator())
HOSTILE = parse_item({
    "id": "t-hostile", "type": "single_choice",
    "stem": "<script>alert(1)</script> and $\\text{<img src=x onerror=alert(2)>}$ & more",
    "options": [{"text": "<b onclick=x>bold</b>", "correct": True}, {"text": "plain"}],
})


@pytest.fixture(scope="module")
def paper() -> Paper:
    spec = PaperSpec.model_validate(small_spec_data(sections=[
        {"title": "Objective", "bank": BANK, "count": len(ITEMS) + 1, "marks": 1},
        {"title": "Problems", "generator": "fake.drop", "count": 2, "marks": 2},
    ]))
    return assemble(spec, {BANK: [*ITEMS, HOSTILE]}, generators=REG)


@pytest.fixture(scope="module")
def page(paper: Paper) -> str:
    return build_student_html(paper, "A")


def test_page_is_self_contained(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>")
    urls = set(re.findall(r"https?://[^\s\"'<>]+", page))
    assert urls <= {"http://www.w3.org/1998/Math/MathML", "http://www.w3.org/2000/svg"}
    doc = lxml_html.fromstring(page)
    assert not doc.xpath("//link|//script|//iframe|//img|//*[@src]|//*[@href]")


def test_math_is_mathml_and_figures_are_svg(paper: Paper, page: str) -> None:
    assert page.count("<math") >= 10
    assert "<svg" in page and "Falling ball" in page
    doc = lxml_html.fromstring(page)
    text = doc.text_content()
    assert "$" not in text and "\\frac" not in text
    assert "SET A" in text and "Test University" in text


def test_every_question_is_present_in_order(paper: Paper, page: str) -> None:
    doc = lxml_html.fromstring(page)
    numbers = [int(a.get("id")[1:]) for a in doc.xpath("//article[@class='question']")]
    assert numbers == [q.number for q in paper.sets[0].questions]


def test_user_text_is_escaped(page: str) -> None:
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "<img" not in page and "onerror" not in page.replace("onerror=alert(2)&gt;", "")
    assert "<b onclick" not in page and "&lt;b onclick=x&gt;bold&lt;/b&gt;" in page
    doc = lxml_html.fromstring(page)
    assert not doc.xpath("//script|//img|//*[@onclick]|//*[@onerror]")


def test_student_view_has_no_answers(page: str) -> None:
    assert "Compare with" not in page  # explanation
    assert "Needs virtual work" not in page  # grader info
    assert "correct" not in page.lower()
    assert "19.6" not in page  # numeric answer


def test_sets_differ_only_in_order(paper: Paper) -> None:
    a = lxml_html.fromstring(build_student_html(paper, "A")).text_content()
    b = lxml_html.fromstring(build_student_html(paper, "B")).text_content()
    assert "SET B" in b and a != b


def test_mathml_sanitiser_keeps_only_mathml() -> None:
    raw = '<math display="inline"><mtext><script>x</script></mtext><mi onclick="y">a</mi></math>'
    clean = sanitise_mathml(raw)
    assert "<script>" not in clean and "&lt;script&gt;" in clean
    assert "<mi onclick" not in clean and "&lt;mi onclick" in clean
    assert tex_to_mathml("\\frac{1}{2}").startswith("<math")
    fallback = tex_to_mathml("\\frac{")
    assert "\\" not in fallback


def test_figure_svg_is_valid_escaped_xml() -> None:
    from lxml import etree

    from quizgen.domain.figure import Figure, Label, Rect, Spring
    from quizgen.render.svg import figure_to_svg

    fig = Figure(width=4, height=2, alt="a <spring> & block", elements=[
        Spring(start=(0, 1), end=(2, 1)),
        Rect(corner=(2, 0.5), size=(1, 1), fill="url(javascript:x)"),
        Label(at=(2.5, 1), text="$m_1$ </text><script>x</script>", anchor="left"),
    ])
    svg = figure_to_svg(fig, width_px=200)
    root = etree.fromstring(svg.encode())
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert float(root.get("width")) >= 200
    assert not root.xpath("//*[local-name()='script']")
    assert "javascript" not in svg  # colours are allow-listed
    texts = ["".join(t.itertext()) for t in root.xpath("//*[local-name()='text']")]
    assert texts and texts[0].startswith("m₁") and "<script>" in texts[0]
    assert root.xpath("//*[local-name()='title']/text()") == ["a <spring> & block"]
