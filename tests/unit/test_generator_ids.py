"""Generator ids: one naming scheme, and every former id still resolves (stored variants,
paper specs and database rows name generators by the id they were made with)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from quizgen.errors import GenerationError
from quizgen.generators.base import variant_id
from quizgen.generators.registry import (
    aliases,
    canonical_id,
    generate_variants,
    get_generator,
    list_generators,
    register,
)

ID = re.compile(r"^[a-z]+(-[a-z]+)*\.[a-z0-9]+(-[a-z0-9]+)*$")
#: Recorded with the code before the rename: (variant id, params, key slot, item id) per seed.
BEFORE = json.loads((Path(__file__).parents[1] / "fixtures" / "generators"
                     / "renamed_ids.json").read_text())


def test_ids_follow_one_scheme() -> None:
    families = {g.id.split(".")[0] for g in list_generators()}
    for g in list_generators():
        assert ID.match(g.id), f"{g.id}: ids are family.name, lower-case words joined by '-'"
    assert "yaml" not in families, "a family names a physical topic, not how it is written"
    tokens = {f: set(f.split("-")) for f in families}
    distinct = {("work", "virtual-work")}  # work done by a force vs the principle of virtual work
    for a in families:
        for b in families:
            assert a == b or (a, b) in distinct or not tokens[a] <= tokens[b], (
                f"families {a!r} and {b!r} name the same topic twice")


def test_every_former_id_resolves_to_the_renamed_generator() -> None:
    table = aliases()
    assert set(table) == set(BEFORE)
    for old, new in table.items():
        assert canonical_id(old) == new
        assert get_generator(old) is get_generator(new)
        assert old not in {g.id for g in list_generators()}


@pytest.mark.parametrize("old", sorted(BEFORE))
def test_former_id_gives_byte_identical_items(old: str) -> None:
    new = canonical_id(old)
    gen = get_generator(new)
    for form in gen.forms:
        a = [i.model_dump_json() for i in generate_variants(old, 11, 3, form)]
        b = [i.model_dump_json() for i in generate_variants(new, 11, 3, form)]
        assert a == b
        assert all(json.loads(x)["variant"]["generator"] == new for x in a)


@pytest.mark.parametrize("old", sorted(BEFORE))
def test_rename_keeps_variant_ids_params_and_key_slot(old: str) -> None:
    """Ids derive from the first published id, so an LMS re-import finds the same questions."""
    gen = get_generator(old)
    assert gen.identity == old
    for row in BEFORE[old]:
        item = gen.generate(row["seed"], 0, row["form"])
        assert item.variant is not None
        assert item.variant.variant_id == row["variant_id"]
        assert item.variant.variant_id == variant_id(old, gen.version, item.variant.params,
                                                     row["form"])
        assert dict(item.variant.params) == row["params"]
        if row["key"] is not None:
            assert item.correct_index() == row["key"]  # type: ignore[union-attr]


def test_an_alias_cannot_shadow_another_generator() -> None:
    taken = get_generator("rotating-bead.position")
    clone = type(taken)()
    clone.id = "rotating-bead.other"  # type: ignore[misc]
    clone.aliases = ("bead.rotating-wire",)  # already a former id of rotating-bead.distance
    with pytest.raises(GenerationError, match="taken"):
        register(clone)
