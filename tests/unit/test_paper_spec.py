"""Paper spec: validation, loading from YAML/JSON, JSON Schema, shipped examples."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from tests.golden.papers.paper_fixtures import small_spec_data
from tests.support import REPO
from typer.testing import CliRunner

from quizgen.errors import ParseError, ValidationError
from quizgen.papers.spec import (
    PaperSpec,
    example_spec,
    load_spec,
    paper_json_schema,
    parse_spec,
)

PAPERS = REPO / "banks" / "classical-mechanics" / "papers"


def _problems(data: dict[str, Any]) -> str:
    with pytest.raises(ValidationError) as info:
        parse_spec(data, source="spec.yaml")
    return str(info.value)


def test_small_spec_is_valid_and_letters_sets() -> None:
    spec = parse_spec(small_spec_data(sets=4))
    assert spec.set_letters == ["A", "B", "C", "D"]
    assert spec.vary == "order"
    assert spec.question_count == 12 + 2


@pytest.mark.parametrize("sets", [0, 27])
def test_set_count_is_bounded(sets: int) -> None:
    assert "sets" in _problems(small_spec_data(sets=sets))


def test_26_sets_allowed() -> None:
    assert parse_spec(small_spec_data(sets=26)).set_letters[-1] == "Z"


def test_section_needs_exactly_one_source() -> None:
    both = small_spec_data(sections=[{"bank": "b", "generator": "g", "count": 1}])
    assert "either from a 'bank' or from a 'generator'" in _problems(both)
    neither = small_spec_data(sections=[{"count": 1}])
    assert "either" in _problems(neither)


def test_generator_section_rejects_bank_filters() -> None:
    bad = small_spec_data(sections=[{"generator": "g", "topic": "x", "count": 1}])
    assert "cannot be used with 'generator'" in _problems(bad)


def test_negative_marking_needs_one_rule() -> None:
    assert "exactly one" in _problems(small_spec_data(negative_marking={}))
    assert "exactly one" in _problems(
        small_spec_data(negative_marking={"fraction": 0.25, "marks": 1})
    )
    spec = parse_spec(small_spec_data(negative_marking={"marks": 0.5}))
    assert spec.negative_marking is not None and spec.negative_marking.penalty(4) == 0.5
    spec = parse_spec(small_spec_data(negative_marking={"fraction": 0.25}))
    assert spec.negative_marking is not None and spec.negative_marking.penalty(2) == 0.5


def test_unknown_fields_and_bad_values_are_reported_with_their_path() -> None:
    msg = _problems(small_spec_data(colour="red"))
    assert "spec.yaml" in msg and "colour" in msg
    msg = _problems(small_spec_data(vary="sometimes"))
    assert "vary" in msg
    msg = _problems(small_spec_data(sections=[{"bank": "b", "count": 0}]))
    assert "sections.0.count" in msg
    msg = _problems(small_spec_data(sections=[{"bank": "b", "count": 2, "ids": ["x"]}]))
    assert "'ids' lists 1 items but count is 2" in msg
    msg = _problems(small_spec_data(sections=[{"bank": "b", "count": 1, "difficulty": [7]}]))
    assert "difficulty" in msg


def test_load_yaml_and_json(tmp_path: Path) -> None:
    import yaml

    data = small_spec_data()
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    (tmp_path / "p.json").write_text(json.dumps(data), encoding="utf-8")
    assert load_spec(tmp_path / "p.yaml") == load_spec(tmp_path / "p.json") == parse_spec(data)


def test_load_errors_are_parse_errors(tmp_path: Path) -> None:
    with pytest.raises(ParseError, match="cannot read"):
        load_spec(tmp_path / "missing.yaml")
    (tmp_path / "bad.yaml").write_text("title: [unclosed\n", encoding="utf-8")
    with pytest.raises(ParseError) as info:
        load_spec(tmp_path / "bad.yaml")
    assert info.value.line >= 1
    (tmp_path / "bad.json").write_text("{", encoding="utf-8")
    with pytest.raises(ParseError):
        load_spec(tmp_path / "bad.json")


def test_json_schema_describes_the_model() -> None:
    schema = paper_json_schema()
    assert schema["$schema"].endswith("2020-12/schema")
    props = schema["properties"]
    for key in ("title", "sets", "seed", "vary", "negative_marking", "sections"):
        assert key in props
    assert props["sets"]["maximum"] == 26 and props["sets"]["minimum"] == 1
    section = schema["$defs"]["Section"]["properties"]
    for key in ("bank", "topic", "tags", "difficulty", "bloom", "types", "generator", "count",
                "marks", "form"):
        assert key in section


def test_schema_cli_prints_the_paper_schema() -> None:
    from quizgen.cli import app

    result = CliRunner().invoke(app, ["schema", "paper"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["properties"]["sets"]["maximum"] == 26


def test_example_spec_roundtrips_through_cli_yaml() -> None:
    import yaml

    from quizgen.cli import app

    result = CliRunner().invoke(app, ["paper", "example"])
    assert result.exit_code == 0, result.output
    assert parse_spec(yaml.safe_load(result.stdout)) == example_spec()
    assert all(s.bank == "classical-mechanics" for s in example_spec().sections)


def test_shipped_example_specs_are_valid() -> None:
    specs = {p.name: load_spec(p) for p in sorted(PAPERS.glob("*.yaml"))}
    assert len(specs) >= 2
    counts = sorted(s.question_count for s in specs.values())
    assert 20 in counts and 30 in counts
    mixed = next(s for s in specs.values() if s.question_count == 30)
    assert mixed.sets == 4
    assert any(sec.generator for sec in mixed.sections)
    assert any(sec.bank for sec in mixed.sections)
    static = next(s for s in specs.values() if s.question_count == 20)
    assert all(sec.bank for sec in static.sections)


def test_section_groups_join_untitled_sections() -> None:
    spec = PaperSpec.model_validate(small_spec_data(sections=[
        {"title": "A", "bank": "b", "count": 1},
        {"bank": "b", "count": 1},
        {"title": "B", "generator": "g", "count": 1},
        {"generator": "h", "count": 1},
    ]))
    assert spec.section_groups() == [[0, 1], [2, 3]]
    assert spec.group_of(3) == 1
