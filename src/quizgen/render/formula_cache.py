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

from quizgen import forksafe
from quizgen.errors import RenderError
from quizgen.render.digit_slots import (
    EmissionOrder,
    digit_metrics,
    emission_order,
    fill,
    plan,
    spelled_order,
)
from quizgen.render.mathtext import (
    FONTSET,
    LAYOUT_VERSION,
    REFERENCE_SIZE,
    MathBox,
    layout_uncached,
)

_NO_ORDER = "null"  # stored for a structure whose digit glyphs cannot be mapped
MAX_FRESH = 20_000  # entries a memory-only child keeps to hand back to its parent
MAX_ABSORBED = 50_000  # layouts a parent keeps in memory from its children before starting over


@dataclass
class FreshEntries:
    """What a cache computed since it began collecting: laid-out formulas and digit orders
    by key, for the process that forked it to keep (:meth:`FormulaCache.absorb`)."""

    boxes: dict[str, MathBox]
    orders: dict[str, EmissionOrder | None]

    def __len__(self) -> int:
        return len(self.boxes) + len(self.orders)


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


def _order_key(structure: str) -> str:
    return hashlib.sha256((_prefix() + "order|" + structure).encode()).hexdigest()


class FormulaCache:
    """Memory + optional SQLite cache of :class:`MathBox` layouts.

    A formula with numbers is made from two shared entries (:mod:`quizgen.render.digit_slots`):
    the layout of its stand-in (each number replaced by one with the same metrics) and the
    order its structure emits digits in. Every variant of a generated formula reuses both.
    """

    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.stats = CacheStats()
        self._memory: dict[str, MathBox] = {}
        self._orders: dict[str, EmissionOrder | None] = {}
        self._scaled: dict[tuple[str, float], MathBox] = {}
        self._pending: dict[str, str] = {}
        self._lock = forksafe.lock()
        self._db: sqlite3.Connection | None = None
        self._fresh: FreshEntries | None = None  # collected for the parent (memory-only child)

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
        slots = plan(tex)
        metrics = digit_metrics() if slots is not None else None
        if slots is not None and metrics is not None:
            try:
                stand_in = self._whole(slots.stand_in)
            except RenderError:
                stand_in = None  # the formula's own layout reports its error
            if stand_in is not None:
                order = (spelled_order(stand_in, slots, metrics) if slots.spelled
                         else self._order(slots.structure))
                if order is not None:
                    box = fill(stand_in, order, slots.digits, metrics.font_files)
                    if box is not None:
                        return box
        return self._whole(tex)

    def _order(self, structure: str) -> EmissionOrder | None:
        """Where the digits of ``structure`` are emitted (learnt once; None if unmappable)."""
        key = _order_key(structure)
        with self._lock:
            if key in self._orders:
                return self._orders[key]
            value = self._stored(key)
            if value is not None:
                found = None if value == _NO_ORDER else EmissionOrder.from_data(json.loads(value))
                self._orders[key] = found
                return found
        try:
            order = emission_order(structure)
        except RenderError:
            order = None
        self._store_order(key, order)
        return order

    def _store_order(self, key: str, order: EmissionOrder | None) -> None:
        with self._lock:
            self._orders[key] = order
            fresh = self._fresh
            if fresh is not None and len(fresh) < MAX_FRESH:
                fresh.orders[key] = order
            if self.path is not None:
                self._pending[key] = (
                    _NO_ORDER if order is None
                    else json.dumps(order.to_data(), separators=(",", ":"))
                )

    def _stored(self, key: str) -> str | None:
        """The disk entry under ``key`` (the caller holds the lock or owns the cache)."""
        db = self._conn()
        if db is None:
            return None
        try:
            row = db.execute("SELECT v FROM formula WHERE k = ?", (key,)).fetchone()
        except sqlite3.Error:
            return None
        return None if row is None else str(row[0])

    def _whole(self, tex: str) -> MathBox:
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
            self._keep_fresh(key, box)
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

    def _keep_fresh(self, key: str, box: MathBox) -> None:
        fresh = self._fresh
        if fresh is not None and len(fresh) < MAX_FRESH:
            fresh.boxes[key] = box

    def clear_memory(self) -> None:
        with self._lock:
            self._scaled.clear()
            if self.path is None and self._fresh is not None:
                return  # a memory-only child: emptying it would only lay everything out again
            self._memory.clear()
            self._orders.clear()

    def collect_fresh(self) -> None:
        """From now on keep what is computed here, for :meth:`take_fresh`."""
        with self._lock:
            self._fresh = FreshEntries({}, {})

    def take_fresh(self) -> FreshEntries | None:
        """What was computed since :meth:`collect_fresh` (and collecting starts over)."""
        with self._lock:
            fresh = self._fresh
            if fresh is not None:
                self._fresh = FreshEntries({}, {})
            return fresh

    def absorb(self, fresh: FreshEntries) -> None:
        """Keep what a child computed: in memory, where the next child forked inherits it,
        and on disk. Past ``MAX_ABSORBED`` layouts in memory, memory starts over."""
        with self._lock:
            if len(self._memory) + len(fresh.boxes) > MAX_ABSORBED:
                self._memory.clear()
                self._orders.clear()
                self._scaled.clear()
            self._memory.update(fresh.boxes)
            self._orders.update(fresh.orders)
            if self.path is not None:
                for key, box in fresh.boxes.items():
                    self._pending[key] = json.dumps(box.to_data(), separators=(",", ":"))
                for key, order in fresh.orders.items():
                    self._pending[key] = (
                        _NO_ORDER if order is None
                        else json.dumps(order.to_data(), separators=(",", ":")))
        self.flush()

    def load_stored(self, limit: int) -> int:
        """Read up to ``limit`` stored entries into memory (a process about to fork children
        that cannot read the disk themselves); how many were read."""
        with self._lock:
            db = self._conn()
            if db is None:
                return 0
            try:
                rows = db.execute("SELECT k, v FROM formula LIMIT ?", (limit,)).fetchall()
            except sqlite3.Error:
                return 0
            read = 0
            for key, value in rows:
                if key in self._memory or key in self._orders:
                    continue
                data = json.loads(value)
                if data is None:
                    self._orders[key] = None
                elif "pos" in data:
                    self._orders[key] = EmissionOrder.from_data(data)
                else:
                    self._memory[key] = MathBox.from_data(data)
                read += 1
            return read

    def missing(self, texs: list[str]) -> list[str]:
        """What a cold cache must lay out for ``texs`` (distinct, in order).

        A formula with numbers stands for its stand-in and its structure (a structure is
        written ``order|`` + formula); other formulas stand for themselves.
        """
        out: list[str] = []
        seen: set[str] = set()

        def need(work: str, key: str, memory: dict[str, object]) -> None:
            if work in seen:
                return
            seen.add(work)
            if key not in memory and self._stored(key) is None:
                out.append(work)

        orders: dict[str, object] = self._orders  # type: ignore[assignment]
        memory: dict[str, object] = self._memory  # type: ignore[assignment]
        for tex in texs:
            slots = plan(tex)
            if slots is None:
                need(tex, _key(tex), memory)
                continue
            if not slots.spelled:
                need("order|" + slots.structure, _order_key(slots.structure), orders)
            need(slots.stand_in, _key(slots.stand_in), memory)
        return out

    def add_work(self, results: dict[str, dict[str, object] | None]) -> int:
        """Store what :func:`do_work` computed (e.g. in worker processes); how many entries."""
        for work, data in results.items():
            if work.startswith("order|"):
                order = None if data is None else EmissionOrder.from_data(data)  # type: ignore[arg-type]
                self._store_order(_order_key(work[len("order|"):]), order)
            elif data is not None:
                self.add_layouts({work: MathBox.from_data(data)})
        return len(results)

    def add_layouts(self, boxes: dict[str, MathBox]) -> None:
        """Store layouts computed elsewhere (e.g. in worker processes)."""
        with self._lock:
            for tex, box in boxes.items():
                key = _key(tex)
                self._memory[key] = box
                self._keep_fresh(key, box)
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


