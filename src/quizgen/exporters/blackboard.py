"""Blackboard Learn tab-delimited question upload (Pool/Test → Upload Questions).

One question per line: ``MC`` (single choice), ``MA`` (multiple answers), ``TF``, ``NUM``
(value and tolerance), ``FIB`` (accepted short answers), ``MAT`` (matching) and ``ESS``
(essay with its model answer). Text is HTML on one line (tabs and newlines removed); math
stays as ``\\( … \\)`` TeX, which Blackboard shows as TeX unless MathJax is enabled, so
every item with math is warned about. Feedback, partial credit and penalties cannot travel.
"""

from __future__ import annotations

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
    check_metadata,
    option_texts_for_shuffled,
    scoring,
    to_html,
    with_option_texts,
)
from quizgen.exporters.registry import register
from quizgen.gc_pause import gc_paused
from quizgen.symbolic.numeric import machine_text

_MAX_FIB = 100


def bb_field(html: str) -> str:
    """A field value: no tabs, no line breaks (Blackboard reads one question per line)."""
    return " ".join(html.replace("\t", " ").split())


def _html(text: str, *, inline: bool = True) -> str:
    return bb_field(to_html(text, inline=inline))


def _has_math(item: Item) -> bool:
    texts = [item.stem, *[o.text for o in getattr(item, "options", [])]]
    return any(markup.has_math(t) for t in texts)


def question_line(item: Item, log: LossLog) -> str:
    stem = _html(item.stem, inline=False)
    fields: list[str]
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        texts = option_texts_for_shuffled(item, log, "Blackboard")
        kind = "MC" if isinstance(item, SingleChoiceItem) else "MA"
        fields = [kind, stem]
        for o, t in zip(item.options, texts, strict=True):
            fields += [_html(t), "correct" if o.correct else "incorrect"]
        if isinstance(item, MultipleChoiceItem):
            fr = item.fractions()
            pos = [f for f, o in zip(fr, item.options, strict=True) if o.correct]
            if max(pos) - min(pos) > 0.01 or any(
                f for f, o in zip(fr, item.options, strict=True) if not o.correct and f != -pos[0]
            ):
                log.warn(item, "partial_credit", "Blackboard MA grading is all-or-nothing or the "
                         "test's partial-credit setting; option weights are not kept")
        elif any(o.fraction for o in item.options if not o.correct) or item.negative_marks:
            log.warn(item, "negative_marks", "the upload format cannot deduct marks")
        if any(o.feedback for o in item.options):
            log.warn(item, "option_feedback", "the upload format has no per-option feedback")
    elif isinstance(item, TrueFalseItem):
        fields = ["TF", stem, "true" if item.answer.value else "false"]
        if item.feedback_true or item.feedback_false:
            log.warn(item, "option_feedback", "the upload format has no answer feedback")
    elif isinstance(item, NumericItem):
        a = item.answer
        win = scoring(item)
        fields = ["NUM", stem, machine_text(win.value)]
        if win.halfwidth:
            fields.append(machine_text(win.halfwidth))
        if a.unit:
            log.warn(item, "units", f"no unit field in Blackboard NUM ({a.unit!r})")
        if a.sig_figs:
            log.warn(item, "sig_figs", "Blackboard does not grade significant figures")
    elif isinstance(item, ShortAnswerItem):
        accepted = [bb_field(a) for a in item.answer.accepted][:_MAX_FIB]
        if len(item.answer.accepted) > _MAX_FIB:
            log.warn(item, "answers", f"only the first {_MAX_FIB} accepted answers are kept")
        fields = ["FIB", stem, *accepted]
        if item.answer.case_sensitive:
            log.warn(item, "case_sensitive", "case sensitivity is a Blackboard question setting")
    elif isinstance(item, MatchingItem):
        fields = ["MAT", stem]
        for pair in item.answer.pairs:
            fields += [_html(pair.prompt), _html(pair.match)]
        if item.answer.distractors:
            log.warn(item, "distractors", "the upload format has no extra wrong matches")
    else:
        assert isinstance(item, EssayItem)
        fields = ["ESS", stem]
        model = item.answer.grader_info or item.explanation
        if model:
            fields.append(_html(model, inline=False))
        if item.answer.response_template or item.answer.min_words or item.answer.max_words:
            log.warn(item, "essay_options", "no response template or word limits in Blackboard")
    if item.explanation or item.general_feedback:
        if not (isinstance(item, EssayItem) and not item.answer.grader_info):
            log.warn(item, "feedback", "the upload format has no general feedback or solution")
    if _has_math(item):
        log.warn(item, "math", "TeX written as \\( \\); Blackboard renders it only with MathJax")
    if item.figure is not None or item.assets:
        log.warn(item, "figures", "the upload format carries no images")
    if item.marks != 1:
        log.warn(item, "marks", "points are set in the Blackboard test, not in the upload file")
    check_metadata(item, log, CAPABILITIES)
    return "\t".join(fields) + "\n"


CAPABILITIES = Capabilities(types=ALL_TYPES, tolerance=True, math="tex")


class BlackboardExporter:
    name = "blackboard"
    description = "Blackboard Learn tab-delimited question upload (MC, MA, TF, NUM, FIB, MAT, ESS)"
    extension = ".txt"
    media_type = "text/tab-separated-values"
    capabilities = CAPABILITIES

    @gc_paused()
    def export(self, items: Iterable[Item], out: BinaryIO, options: ExportOptions) -> ExportReport:
        log = LossLog(self.name, options)
        buf: list[str] = []
        for item in with_option_texts(items):  # the LMS shuffles: no letters
            buf.append(question_line(item, log))
            log.written()
            if len(buf) >= 512:
                out.write("".join(buf).encode("utf-8"))
                buf.clear()
        out.write("".join(buf).encode("utf-8"))
        return log.finish()


register(BlackboardExporter())
