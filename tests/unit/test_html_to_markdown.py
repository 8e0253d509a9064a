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
