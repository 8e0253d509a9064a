"""GIFT importer (Moodle's rules): MC, multiple answers, true/false, short answer, numerical,
matching, essay; missing-word questions keep a blank in the stem.

Escapes (``\\~ \\= \\# \\{ \\} \\: \\\\`` and ``\\n``) are replaced by placeholders before the
structure is parsed, as Moodle does. The comment lines of a question carry its idnumber and
tags as Moodle writes them (``// [id:…] [tag:…]``); they are read as Moodle reads them.
``data:`` images (how GIFT carries figures) become the item's assets. Descriptions (no answer block) and unparseable blocks are
skipped and reported with their line; the rest imports.
"""

from __future__ import annotations

import base64
import binascii
import re
import urllib.parse
from functools import lru_cache
from typing import Any

import pydantic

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
    split_category,
    split_feedback_html,
    unique_id,
)
from quizgen.gc_pause import gc_paused
from quizgen.importers.registry import register
from quizgen.importers.safexml import is_zip, read_text, read_zip

_ESC = {"\\\\": "\ue000", "\\~": "\ue001", "\\=": "\ue002", "\\#": "\ue003", "\\{": "\ue004",
        "\\}": "\ue005", "\\:": "\ue006"}
_UNESC = {"\ue000": "\\", "\ue001": "~", "\ue002": "=", "\ue003": "#", "\ue004": "{",
          "\ue005": "}", "\ue006": ":"}
_FORMAT = re.compile(r"^\s*\[(html|moodle|plain|markdown)\]", re.IGNORECASE)
_WEIGHT = re.compile(r"^%(-?\d+(?:\.\d+)?)%")
_ID_OK = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._:-]{0,99}$")


_AFTER_BACKSLASH = {k[1]: v for k, v in _ESC.items() if k != "\\\\"} | {"n": "\n"}


def _escape(text: str) -> str:
    """``text`` with each GIFT escape (``\\\\``, ``\\~`` … ``\\n``) as its placeholder.

    An escaped backslash first, as Moodle does; then every backslash left starts an escape
    or stands for itself. One cut at those backslashes, not a copy of the text per kind of
    escape: a formula-rich question holds most kinds."""
    if "\\" not in text:  # every escape starts with a backslash
        return text
    text = text.replace("\\\\", "\ue000")
    if "\\" not in text:
        return text
    parts = text.split("\\")
    mark_of = _AFTER_BACKSLASH.get
    for i in range(1, len(parts)):
        part = parts[i]
        mark = mark_of(part[:1])
        parts[i] = "\\" + part if mark is None else mark + part[1:]
    return "".join(parts)


_PLACEHOLDER = re.compile("[\ue000-\ue006]")


def _unescape(text: str) -> str:
    if not _PLACEHOLDER.search(text):  # most texts hold no escape: one scan, not seven
        return text
    for k, v in _UNESC.items():
        if k in text:  # placeholders become ASCII: no replacement makes another
            text = text.replace(k, v)
    return text


class _Block:
    def __init__(self, text: str, line: int, filename: str, result: MediaImportResult) -> None:
        self.text = text
        self.line = line
        self.filename = filename
        self.result = result
        self.fmt = "moodle"
        self.media: dict[str, bytes] = {}
        self.assets: list[dict[str, str]] = []

    def warn(self, message: str) -> None:
        self.result.problems.append(Problem(message, Location(self.filename, self.line), "warning"))

    def md(self, raw: str, fmt: str | None = None) -> str:
        """Convert a GIFT text (escaped placeholders inside) to Markdown."""
        out, found = text_markdown(raw, fmt or self.fmt)
        for src, alt in found:
            self.image(src, alt)
        return out

    def image(self, src: str, alt: str) -> None:
        if src.startswith("data:"):
            self.data_image(src, alt)
            return
        name = urllib.parse.unquote(src.removeprefix("@@PLUGINFILE@@/")).lstrip("/")
        data = self.media.get(name)
        if data is None:
            self.warn(f"file {src[:60]!r} is referenced but not in the import; not imported")
            return
        self.add_asset(name, data, alt, media_type_of(name))

    def add_asset(self, name: str, data: bytes, alt: str, media_type: str) -> None:
        path = media_name(name, data)
        self.result.assets[path] = data
        if all(a["path"] != path for a in self.assets):
            self.assets.append({"path": path, "media_type": media_type, "alt": alt})

    def data_image(self, src: str, alt: str) -> None:
        """A ``data:`` URI image (quizgen writes figures so): its bytes are the asset."""
        head, sep, payload = src.partition(",")
        media_type = head[5:].split(";")[0].strip().lower() or "application/octet-stream"
        if not sep or ";base64" not in head.lower():
            self.warn("a data: image that is not base64 is not imported")
            return
        try:
            data = base64.b64decode("".join(payload.split()), validate=True)
        except (binascii.Error, ValueError):
            self.warn("a data: image is not valid base64; not imported")
            return
        ext = _DATA_EXT.get(media_type, media_type.rsplit("/", 1)[-1].split("+")[0] or "bin")
        self.add_asset(f"image.{ext}", data, alt, media_type)


