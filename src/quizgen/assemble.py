"""Assembly: a paper spec + candidate items + generators + seed → lettered sets with keys.

Pure: no file I/O, no rendering. Deterministic from ``spec.seed``: all randomness comes from
``make_rng`` streams consumed through :func:`draw_index` (raw 64-bit draws, stable across
numpy versions), so the same spec gives the same questions, order, options and keys.

Rules enforced here:

* no item twice in a paper; no two variants of one generator with the same parameters
  (within a set; across sets too where the generator's grid allows);
* question order (within each section) and option order shuffled per set; options marked
  ``fixed_position`` stay put, items with ``shuffle: false`` keep their order;
* letter references such as "Both (a) and (b)" are rewritten to the options' new letters;
  symbolic references (``{{opt:3}}``, :mod:`quizgen.domain.option_refs`) in the stem, the
  options, the feedback and the solution are printed as the set's letters;
* constants the instructions quote (``{{const:g}}``) are the ones the generated questions
  use (:mod:`quizgen.papers.constants`);
* the correct letters of single-choice questions are balanced: targets are assigned to the
  least-used letter each question can reach (most constrained questions first), so counts
  stay within ±1 of uniform wherever the item mix allows.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from quizgen.domain import (
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    Option,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
    canonical_json,
    option_refs,
)
from quizgen.errors import AssemblyError, QuizgenError
from quizgen.generators.base import Form, draw_index, make_rng
from quizgen.papers.constants import mentions_constants, resolve_constants
from quizgen.papers.spec import PaperSpec, Section
from quizgen.symbolic.numeric import format_key

LETTERS = "abcdefghijklmnopqrstuvwxyz"
_REF = re.compile(r"\(([a-zA-Z])\)")
_MAX_TRIES_PER_VARIANT = 25


class VariantMaker(Protocol):
    """The part of a :class:`~quizgen.generators.base.Generator` that assembly uses."""

    @property
    def id(self) -> str: ...

    def generate(self, seed: int, index: int = 0, form: Form = "mcq") -> Item: ...


class MeasuredItem(Protocol):
    """What selection reads of an item's statistics (:mod:`quizgen.bank.statistics`)."""

    @property
    def facility(self) -> float | None: ...

    @property
    def flagged(self) -> bool: ...


class GeneratorSource(Protocol):
    """What assembly needs from the generator registry (``quizgen.generators.registry``)."""

    def get_generator(self, gen_id: str) -> VariantMaker: ...


@dataclass(frozen=True)
class Question:
    """One numbered question of one set, as printed, with its key."""

    number: int
    section: int
    item: Item  # as printed: options permuted, letter references rewritten
    source: Item  # the item as it came from the bank / generator
    marks: float
    negative_marks: float
    permutation: tuple[int, ...] = ()  # printed option k is source option permutation[k]
    match_order: tuple[int, ...] = ()  # matching: printed match k is answer match match_order[k]
    key: str = ""  # letters ("c", "a,c"), "True"/"False", match pairs; "" for essays
    key_value: str = ""  # the answer in words: option text, number with unit, …
    symbolic: Item | None = None  # as printed, but option references kept as {{opt:N}}

    @property
    def portable(self) -> Item:
        """The printed item with option references still symbolic: what an export writes,
        resolving them for its own format (an LMS may reorder the options again)."""
        return self.symbolic if self.symbolic is not None else self.item

    @property
    def is_choice(self) -> bool:
        return isinstance(self.item, SingleChoiceItem | MultipleChoiceItem)


@dataclass(frozen=True)
class PaperSet:
    letter: str
    questions: tuple[Question, ...]

    @property
    def total_marks(self) -> float:
        return sum(q.marks for q in self.questions)

    def letter_counts(self) -> dict[str, int]:
        counts: dict[str, int] = {}
        for q in self.questions:
            if isinstance(q.item, SingleChoiceItem):
                counts[q.key] = counts.get(q.key, 0) + 1
        return counts


@dataclass(frozen=True)
class Paper:
    spec: PaperSpec
    sets: tuple[PaperSet, ...]
    sections: tuple[Section, ...] = field(default=())

    @property
    def total_marks(self) -> float:
        return self.sets[0].total_marks if self.sets else 0.0

    def get_set(self, letter: str) -> PaperSet:
        for s in self.sets:
            if s.letter == letter.upper():
                return s
        raise AssemblyError(f"the paper has no set {letter!r}")

    @property
    def variants_differ(self) -> bool:
        return self.spec.vary == "variants" and any(s.generator for s in self.spec.sections)


