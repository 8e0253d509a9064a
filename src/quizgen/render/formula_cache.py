"""Laid-out formulas cached by content: in memory, and on disk in one SQLite file.

Laying out a formula costs 10–30 ms; an examination repeats the same formulas across sets,
keys, solutions and rebuilds, so the cache is shared across sets, papers and runs. The disk
file lives under ``get_settings().cache_dir()``; its key includes the layout version and the
matplotlib version, so an upgrade never reuses stale layouts. Writes are batched and flushed
at the end of a build (and at exit). Set ``QUIZGEN_FORMULA_CACHE=off`` to skip the disk.
"""

from __future__ import annotations

import atexit
import hashlib
import json
import os
import sqlite3
import threading
from dataclasses import dataclass
from pathlib import Path

from quizgen.render.mathtext import FONTSET, LAYOUT_VERSION, MathBox, layout_uncached


@dataclass
class CacheStats:
    memory_hits: int = 0
    disk_hits: int = 0
    misses: int = 0

    @property
    def lookups(self) -> int:
        return self.memory_hits + self.disk_hits + self.misses

    @property
    def hit_rate(self) -> float:
        return (self.memory_hits + self.disk_hits) / self.lookups if self.lookups else 0.0

    def as_dict(self) -> dict[str, float]:
        return {
            "memory_hits": self.memory_hits,
            "disk_hits": self.disk_hits,
            "misses": self.misses,
            "hit_rate": round(self.hit_rate, 4),
        }


def _key(tex: str, size: float) -> str:
    import matplotlib

    body = f"{LAYOUT_VERSION}|{matplotlib.__version__}|{FONTSET}|{size:.3f}|{tex}"
    return hashlib.sha256(body.encode()).hexdigest()


class FormulaCache:
    """Memory + optional SQLite cache of :class:`MathBox` layouts."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.stats = CacheStats()
        self._memory: dict[str, MathBox] = {}
        self._pending: dict[str, str] = {}
        self._lock = threading.Lock()
        self._db: sqlite3.Connection | None = None

    def _conn(self) -> sqlite3.Connection | None:
        if self.path is None:
            return None
        if self._db is None:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                db = sqlite3.connect(self.path, timeout=10, check_same_thread=False)
                db.execute("PRAGMA journal_mode=WAL")
                db.execute("PRAGMA synchronous=OFF")
                db.execute("CREATE TABLE IF NOT EXISTS formula (k TEXT PRIMARY KEY, v TEXT NOT NULL)")
                db.commit()
                self._db = db
            except (OSError, sqlite3.Error):
                self.path = None  # an unwritable cache dir must not break rendering
                return None
        return self._db

    def get_or_layout(self, tex: str, size: float) -> MathBox:
        key = _key(tex, size)
        with self._lock:
            box = self._memory.get(key)
            if box is not None:
                self.stats.memory_hits += 1
                return box
            db = self._conn()
            if db is not None:
                try:
                    row = db.execute("SELECT v FROM formula WHERE k = ?", (key,)).fetchone()
                except sqlite3.Error:
                    row = None
                if row is not None:
                    box = MathBox.from_data(json.loads(row[0]))
                    self._memory[key] = box
                    self.stats.disk_hits += 1
                    return box
        box = layout_uncached(tex, size)
        with self._lock:
            self.stats.misses += 1
            self._memory[key] = box
            if self.path is not None:
                self._pending[key] = json.dumps(box.to_data(), separators=(",", ":"))
        return box

    def flush(self) -> None:
        """Write pending layouts to disk."""
        with self._lock:
            if not self._pending:
                return
            db = self._conn()
            if db is None:
                self._pending.clear()
                return
            try:
                db.executemany(
                    "INSERT OR REPLACE INTO formula (k, v) VALUES (?, ?)", list(self._pending.items())
                )
                db.commit()
            except sqlite3.Error:
                pass
            self._pending.clear()

    def clear_memory(self) -> None:
        with self._lock:
            self._memory.clear()

    def reset_stats(self) -> None:
        self.stats = CacheStats()


_DEFAULT: FormulaCache | None = None


def default_cache() -> FormulaCache:
    """The process-wide cache (disk file under the settings' cache dir)."""
    global _DEFAULT
    if _DEFAULT is None:
        path: Path | None
        if os.environ.get("QUIZGEN_FORMULA_CACHE", "").lower() in ("off", "0", "no"):
            path = None
        else:
            from quizgen.settings import get_settings

            path = get_settings().cache_dir() / "formulas.sqlite3"
        _DEFAULT = FormulaCache(path)
        atexit.register(_DEFAULT.flush)
    return _DEFAULT


def set_default_cache(cache: FormulaCache | None) -> None:
    """Replace the process-wide cache (benchmarks and tests)."""
    global _DEFAULT
    if _DEFAULT is not None:
        _DEFAULT.flush()
    _DEFAULT = cache
