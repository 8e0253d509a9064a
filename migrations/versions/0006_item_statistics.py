"""Item statistics per administration: administrations, item_statistics, generator_statistics

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-20
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0006"
down_revision: str | None = "0005"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

Id = sa.BigInteger().with_variant(sa.Integer(), "sqlite")


def _measures() -> list[sa.Column[float]]:
    return [sa.Column(name, sa.Float(), nullable=True)
            for name in ("facility", "point_biserial", "discrimination_27")]


def upgrade() -> None:
    op.create_table(
        "administrations",
        sa.Column("id", sa.String(40), nullable=False),
        sa.Column("paper_id", sa.String(200), nullable=False),
        sa.Column("title", sa.String(500), nullable=False),
        sa.Column("source", sa.String(40), nullable=False),
        sa.Column("owner_id", Id, nullable=True),
        sa.Column("students", sa.Integer(), nullable=False),
        sa.Column("mean", sa.Float(), nullable=True),
        sa.Column("sd", sa.Float(), nullable=True),
        sa.Column("alpha", sa.Float(), nullable=True),
        sa.Column("created", sa.DateTime(), nullable=False),
        sa.ForeignKeyConstraint(["owner_id"], ["users.id"],
                                name="fk_administrations_owner_id_users"),
        sa.PrimaryKeyConstraint("id", name="pk_administrations"),
    )
    op.create_index("ix_administrations_created", "administrations", ["created"])
    op.create_index("ix_administrations_paper_id", "administrations", ["paper_id"])
    op.create_table(
        "item_statistics",
        sa.Column("id", Id, autoincrement=True, nullable=False),
        sa.Column("administration_id", sa.String(40), nullable=False),
        sa.Column("bank", sa.String(200), nullable=True),
        sa.Column("item_id", sa.String(200), nullable=False),
        sa.Column("content_hash", sa.String(64), nullable=True),
        sa.Column("n", sa.Integer(), nullable=False),
        *_measures(),
        sa.Column("flagged", sa.Boolean(), nullable=False),
        sa.Column("detail", sa.Text(), nullable=False),
        sa.Column("created", sa.DateTime(), nullable=False),
        sa.ForeignKeyConstraint(["administration_id"], ["administrations.id"],
                                name="fk_item_statistics_administration_id_administrations",
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name="pk_item_statistics"),
    )
    op.create_index("ix_item_statistics_item", "item_statistics", ["item_id", "created"])
    op.create_index("ix_item_statistics_administration_id", "item_statistics",
                    ["administration_id"])
    op.create_table(
        "generator_statistics",
        sa.Column("id", Id, autoincrement=True, nullable=False),
        sa.Column("administration_id", sa.String(40), nullable=False),
        sa.Column("generator", sa.String(200), nullable=False),
        sa.Column("n", sa.Integer(), nullable=False),
        sa.Column("variants", sa.Integer(), nullable=False),
        *_measures(),
        sa.Column("variant_p", sa.Float(), nullable=True),
        sa.Column("flagged", sa.Boolean(), nullable=False),
        sa.Column("detail", sa.Text(), nullable=False),
        sa.Column("created", sa.DateTime(), nullable=False),
        sa.ForeignKeyConstraint(["administration_id"], ["administrations.id"],
                                name="fk_generator_statistics_administration_id_administrations",
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name="pk_generator_statistics"),
    )
    op.create_index("ix_generator_statistics_generator", "generator_statistics",
                    ["generator", "created"])
    op.create_index("ix_generator_statistics_administration_id", "generator_statistics",
                    ["administration_id"])


def downgrade() -> None:
    op.drop_table("generator_statistics")
    op.drop_table("item_statistics")
    op.drop_table("administrations")