# --- randomness -----------------------------------------------------------------------------


def _shuffle(rng: np.random.Generator, seq: Sequence[int]) -> list[int]:
    """Fisher–Yates with raw draws (stable across numpy versions)."""
    out = list(seq)
    for i in range(len(out) - 1, 0, -1):
        j = draw_index(rng, i + 1)
        out[i], out[j] = out[j], out[i]
    return out


def _stream(spec: PaperSpec, *tags: int) -> np.random.Generator:
    return make_rng(spec.seed, _mix(*tags))


def _mix(*tags: int) -> int:
    value = 0
    for t in tags:
        value = (value * 1_000_003 + t + 1) % (2**62)
    return value


def generator_seed(spec: PaperSpec, section_index: int, set_index: int) -> int:
    """The generator seed of a section (per set when ``vary: variants``) — recorded in manifests."""
    set_tag = set_index if spec.vary == "variants" else 0
    return (spec.seed * 7919 + 104729 * (section_index + 1) + 15485863 * set_tag) % (2**62)


# --- selection ------------------------------------------------------------------------------


def _measured_ok(item: Item, sec: Section, stats: Mapping[str, MeasuredItem]) -> bool:
    m = stats.get(item.id)
    if sec.avoid_flagged and m is not None and m.flagged:
        return False
    if sec.facility:
        if m is None or m.facility is None:
            return False
        return sec.facility[0] <= m.facility <= sec.facility[1]
    return True


def matches_section(item: Item, sec: Section,
                    stats: Mapping[str, MeasuredItem] | None = None) -> bool:
    """Whether a bank section's filters (topic prefix, tags, difficulty, Bloom, type, and the
    measured facility and flags in ``stats``) admit ``item``: the one rule that selection and
    the paper builder's counts both use."""
    if sec.topic:
        prefix = sec.topic.strip("/")
        if not (item.topic == prefix or item.topic.startswith(prefix + "/")):
            return False
    if sec.tags and not set(sec.tags) <= set(item.tags):
        return False
    if sec.difficulty and item.difficulty not in sec.difficulty:
        return False
    if sec.bloom and item.bloom not in sec.bloom:
        return False
    if sec.types and item.type not in sec.types:
        return False
    return _measured_ok(item, sec, stats or {})


def _describe(sec: Section) -> str:
    parts = [f"bank {sec.bank!r}"]
    for name in ("topic", "tags", "difficulty", "bloom", "types", "facility", "avoid_flagged"):
        value = getattr(sec, name)
        if value:
            parts.append(f"{name}={value}")
    return ", ".join(parts)


def _select_bank(
    spec: PaperSpec,
    k: int,
    sec: Section,
    candidates: Mapping[str, Sequence[Item]],
    used: set[str],
    stats: Mapping[str, MeasuredItem] | None = None,
) -> list[Item]:
    assert sec.bank is not None
    if sec.bank not in candidates:
        raise AssemblyError(f"{sec.label(k)}: bank {sec.bank!r} was not provided")
    pool = list(candidates[sec.bank])
    if sec.ids:
        by_id = {it.id: it for it in pool}
        missing = [i for i in sec.ids if i not in by_id]
        if missing:
            raise AssemblyError(f"{sec.label(k)}: bank {sec.bank!r} has no item {missing[0]!r}")
        dup = [i for i in sec.ids if i in used]
        if dup:
            raise AssemblyError(f"{sec.label(k)}: item {dup[0]!r} is already used in the paper")
        chosen = [by_id[i] for i in sec.ids]
    else:
        matching = [it for it in pool if matches_section(it, sec, stats)]
        fresh = [it for it in matching if it.id not in used]
        if len(fresh) < sec.count:
            extra = f" ({len(matching) - len(fresh)} already used by earlier sections)" if len(
                fresh
            ) < len(matching) else ""
            raise AssemblyError(
                f"{sec.label(k)} asks for {sec.count} items but only {len(fresh)} match "
                f"({_describe(sec)}){extra}"
            )
        order = _shuffle(_stream(spec, 1, k), range(len(fresh)))[: sec.count]
        chosen = [fresh[i] for i in sorted(order)]  # keep bank order; sets shuffle later
    used.update(it.id for it in chosen)
    return chosen


