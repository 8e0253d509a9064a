"""Registry of generators (Python classes and declarative YAML ones).

Public contract used by papers, exporters, API and CLI:

* ``list_generators() -> list[Generator]`` (sorted by id)
* ``get_generator(id) -> Generator`` (raises ``NotFoundError``); a former id (an alias, see
  :attr:`~quizgen.generators.base.Generator.aliases`) resolves to the renamed generator
* ``canonical_id(id) -> str`` — the current id of an id or alias
* ``generate_variants(id, seed, count, form="mcq", params=None) -> list[Item]`` — variant k is
  ``generate(seed, k, form)``, so ``count=5`` is a prefix of ``count=50``.
"""

from __future__ import annotations

from collections.abc import Mapping

from quizgen import forksafe
from quizgen.domain import Item
from quizgen.errors import GenerationError, NotFoundError
from quizgen.generators.base import Form, Generator, ParamValue

_REGISTRY: dict[str, Generator] = {}
_ALIASES: dict[str, str] = {}  # former id -> current id
_LOADED = False
_LOADING = False
_LOCK = forksafe.rlock()

MAX_VARIANTS_PER_CALL = 10_000


def register(gen: Generator) -> Generator:
    if not gen.id:
        raise GenerationError("a generator needs an id")
    for name in (gen.id, *gen.aliases):
        owner = _REGISTRY.get(name) or _REGISTRY.get(_ALIASES.get(name, ""))
        if owner is not None and owner.id != gen.id:
            raise GenerationError(f"generator id {name!r} is taken by {owner.id!r}")
    _REGISTRY[gen.id] = gen
    for alias in gen.aliases:
        _ALIASES[alias] = gen.id
    return gen


def _load_builtin() -> None:
    """Import the shipped modules once; other threads wait until the registry is complete."""
    global _LOADED, _LOADING
    if _LOADED:
        return
    with _LOCK:
        if _LOADED or _LOADING:  # _LOADING: a module being imported asked again (same thread)
            return
        _LOADING = True
        try:
            from quizgen.generators import builtin

            builtin.load_all(register)
        finally:
            _LOADING = False
        _LOADED = True


def list_generators() -> list[Generator]:
    _load_builtin()
    return [_REGISTRY[k] for k in sorted(_REGISTRY)]


def canonical_id(gen_id: str) -> str:
    """The current id of ``gen_id`` (itself unless it is a former id of a renamed generator)."""
    _load_builtin()
    return _ALIASES.get(gen_id, gen_id)


def aliases() -> dict[str, str]:
    """Every former id and the current id it resolves to."""
    _load_builtin()
    return dict(_ALIASES)


def get_generator(gen_id: str) -> Generator:
    _load_builtin()
    try:
        return _REGISTRY[_ALIASES.get(gen_id, gen_id)]
    except KeyError:
        raise NotFoundError(f"no generator {gen_id!r}") from None


def generate_variants(
    gen_id: str,
    seed: int,
    count: int,
    form: Form = "mcq",
    params: Mapping[str, ParamValue] | None = None,
) -> list[Item]:
    if count < 0 or count > MAX_VARIANTS_PER_CALL:
        raise GenerationError(f"count must be between 0 and {MAX_VARIANTS_PER_CALL}")
    gen = get_generator(gen_id)
    return [gen.generate(seed, k, form, params) for k in range(count)]
