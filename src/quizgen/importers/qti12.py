"""QTI 1.2 import: Canvas quiz exports (``canvas-qti``), Respondus and plain QTI 1.2 (``qti12``).

Accepts a zip, an unpacked folder (:meth:`Qti12Importer.read_path`) or one assessment XML
file. Question types come from Canvas's ``question_type`` metadata, Blackboard's
``bbmd_questiontype``, or — when neither is present — from the response structure
(``response_lid`` cardinality, ``render_fib`` type, scoring conditions). Canvas types we
cannot hold (calculated, fill-in-multiple-blanks, dropdowns, file upload, text-only) are
skipped and reported with file and line; the rest imports. Formulas come back from Canvas
equation images, inline MathML and ``\\(…\\)`` TeX.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from lxml import etree
from pydantic import ValidationError as PydanticValidationError

from quizgen.domain.items import (
    EssayAnswer,
    EssayItem,
    Item,
    MatchingAnswer,
    MatchingItem,
    MatchPair,
    MultipleChoiceItem,
    NumericAnswer,
    NumericItem,
    Option,
    ShortAnswer,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseAnswer,
    TrueFalseItem,
)
from quizgen.errors import ImportError_, Location, Problem
from quizgen.exporters.common import UsedIds, by_number_template
from quizgen.gc_pause import gc_paused
from quizgen.importers.qti_common import (
    MATHML_NAMESPACES,
    Image,
    MarkdownWriter,
    QtiImportResult,
    collect_images,
    dedupe_id,
    escape_md,
    html_fragment_to_markdown,
    join_blocks,
    line_of,
    parse_float,
)
from quizgen.importers.registry import register
from quizgen.importers.safexml import parse_xml
from quizgen.importers.safezip import (
    DEFAULT_LIMITS,
    Archive,
    FolderArchive,
    SafeZip,
    is_junk,
    is_zip,
    join_member,
)

MEMBER_MAX = DEFAULT_LIMITS.max_member_bytes  # package members: the zip caps apply
UNIT_CLASS = "quizgen-unit"
SOLUTION_LABEL = "solution"  # quizgen's label for the worked solution inside general_fb
CANVAS_TYPES = {
    "multiple_choice_question": "single_choice",
    "multiple_answers_question": "multiple_choice",
    "true_false_question": "true_false",
    "numerical_question": "numeric",
    "short_answer_question": "short_answer",
    "matching_question": "matching",
    "essay_question": "essay",
}
BB_TYPES = {
    "true/false": "true_false",
    "multiple choice": "single_choice",
    "multiple answer": "multiple_choice",
    "matching": "matching",
    "essay": "essay",
    "fill in the blank": "short_answer",
    "numeric": "numeric",
}
_RESPONSES = ("response_lid", "response_str", "response_num", "response_grp", "response_xy")


class Skip(Exception):
    def __init__(self, message: str, line: int = 0) -> None:
        super().__init__(message)
        self.line = line


@lru_cache(maxsize=1024)
def _tag_parts(tag: str) -> tuple[str | None, str]:
    """(namespace, local name) of a Clark-notation tag; cached: a file uses a few dozen tags."""
    if tag.startswith("{"):
        ns, _, local = tag[1:].partition("}")
        return ns or None, local
    return None, tag


def _ln(el: etree._Element) -> str:
    tag = el.tag
    return _tag_parts(tag)[1] if isinstance(tag, str) else ""


def _iter(el: etree._Element, name: str) -> list[etree._Element]:
    """``el`` and its descendants named ``name`` in any namespace (lxml filters them in C)."""
    return list(el.iter("{*}" + name))


def _first(el: etree._Element, name: str) -> etree._Element | None:
    return next(el.iter("{*}" + name), None)


def _inside(el: etree._Element, names: tuple[str, ...], stop: etree._Element) -> bool:
    p = el.getparent()
    while p is not None and p is not stop:
        if _ln(p) in names:
            return True
        p = p.getparent()
    return False


def _unit_text(el: etree._Element) -> str | None:
    """The unit our exporters write as ``<span class="quizgen-unit">unit: …</span>``."""
    if UNIT_CLASS not in (el.get("class") or "").split():
        return None
    text = " ".join("".join(str(t) for t in el.itertext()).split())
    return text[5:].strip() if text.lower().startswith("unit:") else text


_Side = tuple[tuple[Image, ...], int, str | None]  # images, approximated formulas, last unit


def _convert_fragment(fragment: str) -> tuple[str, _Side]:
    """An HTML ``mattext`` as Markdown, with what the conversion found (a pure function)."""
    units: list[str] = []

    def special(el: etree._Element) -> str | None:
        unit = _unit_text(el)
        if unit is None:
            return None
        units.append(unit)
        return ""

    writer = MarkdownWriter(skip=special)
    md = html_fragment_to_markdown(fragment, writer)
    return md, (tuple(writer.images), writer.approx_math, units[-1] if units else None)


_convert_cached = lru_cache(maxsize=4096)(_convert_fragment)
_CACHE_MAX_CHARS = 4096  # longer fragments embed data: images; rarely repeated, large keys


@lru_cache(maxsize=16384)
def _cached_fragment(fragment: str) -> tuple[str, _Side]:
    if UNIT_CLASS not in fragment:  # a unit's digits would land in the side result
        filled = by_number_template(fragment, _convert_cached)
        if filled is not None:
            return filled
    return _convert_cached(fragment)


def _html_fragment(fragment: str) -> tuple[str, _Side]:
    """:func:`_convert_fragment`, cached by the fragment and by its number template for
    generated variants: option texts, feedback and stems recur across thousands of items."""
    if len(fragment) > _CACHE_MAX_CHARS:
        return _convert_fragment(fragment)
    return _cached_fragment(fragment)


@dataclass
class Cond:
    positives: list[tuple[str, str, bool]] = field(default_factory=list)  # respident, value, case
    negatives: list[str] = field(default_factory=list)
    lower: float | None = None
    upper: float | None = None
    other: bool = False
    score: float | None = None
    action: str = "Set"
    feedback: list[str] = field(default_factory=list)
    line: int = 0


def _conditions(item: etree._Element, max_score: float) -> list[Cond]:
    out: list[Cond] = []
    for rc in _iter(item, "respcondition"):
        c = Cond(line=line_of(rc))
        cv = _first(rc, "conditionvar")
        if cv is not None:
            for v in cv.iter():
                name = _ln(v)
                negated = _inside(v, ("not",), cv)
                text = (v.text or "").strip()
                if name == "varequal":
                    if negated:
                        c.negatives.append(text)
                    else:
                        c.positives.append((v.get("respident") or "", text,
                                            (v.get("case") or "No").lower() == "yes"))
                elif name in ("vargte", "vargt") and not negated:
                    c.lower = parse_float(text)
                elif name in ("varlte", "varlt") and not negated:
                    c.upper = parse_float(text)
                elif name == "other":
                    c.other = True
        for sv in _iter(rc, "setvar"):
            text = (sv.text or "").strip()
            c.action = sv.get("action") or "Set"
            c.score = max_score if text.endswith(".max") else parse_float(text)
        c.feedback = [d.get("linkrefid") or "" for d in _iter(rc, "displayfeedback")]
        out.append(c)
    return out


def _metadata(item: etree._Element) -> dict[str, str]:
    meta: dict[str, str] = {}
    im = _first(item, "itemmetadata")
    if im is None:
        return meta
    for f in _iter(im, "qtimetadatafield"):
        label, entry = _first(f, "fieldlabel"), _first(f, "fieldentry")
        if label is not None and entry is not None:
            meta[(label.text or "").strip()] = (entry.text or "").strip()
    for child in im:
        name = _ln(child)
        if name.startswith(("bbmd_", "qmd_")) and (child.text or "").strip():
            meta[name] = (child.text or "").strip()
    return meta


class ItemReader:
    def __init__(self, item: etree._Element, *, where: str, member: str,
                 archive: Archive | None, result: QtiImportResult, shuffle_default: bool) -> None:
        self.item = item
        self.where = where
        self.member = member
        self.archive = archive
        self.result = result
        self.shuffle_default = shuffle_default
        self.unit = ""
        self.writer = MarkdownWriter()

    def html(self, fragment: str) -> str:
        """Markdown for an HTML ``mattext``, replaying the conversion's images and unit."""
        md, (images, approx_math, unit) = _html_fragment(fragment)
        self.writer.images.extend(images)
        self.writer.approx_math += approx_math
        if unit is not None:
            self.unit = unit
        return md

    def material(self, mat: etree._Element | None) -> str:
        """Markdown for one ``material`` (mattext html/plain, mat_formattedtext, MathML)."""
        if mat is None:
            return ""
        parts: list[str] = []
        for el in mat.iter():
            ns, name = _tag_parts(el.tag) if isinstance(el.tag, str) else (None, "")
            if ns in MATHML_NAMESPACES and name == "math":
                parts.append(self.writer.mathml(el))
            elif name in ("mattext", "mat_formattedtext", "matemtext"):
                text = el.text or ""
                kind = (el.get("texttype") or el.get("type") or "text/plain").lower()
                if not text.strip():
                    continue
                if "html" in kind or text.lstrip().startswith("<"):
                    parts.append(self.html(text))
                else:
                    parts.append(escape_md(" ".join(text.split())))
            elif name == "matimage":
                uri = el.get("uri") or ""
                if uri:
                    self.writer.images.append(Image(uri, el.get("label") or "",
                                                    line_of(el)))
        return join_blocks(parts)

    def stem(self, pres: etree._Element) -> str:
        mats = [m for m in _iter(pres, "material")
                if not _inside(m, _RESPONSES + ("material",), pres)]
        return join_blocks([self.material(m) for m in mats])

    def feedbacks(self) -> tuple[dict[str, str], str]:
        """itemfeedback texts by ident, and the worked solution.

        quizgen writes the solution into ``general_fb`` as a material labelled ``solution``
        (older exports: ``solution_fb``); other tools' ``<solution>`` feedback that no answer
        links to is taken as the solution too.
        """
        out: dict[str, str] = {}
        solutions: dict[str, str] = {}
        linked = {f for rc in _iter(self.item, "displayfeedback") for f in [rc.get("linkrefid")]
                  if f}
        for fb in _iter(self.item, "itemfeedback"):
            ident = fb.get("ident") or ""
            materials = [m for m in _iter(fb, "material") if not _inside(m, ("material",), fb)]
            if ident == "general_fb":  # quizgen puts the solution there, labelled
                worked = [m for m in materials if (m.get("label") or "") == SOLUTION_LABEL]
                if worked:
                    solutions[ident] = join_blocks([self.material(m) for m in worked])
                    materials = [m for m in materials if m not in worked]
            mats = [self.material(m) for m in materials]
            text = join_blocks(mats)
            if not text:
                continue
            if ident == "solution_fb" or (_first(fb, "solution") is not None
                                          and ident not in linked):
                solutions[ident] = text
            else:
                out[ident] = text
        return out, join_blocks(list(solutions.values()))

    def read(self, used: set[str]) -> Item:
        item = self.item
        meta = _metadata(item)
        pres = _first(item, "presentation")
        if pres is None:
            raise Skip("item has no presentation", line_of(item))
        qtype = meta.get("question_type", "")
        kind = CANVAS_TYPES.get(qtype)
        if qtype and kind is None:
            raise Skip(f"Canvas question type {qtype!r} is not supported", line_of(item))
        bb = meta.get("bbmd_questiontype", "")
        if kind is None and bb:
            kind = BB_TYPES.get(bb.lower())
            if kind is None:
                raise Skip(f"Blackboard question type {bb!r} is not supported",
                           line_of(item))
        responses = [r for r in pres.iter() if _ln(r) in _RESPONSES]
        if kind is None:
            kind = self.infer(responses)
        points = parse_float(meta.get("points_possible")) or parse_float(
            meta.get("qmd_absolutescore_max"))
        decvar = _first(item, "decvar")
        max_score = parse_float(decvar.get("maxvalue")) if decvar is not None else None
        conds = _conditions(item, max_score or 100.0)
        if max_score is None:
            scores = [c.score for c in conds if c.score is not None and c.score > 0]
            max_score = max(scores) if scores else 100.0
            if kind == "multiple_choice" and any(c.action == "Add" for c in conds):
                max_score = sum(s for s in scores) or 100.0
        percent = decvar is not None and (decvar.get("varname") or "").upper() == "SCORE"
        if points is not None and points > 0:
            marks = points
        elif percent or not max_score:
            marks = 1.0  # SCORE as a percentage (Canvas convention) without points
        else:
            marks = max_score
        fbs, solution = self.feedbacks()
        stem = self.stem(pres)
        ident = item.get("ident") or meta.get("bbmd_asi_object_id") or f"item-{len(used) + 1}"
        kw: dict[str, Any] = {
            "id": dedupe_id(ident, used),
            "stem": stem or (item.get("title") or "(no text)"),
            "marks": marks,
            "explanation": solution,
        }
        self.fbs = fbs
        self.conds = conds
        self.max_score = max_score or 100.0
        self.kw = kw
        self.used_fb: set[str] = set()
        built = self.build(kind, responses)
        images = collect_images(self.writer.images, base=self.member, archive=self.archive,
                                item_id=str(kw["id"]), result=self.result, where=self.where,
                                rewrite=_rewrite_src)
        if images:
            built = built.model_copy(update={"assets": images})
        return built

    def general(self) -> str:
        parts = [self.fbs.get("general_fb", "")]
        for ident, text in self.fbs.items():
            if ident != "general_fb" and ident not in self.used_fb and text not in parts:
                parts.append(text)
        return join_blocks(parts)

    @staticmethod
    def infer(responses: list[etree._Element]) -> str:
        lids = [r for r in responses if _ln(r) == "response_lid"]
        if len(lids) > 1:
            return "matching"
        if lids:
            return "multiple_choice" if (lids[0].get("rcardinality") or "") == "Multiple" \
                else "single_choice"
        if any(_ln(r) == "response_num" for r in responses):
            return "numeric"
        for r in responses:
            fib = _first(r, "render_fib")
            if fib is not None and (fib.get("fibtype") or "") in ("Decimal", "Integer",
                                                                  "Scientific"):
                return "numeric"
        return "short_answer?"

    def labels(self, lid: etree._Element) -> list[tuple[str, str, bool]]:
        out = []
        for lab in _iter(lid, "response_label"):
            mats = [m for m in _iter(lab, "material") if not _inside(m, ("material",), lab)]
            text = join_blocks([self.material(m) for m in mats])
            out.append((lab.get("ident") or "", text, (lab.get("rshuffle") or "") == "No"))
        return out

    def option_feedback(self, ident: str) -> str:
        for c in self.conds:
            if len(c.positives) == 1 and c.positives[0][1] == ident and not c.negatives:
                for f in c.feedback:
                    if f in self.fbs and f not in ("general_fb", "correct_fb",
                                                   "general_incorrect_fb"):
                        self.used_fb.add(f)
                        return self.fbs[f]
        return ""

    def build(self, kind: str, responses: list[etree._Element]) -> Item:
        kw = self.kw
        line = line_of(self.item)
        if kind in ("single_choice", "multiple_choice", "true_false"):
            lids = [r for r in responses if _ln(r) == "response_lid"]
            if not lids:
                raise Skip("choice question without choices", line)
            labels = self.labels(lids[0])
            rc = _first(lids[0], "render_choice")
            shuffle_attr = rc.get("shuffle") if rc is not None else None
            shuffle = self.shuffle_default if shuffle_attr is None else shuffle_attr == "Yes"
            texts = [t.strip().lower() for _, t, _ in labels]
            if kind == "true_false" or (kind == "single_choice" and len(labels) == 2
                                        and set(texts) == {"true", "false"}):
                return self.true_false(labels, texts, kw)
            if kind == "single_choice":
                return self.single(labels, shuffle, kw)
            return self.multiple(labels, shuffle, kw)
        if kind == "numeric":
            return self.numeric(kw)
        if kind in ("short_answer", "short_answer?"):
            values = self.accepted()
            if not values:
                if kind == "short_answer?":
                    return EssayItem(answer=EssayAnswer(), general_feedback=self.general(), **kw)
                raise Skip("short answer without accepted answers", line)
            case = any(c for c in self._case_flags())
            return ShortAnswerItem(answer=ShortAnswer(accepted=values, case_sensitive=case),
                                   general_feedback=self.general(), **kw)
        if kind == "matching":
            return self.matching(responses, kw)
        return EssayItem(answer=EssayAnswer(), general_feedback=self.general(), **kw)

    def _scoring(self) -> list[Cond]:
        return [c for c in self.conds if c.score is not None and c.score > 0]

    def _case_flags(self) -> list[bool]:
        return [case for c in self._scoring() for _, _, case in c.positives]

    def accepted(self) -> list[str]:
        out: list[str] = []
        for c in self._scoring():
            for _, v, _ in c.positives:
                if v and v not in out:
                    out.append(v)
        return out

    def true_false(self, labels: list[tuple[str, str, bool]], texts: list[str],
                   kw: dict[str, Any]) -> Item:
        if set(texts) != {"true", "false"}:
            raise Skip("true/false question whose choices are not True and False",
                       line_of(self.item))
        ids = [i for i, _, _ in labels]
        true_id = ids[texts.index("true")]
        false_id = ids[texts.index("false")]
        best = self._best()
        if best is None:
            raise Skip("true/false question without a correct answer", line_of(self.item))
        return TrueFalseItem(answer=TrueFalseAnswer(value=best == true_id),
                             feedback_true=self.option_feedback(true_id),
                             feedback_false=self.option_feedback(false_id),
                             general_feedback=self.general(), **kw)

    def _values(self) -> dict[str, float]:
        """Score percentage per label ident from single-varequal conditions."""
        out: dict[str, float] = {}
        for c in self.conds:
            if c.score is None or len(c.positives) != 1 or c.negatives:
                continue
            ident = c.positives[0][1]
            pct = 100.0 * c.score / self.max_score
            out[ident] = out.get(ident, 0.0) + pct if c.action == "Add" else pct
        return out

    def _best(self) -> str | None:
        vals = self._values()
        pos = {k: v for k, v in vals.items() if v > 0}
        return max(pos, key=lambda k: pos[k]) if pos else None

    def _drop_empty(self, labels: list[tuple[str, str, bool]],
                    correct: set[str]) -> list[tuple[str, str, bool]]:
        keep = [lab for lab in labels if lab[1].strip() or lab[0] in correct]
        if len(keep) < len(labels):
            self.result.problems.append(Problem(
                f"{len(labels) - len(keep)} empty wrong answer(s) dropped",
                Location(self.where, line_of(self.item)), "warning"))
        if any(not t.strip() for _, t, _ in keep):
            raise Skip("a correct answer has no text", line_of(self.item))
        return keep

    def single(self, labels: list[tuple[str, str, bool]], shuffle: bool,
               kw: dict[str, Any]) -> Item:
        best = self._best()
        if best is None:
            raise Skip("multiple-choice question without a correct answer",
                       line_of(self.item))
        vals = self._values()
        labels = self._drop_empty(labels, {best})
        options = []
        for ident, text, fixed in labels:
            frac = vals.get(ident)
            wrong_frac = max(-100.0, round(frac, 6)) if ident != best and frac and frac < 0 \
                else None
            options.append(Option(text=text or "(empty)", correct=ident == best,
                                  fraction=wrong_frac, fixed_position=fixed,
                                  feedback=self.option_feedback(ident)))
        return SingleChoiceItem(options=options, shuffle=shuffle, general_feedback=self.general(),
                                **kw)

    def multiple(self, labels: list[tuple[str, str, bool]], shuffle: bool,
                 kw: dict[str, Any]) -> Item:
        combo = [c for c in self._scoring() if len(c.positives) > 1 or c.negatives]
        fractions: dict[str, float] = {}
        if combo:
            correct = {v for _, v, _ in combo[0].positives}
        else:
            vals = self._values()
            correct = {k for k, v in vals.items() if v > 0}
            total = sum(v for v in vals.values() if v > 0) or 100.0
            fractions = {k: 100.0 * v / total for k, v in vals.items()}
        if not correct:
            raise Skip("multiple-answer question without correct answers",
                       line_of(self.item))
        labels = self._drop_empty(labels, correct)
        n = len(correct)
        default = {i: (100.0 / n if i in correct else -100.0 / n) for i, _, _ in labels}
        explicit = bool(fractions) and any(abs(fractions.get(i, 0.0) - d) > 1e-4
                                           for i, d in default.items())
        options = []
        for ident, text, fixed in labels:
            frac = None
            if explicit:
                f = fractions.get(ident, 0.0)
                frac = round(f, 6) if ident in correct else max(-100.0, min(0.0, round(f, 6)))
            options.append(Option(text=text or "(empty)", correct=ident in correct,
                                  fraction=frac, fixed_position=fixed,
                                  feedback=self.option_feedback(ident)))
        return MultipleChoiceItem(options=options, shuffle=shuffle,
                                  general_feedback=self.general(), **kw)

    def numeric(self, kw: dict[str, Any]) -> Item:
        scoring = self._scoring()
        if not scoring:
            raise Skip("numerical question without a correct answer", line_of(self.item))
        c = _best_numeric(scoring)
        if len(scoring) > 1:
            self.result.problems.append(Problem(
                f"numerical question with {len(scoring)} accepted answers: kept the one that "
                "covers most of the others", Location(self.where, line_of(self.item)),
                "warning"))
        exact = parse_float(c.positives[0][1]) if c.positives else None
        lo, hi = c.lower, c.upper
        if exact is None and lo is not None and hi is not None:
            exact = (lo + hi) / 2.0
        if exact is None:
            raise Skip("numerical answer is not a number", c.line)
        tol = 0.0
        if lo is not None:
            tol = max(tol, exact - lo)
        if hi is not None:
            tol = max(tol, hi - exact)
        tol = round(tol, 12)
        answer = NumericAnswer(value=exact, tolerance_abs=tol or None, unit=self.unit)
        return NumericItem(answer=answer, general_feedback=self.general(), **kw)

    def matching(self, responses: list[etree._Element], kw: dict[str, Any]) -> Item:
        lids = [r for r in responses if _ln(r) == "response_lid"]
        pairs: list[MatchPair] = []
        used_targets: set[str] = set()
        all_labels: dict[str, str] = {}
        prompts = [join_blocks([self.material(m) for m in lid if _ln(m) == "material"])
                   for lid in lids]
        stem = str(kw["stem"])
        if prompts and all(p and ("\\[" + p + "]") in stem for p in prompts):
            raise Skip("fill-in-multiple-blanks question is not supported",
                       line_of(self.item))
        for lid, prompt in zip(lids, prompts, strict=True):
            labels = {i: t for i, t, _ in self.labels(lid)}
            all_labels.update(labels)
            rid = lid.get("ident") or ""
            target = next((v for c in self._scoring() for r, v, _ in c.positives if r == rid),
                          None)
            if target is None or not labels.get(target) or not prompt:
                self.result.problems.append(Problem(
                    "matching pair without prompt or answer text dropped",
                    Location(self.where, line_of(lid)), "warning"))
                continue
            pairs.append(MatchPair(prompt=prompt, match=labels[target]))
            used_targets.add(target)
        used_texts = {p.match for p in pairs}
        distractors = []
        for ident, text in all_labels.items():
            if ident not in used_targets and text and text not in used_texts \
                    and text not in distractors:
                distractors.append(text)
        rc = _first(lids[0], "render_choice") if lids else None
        shuffle = self.shuffle_default if rc is None or rc.get("shuffle") is None else \
            rc.get("shuffle") == "Yes"
        return MatchingItem(answer=MatchingAnswer(pairs=pairs, distractors=distractors),
                            shuffle=shuffle, general_feedback=self.general(), **kw)


