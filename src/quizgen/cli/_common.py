"""Shared CLI plumbing: JSON on stdout, messages on stderr, errors without tracebacks."""

from __future__ import annotations

import functools
import json
import os
import sys
from collections.abc import Callable
from typing import Any, NoReturn, ParamSpec, TypeVar

import typer

from quizgen.errors import Problem, QuizgenError

P = ParamSpec("P")
R = TypeVar("R")


def emit_json(data: Any) -> None:
    """Write exactly one JSON document to stdout."""
    sys.stdout.write(json.dumps(data, ensure_ascii=False, indent=2, default=str))
    sys.stdout.write("\n")
    sys.stdout.flush()


def info(message: str) -> None:
    typer.echo(message, err=True)


def warn(message: str) -> None:
    typer.echo(f"warning: {message}", err=True)


def report_problems(problems: list[Problem]) -> None:
    for p in problems:
        prefix = {"warning": "warning: ", "info": "note: "}.get(p.severity, "")
        typer.echo(f"{p.location}: {prefix}{p.message}", err=True)


def fail(message: str, code: int = 1) -> NoReturn:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def cli_errors(func: Callable[P, R]) -> Callable[P, R]:
    """Translate QuizgenError (and anything unexpected) into a message and a non-zero exit."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return func(*args, **kwargs)
        except typer.Exit:
            raise
        except QuizgenError as exc:
            if exc.problems:
                report_problems(exc.problems)
            fail(exc.message)
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except BrokenPipeError:  # e.g. `quizgen … | head`: the reader left; not an error
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            raise typer.Exit(0) from None
        except Exception as exc:  # the edge: never show a traceback to a user
            if os.environ.get("QUIZGEN_DEBUG"):
                raise
            fail(f"internal error: {type(exc).__name__}: {exc}", 2)

    return wrapper
