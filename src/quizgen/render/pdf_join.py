"""Join PDF documents into one, streaming: each input's pages are copied to the output file
as they come, and nothing but object offsets stays in memory.

Why not a library: reportlab writes a document only when it is complete (every page held in
memory until ``save``), and pypdf and pdfium both build the whole joined document in memory
before writing it, so memory would grow with the class. Here a 500-student ``print.pdf``
costs what one student's paper costs.

The inputs are quizgen's own reportlab output (a classic cross-reference table, one flat page
tree, direct stream lengths); anything else is refused with a :class:`RenderError` rather
than copied wrongly. Objects that come out byte-identical after renumbering (a font file two
papers share, an identical page's content) are written once. The output is a function of the
inputs and their order only — no dates, no random ids — so joining the same documents gives
the same bytes.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import BinaryIO

from quizgen.errors import RenderError

_WS = b" \t\r\n\x0c\x00"
_DELIM = b"()<>[]{}/%"
_STARTXREF = re.compile(rb"startxref\s+(\d+)\s+%%EOF\s*$")
_XREF_ENTRY = re.compile(rb"(\d{10}) (\d{5}) ([nf])")
_OBJ_HEAD = re.compile(rb"(\d+) (\d+) obj")
_LENGTH = re.compile(rb"/Length\s+(\d+)(?!\s+\d+\s+R)")
_REF_IN = re.compile(rb"/(\w+)\s+(\d+) 0 R")
_CATALOG, _PAGES, _INFO = 1, 2, 3


class _Obj:
    """One object of a source document: its references, and its bytes read when written."""

    __slots__ = ("data", "start", "end", "refs", "has_stream", "key", "num")

    def __init__(self, data: bytes, start: int, end: int,
                 refs: Sequence[tuple[int, int, int]], has_stream: bool, key: bytes,
                 num: int) -> None:
        self.data = data
        self.start = start  # the value, from after ``N G obj``
        self.end = end  # to the ``stream`` / ``endobj`` keyword
        self.refs = refs  # (start, end, object number) of each "N G R", relative to start
        self.has_stream = has_stream
        self.key = key  # digest of the object's bytes as written (without its "N G obj")
        self.num = num

    @property
    def head(self) -> bytes:
        """The object's value up to ``stream`` / ``endobj``, as written."""
        return self.data[self.start : self.end]

    def stream_span(self) -> tuple[int, int]:
        """Where the stream's raw bytes lie in the document."""
        length = _LENGTH.search(self.head)
        if length is None:
            raise RenderError(f"PDF join: stream {self.num} has no direct /Length")
        data, body = self.data, self.end + len(b"stream")
        body += 2 if data[body : body + 2] == b"\r\n" else 1
        return body, body + int(length.group(1))

    @property
    def stream(self) -> bytes | None:
        """The stream's raw (encoded) bytes."""
        if not self.has_stream:
            return None
        start, end = self.stream_span()
        return self.data[start:end]


@dataclass(frozen=True)
class _Parsed:
    """What :func:`_scan` found in an object's bytes, relative to the end of ``N G obj``:
    kept by their digest, so an object that recurs in the documents (a font two papers
    share) is tokenized once per join."""

    end: int  # the ``stream``/``endobj`` keyword
    refs: tuple[tuple[int, int, int], ...]
    has_stream: bool


def _literal_end(data: bytes, i: int) -> int:
    """Index just past the literal string starting at ``data[i] == '('``."""
    depth, n = 0, len(data)
    while i < n:
        c = data[i]
        if c == 0x5C:  # backslash: skip the escaped byte
            i += 2
            continue
        if c == 0x28:
            depth += 1
        elif c == 0x29:
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    raise RenderError("PDF join: unterminated string")


# The fast path of _scan: an "N G R" reference is two digit-only tokens and "R", separated by
# white space only, the first not part of a name; ``stream``/``endobj`` count as a token of
# their own only.
_SPACE = rb"\x00\t\n\x0c\r "
_REF = re.compile(rb"(?<![^" + _SPACE + rb"()<>\[\]{}])(\d+)[" + _SPACE + rb"]+\d+["
                  + _SPACE + rb"]+R(?![^" + _SPACE + rb"()<>\[\]{}/%])")
