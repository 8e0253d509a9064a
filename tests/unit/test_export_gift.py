"""GIFT export: escaping, and the output parsed by the reference grammar (npm ``gift-pegjs``)
with the parsed structure compared against the source items."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.fixtures.export_items import (
    ALL_ITEMS,
    FIGURE_ITEM,
    SC_BASIC,
    SC_LETTER_REFS,
    check_golden,
    export_bytes,
)
from tests.fixtures.shipped_items import bank_items, shipped_items
from tests.support import REPO, require

from quizgen import markup
from quizgen.domain import (
    EssayItem,
    Item,
    MatchingAnswer,
    MatchingItem,
    MatchPair,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.exporters.common import figure_svg, scoring
from quizgen.exporters.gift import gift_escape
from quizgen.importers.registry import get_importer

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


# -- numbers, Moodle's id/tag comments, figures, matching text ---------------------------------


def test_the_grammar_refuses_scientific_notation(tmp_path: Path) -> None:
    """Why numbers are written positionally: gift-pegjs refuses an exponent."""
    refused = gift_parse("::n::Charge? {#-1.602e-09:1.602e-11}\n", tmp_path)
    assert isinstance(refused, dict) and "error" in refused
    ok = gift_parse("::n::Charge? {#-0.000000001602:0.0000000000161}\n", tmp_path)
    assert ok[0]["choices"]["number"] == pytest.approx(-1.602e-9)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.lists(st.tuples(
    st.builds(lambda m, e: m * 10.0**e, st.floats(-9.99, 9.99).filter(lambda m: m != 0),
              st.integers(-15, 15)),
    st.sampled_from([0.0, 0.001, 0.01, 0.05]), st.one_of(st.none(), st.integers(1, 5))),
    min_size=1, max_size=12))
def test_gift_pegjs_parses_numbers_of_every_size(tmp_path_factory: Any,
                                                  cases: list[tuple[float, float, int | None]]) -> None:
    items = [NumericItem(id=f"n-{k}", stem="How much?",
                         answer=NumericAnswer(value=v, tolerance_rel=r or None, sig_figs=s))
             for k, (v, r, s) in enumerate(cases)]
    data, _ = export_bytes("gift", items)
    parsed = gift_parse(data.decode("utf-8"), tmp_path_factory.mktemp("gift"))
    assert isinstance(parsed, list), parsed
    questions = [q for q in parsed if q["type"] != "Category"]
    assert len(questions) == len(items)
    for item, q in zip(items, questions, strict=True):
        win = scoring(item)
        assert q["type"] == "Numerical"
        assert q["choices"]["number"] == pytest.approx(win.value, rel=1e-12)
        if win.halfwidth:
            assert q["choices"]["range"] == pytest.approx(win.halfwidth, rel=1e-12)


def test_gift_pegjs_parses_every_shipped_item(tmp_path: Path) -> None:
    items = shipped_items()
    data, _ = export_bytes("gift", items)
    parsed = gift_parse(data.decode("utf-8"), tmp_path)
    assert isinstance(parsed, list), parsed
    questions = [q for q in parsed if q["type"] != "Category"]
    assert [q["title"] for q in questions] == [i.id for i in items]
    for item, q in zip(items, questions, strict=True):
        if isinstance(item, NumericItem):
            assert q["choices"]["number"] == pytest.approx(scoring(item).value, rel=1e-12)


# Moodle's readquestions splits the file at blank lines; readquestion collects the lines that
# start with // and extract_idnumber_and_tags_from_comment reads them with these patterns
# (question/format/gift/format.php, PCRE [:cntrl:] = \x00-\x1f and \x7f).
_MOODLE_ID = re.compile(r"\[id:((?:\\\]|[^\]\x00-\x1f\x7f])+)\]")
_MOODLE_TAG = re.compile(r"\[tag:((?:\\\]|[^\]<>`\x00-\x1f\x7f])+)\]")


def moodle_id_and_tags(gift: str) -> dict[str, tuple[str, list[str]]]:
    """Question name → (idnumber, tags) as Moodle's GIFT importer reads them."""
    out: dict[str, tuple[str, list[str]]] = {}
    blocks: list[list[str]] = [[]]
    for line in gift.split("\n"):
        line = line.strip()
        if line:
            blocks[-1].append(line)
        elif blocks[-1]:
            blocks.append([])
    for lines in blocks:
        text = "\n".join(x for x in lines if not x.startswith("//"))
        if not text.startswith("::"):
            continue
        comments = "".join(x + "\n" for x in lines if x.startswith("//"))
        m = _MOODLE_ID.search(comments)
        idnumber = m.group(1).strip().replace("\\]", "]") if m else ""
        tags = [t.strip().replace("\\]", "]") for t in _MOODLE_TAG.findall(comments)]
        out[text[2:text.index("::", 2)].replace("\\", "")] = (idnumber, tags)
    return out


def _expected_tags(item: Item) -> list[str]:
    tags = list(item.tags)
    if item.difficulty is not None:
        tags.append(f"quizgen-difficulty:{item.difficulty}")
    if item.bloom is not None:
        tags.append(f"quizgen-bloom:{item.bloom}")
    return tags


def test_moodle_reads_idnumber_and_tags_and_so_does_quizgen() -> None:
    odd = SC_BASIC.model_copy(update={"id": "odd]id", "tags": ["a]b", "ü tag", "x<y"]})
    items = [*bank_items(), odd]
    data, report = export_bytes("gift", items)
    text = data.decode("utf-8")
    moodle = moodle_id_and_tags(text)
    for item in items:
        idnumber, tags = moodle[item.id]
        assert idnumber == item.id
        want = [t for t in _expected_tags(item) if t != "x<y"]  # Moodle refuses < in a tag
        assert tags == want, item.id
    assert any(w.feature == "tags" and "x<y" in w.message for w in report.warnings)
    assert sum(bool(i.tags) for i in bank_items()) > 10
    back = get_importer("gift").read(data, filename="bank.gift").items
    for item, got in zip(bank_items(), back, strict=False):
        assert (got.id, got.tags, got.difficulty, got.bloom) == (
            item.id, item.tags, item.difficulty, item.bloom)


def test_importing_our_own_export_keeps_its_figures() -> None:
    data, _ = export_bytes("gift", [FIGURE_ITEM])
    result = get_importer("gift").read(data, filename="figure.gift")
    assert not result.problems, [str(p) for p in result.problems]
    (item,) = result.items
    (asset,) = item.assets
    assert asset.media_type == "image/svg+xml" and asset.path.endswith(".svg")
    assert result.assets[asset.path] == figure_svg(FIGURE_ITEM).encode("utf-8")  # type: ignore[union-attr]


def test_tex_in_a_matching_answer_is_warned() -> None:
    item = MatchingItem(id="m-tex", stem="Match.", answer=MatchingAnswer(pairs=[
        MatchPair(prompt="kinetic energy", match="$\\frac12 m v^2$"),
        MatchPair(prompt="momentum", match="m v")]))
    _, report = export_bytes("gift", [item])
    assert [w.feature for w in report.warnings].count("math") == 1
