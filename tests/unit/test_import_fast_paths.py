"""The readers' shortcuts change no imported item: each format's export of what quizgen ships
(and the real-world corpus files) imports exactly as through the straightforward conversion.

The references below are the conversions as they were before the shortcuts (every text
escaped and converted, no cache, each model checking its own texts); the shortcuts are also
compared with them on random text.
"""

from __future__ import annotations

import io
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.fixtures.export_items import ALL_ITEMS
from tests.fixtures.shipped_items import bank_items, generated_items
from tests.support import SHARED, require

from quizgen.domain.limits import MAX_INT, MAX_TEXT_CHARS, json_texts_storable, text_problem
from quizgen.exporters import common
from quizgen.exporters.base import ExportOptions
from quizgen.exporters.common import HtmlImages, MediaImportResult
from quizgen.exporters.registry import get_exporter
from quizgen.importers import aiken, gift, jsonfmt, moodle_xml
from quizgen.importers.registry import get_importer

# ------------------------------------------------------------ the straightforward path

_MD_SPECIAL = re.compile(r"([\\`*_$])")
_LINE_START = re.compile(r"^(\s*)([#+\-=>]|\d+[.)])", re.MULTILINE)
_ENTITY_LIKE = re.compile(r"&(?=#?[A-Za-z0-9]+;)")
_TEX_DELIMS = re.compile(r"\\\((.+?)\\\)|\\\[(.+?)\\\]|\$\$(.+?)\$\$", re.DOTALL)


def ref_escape_markdown(text: str, *, line_start: bool = True) -> str:
    text = _MD_SPECIAL.sub(r"\\\1", text)
    text = _ENTITY_LIKE.sub(r"\\&", text)
    first = not line_start

    def sub(m: re.Match[str]) -> str:
        nonlocal first
        if first and m.start() == 0:
            first = False
            return m.group(0)
        return m.group(1) + "\\" + m.group(2)

    return _LINE_START.sub(sub, text)


def ref_plain_to_markdown(text: str, *, line_start: bool = True) -> str:
    out: list[str] = []
    pos = 0
    for m in _TEX_DELIMS.finditer(text):
        out.append(ref_escape_markdown(text[pos : m.start()], line_start=line_start and pos == 0))
        if m.group(1) is not None:
            out.append(f"${m.group(1).strip()}$")
        else:
            tex = (m.group(2) if m.group(2) is not None else m.group(3)).strip()
            out.append(f"$${tex}$$")
        pos = m.end()
    out.append(ref_escape_markdown(text[pos:], line_start=line_start and pos == 0))
    return "".join(out)


def ref_gift_escape(text: str) -> str:
    for k, v in gift._ESC.items():
        text = text.replace(k, v)
    return text.replace("\\n", "\n")


def ref_gift_unescape(text: str) -> str:
    for k, v in gift._UNESC.items():
        text = text.replace(k, v)
    return text


def ref_gift_md(self: Any, raw: str, fmt: str | None = None) -> str:
    raw = raw.strip()
    m = gift._FORMAT.match(raw)
    if m:
        fmt = m.group(1).lower()
        raw = raw[m.end() :].strip()
    fmt = fmt or self.fmt
    text = ref_gift_unescape(raw)
    if fmt == "markdown":
        return text
    if fmt == "plain":
        return ref_plain_to_markdown(text)
    images = HtmlImages()
    out = common._convert(text.replace("\n", "<br/>") if fmt == "moodle" and "<" not in text
                          else text)
    images.found.extend(out[1])
    for src, alt in images.found:
        self.image(src, alt)
    return out[0]


def _reference_path(mp: pytest.MonkeyPatch) -> None:
    """Every shortcut replaced by the straightforward conversion; no cached result reused."""
    mp.setattr(common, "escape_markdown", ref_escape_markdown)
    mp.setattr(common, "plain_to_markdown", ref_plain_to_markdown)
    mp.setattr(common, "html_to_markdown_found", common._convert)
    mp.setattr(moodle_xml, "html_to_markdown_found", common._convert)
    for module in (gift, aiken, moodle_xml):
        mp.setattr(module, "plain_to_markdown", ref_plain_to_markdown)
    mp.setattr(gift, "_escape", ref_gift_escape)
    mp.setattr(gift, "_unescape", ref_gift_unescape)
    mp.setattr(gift._Block, "md", ref_gift_md)
    mp.setattr(jsonfmt, "json_texts_storable", lambda text: False)


