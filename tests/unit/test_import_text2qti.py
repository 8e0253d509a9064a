"""Importing text2qti quizzes: every construct of its documented format, checked against
text2qti itself (its parser, and its QTI output read back by quizgen's Canvas importer)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
from tests.support import require

from quizgen.domain.items import Item
from quizgen.importers.registry import ImportResult, get_importer

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "text2qti"
EVERY = FIXTURES / "every-construct.txt"
MISTAKES = FIXTURES / "mistakes.txt"

TYPES = {  # text2qti's question types → quizgen's (file upload has no counterpart)
    "multiple_choice_question": "single_choice",
    "true_false_question": "true_false",
    "multiple_answers_question": "multiple_choice",
    "numerical_question": "numeric",
    "short_answer_question": "short_answer",
    "essay_question": "essay",
}


def _read(path: Path, fmt: str = "text") -> ImportResult:
    return get_importer(fmt).read(path.read_bytes(), filename=path.name)


def _norm(text: str | None) -> str:
    return re.sub(r"\s+", " ", re.sub(r"<!--.*?-->", "", text or "", flags=re.S)).strip()


def _text2qti_quiz(path: Path) -> Any:
    try:
        from text2qti.config import Config
        from text2qti.quiz import Quiz
    except ImportError:
        require(False, "the text2qti package is not installed (pip install text2qti)")
    config = Config()
    config.load()
    return Quiz(path.read_text(encoding="utf-8"), config=config, source_name=path.name,
                resource_path=str(path.parent))


def _reference_questions(quiz: Any) -> list[tuple[Any, float]]:
    """text2qti's questions in order, each with the points it is worth (a group's points
    per question for grouped ones)."""
    from text2qti.quiz import GroupEnd, GroupStart, Question

    out: list[tuple[Any, float]] = []
    group_points: float | None = None
    for x in quiz.questions_and_delims:
        if isinstance(x, GroupStart):
            group_points = x.group.points_per_question
        elif isinstance(x, GroupEnd):
            group_points = None
        elif isinstance(x, Question):
            out.append((x, group_points if group_points is not None else x.points_possible))
    return out


def _interval(item: Item) -> tuple[float, float]:
    a = item.answer  # type: ignore[union-attr]
    tol = a.tolerance()
    return a.value - tol, a.value + tol


def _compare_with_reference(items: list[Item], quiz: Any) -> None:
    expected = [(q, pts) for q, pts in _reference_questions(quiz) if q.type in TYPES]
    assert len(items) == len(expected)
    for item, (q, points) in zip(items, expected, strict=True):
        where = f"question at line {q.linenum_start}: {q.question_raw[:40]!r}"
        assert item.type == TYPES[q.type], where
        if "\\SI" not in q.question_raw and "\\num" not in q.question_raw:
            assert _norm(item.stem) == _norm(q.question_raw), where
        assert item.marks == pytest.approx(points), where
        assert _norm(item.general_feedback) == _norm(q.feedback_raw), where
        assert _norm(item.explanation) == _norm(q.solution), where
        if item.type in ("single_choice", "multiple_choice"):
            got = [(o.correct, o.feedback) for o in item.options]  # type: ignore[union-attr]
            want = []
            for c in q.choices:
                extra = q.correct_feedback_raw if c.correct else q.incorrect_feedback_raw
                want.append((c.correct, "\n\n".join(t for t in (c.feedback_raw, extra) if t)))
            assert got == want, where
            for o, c in zip(item.options, q.choices, strict=True):  # type: ignore[union-attr]
                if "\\SI" not in c.choice_raw:
                    assert _norm(o.text) == _norm(c.choice_raw), where
        elif item.type == "true_false":
            correct = next(c for c in q.choices if c.correct)
            assert item.answer.value == (correct.choice_raw.lower() == "true"), where  # type: ignore[union-attr]
        elif item.type == "numeric":
            lo, hi = _interval(item)
            assert (lo, hi) == (pytest.approx(q.numerical_min), pytest.approx(q.numerical_max))
        elif item.type == "short_answer":
            assert item.answer.accepted == [c.choice_raw for c in q.choices], where  # type: ignore[union-attr]


# ---------------------------------------------------------------- every construct


def test_the_text_importer_detects_text2qti_and_imports_every_question_type() -> None:
    result = _read(EVERY)
    assert result.ok, [str(p) for p in result.errors]
    assert [i.type for i in result.items] == [
        "single_choice", "single_choice", "true_false", "multiple_choice", "numeric",
        "numeric", "numeric", "numeric", "short_answer", "essay", "single_choice",
        "single_choice", "true_false"]
    assert [i.source.label for i in result.items] == [  # type: ignore[union-attr]
        "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "12", "13", "14"]
    direct = _read(EVERY, "text2qti")
    assert [i.model_dump() for i in direct.items] == [i.model_dump() for i in result.items]


def test_each_construct_lands_where_quizgen_keeps_it() -> None:
    items = {i.source.label: i for i in _read(EVERY).items}  # type: ignore[union-attr]
    q1 = items["1"]
    assert q1.marks == 2 and q1.general_feedback == "General question feedback."
    assert [o.feedback for o in q1.options] == [  # type: ignore[union-attr]
        "Feedback for this particular answer.\n\nFeedback for incorrect answer.",
        "Feedback for this particular answer too.\n\nFeedback for incorrect answer.",
        "Well done.\n\nFeedback for correct answer."]
    assert q1.shuffle is True  # type: ignore[union-attr]  # "shuffle answers: true"
    q2 = items["2"]
    assert q2.stem.count("\n\n") == 1 and "$T = \\frac{1}{2} m v^2$" in q2.stem
    assert q2.options[0].text == (  # type: ignore[union-attr]
        "Correct answer.\n\nCorrect answer continued, so indentation.")
    assert "$9.81\\,\\mathrm{m/s^2}$" in q2.options[2].text  # type: ignore[union-attr]
    assert items["3"].answer.value is True  # type: ignore[union-attr]
    assert items["3"].feedback_false.startswith("Not when")  # type: ignore[union-attr]
    assert [o.correct for o in items["4"].options] == [  # type: ignore[union-attr]
        False, True, True, False]
    assert _interval(items["5"]) == (pytest.approx(1.4141), pytest.approx(1.4143))
    assert _interval(items["6"]) == (pytest.approx(1.2598), pytest.approx(1.26))
    assert _interval(items["7"]) == (7, 7)
    assert items["8"].answer.tolerance_rel == pytest.approx(0.02)  # type: ignore[union-attr]
    assert items["9"].answer.accepted == [  # type: ignore[union-attr]
        "Santa", "Santa Claus", "Father Christmas"]
    assert items["10"].explanation.startswith("The essay should state")
    assert items["12"].marks == items["13"].marks == 3  # points per question of the group
    assert items["14"].marks == 1.5 and "<!--" not in items["14"].stem


def test_what_cannot_be_carried_is_reported_at_its_line() -> None:
    result = _read(EVERY)
    warnings = {(p.location.line, p.message.split(" (")[0]) for p in result.warnings}
    assert warnings == {
        (2, "quiz title 'Mechanics warm-up' not kept"),
        (3, "quiz description not kept"),
        (6, "quiz option 'show correct answers' not kept"),
        (7, "quiz option 'one question at a time' not kept"),
        (8, "quiz option \"can't go back\" not kept"),
        (10, "question title 'An addition question' not kept"),
        (68, "question 11: file-upload question skipped"),
        (72, "text region not imported"),
        (73, "text region not imported"),
        (76, "the group's random pick of 1 is not kept: every question of the group is "
             "imported"),
    }
    assert result.skipped == 1


def test_mistakes_are_reported_and_the_good_questions_still_import() -> None:
    result = _read(MISTAKES)
    errors = {(p.location.line, p.message) for p in result.errors}
    assert any(line == 3 and "only one choice may be marked correct" in m
               for line, m in errors), errors
    assert any(line == 6 and "not indented like the text above" in m for line, m in errors)
    assert any(line == 11 and "invalid numerical answer" in m for line, m in errors)
    assert any(line == 13 and "no response" in m for line, m in errors)
    assert [i.source.label for i in result.items] == ["5", "6"]  # type: ignore[union-attr]
    assert any(p.location.line == 19 and "code block not run" in p.message
               for p in result.warnings)


def _two_hundred(tmp_path: Path) -> Path:
    """A 200-question quiz mixing choices, multiple answers, short and numerical answers."""
    lines = ["Quiz title: Two hundred", ""]
    for n in range(1, 201):
        kind = n % 5
        lines.append(f"{n}.  Question {n}: what is {n} + {n}?")
        if kind == 0:
            lines += [f"=   {2 * n}"]
        elif kind == 1:
            lines += [f"a)  {2 * n - 1}", f"*b) {2 * n}", f"c)  {2 * n + 1}", "... Add them."]
        elif kind == 2:
            lines += [f"[*] {2 * n}", f"[*] {n} * 2", f"[ ] {n}"]
        elif kind == 3:
            lines += [f"*   {2 * n}", f"*   {'two times'} {n}"]
        else:
            lines += [f"=   {2 * n} +- 0.5"]
        lines.append("")
    path = tmp_path / "two-hundred.txt"
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def test_a_two_hundred_question_quiz_imports_whole(tmp_path: Path) -> None:
    result = _read(_two_hundred(tmp_path))
    assert result.ok and len(result.items) == 200
    assert len({i.id for i in result.items}) == 200


# ---------------------------------------------------------------- against text2qti itself


@pytest.mark.parametrize("name", ["every-construct.txt", "two-hundred"])
def test_the_same_questions_as_text2qti_parses(name: str, tmp_path: Path) -> None:
    path = _two_hundred(tmp_path) if name == "two-hundred" else FIXTURES / name
    quiz = _text2qti_quiz(path)
    _compare_with_reference(_read(path).items, quiz)


def test_the_same_questions_as_text2qti_writes_to_qti(tmp_path: Path) -> None:
    """text2qti's QTI package, read by quizgen's Canvas importer: the same questions, keys
    and accepted intervals as the direct import."""
    quiz = _text2qti_quiz(EVERY)
    from text2qti.qti import QTI

    package = tmp_path / "quiz.zip"
    QTI(quiz).save(package)
    via_qti = get_importer("canvas-qti").read(package.read_bytes(), filename=package.name)
    direct = _read(EVERY).items
    assert [i.type for i in via_qti.items] == [i.type for i in direct]
    for a, b in zip(direct, via_qti.items, strict=True):
        if a.type in ("single_choice", "multiple_choice"):
            assert [o.correct for o in a.options] == [  # type: ignore[union-attr]
                o.correct for o in b.options]  # type: ignore[union-attr]
            assert len(a.options) == len(b.options)  # type: ignore[union-attr]
        elif a.type == "numeric":
            lo_a, hi_a = _interval(a)
            lo_b, hi_b = _interval(b)
            assert (lo_a, hi_a) == (pytest.approx(lo_b, abs=1e-4), pytest.approx(hi_b, abs=1e-4))
        elif a.type == "short_answer":
            assert a.answer.accepted == b.answer.accepted  # type: ignore[union-attr]
        elif a.type == "true_false":
            assert a.answer.value == b.answer.value  # type: ignore[union-attr]


@pytest.mark.parametrize(("text", "latex"), [
    (r"\num{1.23e5}", r"$1.23\times 10^{5}$"),
    (r"\si{N.m}", r"$\mathrm{N\cdot m}$"),
    (r"\SI{9.81}{m/s^2} down", r"$9.81\,\mathrm{m/s^2}$ down"),
    (r"$F = \SI{2}{\micro N}$", r"$F = 2\,\mu\mathrm{N}$"),
    (r"\SI{1e-3}{\ohm}", r"$10^{-3}\,\Omega$"),
    ("no units here", "no units here"),
])
def test_siunitx_notation_becomes_plain_latex(text: str, latex: str) -> None:
    from quizgen.importers.siunitx import siunitx_to_latex

    assert siunitx_to_latex(text) == latex