_BEFORE_TOKEN = frozenset(_WS + b"()<>[]{}")
_AFTER_TOKEN = frozenset(_WS + _DELIM)


def _scan(data: bytes, start: int) -> tuple[int, list[tuple[int, int, int]], bool]:
    """Tokenize one object value from ``start``: (index of the ``stream``/``endobj`` keyword,
    references found, whether a stream follows). A value with a string or a comment before
    its keyword goes to the tokenizer (:func:`_scan_tokens`); any other — nearly every
    object reportlab writes — is read with two searches and a regular expression, with the
    same result (a hex string holds no "R" and no keyword)."""
    i, n = start, len(data)
    while True:
        end = data.find(b"endobj", i)
        at = data.find(b"stream", i, end if end >= 0 else n)
        if at < 0 and end < 0:
            raise RenderError("PDF join: object without 'endobj'")
        k = at if at >= 0 else end
        if (data[k - 1] in _BEFORE_TOKEN or k == start) and (
                k + 6 == n or data[k + 6] in _AFTER_TOKEN):
            break
        i = k + 1  # part of a longer token (a name, say): look further
    if data.find(b"(", start, k) >= 0 or data.find(b"%", start, k) >= 0:
        return _scan_tokens(data, start)
    refs = [(m.start(), m.end(), int(m.group(1))) for m in _REF.finditer(data, start, k)]
    return k, refs, k == at


def _scan_tokens(data: bytes, start: int) -> tuple[int, list[tuple[int, int, int]], bool]:
    """:func:`_scan`, token by token (any object: strings, comments)."""
    refs: list[tuple[int, int, int]] = []
    recent: list[tuple[int, int, bytes]] = []  # last regular tokens (start, end, text)
    i, n = start, len(data)
    while i < n:
        c = data[i]
        if c in _WS:
            i += 1
            continue
        if c == 0x25:  # % comment
            while i < n and data[i] not in b"\r\n":
                i += 1
            continue
        if c == 0x28:
            i = _literal_end(data, i)
            recent.clear()
            continue
        if c == 0x3C:  # < or <<
            if data[i + 1 : i + 2] == b"<":
                i += 2
            else:
                close = data.find(b">", i)
                if close < 0:
                    raise RenderError("PDF join: unterminated hex string")
                i = close + 1
            recent.clear()
            continue
        if c in b">[]{}":
            i += 2 if data[i : i + 2] == b">>" else 1
            recent.clear()
            continue
        if c == 0x2F:  # /Name
            j = i + 1
            while j < n and data[j] not in _WS and data[j] not in _DELIM:
                j += 1
            i = j
            recent.clear()
            continue
        j = i
        while j < n and data[j] not in _WS and data[j] not in _DELIM:
            j += 1
        token = data[i:j]
        if token in (b"stream", b"endobj"):
            return i, refs, token == b"stream"
        if token == b"R" and len(recent) >= 2 and recent[-1][2].isdigit() and recent[-2][2].isdigit():
            refs.append((recent[-2][0], j, int(recent[-2][2])))
            recent.clear()
        else:
            recent.append((i, j, token))
            del recent[:-2]
        i = j
    raise RenderError("PDF join: object without 'endobj'")


