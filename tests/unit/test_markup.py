"""The shared Markdown + LaTeX parser."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from quizgen import markup
from quizgen.markup import Emph, Math, Paragraph, Strong, Text


def _full(text: str) -> tuple[markup.Block, ...]:
    blocks, _ = markup._blocks(markup._MD.parse(text), 0, None, text.splitlines())
    return tuple(blocks)


def test_inline_math_and_emphasis() -> None:
    [p] = markup.parse("Find $v$ if **m** = 2 kg and *t* = 1 s.")
    assert isinstance(p, Paragraph)
    kinds = [type(n) for n in p.inlines]
    assert kinds == [Text, Math, Text, Strong, Text, Emph, Text]


def test_display_math_list_and_table() -> None:
    text = "Intro\n\n$$\\ddot x = -\\omega^2 x$$\n\n- one $a$\n- two\n\n| a | b |\n|---|---|\n| $1$ | 2 |\n"
    assert markup.math_sources(text) == ["\\ddot x = -\\omega^2 x", "a", "1"]
    html = markup.to_html(text)
    assert "<ul>" in html and "<table>" in html and "\\[" in html


def test_html_is_escaped_never_interpreted() -> None:
    out = markup.to_html("<script>alert(1)</script> & $a<b$")
    assert "<script>" not in out
    assert "&lt;script&gt;" in out and "a&lt;b" in out


def test_plain_text_keeps_formulas_as_tex() -> None:
    assert markup.to_plain("**F** = $ma$") == "F = $ma$"


def test_escaped_dollar_is_not_math() -> None:
    assert markup.math_sources("costs \\$5 today") == []


_alphabet = st.sampled_from(list("ab $*_`#-|1.\\{}") + [" x ", "$y$", "**z**", "\\frac{a}{b}", "\n"])


@settings(max_examples=400, deadline=None)
@given(st.lists(_alphabet, max_size=25).map("".join))
def test_fast_path_gives_the_same_tree_as_a_full_parse(text: str) -> None:
    markup._parse_cached.cache_clear()
    assert tuple(markup.parse(text)) == _full(text)


_numeric_alphabet = st.sampled_from(
    list("0123456789 .-*_$|#\n") + ["1. ", "$x_1 = 2.5$", "**3** ", "| 4 | 5 |\n|---|---|\n", "\n\n"]
)


@settings(max_examples=600, deadline=None)
@given(st.lists(_numeric_alphabet, max_size=30).map("".join))
def test_number_template_path_gives_the_same_tree(text: str) -> None:
    markup._parse_cached.cache_clear()
    assert markup._parse_cached(text) == markup._parse_uncached(text)


def test_number_templates_are_shared_between_variants() -> None:
    markup._parse_template.cache_clear()
    for v in ("1.5", "2.25", "30.0"):
        markup.parse(f"Mass $m = {v}\\,\\mathrm{{kg}}$ and **speed** {v} m/s.\n\n$$a = {v}$$")
    assert markup._parse_template.cache_info().misses == 1
