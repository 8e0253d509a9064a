"""The generator, paper-builder, export and import pages, in process (TestClient on SQLite).

Each page's figures are checked against the service or the API computing the same thing
another way: variants against the generator itself, counts against the bank's items
filtered by hand, warnings and files against the API's export of the same selection.
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any
from urllib.parse import urlencode

import pytest

from tests.integration.conftest import Api

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"
CSRF = re.compile(r'name="csrftoken" value="([^"]+)"')


class Web:
    """An ``Api`` whose client is signed in to the pages as ``user``."""

    def __init__(self, api: Api, user: str, client: Any = None) -> None:
        self.api = api
        self.c = client or api.client
        r = self.c.get("/signin")
        r = self.c.post("/signin", data={"key": api.keys[user], "next": "/",
                                         "csrftoken": self.token(r.text)},
                        follow_redirects=False)
        assert r.status_code == 303, r.text

    @staticmethod
    def token(html: str) -> str:
        m = CSRF.search(html)
        assert m, "no CSRF field on the page"
        return m.group(1)

    def get(self, path: str, **kw: Any) -> Any:
        return self.c.get(path, **kw)

    def finished(self, r: Any, timeout: float = 300) -> str:
        """Where a redirect to a job's page ends once the job is done."""
        import time

        assert r.status_code == 303, r.text[:500]
        url = str(r.headers["location"])
        deadline = time.monotonic() + timeout
        while url.startswith("/jobs/") and time.monotonic() < deadline:
            time.sleep(0.5)
            page = self.c.get(url, follow_redirects=False)
            if page.status_code == 303:
                url = str(page.headers["location"])
            else:
                assert page.status_code == 200 and "failed" not in page.text, re.findall(
                    r'role="alert">([^<]*)', page.text)
        return url

    def post(self, path: str, data: dict[str, Any] | list[tuple[str, str]], *,
             page: str = "/", **kw: Any) -> Any:
        """POST a form as the page ``page`` would (with its CSRF token)."""
        token = self.token(self.c.get(page).text)
        pairs = list(data.items()) if isinstance(data, dict) else list(data)
        pairs.append(("csrftoken", token))
        headers = {"Content-Type": "application/x-www-form-urlencoded", **kw.pop("headers", {})}
        return self.c.post(path, content=urlencode(pairs), headers=headers,
                           follow_redirects=False, **kw)


@pytest.fixture(scope="module")
def web() -> Iterator[Web]:
    from quizgen.db import upgrade

    with tempfile.TemporaryDirectory(prefix="web-tools-") as tmp:
        url = f"sqlite:///{Path(tmp) / 'quizgen.sqlite3'}"
        upgrade(url)
        api = Api(url, Path(tmp))
        with api.client:
            yield Web(api, "alice")
        api.repo.engine.dispose()


def text_of(html: str) -> str:
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html))


# ---------------------------------------------------------------- generators


def test_generator_list_shows_topics_and_parameters(web: Web) -> None:
    from quizgen.generators.registry import list_generators

    html = web.get("/generators").text
    for gen in list_generators():
        assert f'href="/generators/{gen.id}"' in html
        assert gen.topic in html
    row = html[html.index('href="/generators/atwood.acceleration"'):]
    row = row[:row.index("</tr>")]
    assert "m1 0.5–10.0 kg" in text_of(row) and "m2" in row


def test_generator_page_shows_five_variants_of_the_seed(web: Web) -> None:
    from quizgen.generators.registry import get_generator

    gen = get_generator("atwood.acceleration")
    for seed in (7, 8):
        html = web.get(f"/generators/atwood.acceleration?seed={seed}").text
        shown = re.findall(r'<h3>Variant (\d+) <small class="hint">(q-[0-9a-f]+)', html)
        want = [(str(k), gen.generate(seed, k, "mcq").id) for k in range(5)]
        assert shown == want
    item = gen.generate(8, 0, "mcq")
    for opt in item.options:
        if opt.misconception:
            assert f'class="tag misconception">{opt.misconception}<' in html
    assert html.count("<summary>Worked solution</summary>") == 5
    assert html.count("<svg") == 5  # the figure of every variant


