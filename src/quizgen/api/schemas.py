"""Request and response models: Create / Update / Public families, all typed for OpenAPI."""

from __future__ import annotations

from datetime import datetime
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from quizgen.bank.bankfile import NAME_PATTERN
from quizgen.domain.items import Bloom, Item, ItemType

Visibility = Literal["private", "shared", "public"]
ParamValue = float | int | str


class _In(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class _Out(BaseModel):
    model_config = ConfigDict(from_attributes=True)


# ---------------------------------------------------------------- banks


class BankCreate(_In):
    name: str = Field(pattern=NAME_PATTERN, description="Short name, e.g. my-mechanics.")
    title: str = Field(min_length=1, max_length=500)
    description: str = Field(default="", max_length=20_000)
    visibility: Visibility = "private"


class BankUpdate(_In):
    title: str | None = Field(default=None, min_length=1, max_length=500)
    description: str | None = Field(default=None, max_length=20_000)
    visibility: Visibility | None = None


class BankPublic(_Out):
    name: str
    title: str
    description: str
    visibility: str
    owner: str
    items: int
    created: datetime
    updated: datetime


class BankList(_Out):
    banks: list[BankPublic]


class ShareCreate(_In):
    user: str = Field(min_length=1, max_length=100)
    role: Literal["viewer", "editor"] = "viewer"


class SharePublic(_Out):
    user: str
    role: str


class ShareList(_Out):
    shares: list[SharePublic]


# ---------------------------------------------------------------- items


class ItemStatisticsPublic(_Out):
    administration: str
    paper_id: str
    title: str
    recorded: datetime
    n: int
    facility: float | None
    point_biserial: float | None
    discrimination_27: float | None
    flags: list[str]
    content_hash: str | None = Field(description="The item version the figures are about.")
    variants: int = 0
    variant_p: float | None = None
    options: list[dict[str, Any]] = Field(default_factory=list)


class ItemPublic(_Out):
    ref: str = Field(description="Global id BANK:ITEM used in /v1/items/{ref}.")
    bank: str
    id: str
    version: int
    content_hash: str
    updated: datetime
    item: Item
    statistics: list[ItemStatisticsPublic] = Field(
        default_factory=list,
        description="One item's view only: how it worked in each administration, newest first.")


class ItemPage(_Out):
    items: list[ItemPublic]
    next_cursor: str | None = None


class ItemPatch(_In):
    """Fields to change; the merged item is validated as a whole. An edit is a new version."""

    changes: dict[str, Any] = Field(description="Item fields to replace (not id).")
    expected_version: int | None = Field(default=None, ge=1, description="Optimistic lock.")


class ItemCopy(_In):
    """Where to copy an item to; ``move`` also deletes it from its bank (a soft delete)."""

    bank: str = Field(min_length=1, max_length=301, description="Target bank (NAME or OWNER/NAME).")
    move: bool = False


class VersionPublic(_Out):
    version: int
    content_hash: str
    created: datetime
    item: Item


class VersionList(_Out):
    ref: str
    versions: list[VersionPublic]


# ---------------------------------------------------------------- generators


class GeneratorPublic(_Out):
    id: str
    version: str
    title: str
    topic: str
    forms: list[str]
    params: list[dict[str, Any]]
    source: Literal["builtin", "uploaded"]
    owner: str | None = None
    visibility: str = "public"


class GeneratorList(_Out):
    generators: list[GeneratorPublic]


class GeneratorUpload(_In):
    source: str = Field(min_length=1, max_length=200_000, description="Declarative YAML text.")
    filename: str = Field(default="generator.yaml", max_length=200)
    visibility: Visibility = "private"


class VariantRequest(_In):
    seed: int = Field(ge=0, lt=2**63)
    count: int = Field(default=1, ge=1)
    params: dict[str, ParamValue] | None = None
    as_: Literal["mcq", "numeric"] = Field(default="mcq", alias="as")
    bank: str | None = Field(default=None, description="Also store the variants in this bank.")


class VariantResponse(_Out):
    generator: str
    items: list[Item]
    stored: list[str] = Field(default_factory=list, description="Refs when stored in a bank.")


# ---------------------------------------------------------------- papers


class PaperPublic(_Out):
    id: str
    title: str
    sets: list[str]
    questions: int
    copies: int = Field(default=0, description="Individual papers built (roster or copies); "
                        "0 for a paper in lettered sets.")
    files: list[str]
    manifest: dict[str, Any]
    created: datetime


class StudentLinkCreate(_In):
    hours: float = Field(default=168.0, gt=0, le=24 * 90, description="Validity (capped).")


class StudentLinkPublic(_Out):
    url: str
    token: str
    expires: datetime


# ---------------------------------------------------------------- exports and imports


class ExportOptionsIn(_In):
    strict: bool = False
    category: str = Field(default="", max_length=500)
    title: str = Field(default="quizgen export", max_length=500)


class ExportCreate(_In):
    format: str = Field(min_length=1, max_length=50)
    bank: str | None = None
    items: list[str] | None = Field(default=None, max_length=5000, description="Item refs.")
    paper: str | None = None
    options: ExportOptionsIn = ExportOptionsIn()


class ExportPublic(_Out):
    id: str
    format: str
    items: int
    warnings: list[str]
    download: str
    created: datetime


class ProblemOut(_Out):
    message: str
    file: str = ""
    line: int = 0
    severity: str = "error"


class ImportPublic(_Out):
    id: str
    format: str
    bank: str
    added: int
    changed: int
    unchanged: int
    skipped: int
    problems: list[ProblemOut]
    created: datetime


class FormatInfo(_Out):
    name: str
    description: str = ""
    extension: str = ""
    capabilities: dict[str, Any] = Field(default_factory=dict)


class Formats(_Out):
    exports: list[FormatInfo]
    imports: list[FormatInfo]


class Health(_Out):
    status: str
    database: str


class VersionInfo(_Out):
    version: str
    api: str


__all__ = ["Bloom", "ItemType"]


# ---------------------------------------------------------------- jobs

JobState = Literal["queued", "running", "succeeded", "failed", "cancelled"]


class JobProgress(_Out):
    done: int = Field(description="Chunks finished (sets, students, files …).")
    total: int
    message: str = ""


class JobPublic(_Out):
    """A job: its state, progress, timing, and the result's links or a problem."""

    id: str
    kind: str
    state: JobState
    progress: JobProgress
    created: datetime
    started: datetime | None = None
    finished: datetime | None = None
    attempts: int = 1
    retryable: bool = Field(default=False, description="A failed job that may be retried "
                                                       "(POST /v1/jobs/{id}/retry).")
    links: dict[str, str] = Field(default_factory=dict, description="self, and the records "
                                  "and files a finished job made.")
    error: dict[str, Any] | None = Field(default=None, description="Problem details "
                                         "(RFC 9457) of a failed job.")


class JobList(_Out):
    jobs: list[JobPublic]
