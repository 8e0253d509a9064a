"""Every shipped item and generator variant scores right in QTI 2.1, 3.0, 1.2 and Canvas.

The shipped bank, three variants of every generator and form (seed 7), the fixture items and
every set of both shipped papers go through each exporter; the spec evaluators in tests/ then score each numeric item at its
key, both bounds and just inside and outside each bound, and every other item at its right and
wrong responses (see tests/qti_scoring.py).
"""

from __future__ import annotations

import pytest

from quizgen.domain.items import Item
from quizgen.exporters.qti_common import ncname
from tests.fixtures.export_items import ALL_ITEMS, export_bytes
from tests.qti_scoring import check_qti12, check_v2


@pytest.fixture(scope="module")
def content() -> list[Item]:
    from quizgen.bank.files import load_bank, shipped_banks
    from quizgen.generators.registry import generate_variants, list_generators

    items: list[Item] = list(ALL_ITEMS)
    for folder in shipped_banks():
        items.extend(load_bank(folder).items)
    for gen in list_generators():
        for form in gen.forms:
            items.extend(generate_variants(gen.id, 7, 3, form))
    seen: set[str] = set()
    return [i for i in items if not (i.id in seen or seen.add(i.id))]  # type: ignore[func-returns-value]


def test_content_has_the_hard_cases(content: list[Item]) -> None:
    numeric = [i for i in content if i.type == "numeric"]
    assert len(numeric) >= 100
    assert any(i.answer.value < 0 for i in numeric)  # type: ignore[attr-defined]
    assert any(i.answer.tolerance_abs for i in numeric)  # type: ignore[attr-defined]
    assert any(i.answer.tolerance_rel for i in numeric)  # type: ignore[attr-defined]


@pytest.mark.parametrize("fmt", ["qti21", "qti30"])
def test_v2_scoring_of_shipped_content(fmt: str, content: list[Item]) -> None:
    data, _ = export_bytes(fmt, content)
    runs, bad = check_v2(content, data, lambda i: ncname(i.id))
    assert runs > 5 * len(content)
    assert not bad, f"{len(bad)} of {runs} responses mis-scored:\n" + "\n".join(
        map(str, bad[:20]))


@pytest.mark.parametrize("fmt", ["qti12", "canvas-qti"])
def test_qti12_scoring_of_shipped_content(fmt: str, content: list[Item]) -> None:
    data, _ = export_bytes(fmt, content)
    runs, bad = check_qti12(content, data, canvas=fmt == "canvas-qti")
    assert runs > 4 * len(content)
    assert not bad, f"{len(bad)} of {runs} responses mis-scored:\n" + "\n".join(
        map(str, bad[:20]))


@pytest.fixture(scope="module")
def paper_sets() -> list[tuple[str, list[Item]]]:
    """Every set of every shipped paper, as assembled (options in the set's order)."""
    from pathlib import Path

    from quizgen.assemble import assemble
    from quizgen.bank.files import shipped_banks
    from quizgen.papers.build import resolve_candidates
    from quizgen.papers.spec import load_spec

    out: list[tuple[str, list[Item]]] = []
    for folder in shipped_banks():
        for path in sorted(Path(folder, "papers").glob("*.yaml")):
            spec = load_spec(path)
            candidates, _ = resolve_candidates(spec, ())
            for s in assemble(spec, candidates).sets:
                out.append((f"{path.stem}/{s.letter}", [q.item for q in s.questions]))
    return out


@pytest.mark.parametrize("fmt", ["qti21", "qti30", "qti12", "canvas-qti"])
def test_scoring_of_every_shipped_paper_set(fmt: str,
                                            paper_sets: list[tuple[str, list[Item]]]) -> None:
    assert len(paper_sets) >= 6
    bad_all: list[str] = []
    for label, items in paper_sets:
        data, _ = export_bytes(fmt, items)
        if fmt in ("qti21", "qti30"):
            _, bad = check_v2(items, data, lambda i: ncname(i.id))
        else:
            _, bad = check_qti12(items, data, canvas=fmt == "canvas-qti")
        bad_all += [f"{label}: {b}" for b in bad]
    assert not bad_all, "\n".join(bad_all[:20])
