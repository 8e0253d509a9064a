"""document names (uploaded generator ids) unique per owner, not across all owners

Two owners may each upload a generator with the id ``x``: a global id let ``POST
/v1/generators`` reveal another owner's private generator by refusing its id. The unique key
becomes (kind, name, owner), leading with the kind and name, which look-ups by name read.
Existing rows are kept as they are. SQLite rebuilds the table (batch mode).

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-20
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0009"
down_revision: str | None = "0008"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("documents", schema=None) as batch_op:
        batch_op.drop_constraint("uq_documents_kind_name", type_="unique")
        batch_op.create_unique_constraint("uq_documents_kind_name_owner",
                                          ["kind", "name", "owner_id"])


def downgrade() -> None:
    # Names held by several owners cannot be global again without losing a document: the
    # later ones are renamed NAME.OWNER-ID.
    bind = op.get_bind()
    clashes = bind.exec_driver_sql(
        "SELECT id, name, owner_id FROM documents d WHERE EXISTS (SELECT 1 FROM documents o "
        "WHERE o.kind = d.kind AND o.name = d.name AND o.created < d.created)").fetchall()
    for doc_id, name, owner_id in clashes:
        bind.execute(sa.text("UPDATE documents SET name = :name WHERE id = :id"),
                     {"name": f"{name}.{owner_id}-{doc_id[:8]}"[:200], "id": doc_id})
    with op.batch_alter_table("documents", schema=None) as batch_op:
        batch_op.drop_constraint("uq_documents_kind_name_owner", type_="unique")
        batch_op.create_unique_constraint("uq_documents_kind_name", ["kind", "name"])
