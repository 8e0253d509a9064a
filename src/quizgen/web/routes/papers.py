"""Paper builder pages: saved papers, the spec form (counts per section as you choose, errors
at the field, a preview of set A, build), a built paper's files and its student links."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Form, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from markupsafe import Markup
from starlette.concurrency import run_in_threadpool

from quizgen.bank import service as svc
from quizgen.bank.repository import utcnow
from quizgen.errors import QuizgenError
from quizgen.papers.spec import PaperSpec, Section, example_spec
from quizgen.services import generators as gens
from quizgen.services import papers as pp
from quizgen.web import paper_form as pf
from quizgen.web.htmx import targets
from quizgen.web.pages import PageUser, render, repo_of, settings_of
from quizgen.web.routes.jobs import follow, jobs_of

router = APIRouter(include_in_schema=False)


@router.get("/papers", response_class=HTMLResponse)
def paper_list(request: Request, user: PageUser) -> Response:
    docs = pp.saved(repo_of(request), user)
    return render(request, "papers.html.j2", papers=[pp.public_summary(d) for d in docs])


def _choices(request: Request, user: svc.Principal) -> dict[str, Any]:
    repo = repo_of(request)
    banks = repo.list_banks(user.reader)
    generators = [g for g in gens.listing(repo, user) if g.source == "builtin"]
    return {"banks": banks, "generators": generators, "item_types": pf.ITEM_TYPES,
            "blooms": pf.BLOOMS}


def _counts(request: Request, user: svc.Principal, fields: pf.PaperFields) -> list[str]:
    """What each section could choose from now, as text (a bank it cannot read: a note)."""
    out: list[str] = []
    repo = repo_of(request)
    for sf in fields.sections:
        if sf.source == "generator":
            out.append("variants drawn as needed" if sf.generator else "choose a generator")
            continue
        if not sf.bank:
            out.append("choose a bank")
            continue
        one = pf.PaperFields(sections=[sf])
        data = pf.spec_data(one)["sections"][0]
        data["count"] = 1
        data.pop("ids", None)
        try:
            sec = Section.model_validate(data)
            n = pp.section_counts(repo, user, [sec])[0]
        except QuizgenError as exc:
            out.append(exc.message)
            continue
        except ValueError:
            out.append("—")
            continue
        out.append(f"{n} item{'s' if n != 1 else ''} match")
    return out


def _form_page(request: Request, user: svc.Principal, fields: pf.PaperFields, *,
               errors: dict[str, list[str]] | None = None, preview: str | None = None,
               status_code: int = 200, build_error: str = "") -> Response:
    errors = errors or {}
    headers = None
    if status_code >= 400 and request.headers.get("hx-request") == "true":
        # a preview or build asked by htmx failed: show the whole form with its messages
        headers = {"HX-Retarget": "#main", "HX-Reswap": "outerHTML", "HX-Reselect": "#main"}
    return render(request, "paper_form.html.j2", status_code=status_code, headers=headers,
                  f=fields,
                  errors=errors, section_errors=[pf.section_errors(errors, k)
                                                 for k in range(len(fields.sections))],
                  counts=_counts(request, user, fields),
                  preview=Markup(preview) if preview is not None else None,
                  build_error=build_error, **_choices(request, user))


@router.get("/papers/new", response_class=HTMLResponse)
def new_paper(request: Request, user: PageUser, copy: str = "", edit: str = "") -> Response:
    """The builder, on the example spec, or on a saved paper's spec (``copy``/``edit``)."""
    spec: PaperSpec = example_spec()
    source = copy or edit
    if source:
        saved = pp.spec_of(pp.paper(repo_of(request), user, source))
        if saved is None:
            raise QuizgenError("this paper was built before specs were kept with papers")
        spec = saved
        if copy:
            spec = spec.model_copy(update={"title": f"Copy of {spec.title}"})
    return _form_page(request, user, pf.fields_from_spec(spec))


@router.get("/papers/counts", response_class=HTMLResponse)
def counts(request: Request, user: PageUser) -> Response:
    """htmx: the per-section counts for the form as it stands (out-of-band swaps)."""
    fields = pf.fields_from_form(request.query_params)
    return render(request, "paper_counts.html.j2", counts=_counts(request, user, fields))