def _clear_caches() -> None:
    common._html_to_markdown_cached.cache_clear()
    common._convert_html.cache_clear()
    gift._text_markdown_cached.cache_clear()


def _as_data(result: MediaImportResult | Any) -> dict[str, Any]:
    return {
        "items": [i.model_dump(mode="json") for i in result.items],
        "problems": [(p.message, p.location.file, p.location.line, p.severity)
                     for p in result.problems],
        "skipped": result.skipped,
        "assets": dict(getattr(result, "assets", {})),
    }


def _both_ways(fmt: str, data: bytes, filename: str) -> tuple[dict[str, Any], dict[str, Any]]:
    importer = get_importer(fmt)
    _clear_caches()
    fast = _as_data(importer.read(data, filename=filename))
    fast_again = _as_data(importer.read(data, filename=filename))  # from warm caches
    assert fast_again == fast
    with pytest.MonkeyPatch.context() as mp:
        _reference_path(mp)
        _clear_caches()
        reference = _as_data(importer.read(data, filename=filename))
    _clear_caches()
    return fast, reference


# ------------------------------------------------------------ shipped items, every format

_FORMATS = ["gift", "aiken", "json", "moodle-xml", "blackboard"]


def _export(fmt: str, items: Any) -> bytes:
    out = io.BytesIO()
    get_exporter(fmt).export(list(items), out, ExportOptions())
    return out.getvalue()


@pytest.mark.parametrize("fmt", _FORMATS)
def test_shipped_items_import_as_by_the_straightforward_path(fmt: str) -> None:
    items = [*bank_items(), *generated_items(), *ALL_ITEMS]
    fast, reference = _both_ways(fmt, _export(fmt, items), f"shipped.{fmt}")
    assert len(fast["items"]) > (100 if fmt == "aiken" else 300)
    assert fast == reference


def test_the_reference_path_is_really_taken(monkeypatch: pytest.MonkeyPatch) -> None:
    """The comparison above would be empty if the patched names were not the ones used."""
    data = _export("gift", [*bank_items()[:20], *ALL_ITEMS])
    calls: list[str] = []

    def counting(text: str, **kw: Any) -> str:
        calls.append(text)
        return ref_plain_to_markdown(text, **kw)

    _reference_path(monkeypatch)
    monkeypatch.setattr(common, "plain_to_markdown", counting)
    _clear_caches()
    get_importer("gift").read(data, filename="x.gift")
    assert calls
    _clear_caches()


# ------------------------------------------------------------ the real-world corpus

CORPUS = SHARED / "corpus"
_CORPUS_FORMATS = {"gift": "gift", "aiken": "aiken", "moodle-xml": "moodle-xml",
                   "blackboard": "blackboard"}


def _corpus_files() -> list[tuple[str, Path]]:
    if not CORPUS.is_dir():
        return []
    return [(fmt, p) for folder, fmt in _CORPUS_FORMATS.items()
            for p in sorted((CORPUS / folder).glob("*")) if p.is_file()]


def test_corpus_is_present() -> None:
    require(len(_corpus_files()) >= 20, f"import corpus missing at {CORPUS}")


@pytest.mark.parametrize(("fmt", "path"), _corpus_files() or [("", Path("<none>"))],
                         ids=lambda v: v.name if isinstance(v, Path) else v)
def test_corpus_imports_as_by_the_straightforward_path(fmt: str, path: Path) -> None:
    require(path.is_file(), f"import corpus missing at {CORPUS}")
    fast, reference = _both_ways(fmt, path.read_bytes(), path.name)
    assert fast == reference


# ------------------------------------------------------------ the shortcuts on random text

_MARKUP_TEXT = st.lists(
    st.sampled_from([*"ab 1.)9\n\t\\`*_$&#;+-=>()[]{}~:x<", "\\(", "\\)", "\\[", "\\]", "$$",
                     "&amp;", "&#12;"]),
    max_size=30,
).map("".join)


