"""Safe reading of untrusted XML and text files: charset repair, size cap, no entities.

Every importer of an XML format parses through :func:`parse_xml`. lxml runs with entity
resolution, DTD loading and network access off; a document whose prolog *declares* entities
(billion laughs, external entities) is refused outright rather than half-parsed. Bytes are
decoded here once (BOM, declared charset, wrongly declared charset, Windows-1252 fallback) so
each importer sees clean text; line numbers are preserved for FILE:LINE reports.
"""

from __future__ import annotations

import codecs
import io
import re
import zipfile
import zlib

from lxml import etree

from quizgen.errors import ImportError_

MAX_BYTES = 32 * 1024 * 1024
"""Largest file an importer accepts (question banks with base64 media stay well below)."""

_BOMS = (
    (codecs.BOM_UTF8, "utf-8"),
    (codecs.BOM_UTF32_LE, "utf-32-le"),
    (codecs.BOM_UTF32_BE, "utf-32-be"),
    (codecs.BOM_UTF16_LE, "utf-16-le"),
    (codecs.BOM_UTF16_BE, "utf-16-be"),
)
_DECL = re.compile(r"""^\s*<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._:-]+)["'][^>]*\?>""")
_DECL_ANY = re.compile(r"^\s*<\?xml[^>]*\?>")
_ROOT_START = re.compile(r"<[A-Za-z_]")
_ENTITY_DECL = re.compile(r"<!ENTITY", re.IGNORECASE)
_SINGLE_BYTE = {
    "iso-8859-1",
    "latin-1",
    "latin1",
    "iso8859-1",
    "cp1252",
    "windows-1252",
    "ascii",
    "us-ascii",
    "iso-8859-15",
    "l1",
}


def _latin1_fill(exc: UnicodeError) -> tuple[str, int]:
    """Codec error handler: a byte Windows-1252 leaves undefined decodes as Latin-1."""
    if not isinstance(exc, UnicodeDecodeError):
        raise exc
    return exc.object[exc.start : exc.end].decode("latin-1"), exc.end


_LATIN1_ERRORS = "quizgen-latin1"
codecs.register_error(_LATIN1_ERRORS, _latin1_fill)


def _check_size(data: bytes, filename: str, max_bytes: int) -> None:
    if len(data) > max_bytes:
        raise ImportError_(
            f"{filename}: file is {len(data)} bytes, larger than the import limit of {max_bytes}"
        )


