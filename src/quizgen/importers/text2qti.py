"""Import quizzes written for text2qti (https://github.com/gpoore/text2qti), its plain-text
quiz format as its README documents it:

* ``1.  stem`` starts a question (any number; continuation lines indented to the text);
* ``a)  text`` / ``*b) text`` choices (``*`` marks the key; exactly two choices ``true`` /
  ``false`` make a true/false question), ``[ ]`` / ``[*]`` multiple answers,
  ``*   text`` accepted short answers, ``=   answer`` numerical (``[min, max]``,
  ``x +- margin``, ``x +- p%`` or an exact integer), ``___`` essay, ``^^^`` file upload;
* ``...`` feedback (after the stem: for the question; after a choice: for that choice),
  ``+`` / ``-`` feedback on a correct / incorrect answer, ``!`` a solution;
* ``Title:`` and ``Points:`` before a question; ``Quiz title:``, ``Quiz description:`` and
  the quiz options at the top; ``Text title:`` / ``Text:`` regions; ``GROUP`` … ``END_GROUP``
  with ``pick:``, ``solutions pick:`` and ``points per question:``;
* ``%`` line comments, ``COMMENT`` … ``END_COMMENT``, HTML comments; siunitx ``\\num``,
  ``\\si`` and ``\\SI`` (converted to plain LaTeX).

What quizgen cannot hold is reported as a warning at its line: question and quiz titles,
the quiz description and options other than ``shuffle answers``, text regions, the random
pick of a group, ``+``/``-`` feedback on numerical and short-answer questions, and file-upload
questions (skipped). Executable code blocks are never run: they are reported and skipped.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import pydantic

from quizgen.domain.items import (
    EssayAnswer,
    EssayItem,
    Item,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    Option,
    ShortAnswer,
    ShortAnswerItem,
    SingleChoiceItem,
    Source,
    TrueFalseAnswer,
    TrueFalseItem,
)
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.importers.registry import ImportResult, register
from quizgen.importers.siunitx import siunitx_to_latex

# The line starts, in text2qti's own order (an earlier pattern wins).
_STARTS: tuple[tuple[str, str], ...] = (
    ("question", r"\d+\."),
    ("mctf_correct", r"\*[a-zA-Z]\)"),
    ("mctf_incorrect", r"[a-zA-Z]\)"),
    ("multans_correct", r"\[\*\]"),
    ("multans_incorrect", r"\[ ?\]"),
    ("shortans", r"\*"),
    ("feedback", r"\.\.\."),
    ("correct_feedback", r"\+"),
    ("incorrect_feedback", r"\-"),
    ("solution", r"!"),
    ("essay", r"___+"),
    ("upload", r"\^\^\^+"),
    ("numerical", r"="),
    ("question_title", r"[Tt]itle:"),
    ("question_points", r"[Pp]oints:"),
    ("text_title", r"[Tt]ext [Tt]itle:"),
    ("text", r"[Tt]ext:"),
    ("quiz_title", r"[Qq]uiz [Tt]itle:"),
    ("quiz_description", r"[Qq]uiz description:"),
    ("start_group", r"GROUP"),
    ("end_group", r"END_GROUP"),
    ("group_pick", r"[Pp]ick:"),
    ("group_solutions_pick", r"[Ss]olutions pick:"),
    ("group_points", r"[Pp]oints per question:"),
    ("start_code", r"```+\s*\S.*"),
    ("end_code", r"```+"),
    ("shuffle_answers", r"[Ss]huffle answers:"),
    ("show_correct_answers", r"[Ss]how correct answers:"),
    ("one_question_at_a_time", r"[Oo]ne question at a time:"),
    ("cant_go_back", r"[Cc]an't go back:"),
    ("feedback_is_solution", r"[Ff]eedback is solution:"),
    ("solutions_sample_groups", r"[Ss]olutions sample groups:"),
    ("solutions_randomize_groups", r"[Ss]olutions randomize groups:"),
)
_NO_CONTENT = {"essay", "upload", "start_group", "end_group", "start_code", "end_code"}
_SINGLE_LINE = {
    "question_points", "group_pick", "group_solutions_pick", "group_points", "numerical",
    "shortans", "shuffle_answers", "show_correct_answers", "one_question_at_a_time",
    "cant_go_back", "feedback_is_solution", "solutions_sample_groups",
    "solutions_randomize_groups",
}
_MULTI_LINE = {n for n, _ in _STARTS if n not in _NO_CONTENT and n not in _SINGLE_LINE}
_MULTI_PARA = {n for n in _MULTI_LINE if "title" not in n}
_START = re.compile("|".join(
    rf"(?P<{n}>{p}[ \t]+(?=\S))" if n not in _NO_CONTENT else rf"(?P<{n}>{p}\s*)$"
    for n, p in _STARTS))
_MISSING_CONTENT = re.compile("|".join(
    rf"(?P<{n}>{p}[ \t]*$)" for n, p in _STARTS if n not in _NO_CONTENT))
_MISSING_SPACE = re.compile("|".join(
    rf"(?P<{n}>{p}(?=\S))" for n, p in _STARTS if n not in _NO_CONTENT))
_INT = re.compile(r"(?:0|[+-]?[1-9](?:[0-9]+|_[0-9]+)*)$")
_HTML_COMMENT = re.compile(r"<!--.*?-->", re.S)
_QUIZ_OPTIONS = ("show_correct_answers", "one_question_at_a_time", "cant_go_back",
                 "solutions_sample_groups", "solutions_randomize_groups")
_QUESTION_PARTS = {
    "mctf_correct", "mctf_incorrect", "multans_correct", "multans_incorrect", "shortans",
    "numerical", "essay", "upload", "feedback", "correct_feedback", "incorrect_feedback",
    "solution", "unknown", "error"}
_BOOL = {"true": True, "True": True, "false": False, "False": False}

# auto-detection: lines only this format writes (a starred choice letter, a [*] choice,
# a "Quiz title:" header, or a "=" answer right after a question)
_MARKERS = re.compile(
    r"^(?:\*[a-zA-Z]\)[ \t]+\S|\[[ *]?\][ \t]+\S|[Qq]uiz [Tt]itle:[ \t]+\S)", re.M)
_NUMERICAL_AFTER_QUESTION = re.compile(r"^\d+\.[ \t]+\S.*\n=[ \t]+\S", re.M)


def looks_like_text2qti(text: str) -> bool:
    """Whether ``text`` is written in text2qti's format (for the ``text`` importer)."""
    return bool(re.search(r"^\d+\.[ \t]+\S", text, re.M)) and bool(
        _MARKERS.search(text) or _NUMERICAL_AFTER_QUESTION.search(text))


