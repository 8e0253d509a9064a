"""Moodle XML importer: multichoice, truefalse, numerical, shortanswer, matching, essay.

Every other question type (cloze, calculated*, description, ddwtos, gapselect, plugin types
such as STACK) is skipped and reported with its line; the rest imports. Text comes back as
Markdown + ``$…$`` (HTML converted, ``\\( \\)``/``\\[ \\]``/``$$`` TeX kept as math). Embedded
``<file encoding="base64">`` media and Moodle 1.9 ``<image_base64>`` become item assets
(``media/<hash>-<name>``) whose bytes are in :attr:`MediaImportResult.assets`.
"""

from __future__ import annotations

import base64
import binascii
import urllib.parse
from typing import Any

import pydantic
from lxml import etree

from quizgen.domain import Item
from quizgen.domain.items import parse_built_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import (
    MediaImportResult,
    UsedIds,
    first_error,
    html_to_markdown_found,
    media_name,
    media_type_of,
    plain_to_markdown,
    source_line,
    split_category,
    split_feedback_html,
    unique_id,
)
from quizgen.gc_pause import gc_paused
from quizgen.importers.registry import register
from quizgen.importers.safexml import parse_xml

SUPPORTED = {"multichoice", "truefalse", "numerical", "shortanswer", "matching", "essay"}
_BLOOM = {"remember", "understand", "apply", "analyze", "evaluate", "create"}
_COMBINED = ("correctfeedback", "partiallycorrectfeedback", "incorrectfeedback")


def _child(el: etree._Element, tag: str) -> etree._Element | None:
    """``el.find(tag)``: the first child named ``tag`` (un-namespaced, as find's plain name).

    A loop over the few children of a text or answer element is three times faster than
    ``find``, which goes through ElementPath (the question's own children are indexed)."""
    for c in el:
        if c.tag == tag:
            return c
    return None


def _children(el: etree._Element, tag: str) -> list[etree._Element]:
    return list(el.iterchildren(tag))


def _value(el: etree._Element, tag: str, default: str = "") -> str:
    return _stripped(_child(el, tag), default)


def _stripped(el: etree._Element | None, default: str) -> str:
    return default if el is None else (el.text or "").strip()


def _raw_text(el: etree._Element | None) -> tuple[str, str]:
    """(text, format) of a Moodle text element (``<x format=…><text>…</text></x>``)."""
    if el is None:
        return "", "html"
    for t in el:  # its <text> (:func:`_child`, inline: some ten calls per question)
        if t.tag == "text":
            text = t.text or ""
            if len(t):  # HTML written as XML elements rather than escaped or CDATA
                text += "".join(etree.tostring(c, encoding="unicode", with_tail=True) for c in t)
            return text, (el.get("format") or "html")
    return el.text or "", (el.get("format") or "html")


def _has_text(el: etree._Element | None) -> bool:
    """Whether :func:`_raw_text` of ``el`` holds more than white space."""
    if el is None:
        return False
    for t in el:
        if t.tag == "text":  # elements in it are text once serialised
            return len(t) > 0 or bool((t.text or "").strip())
    return bool((el.text or "").strip())


def _truthy(value: str, default: bool) -> bool:
    v = value.strip().lower()
    if not v:
        return default
    return v in ("1", "true", "yes")