_DATA_EXT = {"image/svg+xml": "svg", "image/jpeg": "jpg"}
_CACHE_MAX_CHARS = 4096  # longer texts carry embedded images: rarely repeated, large keys


def text_markdown(raw: str, fmt: str) -> tuple[str, tuple[tuple[str, str], ...]]:
    """A GIFT text (escaped placeholders inside) in format ``fmt`` unless it names its own,
    as Markdown, with the images it shows as (src, alt) pairs. Pure, so cached by the text:
    option and feedback texts repeat across a bank."""
    if len(raw) > _CACHE_MAX_CHARS:
        return _text_markdown(raw, fmt)
    return _text_markdown_cached(raw, fmt)


def _text_markdown(raw: str, fmt: str) -> tuple[str, tuple[tuple[str, str], ...]]:
    raw = raw.strip()
    m = _FORMAT.match(raw)
    if m:
        fmt = m.group(1).lower()
        raw = raw[m.end() :].strip()
    text = _unescape(raw)
    if fmt == "markdown":
        return text, ()
    if fmt == "plain":
        return plain_to_markdown(text), ()
    return html_to_markdown_found(
        text.replace("\n", "<br/>") if fmt == "moodle" and "<" not in text else text
    )


_text_markdown_cached = lru_cache(maxsize=16384)(_text_markdown)

# Moodle's qformat_gift::extract_idnumber_and_tags_from_comment, on the question's comments
_ID_COMMENT = re.compile(r"\[id:((?:\\\]|[^\]\x00-\x1f\x7f])+)\]")
_TAG_COMMENT = re.compile(r"\[tag:((?:\\\]|[^\]<>`\x00-\x1f\x7f])+)\]")
_BLOOM = ("remember", "understand", "apply", "analyze", "evaluate", "create")


def id_and_tags(comments: str) -> tuple[str, list[str]]:
    """The idnumber and tags Moodle reads from a question's comment lines."""
    m = _ID_COMMENT.search(comments)
    idnumber = m.group(1).strip().replace("\\]", "]") if m else ""
    tags = [t.strip().replace("\\]", "]") for t in _TAG_COMMENT.findall(comments)]
    return idnumber, [t for t in tags if t]


def _apply_id_and_tags(data: dict[str, Any], comments: str) -> None:
    idnumber, tags = id_and_tags(comments)
    if idnumber and _ID_OK.match(idnumber):
        data["id"] = idnumber
    kept: list[str] = []
    for tag in tags:
        kind, _, value = tag.partition(":")
        if kind == "quizgen-difficulty" and value.isdigit() and 1 <= int(value) <= 5:
            data["difficulty"] = int(value)
        elif kind == "quizgen-bloom" and value in _BLOOM:
            data["bloom"] = value
        elif tag not in kept:
            kept.append(tag)
    if kept:
        data["tags"] = kept


def _split_answers(body: str) -> list[tuple[str, str]]:
    """``=a#fb ~b`` → [("=", "a#fb"), ("~", "b")] (escapes are placeholders already)."""
    out: list[tuple[str, str]] = []
    for m in re.finditer(r"([=~])([^=~]*)", body):
        out.append((m.group(1), m.group(2)))
    return out


def _weight(text: str) -> tuple[float | None, str]:
    m = _WEIGHT.match(text.strip())
    if not m:
        return None, text.strip()
    return float(m.group(1)), text.strip()[m.end() :]


def _num(text: str) -> float:
    return float(_unescape(text).strip())


