"""item_tags keyed by (tag, item), with the item's bank and topic; a topics table

A tag filter reads one range of the primary key, in item order; the copied bank and topic
let tag + topic and tag + bank searches skip non-matching items without reading them (a
combination with no match used to read every item carrying the tag). Topics are numbered
in a new ``topics`` table, so a tag row carries a small number, not the path. The rows are
copied through a scratch table: both dialects, constraint names kept.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-14
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

Id = sa.BigInteger().with_variant(sa.Integer(), "sqlite")
SCRATCH = "item_tags_migrating"


def _save_and_drop(index: str) -> None:
    op.execute(f"CREATE TABLE {SCRATCH} AS SELECT item_pk, tag FROM item_tags")
    op.drop_index(index, table_name="item_tags")
    op.drop_table("item_tags")


def _foreign_key() -> sa.ForeignKeyConstraint:
    return sa.ForeignKeyConstraint(["item_pk"], ["items.pk"],
                                   name=op.f("fk_item_tags_item_pk_items"), ondelete="CASCADE")


def upgrade() -> None:
    op.create_table(
        "topics",
        sa.Column("id", Id, autoincrement=True, nullable=False),
        sa.Column("path", sa.String(length=300), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_topics")),
        sa.UniqueConstraint("path", name="uq_topics_path"),
    )
    op.execute("INSERT INTO topics (path) SELECT DISTINCT topic FROM items ORDER BY topic")
    _save_and_drop("ix_item_tags_tag_item")
    op.create_table(
        "item_tags",
        sa.Column("tag", sa.String(length=200), nullable=False),
        sa.Column("item_pk", Id, nullable=False),
        sa.Column("bank_id", Id, nullable=False),
        sa.Column("topic_id", Id, nullable=False),
        _foreign_key(),
        sa.PrimaryKeyConstraint("tag", "item_pk", name=op.f("pk_item_tags")),
        sqlite_with_rowid=False,
    )
    op.create_index("ix_item_tags_item", "item_tags", ["item_pk"])
    op.execute(
        "INSERT INTO item_tags (tag, item_pk, bank_id, topic_id) "
        f"SELECT s.tag, s.item_pk, i.bank_id, t.id FROM {SCRATCH} s "
        "JOIN items i ON i.pk = s.item_pk JOIN topics t ON t.path = i.topic"
    )
    op.drop_table(SCRATCH)


def downgrade() -> None:
    _save_and_drop("ix_item_tags_item")
    op.create_table(
        "item_tags",
        sa.Column("item_pk", Id, nullable=False),
        sa.Column("tag", sa.String(length=200), nullable=False),
        _foreign_key(),
        sa.PrimaryKeyConstraint("item_pk", "tag", name=op.f("pk_item_tags")),
        sqlite_with_rowid=False,
    )
    op.create_index("ix_item_tags_tag_item", "item_tags", ["tag", "item_pk"])
    op.execute(f"INSERT INTO item_tags (item_pk, tag) SELECT item_pk, tag FROM {SCRATCH}")
    op.drop_table(SCRATCH)
    op.drop_table("topics")