_INHERITED: list[FormulaCache] = []  # the parent's caches in a forked child: never closed


def _replace_default(path: Path | None) -> None:
    global _DEFAULT
    if _DEFAULT is not None:
        old = _DEFAULT
        _INHERITED.append(old)  # closing its connection here would touch the parent's SQLite
        _DEFAULT = FormulaCache(path)
        _DEFAULT._memory = dict(old._memory)
        _DEFAULT._orders = dict(old._orders)
        _DEFAULT._scaled = dict(old._scaled)


def _after_fork_in_child() -> None:
    """A forked worker (a limited build) opens its own database connection: SQLite
    connections must not cross a fork. The parent's object is kept, never closed."""
    if _DEFAULT is not None:
        _replace_default(_DEFAULT.path)


def memory_only() -> None:
    """In a child forked from a process with other threads: no SQLite at all (one of those
    threads may have held one of SQLite's process-wide locks at the fork, and the child would
    wait on it for ever); the layouts inherited in memory are kept, and what the child lays
    out is collected for its parent (:func:`take_fresh`)."""
    os.environ["QUIZGEN_FORMULA_CACHE"] = "off"
    _replace_default(None)
    default_cache().collect_fresh()


def take_fresh() -> FreshEntries | None:
    """In a memory-only child: what it laid out, to hand back to its parent."""
    return None if _DEFAULT is None else _DEFAULT.take_fresh()


os.register_at_fork(after_in_child=_after_fork_in_child)


def set_default_cache(cache: FormulaCache | None) -> None:
    """Replace the process-wide cache (benchmarks and tests)."""
    global _DEFAULT
    if _DEFAULT is not None:
        _DEFAULT.flush()
    _DEFAULT = cache


def do_work(work: str) -> dict[str, object] | None:
    """One entry of :meth:`FormulaCache.missing`: a structure's digit order, or a layout."""
    if work.startswith("order|"):
        order = emission_order(work[len("order|"):])
        return None if order is None else dict(order.to_data())
    return layout_uncached(work, REFERENCE_SIZE).to_data()


def _layout_many(works: list[str]) -> dict[str, dict[str, object] | None]:
    out: dict[str, dict[str, object] | None] = {}
    for work in works:
        try:
            out[work] = do_work(work)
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

    n_workers = workers if workers is not None else min(os.cpu_count() or 1, 4)
    # fork is cheap but unsafe once other threads exist (a lock held elsewhere would be
    # inherited locked); then spawn fresh interpreters, worth it only for larger batches.
    can_fork = os.name != "nt" and threading.active_count() == 1
    threshold = min_parallel if can_fork else max(min_parallel, 200)
    results: dict[str, dict[str, object] | None]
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
    stored = cache.add_work(results)
    with cache._lock:
        cache.stats.misses += stored
    cache.flush()
    return len(results)
