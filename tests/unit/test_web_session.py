"""The web session cookie: signed, expiring, and resting on the credential it was made from."""

from __future__ import annotations

import time

import pytest

from quizgen.bank import service as svc
from quizgen.bank.memory import MemoryRepository
from quizgen.web.session import SessionCodec, SessionData, password_fingerprint, principal_of


def test_round_trip_tampering_and_expiry(monkeypatch: pytest.MonkeyPatch) -> None:
    codec = SessionCodec("s3cret", max_age_seconds=3600)
    cookie = codec.dumps(SessionData(7, key_hash="ab" * 32))
    assert codec.loads(cookie) == SessionData(7, key_hash="ab" * 32)
    assert SessionCodec("another secret", 3600).loads(cookie) is None
    body, _, sig = cookie.rpartition(".")
    assert codec.loads(body + "." + sig[::-1]) is None
    assert codec.loads("") is None and codec.loads("x" * 2000) is None
    real = time.time
    monkeypatch.setattr(time, "time", lambda: real() + 3601)  # itsdangerous reads time.time
    assert codec.loads(cookie) is None
    monkeypatch.setattr(time, "time", lambda: real() + 3500)
    assert codec.loads(cookie) is not None


def test_a_session_ends_with_its_key_or_password() -> None:
    repo = MemoryRepository()
    user, key = svc.create_user(repo, "dee", "instructor")
    by_key = SessionData(user.id, key_hash=svc.hash_key(key))
    assert principal_of(repo, by_key).name == "dee"
    assert principal_of(repo, SessionData(user.id + 1, key_hash=svc.hash_key(key))).anonymous
    svc.set_password(repo, "dee", "first secret")
    stored = repo.password_hash(user.id)
    assert stored is not None
    by_password = SessionData(user.id, password=password_fingerprint(stored))
    assert principal_of(repo, by_password).name == "dee"
    svc.set_password(repo, "dee", "second secret")
    assert principal_of(repo, by_password).anonymous
    for k in repo.list_keys(user.id):
        repo.revoke_key(k.id)
    assert principal_of(repo, by_key).anonymous
    assert principal_of(repo, None).anonymous
