"""GIFT export: escaping, and the output parsed by the reference grammar (npm ``gift-pegjs``)
with the parsed structure compared against the source items."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
from tests.fixtures.export_items import (
    ALL_ITEMS,
    SC_BASIC,
    SC_LETTER_REFS,
    check_golden,
    export_bytes,
)
from tests.support import REPO, require

from quizgen import markup
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exporters.gift import gift_escape

NODE_DIR = Path(os.environ.get("QUIZGEN_NODE_DIR", str(REPO / ".ci" / "node")))
_SCRIPT = """
const path = require('path');
const { parse } = require(path.join(process.argv[2], 'node_modules', 'gift-pegjs'));
let data = '';
process.stdin.setEncoding('utf8');
process.stdin.on('data', c => data += c);
process.stdin.on('end', () => {
  try { process.stdout.write(JSON.stringify(parse(data))); }
  catch (e) { process.stdout.write(JSON.stringify({error: String(e.message), location: e.location || null})); }
});
"""


def gift_parse(text: str, tmp_path: Path) -> Any:
    """Parse GIFT with gift-pegjs (skips, or fails in CI, when node or the package is missing)."""
    node = shutil.which("node")
    require(node is not None, "node is not installed")
    require((NODE_DIR / "node_modules" / "gift-pegjs").is_dir(),
            f"gift-pegjs not installed in {NODE_DIR} (npm install --prefix {NODE_DIR} gift-pegjs)")
    script = tmp_path / "parse_gift.js"
    script.write_text(_SCRIPT, encoding="utf-8")
    proc = subprocess.run([str(node), str(script), str(NODE_DIR)], input=text.encode("utf-8"),
                          capture_output=True, timeout=60, check=True)
    return json.loads(proc.stdout)


def test_escape_every_control_character() -> None:
    assert gift_escape("a~b=c#d{e}f:g\\h") == "a\\~b\\=c\\#d\\{e\\}f\\:g\\\\h"
    assert gift_escape("line1\nline2") == "line1&\\#10;line2"


def test_latex_braces_are_escaped() -> None:
    data, _ = export_bytes("gift", [SC_BASIC])
    text = data.decode()
    assert "\\\\sqrt\\{k/m\\}" in text
    body = text.split("::fx-sc-basic::", 1)[1]
    # every unescaped brace is a question delimiter: exactly one open and one close
    unescaped = body.replace("\\\\", "").replace("\\{", "").replace("\\}", "")
    assert unescaped.count("{") == 1 and unescaped.count("}") == 1


def test_letter_references_rewritten_to_option_text() -> None:
    data, report = export_bytes("gift", [SC_LETTER_REFS])
    assert "Both “linear momentum” and “kinetic energy”" in data.decode()
    assert any(w.feature == "shuffle" for w in report.warnings)  # type: ignore[attr-defined]


def _html(text: str, inline: bool = False) -> str:
    return markup.to_html(text, inline=inline)


def _expected_type(item: Item) -> str:
    return {"single_choice": "MC", "multiple_choice": "MC", "true_false": "TF",
            "numeric": "Numerical", "short_answer": "Short", "matching": "Matching",
            "essay": "Essay"}[item.type]


def _compare(item: Item, q: dict[str, Any]) -> None:
    assert q["title"] == item.id
    assert q["type"] == _expected_type(item), item.id
    assert q["stem"]["format"] == "html"
    if item.figure is None:
        assert q["stem"]["text"] == _html(item.stem)
    else:
        assert q["stem"]["text"].startswith(_html(item.stem))
    if item.explanation and not item.general_feedback:
        assert q["globalFeedback"]["text"] == _html(item.explanation)
    if isinstance(item, SingleChoiceItem | MultipleChoiceItem):
        choices = q["choices"]
        assert len(choices) == len(item.options)
        for o, c in zip(item.options, choices, strict=True):
            if item.id != SC_LETTER_REFS.id:
                assert c["text"]["text"] == _html(o.text, inline=True)
            credit = c["weight"] if c["weight"] is not None else (100 if c["isCorrect"] else 0)
            assert (credit > 0) == o.correct, (item.id, o.text)
            if o.feedback:
                assert c["feedback"]["text"] == _html(o.feedback)
        if isinstance(item, MultipleChoiceItem):
            for pct, c in zip(item.fractions(), choices, strict=True):
                assert abs(c["weight"] - pct) < 0.01
    elif isinstance(item, TrueFalseItem):
        assert q["isTrue"] is item.answer.value
        wrong = item.feedback_false if item.answer.value else item.feedback_true
        if wrong:  # GIFT: first feedback is for the wrong answer (gift-pegjs calls it trueFeedback)
            assert q["trueFeedback"]["text"] == _html(wrong)
    elif isinstance(item, NumericItem):
        ch = q["choices"]
        assert ch["number"] == pytest.approx(item.answer.value)
        if item.answer.tolerance():
            assert ch["type"] == "range" and ch["range"] == pytest.approx(item.answer.tolerance())
    elif isinstance(item, ShortAnswerItem):
        assert [c["text"]["text"] for c in q["choices"]] == item.answer.accepted
    elif isinstance(item, MatchingItem):
        pairs = q["matchPairs"]
        real = [(p["subquestion"]["text"], p["subanswer"]) for p in pairs if p["subquestion"]["text"]]
        assert real == [(_html(p.prompt, inline=True), markup.to_plain(p.match)) for p in item.answer.pairs]
        assert [p["subanswer"] for p in pairs if not p["subquestion"]["text"]] == item.answer.distractors
    else:
        assert isinstance(item, EssayItem)


def test_gift_pegjs_parses_output_into_the_source_items(tmp_path: Path) -> None:
    data, _ = export_bytes("gift", ALL_ITEMS)
    parsed = gift_parse(data.decode("utf-8"), tmp_path)
    assert isinstance(parsed, list), parsed
    questions = [q for q in parsed if q["type"] != "Category"]
    assert len(questions) == len(ALL_ITEMS)
    for item, q in zip(ALL_ITEMS, questions, strict=True):
        _compare(item, q)
    cats = [q["title"] for q in parsed if q["type"] == "Category"]
    assert cats[0] == "$course$/classical-mechanics/lagrange/oscillator"


def test_gift_pegjs_rejects_an_unescaped_brace(tmp_path: Path) -> None:
    """The grammar check is real: a raw brace in the stem breaks the file."""
    parsed = gift_parse("::q::What is {x}? {=a ~b}\n", tmp_path)
    assert isinstance(parsed, dict) and "error" in parsed or parsed[0]["type"] != "MC"


def test_golden() -> None:
    # figures are left out: their SVG comes from the renderer, which has goldens of its own
    data, _ = export_bytes("gift", ALL_ITEMS)
    check_golden("questions.gift", data)