def _select_generated(
    spec: PaperSpec,
    k: int,
    sec: Section,
    generators: GeneratorSource,
    set_index: int,
    seen_params: dict[str, set[str]],
    seed: int | None = None,
) -> list[Item]:
    assert sec.generator is not None
    try:
        gen = generators.get_generator(sec.generator)
    except QuizgenError as exc:
        raise AssemblyError(f"{sec.label(k)}: {exc.message}") from None
    form: Form = sec.form
    if seed is None:
        seed = generator_seed(spec, k, set_index)
    seen = seen_params.setdefault(sec.generator, set())
    in_set = seen_params.setdefault(f"{set_index}\x00{sec.generator}", set())
    chosen: list[Item] = []
    fallback: list[Item] = []  # distinct within the set but seen in an earlier set
    index = 0
    limit = sec.count * _MAX_TRIES_PER_VARIANT + 50
    while len(chosen) < sec.count and index < limit:
        try:
            item = gen.generate(seed, index, form)
        except QuizgenError as exc:
            raise AssemblyError(f"{sec.label(k)}: generator {gen.id!r}: {exc.message}") from None
        index += 1
        key = canonical_json(dict(item.variant.params)) if item.variant else item.id
        if key in in_set:
            continue
        if key in seen:
            fallback.append(item)
            continue
        seen.add(key)
        in_set.add(key)
        chosen.append(item)
    for item in fallback:  # grid exhausted: reuse a variant of another set, never of this one
        key = canonical_json(dict(item.variant.params)) if item.variant else item.id
        if len(chosen) < sec.count and key not in in_set:
            in_set.add(key)
            chosen.append(item)
    if len(chosen) < sec.count:
        raise AssemblyError(
            f"{sec.label(k)} asks for {sec.count} variants of generator {gen.id!r} but it "
            f"produced only {len(chosen)} distinct parameter sets"
        )
    return chosen


# --- options --------------------------------------------------------------------------------


def reachable_positions(item: Item, shuffle_options: bool) -> list[int]:
    """Positions the correct option of a single-choice item can be moved to."""
    if not isinstance(item, SingleChoiceItem):
        return []
    c = item.correct_index()
    if not (shuffle_options and item.shuffle) or item.options[c].fixed_position:
        return [c]
    return [i for i, o in enumerate(item.options) if not o.fixed_position]


def _permutation(
    options: Sequence[Option], rng: np.random.Generator, movable: bool, target: tuple[int, int] | None
) -> list[int]:
    """Printed position → source index; ``target`` = (source index, wanted position)."""
    n = len(options)
    if not movable:
        return list(range(n))
    free = [i for i, o in enumerate(options) if not o.fixed_position]
    perm = list(range(n))
    sources = list(free)
    slots = list(free)
    if target is not None and target[0] in free and target[1] in free:
        src, pos = target
        perm[pos] = src
        sources.remove(src)
        slots.remove(pos)
    for slot, src in zip(slots, _shuffle(rng, range(len(sources))), strict=True):
        perm[slot] = sources[src]
    return perm


def rewrite_references(text: str, new_position: Mapping[int, int], n: int) -> str:
    """Rewrite "(a)"-style letter references to the options' new letters (sorted, same slots)."""
    hits = [m for m in _REF.finditer(text) if LETTERS.find(m.group(1).lower()) < n]
    if not hits:
        return text
    mapped = sorted(new_position[LETTERS.index(m.group(1).lower())] for m in hits)
    out: list[str] = []
    last = 0
    for m, pos in zip(hits, mapped, strict=True):
        letter = LETTERS[pos]
        out.append(text[last : m.start()])
        out.append(f"({letter.upper() if m.group(1).isupper() else letter})")
        last = m.end()
    out.append(text[last:])
    return "".join(out)


def _apply_permutation(item: SingleChoiceItem | MultipleChoiceItem, perm: Sequence[int]) -> Item:
    """The options in printed order; literal letters and symbolic references follow them."""
    n = len(item.options)
    new_pos = {src: pos for pos, src in enumerate(perm)}
    item = option_refs.renumbered(item, new_pos)
    options = []
    for src in perm:
        opt = item.options[src]
        text = rewrite_references(opt.text, new_pos, n) if _REF.search(opt.text) else opt.text
        options.append(opt if text == opt.text else opt.model_copy(update={"text": text}))
    return item.model_copy(update={"options": options})


# --- keys -----------------------------------------------------------------------------------


