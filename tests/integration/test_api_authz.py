"""Access control as a matrix: every route × {owner, viewer share, other instructor,
anonymous, admin}, on SQLite and PostgreSQL.

Objects are Alice's private ones; Vic has a viewer share of her bank, generator and paper.
Rule under test: an object the caller may not see answers 404 (never 403, never data); a
visible object the caller may not change answers 403; no key answers 401 except on the
anonymous routes (health, public banks and their items, student links).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx

from quizgen.api.app import create_app
from quizgen.bank import service as svc
from quizgen.exam.manifest import ExamManifest
from quizgen.exam.responses import CopyResponses, QuestionResponse, ResponseSet
from quizgen.results import sitting as st
from tests.integration.conftest import Api

PERSONAS = ("owner", "viewer", "other", "anon", "admin")
USER_OF = {"owner": "alice", "viewer": "vic", "other": "olga", "anon": None, "admin": "admin"}
YAML_GEN = (Path(svc.__file__).parent.parent / "generators" / "yaml" / "sho-period.yaml")

ITEM = {"id": "p1", "type": "numeric", "stem": "Private question: $2+2$?",
        "answer": {"value": 4}, "topic": "classical-mechanics/virtual-work", "tags": ["priv"]}

_n = itertools.count()


@dataclass
class Ctx:
    api: Api
    bank: str
    gen: str
    paper: str
    export: str
    imported: str
    token: str
    job: str = ""
    klass: str = ""  # a paper built for a class list, with responses and a review image
    crop: str = ""
    result_token: str = ""
    responses: bytes = b""

    def fresh_job(self, failed: bool = False) -> str:
        """A new queued job of Alice's (recorded only: no runner picks it up), or a failed,
        retryable one."""
        store = self.api.app.state.jobs.ctx.jobs
        alice = self.api.repo.user_by_name("alice")
        assert alice is not None
        job = store.create("export", alice.id, "embedded", "0" * 64, 1)
        if failed:
            store.fail(job.id, {"status": 503, "detail": "interrupted"}, retryable=True)
        return job.id

    def fresh_bank(self, empty: bool = False) -> str:
        """A new private bank of Alice's with one item (none if ``empty``), viewer-shared with
        Vic and Sam."""
        c, h = self.api.client, self.api.h("alice")
        name = f"tmp-{next(_n)}"
        assert c.post("/v1/banks", json={"name": name, "title": "T"}, headers=h).status_code == 201
        if not empty:
            assert c.post(f"/v1/banks/{name}/items", json=ITEM, headers=h).status_code == 201
        for user in ("vic", "sam"):
            r = c.post(f"/v1/banks/{name}/shares", json={"user": user, "role": "viewer"},
                       headers=h)
            assert r.status_code == 201
        return name

    def fresh_gen(self) -> str:
        """A new uploaded generator of Alice's, viewer-shared with Vic."""
        gen_id = f"alice.g{next(_n)}"
        r = self.api.client.post("/v1/generators", headers=self.api.h("alice"), json={
            "source": YAML_GEN.read_text().replace("id: oscillator.period-declarative",
                                                   f"id: {gen_id}")
                                          .replace("aliases: [yaml.sho-period]\n", "")})
        assert r.status_code == 201, r.text
        vic = self.api.repo.user_by_name("vic")
        doc = self.api.repo.doc_by_name("generator", gen_id)
        assert vic is not None and doc is not None
        self.api.repo.set_doc_share(doc.id, vic.id, "viewer")
        return gen_id

    def fresh_token(self) -> str:
        """A new student link of Alice's paper."""
        r = self.api.client.post(f"/v1/papers/{self.paper}/share", json={},
                                 headers=self.api.h("alice"))
        assert r.status_code == 201, r.text
        token: str = r.json()["token"]
        return token


