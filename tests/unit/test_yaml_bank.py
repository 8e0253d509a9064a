"""Safe YAML, bank loading with FILE:LINE problems, discovery, schema and the YAML round trip."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import jsonschema  # type: ignore[import-untyped]
import pytest
from tests.support import REPO

from quizgen.bank import (
    bank_json_schema,
    discover_banks,
    dump_bank,
    dump_yaml,
    find_bank,
    item_json_schema,
    load_bank,
    load_items_text,
    load_yaml,
    shipped_banks,
)
from quizgen.domain import item_to_json_dict
from quizgen.errors import BankError, LimitExceeded, NotFoundError, ParseError

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "banks"
TINY = FIXTURES / "tiny"
BROKEN = FIXTURES / "broken"
SHIPPED_CM = REPO / "banks" / "classical-mechanics"


def billion_laughs(levels: int = 9, fan: int = 9) -> str:
    text = 'a0: &a0 ["lol"]\n'
    for k in range(1, levels):
        refs = ", ".join([f"*a{k - 1}"] * fan)
        text += f"a{k}: &a{k} [{refs}]\n"
    return text


# ---------------------------------------------------------------- safe YAML


def test_yaml_core_schema_keeps_yes_no_as_strings() -> None:
    doc = load_yaml("a: No\nb: yes\nc: true\nd: 0x1f\ne: 1.5\nf: ~\ng: 2024-01-01\nh: '1'\n")
    assert doc.data == {
        "a": "No",
        "b": "yes",
        "c": True,
        "d": 31,
        "e": 1.5,
        "f": None,
        "g": "2024-01-01",
        "h": "1",
    }


@pytest.mark.parametrize(
    "text",
    [
        "x: !!python/object/apply:os.system ['echo hacked']",
        "x: !!python/name:builtins.eval",
        "x: !custom 1",
        "x: !!binary aGVsbG8=",
        "!!map {a: 1}",
    ],
)
def test_yaml_tags_are_refused(text: str) -> None:
    with pytest.raises(ParseError, match="tags are not allowed"):
        load_yaml(text, file="evil.yaml")


def test_alias_bomb_is_stopped_quickly() -> None:
    start = time.perf_counter()
    with pytest.raises(LimitExceeded, match="nodes|aliases"):
        load_yaml(billion_laughs(), file="bomb.yaml")
    assert time.perf_counter() - start < 30  # hang guard


def test_too_many_aliases_is_refused() -> None:
    text = "a: &x 1\nb: [" + ", ".join(["*x"] * 150) + "]\n"
    with pytest.raises(LimitExceeded, match="more than 100 YAML aliases"):
        load_yaml(text)


def test_a_few_aliases_are_fine() -> None:
    assert load_yaml("a: &x [1, 2]\nb: *x\n").data == {"a": [1, 2], "b": [1, 2]}


def test_size_and_depth_limits() -> None:
    with pytest.raises(LimitExceeded, match="larger than"):
        load_yaml("a: " + "x" * 200, max_bytes=100)
    with pytest.raises(LimitExceeded, match="nested deeper"):
        load_yaml("[" * 500 + "]" * 500)


def test_duplicate_keys_and_syntax_errors_have_lines() -> None:
    with pytest.raises(ParseError) as dup:
        load_yaml("a: 1\nb: 2\na: 3\n", file="d.yaml")
    assert dup.value.line == 3 and "duplicate key 'a'" in dup.value.message
    with pytest.raises(ParseError) as bad:
        load_yaml("a: 1\nb: [1, 2\nc: 3\n", file="s.yaml")
    assert bad.value.file == "s.yaml" and bad.value.line >= 2


def test_line_map_points_at_keys_and_entries() -> None:
    doc = load_yaml("items:\n  - id: a\n    stem: x\n  - id: b\n    options:\n      - text: t\n")
    assert doc.line_of(("items", 0)) == 2
    assert doc.line_of(("items", 0, "stem")) == 3
    assert doc.line_of(("items", 1, "options", 0, "text")) == 6
    assert doc.line_of(("items", 1, "options", 0, "no-such-key")) == 6  # nearest ancestor


@pytest.mark.parametrize(
    "value",
    [
        "No",
        "yes",
        "0o17",
        "1e3",
        "~",
        "null",
        "  lead",
        "trail  ",
        "a: b",
        "- x",
        "#c",
        "multi\nline\n",
        "multi\nline no newline",
        "tab\there",
        "unicode ∂L/∂q̇ — ½",
        "",
        "'quoted'",
        '"dq"',
        "@at",
        "!bang",
        "*star",
        "&amp",
        "{brace}",
        "[br]",
        "%pct",
        "`tick`",
        "trailing newline\n\n",
    ],
)
def test_dump_then_load_gives_back_the_same_string(value: str) -> None:
    data = {"s": value, "list": [value], "n": 1.0e-5, "i": 3, "b": False, "none": None}
    assert load_yaml(dump_yaml(data)).data == data


def test_dump_uses_literal_blocks_and_keeps_key_order() -> None:
    text = dump_yaml({"z": 1, "a": "line one\nline two\n"})
    assert text.index("z:") < text.index("a:")
    assert "a: |\n  line one\n  line two\n" in text


# ---------------------------------------------------------------- loading banks


def test_load_tiny_bank_applies_defaults_and_derives_ids() -> None:
    bank = load_bank(TINY)
    assert bank.name == "tiny"
    assert [i.type for i in bank.items] == ["single_choice", "true_false", "numeric"]
    first = bank.items[0]
    assert first.id.startswith("q-")
    assert first.topic == "classical-mechanics/particle/linear-momentum"  # from defaults
    assert first.source is not None and first.source.document == "notes.txt"  # merged
    assert first.source.position == 1
    assert bank.items[2].topic == "classical-mechanics/lagrange/atwood"  # own value kept
    assert bank.items[1].licence == "CC-BY-4.0"
    file, line = bank.item_files["tf-no"]
    assert file.endswith("10-choice.yaml") and line == 23
    assert load_bank(TINY / "bank.yaml").items == bank.items


def test_broken_bank_reports_every_error_with_file_and_line() -> None:
    with pytest.raises(BankError) as info:
        load_bank(BROKEN)
    got = {(Path(p.location.file).name, p.location.line, p.message) for p in info.value.problems}
    assert info.value.message == f"bank broken has {len(got)} errors"
    expected_fragments = [
        ("a.yaml", 6, "exactly one correct option; 2 are marked"),
        ("a.yaml", 11, "duplicate id 'dup' (also at"),
        ("b.yaml", 3, "duplicate id 'dup' (also at"),
        ("a.yaml", 16, "stem must not be empty"),
        ("a.yaml", 17, "unknown field 'colour'"),
        ("a.yaml", 18, "duplicate option text: 'x'"),  # beside the empty stem: every problem
        ("b.yaml", 1, "schema must be 'quizgen-items/1' (found 'quizgen-items/2')"),
        ("b.yaml", 7, "missing required field 'answer'"),
        ("c.yaml", 5, "YAML syntax error"),
    ]
    for fname, line, fragment in expected_fragments:
        hits = [g for g in got if g[0] == fname and fragment in g[2] and (not line or g[1] == line)]
        assert hits, f"missing {fname}:{line}: {fragment} in {sorted(got)}"
    assert len(got) == len(expected_fragments)
    rendered = str(info.value)
    assert "broken/items/a.yaml:17: item 3: unknown field 'colour'" in rendered


def test_bank_with_bad_meta_and_no_items(tmp_path: Path) -> None:
    (tmp_path / "bank.yaml").write_text("schema: quizgen-bank/1\nname: Bad Name\nextra: 1\n")
    with pytest.raises(BankError) as info:
        load_bank(tmp_path)
    messages = [str(p) for p in info.value.problems]
    assert any(":2:" in m and "name" in m for m in messages)
    assert any(":3:" in m and "unknown field 'extra'" in m for m in messages)
    assert any("missing required field 'title'" in m for m in messages)


def test_alias_bomb_in_a_bank_is_a_clear_problem(tmp_path: Path) -> None:
    shutil.copytree(TINY, tmp_path / "b")
    (tmp_path / "b" / "items" / "99-bomb.yaml").write_text(billion_laughs())
    start = time.perf_counter()
    with pytest.raises(BankError) as info:
        load_bank(tmp_path / "b")
    assert time.perf_counter() - start < 30  # a hang guard, not a speed target
    assert any(
        "99-bomb.yaml" in p.location.file and "alias bomb" in p.message for p in info.value.problems
    )


def test_python_tag_in_a_bank_is_refused(tmp_path: Path) -> None:
    shutil.copytree(TINY, tmp_path / "b")
    (tmp_path / "b" / "items" / "50-evil.yaml").write_text(
        "schema: quizgen-items/1\nitems:\n  - !!python/object/apply:os.system ['touch pwned']\n"
    )
    with pytest.raises(BankError) as info:
        load_bank(tmp_path / "b")
    assert [(Path(p.location.file).name, p.location.line) for p in info.value.problems] == [
        ("50-evil.yaml", 3)
    ]
    assert not (Path.cwd() / "pwned").exists()


def test_non_bank_folder_and_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(BankError, match="1 error"):
        load_bank(tmp_path)
    with pytest.raises(NotFoundError):
        load_bank(tmp_path / "nope")


# ---------------------------------------------------------------- discovery


def test_discover_and_find(tmp_path: Path) -> None:
    assert discover_banks(FIXTURES) == [BROKEN, TINY]
    assert discover_banks(TINY) == [TINY]
    assert discover_banks(tmp_path / "none") == []
    assert find_bank("tiny", roots=[FIXTURES]) == TINY
    assert find_bank(str(TINY)) == TINY
    with pytest.raises(NotFoundError, match="known banks: .*tiny"):
        find_bank("no-such-bank", roots=[FIXTURES])


def test_shipped_banks_include_classical_mechanics() -> None:
    names = [p.name for p in shipped_banks()]
    assert "classical-mechanics" in names
    assert find_bank("classical-mechanics") == SHIPPED_CM


# ---------------------------------------------------------------- round trip


@pytest.mark.parametrize("source", [TINY, SHIPPED_CM], ids=["tiny", "classical-mechanics"])
def test_load_dump_load_is_equal(source: Path, tmp_path: Path) -> None:
    bank = load_bank(source)
    out = dump_bank(bank, tmp_path / "copy")
    again = load_bank(out)
    assert again.meta == bank.meta
    assert again.items == bank.items
    assert [Path(f).name for f, _ in again.item_files.values()] == [
        Path(f).name for f, _ in bank.item_files.values()
    ]
    # dumping is deterministic
    out2 = dump_bank(again, tmp_path / "copy2")
    for f in sorted((out / "items").iterdir()):
        assert f.read_text() == (out2 / "items" / f.name).read_text()


def test_dump_refuses_to_leave_stale_item_files(tmp_path: Path) -> None:
    bank = load_bank(TINY)
    target = tmp_path / "t"
    (target / "items").mkdir(parents=True)
    (target / "items" / "old.yaml").write_text("schema: quizgen-items/1\nitems: []\n")
    with pytest.raises(BankError, match="old.yaml"):
        dump_bank(bank, target)
    dump_bank(bank, target, overwrite=True)
    assert not (target / "items" / "old.yaml").exists()
    assert load_bank(target).items == bank.items


def test_load_items_text_reports_lines() -> None:
    text = "schema: quizgen-items/1\nitems:\n  - type: true_false\n    stem: ok\n    answer: {value: true}\n  - type: true_false\n    stem: ''\n    answer: {value: true}\n"
    with pytest.raises(BankError) as info:
        load_items_text(text, file="x.yaml")
    assert [str(p) for p in info.value.problems] == [
        "x.yaml:7: item 2: stem: stem must not be empty"
    ]


# ---------------------------------------------------------------- JSON Schema


def _bank_files(root: Path) -> list[Path]:
    return [root / "bank.yaml", *sorted((root / "items").glob("*.yaml"))]


@pytest.mark.parametrize("root", [TINY, SHIPPED_CM], ids=["tiny", "classical-mechanics"])
def test_bank_files_validate_against_the_published_schema(root: Path) -> None:
    schema = bank_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for f in _bank_files(root):
        data = load_yaml(f.read_bytes(), file=str(f)).data
        errors = sorted(validator.iter_errors(data), key=str)
        assert not errors, f"{f}: {errors[0].message}"


def test_schema_rejects_what_the_loader_rejects() -> None:
    validator = jsonschema.Draft202012Validator(bank_json_schema())
    assert not validator.is_valid({"schema": "quizgen-items/2", "items": []})
    assert not validator.is_valid({"schema": "quizgen-bank/1", "name": "x", "title": "t", "x": 1})
    bad_item = {
        "schema": "quizgen-items/1",
        "items": [{"type": "single_choice", "stem": "s", "options": [{"text": "a"}], "colour": 1}],
    }
    assert not validator.is_valid(bad_item)


def test_item_schema_accepts_exported_items() -> None:
    schema = item_json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for item in load_bank(TINY).items:
        data = json.loads(json.dumps(item_to_json_dict(item)))
        assert validator.is_valid(data), item.id


# ---------------------------------------------------------------- libyaml


def test_libyaml_parser_and_emitter_are_used_where_pyyaml_has_them() -> None:
    import yaml

    from quizgen.bank import yaml_safe

    if not yaml.__with_libyaml__:
        pytest.skip("PyYAML built without libyaml")
    assert yaml_safe._Loader.__name__ == "_CLoader"
    assert issubclass(yaml_safe._Dumper, yaml.CSafeDumper)


def test_c_and_python_loaders_give_the_same_data_lines_and_limits() -> None:
    import yaml

    from quizgen.bank import yaml_safe
    from quizgen.paths import shipped_banks_dir

    if not yaml.__with_libyaml__:
        pytest.skip("PyYAML built without libyaml")
    texts = [p.read_text() for p in sorted(shipped_banks_dir().rglob("*.yaml"))]
    texts += ["a: &x [1, 2]\nb: *x\n", "- !!python/object x\n", "k: No\nk2: 0x1f\n"]
    saved = yaml_safe._Loader
    try:
        for text in texts:
            outcomes = []
            for loader in (yaml_safe._PyLoader, yaml_safe._CLoader):
                yaml_safe._Loader = loader
                try:
                    doc = load_yaml(text, max_aliases=0 if "&x" in text else 100)
                    outcomes.append(("ok", doc.data, doc.lines))
                except (ParseError, LimitExceeded) as exc:
                    outcomes.append((type(exc).__name__, getattr(exc, "line", None), None))
            assert outcomes[0] == outcomes[1], text[:60]
    finally:
        yaml_safe._Loader = saved
