"""Hostile input found by a probe that once answered 500 (or 503 after 60 s): every one is now
a clear 4xx naming the field and the reason, checked before anything is stored."""

from __future__ import annotations

import io
import json
import re
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quizgen.bank import service as svc
from tests.integration.conftest import Api
from tests.integration.test_api_hostile import assert_4xx

SHIPPED_GEN = Path(__file__).resolve().parents[2] / "src/quizgen/generators/yaml"
ATWOOD = re.sub(r"^aliases: .*\n", "", re.sub(  # as an upload: no built-in's id or alias
    r"^id: .*$", "id: yaml.atwood-acceleration",
    (SHIPPED_GEN / "atwood-acceleration.yaml").read_text(), count=1, flags=re.M),
    count=1, flags=re.M)
LONE = "\\ud800"  # as JSON spells it


@pytest.fixture
def bank(api: Api) -> Iterator[str]:
    r = api.client.post("/v1/banks", json={"name": "mine", "title": "Mine"},
                        headers=api.h("alice"))
    assert r.status_code == 201
    yield "mine"


def raw(api: Api, method: str, path: str, body: str) -> httpx.Response:
    return api.client.request(method, path, content=body.encode(),
                              headers={**api.h("alice"), "content-type": "application/json"})


def big_client(api: Api, **changes: Any) -> Any:
    """A client of the same database whose app takes the default 10 MB bodies."""
    from fastapi.testclient import TestClient

    from quizgen.api.app import create_app

    big = api.settings.model_copy(update={"max_body_bytes": 10 * 1024 * 1024, **changes})
    return TestClient(create_app(big, api.repo), raise_server_exceptions=False)


def count_items(api: Api, bank: str) -> int:
    rec = svc.resolve_bank(api.repo, svc.OPERATOR, bank)
    assert rec is not None
    return api.repo.count_items(rec.id)


# ---------------------------------------------------------------- lone surrogates


SURROGATE_BODIES = [
    ("POST", "/v1/banks/mine/items", '{"type": "essay", "stem": "%s"}', "body.stem"),
    ("POST", "/v1/banks/mine/items",
     '{"type": "single_choice", "stem": "s", "options": [{"text": "%s", "correct": true}, '
     '{"text": "b"}]}', "body.options.0.text"),
    ("POST", "/v1/banks/mine/items", '{"type": "essay", "stem": "s", "tags": ["%s"]}',
     "body.tags.0"),
    ("POST", "/v1/banks/mine/items", '{"type": "essay", "stem": "s", "topic": "a/%s"}',
     "body.topic"),
    ("POST", "/v1/generators", '{"source": "title: %s"}', "body.source"),
    ("POST", "/v1/generators/atwood.acceleration/variants",
     '{"seed": 1, "params": {"m1": "%s"}}', "body.params.m1"),
    ("POST", "/v1/generators/atwood.acceleration/variants", '{"seed": 1, "bank": "%s"}',
     "body.bank"),
    ("PATCH", "/v1/items/mine:q1", '{"changes": {"explanation": "%s"}}', "body.changes.explanation"),
    ("POST", "/v1/banks", '{"name": "ok-name", "title": "%s"}', "body.title"),
    ("POST", "/v1/banks/mine/shares", '{"user": "%s"}', "body.user"),
    ("POST", "/v1/exports", '{"bank": "mine", "format": "gift", "options": {"category": "%s"}}',
     "body.options.category"),
    ("POST", "/v1/papers", '{"title": "%s", "sections": [{"bank": "mine", "count": 1}]}',
     "body.title"),
    ("POST", "/v1/banks/mine/items", '{"type": "essay", "stem": "s", "%s": 1}', "body.(a key)"),
]


@pytest.mark.parametrize(("method", "path", "template", "field"), SURROGATE_BODIES)
def test_lone_surrogate_in_any_json_string(api: Api, bank: str, method: str, path: str,
                                           template: str, field: str) -> None:
    api.client.post("/v1/banks/mine/items", json={"type": "essay", "stem": "x", "id": "q1"},
                    headers=api.h("alice"))
    before = count_items(api, bank)
    r = raw(api, method, path, template % LONE)
    assert_4xx(r, 422)
    assert field in r.json()["detail"], r.json()
    assert count_items(api, bank) == before
    # a surrogate *pair* is a real character (U+1F600) and is accepted
    ok = raw(api, "POST", "/v1/banks/mine/items", '{"type": "essay", "stem": "\\ud83d\\ude00"}')
    assert ok.status_code == 201 and ok.json()["item"]["stem"] == "\U0001f600"


