"""Blackboard corpus: the Blackboard 6 ``<POOL>`` export imports every question kind it has."""

from __future__ import annotations

from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.importers.registry import get_importer
from tests.support import SHARED, require

CORPUS = SHARED / "corpus" / "blackboard"


def test_pool_export() -> None:
    path = CORPUS / "bb6-pool-export.dat"
    require(path.is_file(), f"corpus file {path} missing")
    r = get_importer("blackboard").read(path.read_bytes(), filename=path.name)
    assert not r.problems
    tf, mc, ma, match, essay, fib = r.items
    assert isinstance(tf, TrueFalseItem) and tf.answer.value is True
    assert tf.feedback_true == "You gave the right answer." and tf.feedback_false == "42 is the Ultimate Answer."
    assert isinstance(mc, SingleChoiceItem) and mc.options[mc.correct_index()].text == "yellow"
    assert isinstance(ma, MultipleChoiceItem)
    assert [o.text for o in ma.options if o.correct] == ["yellow", "off-beige"]
    assert isinstance(match, MatchingItem) and match.answer.distractors == ["insect"]
    assert [(p.prompt, p.match) for p in match.answer.pairs][0] == ("frog", "amphibian")
    assert isinstance(essay, EssayItem) and "graders" in essay.answer.grader_info
    assert isinstance(fib, ShortAnswerItem) and fib.answer.accepted == ["frog"]


def test_tab_delimited_round_trip_of_our_export() -> None:
    from tests.fixtures.export_items import ALL_ITEMS, export_bytes

    data, _ = export_bytes("blackboard", ALL_ITEMS)
    r = get_importer("blackboard").read(data, filename="pool.txt")
    assert not r.problems and [i.type for i in r.items] == [i.type for i in ALL_ITEMS]