def make_ctx(api: Api) -> Ctx:
    c, h = api.client, api.h("alice")
    svc.create_user(api.repo, "sam", "instructor")
    vic = api.repo.user_by_name("vic")
    assert vic is not None
    ctx = Ctx(api, "", "", "", "", "", "")
    ctx.bank = ctx.fresh_bank()
    r = c.post("/v1/generators", headers=h, json={
        "source": YAML_GEN.read_text().replace("id: oscillator.period-declarative", "id: alice.sho-period")
                                     .replace("aliases: [yaml.sho-period]\n", ""),
        "filename": "alice.yaml"})
    assert r.status_code == 201, r.text
    ctx.gen = r.json()["id"]
    api.repo.set_doc_share(api.repo.doc_by_name("generator", ctx.gen).id,  # type: ignore[union-attr]
                           vic.id, "viewer")
    spec = {"title": "Private paper", "sets": 1, "seed": 5,
            "sections": [{"bank": ctx.bank, "ids": ["p1"], "count": 1}]}
    r = c.post("/v1/papers", json=spec, headers=h)
    assert r.status_code == 201, r.text
    ctx.paper = r.json()["id"]
    ctx.job = next(j.id for j in api.app.state.jobs.ctx.jobs.list_jobs(None) if j.kind == "paper")
    api.repo.set_doc_share(ctx.paper, vic.id, "viewer")
    r = c.post("/v1/exports", json={"bank": ctx.bank, "format": "json"}, headers=h)
    assert r.status_code == 201, r.text
    ctx.export = r.json()["id"]
    data = c.get(f"/v1/exports/{ctx.export}/file", headers=h).content
    r = c.post("/v1/imports", data={"format": "json", "bank": ctx.bank},
               files={"file": ("x.json", data, "application/json")}, headers=h)
    assert r.status_code == 201, r.text
    ctx.imported = r.json()["id"]
    r = c.post(f"/v1/papers/{ctx.paper}/share", json={}, headers=h)
    ctx.token = r.json()["token"]
    make_class_paper(ctx)
    return ctx


def responses_file(ctx: Ctx) -> dict[str, Any]:
    return {"files": ("responses.json", ctx.responses, "application/json")}


def make_class_paper(ctx: Ctx) -> None:
    """Alice's paper for a class of two, viewer-shared with Vic: both answered, one review
    row with its image, and a student's results link."""
    c, h, api = ctx.api.client, ctx.api.h("alice"), ctx.api
    spec = {"title": "Class paper", "sets": 1, "seed": 6,
            "sections": [{"bank": ctx.bank, "ids": ["p1"], "count": 1}],
            "roster": [{"id": "S-1", "name": "Sue"}, {"id": "S-2", "name": "Sid"}]}
    r = c.post("/v1/papers", json=spec, headers=h)
    assert r.status_code == 201, r.text
    ctx.klass = r.json()["id"]
    manifest = ExamManifest.model_validate(r.json()["manifest"])
    rs = ResponseSet(paper_id=manifest.paper_id, copies=tuple(
        CopyResponses(copy_id=cp.copy_id, questions=tuple(
            QuestionResponse(number=q.number, status="read", value=str(k + 4))
            for q in cp.questions))
        for k, cp in enumerate(manifest.copies)))
    ctx.responses = rs.model_dump_json().encode()
    r = c.post(f"/v1/papers/{ctx.klass}/scans", files=responses_file(ctx), headers=h)
    assert r.status_code == 201, r.text
    paper = api.repo.get_doc("paper", ctx.klass)
    assert paper is not None
    sitting = st.load(api.repo, paper, manifest)
    first = manifest.copies[0].copy_id
    ctx.crop = f"crops/{first}/p1-q1.png"
    sitting.review = [{"copy": first, "question": "1", "reason": "two marks", "crop": ctx.crop}]
    st.save(api.repo, paper, sitting, {ctx.crop: b"\x89PNG\r\n\x1a\n"})
    vic = api.repo.user_by_name("vic")
    assert vic is not None
    api.repo.set_doc_share(ctx.klass, vic.id, "viewer")
    r = c.post(f"/v1/papers/{ctx.klass}/result-links", json={"copies": [first]}, headers=h)
    assert r.status_code == 201, r.text
    ctx.result_token = r.json()["links"][0]["token"]


Call = Callable[[Ctx, dict[str, str]], httpx.Response]


