"""Zip packages are read member by member and refused whole when hostile."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import pytest

from quizgen.errors import ImportError_
from quizgen.importers.safezip import FolderArchive, SafeZip, ZipLimits, is_junk, join_member


def make_zip(members: dict[str, bytes], *, method: int = zipfile.ZIP_DEFLATED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=method) as zf:
        for name, data in members.items():
            zf.writestr(zipfile.ZipInfo(name), data, compress_type=method)
    return buf.getvalue()


def test_reads_members() -> None:
    z = SafeZip(make_zip({"a.xml": b"<a/>", "dir/b.txt": b"b"}), filename="p.zip")
    assert sorted(z.names()) == ["a.xml", "dir/b.txt"]
    assert z.read("dir/b.txt") == b"b"
    assert "a.xml" in z and "c" not in z


@pytest.mark.parametrize("name", ["/etc/passwd", "../evil.xml", "a/../../evil", "C:/x.xml",
                                  "a\\..\\..\\x"])
def test_dangerous_names_refused(name: str) -> None:
    with pytest.raises(ImportError_, match="absolute|climbs"):
        SafeZip(make_zip({"ok.xml": b"<a/>", name: b"x"}), filename="p.zip")


def test_member_count_cap() -> None:
    data = make_zip({f"f{i}.txt": b"x" for i in range(20)})
    with pytest.raises(ImportError_, match="more than the limit of 10"):
        SafeZip(data, filename="p.zip", limits=ZipLimits(max_members=10))


def test_total_size_cap() -> None:
    data = make_zip({f"f{i}.txt": b"y" * 1000 for i in range(5)}, method=zipfile.ZIP_STORED)
    with pytest.raises(ImportError_, match="unpack to more than"):
        SafeZip(data, filename="p.zip", limits=ZipLimits(max_total_bytes=3000))


def test_compression_ratio_cap() -> None:
    bomb = make_zip({"bomb.xml": b"\0" * (4 * 1024 * 1024)})
    with pytest.raises(ImportError_, match="compression ratio"):
        SafeZip(bomb, filename="bomb.zip")


def test_lying_header_caught_while_reading() -> None:
    data = bytearray(make_zip({"a.txt": b"z" * 5000}, method=zipfile.ZIP_STORED))
    # shrink the declared size in the central directory: reading must notice
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as zf:
        info = zf.infolist()[0]
    cd = data.rfind(b"PK\x01\x02")
    data[cd + 24 : cd + 28] = (100).to_bytes(4, "little")
    z = SafeZip(bytes(data), filename="p.zip")
    assert info.file_size == 5000
    with pytest.raises(ImportError_):
        z.read("a.txt")


def test_not_a_zip() -> None:
    with pytest.raises(ImportError_, match="not a readable zip"):
        SafeZip(b"PK\x03\x04garbage", filename="p.zip")


def test_join_member_stays_inside() -> None:
    assert join_member("items/q1.xml", "../media/f.svg") == "media/f.svg"
    assert join_member("q.xml", "img%20a.png") == "img a.png"
    assert join_member("items/q1.xml", "../../etc/passwd") is None
    assert join_member("q.xml", "http://example.org/x.png") is None


def test_junk() -> None:
    assert is_junk("__MACOSX/a.xml") and is_junk("x/.DS_Store") and not is_junk("a.xml")


def test_folder_archive(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.xml").write_bytes(b"<a/>")
    arch = FolderArchive(tmp_path)
    assert arch.names() == ["sub/a.xml"] and arch.read("sub/a.xml") == b"<a/>"


def test_folder_symlink_out_refused(tmp_path: Path) -> None:
    outside = tmp_path / "outside.txt"
    outside.write_text("secret")
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "link.xml").symlink_to(outside)
    with pytest.raises(ImportError_, match="links outside"):
        FolderArchive(pkg)