@dataclass
class _Element:
    kind: str
    text: str
    line: int
    label: str = ""  # a question's number as printed


class _Error(Exception):
    """A mistake in the quiz text, reported at ``line`` (the current question is skipped)."""

    def __init__(self, message: str, line: int) -> None:
        super().__init__(message)
        self.message = message
        self.line = line


def _elements(lines: list[str], problems: list[Problem], filename: str) -> list[_Element]:
    """The file as elements (kind, text with continuation lines, first line), following
    text2qti's rules for indentation and paragraphs; comments dropped, mistakes kept as
    ``error`` elements so the rest of the file still imports."""
    out: list[_Element] = []
    n = 0
    while n < len(lines):
        line = lines[n]
        lineno = n + 1
        m = _START.match(line)
        if m is not None:
            kind = m.lastgroup or ""
            text = line[m.end():].strip()
            if kind == "start_code":
                fence = "`" * (len(line) - len(line.lstrip("`")))
                end = n + 1
                while end < len(lines) and lines[end].rstrip() != fence:
                    end += 1
                problems.append(Problem(
                    "executable code block not run (quizgen never executes code from a quiz "
                    "file); its questions are not imported", Location(filename, lineno),
                    "warning"))
                n = end + 1
                continue
            n += 1
            if kind in _MULTI_LINE:
                indent: str | None = None if _dict_pattern(kind).endswith(":") else " " * len(
                    line[:m.end()].expandtabs(4))
                parts = [text]
                while n < len(lines):
                    nxt = lines[n]
                    if not nxt.strip():
                        if kind not in _MULTI_PARA:
                            break
                        parts.append("")
                    else:
                        expanded = nxt.expandtabs(4)
                        if indent is None:
                            if not nxt.startswith((" ", "\t")):
                                break
                            indent = " " * (len(expanded) - len(expanded.lstrip(" ")))
                            if len(indent) < 2:
                                out.append(_Element("error", "indentation must be at least 2 "
                                                    "spaces or 1 tab here", n + 1))
                                break
                        elif not expanded.startswith(indent):
                            break
                        parts.append(expanded[len(indent):].rstrip())
                    n += 1
                while parts and not parts[-1]:
                    parts.pop()
                text = "\n".join(parts)
            label = line[:m.end()].strip().rstrip(".") if kind == "question" else ""
            out.append(_Element(kind, text, lineno, label))
            continue
        n += 1
        if line.startswith("%"):
            continue
        if line.startswith("COMMENT"):
            if line.strip() != "COMMENT":
                out.append(_Element("error", 'unexpected content after "COMMENT"', lineno))
            while n < len(lines) and not lines[n].startswith("END_COMMENT"):
                n += 1
            if n >= len(lines):
                out.append(_Element("error", '"COMMENT" without a following "END_COMMENT"',
                                    lineno))
            n += 1
            continue
        if line.startswith("END_COMMENT"):
            out.append(_Element("error", '"END_COMMENT" without a preceding "COMMENT"', lineno))
            continue
        if line.strip():
            out.append(_Element("unknown", line, lineno))
    return out