def _interval(c: Cond) -> tuple[float, float] | None:
    exact = parse_float(c.positives[0][1]) if c.positives else None
    lo = c.lower if c.lower is not None else exact
    hi = c.upper if c.upper is not None else exact
    if lo is None or hi is None:
        return None
    return min(lo, hi, exact if exact is not None else lo), max(lo, hi,
                                                                exact if exact is not None else hi)


def _best_numeric(conds: list[Cond]) -> Cond:
    """Among alternative numerical answers, the one whose range holds most others' centres."""
    ivs = [(_interval(c), c) for c in conds]
    centres = [(iv[0] + iv[1]) / 2 for iv, _ in ivs if iv is not None]

    def rank(pair: tuple[tuple[float, float] | None, Cond]) -> tuple[int, float]:
        iv = pair[0]
        if iv is None:
            return (-1, 0.0)
        return (sum(iv[0] <= x <= iv[1] for x in centres), iv[1] - iv[0])

    best = max(ivs, key=rank)  # max keeps the first of equal ranks
    return best[1]


def _rewrite_src(src: str) -> str:
    for token in ("$IMS-CC-FILEBASE$", "$IMS_CC_FILEBASE$"):
        if src.startswith(token):
            return "web_resources" + unquote(src[len(token):])
    if src.startswith("$IMS_CC_FILE_BASE$"):
        return unquote(src[len("$IMS_CC_FILE_BASE$"):]).lstrip("/")
    return unquote(src) if "%" in src else src