class _Source:
    """One input document: its cross-reference table, parsed objects on demand."""

    def __init__(self, data: bytes, parsed: dict[bytes, _Parsed] | None = None) -> None:
        self.data = data
        self._parsed = parsed if parsed is not None else {}
        m = _STARTXREF.search(data[-64:])
        if not data.startswith(b"%PDF-") or m is None:
            raise RenderError("PDF join: not a PDF with a cross-reference table")
        at = int(m.group(1))
        if data[at : at + 4] != b"xref":
            raise RenderError("PDF join: cross-reference streams are not supported")
        trailer_at = data.find(b"trailer", at)
        self.offsets: dict[int, int] = {}
        section = data[at + 4 : trailer_at].split(None, 2)
        first, _count = int(section[0]), int(section[1])
        for k, e in enumerate(_XREF_ENTRY.finditer(section[2] if len(section) > 2 else b"")):
            if e.group(3) == b"n":
                self.offsets[first + k] = int(e.group(1))
        # each object's bytes end where the next one (or the table) begins
        starts = sorted(self.offsets.values())
        self._ends = dict(zip(starts, [*starts[1:], at], strict=True))
        trailer = data[trailer_at:at if at > trailer_at else len(data)]
        refs = {k.decode(): int(v) for k, v in _REF_IN.findall(data[trailer_at:])}
        if "Root" not in refs or b"/Prev" in trailer:
            raise RenderError("PDF join: unsupported trailer")
        self.root = refs["Root"]
        self.info = refs.get("Info")
        self._cache: dict[int, _Obj] = {}
        catalog = self.obj(self.root).head
        pages = {k.decode(): int(v) for k, v in _REF_IN.findall(catalog)}.get("Pages")
        if pages is None:
            raise RenderError("PDF join: catalog without pages")
        self.pages_root = pages
        self.page_ids: list[int] = []
        self._collect(pages, 0)

    def obj(self, num: int) -> _Obj:
        hit = self._cache.get(num)
        if hit is not None:
            return hit
        data = self.data
        at = self.offsets.get(num)
        m = _OBJ_HEAD.match(data, at) if at is not None else None
        if at is None or m is None or int(m.group(1)) != num:
            raise RenderError(f"PDF join: object {num} is not where the table says")
        start = m.end()
        stop = self._ends[at]
        key = hashlib.sha256(memoryview(data)[start:stop]).digest()
        parsed = self._parsed.get(key)
        if parsed is None:
            end, refs, has_stream = _scan(data, start)
            parsed = _Parsed(end - start, tuple((s - start, e - start, r) for s, e, r in refs),
                             has_stream)
            obj = _Obj(data, start, end, parsed.refs, has_stream, key, num)
            # a stream without a direct length is refused here
            last = obj.stream_span()[1] if has_stream else end + len(b"endobj")
            if last <= stop:  # the object lies within its bytes: the same bytes, the same
                self._parsed[key] = parsed  # object
            else:  # a malformed table: this object is read, placed and written on its own
                obj.key = b""
        else:
            obj = _Obj(data, start, start + parsed.end, parsed.refs, parsed.has_stream, key,
                       num)
        self._cache[num] = obj
        return obj

    def _collect(self, node: int, depth: int) -> None:
        if depth > 32:
            raise RenderError("PDF join: page tree too deep")
        head = self.obj(node).head
        if re.search(rb"/Type\s*/Pages\b", head):
            if re.search(rb"/(MediaBox|Resources|Rotate|CropBox)\b", head):
                raise RenderError("PDF join: inherited page attributes are not supported")
            kids = re.search(rb"/Kids\s*\[([^\]]*)\]", head)
            for num in re.findall(rb"(\d+)\s+\d+\s+R", kids.group(1) if kids else b""):
                self._collect(int(num), depth + 1)
        else:
            self.page_ids.append(node)


def page_count(data: bytes) -> int:
    """Pages of a PDF this module can join."""
    return len(_Source(data).page_ids)


