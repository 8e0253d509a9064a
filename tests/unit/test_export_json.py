"""Native JSON export: the schema wrapper, lossless items, streamed output."""

from __future__ import annotations

import json

from tests.fixtures.export_items import ALL_ITEMS, check_golden, export_bytes

from quizgen.domain import parse_item


def test_schema_and_lossless_items() -> None:
    data, report = export_bytes("json", ALL_ITEMS)
    doc = json.loads(data)
    assert doc["schema"] == "quizgen-items/1"
    assert [parse_item(d) for d in doc["items"]] == ALL_ITEMS
    assert not report.warnings  # type: ignore[attr-defined]


def test_empty_export_is_valid_json() -> None:
    data, _ = export_bytes("json", [])
    assert json.loads(data) == {"schema": "quizgen-items/1", "items": []}


def test_golden() -> None:
    # figures are left out: their SVG comes from the renderer, which has goldens of its own
    data, _ = export_bytes("json", ALL_ITEMS)
    check_golden("items.json", data)


# ---------------------------------------------------------------- the CLI (quizgen export / formats)


def _cli(args: list[str]) -> tuple[int, str, str]:
    from typer.testing import CliRunner

    from quizgen.cli import app

    res = CliRunner().invoke(app, args)
    return res.exit_code, res.stdout, res.stderr


def test_cli_export_bank_with_topic_filter(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tests.support import REPO

    out = tmp_path / "tiny.json"
    bank = str(REPO / "tests" / "fixtures" / "banks" / "tiny")
    code, stdout, _ = _cli(["export", "json", "--bank", bank, "--topic",
                            "classical-mechanics/lagrange", "-o", str(out), "--json"])
    assert code == 0
    report = json.loads(stdout)
    items = json.loads(out.read_text())["items"]
    assert report["items_written"] == len(items) >= 1
    assert all(i["topic"].startswith("classical-mechanics/lagrange") for i in items)


def test_cli_export_paper_manifest_dedupes_items(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tests.fixtures.export_items import SC_BASIC, TF_ITEM

    from quizgen.domain import item_to_json_dict

    q = [{"item": item_to_json_dict(SC_BASIC)}, {"item": item_to_json_dict(TF_ITEM)}]
    manifest = {"schema": "quizgen-paper-manifest/1",
                "sets": [{"letter": "A", "questions": q}, {"letter": "B", "questions": q[::-1]}]}
    path = tmp_path / "manifest.json"
    path.write_text(json.dumps(manifest))
    out = tmp_path / "paper.json"
    code, _, _ = _cli(["export", "json", "--paper", str(path), "-o", str(out)])
    assert code == 0
    assert [i["id"] for i in json.loads(out.read_text())["items"]] == [SC_BASIC.id, TF_ITEM.id]


def test_cli_strict_fails_and_leaves_no_file(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from tests.fixtures.export_items import TF_ITEM

    from quizgen.domain import item_to_json_dict

    path = tmp_path / "manifest.json"
    path.write_text(json.dumps({"sets": [{"letter": "A", "questions": [{"item": item_to_json_dict(TF_ITEM)}]}]}))
    out = tmp_path / "x.txt"
    code, _, stderr = _cli(["export", "aiken", "--paper", str(path), "-o", str(out), "--strict"])
    assert code != 0 and not out.exists()
    assert "fx-tf" in stderr and "Traceback" not in stderr


def test_cli_formats_json() -> None:
    code, stdout, _ = _cli(["formats", "--json"])
    assert code == 0
    rows = {r["name"]: r for r in json.loads(stdout)}
    assert rows["moodle-xml"]["capabilities"]["partial_credit"] is True
    assert rows["aiken"]["capabilities"]["types"] == ["single_choice"]
    assert rows["json"]["import"] is True