def _dict_pattern(kind: str) -> str:
    return dict(_STARTS)[kind]


# ---------------------------------------------------------------- markup


def _markup(text: str) -> str:
    """text2qti Markdown as quizgen Markdown: HTML comments out, siunitx converted."""
    return siunitx_to_latex(_HTML_COMMENT.sub("", text)).strip()


# ---------------------------------------------------------------- questions


@dataclass
class _Choice:
    text: str
    correct: bool
    line: int
    feedback: str = ""


@dataclass
class _Question:
    stem: str
    line: int
    label: str
    title: str = ""
    points: float | None = None
    kind: str | None = None  # mctf, multans, shortans, numerical, essay, upload
    choices: list[_Choice] = field(default_factory=list)
    feedback: str = ""
    correct_feedback: str = ""
    incorrect_feedback: str = ""
    solution: str = ""
    numerical: NumericAnswer | None = None
    error: _Error | None = None
    group_points: float | None = None


def _numerical(text: str, line: int) -> NumericAnswer:
    """text2qti's numerical answer forms (its README) as a value and a tolerance."""
    bad = _Error('invalid numerical answer; need "[<min>, <max>]", "<number> +- <margin>" '
                 'or "<integer>"', line)
    try:
        if text.startswith("["):
            if not text.endswith("]") or "," not in text:
                raise bad
            lo, hi = (float(x) for x in text[1:-1].split(",", 1))
            if lo > hi:
                raise _Error('invalid numerical answer: "[<min>, <max>]" needs min <= max', line)
            return NumericAnswer(value=_tidy((lo + hi) / 2), tolerance_abs=_tidy((hi - lo) / 2))
        if "+-" in text:
            num_s, margin_s = text.split("+-", 1)
            margin_s = margin_s.strip()
            percent = margin_s.endswith("%")
            num, margin = float(num_s), float(margin_s.rstrip("%"))
            if margin < 0:
                raise _Error("invalid numerical answer: the margin must not be negative", line)
            if percent:
                return NumericAnswer(value=num, tolerance_rel=margin / 100)
            return NumericAnswer(value=num, tolerance_abs=margin)
        if _INT.match(text):
            return NumericAnswer(value=int(text), tolerance_abs=0)
    except (ValueError, pydantic.ValidationError):
        raise bad from None
    raise bad


