"""document_files: a file may name its bytes in the file store instead of holding them

Built papers and exports are written to the file store by the job that made them; their
document rows now name those bytes by SHA-256 (``digest``, with an empty ``content``) instead
of holding a second copy (a 500-student class's ``print.pdf`` and manifest are about 50 MB).
Rows written before keep their bytes and a null digest.

Revision ID: 0011
Revises: 0010
Create Date: 2026-12-21
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0011"
down_revision: str | None = "0010"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.add_column("document_files", sa.Column("digest", sa.String(64), nullable=True))


def downgrade() -> None:
    files = sa.table("document_files", sa.column("digest", sa.String(64)))
    named = op.get_bind().execute(
        sa.select(sa.func.count()).select_from(files).where(files.c.digest.is_not(None))
    ).scalar_one()
    if named:  # their bytes are only in the file store: dropping the column would lose them
        raise RuntimeError(f"{named} document files name their bytes in the file store; "
                           "a schema before 0011 cannot hold them")
    with op.batch_alter_table("document_files") as batch:
        batch.drop_column("digest")