def test_fixed_parameters_and_form_and_errors_at_the_field(web: Web) -> None:
    html = web.get("/generators/atwood.acceleration?seed=3&form=numeric&p.m1=9.5").text
    params = re.findall(r"<code>m1 = ([^<]+)</code>", html)
    assert params == ["9.5"] * 5
    assert html.count('<li class="correct">') == 0 and "<strong>Answer:</strong>" in html
    bad = web.get("/generators/atwood.acceleration?seed=-1&p.m2=heavy")
    assert bad.status_code == 200
    assert 'id="seed" name="seed" min="0" value="-1" aria-invalid="true"' in bad.text
    assert "m2 must be a number." in bad.text and "Variant 0" not in bad.text
    fragment = web.get("/generators/atwood.acceleration?seed=4",
                       headers={"HX-Request": "true", "HX-Target": "section#variants"}).text
    assert fragment.lstrip().startswith('<section id="variants"') and "<html" not in fragment


@pytest.mark.parametrize("name", ["bad-syntax.yaml", "bad-expression.yaml"])
def test_upload_errors_read_line_colon_message(web: Web, name: str) -> None:
    from quizgen.errors import QuizgenError
    from quizgen.generators.declarative import load_yaml_generator

    source = (FIXTURES / "generators" / name).read_text()
    with pytest.raises(QuizgenError) as info:
        load_yaml_generator(source, filename=name)
    line = info.value.problems[0].location.line if info.value.problems else info.value.line
    r = web.post("/generators", {"source": source, "visibility": "private"},
                 page="/generators")
    assert r.status_code == 422
    lines = re.findall(r"<li><code>(\d+): ([^<]+)</code></li>", r.text)
    assert lines and int(lines[0][0]) == line and line > 0
    assert name not in lines[0][1]  # the line number alone, not FILE:LINE


def test_upload_a_good_generator_opens_its_page(web: Web) -> None:
    from quizgen.services.generators import builtin

    shipped = builtin("oscillator.period-declarative")
    assert shipped is not None
    source = (Path(__import__("quizgen.generators", fromlist=["x"]).__file__).parent / "yaml"
              / "sho-period.yaml").read_text()
    source = source.replace("id: oscillator.period-declarative", "id: alice.sho-period") \
                   .replace("aliases: [yaml.sho-period]\n", "")
    r = web.c.post("/generators", data={"visibility": "private",
                                        "csrftoken": web.token(web.get("/generators").text)},
                   files={"file": ("sho.yaml", source.encode(), "text/yaml")},
                   follow_redirects=False)
    assert r.status_code == 303, r.text
    page = web.get(r.headers["location"])
    assert page.status_code == 200 and page.text.count('class="instructor variant"') == 5


# ---------------------------------------------------------------- papers


def example_form(**changes: str) -> list[tuple[str, str]]:
    from quizgen.papers.spec import example_spec
    from quizgen.web import paper_form as pf

    f = pf.fields_from_spec(example_spec())
    out: list[tuple[str, str]] = [
        ("title", f.title), ("institution", f.institution), ("course", f.course),
        ("paper_code", f.paper_code), ("duration_minutes", f.duration_minutes),
        ("instructions", f.instructions), ("sets", f.sets), ("seed", f.seed),
        ("vary", f.vary), ("negative", f.negative), ("negative_value", f.negative_value),
        ("shuffle_questions", "on"), ("shuffle_options", "on"),
        ("section_count", str(len(f.sections)))]
    for k, s in enumerate(f.sections):
        p = f"sections-{k}-"
        out += [(p + "title", s.title), (p + "source", s.source), (p + "bank", s.bank),
                (p + "topic", s.topic), (p + "tags", s.tags), (p + "count", s.count),
                (p + "marks", s.marks), (p + "form", s.form)]
        out += [(p + "types", t) for t in s.types]
    return [(k, changes.get(k, v)) for k, v in out]


