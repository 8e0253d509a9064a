"""A bank's item count and topic tree counts (the bank page), on SQLite, PostgreSQL and the
in-memory store, against counts made here from the items themselves."""

from __future__ import annotations

import random
from collections import Counter

from quizgen.bank import service as svc
from quizgen.bank.repository import Repository
from quizgen.domain import with_updates
from tests.exam_support import shipped_items

# Neighbours in every order a skip scan could trip on: a prefix, a case twin, the empty
# topic, one whose only items get deleted.
TOPICS = ["a", "a/b", "a/b/c", "A", "ab", "", "b", "b/a", "zz-gone"]


def test_topic_counts_and_item_count(repo: Repository) -> None:
    rng = random.Random(8)
    alice, _ = svc.create_user(repo, "alice", "instructor")
    mine = repo.create_bank("mine", "Mine", alice.id)
    other = repo.create_bank("other", "Other", alice.id)
    base = list(shipped_items())
    topics = {it.id: rng.choice(TOPICS[:-1]) for it in base[:70]}
    topics.update({it.id: "zz-gone" for it in base[70:73]})
    items = [with_updates(it, {"topic": topics[it.id]}) for it in base[:73]]
    repo.add_items(mine.id, [svc.new_item(it) for it in items], author_id=alice.id)
    repo.add_items(other.id, [svc.new_item(with_updates(it, {"topic": "other/x"}))
                              for it in base[:20]], author_id=alice.id)
    gone = {it.id for it in items[::9]} | {it.id for it in items[70:73]}
    for item_id in gone:
        repo.delete_item(mine.id, item_id)
    moved = items[1]  # a new version under another topic
    repo.update_item(mine.id, moved.id, svc.new_item(with_updates(moved, {"topic": "b/new"})),
                     author_id=alice.id)
    live = {it.id: topics[it.id] for it in items if it.id not in gone}
    if moved.id in live:
        live[moved.id] = "b/new"
    want = dict(Counter(live.values()))
    assert repo.topic_counts(mine.id) == want
    assert "zz-gone" not in want and "" in want and "A" in want
    assert repo.count_items(mine.id) == len(live) == sum(want.values())
    assert repo.topic_counts(other.id) == {"other/x": 20}
    empty = repo.create_bank("empty", "Empty", alice.id)
    assert repo.topic_counts(empty.id) == {} and repo.count_items(empty.id) == 0
