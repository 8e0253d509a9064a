"""``bank validate`` on a lone items file, every problem of an item at once, and paper-spec
syntax errors as ``FILE:LINE: message``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.domain.items import parse_item
from quizgen.errors import ParseError, ValidationError
from quizgen.papers.spec import load_spec

runner = CliRunner()

ITEMS = """\
schema: quizgen-items/1
items:
  - id: good
    type: true_false
    stem: The Lagrangian is T - V.
    answer: {value: true}
  - id: bad-1
    type: single_choice
    stem: "   "
    options:
      - {text: a, correct: true}
      - {text: b, correct: true}
      - {text: b}
  - id: bad-2
    type: multiple_choice
    stem: Pick.
    options:
      - {text: x, correct: true, fraction: 30}
      - {text: y, correct: true, fraction: 30}
      - {text: z, fraction: 10}
"""


def test_validate_accepts_a_lone_items_file(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(ITEMS.split("  - id: bad-1")[0], encoding="utf-8")
    res = runner.invoke(app, ["bank", "validate", str(good)])
    assert res.exit_code == 0, res.output
    assert "ok" in res.stdout and "1 items" in res.stdout


def test_validate_reports_every_problem_of_every_item(tmp_path: Path) -> None:
    f = tmp_path / "items.yaml"
    f.write_text(ITEMS, encoding="utf-8")
    res = runner.invoke(app, ["bank", "validate", str(f), "--json"])
    assert res.exit_code == 1
    (report,) = json.loads(res.stdout)
    got = [(p["line"], p["message"]) for p in report["problems"]]
    text = "\n".join(f"{line}: {m}" for line, m in got)
    # bad-1: the empty stem AND the two correct options AND the duplicate option text
    assert any(line == 9 and "stem must not be empty" in m for line, m in got), text
    assert any(line == 10 and "2 are marked" in m for line, m in got), text
    assert any(line == 10 and "duplicate option text: 'b'" in m for line, m in got), text
    # bad-2: both rule violations of its options
    assert any(line == 17 and "sum to 60 %" in m and "wrong option cannot carry positive"
               in m for line, m in got), text
    assert f"{f.name}:9: item bad-1: stem: stem must not be empty" in res.stderr.replace(
        str(tmp_path) + "/", "")


def test_every_rule_of_an_item_is_reported_by_one_validation() -> None:
    import pydantic

    with pytest.raises(pydantic.ValidationError) as info:
        parse_item({"type": "single_choice", "stem": " ", "options": [
            {"text": "p", "correct": True}, {"text": "p", "correct": True}]})
    messages = " | ".join(str(e["msg"]) for e in info.value.errors())
    assert "stem must not be empty" in messages
    assert "2 are marked" in messages and "duplicate option text" in messages


@pytest.mark.parametrize(("name", "text", "line", "fragment"), [
    ("bad.yaml", "title: x\nsections: [\n  - a: b\n", 3, "YAML syntax error"),
    ("dup.yaml", "title: x\ntitle: y\n", 2, "duplicate key 'title'"),
    ("tag.yaml", "title: !!python/object x\n", 1, "tags are not allowed"),
    ("bad.json", '{"title": "x",\n "sets": }', 2, "JSON syntax error"),
])
def test_paper_spec_syntax_errors_name_file_and_line(tmp_path: Path, name: str, text: str,
                                                     line: int, fragment: str) -> None:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ParseError) as info:
        load_spec(p)
    (problem,) = info.value.problems
    assert (problem.location.file, problem.location.line) == (str(p), line)
    assert fragment in problem.message
    res = runner.invoke(app, ["paper", "build", str(p), "--out", str(tmp_path / "o")])
    assert res.exit_code != 0
    assert f"{p}:{line}: " in res.stderr and "Traceback" not in res.stderr


def test_paper_spec_field_errors_carry_the_line(tmp_path: Path) -> None:
    p = tmp_path / "spec.yaml"
    p.write_text("title: x\nsets: 2\nsections:\n  - bank: classical-mechanics\n"
                 "    count: many\n", encoding="utf-8")
    with pytest.raises(ValidationError) as info:
        load_spec(p)
    assert [(q.location.line, q.message.split(":")[0]) for q in info.value.problems] == [
        (5, "sections.0.count")]
