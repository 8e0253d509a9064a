"""One exception tree for quizgen; translated to CLI messages or HTTP problems only at the edges.

::

    QuizgenError
    ├── ValidationError      an item, spec or bank violates the model's rules
    ├── BankError            a bank cannot be found, loaded or written
    │   ├── NotFoundError    no such bank / item / generator / paper (HTTP 404)
    │   └── AmbiguousName    a bare bank name fits several banks the caller can see (HTTP 409)
    ├── ParseError           text (YAML, expression, LaTeX, import file) cannot be parsed
    ├── LimitExceeded        a size, depth, time or memory limit was hit
    ├── GenerationError      a generator cannot produce a valid item
    ├── AssemblyError        a paper spec cannot be satisfied
    ├── RenderError          PDF / HTML rendering failed
    ├── ExportError          an exporter cannot write the requested output
    ├── ImportError_         an import file is refused (named with a trailing _ to keep the builtin)
    ├── StorageError         the database layer failed
    ├── AuthError            missing or bad credentials (HTTP 401)
    ├── PermissionDenied     authenticated but not allowed (HTTP 403, only where 404 would lie)
    └── ConflictError        a uniqueness or version conflict (HTTP 409)
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Location:
    """Where in a file a problem lies (``line``/``column`` are 1-based; 0 means unknown)."""

    file: str = ""
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        parts = [self.file or "<input>"]
        if self.line:
            parts.append(str(self.line))
            if self.column:
                parts.append(str(self.column))
        return ":".join(parts)


@dataclass(frozen=True)
class Problem:
    """One reported problem: a location and a message. ``severity`` is error or warning."""

    message: str
    location: Location = Location()
    severity: str = "error"

    def __str__(self) -> str:
        return f"{self.location}: {self.message}"


class QuizgenError(Exception):
    """Root of every error quizgen raises on purpose."""

    code = "quizgen-error"
    http_status = 400

    def __init__(self, message: str, *, problems: list[Problem] | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.problems: list[Problem] = list(problems or [])

    def __str__(self) -> str:
        if not self.problems:
            return self.message
        return self.message + "\n" + "\n".join(str(p) for p in self.problems)


class ValidationError(QuizgenError):
    code = "validation-error"
    http_status = 422


class BankError(QuizgenError):
    code = "bank-error"


class NotFoundError(BankError):
    code = "not-found"
    http_status = 404


class AmbiguousName(BankError):
    """A bare bank name that fits several banks the caller can see: ``candidates`` are their
    qualified names (``OWNER/NAME``), any of which picks one."""

    code = "ambiguous-bank-name"
    http_status = 409

    def __init__(self, name: str, candidates: list[str]) -> None:
        super().__init__(f"bank name {name!r} is ambiguous: write one of "
                         + ", ".join(candidates))
        self.candidates = list(candidates)


class ParseError(QuizgenError):
    """Unparseable text. ``column`` (1-based) is set for expression parsing."""

    code = "parse-error"
    http_status = 422

    def __init__(
        self,
        message: str,
        *,
        column: int = 0,
        line: int = 0,
        file: str = "",
        problems: list[Problem] | None = None,
    ) -> None:
        super().__init__(message, problems=problems)
        self.column = column
        self.line = line
        self.file = file


class LimitExceeded(QuizgenError):
    code = "limit-exceeded"
    http_status = 413


class GenerationError(QuizgenError):
    code = "generation-error"
    http_status = 422


class AssemblyError(QuizgenError):
    code = "assembly-error"
    http_status = 422


class RenderError(QuizgenError):
    """Content that cannot be typeset (named by item and formula): the input's fault."""

    code = "render-error"
    http_status = 422


class ExportError(QuizgenError):
    code = "export-error"
    http_status = 422


class ImportError_(QuizgenError):  # noqa: N801 - keep builtin ImportError usable
    code = "import-error"
    http_status = 422


class StorageError(QuizgenError):
    code = "storage-error"
    http_status = 503


class AuthError(QuizgenError):
    code = "unauthorized"
    http_status = 401


class PermissionDenied(QuizgenError):
    code = "forbidden"
    http_status = 403


class ConflictError(QuizgenError):
    code = "conflict"
    http_status = 409