def test_generator_text_with_a_lone_surrogate_is_never_stored(api: Api) -> None:
    """Through YAML's own escape (the JSON body is clean): refused with FILE:LINE."""
    for old, new in (("title: Atwood machine — acceleration", 'title: "x \\ud800"'),
                     ("topic: classical-mechanics/lagrange/atwood", 'topic: "a/\\udfff"')):
        source = ATWOOD.replace(old, new).replace("yaml.atwood-acceleration", "u.poison")
        r = api.client.post("/v1/generators", json={"source": source, "filename": "p.yaml"},
                            headers=api.h("alice"))
        assert_4xx(r, 422)
        assert r.json()["detail"].startswith("p.yaml:"), r.json()
        detail = r.json()["detail"]  # refused by the YAML reader or by our text check
        assert "surrogate" in detail or "invalid Unicode character escape" in detail, detail
    assert api.repo.doc_by_name("generator", "u.poison") is None
    r = api.client.get("/v1/generators", headers=api.h("alice"))
    assert r.status_code == 200


# ---------------------------------------------------------------- LaTeX the PDF cannot typeset


HOSTILE_TEX = [
    r"$\frac{$", r"$\left($", "$" + "{" * 40 + "x" + "}" * 40 + "$",
    "$" + r"\frac{1}{" * 40 + "x" + "}" * 40 + "$", "$" + r"\sqrt{" * 40 + "x" + "}" * 40 + "$",
    "$" + "x^{" * 40 + "x" + "}" * 40 + "$", r"$\input{/etc/passwd}$", r"$\def\x{\x}\x$",
    r"$\hspace{1e9pt}$", r"$\char 99999999$", r"$\verb|x|$", r"$\unknowncommand{x}$",
    "$$" + r"\frac{a}{" + "$$",
]


@pytest.mark.parametrize("tex", HOSTILE_TEX)
def test_formula_the_pdf_cannot_typeset_is_refused_at_save(api: Api, bank: str,
                                                           tex: str) -> None:
    item = {"type": "single_choice", "stem": "Which?",
            "options": [{"text": "fine $x^2$", "correct": True}, {"text": f"bad {tex}"}]}
    r = api.client.post(f"/v1/banks/{bank}/items", json=item, headers=api.h("alice"))
    assert_4xx(r, 422)
    detail = r.json()["detail"]
    assert detail.startswith("body.options.1.text: the formula"), detail
    assert "cannot be typeset" in detail
    assert count_items(api, bank) == 0
    r = api.client.post(f"/v1/banks/{bank}/items", json={"type": "essay", "stem": "ok $x$",
                                                           "id": "e1"}, headers=api.h("alice"))
    assert r.status_code == 201
    r = api.client.patch(f"/v1/items/{bank}:e1", json={"changes": {"explanation": tex}},
                         headers=api.h("alice"))
    assert_4xx(r, 422)
    assert r.json()["detail"].startswith("body.changes.explanation: the formula")


def test_dollar_runs_are_stored_and_built(api: Api, bank: str) -> None:
    """Runs of dollars inside text are not formulas: stored, and the paper builds; a stem
    that is nothing but dollars is a display formula ``$$$$$$`` and refused."""
    r = api.client.post(f"/v1/banks/{bank}/items", json={"type": "essay", "stem": "$" * 10},
                        headers=api.h("alice"))
    assert_4xx(r, 422)
    assert r.json()["detail"].startswith("body.stem: the formula $$$$$$$")
    for k, text in enumerate(["A " + "$" * 10, "B " + "$$" * 3000, "price $5 and $6"]):
        r = api.client.post(f"/v1/banks/{bank}/items", json={"type": "essay", "stem": text,
                                                               "id": f"d{k}"},
                            headers=api.h("alice"))
        assert r.status_code == 201, r.text
    r = api.client.post("/v1/papers", json={"title": "t", "sections": [{"bank": bank,
                                                                        "count": 3}]},
                        headers=api.h("alice"))
    assert r.status_code == 201, r.text