def req(method: str, path: str, **kw: Any) -> Call:
    def call(ctx: Ctx, h: dict[str, str]) -> httpx.Response:
        fields = {k: v(ctx) if callable(v) else v for k, v in kw.items()}
        url = path
        if "{fresh}" in url:
            url = url.replace("{fresh}", ctx.fresh_bank())
        if "{fresh_gen}" in url:
            url = url.replace("{fresh_gen}", ctx.fresh_gen())
        if "{fresh_token}" in url:
            url = url.replace("{fresh_token}", ctx.fresh_token())
        if "{fresh_job}" in url:
            url = url.replace("{fresh_job}", ctx.fresh_job())
        if "{failed_job}" in url:
            url = url.replace("{failed_job}", ctx.fresh_job(failed=True))
        for k in ("bank", "gen", "paper", "export", "imported", "token", "job", "klass", "crop",
                  "result_token"):
            url = url.replace("{" + k + "}", getattr(ctx, k))
        response: httpx.Response = ctx.api.client.request(method, url, headers=h, **fields)
        return response
    return call


OK, NF, FB, UA = "ok", 404, 403, 401
#          owner viewer other anon admin
READ = (OK, OK, NF, NF, OK)       # reads open to anonymous callers where public
READ_KEY = (OK, OK, NF, UA, OK)   # reads that need a key
WRITE = (OK, FB, NF, UA, OK)      # changes by owner or editor (a visible object: 403)
OWNER = (OK, FB, NF, UA, OK)      # owner-only actions
PRIVATE = (OK, NF, NF, UA, OK)    # objects that are never shared (exports, imports)
ANY_USER = (OK, OK, OK, UA, OK)
OPEN = (OK, OK, OK, OK, OK)

