"""Class lists for individual papers: a CSV file (``id,name`` and any other columns).

The roster a spec names is read once, when the spec is loaded, and kept inline in the spec
(:attr:`quizgen.papers.spec.PaperSpec.roster`), so a build, a rebuild of one student and a
worker building a chunk of copies all see the same students without the file.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from quizgen.errors import Location, ParseError, Problem
from quizgen.papers.spec import MAX_COPIES, Student

MAX_ROSTER_BYTES = 5 * 1024 * 1024
_ID = ("id", "student_id", "student id", "roll", "roll number", "roll_number")
_NAME = ("name", "student", "student name", "full name")


def parse_roster(text: str, *, source: str = "<roster>") -> list[Student]:
    """Students from CSV text (header row required; ``id`` and ``name`` columns, matched
    case-insensitively; a byte-order mark and ``;`` or tab separators are accepted). Every
    problem is reported as ``FILE:LINE: message``."""
    text = text.removeprefix("\ufeff")
    try:
        dialect: type[csv.Dialect] | csv.Dialect = csv.Sniffer().sniff(
            text.split("\n", 1)[0], delimiters=",;\t")
    except csv.Error:
        dialect = csv.excel
    reader = csv.reader(io.StringIO(text, newline=""), dialect)
    problems: list[Problem] = []

    def problem(line: int, message: str) -> None:
        problems.append(Problem(message, Location(source, line)))

    rows = list(reader)
    header = [h.strip() for h in rows[0]] if rows else []
    lowered = [h.lower() for h in header]
    id_col = next((lowered.index(n) for n in _ID if n in lowered), None)
    name_col = next((lowered.index(n) for n in _NAME if n in lowered), None)
    if id_col is None:
        problem(1, "the roster needs an 'id' column (header row: id,name,…)")
        raise ParseError(f"invalid roster {source}", file=source, line=1, problems=problems)
    students: list[Student] = []
    seen: dict[str, int] = {}
    for n, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) > len(header):
            problem(n, f"{len(row)} fields but the header has {len(header)}")
            continue
        cells = [c.strip() for c in row] + [""] * (len(header) - len(row))
        sid = cells[id_col]
        if not sid:
            problem(n, "empty student id")
            continue
        if any(ord(ch) < 32 or ord(ch) == 127 for ch in sid) or len(sid) > 64:
            problem(n, f"student id {sid[:70]!r} is not a short line of text")
            continue
        if sid in seen:
            problem(n, f"student id {sid!r} is already listed on line {seen[sid]}")
            continue
        seen[sid] = n
        name = cells[name_col] if name_col is not None else ""
        extra = {h: cells[k] for k, h in enumerate(header)
                 if k not in (id_col, name_col) and h}
        students.append(Student(id=sid, name=name[:200], extra=extra))
    if len(students) > MAX_COPIES:
        problem(0, f"a roster may list at most {MAX_COPIES} students; this one lists "
                   f"{len(students)}")
    if not students and not problems:
        problem(1, "the roster lists no students")
    if problems:
        raise ParseError(f"invalid roster {source}", file=source, line=problems[0].location.line,
                         problems=problems)
    return students


def read_roster(path: Path, *, shown: str | None = None) -> list[Student]:
    """Students from a CSV file (UTF-8, at most 5 MB)."""
    shown = shown or str(path)
    try:
        if path.stat().st_size > MAX_ROSTER_BYTES:
            raise ParseError(f"roster {shown} is larger than {MAX_ROSTER_BYTES // 2**20} MB",
                             file=shown)
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise ParseError(f"cannot read roster {shown}: {exc.strerror}", file=shown) from None
    except UnicodeDecodeError:
        raise ParseError(f"cannot read roster {shown}: not UTF-8 text", file=shown) from None
    return parse_roster(text, source=shown)