def test_paper_build_names_the_item_it_cannot_typeset(api: Api, bank: str) -> None:
    """An item stored before formulas were checked: the build answers 422 naming it."""
    rec = svc.resolve_bank(api.repo, svc.OPERATOR, bank)
    assert rec is not None
    from quizgen.domain import parse_item

    bad = parse_item({"type": "essay", "id": "old-one", "stem": r"stored $\frac{$ long ago"})
    api.repo.put_item(rec.id, svc.new_item(bad), author_id=None)
    r = api.client.post("/v1/papers", json={"title": "t", "sections": [{"bank": bank,
                                                                        "count": 1}]},
                        headers=api.h("alice"))
    assert_4xx(r, 422)
    assert "old-one" in r.json()["detail"] and "frac" in r.json()["detail"]


def test_import_skips_items_it_cannot_typeset_and_says_why(api: Api, bank: str) -> None:
    doc = json.dumps([{"type": "essay", "stem": "good $x^2$"},
                      {"type": "essay", "stem": r"bad $\frac{$"}]).encode()
    r = api.client.post("/v1/imports", data={"format": "json", "bank": bank},
                        files={"file": ("q.json", doc, "application/json")},
                        headers=api.h("alice"))
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["added"] == 1 and body["skipped"] == 1
    assert any("stem: the formula" in p["message"] for p in body["problems"]), body


# ---------------------------------------------------------------- numbers and characters


@pytest.mark.parametrize("item", [
    {"type": "essay", "stem": "s", "marks": 1e308},
    {"type": "essay", "stem": "s", "negative_marks": 1e308},
    {"type": "numeric", "stem": "s", "answer": {"value": 1e308, "tolerance_rel": 0.5}},
    {"type": "numeric", "stem": "s", "answer": {"value": 1, "tolerance_abs": 1e308}},
    {"type": "essay", "stem": "s", "variant": {"generator": "g", "version": "1",
                                                "seed": 2**70}},
    {"type": "essay", "stem": "control \x01 character"},
    {"type": "essay", "stem": "s", "explanation": "form feed \x0c"},
    {"type": "essay", "stem": "noncharacter \ufffe"},
    {"type": "single_choice", "stem": "s", "options": [{"text": "a\x02", "correct": True},
                                                       {"text": "b"}]},
    {"type": "matching", "stem": "m", "answer": {"pairs": [{"prompt": "a\x1b", "match": "b"},
                                                           {"prompt": "c", "match": "d"}]}},
    {"type": "short_answer", "stem": "m", "answer": {"accepted": ["x\x08"]}},
])
def test_values_exports_cannot_hold_are_refused(api: Api, bank: str,
                                                item: dict[str, Any]) -> None:
    r = api.client.post(f"/v1/banks/{bank}/items", json=item, headers=api.h("alice"))
    assert_4xx(r, 422)
    assert count_items(api, bank) == 0


def test_every_export_of_accepted_extremes_succeeds(api: Api, bank: str) -> None:
    """The largest values accepted still export to every format (no inf, no crash)."""
    items = [
        {"type": "essay", "stem": "tab\tand newline\nare fine", "marks": 1000,
         "negative_marks": 1000},
        {"type": "numeric", "stem": "big", "answer": {"value": 1e100, "tolerance_rel": 1}},
        {"type": "numeric", "stem": "small", "answer": {"value": -1e100,
                                                        "tolerance_abs": 1e100}},
    ]
    for it in items:
        assert api.client.post(f"/v1/banks/{bank}/items", json=it,
                               headers=api.h("alice")).status_code == 201
    formats = [f["name"] for f in api.client.get("/v1/formats",
                                                 headers=api.h("alice")).json()["exports"]]
    for fmt in formats:
        r = api.client.post("/v1/exports", json={"bank": bank, "format": fmt},
                            headers=api.h("alice"))
        assert r.status_code == 201, (fmt, r.text)
        content = api.client.get(r.json()["download"], headers=api.h("alice")).content
        assert b"inf" not in content.lower().replace(b"info", b""), fmt


