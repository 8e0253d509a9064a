"""HTML preview of a paper set: one self-contained file (inline CSS, MathML, inline SVG).

Math is converted to MathML with latex2mathml (cached by formula). latex2mathml copies
``\\text{…}`` content verbatim, so its output is re-tokenised here: only MathML tags with
plain attributes survive, every text run is escaped. Item text goes through
:func:`quizgen.markup.to_html` (which escapes) and the template is autoescaped.
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping
from functools import lru_cache
from typing import Any

from markupsafe import Markup

from quizgen import markup
from quizgen.assemble import LETTERS, Paper, PaperSet, Question
from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.render.mathml import upright_units
from quizgen.render.mathtext import normalise
from quizgen.render.svg import figure_to_svg
from quizgen.render.texplain import tex_to_unicode
from quizgen.render.wording import choice_hint

_TAG = re.compile(r"<(/?)([a-zA-Z][a-zA-Z0-9]*)((?:\s+[a-zA-Z:-]+=\"[^\"<>]*\")*)\s*(/?)>")
_MATHML_TAGS = frozenset(
    "math mi mn mo mtext mspace ms mrow mfrac msqrt mroot mstyle merror mpadded mphantom "
    "mfenced menclose msub msup msubsup munder mover munderover mmultiscripts mprescripts "
    "none mtable mtr mtd semantics annotation".split()
)


def sanitise_mathml(raw: str) -> str:
    """Keep MathML tags (with quoted attributes); escape everything else as text."""
    out: list[str] = []
    pos = 0
    for m in _TAG.finditer(raw):
        out.append(html.escape(html.unescape(raw[pos : m.start()]), quote=False))
        name = m.group(2)
        if name in _MATHML_TAGS and not re.search(r"\bon[a-z]+=|javascript:|href=", m.group(3),
                                                   re.I):
            out.append(m.group(0))
        else:
            out.append(html.escape(m.group(0), quote=False))
        pos = m.end()
    out.append(html.escape(html.unescape(raw[pos:]), quote=False))
    return "".join(out)


@lru_cache(maxsize=4096)
def tex_to_mathml(tex: str, display: bool = False) -> str:
    """MathML for a formula (safe to insert into HTML); Unicode text if conversion fails."""
    from latex2mathml.converter import convert

    try:
        raw = convert(upright_units(normalise(tex)), display="block" if display else "inline")
    except Exception:  # latex2mathml raises assorted errors on unsupported input
        text = html.escape(tex_to_unicode(tex), quote=False)
        return f'<span class="math-fallback">{text}</span>'
    return sanitise_mathml(raw)


def text_html(text: str, *, inline: bool = False) -> Markup:
    """Item text as safe HTML with MathML formulas."""
    return Markup(markup.to_html(text, tex_to_mathml, inline=inline))


def _question_view(q: Question) -> dict[str, Any]:
    item = q.item
    view: dict[str, Any] = {
        "number": q.number,
        "marks": f"{q.marks:g}",
        "stem": text_html(item.stem),
        "figure": Markup(figure_to_svg(item.figure, width_px=300)) if item.figure else None,
        "options": [],
        "answer_line": None,
        "matching": None,
        "hint": "",
    }
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        view["options"] = [
            {"label": LETTERS[k], "html": text_html(o.text, inline=True)}
            for k, o in enumerate(item.options)
        ]
        view["hint"] = choice_hint(item)
        widest = max(len(markup.to_plain(o.text)) for o in item.options)
        view["columns"] = 4 if widest <= 14 else 2 if widest <= 34 else 1
    elif isinstance(item, TrueFalseItem):
        view["options"] = [{"label": "a", "html": Markup("True")},
                           {"label": "b", "html": Markup("False")}]
        view["columns"] = 4
    elif isinstance(item, NumericItem):
        view["answer_line"] = item.answer.unit or " "
    elif isinstance(item, ShortAnswerItem):
        view["answer_line"] = " "
    elif isinstance(item, MatchingItem):
        matches = [p.match for p in item.answer.pairs] + list(item.answer.distractors)
        order = q.match_order or tuple(range(len(matches)))
        view["matching"] = {
            "prompts": [text_html(p.prompt, inline=True) for p in item.answer.pairs],
            "matches": [{"label": LETTERS[k], "html": text_html(matches[i], inline=True)}
                        for k, i in enumerate(order)],
        }
    elif isinstance(item, EssayItem):
        view["hint"] = "Answer in the answer booklet."
    return view


def _env() -> Any:
    import jinja2

    from quizgen.paths import templates_dir

    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )


@lru_cache(maxsize=1)
def _template() -> Any:
    return _env().get_template("paper.html.j2")


def _context(paper: Paper, pset: PaperSet) -> Mapping[str, Any]:
    spec = paper.spec
    sections = []
    for g, members in enumerate(spec.section_groups()):
        first = spec.sections[members[0]]
        qs = [q for q in pset.questions if q.section in members]
        notes = "\n\n".join(spec.sections[k].instructions for k in members
                             if spec.sections[k].instructions)
        sections.append({
            "title": f"Section {LETTERS[g].upper()}" + (f": {first.title}" if first.title else ""),
            "instructions": text_html(notes) if notes else None,
            "marks": f"{sum(q.marks for q in qs):g}",
            "questions": [_question_view(q) for q in qs],
        })
    instructions = [text_html(t, inline=True) for t in spec.instructions]
    rule = spec.negative_marking
    if rule is not None:
        how = (f"{rule.fraction:g} of the marks of the question" if rule.fraction is not None
               else f"{rule.marks:g} mark(s)")
        instructions.append(Markup(html.escape(
            f"Each wrong answer to an objective question carries a penalty of {how}.")))
    return {
        "spec": spec,
        "set_letter": pset.letter,
        "total_marks": f"{pset.total_marks:g}",
        "question_count": len(pset.questions),
        "duration": f"{spec.duration_minutes} minutes",
        "date": spec.date.strftime("%d %B %Y") if spec.date else "",
        "instructions": instructions,
        "sections": sections,
        "show_sections": len(spec.section_groups()) > 1 or bool(spec.sections[0].title),
    }


@lru_cache(maxsize=1)
def _body_template() -> Any:
    return _env().get_template("paper_body.html.j2")


def student_html_body(paper: Paper, letter: str) -> str:
    """The same question paper as :func:`build_student_html`, without the page around it
    (the web app's preview puts it into its own layout, beside ``paper.css``)."""
    pset = paper.get_set(letter)
    return str(_body_template().render(**_context(paper, pset)))


def build_student_html(paper: Paper, letter: str) -> str:
    """The question paper of one set as one self-contained HTML page (student view)."""
    pset = paper.get_set(letter)
    return str(_template().render(**_context(paper, pset)))
