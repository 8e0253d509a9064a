"""Content checks for the shipped bank ``banks/classical-mechanics``.

The seed's questions, labels and keys are re-read here from the bank's own copy of the seed
document with a small regex parser that shares nothing with the importer, numeric answers are
recomputed from physics formulas written in this file, and every row of the NOTES.md table of
corrections is checked against the line of the seed it cites.
"""

from __future__ import annotations

import difflib
import math
import re
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from typing import Any

import pytest
import yaml
from tests.support import REPO, SHARED, require

from quizgen.domain import Item, parse_item
from quizgen.domain.items import (
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.markup import Text, iter_inlines, math_sources, parse

BANK = REPO / "banks" / "classical-mechanics"
SEED_NAME = "000_177a6ea2e813786c.txt"
SOURCE = BANK / "source" / SEED_NAME
SOURCE_DOC = f"source/{SEED_NAME}"
NOTES = BANK / "NOTES.md"

TOPICS = {
    "classical-mechanics/particle/linear-momentum",
    "classical-mechanics/particle/angular-momentum",
    "classical-mechanics/particle/work-energy",
    "classical-mechanics/particle/conservative-forces",
    "classical-mechanics/particle/energy-conservation",
    "classical-mechanics/system/centre-of-mass",
    "classical-mechanics/system/conservation-laws",
    "classical-mechanics/constraints/classification",
    "classical-mechanics/constraints/degrees-of-freedom",
    "classical-mechanics/virtual-work",
    "classical-mechanics/dalembert",
    "classical-mechanics/lagrange/equations",
    "classical-mechanics/lagrange/pendulum",
    "classical-mechanics/lagrange/oscillator",
    "classical-mechanics/lagrange/atwood",
}
LETTERS = "abcd"
G = 9.81  # every numeric stem that needs g states g = 9.81 m/s^2
G_NEWTON = 6.674e-11


# ----------------------------------------------------------------------------- loading


@dataclass(frozen=True)
class Loaded:
    file: str
    raw: dict[str, Any]
    item: Item


@cache
def _load() -> tuple[Loaded, ...]:
    out: list[Loaded] = []
    for path in sorted((BANK / "items").glob("*.yaml")):
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
        assert isinstance(doc, dict), path
        assert doc.get("schema") == "quizgen-items/1", path
        assert set(doc) == {"schema", "items"}, path
        for raw in doc["items"]:
            out.append(Loaded(path.name, raw, parse_item(raw)))
    return tuple(out)


def _items() -> list[Item]:
    return [entry.item for entry in _load()]


def _by_id() -> dict[str, Item]:
    return {it.id: it for it in _items()}


def _seed_items() -> list[Item]:
    return [e.item for e in _load() if e.file == "00-seed-mcq.yaml"]


def _texts(item: Item) -> Iterator[str]:
    """Every student- or teacher-facing text of an item."""
    yield item.stem
    yield item.explanation
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        for o in item.options:
            yield o.text
            yield o.feedback
    if isinstance(item, MatchingItem):
        for p in item.answer.pairs:
            yield p.prompt
            yield p.match
        yield from item.answer.distractors


# ----------------------------------------------------------------------------- the seed, re-read


@dataclass(frozen=True)
class SeedQuestion:
    label: str
    line: int
    options: tuple[str, ...]
    key: str


_Q_DOT = re.compile(r"^(\d+)\.\s+\S")
_Q_PAREN = re.compile(r"^\((\d+)\)\s+\S")
_OPT = re.compile(r"^(?:#+\s*)?\(([a-d])\s*\)\s*(.*)$")
_ANS = re.compile(r"^Ans:\s*([a-d])\s*$")


@cache
def _seed_questions() -> tuple[SeedQuestion, ...]:
    lines = SOURCE.read_text(encoding="utf-8").splitlines()
    start = next(i for i, s in enumerate(lines) if s.startswith("## Multiple Choice Question"))
    found: list[SeedQuestion] = []
    label: str | None = None
    qline = 0
    opts: list[str] = []
    for idx in range(start + 1, len(lines)):
        s = lines[idx].strip()
        m_dot, m_par = _Q_DOT.match(s), _Q_PAREN.match(s)
        if m_dot or m_par:
            assert label is None, f"question at line {idx + 1} before the previous answer"
            label = m_dot.group(1) if m_dot else f"({m_par.group(1) if m_par else ''})"
            qline, opts = idx + 1, []
            continue
        m_opt = _OPT.match(s)
        if m_opt and label is not None:
            assert m_opt.group(1) == LETTERS[len(opts)], f"option order at line {idx + 1}"
            opts.append(m_opt.group(2))
            continue
        m_ans = _ANS.match(s)
        if m_ans:
            assert label is not None, f"answer without question at line {idx + 1}"
            found.append(SeedQuestion(label, qline, tuple(opts), m_ans.group(1)))
            label = None
    return tuple(found)


def _norm_math(s: str) -> str:
    """Crude normal form of an option's text for order comparison (not for display)."""
    s = s.replace(r"\dot{P}_{l}", r"\dot{p}_{i}").replace(r"\imath", "i")
    for junk in (r"\left", r"\right", r"\mathrm", r"\boldsymbol", r"\mathbf", r"\cdot", r"\vec"):
        s = s.replace(junk, "")
    s = re.sub(r"[{}$\s.]", "", s)
    s = re.sub(r"_([a-z0-9])", r"\1", s)
    return s.lower()


# ----------------------------------------------------------------------------- bank files


def test_bank_yaml_and_source_copy() -> None:
    meta = yaml.safe_load((BANK / "bank.yaml").read_text(encoding="utf-8"))
    assert meta["schema"] == "quizgen-bank/1"
    assert meta["name"] == "classical-mechanics"
    assert meta["licence"] == "CC-BY-4.0"
    assert "source/" in meta["description"] and "NOTES.md" in meta["description"]
    assert [s["document"] for s in meta["sources"]] == [SOURCE_DOC]
    assert SOURCE.is_file()


def test_source_is_byte_identical_to_shared_seed() -> None:
    shared = SHARED / "seeds" / SEED_NAME
    require(shared.is_file(), f"shared seed {shared} not available")
    assert SOURCE.read_bytes() == shared.read_bytes()


def test_every_item_validates_and_is_complete() -> None:
    items = _items()
    assert items, "no items loaded"
    for it in items:
        assert it.explanation.strip(), f"{it.id}: no explanation"
        assert it.topic in TOPICS, f"{it.id}: unknown topic {it.topic!r}"
        assert it.bloom is not None, f"{it.id}: no bloom level"
        assert it.difficulty is not None, f"{it.id}: no difficulty"


def test_ids_unique_and_explicit() -> None:
    raw_ids = [e.raw.get("id", "") for e in _load()]
    assert all(re.fullmatch(r"cm-[a-z]+-\d{2}", i) for i in raw_ids), raw_ids
    dupes = [i for i, n in Counter(raw_ids).items() if n > 1]
    assert not dupes, f"duplicate ids: {dupes}"


# ----------------------------------------------------------------------------- the seed items


def test_seed_parser_sees_21_questions_with_the_repeated_13() -> None:
    qs = _seed_questions()
    assert len(qs) == 21
    assert [q.label for q in qs].count("(13)") == 2
    assert all(len(q.options) == 4 for q in qs)


def test_seed_items_match_the_source_document() -> None:
    qs = _seed_questions()
    seeds = _seed_items()
    assert len(seeds) == 21
    for pos, (it, q) in enumerate(zip(seeds, qs, strict=True), start=1):
        assert isinstance(it, SingleChoiceItem), it.id
        assert it.id == f"cm-seed-{pos:02d}"
        assert it.source is not None
        assert it.source.document == SOURCE_DOC
        assert it.source.position == pos, it.id
        assert it.source.label == q.label, it.id
        assert it.source.line == q.line, it.id
        assert len(it.options) == len(q.options), it.id
        assert LETTERS[it.correct_index()] == q.key, f"{it.id}: key differs from the seed's Ans"


def test_seed_options_keep_the_seed_order() -> None:
    for it, q in zip(_seed_items(), _seed_questions(), strict=True):
        assert isinstance(it, SingleChoiceItem)
        seed_norm = [_norm_math(o) for o in q.options]
        for k, opt in enumerate(it.options):
            ours = _norm_math(opt.text)
            ratios = [difflib.SequenceMatcher(None, ours, s).ratio() for s in seed_norm]
            best = max(range(len(ratios)), key=ratios.__getitem__)
            assert best == k, f"{it.id} option {LETTERS[k]} looks like seed option {LETTERS[best]}"


def test_seed_fixed_position_options() -> None:
    pinned = re.compile(r"^(both \(a\) and \(b\)|none of these|all of these)$", re.I)
    n = 0
    for it in _seed_items():
        assert isinstance(it, SingleChoiceItem)
        for o in it.options:
            assert o.fixed_position == bool(pinned.match(o.text.strip())), (it.id, o.text)
            n += o.fixed_position
    assert n == 3


def test_reworded_seed_keys_are_the_only_right_option() -> None:
    """cm-seed-20 had two right options (holonomic and scleronomous), cm-seed-14 a false key:
    both are reworded (same key letter, same source line) and documented in NOTES.md."""
    by_id = _by_id()
    notes = NOTES.read_text(encoding="utf-8")
    reworded = notes.split("## Seed questions reworded", 1)[1].split("\n## ", 1)[0]
    atwood, velocity = by_id["cm-seed-20"], by_id["cm-seed-14"]
    for it in (atwood, velocity):
        assert isinstance(it, SingleChoiceItem)
        assert "reworded-seed" in it.tags and "debatable-key" not in it.tags
        assert f"`{it.id}`" in reworded
    assert isinstance(atwood, SingleChoiceItem) and isinstance(velocity, SingleChoiceItem)
    # holonomic and scleronomous: no option other than the key may be true of the machine
    wrong = [o.text.lower() for o in atwood.options if not o.correct]
    assert "scleronomous" not in wrong and any("not holonomic" in w for w in wrong)
    # the keyed statement must not claim that a velocity-dependent potential is non-conservative
    assert "non-conservative" not in velocity.stem
    assert "velocit" in velocity.stem or "generalised" in velocity.stem


def test_debatable_seed_keys_are_listed() -> None:
    notes = NOTES.read_text(encoding="utf-8")
    debatable = notes.split("## Debatable keys", 1)[1].split("\n## ", 1)[0]
    assert "`cm-seed-09`" in debatable
    assert "debatable-key" in _by_id()["cm-seed-09"].tags


# ----------------------------------------------------------------------------- coverage and types


def test_every_section_has_three_items_and_enough_new_content() -> None:
    items = _items()
    per_topic = Counter(it.topic for it in items)
    thin = {t: per_topic[t] for t in TOPICS if per_topic[t] < 3}
    assert not thin, f"sections with fewer than 3 items: {thin}"
    new = [it for it in items if not it.id.startswith("cm-seed-")]
    assert len(new) >= 45
    assert all(it.source is None for it in new)
    types = Counter(it.type for it in new)
    for t in (
        "single_choice",
        "multiple_choice",
        "true_false",
        "numeric",
        "short_answer",
        "matching",
    ):
        assert types[t] >= 3, f"only {types[t]} new {t} items"
    assert 1 <= types["essay"] <= 3


def test_multiple_choice_penalises_every_wrong_option() -> None:
    for it in _items():
        if isinstance(it, MultipleChoiceItem):
            fr = it.fractions()
            assert math.isclose(
                sum(f for f, o in zip(fr, it.options, strict=True) if o.correct), 100, abs_tol=0.01
            ), it.id
            assert all(f < 0 for f, o in zip(fr, it.options, strict=True) if not o.correct), it.id


def test_true_false_items_are_balanced() -> None:
    values = [it.answer.value for it in _items() if isinstance(it, TrueFalseItem)]
    assert values.count(True) >= 3 and values.count(False) >= 3


# ----------------------------------------------------------------------------- numeric answers


def _deg(x: float) -> float:
    return math.radians(x)


# item id -> the answer computed from the data in its stem (SI units)
PHYSICS: dict[str, Callable[[], float]] = {
    "cm-lm-01": lambda: 2.0 * 3.0 + 4.0 * 2.5,  # p + F dt
    "cm-lm-03": lambda: 0.15 * (15 - (-20)) / 0.010,  # |dp| / dt
    "cm-am-01": lambda: 0.50 * (2.0 * 3.0 - 0.0 * 1.5),  # m (x vy - y vx)
    "cm-am-03": lambda: 0.40 * 12 * math.sin(_deg(35)),  # r F sin
    "cm-we-01": lambda: 0.5 * 3.0 * (6.0**2 - 2.0**2),  # T2 - T1
    "cm-we-02": lambda: math.sqrt(2 * (3.0 * 2.0 + 4.0 * 1.0) / 5.0),  # sqrt(2 F.dr / m)
    "cm-cf-02": lambda: -(6 * 2.0 - 6 * 2.0**2),  # -dV/dx
    "cm-ec-01": lambda: math.sqrt(2 * G * 20),
    "cm-ec-02": lambda: 0.12 * math.sqrt(250 / 0.60),  # x sqrt(k/m)
    "cm-ec-04": lambda: math.sqrt(2 * G * 1.0 * (1 - math.cos(_deg(60)))),
    "cm-com-01": lambda: (2.0 * 0 + 3.0 * 1.0 + 5.0 * 4.0) / (2.0 + 3.0 + 5.0),
    "cm-com-02": lambda: math.hypot((1.0 * 2.0) / 4.0, (2.0 * 2.0) / 4.0),
    "cm-sys-01": lambda: 62 * 1.8 / 45,
    "cm-sys-03": lambda: (
        0.5 * sum(-G_NEWTON * 2.0 * 2.0 / 0.50 for i in range(3) for j in range(3) if i != j)
    ),
    "cm-vw-02": lambda: 45 * 0.35 / 1.4,
    "cm-vw-03": lambda: 50 * math.sin(_deg(30)) / math.cos(_deg(30)),
    "cm-da-03": lambda: 5.0 * (G + 2.0),
    "cm-le-02": lambda: -0.50 * G * 0.80 * math.sin(_deg(30)),
    "cm-pe-01": lambda: 2 * math.pi * math.sqrt(0.80 / G),
    "cm-pe-02": lambda: G * 2.00**2 / (4 * math.pi**2),
    "cm-pe-04": lambda: -(G / 0.60) * math.sin(_deg(25)),
    "cm-ho-01": lambda: 2 * math.pi * math.sqrt(0.30 / 12),
    "cm-ho-02": lambda: 0.050 * math.sqrt(12 / 0.30),
    "cm-at-01": lambda: (3.5 - 2.5) * G / (3.5 + 2.5),
    "cm-at-02": lambda: 2 * 3.5 * 2.5 * G / (3.5 + 2.5),
    "cm-at-03": lambda: math.sqrt(2 * ((3.5 - 2.5) * G / (3.5 + 2.5)) * 0.80),
}


def test_numeric_items_have_unit_and_tolerance() -> None:
    numeric = [it for it in _items() if isinstance(it, NumericItem)]
    assert len(numeric) >= 8
    for it in numeric:
        assert it.answer.unit.strip(), f"{it.id}: no unit"
        tol = it.answer.tolerance()
        assert 0 < tol <= 0.02 * abs(it.answer.value) + 0.05, f"{it.id}: tolerance {tol}"
        assert it.answer.sig_figs is not None, f"{it.id}: no sig_figs"
        if "9.81" in it.explanation:
            assert "9.81" in it.stem, f"{it.id}: uses g but the stem does not state it"


@pytest.mark.parametrize("item_id", sorted(PHYSICS))
def test_numeric_answer_recomputed_from_physics(item_id: str) -> None:
    it = _by_id()[item_id]
    assert isinstance(it, NumericItem)
    expected = PHYSICS[item_id]()
    assert it.answer.accepts(expected), f"{item_id}: stored {it.answer.value}, physics {expected}"
    assert math.isclose(it.answer.value, expected, rel_tol=5e-3, abs_tol=1e-12), item_id


def test_physics_table_covers_most_numeric_items() -> None:
    numeric = {it.id for it in _items() if isinstance(it, NumericItem)}
    assert set(PHYSICS) <= numeric
    assert len(PHYSICS) >= max(8, len(numeric) - 2)


# ----------------------------------------------------------------------------- text hygiene

_OCR_DAMAGE = (
    r"\qquad",
    "-----",
    r"\mathbf",
    r"\boldsymbol",
    r"\imath",
    r"\dot{P}",
    "_{l}",
    "forth",
    "## ",
    r"\begin",
    r"\tag",
    r"\varnothing",
)


def test_no_ocr_damage_left_in_any_text() -> None:
    for it in _items():
        for text in _texts(it):
            for bad in _OCR_DAMAGE:
                assert bad not in text, f"{it.id}: {bad!r} in {text[:60]!r}"


def test_blanks_are_written_consistently() -> None:
    for it in _seed_items():
        if "____" in it.stem:
            assert "_____" not in it.stem and r"\_" not in it.stem, it.id
    assert sum("____" in it.stem for it in _seed_items()) >= 15


def test_math_is_delimited_and_renders_with_the_pdf_typesetter() -> None:
    from quizgen.render.mathtext import layout_uncached, split_lines

    count = 0
    for it in _items():
        for text in _texts(it):
            stray = [n.text for n in iter_inlines(parse(text)) if isinstance(n, Text)]
            assert not any("$" in t for t in stray), f"{it.id}: unpaired $ in {text[:60]!r}"
            for tex in math_sources(text):
                for line in split_lines(tex):
                    layout_uncached(line, 10.0)  # raises RenderError if mathtext cannot typeset
                count += 1
    assert count > 200


# ----------------------------------------------------------------------------- NOTES.md


@dataclass(frozen=True)
class FixRow:
    lines: tuple[int, ...]
    kind: str
    seed_says: str
    correct: str
    where: tuple[str, ...]


def _fix_rows() -> list[FixRow]:
    rows: list[FixRow] = []
    for raw in NOTES.read_text(encoding="utf-8").splitlines():
        if not re.match(r"^\|\s*\d", raw):
            continue
        cells = [c.strip() for c in raw.strip().strip("|").split(" | ")]
        assert len(cells) == 5, f"NOTES row has {len(cells)} cells: {raw[:80]}"
        line_cell, kind, says, correct, where = cells
        m = re.fullmatch(r"`([^`]+)`", says)
        assert m, f"'seed says' must be one backticked fragment: {says[:60]}"
        lines = tuple(int(x) for x in line_cell.split(","))
        ids = tuple(x.strip() for x in where.split(",")) if where != "-" else ()
        rows.append(FixRow(lines, kind, m.group(1), correct, ids))
    return rows


def test_notes_rows_quote_the_seed_verbatim() -> None:
    source_lines = SOURCE.read_text(encoding="utf-8").splitlines()
    rows = _fix_rows()
    assert len(rows) >= 60
    for row in rows:
        assert row.correct, row
        for n in row.lines:
            assert 1 <= n <= len(source_lines), row
            assert row.seed_says in source_lines[n - 1], (
                f"line {n} does not contain {row.seed_says!r}: {source_lines[n - 1][:100]!r}"
            )


def test_notes_rows_point_at_existing_items() -> None:
    ids = set(_by_id())
    for row in _fix_rows():
        for i in row.where:
            assert i in ids, f"NOTES row for line {row.lines} names unknown item {i}"


def test_notes_cover_the_known_derivation_errors() -> None:
    cited = {n for row in _fix_rows() for n in row.lines}
    known = {
        45,  # torque r x P
        187,  # sum over i,j without j != i; LHS F_i
        253,  # "differentiate eq (2)" -> (5)
        293,  # m v_i -> m_i v_i
        364,
        369,
        373,
        379,  # denominators x_ij, y_ij, z_ij -> r_ij
        398,  # internal forces "vanish"
        405,  # nabla_i -> nabla_j
        423,  # missing 1/2
        483,  # inequality called an equality
        562,
        566,  # reversed effective force P_l, missing dot
        614,  # partial q / partial t -> q dot
        631,
        638,  # sum over i -> j
        654,  # generalised force sum_ij -> sum_i
        662,  # m_i r_i -> m_i rdot_i
        681,
        682,
        691,  # d/dt bracket
        709,  # nabla V_i -> nabla_i V
        744,  # "not conservative"
        778,
        786,
        862,  # "si", "l w", "v = 0"
        993,  # forth
    }
    assert known <= cited, f"missing NOTES rows for lines {sorted(known - cited)}"


def test_corrections_reach_the_explanations() -> None:
    by_id = _by_id()
    assert r"\vec{r}\times\vec{F}" in by_id["cm-seed-06"].explanation
    assert r"\vec{r}\times\vec{F}" in by_id["cm-am-02"].explanation
    assert r"\frac{1}{2}" in by_id["cm-sys-05"].explanation
    assert "inequality" in by_id["cm-seed-10"].explanation
    assert r"\dot{\vec{p}}_i" in by_id["cm-seed-13"].explanation
    assert r"\frac{x_i-x_j}{r_{ij}}" in by_id["cm-sys-07"].explanation
    assert r"\vec{V}=d\vec{R}/dt" in by_id["cm-seed-05"].explanation
    assert "on" in by_id["cm-we-03"].explanation and "**on**" in by_id["cm-we-03"].explanation
