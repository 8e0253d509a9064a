"""GIFT (Moodle's plain-text question format): Question bank → Import → GIFT format.

Each question starts with Moodle's ``// [id:…] [tag:…]`` comment (the question's idnumber and
tags, which Moodle's GIFT importer reads; difficulty and Bloom level travel as
``quizgen-difficulty:N`` / ``quizgen-bloom:…`` tags, as in Moodle XML). Numbers are written in
positional notation: the GIFT grammar has no exponent.

Text is written as ``[html]`` with math as ``\\( … \\)``, and every GIFT control character
(``~ = # { } :`` and ``\\``) is escaped everywhere, including inside LaTeX: an unescaped brace
would silently start another question in Moodle. GIFT cannot stop option shuffling, so option
letter references are rewritten to the referred text and fixed positions are warned about.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import BinaryIO

from quizgen import markup
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exporters.base import ALL_TYPES, Capabilities, ExportOptions, ExportReport
from quizgen.exporters.common import (
    LossLog,
    category_path,
    check_metadata,
    data_uri,
    figure_svg,
    fmt_number,
    option_texts_for_shuffled,
    scoring,
    snap_fraction,
    to_html,
    with_option_texts,
)
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused
from quizgen.symbolic.numeric import machine_text

_CONTROL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f]")




_SPECIAL = re.compile(r"[~=#{}:\\\r\n]")


def gift_escape(text: str) -> str:
    """Escape every GIFT control character; newlines become HTML character references."""
    if _CONTROL.search(text):
        text = _CONTROL.sub("", text)
    if not _SPECIAL.search(text):
        return text
    # str.replace runs at C speed; str.translate with a dict is slow on long base64 images
    text = text.replace("\\", "\\\\")
    for ch in "~=#{}:":
        if ch in text:
            text = text.replace(ch, "\\" + ch)
    return text.replace("\r", "").replace("\n", "&\\#10;")


def _html(text: str, *, inline: bool = False) -> str:
    return gift_escape(to_html(text, inline=inline))


def _plain(text: str) -> str:
    return gift_escape(" ".join(markup.to_plain(text).split()))


def _weight(pct: float, item: Item, log: LossLog, what: str) -> str:
    snapped, exact = snap_fraction(pct)
    if not exact:
        log.warn(item, "partial_credit", f"{what}: {pct:g} % is not a Moodle grade; "
                 f"written as {snapped:g} %")
    return fmt_number(snapped) if snapped == int(snapped) else f"{snapped:.5f}"


def _feedback(text: str) -> str:
    return "#" + _html(text) if text else ""


def _general(item: Item) -> str:
    if item.general_feedback:
        html = f'<div class="quizgen-feedback">{to_html(item.general_feedback)}</div>'
        if item.explanation:
            html += f'<div class="quizgen-solution">{to_html(item.explanation)}</div>'
        return "\t####" + gift_escape(html) + "\n"
    if item.explanation:
        return "\t####" + _html(item.explanation) + "\n"
    return ""


def _stem(item: Item, log: LossLog) -> str:
    html = to_html(item.stem)
    svg = figure_svg(item)
    if svg is not None and item.figure is not None:
        alt = (item.figure.alt or item.figure.caption or "figure").replace('"', "&quot;")
        html += f'<p><img src="{data_uri("image/svg+xml", svg.encode("utf-8"))}" alt="{alt}"/></p>'
        log.warn(item, "figures", "figure inlined as a data: URI image (GIFT has no files)")
    if item.assets:
        log.warn(item, "assets", f"{len(item.assets)} asset file(s) cannot travel in GIFT")
    return gift_escape(html)


def _choice(item: SingleChoiceItem | MultipleChoiceItem, log: LossLog) -> list[str]:
    texts = option_texts_for_shuffled(item, log, "GIFT")
    lines: list[str] = []
    if isinstance(item, SingleChoiceItem):
        penalty = item.negative_marks / item.marks * 100 if item.marks and item.negative_marks else 0.0
        for k, (o, text) in enumerate(zip(item.options, texts, strict=True)):
            body = _html(text, inline=True)
            wrong = o.fraction if o.fraction is not None else -penalty
            if o.correct:
                head = "=%100%" if body.startswith("%") else "="
            elif wrong or body.startswith("%"):
                head = f"~%{_weight(wrong, item, log, f'option {chr(97 + k)}')}%"
            else:
                head = "~"
            lines.append(f"\t{head}{body}{_feedback(o.feedback)}\n")
    else:
        if item.negative_marks:
            log.warn(item, "negative_marks", "no item-level negative marks for multiple answers; "
                     "the wrong options' negative weights apply")
        for k, (o, text, pct) in enumerate(zip(item.options, texts, item.fractions(), strict=True)):
            w = _weight(pct, item, log, f"option {chr(97 + k)}")
            lines.append(f"\t~%{w}%{_html(text, inline=True)}{_feedback(o.feedback)}\n")
    return lines


# Moodle's qformat_gift reads ``[id:…]`` (no control characters) and ``[tag:…]`` (no control
# characters, ``<``, ``>`` or backquote) from the comment lines of a question; ``]`` is ``\]``.
_TAG_REFUSED = re.compile("[\x00-\x1f\x7f<>`]")
_ID_REFUSED = re.compile("[\x00-\x1f\x7f]")


def metadata_tags(item: Item) -> list[str]:
    """The item's tags as Moodle keeps them, with difficulty and Bloom level as tags."""
    tags = list(item.tags)
    if item.difficulty is not None:
        tags.append(f"quizgen-difficulty:{item.difficulty}")
    if item.bloom is not None:
        tags.append(f"quizgen-bloom:{item.bloom}")
    return tags


