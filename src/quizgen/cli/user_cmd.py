"""``quizgen user create|list|password`` and ``quizgen key list|create|revoke`` (API keys).

A key is printed once, when made; only its SHA-256 is stored. A password (for the web
sign-in) is asked for twice without echo, or read from one line of stdin with
``--password-stdin``; only its argon2id hash is stored.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Annotated

import typer

from quizgen.cli._common import cli_errors, emit_json, fail, info

if TYPE_CHECKING:
    from quizgen.bank.repository import Repository

user_app = typer.Typer(help="Users of the API (admin or instructor).", no_args_is_help=True)
key_app = typer.Typer(help="API keys.", no_args_is_help=True)


def _repo() -> Repository:
    from quizgen.bank.service import default_repository

    return default_repository()


@user_app.command("create")
@cli_errors
def create(
    name: Annotated[str, typer.Argument(help="User name.")],
    role: Annotated[str, typer.Option(help="admin or instructor.")] = "instructor",
    password: Annotated[bool, typer.Option(
        "--password", help="Also set a password for the web sign-in (asked for).")] = False,
    password_stdin: Annotated[bool, typer.Option(
        "--password-stdin", help="Also set a password, read from one line of stdin.")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="One JSON document.")] = False,
) -> None:
    """Create a user and print their first API key (shown only this once)."""
    from quizgen.bank.service import create_user, set_password

    secret = _read_password(password_stdin) if password or password_stdin else None
    repo = _repo()
    if secret is not None:
        _check_password(secret)
    user, key = create_user(repo, name, role)
    if secret is not None:
        set_password(repo, name, secret)
    if json_out:
        emit_json({"user": user.name, "role": user.role, "key": key})
        return
    info(f"created {user.role} {user.name}; API key (shown once, keep it safe):")
    typer.echo(key)


@user_app.command("password")
@cli_errors
def password(
    name: Annotated[str, typer.Argument(help="User name.")],
    password_stdin: Annotated[bool, typer.Option(
        "--password-stdin", help="Read the password from one line of stdin.")] = False,
    remove: Annotated[bool, typer.Option(
        "--remove", help="Remove the password (API keys only from then on).")] = False,
) -> None:
    """Set or change a user's password for the web sign-in (ends their password sessions)."""
    from quizgen.bank.service import set_password

    if remove:
        set_password(_repo(), name, None)
        info(f"removed the password of {name}")
        return
    secret = _read_password(password_stdin)
    _check_password(secret)
    set_password(_repo(), name, secret)
    info(f"set the password of {name}")


def _read_password(from_stdin: bool) -> str:
    if from_stdin:
        return sys.stdin.readline().rstrip("\r\n")
    value: str = typer.prompt("Password", hide_input=True, confirmation_prompt=True,
                              err=True)
    return value


def _check_password(secret: str) -> None:
    from quizgen.bank.passwords import MAX_LENGTH, MIN_LENGTH

    if not MIN_LENGTH <= len(secret) <= MAX_LENGTH:
        fail(f"a password has {MIN_LENGTH} to {MAX_LENGTH} characters")


@user_app.command("list")
@cli_errors
def list_users(json_out: Annotated[bool, typer.Option("--json")] = False) -> None:
    """List users."""
    users = _repo().list_users()
    if json_out:
        emit_json([{"id": u.id, "name": u.name, "role": u.role} for u in users])
        return
    for u in users:
        typer.echo(f"{u.id:>4}  {u.name:<24} {u.role}")


@key_app.command("list")
@cli_errors
def list_keys(
    user: Annotated[str | None, typer.Option(help="Only this user's keys.")] = None,
    json_out: Annotated[bool, typer.Option("--json")] = False,
) -> None:
    """List keys (prefix only: the full key is never stored)."""
    repo = _repo()
    uid = None
    if user is not None:
        rec = repo.user_by_name(user)
        if rec is None:
            fail(f"no user {user!r}")
        uid = rec.id
    names = {u.id: u.name for u in repo.list_users()}
    keys = repo.list_keys(uid)
    rows = [{"id": k.id, "user": names.get(k.user_id, "?"), "prefix": k.prefix,
             "label": k.label, "created": k.created.isoformat(timespec="seconds"),
             "revoked": k.revoked.isoformat(timespec="seconds") if k.revoked else None}
            for k in keys]
    if json_out:
        emit_json(rows)
        return
    for r in rows:
        state = f"revoked {r['revoked']}" if r["revoked"] else "active"
        typer.echo(f"{r['id']:>4}  {r['user']:<16} {r['prefix']}…  {state}  {r['label']}")


@key_app.command("create")
@cli_errors
def create_key(
    user: Annotated[str, typer.Argument(help="User name.")],
    label: Annotated[str, typer.Option(help="What the key is for.")] = "",
) -> None:
    """Make another key for USER and print it once."""
    from quizgen.bank.service import issue_key

    repo = _repo()
    rec = repo.user_by_name(user)
    if rec is None:
        fail(f"no user {user!r}")
    key, key_id = issue_key(repo, rec.id, label)
    info(f"key {key_id} for {user} (shown once):")
    typer.echo(key)


@key_app.command("revoke")
@cli_errors
def revoke(key_id: Annotated[int, typer.Argument(help="Key id (see `quizgen key list`).")]) -> None:
    """Revoke a key; it stops working at once (within 2 s on a running server)."""
    if not _repo().revoke_key(key_id):
        fail(f"no active key {key_id}")
    info(f"revoked key {key_id}")


def register(app: typer.Typer) -> None:
    app.add_typer(user_app, name="user")
    app.add_typer(key_app, name="key")
