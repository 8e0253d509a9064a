"""Safe reading of untrusted zip packages (and unpacked folders), member by member.

Nothing is ever extracted to disk. The whole archive is refused — with a message naming the
member — when a member name is absolute, climbs out with ``..``, carries a drive letter or a
NUL; when there are too many members; when the declared or the actual uncompressed size
passes the caps; or when a member's compression ratio looks like a zip bomb. Sizes are
checked while decompressing too, so a lying header cannot get past the caps.
"""

from __future__ import annotations

import io
import posixpath
import stat
import zipfile
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from quizgen.errors import ImportError_


@dataclass(frozen=True)
class ZipLimits:
    max_members: int = 50_000
    max_total_bytes: int = 512 * 1024 * 1024
    max_member_bytes: int = 256 * 1024 * 1024  # one Canvas assessment of 10k items: ~70 MB
    max_ratio: float = 200.0
    ratio_min_bytes: int = 1024 * 1024  # small members may compress well (XML does)


DEFAULT_LIMITS = ZipLimits()
_JUNK_PARTS = ("__MACOSX/",)
_JUNK_NAMES = (".DS_Store", "Thumbs.db", "desktop.ini")


class Archive(Protocol):
    """A read-only set of named members: a zip or a folder."""

    label: str

    def names(self) -> list[str]: ...

    def read(self, name: str) -> bytes: ...

    def __contains__(self, name: object) -> bool: ...


def is_zip(data: bytes) -> bool:
    return data[:4] in (b"PK\x03\x04", b"PK\x05\x06")


def is_junk(name: str) -> bool:
    """Members an importer should ignore silently (macOS / Windows litter)."""
    base = name.rsplit("/", 1)[-1]
    return base in _JUNK_NAMES or base.startswith("._") or any(p in name for p in _JUNK_PARTS)


def safe_member_name(name: str, *, archive: str) -> str:
    """The normalised relative name, or ``ImportError_`` for a dangerous one."""
    if "\x00" in name:
        raise ImportError_(f"{archive}: member name contains a NUL byte; refused")
    n = name.replace("\\", "/")
    if n.startswith("/") or (len(n) > 1 and n[1] == ":") or n.startswith("//"):
        raise ImportError_(f"{archive}: member {name!r} has an absolute path; refused")
    parts = [p for p in n.split("/") if p not in ("", ".")]
    if any(p == ".." for p in parts):
        raise ImportError_(f"{archive}: member {name!r} climbs out of the archive with '..'; refused")
    return "/".join(parts)


def join_member(base: str, href: str) -> str | None:
    """``href`` (relative to member ``base``) as a member name, or None if it leaves the root."""
    href = href.split("#", 1)[0].split("?", 1)[0].replace("\\", "/")
    if not href or href.startswith("/") or "://" in href:
        return None
    from urllib.parse import unquote

    joined = posixpath.normpath(posixpath.join(posixpath.dirname(base), unquote(href)))
    if joined.startswith("..") or joined.startswith("/"):
        return None
    return joined


