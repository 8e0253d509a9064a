"""Where shipped data (banks, templates, migrations) lives, in a wheel or in a checkout."""

from __future__ import annotations

from pathlib import Path

_PKG = Path(__file__).resolve().parent
_WHEEL_DATA = _PKG / "_data"
_CHECKOUT_ROOT = _PKG.parent.parent


def data_root() -> Path:
    """The folder holding ``banks/``, ``templates/`` and ``migrations/``."""
    if (_WHEEL_DATA / "banks").is_dir():
        return _WHEEL_DATA
    return _CHECKOUT_ROOT


def shipped_banks_dir() -> Path:
    return data_root() / "banks"


def templates_dir() -> Path:
    return data_root() / "templates"


def migrations_dir() -> Path:
    return data_root() / "migrations"


def alembic_ini() -> Path:
    return data_root() / "alembic.ini"