@settings(max_examples=600, deadline=None)
@given(_MARKUP_TEXT, st.booleans())
def test_escape_and_plain_conversion_equal_the_reference(text: str, line_start: bool) -> None:
    assert common.escape_markdown(text, line_start=line_start) == ref_escape_markdown(
        text, line_start=line_start)
    assert common.plain_to_markdown(text, line_start=line_start) == ref_plain_to_markdown(
        text, line_start=line_start)


_GIFT_TEXT = st.text(alphabet=st.sampled_from(list("\\~=#{}:na b") + list(gift._UNESC)),
                     max_size=30)


@settings(max_examples=600, deadline=None)
@given(_GIFT_TEXT)
def test_gift_escapes_equal_the_reference(text: str) -> None:
    assert gift._escape(text) == ref_gift_escape(text)
    assert gift._unescape(text) == ref_gift_unescape(text)


@settings(max_examples=300, deadline=None)
@given(_GIFT_TEXT, st.sampled_from(["html", "moodle", "plain", "markdown"]))
def test_gift_text_conversion_equals_the_reference(text: str, fmt: str) -> None:
    class Block:
        def __init__(self) -> None:
            self.fmt = fmt
            self.images: list[tuple[str, str]] = []

        def image(self, src: str, alt: str) -> None:
            self.images.append((src, alt))

    escaped = gift._escape(text)
    fast, reference = Block(), Block()
    assert gift._Block.md(fast, escaped) == ref_gift_md(reference, escaped)  # type: ignore[arg-type]
    assert fast.images == reference.images


# ------------------------------------------------------------ the JSON texts certificate


def _decoded(value: Any) -> Iterator[Any]:
    if isinstance(value, dict):
        for k, v in value.items():
            yield k
            yield from _decoded(v)
    elif isinstance(value, list):
        for v in value:
            yield from _decoded(v)
    else:
        yield value


def _all_storable(text: str) -> None:
    for value in _decoded(json.loads(text)):
        if isinstance(value, str):
            assert text_problem(value) is None, text
        elif isinstance(value, int):
            assert abs(value) <= MAX_INT, text


def _certified_values_are_storable(text: str) -> None:
    """What the certificate certifies is storable, given the text or its bytes (bytes that
    are not UTF-8 the JSON parser refuses, and the file is then read as text)."""
    raw = text.encode("utf-8", "surrogatepass")
    if json_texts_storable(raw):
        try:
            _all_storable(raw.decode("utf-8"))
        except UnicodeDecodeError:
            pass
    if json_texts_storable(text):
        _all_storable(text)


_ODD_CHARS = st.sampled_from(["\ud800", "\x01", "\x0c", "\ufffe", "\\"])
_ANY_TEXT = st.text(alphabet=st.one_of(st.characters(), _ODD_CHARS), max_size=12)
_JSON_VALUE = st.recursive(
    _ANY_TEXT | st.integers(min_value=-(10**21), max_value=10**21) | st.booleans(),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_ANY_TEXT, inner, max_size=3),
    max_leaves=10,
)


@settings(max_examples=500, deadline=None)
@given(_JSON_VALUE, st.booleans(), st.sampled_from([None, 0, 2]))
def test_the_certificate_only_certifies_storable_documents(
    value: Any, ascii_only: bool, indent: int | None
) -> None:
    _certified_values_are_storable(json.dumps(value, ensure_ascii=ascii_only, indent=indent))


@pytest.mark.parametrize(("text", "certified"), [
    ('["plain", 12, {"k": "v"}]', True),
    ('["tab\\t newline\\n quote\\" slash\\/ backslash\\\\"]', True),
    ('["escaped backslash, then u: \\\\u0001"]', True),
    ('["a control character \\u0001"]', False),
    ('["a lone surrogate \\ud800"]', False),
    ('["\\b"]', False),
    ('["\\\\\\f"]', False),
    ('["\ufffe"]', False),
    ('[1234567890123456789]', False),
    ('[123456789012345678]', True),
    ('["' + "x" * MAX_TEXT_CHARS + '"]', False),
    ('[\n"' + "x" * (MAX_TEXT_CHARS - 2) + '"\n]', True),
])
def test_the_certificate_on_the_edges(text: str, certified: bool) -> None:
    assert json_texts_storable(text) is certified
    assert json_texts_storable(text.encode("utf-8", "surrogatepass")) is certified
    _certified_values_are_storable(text)


