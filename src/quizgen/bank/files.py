"""Banks stored as folders of YAML files (see :mod:`quizgen.bank.bankfile` for the layout).

Loading never stops at the first mistake: every file is read, every item validated, and all
problems are raised together as one :class:`~quizgen.errors.BankError` whose ``problems``
say ``FILE:LINE: message``, so an author fixes a bank in one pass.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pydantic

from quizgen.bank.bankfile import (
    BANK_SCHEMA,
    ITEMS_SCHEMA,
    BankMeta,
    ItemsFileHeader,
    apply_defaults,
)
from quizgen.bank.yaml_safe import YamlDoc, dump_yaml, load_yaml
from quizgen.domain.items import Item, item_to_json_dict, parse_item
from quizgen.domain.ops import ensure_id
from quizgen.errors import (
    BankError,
    LimitExceeded,
    Location,
    NotFoundError,
    ParseError,
    Problem,
)
from quizgen.paths import shipped_banks_dir

BANK_FILE = "bank.yaml"
ITEMS_DIR = "items"
MAX_ITEM_FILES = 1000

# Keys first in a dumped item, in this order; the rest follow the model's field order.
_LEAD_KEYS = ("id", "type", "stem", "options", "answer")


@dataclass(frozen=True)
class Bank:
    """A loaded bank: metadata, items in file order, and where each item was defined."""

    meta: BankMeta
    items: list[Item] = field(default_factory=list)
    path: Path | None = None
    item_files: dict[str, tuple[str, int]] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.meta.name

    def get(self, item_id: str) -> Item:
        for item in self.items:
            if item.id == item_id:
                return item
        raise NotFoundError(f"bank {self.name} has no item {item_id!r}")


# ---------------------------------------------------------------- errors → problems


def _field_path(loc: Sequence[Any]) -> str:
    return ".".join(str(p) for p in loc) if loc else ""


def _error_message(err: Any, shown_loc: Sequence[Any]) -> str:
    kind = err.get("type", "")
    msg = str(err.get("msg", "invalid value"))
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    path = _field_path(shown_loc)
    if kind == "extra_forbidden":
        name = shown_loc[-1] if shown_loc else "?"
        parent = _field_path(shown_loc[:-1])
        return f"unknown field {name!r}" + (f" in {parent}" if parent else "")
    if kind == "missing":
        return f"missing required field {path!r}"
    if kind == "union_tag_not_found":
        return (
            "item needs a 'type' (single_choice, multiple_choice, true_false, numeric, "
            "short_answer, matching or essay)"
        )
    if kind == "literal_error" and path == "schema":
        expected = (err.get("ctx") or {}).get("expected", "")
        return f"schema must be {expected} (found {err.get('input')!r})"
    return f"{path}: {msg}" if path else msg


def validation_problems(
    exc: pydantic.ValidationError,
    doc: YamlDoc,
    base: tuple[str | int, ...] = (),
    *,
    label: str = "",
    strip_tag: str | None = None,
) -> list[Problem]:
    """Map pydantic errors to problems at the line of the offending key (or its parent)."""
    out: list[Problem] = []
    for err in exc.errors():
        loc = list(err.get("loc", ()))
        if strip_tag is not None and loc and loc[0] == strip_tag:
            loc = loc[1:]
        line = doc.line_of((*base, *loc))
        msg = _error_message(err, loc)
        out.append(Problem(f"{label}{msg}", Location(doc.file, line)))
    return out


def _problem_of(exc: ParseError | LimitExceeded, file: str) -> list[Problem]:
    if isinstance(exc, ParseError):
        return [Problem(exc.message, Location(exc.file or file, exc.line))]
    if exc.problems:
        return list(exc.problems)
    return [Problem(exc.message, Location(file))]


# ---------------------------------------------------------------- loading


def _display(path: Path) -> str:
    """A path as shown in messages: relative to the working directory when inside it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _read_doc(path: Path, problems: list[Problem]) -> YamlDoc | None:
    shown = _display(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        problems.append(Problem(f"cannot read: {exc.strerror or exc}", Location(shown)))
        return None
    try:
        return load_yaml(raw, file=shown)
    except (ParseError, LimitExceeded) as exc:
        problems.extend(_problem_of(exc, shown))
        return None


def _bank_dir(path: str | Path) -> Path:
    p = Path(path)
    if p.is_file() and p.name == BANK_FILE:
        return p.parent
    return p


def load_meta(path: str | Path) -> BankMeta:
    """Only ``bank.yaml`` of the bank at ``path`` (cheap: for listings and look-ups)."""
    root = _bank_dir(path)
    problems: list[Problem] = []
    meta = _load_meta(root, problems)
    if meta is None:
        raise BankError(f"bank at {_display(root)} has {len(problems)} errors", problems=problems)
    return meta


def _load_meta(root: Path, problems: list[Problem]) -> BankMeta | None:
    meta_path = root / BANK_FILE
    if not meta_path.is_file():
        problems.append(Problem(f"not a bank: no {BANK_FILE} here", Location(_display(root))))
        return None
    doc = _read_doc(meta_path, problems)
    if doc is None:
        return None
    if not isinstance(doc.data, dict):
        problems.append(
            Problem(
                f"{BANK_FILE} must be a mapping (schema: {BANK_SCHEMA}, name, title, …)",
                Location(doc.file, doc.line_of(())),
            )
        )
        return None
    try:
        return BankMeta.model_validate(doc.data)
    except pydantic.ValidationError as exc:
        problems.extend(validation_problems(exc, doc))
        return None


def item_file_paths(root: Path) -> list[Path]:
    """The bank's item files in load order (sorted by name)."""
    items_dir = root / ITEMS_DIR
    if not items_dir.is_dir():
        return []
    paths = sorted(p for p in items_dir.iterdir() if p.is_file() and p.suffix in (".yaml", ".yml"))
    if len(paths) > MAX_ITEM_FILES:
        raise LimitExceeded(f"more than {MAX_ITEM_FILES} item files in {_display(items_dir)}")
    return paths


def _load_items_file(path: Path, problems: list[Problem]) -> list[tuple[Item, int]]:
    doc = _read_doc(path, problems)
    return [] if doc is None else items_from_doc(doc, problems)


def items_from_doc(doc: YamlDoc, problems: list[Problem]) -> list[tuple[Item, int]]:
    """Validated items (with ids) of an items-file document and their lines; problems appended."""
    if not isinstance(doc.data, dict):
        problems.append(
            Problem(
                f"an items file must be a mapping (schema: {ITEMS_SCHEMA}, items: […])",
                Location(doc.file, doc.line_of(())),
            )
        )
        return []
    header: ItemsFileHeader | None
    try:
        header = ItemsFileHeader.model_validate(doc.data)
    except pydantic.ValidationError as exc:
        problems.extend(validation_problems(exc, doc))
        header = None  # item errors are still worth reporting when the header is wrong
    raw_items = doc.data.get("items")
    if not isinstance(raw_items, list):
        return []
    defaults: dict[str, Any] = {}
    if header is not None and header.defaults is not None:
        defaults = header.defaults.model_dump(mode="json", exclude_none=True)
    out: list[tuple[Item, int]] = []
    for i, raw in enumerate(raw_items):
        base = ("items", i)
        line = doc.line_of(base)
        if not isinstance(raw, dict):
            problems.append(
                Problem(
                    f"item {i + 1}: expected a mapping of item fields", Location(doc.file, line)
                )
            )
            continue
        label = f"item {raw.get('id') or i + 1}: "
        try:
            item = parse_item(apply_defaults(raw, defaults))
        except pydantic.ValidationError as exc:
            tag = raw.get("type") if isinstance(raw.get("type"), str) else None
            problems.extend(validation_problems(exc, doc, base, label=label, strip_tag=tag))
            continue
        out.append((ensure_id(item), line))
    return out


def load_bank(path: str | Path) -> Bank:
    """Load and validate the bank folder at ``path`` (or its ``bank.yaml``); all errors at once."""
    root = _bank_dir(path)
    if not root.is_dir():
        raise NotFoundError(f"no bank folder at {_display(root)}")
    problems: list[Problem] = []
    meta = _load_meta(root, problems)
    items: list[Item] = []
    where: dict[str, tuple[str, int]] = {}
    for file in item_file_paths(root):
        shown = _display(file)
        for item, line in _load_items_file(file, problems):
            if item.id in where:
                first_file, first_line = where[item.id]
                problems.append(
                    Problem(
                        f"duplicate id {item.id!r} (also at {first_file}:{first_line})",
                        Location(shown, line),
                    )
                )
                problems.append(
                    Problem(
                        f"duplicate id {item.id!r} (also at {shown}:{line})",
                        Location(first_file, first_line),
                    )
                )
                continue
            where[item.id] = (shown, line)
            items.append(item)
    if problems or meta is None:
        name = meta.name if meta is not None else _display(root)
        problems.sort(key=lambda p: (p.location.file, p.location.line))
        n = len(problems)
        raise BankError(f"bank {name} has {n} error{'s' if n != 1 else ''}", problems=problems)
    return Bank(meta=meta, items=items, path=root, item_files=where)


def validate_bank(path: str | Path) -> tuple[Bank | None, list[Problem]]:
    """Like :func:`load_bank` but returns the problems instead of raising; a bank that loads
    is also checked for what loading allows but papers get wrong (:mod:`quizgen.bank.lint`)."""
    from quizgen.bank.lint import lint_items_file

    try:
        bank = load_bank(path)
    except BankError as exc:
        return None, exc.problems or [Problem(exc.message, Location(_display(Path(path))))]
    problems: list[Problem] = []
    for file in item_file_paths(_bank_dir(path)):
        problems.extend(lint_items_file(file, _display(file)))
    return bank, problems


def validate_items_file(path: str | Path) -> tuple[list[Item], list[Problem]]:
    """A lone items file (``schema: quizgen-items/1``) checked as a bank would check it:
    its items and every problem (syntax, each item's every error, duplicate ids)."""
    file = Path(path)
    problems: list[Problem] = []
    shown = _display(file)
    items: list[Item] = []
    where: dict[str, int] = {}
    for item, line in _load_items_file(file, problems):
        if item.id in where:
            problems.append(Problem(f"duplicate id {item.id!r} (also at {shown}:{where[item.id]})",
                                    Location(shown, line)))
            continue
        where[item.id] = line
        items.append(item)
    problems.sort(key=lambda p: (p.location.file, p.location.line))
    return items, problems


# ---------------------------------------------------------------- discovery


def discover_banks(root: str | Path) -> list[Path]:
    """Bank folders at ``root`` itself or directly below it, sorted by folder name."""
    base = Path(root)
    if (base / BANK_FILE).is_file():
        return [base]
    if not base.is_dir():
        return []
    return sorted(p for p in base.iterdir() if p.is_dir() and (p / BANK_FILE).is_file())


def shipped_banks() -> list[Path]:
    """The banks shipped with quizgen (in the wheel or the checkout)."""
    return discover_banks(shipped_banks_dir())


def find_bank(name: str | Path, roots: Iterable[str | Path] = ()) -> Path:
    """The folder of the bank called ``name`` (or at path ``name``) among ``roots`` + shipped."""
    p = Path(name)
    if (p / BANK_FILE).is_file() or (p.is_file() and p.name == BANK_FILE):
        return _bank_dir(p)
    candidates = [b for r in roots for b in discover_banks(r)] + shipped_banks()
    names: list[str] = []
    for folder in candidates:
        try:
            meta_name = load_meta(folder).name
        except BankError:
            meta_name = ""
        if str(name) in (meta_name, folder.name):
            return folder
        names.append(meta_name or folder.name)
    known = ", ".join(sorted(set(names))) or "none"
    raise NotFoundError(f"no bank named {str(name)!r} (known banks: {known})")


# ---------------------------------------------------------------- writing


def item_to_file_dict(item: Item) -> dict[str, Any]:
    """An item as written in a bank file: defaults left out, the defining keys first."""
    data = item_to_json_dict(item)
    ordered = {k: data[k] for k in _LEAD_KEYS if k in data}
    ordered.update((k, v) for k, v in data.items() if k not in ordered)
    return ordered


def items_file_text(items: Iterable[Item], *, comment: str = "") -> str:
    """The YAML text of an items file holding ``items``."""
    body = {"schema": ITEMS_SCHEMA, "items": [item_to_file_dict(i) for i in items]}
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    return head + dump_yaml(body)


def meta_file_text(meta: BankMeta) -> str:
    data = meta.model_dump(mode="json", by_alias=True)
    return dump_yaml(data)


def dump_bank(bank: Bank, directory: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``bank`` as a bank folder (bank.yaml + items/*.yaml, grouped as loaded).

    Items keep the file they came from (by file name); items without one go to
    ``items/items.yaml``. Item files already in the folder that would not be rewritten
    are an error unless ``overwrite`` (then they are removed), so a dump never leaves
    stale items behind that a later load would pick up.
    """
    root = Path(directory)
    items_dir = root / ITEMS_DIR
    groups: dict[str, list[Item]] = {}
    for item in bank.items:
        origin = bank.item_files.get(item.id)
        fname = Path(origin[0]).name if origin else "items.yaml"
        groups.setdefault(fname, []).append(item)
    stale = [p for p in item_file_paths(root) if p.name not in groups] if root.is_dir() else []
    if stale and not overwrite:
        raise BankError(
            f"{_display(items_dir)} holds other item files: "
            + ", ".join(p.name for p in stale)
            + " (pass overwrite=True to replace them)"
        )
    items_dir.mkdir(parents=True, exist_ok=True)
    for p in stale:
        p.unlink()
    (root / BANK_FILE).write_text(meta_file_text(bank.meta), encoding="utf-8")
    for fname, items in groups.items():
        (items_dir / fname).write_text(items_file_text(items), encoding="utf-8")
    return root


def write_items_file(path: str | Path, items: Iterable[Item], *, comment: str = "") -> Path:
    p = Path(path)
    p.write_text(items_file_text(items, comment=comment), encoding="utf-8")
    return p


def load_items_text(text: str | bytes, *, file: str = "<items>") -> list[Item]:
    """Items of one items file given as text (e.g. importer output); raises BankError."""
    problems: list[Problem] = []
    try:
        doc = load_yaml(text, file=file)
    except (ParseError, LimitExceeded) as exc:
        raise BankError(f"{file}: cannot read", problems=_problem_of(exc, file)) from None
    items = [item for item, _ in items_from_doc(doc, problems)]
    if problems:
        raise BankError(f"{file} has {len(problems)} errors", problems=problems)
    return items