def _numerical(b: _Block, body: str, data: dict[str, Any]) -> dict[str, Any]:
    body = body[1:].strip()
    first = re.search(r"[=~]", body)
    if first is None:
        entries = [("=", body)]
    else:
        lead = [("=", body[: first.start()])] if body[: first.start()].strip() else []
        entries = lead + _split_answers(body[first.start() :])
    best: tuple[float, str, str] | None = None
    for sign, raw in entries:
        w, rest = _weight(raw)
        weight = w if w is not None else (100.0 if sign == "=" else 0.0)
        value, _, fb = rest.partition("#")
        if weight >= 100 and best is None and value.strip():
            best = (weight, value.strip(), fb)
        elif value.strip():
            b.warn("further numerical answers (alternatives or partial credit) are not kept")
    if best is None:
        raise ValueError("no numerical answer with full credit")
    value = best[1]
    answer: dict[str, Any]
    if ".." in value:
        lo, hi = (_num(x) for x in value.split("..", 1))
        answer = {"value": (lo + hi) / 2, "tolerance_abs": abs(hi - lo) / 2}
    elif ":" in _unescape(value):
        v, tol = _unescape(value).split(":", 1)
        answer = {"value": float(v), "tolerance_abs": abs(float(tol))}
    else:
        answer = {"value": _num(value)}
    if answer.get("tolerance_abs") == 0:
        answer.pop("tolerance_abs")
    if best[2].strip():
        data.setdefault("general_feedback", b.md(best[2]))
    data["type"] = "numeric"
    data["answer"] = answer
    return data


def _choice(b: _Block, body: str, data: dict[str, Any]) -> dict[str, Any]:
    options: list[dict[str, Any]] = []
    weights: list[float] = []
    signs: list[str] = []
    for sign, raw in _split_answers(body):
        signs.append(sign)
        w, rest = _weight(raw)
        weight = w if w is not None else (100.0 if sign == "=" else 0.0)
        text, _, fb = rest.partition("#")
        opt: dict[str, Any] = {"text": b.md(text), "correct": weight > 0}
        if fb.strip():
            opt["feedback"] = b.md(fb)
        options.append(opt)
        weights.append(weight)
    full = [w for w in weights if w >= 99.99]
    # '=' marks the one right answer; '~%w%' weights on every option mean multiple answers
    if len(full) == 1 and "=" in signs and all(w <= 0 for w in weights if w < 99.99):
        data["type"] = "single_choice"
        for o, w in zip(options, weights, strict=True):
            if w < 0:
                o["fraction"] = w
    else:
        data["type"] = "multiple_choice"
        pos = sum(w for w in weights if w > 0)
        for o, w in zip(options, weights, strict=True):
            o["fraction"] = w * 100 / pos if w > 0 and pos else w
        correct = [o for o in options if o["correct"]]
        if correct:
            share = 100 / len(correct)
            if all(abs(o["fraction"] - share) < 1e-3 for o in correct) and all(
                abs(o["fraction"] + share) < 1e-3 for o in options if not o["correct"]
            ):
                for o in options:
                    o.pop("fraction")
        if pos and abs(pos - 100) > 0.1:
            b.warn(f"the correct answers' weights sum to {pos:g} %; rescaled to 100 %")
    data["options"] = options
    return data