class PdfJoiner:
    """Writes one PDF to ``out`` from documents added one after the other.

    >>> import io
    >>> j = PdfJoiner(io.BytesIO(), title="t"); j.add_blank_page(); j.close()
    1
    """

    def __init__(self, out: BinaryIO, *, title: str = "", page_size: tuple[float, float] = (
            595.2756, 841.8898)) -> None:
        self.out = out
        self.title = title
        self.page_size = page_size
        self.pos = 0
        self.offsets: dict[int, int] = {}
        self.next_id = 4
        self.kids: list[int] = []
        self.seen: dict[bytes, int] = {}
        # the same object bytes with the same renumbered references come out the same: their
        # id, without rewriting and hashing them again (digests and ids only: bounded memory)
        self.seen_as: dict[tuple[bytes, tuple[int, ...]], int] = {}
        self.parsed: dict[bytes, _Parsed] = {}
        self.digest = hashlib.md5(usedforsecurity=False)
        self._emit(b"%PDF-1.4\n%\x93\x8c\x8b\x9e quizgen\n")

    def _emit(self, chunk: bytes) -> None:
        self.out.write(chunk)
        self.digest.update(chunk)
        self.pos += len(chunk)

    def _write(self, num: int, head: bytes, stream: bytes | None) -> None:
        self.offsets[num] = self.pos
        parts = [f"{num} 0 obj\n".encode(), head.strip(b"\r\n")]
        if stream is not None:
            parts += [b"\nstream\n", stream, b"\nendstream"]
        parts.append(b"\nendobj\n")
        self._emit(b"".join(parts))

    def _new_id(self) -> int:
        num = self.next_id
        self.next_id += 1
        return num

    def add_pdf(self, data: bytes) -> int:
        """Append every page of ``data``; returns the number of pages added."""
        src = _Source(data, self.parsed)
        mapped: dict[int, int] = {src.pages_root: _PAGES, src.root: _CATALOG}
        visiting: set[int] = set()

        def rewrite(obj: _Obj) -> bytes:
            head = obj.head
            out, last = [], 0
            for s, e, r in obj.refs:
                out += [head[last:s], f"{mapped[r]} 0 R".encode()]
                last = e
            out.append(head[last:])
            return b"".join(out)

        def visit(num: int, is_page: bool = False) -> int:
            if num in mapped:
                return mapped[num]
            if num == src.info:
                raise RenderError("PDF join: a page refers to the document information")
            visiting.add(num)
            obj = src.obj(num)
            for _, _, ref in obj.refs:
                if ref in visiting and ref not in mapped:  # a cycle: fix its id now
                    mapped[ref] = self._new_id()
                elif ref not in visiting:
                    visit(ref)
            visiting.discard(num)
            if num in mapped:  # given an id by a cycle
                self._write(mapped[num], rewrite(obj), obj.stream)
                return mapped[num]
            if is_page:
                new = self._new_id()
                self._write(new, rewrite(obj), obj.stream)
            else:
                same = (obj.key, tuple(mapped[r] for _, _, r in obj.refs))
                new = self.seen_as.get(same, 0) if obj.key else 0
                if not new:
                    head, stream = rewrite(obj), obj.stream
                    key = hashlib.sha256(head + b"\x00" + (stream or b"")).digest()
                    new = self.seen.get(key, 0)
                    if not new:
                        new = self._new_id()
                        self._write(new, head, stream)
                        self.seen[key] = new
                    if obj.key:
                        self.seen_as[same] = new
            mapped[num] = new
            return new

        for page in src.page_ids:
            self.kids.append(visit(page, is_page=True))
        return len(src.page_ids)

    def add_blank_page(self) -> None:
        """Append an empty page (for two-sided printing)."""
        w, h = self.page_size
        num = self._new_id()
        self._write(num, f"<< /Type /Page /Parent {_PAGES} 0 R /MediaBox [ 0 0 {w} {h} ] "
                         "/Resources << >> >>".encode(), None)
        self.kids.append(num)

    @property
    def pages(self) -> int:
        return len(self.kids)

    def close(self) -> int:
        """Write the page tree, catalog, information and cross-reference table; returns the
        number of pages."""
        kids = " ".join(f"{k} 0 R" for k in self.kids)
        self._write(_PAGES, f"<< /Type /Pages /Count {len(self.kids)} /Kids [ {kids} ] >>"
                    .encode(), None)
        self._write(_CATALOG, f"<< /Type /Catalog /Pages {_PAGES} 0 R >>".encode(), None)
        self._write(_INFO, b"<< /Creator (quizgen) /Producer (quizgen) /Title "
                    + _pdf_string(self.title) + b" >>", None)
        ident = self.digest.hexdigest()
        xref_at = self.pos
        lines = [f"xref\n0 {self.next_id}\n", "0000000000 65535 f \n"]
        for num in range(1, self.next_id):
            at = self.offsets.get(num)
            lines.append(f"{at:010d} 00000 n \n" if at is not None else "0000000000 00001 f \n")
        lines.append(f"trailer\n<< /ID [ <{ident}> <{ident}> ] /Info {_INFO} 0 R /Root "
                     f"{_CATALOG} 0 R /Size {self.next_id} >>\nstartxref\n{xref_at}\n%%EOF\n")
        self._emit("".join(lines).encode())
        return len(self.kids)


def _pdf_string(text: str) -> bytes:
    """A PDF text string: UTF-16 with a byte-order mark, as a hex string."""
    return b"<FEFF" + text.encode("utf-16-be").hex().upper().encode() + b">"


JoinStep = Callable[[PdfJoiner], None]
