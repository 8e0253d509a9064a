"""Blackboard importer: the tab-delimited upload file and the Blackboard 6 ``<POOL>`` export.

Tab-delimited: MC, MA, TF, NUM, FIB, MAT, ESS lines (other kinds — ORD, FIL, JUMBLED_SENTENCE,
FIB_PLUS, QUIZ_BOWL, OP — are skipped and reported with their line). ``<POOL>`` XML (read
through :mod:`quizgen.importers.safexml`): true/false, multiple choice/answer, matching,
essay and fill-in-the-blank; other question classes are reported.
"""

from __future__ import annotations

from typing import Any

import pydantic
from lxml import etree

from quizgen.domain.items import parse_built_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import (
    MediaImportResult,
    UsedIds,
    first_error,
    html_to_markdown,
    source_line,
    unique_id,
)
from quizgen.importers.registry import register
from quizgen.importers.safexml import parse_xml, read_text


def _md(html: str) -> str:
    return html_to_markdown(html)


def _tab_item(fields: list[str]) -> dict[str, Any] | str:
    kind = fields[0].strip().upper()
    stem = _md(fields[1]) if len(fields) > 1 else ""
    rest = [f for f in fields[2:]]
    while rest and not rest[-1].strip():
        rest.pop()
    if kind in ("MC", "MA"):
        if len(rest) % 2:
            return "answers and correct/incorrect flags do not pair up"
        options = [
            {"text": _md(rest[i]), "correct": rest[i + 1].strip().lower() == "correct"}
            for i in range(0, len(rest), 2)
        ]
        return {"type": "single_choice" if kind == "MC" else "multiple_choice", "stem": stem,
                "options": options}
    if kind == "TF":
        word = rest[0].strip().lower() if rest else ""
        if word not in ("true", "false"):
            return f"TF answer {word!r} is neither true nor false"
        return {"type": "true_false", "stem": stem, "answer": {"value": word == "true"}}
    if kind == "NUM":
        if not rest:
            return "NUM line has no answer"
        answer: dict[str, Any] = {"value": float(rest[0])}
        if len(rest) > 1 and rest[1].strip() and float(rest[1]) > 0:
            answer["tolerance_abs"] = abs(float(rest[1]))
        return {"type": "numeric", "stem": stem, "answer": answer}
    if kind == "FIB":
        return {"type": "short_answer", "stem": stem,
                "answer": {"accepted": [r.strip() for r in rest if r.strip()]}}
    if kind == "MAT":
        if len(rest) % 2:
            return "MAT prompts and matches do not pair up"
        pairs = [{"prompt": _md(rest[i]), "match": _md(rest[i + 1])} for i in range(0, len(rest), 2)]
        return {"type": "matching", "stem": stem, "answer": {"pairs": pairs}}
    if kind == "ESS":
        data: dict[str, Any] = {"type": "essay", "stem": stem}
        if rest and rest[0].strip():
            data["answer"] = {"grader_info": _md(rest[0])}
        return data
    return f"question kind {kind!r} is not supported; skipped"


def _read_tab(text: str, filename: str, result: MediaImportResult) -> None:
    seen: set[str] = UsedIds()
    for n, line in enumerate(text.split("\n"), 1):
        if not line.strip():
            continue
        fields = line.split("\t")
        try:
            data = _tab_item(fields)
            if isinstance(data, str):
                raise ValueError(data)
            result.items.append(unique_id(ensure_id(parse_built_item(data)), seen))
        except pydantic.ValidationError as exc:
            result.skipped += 1
            result.problems.append(Problem(f"cannot be imported: {first_error(exc)}",
                                           Location(filename, n)))
        except ValueError as exc:
            result.skipped += 1
            result.problems.append(Problem(str(exc), Location(filename, n)))


def _text(el: etree._Element | None) -> str:
    if el is None:
        return ""
    t = el.find("TEXT")
    return (t.text or "") if t is not None else (el.text or "")