def test_counts_per_section_follow_the_filters(web: Web) -> None:
    from quizgen.bank.files import load_bank, shipped_banks

    items = next(load_bank(f) for f in shipped_banks()
                 if f.name == "classical-mechanics").items

    def by_hand(topic: str, types: tuple[str, ...] = (), difficulty: int | None = None) -> int:
        return sum(1 for it in items
                   if (it.topic == topic or it.topic.startswith(topic + "/"))
                   and (not types or it.type in types)
                   and (difficulty is None or it.difficulty == difficulty))

    html = web.get("/papers/new").text
    counts = re.findall(r'<output id="count-(\d)"[^>]*>(\d+) items? match<', html)
    assert counts == [
        ("0", str(by_hand("classical-mechanics/constraints", ("single_choice",)))),
        ("1", str(by_hand("classical-mechanics/lagrange", ("single_choice",))))]
    q = [(k, v) for k, v in example_form() if k != "sections-1-types"]
    q.append(("sections-1-difficulty", "2"))
    frag = web.get("/papers/counts", params=q, headers={"HX-Request": "true"}).text
    assert f'id="count-1" class="count" hx-swap-oob="true" aria-live="polite">' \
           f'{by_hand("classical-mechanics/lagrange", difficulty=2)} item' in frag
    gen = dict(example_form())
    gen.update({"sections-0-source": "generator", "sections-0-generator": "atwood.tension"})
    frag = web.get("/papers/counts", params=gen).text
    assert ">variants drawn as needed<" in frag


def test_validation_messages_sit_at_their_field(web: Web) -> None:
    r = web.post("/papers/new", [*dict(example_form(**{"sections-1-count": "0",
                                                       "sets": "40"})).items(),
                                 ("action", "preview")], page="/papers/new")
    assert r.status_code == 422
    assert re.search(r'id="sections-1-count"[^>]*aria-invalid="true" '
                     r'aria-describedby="sections-1-count-error"', r.text)
    assert re.search(r'<p class="field-error" id="sections-1-count-error">[^<]*1', r.text)
    assert re.search(r'<p class="field-error" id="sets-error">[^<]*26', r.text)
    too_many = web.post("/papers/new", [*example_form(**{"sections-0-count": "50"}),
                                        ("action", "preview")], page="/papers/new")
    assert too_many.status_code == 422 and "asks for 50 items but only" in too_many.text


def test_preview_is_set_a_as_students_see_it(web: Web) -> None:
    r = web.post("/papers/new", [*example_form(), ("action", "preview")],
                 headers={"HX-Request": "true", "HX-Target": "section#preview"},
                 page="/papers/new")
    assert r.status_code == 200, r.text[:500]
    html = r.text
    assert html.lstrip().startswith('<section id="preview"') and "SET A" in html
    assert html.count('<article class="question"') == 8
    lowered = html.lower().replace("has exactly one correct option", "")
    for secret in ("correct", "feedback", "misconception", "seed", "key"):
        assert secret not in lowered, secret


def test_build_reopen_copy_rebuild_and_student_links(web: Web) -> None:
    r = web.post("/papers/new", [*example_form(), ("action", "build")], page="/papers/new")
    url = web.finished(r)
    paper_id = url.rsplit("/", 1)[-1]
    page = web.get(url).text
    names = re.findall(r'download="([^"]+)"', page)
    preview = web.post("/papers/new", [*example_form(), ("action", "preview")],
                       page="/papers/new").text
    built = web.get(f"/papers/{paper_id}/files/paper-A.html").text
    main = re.compile(r'<main class="paper">.*?</main>', re.S)
    assert main.findall(preview) == main.findall(built) != []  # the preview is set A
    api_files = web.c.get(f"/v1/papers/{paper_id}", headers=web.api.h("alice")).json()["files"]
    assert sorted(names) == sorted(api_files) and "paper-A.pdf" in names
    pdf = web.get(f"/papers/{paper_id}/files/paper-A.pdf")
    assert pdf.content.startswith(b"%PDF") and pdf.content == web.c.get(
        f"/v1/papers/{paper_id}/files/paper-A.pdf", headers=web.api.h("alice")).content

    assert paper_id in web.get("/papers").text
    reopened = web.get(f"/papers/new?edit={paper_id}").text
    assert 'value="Classical Mechanics: Class Test 1"' in reopened
    assert 'value="Copy of Classical Mechanics: Class Test 1"' in web.get(
        f"/papers/new?copy={paper_id}").text
    again = web.finished(web.post(f"/papers/{paper_id}/rebuild", {}, page=url))
    assert again.startswith("/papers/") and again != url
    new_id = again.rsplit("/", 1)[-1]
    key = "/v1/papers/{}/files/key-A.pdf"
    assert web.c.get(key.format(new_id), headers=web.api.h("alice")).content == \
        web.c.get(key.format(paper_id), headers=web.api.h("alice")).content  # same spec

    made = web.post(f"/papers/{paper_id}/links", {"hours": "2"}, page=url)
    assert made.status_code == 201
    link = re.search(r'id="new-link">[^<]*<a href="(/v1/public/papers/[^"]+)"', made.text)
    assert link
    anonymous = web.api.client.__class__(web.api.app)
    student = anonymous.get(link.group(1))
    assert student.status_code == 200 and "SET A" in student.text
    assert "correct" not in student.text.lower().replace("each question has exactly one "
                                                         "correct option", "")
    revoke = re.search(r'action="(/papers/[^"]+/revoke)"', made.text)
    assert revoke
    assert web.post(revoke.group(1), {}, page=url).status_code == 303
    assert anonymous.get(link.group(1)).status_code == 404
    assert "No student links." in web.get(url).text


