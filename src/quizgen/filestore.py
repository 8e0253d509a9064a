"""The file store: built papers, exports, uploads and job inputs, content-addressed.

A file is named by the SHA-256 of its bytes and kept at ``ROOT/ab/cd/<digest>``. It is
written to a temporary file in the same directory and renamed into place, so a reader never
sees half a file and two writers of the same bytes (a job chunk run twice, by two workers)
leave exactly one copy. Files are not fsync'ed one by one (a class's parts would cost a disk
flush each); instead every read checks the bytes against their name, so a file torn by a
crash is never served — it reads as missing, and the next write of those bytes replaces it. The root is ``QUIZGEN_FILE_STORE`` — any path
every machine shares, such as a network file system — or ``files/`` under the data dir.

The store knows nothing about owners: the API serves a file only through the record (a job,
a paper) that names it, after that record's owner checks.
"""

from __future__ import annotations

import hashlib
import itertools
import os
import re
import secrets
import shutil
from collections.abc import Callable
from pathlib import Path

from quizgen.errors import NotFoundError, StorageError
from quizgen.settings import Settings

_DIGEST = re.compile(r"^[0-9a-f]{64}$")


class FileStore:
    """Content-addressed files under ``root`` (created on first write)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def _path(self, digest: str) -> Path:
        if not _DIGEST.match(digest):
            raise NotFoundError(f"no stored file {digest[:80]!r}")
        return self.root / digest[:2] / digest[2:4] / digest

    def put(self, data: bytes) -> str:
        """Store ``data``; its digest. Writing bytes already stored does nothing."""
        digest = hashlib.sha256(data).hexdigest()
        path = self._path(digest)
        try:
            if path.stat().st_size == len(data) and self._intact(path, digest):
                return digest
        except FileNotFoundError:
            pass
        self._install(path, lambda fd: _write_all(fd, data))
        return digest

    def put_file(self, source: Path) -> str:
        """Store the file at ``source`` (moved into the store when it lies on the same file
        system, else copied; ``source`` is gone afterwards); its digest. For large outputs
        written by a child process: their bytes are read once, to hash them."""
        source = Path(source)
        digest = _file_digest(source)
        path = self._path(digest)
        if path.is_file() and self._intact(path, digest):
            source.unlink()
            return digest
        try:
            os.chmod(source, 0o644)
            self._rename_in(source, path)
        except OSError:  # another file system: copy, then drop the source
            def copy(fd: int) -> None:
                with open(source, "rb") as src, os.fdopen(os.dup(fd), "wb") as dst:
                    shutil.copyfileobj(src, dst, 1 << 20)

            self._install(path, copy)
            source.unlink()
        return digest

    def _rename_in(self, source: Path, path: Path) -> None:
        try:
            os.replace(source, path)
        except FileNotFoundError:
            if not source.exists():
                raise
            path.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, path)

    def _install(self, path: Path, fill: Callable[[int], None]) -> None:
        """``fill`` a new temporary file (given its descriptor) beside ``path``, then rename
        it into place: a reader sees the whole file or none."""
        tmp = path.parent / f".part-{os.getpid()}-{next(_SERIAL)}-{secrets.token_hex(4)}"
        try:
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileNotFoundError:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            try:
                try:
                    os.fchmod(fd, 0o644)  # whatever the umask
                    fill(fd)
                finally:
                    os.close(fd)
                os.replace(tmp, path)
            except BaseException:
                tmp.unlink(missing_ok=True)
                raise
        except OSError as exc:
            raise StorageError(f"the file store at {self.root} cannot be written: "
                               f"{exc.strerror or exc}") from None

    @staticmethod
    def _intact(path: Path, digest: str) -> bool:
        return _file_digest(path) == digest

    def get(self, digest: str) -> bytes:
        try:
            data = self._path(digest).read_bytes()
        except FileNotFoundError:
            raise NotFoundError(f"no stored file {digest}") from None
        if hashlib.sha256(data).hexdigest() != digest:
            raise NotFoundError(f"stored file {digest} is damaged")
        return data

    def exists(self, digest: str) -> bool:
        path = self._path(digest)
        return path.is_file() and self._intact(path, digest)

    def location(self, digest: str) -> Path:
        """Where the file of ``digest`` is kept, unchecked: for a reader that checks the
        bytes it reads against the digest itself (:meth:`path` checks them first)."""
        return self._path(digest)

    def path(self, digest: str) -> Path:
        """The file's path (for streaming it, or linking it into a join), after checking its
        bytes; it exists or :class:`NotFoundError`."""
        path = self._path(digest)
        if not self.exists(digest):
            raise NotFoundError(f"no stored file {digest}")
        return path


_SERIAL = itertools.count()


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def file_store(settings: Settings) -> FileStore:
    """The store the settings name: ``file_store`` or ``DATA_DIR/files``."""
    return FileStore(settings.file_store or settings.data_dir / "files")