@gc_paused()
def _read_assessment(root: etree._Element, *, where: str, member: str, archive: Archive | None,
                     result: QtiImportResult, used: set[str], shuffle_default: bool) -> int:
    """Items of one ``questestinterop`` document; returns how many items it held."""
    items = _iter(root, "item")
    for item in items:
        reader = ItemReader(item, where=where, member=member, archive=archive, result=result,
                            shuffle_default=shuffle_default)
        try:
            result.items.append(reader.read(used))
        except Skip as exc:
            result.skipped += 1
            result.problems.append(Problem(f"item skipped: {exc}",
                                           Location(where, exc.line or line_of(item)),
                                           "warning"))
        except PydanticValidationError as exc:
            result.skipped += 1
            err = exc.errors()[0] if exc.errors() else {"msg": "invalid", "loc": ()}
            loc = ".".join(str(x) for x in err.get("loc", ()))
            result.problems.append(Problem(
                f"item skipped: not a valid item ({loc + ': ' if loc else ''}{err['msg']})",
                Location(where, line_of(item)), "warning"))
        except ValueError as exc:
            result.skipped += 1
            lines = str(exc).splitlines()
            result.problems.append(Problem(
                f"item skipped: not a valid item ({lines[-1].strip() if lines else 'invalid'})",
                Location(where, line_of(item)), "warning"))
        if reader.writer.approx_math:
            result.problems.append(Problem(
                f"{reader.writer.approx_math} MathML formula(s) converted to TeX approximately",
                Location(where, line_of(item)), "info"))
    return len(items)


