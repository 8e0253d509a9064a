"""LMS HTML → Markdown: the cached conversion gives what a fresh conversion gives."""

from __future__ import annotations

import pytest

from quizgen.exporters.common import HtmlImages, _convert, html_to_markdown

FRAGMENTS = [
    '<p>See <a href="@@PLUGINFILE@@/fig1.png">Figure 1</a> and 2 more</p>',
    '<p>See <a href="@@PLUGINFILE@@/fig7.png">Figure 7</a> and 30 more</p>',
    '<p>A mass of 2.5 kg <img src="@@PLUGINFILE@@/m2.png" alt="mass 2"> falls 10 m.</p>',
    '<p>A mass of 7.25 kg <img src="@@PLUGINFILE@@/m9.png" alt="mass 9"> falls 30 m.</p>',
    "<p>Speed \\(v = 3\\) m/s, then 4 m/s</p>",
    "<p>Speed \\(v = 12\\) m/s, then 0 m/s</p>",
]


@pytest.mark.parametrize("html", FRAGMENTS)
def test_cached_conversion_equals_a_fresh_one(html: str) -> None:
    for _ in range(2):  # the second call is served from the caches
        images = HtmlImages()
        text = html_to_markdown(html, images)
        assert (text, tuple(images.found)) == _convert(html)


def test_linked_figure_keeps_the_numbers_of_its_text() -> None:
    images = HtmlImages()
    html_to_markdown('<p><a href="@@PLUGINFILE@@/f10.png">Figure 10</a></p>', images)
    html_to_markdown('<p><a href="@@PLUGINFILE@@/f3.png">Figure 3</a></p>', images)
    assert images.found == [("@@PLUGINFILE@@/f10.png", "Figure 10"),
                            ("@@PLUGINFILE@@/f3.png", "Figure 3")]


SHAPES = [
    "<p>A mass of {a} kg falls {b} m in {c} s.</p>",
    "<p>Speed \\(v = {a}\\) m/s, then {b}.{c} m/s</p>",
    "<h2>Part {a}</h2><p>{b} and {c}</p>",  # a digit in a tag name: not a template
    '<ol start="{a}"><li>{b}</li><li>{c}</li></ol>',  # numbered items: not a template
    "<p>{a} &lt; {b} &amp; {c}</p>",  # entities: not a template
    '<p><span style="width:{a}px">{b}</span> {c}</p>',  # a digit in an attribute
    "<p>{a}{b}</p><p>{c}0</p>",
    "<p>x<sub>{a}</sub> = {b}<sup>{c}</sup></p>",
    '<p><img src="@@PLUGINFILE@@/f{a}.png" alt="fig {b}"> is {c} m</p>',
    "<ul><li>{a}. first</li><li>{b}) second</li></ul><p>{c}</p>",
    "{a} plain {b}\n\n{c} lines",
]


def test_fragments_sharing_a_number_template_convert_as_fresh_ones() -> None:
    """Fragments that differ only in their numbers, some of whose shapes cannot be
    templates (digits in tags, entities, numbered lists): each converts as a fresh
    conversion does, whichever of them came first."""
    import random

    from quizgen.exporters import common

    rng = random.Random(7)
    fragments = [shape.format(a=rng.choice(["0", "7", "12", "3.5", "007"]),
                              b=rng.randint(0, 10**6), c=rng.choice(["", "0", "42", "9"]))
                 for _ in range(40) for shape in SHAPES]
    common._html_to_markdown_cached.cache_clear()
    common._convert_html.cache_clear()
    for html in fragments:
        assert common.html_to_markdown_found(html) == _convert(html), html