VARIANTS = {"seed": 1, "count": 2}
# (route as in the app, call, expectations per persona)
MATRIX: list[tuple[tuple[str, str], Call, tuple[Any, ...]]] = [
    (("GET", "/healthz"), req("GET", "/healthz"), OPEN),
    (("GET", "/v1/version"), req("GET", "/v1/version"), ANY_USER),
    (("GET", "/v1/banks"), req("GET", "/v1/banks"), OPEN),
    (("POST", "/v1/banks"), req("POST", "/v1/banks",
                                json=lambda c: {"name": f"n-{next(_n)}", "title": "x"}), ANY_USER),
    (("GET", "/v1/banks/{bank}"), req("GET", "/v1/banks/{bank}"), READ),
    (("PATCH", "/v1/banks/{bank}"), req("PATCH", "/v1/banks/{bank}", json={"title": "t"}), OWNER),
    (("DELETE", "/v1/banks/{bank}"), req("DELETE", "/v1/banks/{fresh}"), OWNER),
    (("GET", "/v1/banks/{bank}/shares"), req("GET", "/v1/banks/{bank}/shares"), OWNER),
    (("POST", "/v1/banks/{bank}/shares"), req("POST", "/v1/banks/{bank}/shares",
                                              json={"user": "sam", "role": "viewer"}), OWNER),
    (("DELETE", "/v1/banks/{bank}/shares/{user}"),
     req("DELETE", "/v1/banks/{fresh}/shares/sam"), OWNER),
    (("POST", "/v1/banks/{bank}/items"), req(
        "POST", "/v1/banks/{bank}/items",
        json=lambda c: {**ITEM, "id": f"new-{next(_n)}"}), WRITE),
    (("GET", "/v1/items"), req("GET", "/v1/items", params={"bank": "{bank}"}), READ),
    (("GET", "/v1/items/{ref}"), req("GET", "/v1/items/{bank}:p1"), READ),
    (("PATCH", "/v1/items/{ref}"), req("PATCH", "/v1/items/{bank}:p1",
                                       json=lambda c: {"changes": {"stem": f"s {next(_n)}"}}),
     WRITE),
    (("DELETE", "/v1/items/{ref}"), req("DELETE", "/v1/items/{fresh}:p1"), WRITE),
    # into an empty bank of Alice's that Vic may read: a viewer of both may not write there
    (("POST", "/v1/items/{ref}/copy"), req("POST", "/v1/items/{fresh}:p1/copy",
                                           json=lambda c: {"bank": c.fresh_bank(empty=True)}),
     WRITE),
    (("GET", "/v1/items/{ref}/versions"), req("GET", "/v1/items/{bank}:p1/versions"), READ),
    (("GET", "/v1/generators"), req("GET", "/v1/generators"), ANY_USER),
    (("POST", "/v1/generators"), req("POST", "/v1/generators", json=lambda c: {
        "source": YAML_GEN.read_text().replace("id: oscillator.period-declarative",
                                                f"id: up.g{next(_n)}")
                                       .replace("aliases: [yaml.sho-period]\n", "")}), ANY_USER),
    (("GET", "/v1/generators/{gen_id}"), req("GET", "/v1/generators/{gen}"), READ_KEY),
    (("DELETE", "/v1/generators/{gen_id}"), req("DELETE", "/v1/generators/{fresh_gen}"),
     PRIVATE),  # its owner (or an admin) only: a viewer gets 404 like everyone else
    (("POST", "/v1/generators/{gen_id}/variants"),
     req("POST", "/v1/generators/{gen}/variants", json=VARIANTS), READ_KEY),
    (("GET", "/v1/papers/example"), req("GET", "/v1/papers/example"), ANY_USER),
    (("POST", "/v1/papers"), req("POST", "/v1/papers", json=lambda c: {
        "title": "P", "sections": [{"bank": c.bank, "ids": ["p1"], "count": 1}]}), READ_KEY),
    (("GET", "/v1/papers/{paper_id}"), req("GET", "/v1/papers/{paper}"), READ_KEY),
    (("GET", "/v1/papers/{paper_id}/files/{name}"),
     req("GET", "/v1/papers/{paper}/files/key-A.pdf"), READ_KEY),
    (("POST", "/v1/papers/{paper_id}/share"), req("POST", "/v1/papers/{paper}/share", json={}),
     OWNER),
    (("DELETE", "/v1/papers/{paper_id}/share/{token}"),
     req("DELETE", "/v1/papers/{paper}/share/{fresh_token}"), OWNER),
    (("POST", "/v1/exports"), req("POST", "/v1/exports",
                                  json=lambda c: {"bank": c.bank, "format": "json"}), READ_KEY),
    (("GET", "/v1/exports/{export_id}"), req("GET", "/v1/exports/{export}"), PRIVATE),
    (("GET", "/v1/exports/{export_id}/file"), req("GET", "/v1/exports/{export}/file"), PRIVATE),
    (("GET", "/v1/formats"), req("GET", "/v1/formats"), ANY_USER),
    (("POST", "/v1/imports"), req(
        "POST", "/v1/imports", data=lambda c: {"format": "json", "bank": c.bank},
        files=lambda c: {"file": ("x.json", b"[]", "application/json")}), WRITE),
    (("GET", "/v1/imports/{import_id}"), req("GET", "/v1/imports/{imported}"), PRIVATE),
    (("GET", "/v1/public/papers/{token}"), req("GET", "/v1/public/papers/{token}"), OPEN),
    # a sitting's responses and marks are student data: the paper's owner only (a viewer of
    # the paper gets 403); a student sees their own marks through their results link
    (("GET", "/v1/papers/{paper_id}/review/{name}"),
     req("GET", "/v1/papers/{klass}/review/{crop}"), OWNER),
    (("POST", "/v1/papers/{paper_id}/scans"),
     req("POST", "/v1/papers/{klass}/scans", files=responses_file), OWNER),
    (("GET", "/v1/papers/{paper_id}/review"), req("GET", "/v1/papers/{klass}/review"), OWNER),
    (("POST", "/v1/papers/{paper_id}/review"),
     req("POST", "/v1/papers/{klass}/review", json={"items": []}), OWNER),
    (("PUT", "/v1/papers/{paper_id}/key-fixes"),
     req("PUT", "/v1/papers/{klass}/key-fixes", json={"fixes": []}), OWNER),
    (("GET", "/v1/papers/{paper_id}/results"), req("GET", "/v1/papers/{klass}/results"), OWNER),
    (("GET", "/v1/papers/{paper_id}/analysis"), req("GET", "/v1/papers/{klass}/analysis"),
     OWNER),
    (("POST", "/v1/papers/{paper_id}/analysis"), req("POST", "/v1/papers/{klass}/analysis"),
     OWNER),
    (("POST", "/v1/papers/{paper_id}/result-links"),
     req("POST", "/v1/papers/{klass}/result-links", json={}), OWNER),
    (("GET", "/v1/public/results/{token}"), req("GET", "/v1/public/results/{result_token}"),
     OPEN),
    (("GET", "/v1/jobs"), req("GET", "/v1/jobs"), ANY_USER),
    (("GET", "/v1/jobs/{job_id}"), req("GET", "/v1/jobs/{job}"), PRIVATE),
    (("DELETE", "/v1/jobs/{job_id}"), req("DELETE", "/v1/jobs/{fresh_job}"), PRIVATE),
    (("POST", "/v1/jobs/{job_id}/retry"), req("POST", "/v1/jobs/{failed_job}/retry"), PRIVATE),
    (("GET", "/v1/jobs/{job_id}/files/{name}"), req("GET", "/v1/jobs/{job}/files/key-A.pdf"),
     PRIVATE),  # jobs are never shared: a viewer of the paper sees the paper, not the job
]


