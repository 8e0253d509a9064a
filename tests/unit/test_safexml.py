"""Safe XML/text reading: hostile documents refused whole, charsets repaired, zips capped."""

from __future__ import annotations

import io
import zipfile

import pytest

from quizgen.errors import ImportError_
from quizgen.importers.safexml import decode_text, parse_xml, read_text, read_zip

BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<quiz>&lol3;</quiz>"""

EXTERNAL = b"""<?xml version="1.0"?>
<!DOCTYPE quiz [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<quiz>&xxe;</quiz>"""

PARAM_ENTITY = b"""<?xml version="1.0"?>
<!DOCTYPE quiz [<!ENTITY % remote SYSTEM "http://127.0.0.1:1/x.dtd"> %remote;]>
<quiz/>"""


@pytest.mark.parametrize("doc", [BILLION_LAUGHS, EXTERNAL, PARAM_ENTITY])
def test_entity_declarations_are_refused(doc: bytes) -> None:
    with pytest.raises(ImportError_, match="entit"):
        parse_xml(doc, filename="evil.xml")


def test_undeclared_entity_reference_is_refused() -> None:
    doc = b'<!DOCTYPE quiz SYSTEM "http://127.0.0.1:1/q.dtd"><quiz>&ext;</quiz>'
    with pytest.raises(ImportError_):
        parse_xml(doc, filename="evil.xml")


@pytest.mark.parametrize("doc", [b"<quiz>&ext;</quiz>", b"<quiz><a>&amp;&ext;</a></quiz>",
                                 b'<?xml version="1.0" encoding="UTF-8"?><quiz>&ext;</quiz>',
                                 b"<?xml version='1.0' encoding='ISO-8859-1'?><quiz>&e;</quiz>"])
def test_an_entity_reference_without_a_doctype_is_refused(doc: bytes) -> None:
    with pytest.raises(ImportError_, match="entity|not well-formed"):
        parse_xml(doc, filename="evil.xml")


def test_external_dtd_is_not_loaded_but_document_reads() -> None:
    doc = b'<?xml version="1.0"?>\n<!DOCTYPE quiz SYSTEM "http://127.0.0.1:1/q.dtd">\n<quiz><a>x</a></quiz>'
    root = parse_xml(doc, filename="ok.xml")
    assert root.tag == "quiz" and root.findtext("a") == "x"


def test_entity_text_inside_cdata_is_fine() -> None:
    doc = b"<quiz><text><![CDATA[write <!ENTITY x 'y'> in XML]]></text></quiz>"
    assert "ENTITY" in (parse_xml(doc, filename="q.xml").findtext("text") or "")


def test_malformed_xml_is_refused_with_line() -> None:
    with pytest.raises(ImportError_, match=r"bad\.xml:3"):
        parse_xml(b"<quiz>\n<a>\n</b></quiz>", filename="bad.xml")


def test_size_cap() -> None:
    with pytest.raises(ImportError_, match="larger than"):
        parse_xml(b"<quiz>" + b"x" * 2000 + b"</quiz>", filename="big.xml", max_bytes=1000)


def test_bom_and_crlf_keep_line_numbers() -> None:
    doc = b'\xef\xbb\xbf<?xml version="1.0" encoding="UTF-8"?>\r\n<quiz>\r\n<q>caf\xc3\xa9</q></quiz>'
    root = parse_xml(doc, filename="bom.xml")
    q = root.find("q")
    assert q is not None and q.text == "café" and q.sourceline == 3


def test_declared_latin1_but_utf8_content() -> None:
    doc = '<?xml version="1.0" encoding="ISO-8859-1"?><q>\u00a0Größe</q>'.encode()
    assert parse_xml(doc, filename="x.xml").text == "\u00a0Größe"


def test_declared_utf8_but_windows_1252_content() -> None:
    doc = '<?xml version="1.0" encoding="UTF-8"?><q>“smart” café €</q>'.encode("cp1252")
    assert parse_xml(doc, filename="x.xml").text == "“smart” café €"


def test_utf16_with_bom() -> None:
    doc = '<?xml version="1.0" encoding="UTF-16"?><q>ü</q>'.encode("utf-16")
    assert parse_xml(doc, filename="x.xml").text == "ü"


def test_decode_text_windows_1252_and_undefined_bytes() -> None:
    assert decode_text(b"M\xf6bius \x81\r\nx") == "Möbius \x81\nx"


def test_read_text_refuses_binary() -> None:
    with pytest.raises(ImportError_, match="binary"):
        read_text(b"\x00\x01\x02PK", filename="x.bin")


def _zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


@pytest.mark.parametrize("name", ["../evil.txt", "/etc/passwd", "a/../../b", "C:/x.txt"])
def test_zip_unsafe_paths_are_refused(name: str) -> None:
    with pytest.raises(ImportError_, match="unsafe path"):
        read_zip(_zip({"ok.txt": b"x", name: b"y"}), filename="z.zip")


def test_zip_bomb_ratio_and_count_caps() -> None:
    with pytest.raises(ImportError_, match="compressed more than"):
        read_zip(_zip({"bomb.txt": b"0" * 2_000_000}), filename="z.zip")
    with pytest.raises(ImportError_, match="members"):
        read_zip(_zip({f"f{k}.txt": b"x" for k in range(12)}), filename="z.zip", max_members=10)
    with pytest.raises(ImportError_, match="expands"):
        read_zip(_zip({"a.txt": b"ab" * 600}), filename="z.zip", max_total=1000, max_ratio=10**6)


def test_zip_reads_members_and_drops_debris() -> None:
    data = _zip({"q.gift": b"x", "img/a.png": b"png", "__MACOSX/._q": b"junk", ".DS_Store": b"j"})
    assert read_zip(data, filename="z.zip") == {"q.gift": b"x", "img/a.png": b"png"}


def _slow_path(data: bytes) -> bytes:
    """The document as :func:`parse_xml` read every file before it parsed UTF-8 bytes as they
    are: decoded and repaired to text (xml_text), that text parsed."""
    from lxml import etree

    from quizgen.importers.safexml import _parser, xml_text

    root = etree.fromstring(xml_text(data, filename="x").encode("utf-8"), _parser())
    return etree.tostring(root, encoding="utf-8") + b"|" + ",".join(
        str(el.sourceline) for el in root.iter()).encode()


def _documents() -> list[bytes]:
    from tests.fixtures.export_items import ALL_ITEMS
    from tests.support import SHARED

    from quizgen.exporters.base import ExportOptions
    from quizgen.exporters.registry import get_exporter

    out = io.BytesIO()
    get_exporter("moodle-xml").export(ALL_ITEMS, out, ExportOptions())
    docs = [out.getvalue()]
    corpus = SHARED / "corpus"
    if corpus.is_dir():
        docs += [p.read_bytes() for p in sorted(corpus.rglob("*.xml")) if p.is_file()]
    base = b'<?xml version="1.0" encoding="UTF-8"?>\n<quiz>\n<a x="1\r\n2">caf\xc3\xa9\r\nx\ry</a>\n<b><![CDATA[p\r\nq]]></b></quiz>'
    docs += [base, base.replace(b' encoding="UTF-8"', b""), base.replace(b"UTF-8", b"utf8"),
             b"<quiz><a>\xe9t\xe9</a></quiz>",  # Windows-1252, undeclared: repaired
             b'<?xml version="1.0" encoding="UTF-8"?><quiz><a>d\xe9j\xe0</a></quiz>',
             b'  <?xml version="1.0"?>\n<quiz/>',  # a stray space before the declaration
             b'<?xml version="1.0" encoding="ISO-8859-1"?><quiz><a>\xe9</a></quiz>']
    return docs


def test_utf8_bytes_parse_as_the_repaired_text_does() -> None:
    """A UTF-8 document goes to the parser as bytes; every document reads as it did when each
    one was decoded and repaired first: the same tree, text and line numbers."""
    from lxml import etree

    docs = _documents()
    assert len(docs) > 7
    for data in docs:
        root = parse_xml(data, filename="x")
        got = etree.tostring(root, encoding="utf-8") + b"|" + ",".join(
            str(el.sourceline) for el in root.iter()).encode()
        assert got == _slow_path(data), data[:80]