def _clause(text: str) -> str:
    """An option's text as one clause of a list: its closing full stop dropped (not "…")."""
    stripped = text.rstrip()
    if stripped.endswith(".") and not stripped.endswith(".."):
        return stripped[:-1]
    return stripped


def answer_key(item: Item) -> tuple[str, str]:
    """(key, key_value) of a printed item."""
    if isinstance(item, SingleChoiceItem):
        c = item.correct_index()
        return LETTERS[c], item.options[c].text
    if isinstance(item, MultipleChoiceItem):
        idx = [i for i, o in enumerate(item.options) if o.correct]
        return ",".join(LETTERS[i] for i in idx), "; ".join(
            _clause(item.options[i].text) for i in idx)
    if isinstance(item, TrueFalseItem):
        word = "True" if item.answer.value else "False"
        return word, word
    if isinstance(item, NumericItem):
        a = item.answer
        tol = a.tolerance()
        return (format_key(a.value, a.unit, a.sig_figs, tol, with_tolerance=False),
                format_key(a.value, a.unit, a.sig_figs, tol))
    if isinstance(item, ShortAnswerItem):
        return item.answer.accepted[0], " / ".join(item.answer.accepted)
    return "", ""


def _matching_key(item: MatchingItem, order: Sequence[int]) -> tuple[str, str]:
    n = len(item.answer.pairs)
    pos = {src: k for k, src in enumerate(order)}
    key = ", ".join(f"{i + 1}-{LETTERS[pos[i]]}" for i in range(n))
    return key, key


# --- driver ---------------------------------------------------------------------------------


def _penalty(spec: PaperSpec, item: Item, marks: float) -> float:
    rule = spec.negative_marking
    if rule is None:
        return item.negative_marks
    return rule.penalty(marks) if item.type in rule.applies_to else 0.0


def _build_set(
    spec: PaperSpec, set_index: int, sections: Sequence[list[Item]]
) -> PaperSet:
    return _arrange(spec, _stream(spec, 2, set_index), LETTERS[set_index].upper(), sections)


def _arrange(
    spec: PaperSpec, rng: np.random.Generator, letter: str, sections: Sequence[list[Item]]
) -> PaperSet:
    """One printed version of the paper: question order, option order, balanced keys."""
    ordered: list[tuple[int, Item]] = []
    for members in spec.section_groups():  # shuffle within each printed section
        pool = [(k, it) for k in members for it in sections[k]]
        order = _shuffle(rng, range(len(pool))) if spec.shuffle_questions else range(len(pool))
        ordered.extend(pool[i] for i in order)

    # Targets for the correct letter: most constrained questions first, least-used letter.
    reach = {i: reachable_positions(it, spec.shuffle_options) for i, (_, it) in enumerate(ordered)}
    counts: dict[int, int] = {}
    targets: dict[int, int] = {}
    for i in sorted((i for i in reach if reach[i]), key=lambda i: (len(reach[i]), i)):
        options = reach[i]
        low = min(counts.get(p, 0) for p in options)
        best = [p for p in options if counts.get(p, 0) == low]
        pick = best[draw_index(rng, len(best))]
        targets[i] = pick
        counts[pick] = counts.get(pick, 0) + 1

    questions: list[Question] = []
    for i, (k, src) in enumerate(ordered):
        sec = spec.sections[k]
        marks = sec.marks if sec.marks is not None else src.marks
        perm: tuple[int, ...] = ()
        match_order: tuple[int, ...] = ()
        shown: Item = src
        symbolic: Item = src
        if isinstance(src, SingleChoiceItem | MultipleChoiceItem):
            movable = spec.shuffle_options and src.shuffle
            target = (src.correct_index(), targets[i]) if isinstance(src, SingleChoiceItem) else None
            perm = tuple(_permutation(src.options, rng, movable, target))
            symbolic = _apply_permutation(src, perm)
            shown = option_refs.with_letters(symbolic)
            key, value = answer_key(shown)
        elif isinstance(src, MatchingItem):
            n = len(src.answer.pairs) + len(src.answer.distractors)
            match_order = tuple(
                _shuffle(rng, range(n)) if spec.shuffle_options and src.shuffle else range(n)
            )
            key, value = _matching_key(src, match_order)
        else:  # no options, so no option references (the item model rejects them)
            key, value = answer_key(src)
        questions.append(
            Question(
                number=i + 1,
                section=k,
                item=shown,
                source=src,
                symbolic=symbolic if symbolic is not shown else None,
                marks=float(marks),
                negative_marks=float(_penalty(spec, src, marks)),
                permutation=perm,
                match_order=match_order,
                key=key,
                key_value=value,
            )
        )
    return PaperSet(letter=letter, questions=tuple(questions))