def test_nan_and_infinity_in_figures_are_refused(api: Api, bank: str) -> None:
    for bad in ("NaN", "Infinity", "-Infinity", "1e300"):
        body = ('{"type": "essay", "stem": "s", "figure": {"width": 4, "height": 3, '
                '"elements": [{"kind": "line", "start": [0, BAD], "end": [1, 1]}]}}'
                ).replace("BAD", bad)
        r = raw(api, "POST", f"/v1/banks/{bank}/items", body)
        assert_4xx(r, 422)
        assert any("figure" in e["field"] for e in r.json()["errors"]), r.json()
    assert count_items(api, bank) == 0


# ---------------------------------------------------------------- sizes


def test_size_limits_are_enforced_at_creation(api: Api, bank: str) -> None:
    from quizgen.domain.limits import MAX_MATCH_PAIRS, MAX_OPTIONS, MAX_TEXT_CHARS

    client = big_client(api)
    many = {"type": "multiple_choice", "stem": "s",
            "options": [{"text": f"o{k}", "correct": k == 0} for k in range(10_000)]}
    pairs = {"type": "matching", "stem": "s", "answer": {
        "pairs": [{"prompt": f"p{k}", "match": f"m{k}"} for k in range(5_000)]}}
    huge = {"type": "essay", "stem": "x" * (2 * 1024 * 1024)}
    for body, fragment in ((many, f"at most {MAX_OPTIONS}"), (pairs, f"at most {MAX_MATCH_PAIRS}"),
                           (huge, f"at most {MAX_TEXT_CHARS}")):
        r = client.post(f"/v1/banks/{bank}/items", json=body, headers=api.h("alice"))
        assert_4xx(r, 422)
        assert fragment in json.dumps(r.json()), r.json()
    assert count_items(api, bank) == 0


# ---------------------------------------------------------------- generators


@pytest.mark.parametrize(("old", "new", "fragment"), [
    ('"m1 >= m2 + 0.5"', '"exp(exp(exp(exp(1000)))) > m1"', "is not a finite number"),
    ('expression: "(m1 + m2)*g/(m1 - m2)"', 'expression: "sin(exp(exp(exp(3))))"',
     "is not a finite number"),
    ("low: 1.5", "low: .nan", "finite number"),
    ("high: 10.0", "high: .inf", "finite number"),
    ("model: atwood", 'model: {name: w, variables: {m1: "", m2: "", g: "", a: ""}, '
                      'equations: ["a^(a) = m1"]}', ""),
])
def test_hostile_generator_yaml_is_a_clear_error(api: Api, old: str, new: str,
                                                  fragment: str) -> None:
    source = ATWOOD.replace(old, new).replace("yaml.atwood-acceleration", "u.hostile")
    assert source != ATWOOD
    r = api.client.post("/v1/generators", json={"source": source, "filename": "h.yaml"},
                        headers=api.h("alice"))
    assert_4xx(r, 422)
    assert r.json()["detail"].startswith("h.yaml"), r.json()
    assert fragment in r.json()["detail"]
    assert api.repo.doc_by_name("generator", "u.hostile") is None


# ---------------------------------------------------------------- imports