def _pool_item(q: etree._Element) -> dict[str, Any] | str:
    cls = q.tag
    stem = _md(_text(q.find("BODY")))
    answers = q.findall("ANSWER")
    grad = q.find("GRADABLE")
    correct_ids = [c.get("answer_id") for c in grad.findall("CORRECTANSWER")] if grad is not None else []
    fb_ok = (grad.findtext("FEEDBACK_WHEN_CORRECT") or "") if grad is not None else ""
    fb_bad = (grad.findtext("FEEDBACK_WHEN_INCORRECT") or "") if grad is not None else ""
    data: dict[str, Any] = {"stem": stem}
    if q.get("id"):
        data["id"] = q.get("id")
    if cls == "QUESTION_TRUEFALSE":
        value = any(_text(a).strip().lower() == "true" for a in answers if a.get("id") in correct_ids)
        data.update(type="true_false", answer={"value": value})
        right, wrong = _md(fb_ok), _md(fb_bad)
        fb_true, fb_false = (right, wrong) if value else (wrong, right)
        if fb_true:
            data["feedback_true"] = fb_true
        if fb_false:
            data["feedback_false"] = fb_false
        return data
    if cls in ("QUESTION_MULTIPLECHOICE", "QUESTION_MULTIPLEANSWER"):
        opts = [{"text": _md(_text(a)), "correct": a.get("id") in correct_ids} for a in answers]
        data.update(type="single_choice" if cls == "QUESTION_MULTIPLECHOICE" else "multiple_choice",
                    options=opts)
        if fb_bad:
            data["general_feedback"] = _md(fb_bad)
        return data
    if cls == "QUESTION_MATCH":
        choices = {c.get("id"): _md(_text(c)) for c in q.findall("CHOICE")}
        pairs_by = {c.get("answer_id"): c.get("choice_id") for c in (grad.findall("CORRECTANSWER") if grad is not None else [])}
        pairs = [{"prompt": _md(_text(a)), "match": choices.get(pairs_by.get(a.get("id")), "")}
                 for a in answers]
        used = set(pairs_by.values())
        data.update(type="matching", answer={
            "pairs": pairs, "distractors": [t for cid, t in choices.items() if cid not in used]})
        return data
    if cls == "QUESTION_ESSAY":
        data.update(type="essay")
        model = _md(_text(answers[0])) if answers else ""
        if model:
            data["answer"] = {"grader_info": model}
        return data
    if cls == "QUESTION_FILLINBLANK":
        data.update(type="short_answer",
                    answer={"accepted": [_text(a).strip() for a in answers if _text(a).strip()]})
        return data
    return f"question class {cls!r} is not supported; skipped"


def _read_pool(root: etree._Element, filename: str, result: MediaImportResult) -> None:
    seen: set[str] = UsedIds()
    for q in root:
        if not isinstance(q.tag, str) or not q.tag.startswith("QUESTION_"):
            continue
        line = source_line(q)
        try:
            data = _pool_item(q)
            if isinstance(data, str):
                raise ValueError(data)
            result.items.append(unique_id(ensure_id(parse_built_item(data)), seen))
        except pydantic.ValidationError as exc:
            result.skipped += 1
            result.problems.append(Problem(f"{q.tag} cannot be imported: {first_error(exc)}",
                                           Location(filename, line)))
        except ValueError as exc:
            result.skipped += 1
            result.problems.append(Problem(str(exc), Location(filename, line), "warning"))


class BlackboardImporter:
    name = "blackboard"
    description = "Blackboard tab-delimited upload file or Blackboard 6 <POOL> export"

    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        result = MediaImportResult()
        head = data[:512].lstrip(b"\xef\xbb\xbf \t\r\n")
        if head.startswith(b"<"):
            root = parse_xml(data, filename=filename)
            if root.tag != "POOL":
                raise ImportError_(f"{filename}: not a Blackboard pool (root <{root.tag}>)")
            _read_pool(root, filename, result)
        else:
            _read_tab(read_text(data, filename=filename).lstrip("\ufeff"), filename, result)
        return result


register(BlackboardImporter())