def _registry(generators: GeneratorSource | None) -> GeneratorSource:
    if generators is None:
        from quizgen.generators import registry

        return registry
    return generators


SharedSections = list[list[Item] | None]
"""Per section, the items every set or copy prints (bank items; generator variants with
``vary: order``), or None where each set or copy draws its own variants."""


def select_shared(
    spec: PaperSpec,
    candidates: Mapping[str, Sequence[Item]],
    *,
    generators: GeneratorSource | None = None,
    seen_params: dict[str, set[str]] | None = None,
    statistics: Mapping[str, MeasuredItem] | None = None,
) -> SharedSections:
    """The questions shared by every set or copy, chosen from ``spec.seed`` alone."""
    generators = _registry(generators)
    used: set[str] = set()
    seen = seen_params if seen_params is not None else {}
    shared: SharedSections = []
    for k, sec in enumerate(spec.sections):
        if sec.bank is not None:
            shared.append(_select_bank(spec, k, sec, candidates, used, statistics))
        elif spec.vary == "order":
            shared.append(_select_generated(spec, k, sec, generators, 0, seen))
        else:
            shared.append(None)
    return shared


def copy_generator_seed(copy_seed: int, section_index: int) -> int:
    """The generator seed of a section on an individual copy (``vary: variants``)."""
    return (copy_seed * 7919 + 104729 * (section_index + 1)) % (2**62)


def assemble_copy(
    spec: PaperSpec,
    shared: SharedSections,
    copy_seed: int,
    label: str,
    *,
    generators: GeneratorSource | None = None,
) -> tuple[PaperSpec, PaperSet]:
    """One individual copy, from ``copy_seed`` alone: its own question and option order and
    (where ``shared`` has no items) its own generator variants, so any copy can be rebuilt
    by itself. Returns the spec with the copy's constants resolved, and the copy."""
    generators = _registry(generators)
    seen_params: dict[str, set[str]] = {}
    sections: list[list[Item]] = []
    for k, sec in enumerate(spec.sections):
        fixed = shared[k]
        sections.append(fixed if fixed is not None else _select_generated(
            spec, k, sec, generators, 0, seen_params, seed=copy_generator_seed(copy_seed, k)))
    pset = _arrange(spec, make_rng(copy_seed, _mix(2)), label, sections)
    if mentions_constants(spec):
        spec = resolve_constants(spec, _constants_used([pset], generators))
    return spec, pset


def assemble(
    spec: PaperSpec,
    candidates: Mapping[str, Sequence[Item]],
    *,
    generators: GeneratorSource | None = None,
    statistics: Mapping[str, MeasuredItem] | None = None,
) -> Paper:
    """Build every set of the paper (see the module docstring for the rules).

    ``statistics`` (item id → latest measured facility and flag) serves sections that select
    by ``facility`` or ``avoid_flagged``."""
    generators = _registry(generators)
    seen_params: dict[str, set[str]] = {}
    shared = select_shared(spec, candidates, generators=generators, seen_params=seen_params,
                           statistics=statistics)
    sets: list[PaperSet] = []
    for s in range(spec.sets):
        per_set: list[list[Item]] = []
        for k, sec in enumerate(spec.sections):
            fixed = shared[k]
            per_set.append(
                fixed
                if fixed is not None
                else _select_generated(spec, k, sec, generators, s, seen_params)
            )
        sets.append(_build_set(spec, s, per_set))
    if mentions_constants(spec):
        spec = resolve_constants(spec, _constants_used(sets, generators))
    return Paper(spec=spec, sets=tuple(sets), sections=tuple(spec.sections))


def _constants_used(sets: Sequence[PaperSet], generators: GeneratorSource) -> dict[str, set[float]]:
    """Constant name → every value the paper's generated questions compute with."""
    used: dict[str, set[float]] = {}
    for pset in sets:
        for q in pset.questions:
            v = q.source.variant
            if v is None:
                continue
            constants = getattr(generators.get_generator(v.generator), "constants", None)
            for name, value in (constants(v.params) if callable(constants) else {}).items():
                used.setdefault(name, set()).add(float(value))
    return used