class SafeZip:
    """A zip opened for member-by-member reading under :class:`ZipLimits`."""

    def __init__(self, data: bytes, *, filename: str, limits: ZipLimits = DEFAULT_LIMITS) -> None:
        self.label = filename
        self.limits = limits
        try:
            self._zf = zipfile.ZipFile(io.BytesIO(data))
            infos = self._zf.infolist()
        except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, ValueError) as exc:
            raise ImportError_(f"{filename}: not a readable zip archive ({exc})") from None
        if len(infos) > limits.max_members:
            raise ImportError_(
                f"{filename}: {len(infos)} members, more than the limit of {limits.max_members}"
            )
        self._members: dict[str, zipfile.ZipInfo] = {}
        total = 0
        for info in infos:
            name = safe_member_name(info.filename, archive=filename)
            if info.is_dir() or not name:
                continue
            mode = info.external_attr >> 16
            if stat.S_ISLNK(mode):
                raise ImportError_(f"{filename}: member {info.filename!r} is a symbolic link; refused")
            if info.flag_bits & 0x1:
                raise ImportError_(f"{filename}: member {info.filename!r} is encrypted; refused")
            if info.file_size > limits.max_member_bytes:
                raise ImportError_(
                    f"{filename}: member {name!r} unpacks to {info.file_size} bytes, more than "
                    f"the limit of {limits.max_member_bytes}"
                )
            ratio = info.file_size / max(info.compress_size, 1)
            if info.file_size >= limits.ratio_min_bytes and ratio > limits.max_ratio:
                raise ImportError_(
                    f"{filename}: member {name!r} has a compression ratio of {ratio:.0f}:1 "
                    f"(limit {limits.max_ratio:.0f}:1); refused as a possible zip bomb"
                )
            total += info.file_size
            if total > limits.max_total_bytes:
                raise ImportError_(
                    f"{filename}: members unpack to more than {limits.max_total_bytes} bytes; refused"
                )
            if name in self._members:
                raise ImportError_(f"{filename}: member {name!r} occurs twice; refused")
            self._members[name] = info
        self._read_total = 0

    def names(self) -> list[str]:
        return list(self._members)

    def __contains__(self, name: object) -> bool:
        return name in self._members

    def __iter__(self) -> Iterator[str]:
        return iter(self._members)

    def read(self, name: str) -> bytes:
        """One member's bytes, refusing it if it decompresses past its declared size."""
        info = self._members.get(name)
        if info is None:
            raise ImportError_(f"{self.label}: no member {name!r}")
        cap = min(info.file_size, self.limits.max_member_bytes)
        buf = io.BytesIO()
        try:
            with self._zf.open(info) as fh:
                while True:
                    chunk = fh.read(65536)
                    if not chunk:
                        break
                    buf.write(chunk)
                    if buf.tell() > cap:
                        raise ImportError_(
                            f"{self.label}: member {name!r} unpacks past its declared size; refused"
                        )
        except (zipfile.BadZipFile, NotImplementedError, OSError, EOFError, ValueError,
                zlib.error) as exc:
            raise ImportError_(f"{self.label}: member {name!r} is corrupt ({exc})") from None
        self._read_total += buf.tell()
        if self._read_total > self.limits.max_total_bytes:
            raise ImportError_(f"{self.label}: members unpack past the total size limit; refused")
        return buf.getvalue()


class FolderArchive:
    """An unpacked package folder read under the same rules (no symlinks out, same caps)."""

    def __init__(self, root: Path, *, limits: ZipLimits = DEFAULT_LIMITS) -> None:
        self.label = str(root)
        self.root = root.resolve()
        if not self.root.is_dir():
            raise ImportError_(f"{root}: not a folder")
        self.limits = limits
        self._members: dict[str, Path] = {}
        total = 0
        for path in sorted(self.root.rglob("*")):
            if path.is_symlink():
                target = path.resolve()
                if not target.is_relative_to(self.root):
                    raise ImportError_(f"{root}: {path.name!r} links outside the folder; refused")
            if not path.is_file():
                continue
            name = path.relative_to(self.root).as_posix()
            size = path.stat().st_size
            if size > limits.max_member_bytes:
                raise ImportError_(f"{root}: {name!r} is {size} bytes, over the member limit")
            total += size
            if total > limits.max_total_bytes or len(self._members) >= limits.max_members:
                raise ImportError_(f"{root}: folder is over the package size or file-count limit")
            self._members[name] = path

    def names(self) -> list[str]:
        return list(self._members)

    def __contains__(self, name: object) -> bool:
        return name in self._members

    def read(self, name: str) -> bytes:
        path = self._members.get(name)
        if path is None:
            raise ImportError_(f"{self.label}: no file {name!r}")
        return path.read_bytes()