class _Parser:
    def __init__(self, filename: str, problems: list[Problem]) -> None:
        self.filename = filename
        self.problems = problems
        self.questions: list[_Question] = []
        self.pending: dict[str, tuple[str, int]] = {}
        self.shuffle: bool | None = None
        self.feedback_is_solution = False
        self.group: list[_Question] | None = None
        self.group_line = 0
        self.group_points: float | None = None

    def warn(self, message: str, line: int) -> None:
        self.problems.append(Problem(message, Location(self.filename, line), "warning"))

    def current(self, what: str, line: int) -> _Question:
        if self.pending:
            raise _Error("expected a question: a question title and/or points were set but "
                         "not used", line)
        if not self.questions:
            raise _Error(f"{what} without a question", line)
        return self.questions[-1]

    def on_error(self, el: _Element) -> None:
        raise _Error(el.text, el.line)

    def feed(self, el: _Element) -> None:
        handler = getattr(self, f"on_{el.kind}", None)
        if handler is None:  # a quiz option quizgen has no place for
            self.on_quiz_option(el)
            return
        handler(el)

    # -- quiz level
    def before_questions(self, el: _Element, what: str) -> None:
        if self.questions:
            raise _Error(f"{what} must come before the questions", el.line)

    def on_quiz_title(self, el: _Element) -> None:
        self.before_questions(el, "the quiz title")
        self.warn(f"quiz title {el.text!r} not kept (quizgen items have no quiz; give the bank "
                  "or the export this title)", el.line)

    def on_quiz_description(self, el: _Element) -> None:
        self.before_questions(el, "the quiz description")
        self.warn("quiz description not kept", el.line)

    def on_shuffle_answers(self, el: _Element) -> None:
        self.before_questions(el, "quiz options")
        if el.text not in _BOOL:
            raise _Error('expected option value "true" or "false"', el.line)
        self.shuffle = _BOOL[el.text]

    def on_feedback_is_solution(self, el: _Element) -> None:
        self.before_questions(el, "quiz options")
        if el.text not in _BOOL:
            raise _Error('expected option value "true" or "false"', el.line)
        self.feedback_is_solution = _BOOL[el.text]

    def on_quiz_option(self, el: _Element) -> None:
        self.before_questions(el, "quiz options")
        if el.text not in _BOOL:
            raise _Error('expected option value "true" or "false"', el.line)
        name = el.kind.replace("_", " ").replace("cant", "can't")
        self.warn(f"quiz option {name!r} not kept (it is a setting of the LMS quiz)", el.line)

    def on_text_title(self, el: _Element) -> None:
        self.warn("text region not imported (quizgen items are questions only)", el.line)

    on_text = on_text_title

    # -- groups
    def on_start_group(self, el: _Element) -> None:
        if self.group is not None:
            raise _Error("question groups cannot be nested", el.line)
        self.group, self.group_line, self.group_points = [], el.line, None

    def on_group_pick(self, el: _Element) -> None:
        if self.group is None or self.group:
            raise _Error("group options must be set at the very start of a group", el.line)
        if not _INT.match(el.text) or int(el.text) < 1:
            raise _Error("pick: needs a positive integer", el.line)
        self.warn(f"the group's random pick of {el.text} is not kept: every question of the "
                  "group is imported (a paper spec's section 'count' picks at random)", el.line)

    on_group_solutions_pick = on_group_pick

    def on_group_points(self, el: _Element) -> None:
        if self.group is None or self.group:
            raise _Error("group options must be set at the very start of a group", el.line)
        self.group_points = _points(el.text, el.line)

    def on_end_group(self, el: _Element) -> None:
        if self.group is None:
            raise _Error("no question group to end", el.line)
        if not self.group:
            raise _Error("a question group needs at least one question", el.line)
        self.group = None

    def on_end_code(self, el: _Element) -> None:
        raise _Error("code closing fence without an opening one", el.line)

    # -- questions
    def on_question_title(self, el: _Element) -> None:
        if "title" in self.pending or "points" in self.pending:
            raise _Error("the title must come first, once, before the points", el.line)
        self.pending["title"] = (el.text, el.line)

    def on_question_points(self, el: _Element) -> None:
        if "points" in self.pending:
            raise _Error("points for the next question have already been set", el.line)
        self.pending["points"] = (el.text, el.line)

    def on_question(self, el: _Element) -> None:
        q = _Question(stem=_markup(el.text), line=el.line, label=el.label)
        title = self.pending.get("title")
        if title is not None:
            q.title = title[0]
            self.warn(f"question title {title[0]!r} not kept (quizgen items have no title)",
                      title[1])
        points = self.pending.get("points")
        self.pending = {}
        if points is not None:
            try:
                q.points = _points(points[0], points[1])
            except _Error as exc:
                q.error = exc
        same = next((o for o in self.questions if o.stem == q.stem), None)
        if same is not None:
            self.warn(f"question {q.label} repeats the text of question {same.label} "
                      "(text2qti refuses duplicate questions)", q.line)
        if self.group is not None:
            if self.group_points is not None:
                q.group_points = self.group_points
            self.group.append(q)
        self.questions.append(q)

    def question_for(self, el: _Element, what: str) -> _Question:
        return self.current(what, el.line)

    def set_kind(self, q: _Question, kind: str, line: int) -> None:
        if q.kind is None:
            q.kind = kind
        elif q.kind != kind:
            names = {"mctf": "multiple choice", "multans": "multiple answers",
                     "shortans": "short answer", "numerical": "numerical", "essay": "essay",
                     "upload": "file upload"}
            raise _Error(f"a {names[q.kind]} question cannot also have a {names[kind]} "
                         "response", line)

    def add_choice(self, el: _Element, kind: str, correct: bool) -> None:
        q = self.question_for(el, "a choice")
        self.set_kind(q, kind, el.line)
        text = _markup(el.text) if kind != "shortans" else el.text.strip()
        if any(c.text == text for c in q.choices):
            raise _Error("duplicate choice for the question", el.line)
        q.choices.append(_Choice(text, correct, el.line))

    def on_mctf_correct(self, el: _Element) -> None:
        self.add_choice(el, "mctf", True)

    def on_mctf_incorrect(self, el: _Element) -> None:
        self.add_choice(el, "mctf", False)

    def on_multans_correct(self, el: _Element) -> None:
        self.add_choice(el, "multans", True)

    def on_multans_incorrect(self, el: _Element) -> None:
        self.add_choice(el, "multans", False)

    def on_shortans(self, el: _Element) -> None:
        self.add_choice(el, "shortans", True)

    def on_numerical(self, el: _Element) -> None:
        q = self.question_for(el, "a numerical answer")
        if q.kind == "numerical":
            raise _Error("the numerical answer is given twice", el.line)
        self.set_kind(q, "numerical", el.line)
        q.numerical = _numerical(el.text.strip(), el.line)

    def on_essay(self, el: _Element) -> None:
        q = self.question_for(el, "an essay response")
        if q.kind == "essay":
            raise _Error("the essay response is given twice", el.line)
        self.set_kind(q, "essay", el.line)

    def on_upload(self, el: _Element) -> None:
        q = self.question_for(el, "an upload response")
        self.set_kind(q, "upload", el.line)

    def on_feedback(self, el: _Element) -> None:
        q = self.question_for(el, "feedback")
        text = _markup(el.text)
        if q.choices:
            if q.kind == "shortans":
                raise _Error("feedback cannot be given for one short answer, only for the "
                             "question", el.line)
            if q.choices[-1].feedback:
                raise _Error("feedback can be given only once", el.line)
            q.choices[-1].feedback = text
            return
        if q.kind is not None:
            raise _Error("question feedback must immediately follow the question", el.line)
        if q.feedback:
            raise _Error("feedback can be given only once", el.line)
        q.feedback = text
        if self.feedback_is_solution:
            q.solution = text

    def on_correct_feedback(self, el: _Element) -> None:
        q = self.question_for(el, "feedback")
        if q.kind is not None or q.correct_feedback:
            raise _Error("correct-answer feedback must follow the question, once", el.line)
        q.correct_feedback = _markup(el.text)

    def on_incorrect_feedback(self, el: _Element) -> None:
        q = self.question_for(el, "feedback")
        if q.kind is not None or q.incorrect_feedback:
            raise _Error("incorrect-answer feedback must follow the question, once", el.line)
        q.incorrect_feedback = _markup(el.text)

    def on_solution(self, el: _Element) -> None:
        q = self.question_for(el, "a solution")
        if self.feedback_is_solution:
            raise _Error('"!" solutions are off when "feedback is solution: true"', el.line)
        if q.kind is not None or q.solution:
            raise _Error("a solution must follow the question, once", el.line)
        q.solution = _markup(el.text)

    def on_unknown(self, el: _Element) -> None:
        if self.pending:
            raise _Error("expected a question: a question title and/or points were set but "
                         "not used", el.line)
        m = _MISSING_SPACE.match(el.text)
        if m is not None:
            raise _Error(f'missing whitespace after "{m.group().strip()}"', el.line)
        m = _MISSING_CONTENT.match(el.text)
        if m is not None:
            raise _Error(f'missing content after "{m.group().strip()}"', el.line)
        raise _Error("unexpected text, or a wrapped line not indented like the text above it: "
                     f"{el.text.strip()[:60]!r}", el.line)