class _QuestionReader:
    def __init__(self, q: etree._Element, filename: str, result: MediaImportResult) -> None:
        self.q = q
        self.filename = filename
        self.result = result
        self.assets: list[dict[str, str]] = []
        self.files: dict[str, bytes] = {}
        # first child element per tag, indexed once: a question looks up some fifteen of them
        self.firsts: dict[str, etree._Element] = {}
        for c in q:
            tag = c.tag
            if isinstance(tag, str):
                self.firsts.setdefault(tag, c)
        for f in q.iter("file"):
            name = f.get("name") or ""
            if (f.get("encoding") or "").lower() == "base64" and name:
                try:
                    self.files[name] = base64.b64decode("".join((f.text or "").split()), validate=False)
                except (binascii.Error, ValueError):
                    self.warn(f"embedded file {name!r} is not valid base64; skipped", f)

    def child(self, tag: str) -> etree._Element | None:
        """The question's first child element ``tag`` (as ``_child(q, tag)``)."""
        return self.firsts.get(tag)

    def children(self, tag: str) -> list[etree._Element]:
        return _children(self.q, tag)

    def value(self, tag: str, default: str = "") -> str:
        return _stripped(self.child(tag), default)

    def warn(self, message: str, el: etree._Element | None = None) -> None:
        line = source_line(el if el is not None else self.q)
        self.result.problems.append(Problem(message, Location(self.filename, line), "warning"))

    def _add_media(self, name: str, data: bytes, alt: str) -> None:
        path = media_name(name, data)
        self.result.assets[path] = data
        if all(a["path"] != path for a in self.assets):
            self.assets.append({"path": path, "media_type": media_type_of(name), "alt": alt})

    def text(self, el: etree._Element | None) -> str:
        raw, fmt = _raw_text(el)
        return self.text_of(raw, fmt, el)

    def text_of(self, raw: str, fmt: str, el: etree._Element | None) -> str:
        """:meth:`text` of ``el`` whose :func:`_raw_text` is (``raw``, ``fmt``)."""
        if fmt == "markdown":
            return raw.strip()
        if fmt == "plain_text":
            return plain_to_markdown(raw.strip())
        if fmt == "moodle_auto_format" and "<" not in raw:
            raw = raw.replace("\n", "<br/>")
        md, found = html_to_markdown_found(raw)
        for src, alt in found:
            self.image(src, alt, el)
        return md

    def image(self, src: str, alt: str, el: etree._Element | None) -> None:
        if src.startswith("@@PLUGINFILE@@/"):
            name = urllib.parse.unquote(src[len("@@PLUGINFILE@@/") :])
            data = self.files.get(name)
            if data is None:
                self.warn(f"image {name!r} is referenced but not embedded", el)
                return
            self._add_media(name, data, alt)
        elif src.startswith("data:") and ";base64," in src:
            head, b64 = src.split(";base64,", 1)
            try:
                data = base64.b64decode(b64)
            except (binascii.Error, ValueError):
                self.warn("data: image is not valid base64; skipped", el)
                return
            ext = head[5:].split("/")[-1] or "bin"
            self._add_media(f"image.{ext}", data, alt)
        else:
            self.warn(f"external image {src!r} not imported", el)

    def legacy_image(self) -> None:
        name = self.value("image")
        b64 = self.value("image_base64")
        if name and b64:
            try:
                self._add_media(name, base64.b64decode("".join(b64.split())), "")
            except (binascii.Error, ValueError):
                self.warn(f"legacy image {name!r} is not valid base64; skipped")

    def feedback(self, parent: etree._Element) -> str:
        return self.text(_child(parent, "feedback"))


def _common(r: _QuestionReader, topic: str) -> dict[str, Any]:
    data: dict[str, Any] = {"stem": r.text(r.child("questiontext"))}
    r.legacy_image()
    gf_el = r.child("generalfeedback")
    raw, gf_format = _raw_text(gf_el)
    split = split_feedback_html(raw)
    if split is not None:
        general, solution = split
        if general:
            data["general_feedback"] = general
        if solution:
            data["explanation"] = solution
    else:
        expl = r.text_of(raw, gf_format, gf_el)
        if expl:
            data["explanation"] = expl
    combined = [t for t in _COMBINED if _has_text(r.child(t))]
    if combined:
        r.warn("combined feedback (" + ", ".join(combined) + ") is not kept")
    if "hint" in r.firsts:
        hints = [h for h in r.children("hint") if _has_text(h)]
        if hints:
            r.warn(f"{len(hints)} hint(s) for interactive mode are not kept")
    grade = r.value("defaultgrade")
    if grade:
        try:
            data["marks"] = max(0.0, float(grade))
        except ValueError:
            r.warn(f"defaultgrade {grade!r} is not a number; 1 assumed")
    idnumber = r.value("idnumber")
    if idnumber:
        data["id"] = idnumber
    if topic:
        data["topic"] = topic
    tags: list[str] = []
    tags_el = r.child("tags")
    for t in tags_el.iterchildren("tag") if tags_el is not None else ():
        text = _value(t, "text")
        if text.startswith("quizgen-"):
            kind, _, value = text.partition(":")
            if kind == "quizgen-difficulty" and value.isdigit():
                data["difficulty"] = int(value)
                continue
            if kind == "quizgen-bloom" and value in _BLOOM:
                data["bloom"] = value
                continue
        if text:
            tags.append(text)
    if tags:
        data["tags"] = tags
    return data