def _fallback_decode(data: bytes) -> str:
    """UTF-8 if it is valid, else Windows-1252 (bytes it leaves undefined as Latin-1)."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        pass
    return data.decode("cp1252", errors=_LATIN1_ERRORS)


def decode_text(data: bytes, *, declared: str | None = None) -> str:
    """Decode file bytes to text: BOM first, then ``declared`` (if it fits), UTF-8, Windows-1252.

    A declared single-byte charset is overridden when the bytes are valid UTF-8 with
    non-ASCII content (a file that *says* ISO-8859-1 but was written as UTF-8). CRLF and
    lone CR become LF.
    """
    text: str | None = None
    for bom, enc in _BOMS:
        if data.startswith(bom):
            try:
                text = data[len(bom) :].decode(enc)
            except UnicodeDecodeError:
                text = _fallback_decode(data[len(bom) :])
            break
    if text is None and declared:
        enc = declared.strip().lower()
        try:
            codecs.lookup(enc)
        except LookupError:
            enc = ""
        if enc and enc.replace("_", "-") in _SINGLE_BYTE:
            try:
                utf = data.decode("utf-8")
            except UnicodeDecodeError:
                utf = None
            if utf is not None and not utf.isascii():
                text = utf
            elif enc.replace("_", "-") in {"iso-8859-1", "latin-1", "latin1", "iso8859-1", "l1"}:
                # Real-world "ISO-8859-1" files are nearly always Windows-1252.
                text = _fallback_decode(data) if utf is None else utf
        elif enc:
            try:
                text = data.decode(enc)
            except UnicodeDecodeError:
                text = None
    if text is None:
        text = _fallback_decode(data)
    return text.replace("\r\n", "\n").replace("\r", "\n")


def read_text(data: bytes, *, filename: str, max_bytes: int = MAX_BYTES) -> str:
    """Decode a text-format import file (GIFT, Aiken, tab-delimited) with the size cap."""
    _check_size(data, filename, max_bytes)
    if b"\x00" in data[:4096] and not any(data.startswith(b) for b, _ in _BOMS):
        raise ImportError_(f"{filename}: binary data, not a text file")
    return decode_text(data)


def utf8_body(data: bytes, *, filename: str, max_bytes: int = MAX_BYTES) -> bytes | None:
    """A text-format import file's bytes as a UTF-8 parser may take them, past its UTF-8
    byte order marks (the size cap checked as :func:`read_text` does): spared the decoding
    for a parser that checks UTF-8 itself (JSON). None where only :func:`read_text` can
    tell: another byte order mark, or NUL bytes near the start (binary data, or UTF-16
    without a mark). Bytes that are not UTF-8 fail the parser, whose caller then reads the
    text with :func:`read_text` (Windows-1252 and the rest)."""
    _check_size(data, filename, max_bytes)
    bom = codecs.BOM_UTF8
    start = 0
    while data.startswith(bom, start):
        start += len(bom)
    if start == 0 and any(data.startswith(b) for b, _ in _BOMS):
        return None
    if b"\x00" in data[start:start + 4096]:
        return None
    return data[start:] if start else data


def _declared_encoding(data: bytes) -> str | None:
    head = data[:200].decode("latin-1")
    m = _DECL.match(head)
    return m.group(1) if m else None


def xml_text(data: bytes, *, filename: str, max_bytes: int = MAX_BYTES) -> str:
    """The document as text with its XML declaration removed, refusing declared entities."""
    _check_size(data, filename, max_bytes)
    text = decode_text(data, declared=_declared_encoding(data))
    text = text.lstrip("\ufeff")
    m = _DECL_ANY.match(text)
    if m:  # keep line numbers: replace the declaration by as many newlines as it spanned
        text = "\n" * m.group(0).count("\n") + text[m.end() :]
    root = _ROOT_START.search(text)
    prolog = text[: root.start()] if root else text
    if _ENTITY_DECL.search(prolog):
        raise ImportError_(
            f"{filename}: the document declares XML entities in its DOCTYPE; refused "
            "(entity expansion and external entities are never processed)"
        )
    return text


def _parser() -> etree.XMLParser:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_blank_text=False,
        recover=False,
    )


_ROOT_START_BYTES = re.compile(rb"<[A-Za-z_]")


def _as_it_is(data: bytes) -> bool:
    """Whether ``data`` can go to the parser as it is: no BOM, no carriage return (the parser
    turns one into a line feed but counts lines by line feeds alone), UTF-8 declared or
    nothing, and no entity declared in its prolog: :func:`xml_text` would give the same text
    less its declaration, which the parser reads itself."""
    if b"\r" in data or any(data.startswith(bom) for bom, _ in _BOMS):
        return False
    declared = _declared_encoding(data)
    if declared is not None and declared.strip().lower().replace("_", "-") not in (
            "utf-8", "utf8"):
        return False
    root = _ROOT_START_BYTES.search(data)
    prolog = data[: root.start()] if root else data
    return _ENTITY_DECL.search(prolog.decode("latin-1")) is None


def parse_xml(data: bytes, *, filename: str, max_bytes: int = MAX_BYTES) -> etree._Element:
    """Parse untrusted XML bytes into an lxml element, or raise ``ImportError_`` for the file.

    Refused whole: over ``max_bytes``, entity declarations in the DOCTYPE, undefined or
    external entity references, and anything that is not well-formed XML. A UTF-8 document is
    parsed from its bytes; any other, or one the parser refuses, is decoded and repaired
    first (:func:`xml_text`), and that text's parse decides.
    """
    _check_size(data, filename, max_bytes)
    root = None
    if _as_it_is(data):
        try:
            root = etree.fromstring(data, _parser())
        except etree.XMLSyntaxError:
            root = None  # not UTF-8 after all, a stray declaration, or malformed: see below
    if root is None:
        root = _parse_text(data, filename, max_bytes)
    if root is None:
        raise ImportError_(f"{filename}: empty XML document")
    docinfo = root.getroottree().docinfo
    dtd = docinfo.internalDTD
    if dtd is not None and list(getattr(dtd, "iterentities", lambda: [])()):
        raise ImportError_(f"{filename}: the document declares XML entities; refused")
    # An entity reference stays a node only where a DTD could declare it: without a
    # DOCTYPE an undeclared one is a well-formedness error, refused by the parse above.
    node = next(root.iter(etree.Entity), None) if getattr(docinfo, "doctype", True) else None
    if node is not None:
        raise ImportError_(
            f"{filename}:{node.sourceline or 0}: entity reference "
            f"&{getattr(node, 'name', '')}; is not "
            "allowed (entities are never expanded)"
        )
    return root


def _parse_text(data: bytes, filename: str, max_bytes: int) -> etree._Element | None:
    text = xml_text(data, filename=filename, max_bytes=max_bytes)
    try:
        root: etree._Element | None = etree.fromstring(text.encode("utf-8"), _parser())
    except etree.XMLSyntaxError as exc:
        line = exc.position[0] if exc.position else 0
        where = f"{filename}:{line}" if line else filename
        raise ImportError_(f"{where}: not well-formed XML: {exc.msg}") from None
    return root


MAX_ZIP_MEMBERS = 5000
MAX_ZIP_TOTAL = 256 * 1024 * 1024
MAX_ZIP_RATIO = 200


def is_zip(data: bytes) -> bool:
    return data[:4] == b"PK\x03\x04"


def read_zip(
    data: bytes,
    *,
    filename: str,
    max_members: int = MAX_ZIP_MEMBERS,
    max_total: int = MAX_ZIP_TOTAL,
    max_ratio: int = MAX_ZIP_RATIO,
) -> dict[str, bytes]:
    """Every regular member of a zip, read one by one (never extracted to disk).

    Refused whole: absolute paths, ``..`` segments, more than ``max_members`` members, a total
    uncompressed size over ``max_total`` or a member compressed more than ``max_ratio``:1.
    Directory entries and macOS ``__MACOSX``/``.DS_Store`` debris are left out.
    """
    _check_size(data, filename, MAX_BYTES)
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, ValueError, EOFError) as exc:
        raise ImportError_(f"{filename}: not a readable zip file ({exc})") from None
    infos = zf.infolist()
    if len(infos) > max_members:
        raise ImportError_(f"{filename}: zip has {len(infos)} members, more than {max_members}")
    total = 0
    out: dict[str, bytes] = {}
    for info in infos:
        name = info.filename.replace("\\", "/")
        segs = name.split("/")
        if name.startswith("/") or ":" in segs[0] or ".." in segs:
            raise ImportError_(f"{filename}: zip member {info.filename!r} has an unsafe path")
        if info.is_dir():
            continue
        total += info.file_size
        if total > max_total:
            raise ImportError_(f"{filename}: zip expands to more than {max_total} bytes")
        if info.compress_size and info.file_size / info.compress_size > max_ratio:
            raise ImportError_(
                f"{filename}: zip member {info.filename!r} is compressed more than {max_ratio}:1"
            )
        if segs[0] == "__MACOSX" or segs[-1] == ".DS_Store":
            continue
        try:
            with zf.open(info) as fh:
                body = fh.read(info.file_size + 1)
        except (zipfile.BadZipFile, NotImplementedError, OSError, EOFError, ValueError,
                zlib.error) as exc:  # a damaged or oddly compressed member
            raise ImportError_(f"{filename}: zip member {info.filename!r} is corrupt ({exc})") \
                from None
        if len(body) > info.file_size:
            raise ImportError_(f"{filename}: zip member {info.filename!r} is larger than declared")
        out[name] = body
    return out