def _json_file(stem: str, params: dict[str, Any] | None = None) -> bytes:
    item: dict[str, Any] = {"type": "short_answer", "stem": stem, "answer": {"accepted": ["x"]}}
    if params is not None:
        item["params"] = params
    return json.dumps({"schema": "quizgen-items/1", "items": [
        item, {"type": "true_false", "stem": "fine", "answer": {"value": True}}]}).encode()


@pytest.mark.parametrize("data", [
    _json_file("a control character \u0001 here"),
    _json_file("x" * (MAX_TEXT_CHARS + 1)),
])
def test_json_items_with_unstorable_texts_are_still_refused(data: bytes) -> None:
    result = get_importer("json").read(data, filename="bad.json")
    assert [i.stem for i in result.items] == ["fine"]
    assert result.skipped == 1 and result.problems[0].message.startswith("items[0]")


_IMG_NAMES = st.sampled_from(["src", "SRC", "Src", "alt", "ALT", "width", "data-x", "title"])
_IMG_VALUES = st.text(alphabet=st.sampled_from(list("ab /.:@=-'é θ–") + ["\n", "\t", "\r"]),
                      max_size=12)


@settings(max_examples=600, deadline=None)
@given(st.lists(st.tuples(_IMG_NAMES, _IMG_VALUES), max_size=4),
       st.sampled_from(["", " ", "/", " /", "\n/"]))
def test_a_plain_img_tag_reads_as_the_html_parser_reads_it(
        attrs: list[tuple[str, str]], end: str) -> None:
    """A figure's ``<img>`` is read for its src and alt without parsing a document: the same
    pair as lxml's HTML parser gives (names in any case, the first of a repeated name)."""
    tag = "<img" + "".join(f' {name}="{value}"' for name, value in attrs) + end + ">"
    assert common._IMG_TAG.fullmatch(tag)
    fast = common._img_attributes(tag)
    text, images = common._convert(tag)
    assert text == ""
    if fast is not None:
        assert images == (fast,)
    else:  # a value with a line break or tab: left to the parser
        assert any(c in value for _, value in attrs for c in "\n\r\t\f")


def _mc(**over: Any) -> dict[str, Any]:
    data: dict[str, Any] = {"type": "single_choice", "stem": "Which?", "options": [
        {"text": "a", "correct": True, "feedback": "yes"}, {"text": "b"}],
        "tags": ["t"], "explanation": "because"}
    data.update(over)
    return data


@pytest.mark.parametrize("bad", [
    _mc(stem="bell \x07"),
    _mc(options=[{"text": "a\x00", "correct": True}, {"text": "b"}]),
    _mc(options=[{"text": "a", "correct": True, "feedback": "\ud800"}, {"text": "b"}]),
    _mc(tags=["ok", "x\x1b"]),
    _mc(explanation="x" * (MAX_TEXT_CHARS + 1)),
    _mc(stem="non-character \uffff"),
    _mc(variant={"generator": "g", "version": "1", "seed": 1, "params": {"m": MAX_INT + 1}}),
])
def test_an_item_built_by_an_importer_is_refused_as_model_by_model(bad: dict[str, Any]) -> None:
    """parse_built_item checks the texts of the whole item at once: where any is not
    storable, the models look at theirs and refuse it with the same message."""
    import pydantic

    from quizgen.domain.items import parse_built_item, parse_item
    from quizgen.domain.limits import texts_storable

    assert not texts_storable(bad)
    with pytest.raises(pydantic.ValidationError) as built:
        parse_built_item(bad)
    with pytest.raises(pydantic.ValidationError) as plain:
        parse_item(bad)
    assert str(built.value) == str(plain.value)


def test_a_storable_built_item_is_certified_and_parses_alike() -> None:
    from quizgen.domain.items import parse_built_item, parse_item
    from quizgen.domain.limits import texts_storable

    good = _mc(stem="é θ – \t tab\nline", tags=["a", "b"])
    assert texts_storable(good)
    assert parse_built_item(good) == parse_item(good)
