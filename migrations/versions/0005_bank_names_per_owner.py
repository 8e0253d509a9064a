"""bank names unique per owner, not across all owners

Two owners may each keep a bank called ``x`` (``alice/x`` and ``bob/x``): a global name let
``POST /v1/banks`` reveal another owner's private bank by refusing its name. The unique key
becomes (name, owner), leading with the name, which look-ups by name read. Existing rows are
kept as they are (a unique name is unique per owner too). SQLite rebuilds the table (batch
mode, with foreign keys off for the migration: see ``migrations/env.py``).

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-20
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("banks", schema=None) as batch_op:
        batch_op.drop_constraint("uq_banks_name", type_="unique")
        batch_op.create_unique_constraint("uq_banks_name_owner", ["name", "owner_id"])


def downgrade() -> None:
    # Names held by several owners cannot be made global again without losing a bank: the
    # later ones are renamed NAME.OWNER-ID (their ids, items and shares are kept).
    bind = op.get_bind()
    clashes = bind.exec_driver_sql(
        "SELECT id, name, owner_id FROM banks b WHERE EXISTS (SELECT 1 FROM banks o "
        "WHERE o.name = b.name AND o.id < b.id)").fetchall()
    for bank_id, name, owner_id in clashes:
        bind.execute(sa.text("UPDATE banks SET name = :name WHERE id = :id"),
                     {"name": f"{name}.{owner_id}-{bank_id}"[:200], "id": bank_id})
    with op.batch_alter_table("banks", schema=None) as batch_op:
        batch_op.drop_constraint("uq_banks_name_owner", type_="unique")
        batch_op.create_unique_constraint("uq_banks_name", ["name"])