def test_matrix_covers_every_route() -> None:
    schema = create_app().openapi()
    routes = {(m.upper(), path) for path, ops in schema["paths"].items() for m in ops}
    assert routes == {key for key, _, _ in MATRIX}


def test_authz_matrix(api: Api) -> None:
    ctx = make_ctx(api)
    wrong: list[str] = []
    for (method, path), call, expected in MATRIX:
        for persona, want in zip(PERSONAS, expected, strict=True):
            user = USER_OF[persona]
            h = api.h(user)
            if method == "GET" and path == "/v1/items":
                r = api.client.get("/v1/items", params={"bank": ctx.bank}, headers=h)
            else:
                r = call(ctx, h)
            got = r.status_code
            good = 200 <= got < 300 if want == OK else got == want
            if not good:
                wrong.append(f"{method} {path} as {persona}: {got} (want {want}) {r.text[:120]}")
            if got == 404:
                assert "p1" not in r.text.replace("/p1", "") or "no item" in r.text
                assert r.headers["content-type"].startswith("application/problem+json")
            if got in (401, 403):
                assert r.json()["status"] == got
    assert wrong == []


def test_private_data_never_leaks_into_listings(api: Api) -> None:
    ctx = make_ctx(api)
    for who in ("olga", None):
        h = api.h(who)
        banks = api.client.get("/v1/banks", headers=h).json()["banks"]
        assert ctx.bank not in {b["name"] for b in banks}
        items = api.client.get("/v1/items", params={"q": "private question"}, headers=h).json()
        assert items["items"] == []
    gens = api.client.get("/v1/generators", headers=api.h("olga")).json()["generators"]
    assert ctx.gen not in {g["id"] for g in gens}
    gens = api.client.get("/v1/generators", headers=api.h("vic")).json()["generators"]
    assert ctx.gen in {g["id"] for g in gens}


def test_revoked_and_bad_keys_are_401(api: Api) -> None:
    h = {"Authorization": "Bearer qz_not-a-real-key"}
    r = api.client.get("/v1/banks", headers=h)
    assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
    assert api.client.get("/v1/banks", headers={"Authorization": "Basic abc"}).status_code == 401
    user = api.repo.user_by_name("olga")
    assert user is not None
    key, key_id = svc.issue_key(api.repo, user.id)
    assert api.client.get("/v1/formats", headers={"Authorization": f"Bearer {key}"}).is_success
    api.repo.revoke_key(key_id)
    api.app.state.key_cache = type(api.app.state.key_cache)()  # what 2 s of waiting does
    assert api.client.get("/v1/formats",
                          headers={"Authorization": f"Bearer {key}"}).status_code == 401
