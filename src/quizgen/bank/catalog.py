"""One namespace of banks, shared by the CLI and the API.

A bank name is looked up in three places, and on a clash **the first place wins**:

1. a bank folder named on the command line (``--path DIR``: a bank folder or a folder of
   banks; the first folder given wins among them);
2. the database — the one the server uses (SQLite in the data dir, or
   ``QUIZGEN_DATABASE_URL``), which also holds the shipped banks once ``quizgen serve`` has
   loaded them. Names there are unique per owner, and a name is turned into a bank by
   :func:`quizgen.bank.service.resolve_bank`, the rule the API uses too (``OWNER/NAME``; a
   bare name is your own bank, else the shipped one, else the only one you can see);
3. the banks shipped with quizgen.

The API has no ``--path`` and reads the shipped banks through the database, so it sees
exactly what the CLI sees without ``--path``. A folder is used only when it is named: a
``--path`` folder, the shipped banks, or a bank folder given in place of a name.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from quizgen.bank.bankfile import BankMeta
from quizgen.bank.repository import BankRec, Repository, StoredItem
from quizgen.bank.service import OPERATOR, Principal, item_of, qualified_name, resolve_bank
from quizgen.domain.items import Item
from quizgen.errors import BankError, NotFoundError

Origin = Literal["path", "database", "shipped"]
_ITEMS_FILE_SUFFIXES = (".yaml", ".yml", ".json")
ORIGINS: tuple[Origin, ...] = ("path", "database", "shipped")


@dataclass(frozen=True)
class BankEntry:
    """A bank as listed: where it lives, and which same-named banks it hides."""

    name: str
    title: str
    origin: Origin
    folder: Path | None = None
    record: BankRec | None = None
    shadows: tuple[Origin, ...] = ()


@dataclass
class OpenedBank:
    """A bank's items, with the folder its assets live in (file banks) or the stored rows
    (database banks, whose versions papers and exports pin)."""

    name: str
    title: str
    origin: Origin
    items: list[Item]
    folder: Path | None = None
    stored: list[StoredItem] = field(default_factory=list)

    def version_ids(self) -> dict[str, int]:
        return {s.item_id: s.version_id for s in self.stored}


class BankCatalog:
    """The banks visible to ``principal``: ``paths`` folders, then ``repo``, then shipped."""

    def __init__(self, repo: Repository | None, *, paths: Iterable[str | Path] = (),
                 shipped: bool = True, principal: Principal = OPERATOR,
                 folder_names: bool = False) -> None:
        """``folder_names``: a name that is the path of a bank folder opens that folder
        (the CLI's ``--bank DIR``; never for names that come over the network)."""
        from quizgen.bank.files import discover_banks, shipped_banks

        self.repo = repo
        self.principal = principal
        self.folder_names = folder_names
        self.roots = [Path(p) for p in paths]
        found = {r: discover_banks(r) for r in self.roots}
        self.path_folders: list[Path] = [b for r in self.roots for b in found[r]]
        self.empty_roots = [r for r in self.roots if not found[r]]
        self.shipped_folders: list[Path] = shipped_banks() if shipped else []

    # ------------------------------------------------------------ listing

    def entries(self) -> tuple[list[BankEntry], list[tuple[Path, BankError]]]:
        """Every visible bank once (the winner of its name), in look-up order; and the
        folders whose ``bank.yaml`` does not load."""
        found: list[BankEntry] = []
        broken: list[tuple[Path, BankError]] = []
        for origin, folder in self._folders():
            try:
                meta = _meta(folder)
            except BankError as exc:
                broken.append((folder, exc))
                continue
            found.append(BankEntry(meta.name, meta.title, origin, folder=folder))
        if self.repo is not None:
            for name, rec in self._database_names():
                found.append(BankEntry(name, rec.title, "database", record=rec))
        rank = {o: i for i, o in enumerate(ORIGINS)}
        found.sort(key=lambda e: rank[e.origin])  # stable: folder order kept within a place
        winners: dict[str, BankEntry] = {}
        for entry in found:
            first = winners.get(entry.name)
            if first is None:
                winners[entry.name] = entry
            elif entry.origin not in first.shadows and entry.origin != first.origin:
                winners[entry.name] = BankEntry(
                    first.name, first.title, first.origin, first.folder, first.record,
                    (*first.shadows, entry.origin))
        return list(winners.values()), broken

    def _database_names(self) -> list[tuple[str, BankRec]]:
        """Each visible database bank with the name that opens it: the bare name where it
        resolves to that bank, else ``OWNER/NAME``."""
        assert self.repo is not None
        recs = self.repo.list_banks(self.principal.reader)
        count: dict[str, int] = {}
        for rec in recs:
            count[rec.name] = count.get(rec.name, 0) + 1
        out: list[tuple[str, BankRec]] = []
        for rec in recs:
            name = rec.name
            if count[name] > 1:
                try:
                    bare = resolve_bank(self.repo, self.principal, name).id == rec.id
                except BankError:  # ambiguous: every one needs its owner
                    bare = False
                if not bare:
                    name = qualified_name(self.repo, rec)
            out.append((name, rec))
        return out

    def names(self) -> list[str]:
        return sorted(e.name for e in self.entries()[0])

    # ------------------------------------------------------------ opening

    def find(self, name: str) -> BankEntry:
        """The entry called ``name`` (a bank folder's path also names that folder)."""
        p = Path(name)
        if self.folder_names and (
                (p / "bank.yaml").is_file() or (p.is_file() and p.name == "bank.yaml")):
            folder = p.parent if p.is_file() else p
            meta = _meta(folder)
            return BankEntry(meta.name, meta.title, "path", folder=folder)
        if self.folder_names and p.is_file() and p.suffix.lower() in _ITEMS_FILE_SUFFIXES:
            return BankEntry(p.stem, p.stem, "path", folder=p)  # a lone items file
        for folder in self.path_folders:
            if _folder_is(folder, name):
                return BankEntry(name, _meta(folder).title, "path", folder=folder)
        if self.repo is not None:
            try:  # an ambiguous name is an error listing the candidates, not a miss
                rec = resolve_bank(self.repo, self.principal, name)
            except NotFoundError:
                rec = None
            if rec is not None:
                return BankEntry(name, rec.title, "database", record=rec)
        for folder in self.shipped_folders:
            if _folder_is(folder, name):
                return BankEntry(name, _meta(folder).title, "shipped", folder=folder)
        known = ", ".join(self.names()) or "none"
        raise NotFoundError(f"no bank named {name!r} (known banks: {known})")

    def open(self, name: str) -> OpenedBank:
        """The items of bank ``name`` (see the module docstring for which bank wins)."""
        from quizgen.bank.files import load_bank

        entry = self.find(name)
        if entry.record is not None:
            assert self.repo is not None
            stored = self.repo.bank_items(entry.record.id)
            return OpenedBank(entry.name, entry.title, "database",
                              [item_of(s) for s in stored], stored=stored)
        assert entry.folder is not None
        if entry.folder.is_file():  # a lone items file, e.g. written by `quizgen import -o`
            from quizgen.bank.files import load_items_text

            items = load_items_text(entry.folder.read_bytes(), file=str(entry.folder))
            return OpenedBank(entry.name, entry.title, entry.origin, items,
                              folder=entry.folder.parent)
        bank = load_bank(entry.folder)
        return OpenedBank(bank.name, bank.meta.title, entry.origin, list(bank.items),
                          folder=bank.path or entry.folder)

    def open_many(self, names: Iterable[str]) -> dict[str, OpenedBank]:
        """Each distinct name opened once, in first-use order (a paper spec's sections)."""
        out: dict[str, OpenedBank] = {}
        for n in names:
            if n not in out:
                out[n] = self.open(n)
        return out

    def _folders(self) -> list[tuple[Origin, Path]]:
        seen: set[Path] = set()
        out: list[tuple[Origin, Path]] = []
        places: tuple[tuple[Origin, list[Path]], ...] = (
            ("path", self.path_folders), ("shipped", self.shipped_folders))
        for origin, folders in places:
            for f in folders:
                key = f.resolve()
                if key not in seen:
                    seen.add(key)
                    out.append((origin, f))
        return out


def _meta(folder: Path) -> BankMeta:
    from quizgen.bank.files import load_meta

    return load_meta(folder)


def _folder_is(folder: Path, name: str) -> bool:
    try:
        meta_name = _meta(folder).name
    except BankError:
        meta_name = ""
    return name in (meta_name, folder.name)


def cli_repository() -> Repository | None:
    """The database the server uses, for the CLI: ``QUIZGEN_DATABASE_URL`` if set, else the
    SQLite file in the data dir if it exists (a command that only reads creates no database).
    """
    from quizgen.bank.service import default_repository
    from quizgen.settings import get_settings

    settings = get_settings()
    if not settings.database_url and not settings.sqlite_path().is_file():
        return None
    return default_repository()


def cli_catalog(paths: Sequence[str | Path] | None = None) -> BankCatalog:
    """The CLI's view: ``--path`` folders, the server's database, the shipped banks."""
    return BankCatalog(cli_repository(), paths=paths or (), folder_names=True)