def _id_tags_comment(item: Item, log: LossLog) -> str:
    bits: list[str] = []
    if item.id and not _ID_REFUSED.search(item.id):
        bits.append("[id:" + item.id.replace("]", "\\]") + "]")
    for tag in metadata_tags(item):
        if _TAG_REFUSED.search(tag):
            log.warn(item, "tags", f"tag {tag!r} has a character Moodle refuses in a tag; left out")
            continue
        bits.append("[tag:" + tag.strip().replace("]", "\\]") + "]")
    return "// " + " ".join(bits) + "\n" if bits else ""


def _matching_text(item: MatchingItem, text: str, log: LossLog) -> str:
    """A matching answer: plain text in Moodle, so markup and TeX show as source (warned)."""
    if markup.has_math(text) or markup.parse(text) != markup.parse(markup.to_plain(text)):
        log.warn(item, "math", "matching answers are plain text in Moodle: "
                 f"{text!r} shown without formatting")
    return _plain(text)


def question_gift(item: Item, log: LossLog) -> str:
    """One GIFT question (id/tag comment, name, text, answer block), ending with a blank line."""
    head = (_id_tags_comment(item, log)
            + f"::{gift_escape(item.id)}::[html]{_stem(item, log)}{{\n")
    lines: list[str] = []
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        lines = _choice(item, log)
    elif isinstance(item, TrueFalseItem):
        word = "TRUE" if item.answer.value else "FALSE"
        right = item.feedback_true if item.answer.value else item.feedback_false
        wrong = item.feedback_false if item.answer.value else item.feedback_true
        fb = ""
        if right or wrong:
            fb = "#" + _html(wrong) + "#" + _html(right)
        lines = [f"\t{word}{fb}\n"]
        if item.negative_marks:
            log.warn(item, "negative_marks", "GIFT true/false questions cannot deduct marks")
    elif isinstance(item, NumericItem):
        a = item.answer
        tol = a.tolerance()
        win = scoring(item)  # positional numbers: the GIFT grammar has no exponent
        lines = [f"\t#{machine_text(win.value)}"
                 + (f":{machine_text(win.halfwidth)}" if win.halfwidth else "") + "\n"]
        if a.unit:
            log.warn(item, "units", f"GIFT numerical answers carry no unit ({a.unit!r})")
        if a.sig_figs:
            log.warn(item, "sig_figs", "GIFT does not grade significant figures")
        if a.tolerance_rel and not (a.tolerance_abs and a.tolerance_abs >= tol):
            log.warn(item, "tolerance", "relative tolerance written as absolute "
                     f"±{machine_text(win.halfwidth)}")
    elif isinstance(item, ShortAnswerItem):
        lines = [f"\t={_plain_answer(acc)}\n" for acc in item.answer.accepted]
        if item.answer.case_sensitive:
            log.warn(item, "case_sensitive", "GIFT short answers are matched case-insensitively")
    elif isinstance(item, MatchingItem):
        for pair in item.answer.pairs:
            if "->" in pair.prompt or "->" in pair.match:
                log.warn(item, "text", "'->' inside a matching text is read as a separator")
            lines.append(f"\t={_html(pair.prompt, inline=True)} -> "
                         f"{_matching_text(item, pair.match, log)}\n")
        for d in item.answer.distractors:
            lines.append(f"\t= -> {_matching_text(item, d, log)}\n")
        if not item.shuffle:
            log.warn(item, "shuffle", "GIFT matching questions are always shuffled")
    else:
        assert isinstance(item, EssayItem)
        ea = item.answer
        if ea.grader_info or ea.response_template or ea.min_words or ea.max_words:
            log.warn(item, "essay_options", "GIFT essays carry no grader info, response "
                     "template or word limits")
    if item.marks != 1:
        log.warn(item, "marks", f"GIFT has no question grade; {item.marks:g} marks become 1")
    check_metadata(item, log, CAPABILITIES, kept=("topic", "tags", "difficulty", "bloom"))
    return head + "".join(lines) + _general(item) + "}\n\n"


def _plain_answer(text: str) -> str:
    body = gift_escape(text.strip())
    return "%100%" + body if body.startswith("%") else body


CAPABILITIES = Capabilities(
    types=ALL_TYPES,
    partial_credit=True,
    negative_marks=True,
    feedback=True,
    option_feedback=True,
    units=False,
    tolerance=True,
    math="tex",
    figures=True,
    metadata=False,
    categories=True,
    shuffle_control=False,
)


class GiftExporter:
    name = "gift"
    description = "GIFT text format for Moodle (Question bank → Import → GIFT format)"
    extension = ".gift"
    media_type = "text/plain"
    capabilities = CAPABILITIES

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        log = LossLog(self.name, options)
        out.write(f"// {options.title} — written by quizgen\n\n".encode())
        current: list[str] | None = None
        buf: list[str] = []
        for item in with_option_texts(items):  # the LMS shuffles: no letters
            cat = category_path(item, options.category)
            if cat != current and (cat or current is not None):
                buf.append(f"$CATEGORY: $course$/{'/'.join(cat or ['top'])}\n\n")
            current = cat
            buf.append(question_gift(item, log))
            log.written()
            if len(buf) >= 256:
                out.write("".join(buf).encode("utf-8"))
                buf.clear()
        out.write("".join(buf).encode("utf-8"))
        return log.finish()


register(GiftExporter())
