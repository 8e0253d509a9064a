"""Schema validation for QTI tests through ``shared/schemas/validate.py`` (loaded in-process).

The script is loaded once per session so each schema compiles once (QTI 3.0 takes seconds).
``check_files`` returns ``{name: (status, errors)}`` with status ``ok | invalid | skip``,
exactly what ``python validate.py FILE_OR_ZIP`` prints.
"""

from __future__ import annotations

import importlib.util
import io
import sys
import zipfile
from functools import lru_cache
from types import ModuleType
from typing import Any

from tests.support import SHARED, require

VALIDATE_PY = SHARED / "schemas" / "validate.py"


@lru_cache(maxsize=1)
def _module() -> tuple[ModuleType, Any]:
    spec = importlib.util.spec_from_file_location("quizgen_shared_validate", VALIDATE_PY)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod, mod.Validators()


def need_validator() -> None:
    require(VALIDATE_PY.is_file(), f"schema validator not found at {VALIDATE_PY}")


def check_bytes(name: str, data: bytes) -> tuple[str, list[Any]]:
    mod, validators = _module()
    res = mod.check_bytes(name, data, validators, 20)
    return res.status, res.errors


def check_zip(data: bytes) -> dict[str, tuple[str, list[Any]]]:
    """Every ``.xml``/``.qti`` member of a zip, as validate.py checks a zip argument."""
    out: dict[str, tuple[str, list[Any]]] = {}
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        for info in zf.infolist():
            if info.is_dir() or not info.filename.lower().endswith((".xml", ".qti")):
                continue
            out[info.filename] = check_bytes(info.filename, zf.read(info))
    return out


def assert_zip_valid(data: bytes, *, may_skip: tuple[str, ...] = ()) -> dict[str, str]:
    """All XML members OK; only members whose basename is in ``may_skip`` may be SKIP."""
    results = check_zip(data)
    assert results, "no XML members in the package"
    bad = {}
    for name, (status, errors) in results.items():
        base = name.rsplit("/", 1)[-1]
        if status == "ok" or (status == "skip" and base in may_skip):
            continue
        bad[name] = (status, errors[:5])
    assert not bad, f"schema check failed: {bad}"
    return {n: s for n, (s, _) in results.items()}


# --- goldens for zip packages (members compared one by one, independent of zlib) -------------


def check_zip_golden(folder: str, data: bytes,
                     skip: tuple[str, ...] = ("media/", "web_resources/")) -> None:
    """Compare a package with ``tests/golden/exporters/<folder>/`` member by member; rewrite the
    folder when ``QUIZGEN_UPDATE_GOLDENS=1``. Figure files (another module's output) are left
    out: their presence is tested, their bytes belong to the SVG renderer's tests."""
    import difflib
    import os
    import shutil
    from pathlib import Path

    root = Path(__file__).resolve().parent / "golden" / "exporters" / folder
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        members = {i.filename: zf.read(i) for i in zf.infolist()
                   if not i.is_dir() and not i.filename.startswith(skip)}
    if os.environ.get("QUIZGEN_UPDATE_GOLDENS") == "1":
        if root.exists():
            shutil.rmtree(root)
        for name, body in members.items():
            path = root / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(body)
        return
    assert root.is_dir(), f"golden {root} missing: run with QUIZGEN_UPDATE_GOLDENS=1"
    expected = {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*")
                if p.is_file()}
    assert sorted(expected) == sorted(members), "package members differ from the golden"
    for name, body in members.items():
        if body != expected[name]:
            diff = "\n".join(list(difflib.unified_diff(
                expected[name].decode("utf-8", "replace").splitlines(),
                body.decode("utf-8", "replace").splitlines(), "golden", "now", lineterm=""))[:40])
            raise AssertionError(f"{folder}/{name} differs from its golden file:\n{diff}")


# --- semantic projection for round trips ------------------------------------------------------


def _html(text: str, *, inline: bool = False, canvas: bool = False) -> str:
    from quizgen.markup import to_html

    if canvas:  # Canvas equation images carry no display flag
        return to_html(text, lambda tex, display: f"<m>{tex}</m>", inline=inline)
    return to_html(text, lambda tex, display: f"<m d={display}>{tex}</m>", inline=inline)


