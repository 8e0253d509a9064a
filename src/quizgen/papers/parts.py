"""Where the join of individual papers reads each copy's parts from.

A copy is built into three parts (paper PDF, answer sheet PDF, manifest line: see
:func:`quizgen.papers.individual.part_names`). An in-process build leaves them as files in a
folder; a job's chunk packs all of its copies' parts into one **bundle**, a single file in
the file store (one write, one digest and one check per chunk instead of three files per
student). The join reads every part through a :class:`PartSource`, whichever way it was kept.

A bundle is ``MAGIC``, the length of its index, the index (JSON: ``[[name, size], …]`` in the
order the parts were added) and the parts' bytes, one after the other.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Protocol

from quizgen.errors import RenderError

MAGIC = b"quizgen-parts 1\n"
MAX_INDEX_BYTES = 16 * 1024 * 1024


class PartSource(Protocol):
    """A copy's part by name: its bytes, or None when this source has no such part."""

    def read_part(self, name: str) -> bytes | None: ...

    def describe(self) -> str:
        """Where the parts are looked for, for an error message."""
        ...


class FolderParts:
    """Parts kept as files in folders, looked for in each in turn."""

    def __init__(self, folders: Iterable[Path]) -> None:
        self.folders = [Path(f) for f in folders]

    def read_part(self, name: str) -> bytes | None:
        for folder in self.folders:
            try:
                return (folder / name).read_bytes()
            except (FileNotFoundError, IsADirectoryError):
                continue
        return None

    def describe(self) -> str:
        return ", ".join(str(f) for f in self.folders)


class NamedParts:
    """Parts given as each one's path by its name."""

    def __init__(self, paths: Mapping[str, Path]) -> None:
        self.paths = paths

    def read_part(self, name: str) -> bytes | None:
        path = self.paths.get(name)
        return None if path is None else Path(path).read_bytes()

    def describe(self) -> str:
        return f"the {len(self.paths)} parts given"


def bundle(parts: Sequence[tuple[str, bytes]]) -> bytes:
    """One file holding ``parts`` (name, bytes), in this order."""
    index = json.dumps([[name, len(data)] for name, data in parts], ensure_ascii=False,
                       separators=(",", ":")).encode("utf-8")
    return b"".join([MAGIC, b"%d\n" % len(index), index, *(data for _, data in parts)])


class Bundle:
    """The parts of one bundle, read from its bytes (refused unless well formed)."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.spans: dict[str, tuple[int, int]] = {}
        bad = RenderError("a chunk's parts are damaged: build those copies again")
        if not data.startswith(MAGIC):
            raise bad
        eol = data.find(b"\n", len(MAGIC), len(MAGIC) + 12)
        if eol < 0 or not data[len(MAGIC):eol].isdigit():
            raise bad
        size = int(data[len(MAGIC):eol])
        if size > MAX_INDEX_BYTES:
            raise bad
        at = eol + 1 + size
        try:
            index = json.loads(data[eol + 1:at])
            for name, length in index:
                if not isinstance(name, str) or not isinstance(length, int) or length < 0:
                    raise bad
                self.spans[name] = (at, at + length)
                at += length
        except (ValueError, TypeError):
            raise bad from None
        if at != len(data):
            raise bad

    @property
    def names(self) -> list[str]:
        return list(self.spans)

    def read_part(self, name: str) -> bytes | None:
        span = self.spans.get(name)
        return None if span is None else self.data[span[0]:span[1]]
