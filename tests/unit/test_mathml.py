"""TeX → MathML: valid inside QTI 2.1 (MathML 2) and QTI 3.0, TeX kept as annotation."""

from __future__ import annotations

import functools

import pytest
from lxml import etree
from tests.qti_support import check_bytes, need_validator

from quizgen.render.mathml import MATHML_NS, convert_tex, tex_from_mathml, tex_to_mathml

FORMULAS = [
    r"\frac{a}{b}", r"\sqrt[3]{x}", r"\dot{q} \ddot x \vec{F} \hat p", r"\left( x \right)",
    r"\text{m/s} \quad \ne \le", r"\mathbb{R} \mathbf{F} \mathrm{kg} \mathcal{L}",
    r"\begin{pmatrix}1&2\\3&4\end{pmatrix}", r"\sum_{i=1}^n x_i \int_0^1 f\,dx",
    r"\overline{AB} \underline{x}", r"\;\:\!\ ", r"a < b", r"a & b", r"\text{a<b&c}",
    r"\begin{cases} a & b \\ c & d\end{cases}", r"\binom{n}{k}", r"\lim_{x\to 0}",
    r"\displaystyle \frac12", r"\hbar \partial \infty", r"\boxed{x}", r"\phantom{x}",
    r"\frac{\partial L}{\partial \dot q} - \frac{d}{dt}", r"1 \times 10^{-3}",
]
ITEM21 = ('<assessmentItem xmlns="http://www.imsglobal.org/xsd/imsqti_v2p1" identifier="i" '
          'title="t" adaptive="false" timeDependent="false"><itemBody><p>{}</p></itemBody>'
          '</assessmentItem>')
ITEM30 = ('<qti-assessment-item xmlns="http://www.imsglobal.org/xsd/imsqtiasi_v3p0" '
          'identifier="i" title="t" adaptive="false" time-dependent="false"><qti-item-body>'
          '<p>{}</p></qti-item-body></qti-assessment-item>')


def test_annotation_keeps_exact_tex() -> None:
    for tex in FORMULAS:
        math = etree.fromstring(tex_to_mathml(tex).encode())
        assert etree.QName(math).namespace == MATHML_NS
        assert tex_from_mathml(math) == tex.strip()


def test_display_flag() -> None:
    assert 'display="block"' in tex_to_mathml("x", display=True)
    assert 'display="inline"' in tex_to_mathml("x")


def test_ampersand_and_less_than_are_escaped() -> None:
    # latex2mathml's string API leaves these raw; the output must still be well-formed
    for tex in (r"a & b", r"\text{a<b&c}", "a < b"):
        etree.fromstring(tex_to_mathml(tex).encode())


def test_failure_falls_back_to_mtext_with_warning() -> None:
    res = convert_tex(r"\frac{")
    assert res.warning and "could not be converted" in res.warning
    math = etree.fromstring(res.xml.encode())
    assert math.find(f"{{{MATHML_NS}}}semantics/{{{MATHML_NS}}}mtext").text == r"\frac{"
    assert tex_from_mathml(math) == r"\frac{"


def test_cached_by_formula() -> None:
    assert convert_tex("x^2") is convert_tex("x^2")


@pytest.mark.parametrize("template", [ITEM21, ITEM30], ids=["qti21", "qti30"])
def test_schema_valid(template: str) -> None:
    need_validator()
    for tex in FORMULAS:
        for display in (False, True):
            doc = template.replace("{}", tex_to_mathml(tex, display)).encode()
            status, errors = check_bytes("item.xml", doc)
            assert status == "ok", (tex, errors)


def _direct(tex: str, display: bool) -> str:
    from quizgen.render import mathml

    mathml.convert_tex.cache_clear()
    orig = mathml._via_template
    mathml._via_template = lambda t, d: None  # type: ignore[assignment]
    try:
        return mathml.convert_tex(tex, display).xml
    finally:
        mathml._via_template = orig  # type: ignore[assignment]
        mathml.convert_tex.cache_clear()


@pytest.mark.parametrize("tex", [
    r"3\,\mathrm{kg}", r"m = 2.5 + 10^{-3}", r"\frac{12}{7}", r"\sqrt[3]{8}", r"x^2_3",
    r"\text{3 kg}", r"a_{1} + 4.9", r"-15", r"1{,}000", r"x^2", r"a < 2 \& b", r"\frac12",
    r"\frac{3}{4}\cdot 5 < 7", r"9 + 8 + 7 + 6 + 5 + 4 + 3 + 2 + 1", r"x^{23} + 2^{10}",
    r"\overset{2}{3} \underset{4}{5}", r"v = 3\,\mathrm{m/s}, \; p = 0.6 \cdot 10^{4}",
])
def test_number_template_cache_gives_the_same_mathml(tex: str) -> None:
    for display in (False, True):
        assert convert_tex(tex, display).xml == _direct(tex, display)


@functools.lru_cache(maxsize=1)
def _formulas_of_shipped_content() -> list[str]:
    """Every formula of the shipped bank and of two variants of every generator form."""
    from quizgen import markup
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.generators.registry import list_generators

    items = [it for folder in shipped_banks() for it in load_bank(folder).items]
    for gen in list_generators():
        items += [gen.generate(seed, 0, form) for form in gen.forms for seed in range(2)]
    out: set[str] = set()
    for it in items:
        texts = [it.stem, it.explanation, *(o.text for o in getattr(it, "options", ()))]
        for text in texts:
            for node in markup.iter_inlines(markup.parse(text)):
                if isinstance(node, markup.Math) and "mathrm" in node.tex:
                    out.add(node.tex)
    return sorted(out)


def _mathrm_only_letters(tex: str) -> set[str]:
    """Letters that occur in the formula only inside ``\\mathrm{…}`` (units, the d of dx)."""
    import re

    inside: set[str] = set()
    rest = tex
    for m in re.finditer(r"\\mathrm\s*\{([^{}]*)\}", tex):
        inside |= set(re.sub(r"\\[A-Za-z]+", "", m.group(1)))
    rest = re.sub(r"\\mathrm\s*\{[^{}]*\}", "", tex)
    rest = re.sub(r"\\[A-Za-z]+", "", rest)
    return {c for c in inside - set(rest) if c.isalpha()}


UNIT_FORMULAS = [r"4.0\,\mathrm{N}", r"\mathrm{d}x", r"9.8\ \mathrm{m\,s^{-2}}",
                 r"F = 3.2\,\mathrm{N}", r"\mathrm{s}^{-1}", r"2\,\mathrm{kg}"]


@pytest.mark.parametrize("converter", ["qti", "html"])
def test_mathrm_letters_are_upright_single_letters_included(converter: str) -> None:
    from quizgen.render import html

    convert = tex_to_mathml if converter == "qti" else html.tex_to_mathml
    formulas = UNIT_FORMULAS + _formulas_of_shipped_content()
    assert len(formulas) > 20
    for tex in formulas:
        letters = _mathrm_only_letters(tex)
        if not letters:
            continue
        math = etree.fromstring(convert(tex).encode())
        for mi in math.iter(f"{{{MATHML_NS}}}mi"):
            if (mi.text or "").strip() in letters:
                assert mi.get("mathvariant") == "normal", (tex, etree.tostring(mi))


@pytest.mark.parametrize("template", [ITEM21, ITEM30], ids=["qti21", "qti30"])
def test_upright_units_stay_schema_valid(template: str) -> None:
    need_validator()
    for tex in UNIT_FORMULAS:
        doc = template.replace("{}", tex_to_mathml(tex)).encode()
        status, errors = check_bytes("item.xml", doc)
        assert status == "ok", (tex, errors)