def _check_root(root: etree._Element, where: str) -> None:
    if _ln(root) != "questestinterop":
        raise ImportError_(f"{where}: not a QTI 1.2 document (root <{_ln(root)}>)")


class Qti12Importer:
    def __init__(self, name: str, description: str) -> None:
        self.name = name
        self.description = description

    def read(self, data: bytes, *, filename: str) -> QtiImportResult:
        if is_zip(data):
            return self.read_archive(SafeZip(data, filename=filename))
        result = QtiImportResult()
        root = parse_xml(data, filename=filename)
        _check_root(root, filename)
        n = _read_assessment(root, where=filename, member=Path(filename).name, archive=None,
                             result=result, used=UsedIds(), shuffle_default=True)
        if not n:
            raise ImportError_(f"{filename}: the QTI 1.2 document holds no items")
        return result

    def read_path(self, path: Path) -> QtiImportResult:
        if path.is_dir():
            return self.read_archive(FolderArchive(path))
        return self.read(path.read_bytes(), filename=str(path))

    def read_archive(self, archive: Archive) -> QtiImportResult:
        result = QtiImportResult()
        used: set[str] = UsedIds()
        members = [n for n in archive.names() if not is_junk(n)
                   and n.lower().endswith((".xml", ".qti", ".dat"))
                   and n.rsplit("/", 1)[-1] not in ("imsmanifest.xml", "assessment_meta.xml")]
        if "imsmanifest.xml" in archive:
            man = parse_xml(archive.read("imsmanifest.xml"), filename="imsmanifest.xml")
            listed: list[str] = []
            for res in man.iter():
                if _ln(res) == "file" and res.get("href"):
                    m = join_member("", res.get("href") or "")
                    if m and m in members and m not in listed:
                        listed.append(m)
            members = listed + [m for m in members if m not in listed]
        total = 0
        for member in members:
            where = f"{archive.label}!{member}"
            data = archive.read(member)
            if b"questestinterop" not in data[:4096] and b"questestinterop" not in data:
                continue
            root = parse_xml(data, filename=where, max_bytes=MEMBER_MAX)
            if _ln(root) != "questestinterop":
                continue
            shuffle = _canvas_shuffle(archive, member)
            total += _read_assessment(root, where=where, member=member, archive=archive,
                                      result=result, used=used, shuffle_default=shuffle)
        if not total:
            raise ImportError_(f"{archive.label}: no QTI 1.2 items found in the package")
        return result


def _canvas_shuffle(archive: Archive, member: str) -> bool:
    """Canvas keeps answer shuffling per quiz in ``assessment_meta.xml`` beside the file."""
    meta = join_member(member, "assessment_meta.xml")
    if meta is None or meta not in archive:
        return True
    root = parse_xml(archive.read(meta), filename=meta)
    el = _first(root, "shuffle_answers")
    return el is None or (el.text or "").strip().lower() != "false"


QTI12 = register(Qti12Importer("qti12", "IMS QTI 1.2 assessment (xml) or package (zip/folder)"))
CANVAS = register(Qti12Importer("canvas-qti", "Canvas quiz export (QTI 1.2 zip or folder)"))