def _choice_feedback(q: _Question, c: _Choice) -> str:
    """What a student choosing ``c`` is shown: its own feedback, then the question's ``+``
    (a correct choice) or ``-`` (a wrong one) feedback, as an LMS shows both."""
    general = q.correct_feedback if c.correct else q.incorrect_feedback
    return "\n\n".join(t for t in (c.feedback, general) if t)


def _tidy(x: float) -> float:
    """A bound's midpoint or half-width without binary noise (1.2599, not 1.2598999…)."""
    return float(f"{x:.12g}")


def _points(text: str, line: int) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if value <= 0 or (value * 2) % 1:
        raise _Error(f"invalid points value {text!r}; need a positive integer or half-integer",
                     line)
    return value


class Text2qtiImporter:
    """``text2qti``: quizzes in text2qti's plain-text format (see the module docstring)."""

    name = "text2qti"
    description = "text2qti quiz text: '1.' questions, 'a)'/'*b)' choices, '...' feedback, '=' answers"

    def __init__(self, *, topic: str = "", language: str = "en", licence: str = "") -> None:
        self.topic = topic
        self.language = language
        self.licence = licence

    def read(self, data: bytes, *, filename: str) -> ImportResult:
        from quizgen.importers.text import MAX_LINE, _decode

        problems: list[Problem] = []
        text = _decode(data, filename, problems)
        lines = text.split("\n")
        if any(len(line) > MAX_LINE for line in lines):
            raise ImportError_(f"{filename}: a line longer than {MAX_LINE} characters")
        return self.read_text(lines, filename, problems)

    def read_text(self, lines: list[str], filename: str, problems: list[Problem]) -> ImportResult:
        result = ImportResult(problems=problems)
        parser = _Parser(filename, problems)
        for el in _elements(lines, problems, filename):
            try:
                parser.feed(el)
            except _Error as exc:
                # a mistake inside a question skips that question; others stand alone
                inside = el.kind in _QUESTION_PARTS and parser.questions and not parser.pending
                if inside and parser.group is not None and not parser.group:
                    inside = False  # right after GROUP: the question before is complete
                if inside:
                    q = parser.questions[-1]
                    q.error = q.error or exc
                else:
                    problems.append(Problem(exc.message, Location(filename, exc.line)))
        if parser.group is not None:
            problems.append(Problem("question group never ended (END_GROUP missing)",
                                    Location(filename, parser.group_line)))
        if parser.pending:
            line = min(ln for _, ln in parser.pending.values())
            problems.append(Problem("question title and/or points without a question",
                                    Location(filename, line)))
        for position, q in enumerate(parser.questions, start=1):
            item = self._item(q, position, parser, filename, problems)
            if item is None:
                result.skipped += 1
            else:
                result.items.append(item)
        if not parser.questions:
            problems.append(Problem("no questions found (expected '1.  question' lines)",
                                    Location(filename, 1)))
        problems.sort(key=lambda p: (p.location.line, p.severity != "error"))
        return result

    def _item(self, q: _Question, position: int, parser: _Parser, filename: str,
              problems: list[Problem]) -> Item | None:
        def error(message: str, line: int | None = None) -> None:
            problems.append(Problem(f"question {q.label}: {message}",
                                    Location(filename, line or q.line)))

        def warn(message: str, line: int | None = None) -> None:
            problems.append(Problem(f"question {q.label}: {message}",
                                    Location(filename, line or q.line), "warning"))

        if q.error is not None:
            error(q.error.message, q.error.line)
            return None
        if q.kind is None:
            error("no response: expected choices, '*' answers, '= answer', '___' or '^^^'")
            return None
        if q.kind == "upload":
            warn("file-upload question skipped (quizgen has no file-upload type)")
            return None
        marks = q.points if q.points is not None else (q.group_points or 1.0)
        common: dict[str, Any] = {
            "stem": q.stem, "marks": marks, "general_feedback": q.feedback,
            "explanation": q.solution, "topic": self.topic, "language": self.language,
            "licence": self.licence,
            "source": Source(document=filename, label=q.label, position=position, line=q.line),
        }
        try:
            item = self._build(q, common, parser.shuffle, warn)
        except _Error as exc:
            error(exc.message, exc.line)
            return None
        except pydantic.ValidationError as exc:
            msgs = "; ".join(str(e.get("msg", "")).removeprefix("Value error, ")
                             for e in exc.errors())
            error(f"not a valid question: {msgs}")
            return None
        return ensure_id(item) if item is not None else None

    def _build(self, q: _Question, common: dict[str, Any], shuffle: bool | None,
               say: Callable[[str], None]) -> Item | None:
        extra: dict[str, Any] = {} if shuffle is None else {"shuffle": shuffle}
        if q.kind in ("mctf", "multans"):
            if len(q.choices) < 2:
                raise _Error("a question needs more than one choice", q.line)
            n_correct = sum(c.correct for c in q.choices)
            if n_correct < 1:
                raise _Error("no choice is marked correct ('*a)' or '[*]')", q.line)
            if q.kind == "mctf" and n_correct > 1:
                raise _Error("only one choice may be marked correct ('*'); use '[*]' for "
                             "multiple answers", q.choices[-1].line)
            texts = [c.text for c in q.choices]
            if q.kind == "mctf" and len(texts) == 2 and all(
                    t in ("true", "True", "false", "False") for t in texts):
                right = next(c for c in q.choices if c.correct)
                fb = {c.text.lower(): _choice_feedback(q, c) for c in q.choices}
                return TrueFalseItem(answer=TrueFalseAnswer(value=right.text.lower() == "true"),
                                     feedback_true=fb.get("true", ""),
                                     feedback_false=fb.get("false", ""),
                                     **common)
            options = [Option(text=c.text, correct=c.correct, feedback=_choice_feedback(q, c))
                       for c in q.choices]
            cls = SingleChoiceItem if q.kind == "mctf" else MultipleChoiceItem
            return cls(options=options, **common, **extra)
        lost = [s for s, t in (("'+' correct-answer", q.correct_feedback),
                               ("'-' incorrect-answer", q.incorrect_feedback)) if t]
        if lost:
            say(f"{' and '.join(lost)} feedback not kept (quizgen keeps feedback per option "
                "and for the question)")
        if q.kind == "shortans":
            return ShortAnswerItem(answer=ShortAnswer(accepted=[c.text for c in q.choices]),
                                   **common)
        if q.kind == "numerical":
            assert q.numerical is not None
            return NumericItem(answer=q.numerical, **common)
        return EssayItem(answer=EssayAnswer(), **common)


TEXT2QTI_IMPORTER = register(Text2qtiImporter())