def semantic(item: Any, fmt: str) -> dict[str, Any]:
    """What format ``fmt`` is documented to hold of ``item``, in a comparable form.

    Text is compared as rendered HTML (Markdown has many spellings of the same text), with
    option references printed as the letters of the item's own order: an importer turns a
    letter of a question that keeps its order into the reference that prints it.
    """
    from quizgen.domain.option_refs import item_has_refs, with_letters

    if item_has_refs(item):
        item = with_letters(item)
    canvas = fmt == "canvas-qti"
    v2 = fmt in ("qti21", "qti30")

    def h(text: str, inline: bool = False) -> str:
        return _html(text, inline=inline, canvas=canvas)

    general, solution = item.general_feedback.strip(), item.explanation.strip()
    if canvas:
        general, solution = "\n\n".join(t for t in (general, solution) if t), ""
    out: dict[str, Any] = {
        "id": item.id, "type": item.type, "stem": h(item.stem), "marks": round(item.marks, 6),
        "general": h(general), "solution": h(solution),
    }
    if v2:
        out["language"] = item.language
    if item.type in ("single_choice", "multiple_choice"):
        out["shuffle"] = item.shuffle
        opts = []
        if item.type == "multiple_choice":
            fracs = [round(f, 4) for f in item.fractions()]
            if canvas:
                n = sum(o.correct for o in item.options)
                fracs = [round(100 / n if o.correct else -100 / n, 4) for o in item.options]
        else:
            penalty = 100.0 * item.negative_marks / item.marks if item.marks else 0.0
            fracs = []
            for o in item.options:
                if o.correct:
                    fracs.append(100.0)
                elif canvas:
                    fracs.append(0.0)
                elif v2:
                    neg = o.fraction is not None and o.fraction < 0
                    fracs.append(round(o.fraction, 4) if neg else None)
                else:
                    fracs.append(round(o.fraction if o.fraction is not None else -penalty, 4))
            if v2:
                out["negative_marks"] = round(item.negative_marks, 6)
        for o, f in zip(item.options, fracs, strict=True):
            opts.append((h(o.text, True), o.correct, f, h(o.feedback), o.fixed_position))
        out["options"] = opts
    elif item.type == "true_false":
        out["answer"] = item.answer.value
        out["fb"] = (h(item.feedback_true), h(item.feedback_false))
    elif item.type == "numeric":
        a = item.answer  # every QTI flavour scores by bounds: the tolerance comes back absolute
        tol = (round(a.tolerance(), 9) or None, None)
        out["answer"] = (a.value, tol, a.unit)
    elif item.type == "short_answer":
        out["answer"] = (list(item.answer.accepted), item.answer.case_sensitive)
    elif item.type == "matching":
        a = item.answer
        if canvas:  # Canvas matching sides are plain text (the exporter warns)
            from quizgen.markup import to_plain as m
        else:
            def m(text: str) -> str:
                return h(text, True)
        out["pairs"] = [(m(p.prompt), m(p.match)) for p in a.pairs]
        matches = {p.match for p in a.pairs}
        out["distractors"] = [m(d) for d in a.distractors if d not in matches]
        out["shuffle"] = item.shuffle
    elif item.type == "essay" and v2:
        out["answer"] = (h(item.answer.grader_info), item.answer.response_template)
    return out


# --- QTI 2.1 / 3.0 referential integrity ------------------------------------------------------


def _v2name(el: Any) -> str:
    from lxml import etree

    name = etree.QName(el).localname
    if name.startswith("qti-"):
        head, *rest = name[4:].split("-")
        name = head + "".join(r.capitalize() for r in rest)
    return name


def _v2attr(el: Any, name: str) -> str | None:
    import re as _re

    return el.get(name) or el.get(_re.sub(r"([A-Z])", r"-\1", name).lower())


def v2_integrity(data: bytes) -> list[str]:
    """Problems with a QTI 2.x/3.0 package's references (empty list = consistent).

    Checks: every interaction's responseIdentifier is declared; every variable/outcome
    used in response processing and modal feedback is declared; every manifest href and
    file exists in the zip; every dependency names a resource; every assessmentItemRef
    href exists.
    """
    import posixpath

    from lxml import etree

    problems: list[str] = []
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        names = set(zf.namelist())
        docs = {n: etree.fromstring(zf.read(n)) for n in names if n.endswith(".xml")}
    man = docs.get("imsmanifest.xml")
    if man is None:
        return ["no imsmanifest.xml"]
    res_ids = set()
    for res in man.iter("{*}resource"):
        res_ids.add(res.get("identifier"))
        for href in [res.get("href")] + [f.get("href") for f in res.iter("{*}file")]:
            if href and href not in names:
                problems.append(f"manifest href {href!r} not in the zip")
    for dep in man.iter("{*}dependency"):
        if dep.get("identifierref") not in res_ids:
            problems.append(f"dependency {dep.get('identifierref')!r} names no resource")
    for name, root in docs.items():
        kind = _v2name(root)
        if kind == "assessmentTest":
            for ref in root.iter():
                if isinstance(ref.tag, str) and _v2name(ref) == "assessmentItemRef":
                    target = posixpath.normpath(posixpath.join(posixpath.dirname(name),
                                                               _v2attr(ref, "href") or ""))
                    if target not in names:
                        problems.append(f"{name}: item ref {target!r} missing")
        if kind != "assessmentItem":
            continue
        declared = {_v2attr(d, "identifier") for d in root
                    if isinstance(d.tag, str) and _v2name(d) in ("responseDeclaration",
                                                                 "outcomeDeclaration")}
        responses = {_v2attr(d, "identifier") for d in root
                     if isinstance(d.tag, str) and _v2name(d) == "responseDeclaration"}
        for el in root.iter():
            if not isinstance(el.tag, str):
                continue
            n = _v2name(el)
            rid = _v2attr(el, "responseIdentifier")
            if n.endswith("Interaction") and rid not in responses:
                problems.append(f"{name}: {n} responseIdentifier {rid!r} not declared")
            if n in ("variable", "setOutcomeValue", "mapResponse", "correct"):
                if _v2attr(el, "identifier") not in declared:
                    problems.append(f"{name}: {n} {_v2attr(el, 'identifier')!r} not declared")
            if n == "modalFeedback" and _v2attr(el, "outcomeIdentifier") not in declared:
                problems.append(f"{name}: modal feedback outcome not declared")
            if n == "img":
                src = posixpath.normpath(posixpath.join(posixpath.dirname(name), el.get("src")))
                if src not in names:
                    problems.append(f"{name}: image {src!r} missing")
    return problems
