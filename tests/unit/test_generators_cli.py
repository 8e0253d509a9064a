"""CLI: ``quizgen generators list|check`` and ``quizgen generate`` (JSON on stdout, exit codes)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from quizgen.cli import app
from quizgen.domain import parse_item

runner = CliRunner()


def test_list_json_is_one_document() -> None:
    res = runner.invoke(app, ["generators", "list", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert len(data) >= 20
    assert {"id", "version", "title", "topic", "params"} <= set(data[0])


def test_generate_is_byte_for_byte_deterministic_and_prefix_stable() -> None:
    args = ["generate", "atwood.tension", "--seed", "42", "--count", "5", "--json"]
    a = runner.invoke(app, args)
    b = runner.invoke(app, args)
    assert a.exit_code == 0, a.output
    assert a.stdout == b.stdout
    long = runner.invoke(app, ["generate", "atwood.tension", "--seed", "42", "--count", "50",
                               "--json"])
    short_items, long_items = json.loads(a.stdout), json.loads(long.stdout)
    assert long_items[:5] == short_items and len(long_items) == 50
    for d in short_items:
        item = parse_item(d)  # the native model, figure included
        assert item.variant is not None and item.variant.seed == 42
        assert item.figure is not None


def test_generate_numeric_with_params() -> None:
    res = runner.invoke(app, ["generate", "oscillator.period", "--as", "numeric",
                              "--param", "m=2.0", "--param", "k=50", "--json"])
    assert res.exit_code == 0, res.output
    (item,) = json.loads(res.stdout)
    assert item["type"] == "numeric"
    assert item["variant"]["params"] == {"m": 2.0, "k": 50.0}
    assert abs(item["answer"]["value"] - 2 * 3.141592653589793 * (2 / 50) ** 0.5) < 1e-9


def test_generate_default_output_is_for_reading() -> None:
    """Without --json: one block per variant (seed, stem in Unicode, starred key), no JSON."""
    res = runner.invoke(app, ["generate", "atwood.tension", "--seed", "42", "--count", "2"])
    assert res.exit_code == 0, res.output
    items = json.loads(runner.invoke(app, ["generate", "atwood.tension", "--seed", "42",
                                           "--count", "2", "--json"]).stdout)
    assert not res.stdout.lstrip().startswith(("[", "{"))
    for n, d in enumerate(items, start=1):
        assert f"{n}. {d['id']}  (seed 42, index {n - 1})" in res.stdout
        key = next(k for k, o in enumerate(d["options"]) if o.get("correct"))
        assert f"*({chr(ord('a') + key)}) " in res.stdout
    assert "$" not in res.stdout and "\\frac" not in res.stdout
    num = runner.invoke(app, ["generate", "oscillator.period", "--as", "numeric"])
    assert "answer: " in num.stdout and " s" in num.stdout


def test_generate_errors_are_messages() -> None:
    for args in (["generate", "no.such"], ["generate", "pendulum.equation", "--as", "numeric"],
                 ["generate", "oscillator.period", "--param", "m=999"],
                 ["generate", "oscillator.period", "--param", "bad"]):
        res = runner.invoke(app, args)
        assert res.exit_code != 0
        assert "Traceback" not in res.output


def test_check_json_summary() -> None:
    res = runner.invoke(app, ["generators", "check", "--seeds", "30", "--json",
                              "momentum.explosion", "constraints.classification"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["ok"] is True
    assert {(r["generator"], r["form"]) for r in data["results"]} == {
        ("momentum.explosion", "mcq"), ("momentum.explosion", "numeric"),
        ("constraints.classification", "mcq")}