def _read_block(b: _Block, category: str, comments: str = "") -> dict[str, Any] | None:
    text = b.text
    data: dict[str, Any] = {}
    if category:
        data["topic"] = category
    if text.startswith("::"):
        end = text.find("::", 2)
        if end > 0:
            name = _unescape(text[2:end]).strip()
            text = text[end + 2 :]
            if _ID_OK.match(name):
                data["id"] = name
    _apply_id_and_tags(data, comments)
    m = _FORMAT.match(text)
    if m:
        b.fmt = m.group(1).lower()
        text = text[m.end() :]
    start = text.find("{")
    if start < 0:
        b.warn("a text without an answer block (description) is not supported; skipped")
        return None
    finish = text.find("}", start)
    if finish < 0:
        raise ValueError("answer block '{' is not closed")
    before, body, after = text[:start], text[start + 1 : finish].strip(), text[finish + 1 :]
    after_clean = after.strip().strip(";\"'").strip()
    if after_clean:
        stem_raw = before.rstrip() + " _____ " + after.lstrip()
    else:
        stem_raw = before
    data["stem"] = b.md(stem_raw, b.fmt)
    general = ""
    if "####" in body:
        body, general = body.split("####", 1)
        body = body.strip()
    if general.strip():
        split = split_feedback_html(_unescape(general.strip()))
        if split is not None:
            if split[0]:
                data["general_feedback"] = split[0]
            if split[1]:
                data["explanation"] = split[1]
        else:
            data["explanation"] = b.md(general)
    low = body.lower()
    tf = re.match(r"^(t|true|f|false)\s*(#|$)", low)
    if not body:
        data["type"] = "essay"
    elif body.startswith("#"):
        return _numerical(b, body, data)
    elif tf:
        value = tf.group(1).startswith("t")
        parts = body.split("#")
        wrong = b.md(parts[1]) if len(parts) > 1 else ""
        right = b.md(parts[2]) if len(parts) > 2 else ""
        data["type"] = "true_false"
        data["answer"] = {"value": value}
        fb_true, fb_false = (right, wrong) if value else (wrong, right)
        if fb_true:
            data["feedback_true"] = fb_true
        if fb_false:
            data["feedback_false"] = fb_false
    elif "->" in body:
        pairs: list[dict[str, str]] = []
        distractors: list[str] = []
        for _sign, raw in _split_answers(body):
            prompt, _, match = raw.partition("->")
            match_md = b.md(match, "plain")
            if prompt.strip():
                pairs.append({"prompt": b.md(prompt), "match": match_md})
            elif match_md:
                distractors.append(match_md)
        data["type"] = "matching"
        data["answer"] = {"pairs": pairs, "distractors": distractors}
    elif "~" in body:
        return _choice(b, body, data)
    else:
        accepted: list[str] = []
        for _sign, raw in _split_answers(body):
            w, rest = _weight(raw)
            text_ans, _, _fb = rest.partition("#")
            ans = _unescape(text_ans).strip()
            if w is not None and w < 100:
                b.warn(f"short answer {ans!r} with {w:g} % credit is not kept")
                continue
            if ans:
                accepted.append(ans)
        data["type"] = "short_answer"
        data["answer"] = {"accepted": accepted}
    return data


def _blocks(text: str) -> list[tuple[int, str, str]]:
    """Question blocks (first line number, text, comment lines) separated by blank lines; as
    in Moodle, the comments of a block are its question's (``// [id:…] [tag:…]``)."""
    out: list[tuple[int, str, str]] = []
    cur: list[str] = []
    comments: list[str] = []
    start = 0
    for n, line in enumerate(text.split("\n"), 1):
        stripped = line.strip()
        if stripped.startswith("//"):
            comments.append(stripped)
            continue
        if not stripped:
            if cur:
                out.append((start, "\n".join(cur), "\n".join(comments)))
                cur = []
            comments = []
            continue
        if not cur:
            start = n
        cur.append(line)
    if cur:
        out.append((start, "\n".join(cur), "\n".join(comments)))
    return out


class GiftImporter:
    name = "gift"
    description = "GIFT text format (Moodle)"

    @gc_paused()
    def read(self, data: bytes, *, filename: str) -> MediaImportResult:
        result = MediaImportResult()
        if not is_zip(data):
            self._read_text(data, filename, result, {})
            return result
        members = read_zip(data, filename=filename)
        texts = [n for n in members if n.lower().endswith((".txt", ".gift")) and "/" not in n]
        if not texts:
            raise ImportError_(f"{filename}: zip holds no GIFT text file (.txt or .gift)")
        for name in sorted(texts):
            self._read_text(members[name], f"{filename}:{name}", result, members)
        return result

    def _read_text(
        self, data: bytes, filename: str, result: MediaImportResult, media: dict[str, bytes]
    ) -> None:
        text = read_text(data, filename=filename).lstrip("\ufeff")
        category = ""
        seen = UsedIds()
        seen.update(i.id for i in result.items)
        for line, raw, comments in _blocks(text):  # lines first, then escapes, as Moodle
            block_text = _escape(raw).strip()
            if block_text.startswith("$CATEGORY:"):
                first, _, rest = block_text.partition("\n")
                category = "/".join(split_category(_unescape(first[len("$CATEGORY:") :]).strip()))
                block_text = rest.strip()
                if not block_text:
                    continue
            b = _Block(block_text, line, filename, result)
            b.media = media
            try:
                item_data = _read_block(b, category, comments)
                if item_data is None:
                    result.skipped += 1
                    continue
                if b.assets:
                    item_data["assets"] = b.assets
                item: Item = unique_id(ensure_id(parse_built_item(item_data)), seen)
            except (ValueError, pydantic.ValidationError) as exc:
                result.skipped += 1
                msg = first_error(exc) if isinstance(exc, pydantic.ValidationError) else str(exc)
                result.problems.append(
                    Problem(f"question cannot be imported: {msg}", Location(filename, line))
                )
                continue
            result.items.append(item)


register(GiftImporter())
