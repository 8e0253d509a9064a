"""Bank storage adapters. File banks (YAML folders) are here; SQL and memory stores sit beside.

Kept light on purpose: importing :mod:`quizgen.bank` pulls in no SQLAlchemy.
"""

from quizgen.bank.bankfile import (
    BANK_SCHEMA,
    ITEMS_SCHEMA,
    BankMeta,
    ItemDefaults,
    ItemsFile,
    SourceDocument,
    bank_json_schema,
    item_json_schema,
)
from quizgen.bank.files import (
    Bank,
    discover_banks,
    dump_bank,
    find_bank,
    item_to_file_dict,
    items_file_text,
    load_bank,
    load_items_text,
    load_meta,
    shipped_banks,
    validate_bank,
    write_items_file,
)
from quizgen.bank.yaml_safe import YamlDoc, dump_yaml, load_yaml

__all__ = [
    "BANK_SCHEMA",
    "ITEMS_SCHEMA",
    "Bank",
    "BankMeta",
    "ItemDefaults",
    "ItemsFile",
    "SourceDocument",
    "YamlDoc",
    "bank_json_schema",
    "discover_banks",
    "dump_bank",
    "dump_yaml",
    "find_bank",
    "item_json_schema",
    "item_to_file_dict",
    "items_file_text",
    "load_bank",
    "load_items_text",
    "load_meta",
    "load_yaml",
    "shipped_banks",
    "validate_bank",
    "write_items_file",
]
