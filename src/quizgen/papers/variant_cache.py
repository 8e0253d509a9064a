"""On-disk cache of generated variants, so rebuilding a paper does not re-run the generators.

A variant is fully determined by (generator id, version, seed, index, form); the key also
includes a fingerprint of the generator (its declared info and the source of its module), so
editing a generator without bumping its version never serves a stale item. Stored as the
item's JSON in one SQLite file under ``get_settings().cache_dir()``.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import sqlite3
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

from quizgen import forksafe
from quizgen.assemble import GeneratorSource, VariantMaker
from quizgen.domain import Item, canonical_json, parse_item
from quizgen.generators.base import Form, ParamValue


@lru_cache(maxsize=256)
def _module_digest(module_file: str) -> str:
    try:
        return hashlib.sha256(Path(module_file).read_bytes()).hexdigest()[:16]
    except OSError:
        return "?"


def fingerprint(gen: Any) -> str:
    """Generator id + version + declared info + its module's source digest."""
    from quizgen import __version__

    try:
        info = canonical_json(gen.info())
    except Exception:  # a minimal generator without info(): id and version suffice
        info = ""
    try:
        source = _module_digest(inspect.getfile(type(gen)))
    except TypeError:
        source = "?"
    body = f"{__version__}|{gen.id}|{getattr(gen, 'version', '')}|{info}|{source}"
    return hashlib.sha256(body.encode()).hexdigest()[:24]


class _Store:
    def __init__(self, path: Path | None) -> None:
        self.path = path
        self.db: sqlite3.Connection | None = None
        self.lock = forksafe.lock()
        self.pending: dict[str, str] = {}
        self.hits = 0
        self.misses = 0

    def conn(self) -> sqlite3.Connection | None:
        if self.path is None:
            return None
        if self.db is None:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                db = sqlite3.connect(self.path, timeout=10, check_same_thread=False)
                db.execute("PRAGMA journal_mode=WAL")
                db.execute("PRAGMA synchronous=OFF")
                db.execute("CREATE TABLE IF NOT EXISTS variant (k TEXT PRIMARY KEY, v TEXT)")
                db.commit()
                self.db = db
            except (OSError, sqlite3.Error):
                self.path = None
                return None
        return self.db

    def get(self, key: str) -> str | None:
        with self.lock:
            if key in self.pending:
                return self.pending[key]
            db = self.conn()
            if db is None:
                return None
            try:
                row = db.execute("SELECT v FROM variant WHERE k = ?", (key,)).fetchone()
            except sqlite3.Error:
                return None
            return str(row[0]) if row else None

    def put(self, key: str, value: str) -> None:
        with self.lock:
            if self.path is not None:
                self.pending[key] = value

    def flush(self) -> None:
        with self.lock:
            db = self.conn()
            if db is not None and self.pending:
                try:
                    db.executemany("INSERT OR REPLACE INTO variant (k, v) VALUES (?, ?)",
                                   list(self.pending.items()))
                    db.commit()
                except sqlite3.Error:
                    pass
            self.pending.clear()


class _CachedGenerator:
    """Serves variants from the cache; the real generator is loaded only on a miss."""

    def __init__(self, gen_id: str, source: CachedGenerators) -> None:
        self.gen_id = gen_id
        self.source = source
        self._inner: VariantMaker | None = None
        self._prefix: str | None = None

    @property
    def id(self) -> str:
        return self.gen_id

    def _real(self) -> VariantMaker:
        if self._inner is None:
            self._inner = self.source.inner.get_generator(self.gen_id)
        return self._inner

    def prefix(self) -> str:
        if self._prefix is None:
            if self.source.code_digest is not None:
                self._prefix = f"{self.source.code_digest}|{self.gen_id}"
            else:
                self._prefix = fingerprint(self._real())
        return self._prefix

    def constants(self, params: Mapping[str, ParamValue]) -> dict[str, float]:
        """The real generator's constants (loads it: asked only when instructions quote one)."""
        found = getattr(self._real(), "constants", None)
        return dict(found(params)) if callable(found) else {}

    def generate(self, seed: int, index: int = 0, form: Form = "mcq") -> Item:
        store, memory = self.source.store, self.source.memory
        key = f"{self.prefix()}|{seed}|{index}|{form}"
        item = memory.get(key)
        if item is not None:
            store.hits += 1
            return item
        raw = store.get(key)
        if raw is not None:
            item = parse_item(json.loads(raw))
            store.hits += 1
        else:
            item = self._real().generate(seed, index, form)
            store.misses += 1
            store.put(key, json.dumps(item.model_dump(mode="json"), ensure_ascii=False))
        memory[key] = item
        return item


def code_digest() -> str:
    """Digest of the code generators depend on (file names, sizes, mtimes): any edit to a
    generator, the symbolic core or the domain model invalidates every cached variant."""
    import quizgen

    root = Path(quizgen.__file__).resolve().parent
    skip = {"render", "papers", "api", "cli", "db", "exporters", "importers", "bank"}
    rows: list[str] = [quizgen.__version__]
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        if rel.parts[0] in skip or path.suffix not in (".py", ".yaml", ".yml", ".json"):
            continue
        st = path.stat()
        rows.append(f"{rel}:{st.st_size}:{st.st_mtime_ns}")
    return hashlib.sha256("\n".join(rows).encode()).hexdigest()[:24]


class CachedGenerators:
    """A :class:`GeneratorSource` that memoises variants in memory and on disk.

    With ``code_digest`` given (the shipped registry), cache keys come from the source tree,
    so a warm build never even imports the generators; otherwise each generator's own
    :func:`fingerprint` is used.
    """

    def __init__(self, inner: GeneratorSource, path: Path | None,
                 code_digest: str | None = None) -> None:
        self.inner = inner
        self.store = _Store(path)
        self.memory: dict[str, Item] = {}
        self.code_digest = code_digest
        self._wrapped: dict[str, _CachedGenerator] = {}

    def get_generator(self, gen_id: str) -> VariantMaker:
        wrapped = self._wrapped.get(gen_id)
        if wrapped is None:
            if self.code_digest is None:  # unknown ids fail here, as with the registry
                self.inner.get_generator(gen_id)
            wrapped = _CachedGenerator(gen_id, self)
            self._wrapped[gen_id] = wrapped
        return wrapped

    def flush(self) -> None:
        self.store.flush()

    def trim(self, max_items: int) -> None:
        """Keep memory bounded in a long build (a class where every paper draws new
        variants): past ``max_items`` variants in memory, write them out and start over."""
        if len(self.memory) > max_items:
            self.flush()
            self.memory.clear()


_DEFAULT: CachedGenerators | None = None
_INHERITED: list[object] = []  # the parent's stores in a forked child: never closed


def memory_only() -> None:
    """In a child forked from a process with other threads: variants from memory only, no
    SQLite (see :func:`quizgen.render.formula_cache.memory_only`)."""
    import os

    os.environ["QUIZGEN_FORMULA_CACHE"] = "off"
    if _DEFAULT is not None:
        _INHERITED.append(_DEFAULT.store)
        _DEFAULT.store = _Store(None)


def default_generators() -> CachedGenerators:
    """The shipped registry behind the process-wide variant cache."""
    global _DEFAULT
    if _DEFAULT is None:
        import os

        from quizgen.generators import registry
        from quizgen.settings import get_settings

        off = os.environ.get("QUIZGEN_FORMULA_CACHE", "").lower() in ("off", "0", "no")
        path = None if off else get_settings().cache_dir() / "variants.sqlite3"
        _DEFAULT = CachedGenerators(registry, path, code_digest())
    return _DEFAULT
