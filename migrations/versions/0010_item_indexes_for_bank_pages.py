"""items: indexes that answer a bank's pages from the index alone

A bank's live items in key order (``ix_items_bank_live``: bank, deleted, pk) give its first
search page without sorting the bank and its item count without reading the rows; the topic
index carries ``deleted``, ``type``, ``difficulty`` and ``bloom`` too, so the topic tree's
counts, a topic filter and the paper builder's per-section counts read no rows. At 100,000
items each of those read every row of the bank (0.1-0.2 s apiece on SQLite).

Revision ID: 0010
Revises: 0009
Create Date: 2026-12-20
"""

from __future__ import annotations

from collections.abc import Sequence

from alembic import op

revision: str = "0010"
down_revision: str | None = "0009"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_index("ix_items_bank_live", "items", ["bank_id", "deleted", "pk"])
    op.drop_index("ix_items_bank_topic", table_name="items")
    op.create_index("ix_items_bank_topic", "items",
                    ["bank_id", "topic", "deleted", "type", "difficulty", "bloom"])


def downgrade() -> None:
    op.drop_index("ix_items_bank_topic", table_name="items")
    op.create_index("ix_items_bank_topic", "items", ["bank_id", "topic"])
    op.drop_index("ix_items_bank_live", table_name="items")
