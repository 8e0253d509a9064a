"""The web sign-in: a signed, HttpOnly, SameSite cookie that names the user and how they
signed in, checked against the database on every request.

The cookie holds no secret a client could reuse elsewhere: the user id, when it was issued,
and the *credential it rests on* — the SHA-256 of the API key (the API needs the key itself)
or a fingerprint of the stored password hash. So revoking the key, changing the password or
deleting the user ends the session at once, and the timestamp signed with it ends every
session after ``session_hours`` whatever the browser does with the cookie's own expiry.
"""

from __future__ import annotations

import hashlib
import os
import secrets
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from itsdangerous import BadSignature, URLSafeTimedSerializer

from quizgen.bank.repository import Repository
from quizgen.bank.service import ANONYMOUS, Principal
from quizgen.settings import Settings

COOKIE = "quizgen_session"
SECRET_FILE = "web-secret"


def load_secret(settings: Settings) -> str:
    """The signing secret: the setting, or one random secret per data dir (shared by every
    worker process and kept across restarts, so a restart does not sign everyone out)."""
    if settings.session_secret:
        return settings.session_secret
    path = settings.data_dir / SECRET_FILE
    try:
        return path.read_text().strip()
    except FileNotFoundError:
        pass
    path.parent.mkdir(parents=True, exist_ok=True)
    return _create_secret(path)


def _create_secret(path: Path) -> str:
    secret = secrets.token_urlsafe(48)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:  # another worker made it first
        return path.read_text().strip()
    with os.fdopen(fd, "w") as f:
        f.write(secret)
    return secret


def password_fingerprint(stored_hash: str) -> str:
    """A short digest of a stored password hash: changes whenever the password does."""
    return hashlib.sha256(stored_hash.encode()).hexdigest()[:24]


@dataclass(frozen=True)
class SessionData:
    user_id: int
    key_hash: str | None = None  # signed in with this API key (its SHA-256)
    password: str | None = None  # signed in with the password of this fingerprint

    def as_dict(self) -> dict[str, Any]:
        return {"u": self.user_id, "k": self.key_hash, "p": self.password,
                "n": secrets.token_urlsafe(8)}


class SessionCodec:
    """Signs and checks session cookies (itsdangerous, with the issue time in the signature)."""

    def __init__(self, secret: str, max_age_seconds: float) -> None:
        self._serializer = URLSafeTimedSerializer(secret, salt="quizgen-web-session")
        self.max_age = int(max_age_seconds)

    def dumps(self, data: SessionData) -> str:
        return str(self._serializer.dumps(data.as_dict()))

    def loads(self, cookie: str | None) -> SessionData | None:
        if not cookie or len(cookie) > 1000:
            return None
        try:
            raw = self._serializer.loads(cookie, max_age=self.max_age)
        except (BadSignature, ValueError, TypeError):  # SignatureExpired is a BadSignature
            return None
        if not isinstance(raw, dict) or not isinstance(raw.get("u"), int):
            return None
        key, pw = raw.get("k"), raw.get("p")
        if not (isinstance(key, str) or isinstance(pw, str)):
            return None
        return SessionData(raw["u"], key if isinstance(key, str) else None,
                           pw if isinstance(pw, str) else None)


def principal_of(repo: Repository, data: SessionData | None) -> Principal:
    """The signed-in user while the credential the session rests on still holds."""
    if data is None:
        return ANONYMOUS
    if data.key_hash is not None:
        user = repo.user_by_key_hash(data.key_hash)
        if user is None or user.id != data.user_id:
            return ANONYMOUS
        return Principal.of(user)
    user = repo.get_user(data.user_id)
    stored = repo.password_hash(data.user_id) if user is not None else None
    if user is None or stored is None or data.password is None or not secrets.compare_digest(
            password_fingerprint(stored), data.password):
        return ANONYMOUS
    return Principal.of(user)
