"""Duplicate ids are renamed in linear time: counted (set look-ups), never timed.

16,000 identical Aiken questions once took 110 s: each copy tried ``-2``, ``-3``… from the
start, 128 million look-ups in all.
"""

from __future__ import annotations

import math

import pytest

from quizgen.exporters.common import UsedIds, fresh_id
from quizgen.importers.registry import get_importer


class CountingIds(UsedIds):
    lookups = 0

    def __contains__(self, key: object) -> bool:
        CountingIds.lookups += 1
        return super().__contains__(key)


class CountingSet(set[str]):
    lookups = 0

    def __contains__(self, key: object) -> bool:
        CountingSet.lookups += 1
        return super().__contains__(key)


def _lookups(n: int, used: set[str]) -> int:
    type(used).lookups = 0  # type: ignore[attr-defined]
    names = [fresh_id("q-same", used) for _ in range(n)]
    assert len(set(names)) == n and names[:3] == ["q-same", "q-same-2", "q-same-3"]
    return int(type(used).lookups)  # type: ignore[attr-defined]


def test_renaming_with_used_ids_is_linear() -> None:
    small, large = _lookups(1_000, CountingIds()), _lookups(8_000, CountingIds())
    assert large <= 3 * 8_000
    assert large / small <= 8 * 1.05  # 8× the ids, 8× the work (quadratic would be 64×)


def test_renaming_with_a_plain_set_is_n_log_n() -> None:
    n = 8_000
    assert _lookups(n, CountingSet()) <= n * (2 * math.log2(n) + 4)


def test_natural_ids_that_look_like_renames_are_kept_distinct() -> None:
    used = UsedIds()
    used.update({"q-2", "q-3", "q-5"})
    out = [fresh_id("q", used) for _ in range(4)]
    assert out == ["q", "q-4", "q-6", "q-7"]
    plain = {"q", "q-2", "q-3", "q-5"}
    more = [fresh_id("q", plain) for _ in range(3)]
    assert len(set(more)) == 3 and not set(more) & {"q", "q-2", "q-3", "q-5"}


@pytest.mark.parametrize(("fmt", "one"), [
    ("aiken", b"What is 2 + 2?\nA. 3\nB. 4\nANSWER: B\n\n"),
    ("gift", b"What is 2 + 2? {=4 ~3}\n\n"),
    ("moodle-xml", None),
])
def test_importers_rename_identical_questions_in_linear_time(
        fmt: str, one: bytes | None, monkeypatch: pytest.MonkeyPatch) -> None:
    import quizgen.exporters.common as common

    counted: list[int] = []
    real = common.UsedIds

    class Counting(real):  # type: ignore[misc, valid-type]
        def __init__(self) -> None:
            super().__init__()
            counted.append(0)

        def __contains__(self, key: object) -> bool:
            counted[-1] += 1
            return super().__contains__(key)

    for module in ("aiken", "gift", "moodle_xml"):
        monkeypatch.setattr(f"quizgen.importers.{module}.UsedIds", Counting)

    def lookups(n: int) -> int:
        counted.clear()
        if one is None:
            q = (b'<question type="truefalse"><name><text>q</text></name><questiontext>'
                 b"<text>Same?</text></questiontext><answer fraction=\"100\"><text>true</text>"
                 b'</answer><answer fraction="0"><text>false</text></answer></question>')
            data = b"<quiz>" + q * n + b"</quiz>"
        else:
            data = one * n
        result = get_importer(fmt).read(data, filename="same.txt")
        assert len({i.id for i in result.items}) == n
        return sum(counted)

    small, large = lookups(250), lookups(2_000)
    assert large <= 4 * 2_000 and large / small <= 8 * 1.1