def test_another_instructor_gets_404_for_the_paper_pages(web: Web) -> None:
    r = web.post("/papers/new", [*example_form(), ("action", "build")], page="/papers/new")
    url = web.finished(r)
    olga = Web(web.api, "olga", web.api.client.__class__(web.api.app))
    assert olga.get(url).status_code == 404
    assert olga.get(url.replace("/papers/", "/papers/new?copy=")).status_code == 404


# ---------------------------------------------------------------- exports and imports


def test_export_shows_the_capabilities_and_the_apis_warnings_before_the_download(
        web: Web) -> None:
    from quizgen.exporters.registry import exporter_names, get_exporter

    form = web.get("/exports?format=aiken").text
    for name in exporter_names():
        assert f'id="caps-{name}"' in form
    row = form[form.index('id="caps-aiken"'):]
    row = row[:row.index("</tr>")]
    caps = get_exporter("aiken").capabilities
    assert 'class="chosen"' in row and (caps.partial_credit is False) == ('class="no"' in row)

    r = web.post("/exports", {"format": "moodle-xml", "source": "bank",
                              "bank": "classical-mechanics"}, page="/exports")
    page = web.get(web.finished(r)).text
    shown = [re.sub(r"&#3[49];|&quot;", "'", w) for w in
             re.findall(r"<li>([^<]*)</li>", page[page.find('id="export-warnings"'):])]
    api = web.c.post("/v1/exports", json={"bank": "classical-mechanics",
                                          "format": "moodle-xml"},
                     headers=web.api.h("alice")).json()
    assert len(shown) == len(api["warnings"])
    href = re.search(r'id="download" href="([^"]+)"', page)
    assert href
    mine = web.get(href.group(1)).content
    theirs = web.c.get(api["download"], headers=web.api.h("alice")).content
    assert mine == theirs and mine.startswith(b"<?xml")


def test_import_report_comes_before_the_commit(web: Web) -> None:
    c, h = web.c, web.api.h("alice")
    assert c.post("/v1/banks", json={"name": "web-import", "title": "W"},
                  headers=h).status_code == 201
    data = (FIXTURES / "web-quiz.gift").read_bytes()
    r = c.post("/imports", data={"format": "gift", "bank": "web-import",
                                 "csrftoken": web.token(web.get("/imports").text)},
               files={"file": ("web-quiz.gift", data, "text/plain")})
    assert r.status_code == 200, re.findall(r'role="alert"[^>]*>([^<]+)', r.text)
    summary = text_of(r.text[r.text.index('id="import-summary"'):][:600])
    assert "4 items to import (gift), 1 skipped, 0 errors, 1 warning" in summary
    assert "web-quiz.gift:8: a text without an answer block (description)" in r.text
    assert c.get("/v1/banks/web-import", headers=h).json()["items"] == 0  # nothing yet
    commit = re.search(r'action="(/imports/drafts/[^"]+/commit)"', r.text)
    assert commit
    done = web.finished(web.post(commit.group(1), {}, page="/imports"))
    assert "4 added, 0 changed, 0 unchanged; 1 skipped" in web.get(done).text
    assert c.get("/v1/banks/web-import", headers=h).json()["items"] == 4
    assert web.post(commit.group(1), {}, page="/imports").status_code == 404  # used once
