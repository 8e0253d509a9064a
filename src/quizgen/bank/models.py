"""SQLAlchemy 2 typed ORM tables. The Alembic migrations in ``migrations/`` create exactly these
(``tests/integration/test_migrations.py`` checks there is no autogenerate diff).

Items are split in three: ``items`` (one row per item id in a bank: which version is current,
denormalised search columns, soft-delete mark), ``item_versions`` (every version's JSON,
never changed or deleted, so papers and exports can pin exact versions) and ``item_tags``
(an indexed table, not a scanned JSON column). The full-text index over ``items`` is not
an ORM table: :mod:`quizgen.bank.searchindex` creates it beside ``items``.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import (
    BigInteger,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column

from quizgen.bank.repository import utcnow

NAMING = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}

# BIGINT on PostgreSQL, INTEGER (the rowid alias) on SQLite.
Id = BigInteger().with_variant(Integer(), "sqlite")


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING)


class User(Base):
    __tablename__ = "users"
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    name: Mapped[str] = mapped_column(String(100), unique=True)
    role: Mapped[str] = mapped_column(String(20))
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class ApiKey(Base):
    __tablename__ = "api_keys"
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    key_hash: Mapped[str] = mapped_column(String(64), unique=True)
    prefix: Mapped[str] = mapped_column(String(12), index=True)
    label: Mapped[str] = mapped_column(String(200), default="")
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    revoked: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)


class UserPassword(Base):
    """A user's password for the web sign-in (argon2id hash); users without one sign in
    with an API key only."""

    __tablename__ = "user_passwords"
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"),
                                         primary_key=True)
    password_hash: Mapped[str] = mapped_column(String(300))
    updated: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class BankRow(Base):
    """A bank; its name is unique per owner (``OWNER/NAME`` names it for everyone), and the
    key leads with the name, which is what a look-up by name reads."""

    __tablename__ = "banks"
    __table_args__ = (UniqueConstraint("name", "owner_id", name="uq_banks_name_owner"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    name: Mapped[str] = mapped_column(String(200))
    title: Mapped[str] = mapped_column(String(500))
    description: Mapped[str] = mapped_column(Text, default="")
    visibility: Mapped[str] = mapped_column(String(10), default="private", index=True)
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    updated: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    deleted: Mapped[bool] = mapped_column(Boolean, default=False)


class BankShare(Base):
    __tablename__ = "bank_shares"
    bank_id: Mapped[int] = mapped_column(
        ForeignKey("banks.id", ondelete="CASCADE"), primary_key=True
    )
    user_id: Mapped[int] = mapped_column(
        ForeignKey("users.id", ondelete="CASCADE"), primary_key=True, index=True
    )
    role: Mapped[str] = mapped_column(String(10))


class ItemRow(Base):
    __tablename__ = "items"
    __table_args__ = (
        UniqueConstraint("bank_id", "item_id", name="uq_items_bank_item"),
        # A bank's topic tree, topic filter and section counts, and its live items in key
        # order (its first search page and its count), read from the indexes alone
        # (migration 0010).
        Index("ix_items_bank_topic", "bank_id", "topic", "deleted", "type", "difficulty",
              "bloom"),
        Index("ix_items_bank_live", "bank_id", "deleted", "pk"),
    )
    pk: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    bank_id: Mapped[int] = mapped_column(ForeignKey("banks.id", ondelete="CASCADE"))
    item_id: Mapped[str] = mapped_column(String(200))
    version: Mapped[int] = mapped_column(Integer)
    version_id: Mapped[int] = mapped_column(BigInteger().with_variant(Integer(), "sqlite"))
    content_hash: Mapped[str] = mapped_column(String(64))
    type: Mapped[str] = mapped_column(String(20))
    topic: Mapped[str] = mapped_column(String(300), default="")
    difficulty: Mapped[int | None] = mapped_column(Integer, nullable=True)
    bloom: Mapped[str | None] = mapped_column(String(20), nullable=True)
    # The words text search indexes (quizgen.bank.fulltext; the index: quizgen.bank.searchindex)
    search_main: Mapped[str] = mapped_column(Text, default="", server_default="")
    search_more: Mapped[str] = mapped_column(Text, default="", server_default="")
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    updated: Mapped[datetime] = mapped_column(DateTime, default=utcnow)
    deleted: Mapped[bool] = mapped_column(Boolean, default=False)


class ItemVersion(Base):
    __tablename__ = "item_versions"
    __table_args__ = (UniqueConstraint("item_pk", "version", name="uq_item_versions_item_version"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    item_pk: Mapped[int] = mapped_column(ForeignKey("items.pk", ondelete="CASCADE"))
    version: Mapped[int] = mapped_column(Integer)
    content_hash: Mapped[str] = mapped_column(String(64))
    data: Mapped[str] = mapped_column(Text)
    author_id: Mapped[int | None] = mapped_column(ForeignKey("users.id"), nullable=True)
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class TopicRow(Base):
    """Every topic path an item has had, numbered: item_tags carries the number (a few bytes)
    instead of the path. Rows are only ever added."""

    __tablename__ = "topics"
    __table_args__ = (UniqueConstraint("path", name="uq_topics_path"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    path: Mapped[str] = mapped_column(String(300))


class ItemTag(Base):
    """One row per (item, tag), keyed and ordered by tag, then item: a tag filter reads one
    range of the table, in item order. The item's bank and topic (as a ``topics`` id) are
    copied in, rewritten with every version, so a tag + topic or tag + bank filter skips
    other items without reading them. On SQLite a ``WITHOUT ROWID`` table: the primary key
    is the table."""

    __tablename__ = "item_tags"
    __table_args__ = (Index("ix_item_tags_item", "item_pk"), {"sqlite_with_rowid": False})
    tag: Mapped[str] = mapped_column(String(200), primary_key=True)
    item_pk: Mapped[int] = mapped_column(
        ForeignKey("items.pk", ondelete="CASCADE"), primary_key=True
    )
    bank_id: Mapped[int] = mapped_column(Id)
    topic_id: Mapped[int] = mapped_column(Id)


class Document(Base):
    """Generators, papers, exports and import reports (``kind``), each owned by a user."""

    __tablename__ = "documents"
    __table_args__ = (
        UniqueConstraint("kind", "name", "owner_id", name="uq_documents_kind_name_owner"),
        Index("ix_documents_kind_owner", "kind", "owner_id"),
    )
    id: Mapped[str] = mapped_column(String(40), primary_key=True)
    kind: Mapped[str] = mapped_column(String(20))
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id"))
    name: Mapped[str] = mapped_column(String(200))
    visibility: Mapped[str] = mapped_column(String(10), default="private")
    body: Mapped[str] = mapped_column(Text)
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class DocumentShare(Base):
    __tablename__ = "document_shares"
    doc_id: Mapped[str] = mapped_column(
        ForeignKey("documents.id", ondelete="CASCADE"), primary_key=True
    )
    user_id: Mapped[int] = mapped_column(
        ForeignKey("users.id", ondelete="CASCADE"), primary_key=True, index=True
    )
    role: Mapped[str] = mapped_column(String(10))


class DocumentPin(Base):
    """The exact item versions a paper or export was made from."""

    __tablename__ = "document_pins"
    doc_id: Mapped[str] = mapped_column(
        ForeignKey("documents.id", ondelete="CASCADE"), primary_key=True
    )
    version_id: Mapped[int] = mapped_column(
        ForeignKey("item_versions.id"), primary_key=True, index=True
    )
    position: Mapped[int] = mapped_column(Integer, default=0)


class DocumentFile(Base):
    __tablename__ = "document_files"
    doc_id: Mapped[str] = mapped_column(
        ForeignKey("documents.id", ondelete="CASCADE"), primary_key=True
    )
    name: Mapped[str] = mapped_column(String(200), primary_key=True)
    media_type: Mapped[str] = mapped_column(String(100))
    content: Mapped[bytes] = mapped_column(LargeBinary)  # empty when ``digest`` names the bytes
    # the bytes' SHA-256 in the file store (built papers and exports: stored once, there)
    digest: Mapped[str | None] = mapped_column(String(64), nullable=True, default=None)


class StudentLink(Base):
    __tablename__ = "student_links"
    token_hash: Mapped[str] = mapped_column(String(64), primary_key=True)
    doc_id: Mapped[str] = mapped_column(ForeignKey("documents.id", ondelete="CASCADE"), index=True)
    expires: Mapped[datetime] = mapped_column(DateTime)


class Administration(Base):
    """One sitting of a paper whose responses were analysed (``quizgen analyse --record``,
    the API's analysis). Statistics hang off it; items and their versions are never touched."""

    __tablename__ = "administrations"
    __table_args__ = (Index("ix_administrations_created", "created"),)
    id: Mapped[str] = mapped_column(String(40), primary_key=True)
    paper_id: Mapped[str] = mapped_column(String(200), index=True)
    title: Mapped[str] = mapped_column(String(500), default="")
    source: Mapped[str] = mapped_column(String(40), default="responses")
    owner_id: Mapped[int | None] = mapped_column(ForeignKey("users.id"), nullable=True)
    students: Mapped[int] = mapped_column(Integer)
    mean: Mapped[float | None] = mapped_column(Float, nullable=True)
    sd: Mapped[float | None] = mapped_column(Float, nullable=True)
    alpha: Mapped[float | None] = mapped_column(Float, nullable=True)
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class ItemStatistic(Base):
    """How one item version worked in one administration."""

    __tablename__ = "item_statistics"
    __table_args__ = (Index("ix_item_statistics_item", "item_id", "created"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    administration_id: Mapped[str] = mapped_column(
        ForeignKey("administrations.id", ondelete="CASCADE"), index=True)
    bank: Mapped[str | None] = mapped_column(String(200), nullable=True)
    item_id: Mapped[str] = mapped_column(String(200))
    content_hash: Mapped[str | None] = mapped_column(String(64), nullable=True)
    n: Mapped[int] = mapped_column(Integer)
    facility: Mapped[float | None] = mapped_column(Float, nullable=True)
    point_biserial: Mapped[float | None] = mapped_column(Float, nullable=True)
    discrimination_27: Mapped[float | None] = mapped_column(Float, nullable=True)
    flagged: Mapped[bool] = mapped_column(Boolean, default=False)
    detail: Mapped[str] = mapped_column(Text, default="{}")  # flags and option rates, JSON
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


class GeneratorStatistic(Base):
    """How one generator's variants worked together in one administration."""

    __tablename__ = "generator_statistics"
    __table_args__ = (Index("ix_generator_statistics_generator", "generator", "created"),)
    id: Mapped[int] = mapped_column(Id, primary_key=True, autoincrement=True)
    administration_id: Mapped[str] = mapped_column(
        ForeignKey("administrations.id", ondelete="CASCADE"), index=True)
    generator: Mapped[str] = mapped_column(String(200))
    n: Mapped[int] = mapped_column(Integer)
    variants: Mapped[int] = mapped_column(Integer, default=0)
    facility: Mapped[float | None] = mapped_column(Float, nullable=True)
    point_biserial: Mapped[float | None] = mapped_column(Float, nullable=True)
    discrimination_27: Mapped[float | None] = mapped_column(Float, nullable=True)
    variant_p: Mapped[float | None] = mapped_column(Float, nullable=True)
    flagged: Mapped[bool] = mapped_column(Boolean, default=False)
    detail: Mapped[str] = mapped_column(Text, default="{}")
    created: Mapped[datetime] = mapped_column(DateTime, default=utcnow)


def _install_search_index() -> None:
    from quizgen.bank.searchindex import attach

    attach(ItemRow.__table__)  # type: ignore[arg-type]


_install_search_index()


def _install_other_tables() -> None:
    """Tables of other packages that share this schema (and its migrations)."""
    import quizgen.jobs.models  # noqa: F401


_install_other_tables()