@router.post("/papers/new", response_class=HTMLResponse)
async def submit(request: Request, user: PageUser) -> Response:
    form = await request.form()
    fields = pf.fields_from_form(form)
    action = str(form.get("action", "preview"))
    if action == "add_section":
        fields.sections.append(pf.SectionFields(bank=fields.sections[-1].bank
                                                if fields.sections else ""))
        return await run_in_threadpool(_form_page, request, user, fields)
    spec, errors = pf.validate(fields)
    if spec is None:
        return await run_in_threadpool(_form_page, request, user, fields, errors=errors,
                                       status_code=422)
    repo, cfg = repo_of(request), settings_of(request)
    try:
        if action == "build":
            job = await run_in_threadpool(pp.submit_build, repo, user, cfg, jobs_of(request),
                                          spec)
            return await run_in_threadpool(follow, request, job, cfg.job_wait_seconds)
        html = await run_in_threadpool(pp.preview, repo, user, cfg, spec, "A")
    except QuizgenError as exc:
        return await run_in_threadpool(_form_page, request, user, fields, status_code=422,
                                       build_error=exc.message)
    if targets(request, "preview"):
        return render(request, "paper_preview.html.j2", preview=Markup(html))
    return await run_in_threadpool(_form_page, request, user, fields, preview=html)


def _detail(request: Request, user: svc.Principal, paper_id: str, *,
            new_link: str = "", status_code: int = 200) -> Response:
    repo = repo_of(request)
    doc = pp.paper(repo, user, paper_id)
    owner = user.admin or doc.owner_id == user.user_id
    links = pp.links(repo, user, paper_id) if owner else []
    return render(request, "paper.html.j2", status_code=status_code,
                  paper=pp.public_summary(doc), files=repo.doc_file_names(doc.id),
                  has_spec=pp.spec_of(doc) is not None, owner=owner, links=links,
                  new_link=new_link, now=utcnow())


@router.get("/papers/{paper_id}", response_class=HTMLResponse)
def paper_page(request: Request, paper_id: str, user: PageUser) -> Response:
    return _detail(request, user, paper_id)


@router.get("/papers/{paper_id}/files/{name}")
def paper_file(request: Request, paper_id: str, name: str, user: PageUser) -> Response:
    f = pp.file_of(repo_of(request), user, paper_id, name)
    disposition = "inline" if name.endswith((".pdf", ".html")) else "attachment"
    headers = {"Content-Disposition": f'{disposition}; filename="{f.name}"'}
    if name.endswith(".html"):  # the paper's own styles are inline: keep them, run no script
        headers["Content-Security-Policy"] = ("default-src 'none'; style-src 'unsafe-inline'; "
                                              "img-src data:; sandbox")
    return Response(f.content, media_type=f.media_type, headers=headers)


@router.post("/papers/{paper_id}/rebuild")
def rebuild(request: Request, paper_id: str, user: PageUser) -> Response:
    """Build the saved spec again (a new paper: the old one's files are kept as they were)."""
    spec = pp.spec_of(pp.paper(repo_of(request), user, paper_id))
    if spec is None:
        raise QuizgenError("this paper was built before specs were kept with papers")
    cfg = settings_of(request)
    job = pp.submit_build(repo_of(request), user, cfg, jobs_of(request), spec)
    return follow(request, job, cfg.job_wait_seconds)


@router.post("/papers/{paper_id}/links", response_class=HTMLResponse)
def make_link(request: Request, paper_id: str, user: PageUser,
              hours: Annotated[float, Form(gt=0, le=24 * 90)] = 168.0) -> Response:
    token, _ = pp.share(repo_of(request), user, settings_of(request), paper_id, hours)
    return _detail(request, user, paper_id, new_link=f"{pp.LINK_PATH}{token}",
                   status_code=201)


@router.post("/papers/{paper_id}/links/{link_id}/revoke")
def revoke_link(request: Request, paper_id: str, link_id: str, user: PageUser) -> Response:
    pp.revoke(repo_of(request), user, paper_id, link_id)
    return RedirectResponse(f"/papers/{paper_id}#links", status_code=303)
