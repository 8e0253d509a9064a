"""Generator pages: the list (topics, parameters), one generator's variants for a seed with
parameters fixed at will, and uploading a YAML generator (errors as ``LINE: message``)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, File, Form, Request, UploadFile
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from quizgen.api.limits import time_boxed
from quizgen.domain.items import Item
from quizgen.errors import QuizgenError
from quizgen.services import generators as gens
from quizgen.web.htmx import targets
from quizgen.web.pages import PageUser, render, repo_of, settings_of
from quizgen.web.variant_view import item_view

router = APIRouter(include_in_schema=False)
VARIANTS_SHOWN = 5
MAX_SOURCE = 200_000


@router.get("/generators", response_class=HTMLResponse)
def generator_list(request: Request, user: PageUser) -> Response:
    infos = gens.listing(repo_of(request), user)
    return render(request, "generators.html.j2", generators=infos, errors=[], source="",
                  visibility="private")


@router.post("/generators", response_class=HTMLResponse)
async def upload(request: Request, user: PageUser,
                 source: Annotated[str, Form(max_length=MAX_SOURCE)] = "",
                 visibility: Annotated[str, Form()] = "private",
                 file: Annotated[UploadFile | None, File()] = None) -> Response:
    """Upload from the text area or a file; refused ones come back with their lines."""
    filename = "generator.yaml"
    if file is not None and file.filename:
        raw = await file.read(MAX_SOURCE + 1)
        filename = file.filename.replace("\\", "/").rsplit("/", 1)[-1][:200] or filename
        source = raw[:MAX_SOURCE + 1].decode("utf-8", "replace")
    if visibility not in ("private", "shared", "public"):
        visibility = "private"
    errors: list[tuple[int, str]] = []
    if not source.strip():
        errors = [(0, "paste the YAML text of a generator or choose a file")]
    elif len(source) > MAX_SOURCE:
        errors = [(0, f"a generator is at most {MAX_SOURCE} characters")]
    else:
        try:
            info = await run_in_threadpool(gens.upload, repo_of(request), user, settings_of(request),
                                           source, filename, visibility)
        except QuizgenError as exc:
            errors = gens.error_lines(exc)
        else:
            return RedirectResponse(f"/generators/{info.id}", status_code=303)
    infos = await run_in_threadpool(gens.listing, repo_of(request), user)
    return render(request, "generators.html.j2", status_code=422, generators=infos,
                  errors=errors, source=source, visibility=visibility)


def _params_from(request: Request, declared: list[dict[str, Any]]
                 ) -> tuple[dict[str, Any], dict[str, str], dict[str, str]]:
    """The fixed parameters of the query (``p.NAME``), as typed values, raw text and errors."""
    fixed: dict[str, Any] = {}
    raw: dict[str, str] = {}
    problems: dict[str, str] = {}
    for p in declared:
        name = str(p.get("name", ""))
        text = request.query_params.get(f"p.{name}", "").strip()
        raw[name] = text
        if not text:
            continue
        if "choices" in p and p["choices"]:
            choices = [str(c) for c in p["choices"]]
            if text not in choices:
                problems[name] = f"one of {', '.join(choices)}"
            else:
                fixed[name] = next(c for c in p["choices"] if str(c) == text)
            continue
        try:
            value = float(text)
        except ValueError:
            problems[name] = "a number"
            continue
        fixed[name] = int(value) if value.is_integer() and "." not in text else value
    return fixed, raw, problems


@router.get("/generators/{gen_id}", response_class=HTMLResponse)
def generator_page(request: Request, gen_id: str, user: PageUser) -> Response:
    """Five variants of ``seed`` (query ``seed``, ``form``, ``p.NAME`` to fix a parameter)."""
    repo, cfg = repo_of(request), settings_of(request)
    gen, doc = gens.resolve(repo, user, gen_id)
    info = gens.info_of(repo, gen, doc)
    declared = list(info.described.get("params", []))
    forms = list(info.described.get("forms", ["mcq"]))
    q = request.query_params
    seed_text = q.get("seed", "1").strip() or "1"
    form = q.get("form", forms[0])
    if form not in forms:
        form = forms[0]
    field_errors: dict[str, str] = {}
    seed = 1
    try:
        seed = int(seed_text)
        if not 0 <= seed < 2**63:
            raise ValueError
    except ValueError:
        field_errors["seed"] = "a whole number from 0 to 2⁶³ − 1"
    fixed, raw, param_errors = _params_from(request, declared)
    items: list[Item] = []
    error = ""
    if not field_errors and not param_errors:
        try:
            _, items = time_boxed(cfg.request_timeout_seconds, gens.generate, repo, user,
                                  gen.id, seed, VARIANTS_SHOWN, form, fixed or None)
        except QuizgenError as exc:
            error = exc.message
    template = "generator_variants.html.j2" if targets(request, "variants") \
        else "generator.html.j2"
    return render(request, template, info=info, declared=declared, forms=forms, form=form,
                  seed=seed_text, raw=raw, field_errors=field_errors,
                  param_errors=param_errors, error=error,
                  variants=[item_view(it, instructor=True) for it in items])