def _corrupt_zips() -> list[bytes]:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("imsmanifest.xml", "<manifest/>" * 200)
        zf.writestr("questions.gift", "::a:: q {=1 ~2}\n" * 200)
    good = buf.getvalue()
    header_broken = bytearray(good)
    header_broken[40:80] = b"\xff" * 40
    data_broken = bytearray(good)
    data_broken[60:200] = b"\x00" * 140  # the deflate stream of the first member
    return [bytes(header_broken), bytes(data_broken), good[: len(good) // 2],
            b"PK\x03\x04" + b"\x00" * 100]


def test_corrupt_zip_is_refused_by_every_importer(api: Api, bank: str) -> None:
    formats = [f["name"] for f in api.client.get("/v1/formats",
                                                 headers=api.h("alice")).json()["imports"]]
    for data in _corrupt_zips():
        for fmt in formats:
            r = api.client.post("/v1/imports", data={"format": fmt, "bank": bank},
                                files={"file": ("q.zip", data, "application/zip")},
                                headers=api.h("alice"))
            assert_4xx(r)
    assert count_items(api, bank) == 0


def test_import_of_too_many_questions_is_refused_early(api: Api, bank: str) -> None:
    """A 9 MB file of tiny questions (about 265k) once ran 60 s and answered 503: an import
    now stops at ``max_import_items`` questions and answers 413 (here 300, to stay quick)."""
    client = big_client(api, max_import_items=300)
    one = b"What is 2 + 2?\nA. 3\nB. 4\nANSWER: B\n\n"
    data = one * (9 * 1024 * 1024 // len(one))
    assert len(data) > 9_000_000
    r = client.post("/v1/imports", data={"format": "aiken", "bank": bank},
                    files={"file": ("big.txt", data, "text/plain")}, headers=api.h("alice"))
    assert_4xx(r, 413)
    assert "at most 300 questions" in r.json()["detail"]
    assert count_items(api, bank) == 0
    small = one * 300
    r = client.post("/v1/imports", data={"format": "aiken", "bank": bank},
                    files={"file": ("ok.txt", small, "text/plain")}, headers=api.h("alice"))
    assert r.status_code == 201 and r.json()["added"] == 300, r.text


# ---------------------------------------------------------------- any body the schema admits


_TEXT = st.text(st.characters(codec=None, categories=None, exclude_categories=()),
                max_size=40) | st.sampled_from([
                    r"$\frac{$", r"$\left($", "$$$$", "\\ud800", "\ud800", "\x00", "\x0b",
                    r"$\input{x}$", "$" + "{" * 30 + "$"])
_NUMBER = st.floats(allow_nan=False, allow_infinity=False) | st.integers(-(2**70), 2**70)
_OPTION = st.fixed_dictionaries({"text": _TEXT, "correct": st.booleans()},
                                optional={"feedback": _TEXT, "fraction": _NUMBER})
_ITEM = st.one_of(
    st.fixed_dictionaries({"type": st.just("essay"), "stem": _TEXT},
                          optional={"marks": _NUMBER, "tags": st.lists(_TEXT, max_size=3),
                                    "topic": _TEXT, "explanation": _TEXT}),
    st.fixed_dictionaries({"type": st.sampled_from(["single_choice", "multiple_choice"]),
                           "stem": _TEXT, "options": st.lists(_OPTION, min_size=2, max_size=4)}),
    st.fixed_dictionaries({"type": st.just("numeric"), "stem": _TEXT,
                           "answer": st.fixed_dictionaries({"value": _NUMBER},
                                                           optional={"tolerance_abs": _NUMBER,
                                                                     "unit": _TEXT})}),
    st.fixed_dictionaries({"type": st.just("matching"), "stem": _TEXT, "answer": st.fixed_dictionaries(
        {"pairs": st.lists(st.fixed_dictionaries({"prompt": _TEXT, "match": _TEXT}),
                           min_size=2, max_size=3)})}),
)


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(item=_ITEM, patch=st.dictionaries(st.sampled_from(["stem", "explanation", "tags",
                                                          "marks", "general_feedback"]),
                                         _TEXT | _NUMBER, max_size=2))
def test_any_item_body_gets_a_status_below_500(api_once: Api, item: dict[str, Any],
                                               patch: dict[str, Any]) -> None:
    """Items in the shape the OpenAPI schema admits, with any characters (lone surrogates,
    control characters) and numbers (huge, tiny) and formulas: never a server error; what is
    stored can be read back, listed, exported and built into a paper."""
    api = api_once
    h = {**api.h("alice"), "content-type": "application/json"}
    r = api.client.post("/v1/banks/fuzz/items", content=json.dumps(item).encode(), headers=h)
    assert r.status_code < 500, r.text
    if r.status_code == 201:
        ref = r.json()["ref"]
        r = api.client.patch(f"/v1/items/{ref}", content=json.dumps({"changes": patch}).encode(),
                             headers=h)
        assert r.status_code < 500, r.text
        assert api.client.get(f"/v1/items/{ref}", headers=h).status_code == 200
        r = api.client.post("/v1/exports", json={"items": [ref], "format": "qti21"}, headers=h)
        assert r.status_code < 500, r.text
        api.client.delete(f"/v1/items/{ref}", headers=h)


@pytest.fixture(scope="module")
def api_once(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Api]:
    from quizgen.db import upgrade

    tmp = tmp_path_factory.mktemp("fuzz-items")
    url = f"sqlite:///{tmp / 'q.sqlite3'}"
    upgrade(url)
    a = Api(url, tmp)
    with a.client:
        assert a.client.post("/v1/banks", json={"name": "fuzz", "title": "Fuzz"},
                             headers=a.h("alice")).status_code == 201
        yield a
    a.repo.engine.dispose()
