"""Reading manifests, responses and key fixes; writing a marking's files into a folder."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import pydantic

from quizgen.errors import Location, ParseError, Problem
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.marking import KeyFix, KeyFixes, MarkingReport
from quizgen.exam.responses import ResponseSet

M = TypeVar("M", bound=pydantic.BaseModel)
MAX_FILE_BYTES = 200 * 1024 * 1024


def _read(path: Path, what: str) -> bytes:
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ParseError(f"{what} {path} is larger than {MAX_FILE_BYTES} bytes", file=str(path))
        return path.read_bytes()
    except OSError as exc:
        raise ParseError(f"cannot read {what} {path}: {exc.strerror}", file=str(path)) from None


def _problems(exc: pydantic.ValidationError, shown: str, line: int = 0) -> list[Problem]:
    out = []
    for err in exc.errors()[:20]:
        where = ".".join(str(x) for x in err["loc"])
        out.append(Problem(f"{where}: {err['msg']}" if where else err["msg"],
                           Location(shown, line)))
    return out


def parse_json_model(model: type[M], data: bytes, shown: str, what: str) -> M:
    """``model`` from JSON bytes; errors as ``FILE:LINE: message`` problems."""
    try:
        raw = json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ParseError(f"{what} {shown} is not UTF-8 text", file=shown, line=1) from None
    except json.JSONDecodeError as exc:
        raise ParseError(f"invalid {what} {shown}", file=shown, line=exc.lineno, problems=[
            Problem(f"JSON syntax error: {exc.msg} (column {exc.colno})",
                    Location(shown, exc.lineno))]) from None
    try:
        return model.model_validate(raw)
    except pydantic.ValidationError as exc:
        raise ParseError(f"invalid {what} {shown}", file=shown,
                         problems=_problems(exc, shown)) from None


def load_manifest(path: Path) -> ExamManifest:
    return parse_json_model(ExamManifest, _read(path, "manifest"), str(path), "manifest")


def load_responses(path: Path) -> ResponseSet:
    return parse_json_model(ResponseSet, _read(path, "responses file"), str(path),
                            "responses file")


def load_key_fixes(path: Path) -> list[KeyFix]:
    """A key-fix file (YAML or JSON): ``fixes: [{item: ID, key: [OPTION]}, …]``."""
    from quizgen.bank.yaml_safe import load_yaml

    shown = str(path)
    data = _read(path, "key-fix file")
    if path.suffix.lower() == ".json":
        return list(parse_json_model(KeyFixes, data, shown, "key-fix file").fixes)
    doc = load_yaml(data, file=shown)
    try:
        return list(KeyFixes.model_validate(doc.data).fixes)
    except pydantic.ValidationError as exc:
        problems: list[Problem] = []
        for err in exc.errors()[:20]:
            loc = err["loc"]
            line = 1
            if loc and loc[0] == "fixes":
                line = doc.line_of(tuple(loc))
            where = ".".join(str(x) for x in loc)
            problems.append(Problem(f"{where}: {err['msg']}", Location(shown, line)))
        raise ParseError(f"invalid key-fix file {shown}", file=shown, problems=problems) from None


_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_name(text: str) -> str:
    """A file name from a student or copy id: no separators, no dot files, bounded length."""
    name = _UNSAFE.sub("_", text).strip("._")[:80]
    return name or "copy"


def write_marking(out: Path, manifest: ExamManifest, report: MarkingReport, *,
                  feedback: bool = True, progress: Callable[[str], None] | None = None,
                  ) -> list[Path]:
    """results.csv, responses.csv, the two gradebooks, marking.json and feedback/*.pdf."""
    from quizgen.results.tables import (
        canvas_gradebook_csv,
        moodle_gradebook_csv,
        responses_csv,
        results_csv,
    )

    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []

    def put(name: str, data: str | bytes) -> None:
        p = out / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
        files.append(p)
        if progress is not None:
            progress(name)

    put("results.csv", results_csv(report))
    put("responses.csv", responses_csv(report))
    put("gradebook-canvas.csv", canvas_gradebook_csv(report, manifest.title))
    put("gradebook-moodle.csv", moodle_gradebook_csv(report, manifest.title))
    put("marking.json", json.dumps(report.to_dict(), ensure_ascii=False, indent=2) + "\n")
    if feedback:
        from quizgen.results.feedback import feedback_pdf

        used: set[str] = set()
        for result in report.results:
            if result.status == "absent":
                continue
            name = safe_name(result.student_id or result.copy_id)
            if name in used:
                name = f"{name}-{safe_name(result.copy_id)}"
            used.add(name)
            copy = manifest.copy_by_id(result.copy_id)
            put(f"feedback/{name}.pdf", feedback_pdf(manifest, copy, result))
    return files


__all__ = ["load_key_fixes", "load_manifest", "load_responses", "safe_name", "write_marking"]