def _fraction(a: etree._Element) -> float:
    try:
        return float(a.get("fraction") or 0)
    except ValueError:
        return 0.0


def _multichoice(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    single = _truthy(r.value("single", "true"), True)
    data["shuffle"] = _truthy(r.value("shuffleanswers", "true"), True)
    options: list[dict[str, Any]] = []
    for a in r.children("answer"):
        frac = _fraction(a)
        opt: dict[str, Any] = {"text": r.text(a), "correct": frac > 0}
        fb = r.feedback(a)
        if fb:
            opt["feedback"] = fb
        if single:
            if 0 < frac < 100:
                opt["correct"] = frac >= 99.99
                if not opt["correct"]:
                    r.warn(f"partial credit {frac:g} % on a single-answer option is not kept")
            elif frac < 0:
                opt["fraction"] = frac
        else:
            opt["fraction"] = frac
        options.append(opt)
    if single and sum(o["correct"] for o in options) != 1:
        single = False
        for o, a in zip(options, r.children("answer"), strict=True):
            o["fraction"] = _fraction(a)
    if not single:
        correct = [o for o in options if o["correct"]]
        total = sum(o["fraction"] for o in correct)
        if correct and abs(total - 100) > 0.01:
            for o in correct:  # Moodle allows 99.99999 = 3 × 33.33333; rescale to exactly 100
                o["fraction"] = o["fraction"] * 100 / total
            if abs(total - 100) > 0.1:
                r.warn(f"the correct options' grades sum to {total:g} %; rescaled to 100 %")
        if correct and len(correct) > 0:
            share = 100 / len(correct)
            if all(abs(o["fraction"] - share) < 1e-3 for o in correct) and all(
                abs(o["fraction"] + share) < 1e-3 for o in options if not o["correct"]
            ):
                for o in options:
                    o.pop("fraction")  # the model's default shares
    data["type"] = "single_choice" if single else "multiple_choice"
    data["options"] = options
    return data


def _truefalse(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    value: bool | None = None
    for a in r.children("answer"):
        raw, _ = _raw_text(a)
        word = raw.strip().lower()
        is_true = word in ("true", "1", "yes", "vrai", "wahr")
        fb = r.feedback(a)
        if fb:
            data["feedback_true" if is_true else "feedback_false"] = fb
        if _fraction(a) > 0:
            value = is_true
    if value is None:
        raise ValueError("no answer is marked correct")
    data["type"] = "true_false"
    data["answer"] = {"value": value}
    return data


def _numerical(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    answers = [a for a in r.children("answer") if _fraction(a) >= 100]
    if not answers:
        raise ValueError("no answer with 100 % grade")
    a = answers[0]
    raw, _ = _raw_text(a)
    if raw.strip() == "*":
        raise ValueError("the only full-credit answer is the '*' wildcard")
    answer: dict[str, Any] = {"value": float(raw.strip())}
    tol = _value(a, "tolerance")
    if tol and float(tol) > 0:
        answer["tolerance_abs"] = abs(float(tol))
    partial = [x for x in r.children("answer") if 0 < _fraction(x) < 100]
    if len(answers) > 1 or partial:
        r.warn("further numerical answers (alternatives or partial credit) are not kept")
    units_el = r.child("units")
    if units_el is not None:
        units = _children(units_el, "unit")
        base = [u for u in units if _value(u, "multiplier") in ("1", "1.0", "1.0000000")]
        if base:
            answer["unit"] = _value(base[0], "unit_name")
        if len(units) > len(base[:1]):
            r.warn("alternative units with multipliers are not kept")
    fb = r.feedback(a)
    if fb:
        data.setdefault("general_feedback", fb)
    data["type"] = "numeric"
    data["answer"] = answer
    return data


def _shortanswer(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    accepted: list[str] = []
    for a in r.children("answer"):
        if _fraction(a) < 100:
            if _fraction(a) > 0:
                r.warn("a short answer with partial credit is not kept", a)
            continue
        raw, _ = _raw_text(a)
        text = raw.strip()
        if "*" in text.replace("\\*", ""):
            r.warn(f"wildcard answer {text!r} kept literally (wildcards are not supported)", a)
        accepted.append(text.replace("\\*", "*"))
    if not accepted:
        raise ValueError("no answer with 100 % grade")
    data["type"] = "short_answer"
    data["answer"] = {
        "accepted": accepted,
        "case_sensitive": _truthy(r.value("usecase", "0"), False),
    }
    return data


def _matching(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    pairs: list[dict[str, str]] = []
    distractors: list[str] = []
    for sq in r.children("subquestion"):
        prompt = r.text(sq)
        ans = _child(sq, "answer")
        match = _value(ans, "text") if ans is not None else ""
        if not match:
            continue
        if prompt.strip():
            pairs.append({"prompt": prompt, "match": match})
        else:
            distractors.append(match)
    data["type"] = "matching"
    data["shuffle"] = _truthy(r.value("shuffleanswers", "true"), True)
    data["answer"] = {"pairs": pairs, "distractors": distractors}
    return data


def _int_or_none(text: str) -> int | None:
    return int(text) if text.strip().isdigit() else None


def _essay(r: _QuestionReader, data: dict[str, Any]) -> dict[str, Any]:
    answer: dict[str, Any] = {
        "grader_info": r.text(r.child("graderinfo")),
        "response_template": r.text(r.child("responsetemplate")),
    }
    for key, tag in (("min_words", "minwordlimit"), ("max_words", "maxwordlimit")):
        v = _int_or_none(r.value(tag))
        if v:
            answer[key] = v
    if r.value("attachments", "0") not in ("", "0"):
        r.warn("file attachments for essay responses are not kept")
    data["type"] = "essay"
    data["answer"] = answer
    return data


_READERS = {
    "multichoice": _multichoice,
    "truefalse": _truefalse,
    "numerical": _numerical,
    "shortanswer": _shortanswer,
    "matching": _matching,
    "essay": _essay,
}


class MoodleXmlImporter:
    name = "moodle-xml"
    description = "Moodle XML question bank (multichoice, truefalse, numerical, shortanswer, matching, essay)"

    @gc_paused()
    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        root = parse_xml(data, filename=filename)
        if root.tag != "quiz":
            raise ImportError_(f"{filename}: not Moodle XML (root element <{root.tag}>, not <quiz>)")
        result = MediaImportResult()
        topic = ""
        seen: set[str] = UsedIds()
        for q in root:
            if q.tag != "question":
                continue
            topic = self._question(q, filename, topic, result, seen)
            # Its nodes are freed now, a few at a time while they are in the cache: the whole
            # tree freed at the end cost the allocator a pass over every node at once.
            q.clear()
        return result

    @staticmethod
    def _question(q: etree._Element, filename: str, topic: str, result: MediaImportResult,
                  seen: set[str]) -> str:
        """Read question ``q`` into ``result``; returns the topic for the questions after
        it (a category question sets it)."""
        qtype = q.get("type") or ""
        line = source_line(q)
        if qtype == "category":
            cat = _child(q, "category")
            path = _value(cat, "text") if cat is not None else ""
            return "/".join(split_category(path))
        if qtype not in SUPPORTED:
            result.skipped += 1
            result.problems.append(
                Problem(f"question type {qtype!r} is not supported; skipped",
                        Location(filename, line), "warning")
            )
            return topic
        reader = _QuestionReader(q, filename, result)
        try:
            item_data = _READERS[qtype](reader, _common(reader, topic))
            if reader.assets:
                item_data["assets"] = reader.assets
            item: Item = unique_id(ensure_id(parse_built_item(item_data)), seen)
        except (ValueError, pydantic.ValidationError) as exc:
            result.skipped += 1
            msg = (
                first_error(exc)
                if isinstance(exc, pydantic.ValidationError)
                else str(exc).splitlines()[0]
            )
            result.problems.append(
                Problem(f"{qtype} question cannot be imported: {msg}", Location(filename, line))
            )
            return topic
        result.items.append(item)
        return topic


register(MoodleXmlImporter())
