"""Laid-out formulas cached by content: in memory, and on disk in one SQLite file.

Laying out a formula costs 10–30 ms; an examination repeats the same formulas across sets,
keys, solutions and rebuilds, so the cache is shared across sets, papers and runs. The disk
file lives under ``get_settings().cache_dir()``; its key includes the layout version and the
matplotlib version, so an upgrade never reuses stale layouts. Writes are batched and flushed
at the end of a build (and at exit). Set ``QUIZGEN_FORMULA_CACHE=off`` to skip the disk.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import json
import os
import sqlite3
import threading
from dataclasses import dataclass
from pathlib import Path

from quizgen.render.mathtext import (
    FONTSET,
    LAYOUT_VERSION,
    REFERENCE_SIZE,
    MathBox,
    layout_uncached,
)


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


@functools.lru_cache(maxsize=1)
def _prefix() -> str:
    import matplotlib

    return f"{LAYOUT_VERSION}|{matplotlib.__version__}|{FONTSET}|{REFERENCE_SIZE:.3f}|"


def _key(tex: str) -> str:
    return hashlib.sha256((_prefix() + tex).encode()).hexdigest()


class FormulaCache:
    """Memory + optional SQLite cache of :class:`MathBox` layouts."""

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.stats = CacheStats()
        self._memory: dict[str, MathBox] = {}
        self._scaled: dict[tuple[str, float], MathBox] = {}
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
        """The layout of ``tex`` at ``size`` points (laid out once at the reference size)."""
        hit = self._scaled.get((tex, size))
        if hit is not None:
            with self._lock:
                self.stats.memory_hits += 1
            return hit
        box = self._reference(tex).scaled(size / REFERENCE_SIZE)
        with self._lock:
            if len(self._scaled) > 100_000:
                self._scaled.clear()
            self._scaled[(tex, size)] = box
        return box

    def _reference(self, tex: str) -> MathBox:
        key = _key(tex)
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
        box = layout_uncached(tex, REFERENCE_SIZE)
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
            self._scaled.clear()

    def missing(self, texs: list[str]) -> list[str]:
        """Formulas (distinct, in order) that are neither in memory nor on disk."""
        out: list[str] = []
        seen: set[str] = set()
        db = self._conn()
        for tex in texs:
            if tex in seen:
                continue
            seen.add(tex)
            key = _key(tex)
            if key in self._memory:
                continue
            if db is not None:
                try:
                    if db.execute("SELECT 1 FROM formula WHERE k = ?", (key,)).fetchone():
                        continue
                except sqlite3.Error:
                    pass
            out.append(tex)
        return out

    def add_layouts(self, boxes: dict[str, MathBox]) -> None:
        """Store layouts computed elsewhere (e.g. in worker processes)."""
        with self._lock:
            for tex, box in boxes.items():
                key = _key(tex)
                self._memory[key] = box
                if self.path is not None:
                    self._pending[key] = json.dumps(box.to_data(), separators=(",", ":"))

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


def _layout_many(texs: list[str]) -> dict[str, dict[str, object]]:
    out: dict[str, dict[str, object]] = {}
    for tex in texs:
        try:
            out[tex] = layout_uncached(tex, REFERENCE_SIZE).to_data()
        except Exception:  # reported when the renderer meets the formula itself
            continue
    return out


def prewarm(texs: list[str], *, workers: int | None = None, min_parallel: int = 40) -> int:
    """Lay out the formulas the cache lacks, on several cores when there are many.

    Returns how many were laid out. Formulas that fail are skipped here; the renderer
    raises the proper RenderError (naming the item) when it meets them.
    """
    cache = default_cache()
    todo = cache.missing(texs)
    if not todo:
        return 0
    import threading

    n_workers = workers if workers is not None else min(os.cpu_count() or 1, 4)
    # fork is cheap but unsafe once other threads exist (a lock held elsewhere would be
    # inherited locked); then spawn fresh interpreters, worth it only for larger batches.
    can_fork = os.name != "nt" and threading.active_count() == 1
    threshold = min_parallel if can_fork else max(min_parallel, 200)
    if n_workers <= 1 or len(todo) < threshold:
        results = _layout_many(todo)
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        chunks = [todo[k::n_workers] for k in range(n_workers)]
        ctx = multiprocessing.get_context("fork" if can_fork else "spawn")
        results = {}
        with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
            for part in pool.map(_layout_many, chunks):
                results.update(part)
    cache.add_layouts({tex: MathBox.from_data(data) for tex, data in results.items()})
    with cache._lock:
        cache.stats.misses += len(results)
    cache.flush()
    return len(results)
