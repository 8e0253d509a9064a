"""Numbers as people write them and as an LMS scores them, over what quizgen ships (the banks
and generator variants): keys at the item's significant figures with a real minus sign and a
rounded tolerance; solutions without surplus digits; every exporter's answer fields short,
positional and never narrower than the item's own window; no float noise anywhere."""

from __future__ import annotations

import csv
import io
import re
import zipfile
from decimal import Decimal
from typing import Any

import pytest
from lxml import etree
from tests.fixtures.export_items import export_bytes
from tests.fixtures.shipped_items import shipped_items, shipped_paper_specs

from quizgen.assemble import answer_key, assemble
from quizgen.domain import Item, NumericItem
from quizgen.generators.registry import get_generator
from quizgen.papers.build import keys_csv, resolve_candidates
from quizgen.papers.spec import load_spec
from quizgen.symbolic.numeric import round_sig

MINUS = "\u2212"
_SUP = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
# a shown number: optional sign, digits, optional "× 10ⁿ"
SHOWN = re.compile(r"(?<![\w.])([-−]?)(\d+(?:\.\d+)?)(?: × 10([⁻]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+))?(?![\w.])")


def sig_digits(mantissa: str) -> int:
    """Significant figures of a written decimal (trailing zeros after a point count)."""
    digits = mantissa.lstrip("-−").replace(".", "").lstrip("0")
    if "." not in mantissa:
        digits = digits.rstrip("0")
    return max(1, len(digits))


def shown_value(m: re.Match[str]) -> float:
    value = float(m.group(2)) * (10.0 ** int(m.group(3).translate(_SUP)) if m.group(3) else 1.0)
    return -value if m.group(1) else value


def numeric_items() -> list[NumericItem]:
    return [i for i in shipped_items() if isinstance(i, NumericItem)]


def check_key_text(item: NumericItem, key: str, key_value: str) -> None:
    a = item.answer
    sig = a.sig_figs or 3
    first = SHOWN.match(key)
    assert first is not None, key
    digits = sig_digits(first.group(2))  # the item's figures, no more ("540" may hold 3)
    assert digits == sig if "." in first.group(2) else digits <= sig, (item.id, key)
    assert shown_value(first) == pytest.approx(round_sig(a.value, sig), rel=1e-9), key
    if a.value < 0:
        assert key.startswith(MINUS), key  # a real minus sign, not a hyphen
    assert "-" not in key_value, key_value
    tol = re.search(r"\(± (.+?)\)", key_value)
    if a.tolerance():
        assert tol is not None, key_value
        m = SHOWN.match(tol.group(1))
        assert m is not None and sig_digits(m.group(2)) <= 2, key_value
        assert shown_value(m) == pytest.approx(a.tolerance(), rel=0.5), key_value


def test_keys_show_the_items_significant_figures() -> None:
    items = numeric_items()
    assert len(items) > 100 and any(i.answer.value < 0 for i in items)
    for item in items:
        check_key_text(item, *answer_key(item))


@pytest.mark.parametrize("spec_path", shipped_paper_specs(), ids=lambda p: p.stem)
def test_paper_keys_show_significant_figures(spec_path: Any) -> None:
    spec = load_spec(spec_path)
    candidates, _ = resolve_candidates(spec)
    paper = assemble(spec, candidates)
    seen = 0
    for pset in paper.sets:
        for q in pset.questions:
            if isinstance(q.item, NumericItem):
                check_key_text(q.item, q.key, q.key_value)
                seen += 1
    rows = list(csv.DictReader(io.StringIO(keys_csv(paper))))
    for row in rows:  # the keys file: no float noise, no hyphen for a minus
        for m in SHOWN.finditer(row["answer"]):
            assert sig_digits(m.group(2)) <= 5, row
    if spec_path.stem == "end-term-mixed":
        assert seen, "the end-term paper has numeric questions"


def _allowed_in_solution(item: Item) -> int:
    """Figures a solution may show: the answer's, plus one guard digit in working."""
    sig = item.answer.sig_figs if isinstance(item, NumericItem) else None
    if sig is None and item.variant is not None:
        gen = get_generator(item.variant.generator)
        if "numeric" in gen.forms:
            twin = gen.generate(item.variant.seed, item.variant.index, "numeric")
            sig = twin.answer.sig_figs if isinstance(twin, NumericItem) else None
    return (sig or 3) + 1


def test_solutions_and_feedback_show_no_surplus_digits() -> None:
    """Numbers in worked solutions and feedback carry at most one guard digit beyond the
    answer's figures, unless they are data the stem gives."""
    for item in shipped_items():
        allowed = _allowed_in_solution(item)
        texts = [item.explanation, item.general_feedback,
                 *(o.feedback for o in getattr(item, "options", []) or [])]
        for text in texts:
            for m in SHOWN.finditer(text or ""):
                if sig_digits(m.group(2)) > allowed:
                    assert m.group(2) in item.stem, (item.id, m.group(0), text)


# -- every exporter's answer fields ----------------------------------------------------------


def _files(data: bytes) -> dict[str, bytes]:
    if data[:2] != b"PK":
        return {"": data}
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        return {n: z.read(n) for n in z.namelist() if n.endswith(".xml")}


def _local(el: Any) -> str:
    return etree.QName(el).localname


def machine_fields(fmt: str, data: bytes, items: list[NumericItem]) -> dict[str, dict[str, str]]:
    """Per item id: the numbers the format's reader scores with, as written."""
    out: dict[str, dict[str, str]] = {}
    if fmt == "gift":
        text = data.decode("utf-8")
        for m in re.finditer(r"^::(.+?)::.*?\{\n\t#([^:\n]+):?([^\n]*)\n", text, re.M | re.S):
            out[m.group(1).replace("\\", "")] = {"key": m.group(2), "tol": m.group(3)}
    elif fmt == "blackboard":
        rows = [r.split("\t") for r in data.decode("utf-8").splitlines() if r.startswith("NUM\t")]
        for item, row in zip(items, rows, strict=True):
            out[item.id] = {"key": row[2], "tol": row[3] if len(row) > 3 else ""}
    elif fmt == "moodle-xml":
        root = etree.fromstring(data)
        for q in root.iter("question"):
            if q.get("type") == "numerical":
                out[q.findtext("idnumber") or ""] = {
                    "key": q.findtext("answer/text") or "", "tol": q.findtext("answer/tolerance") or ""}
    else:
        for _name, blob in _files(data).items():
            root = etree.fromstring(blob)
            for el in root.iter():
                if not isinstance(el.tag, str):
                    continue
                name = _local(el)
                if name in ("item",) and el.find(".//{*}render_fib[@fibtype='Decimal']") is not None:
                    f = {_local(v): (v.text or "") for v in el.iter()
                         if isinstance(v.tag, str) and _local(v) in ("varequal", "vargte", "varlte")}
                    out[el.get("ident") or ""] = {"key": f.get("varequal", ""),
                                                  "lower": f.get("vargte", ""),
                                                  "upper": f.get("varlte", "")}
                if name in ("assessmentItem", "qti-assessment-item"):
                    decl = [d for d in el.iter() if isinstance(d.tag, str)
                            and _local(d) in ("responseDeclaration", "qti-response-declaration")
                            and d.get("base-type", d.get("baseType")) == "float"]
                    if not decl:
                        continue
                    values = [v.text or "" for v in decl[0].iter() if isinstance(v.tag, str)
                              and _local(v) in ("value", "qti-value")]
                    bound = {_local(c).removeprefix("qti-"): "".join(b.text or "" for b in c.iter()
                                                                   if _local(b).endswith("ase-value"))
                             for c in el.iter() if isinstance(c.tag, str)
                             and _local(c) in ("gte", "lte", "qti-gte", "qti-lte")}
                    out[el.get("identifier") or ""] = {"key": values[0] if values else "",
                                                       "lower": bound.get("gte", ""),
                                                       "upper": bound.get("lte", "")}
    return out


NUMERIC_FORMATS = ["gift", "moodle-xml", "blackboard", "qti12", "canvas-qti", "qti21", "qti30"]


@pytest.mark.parametrize("fmt", NUMERIC_FORMATS)
def test_answer_fields_are_short_positional_and_cover_the_window(fmt: str) -> None:
    items = numeric_items()
    data, _ = export_bytes(fmt, list(items))
    fields = machine_fields(fmt, data, items)
    assert len(fields) == len(items), (len(fields), len(items))
    for item in items:
        a = item.answer
        sig = a.sig_figs or 3
        v = Decimal(repr(a.value))
        # the window as the author wrote it (decimal) and as floats compute it: cover both
        exact = max(Decimal(repr(a.tolerance_abs or 0.0)),
                    Decimal(repr(a.tolerance_rel or 0.0)) * abs(v))
        h = max(exact, Decimal(repr(a.tolerance())))
        f = fields[item.id]
        for text in f.values():
            if text:
                assert re.fullmatch(r"-?\d+(\.\d+)?", text), (fmt, item.id, f)  # no exponent
        key = Decimal(f["key"])
        assert sig_digits(f["key"]) <= sig + 2, (fmt, item.id, f, a.value)
        assert abs(key - v) <= h / 100, (fmt, item.id, f)  # inside its own window
        if f.get("tol"):
            tol = Decimal(f["tol"])
            assert sig_digits(f["tol"]) <= 3, (fmt, item.id, f)
            assert key - tol <= v - h and v + h <= key + tol, (fmt, item.id, f)
        if f.get("lower"):
            assert Decimal(f["lower"]) <= v - exact and v + exact <= Decimal(f["upper"]), (fmt, f)
            assert sig_digits(f["lower"]) <= sig + 4 and sig_digits(f["upper"]) <= sig + 4
            # and hardly more than the window: each bound within 1/1000 of the half-width
            lo, hi = Decimal(f["lower"]), Decimal(f["upper"])
            assert v - exact - lo < exact / 1000 and hi - v - exact < exact / 1000


_DECIMAL = re.compile(r"(?<![\w.%/+-])-?\d+\.\d+(?![\w.])")
_DATA_URI = re.compile(r"data:[\w/+.-]+;base64,[A-Za-z0-9+/=\s]+")


@pytest.mark.parametrize("fmt", [*NUMERIC_FORMATS, "aiken"])
def test_no_float_noise_in_any_export(fmt: str) -> None:
    """``0.027530000000000002`` or ``11.1056603774`` appear nowhere (JSON, quizgen's own
    lossless format, is the one place raw values belong)."""
    items = shipped_items()
    if fmt == "aiken":
        items = [i for i in items if i.type == "single_choice"]
    data, _ = export_bytes(fmt, items)
    for name, blob in _files(data).items():
        text = _DATA_URI.sub("", blob.decode("utf-8"))
        hits = [m.group(0) for m in _DECIMAL.finditer(text) if sig_digits(m.group(0)) >= 9]
        assert not hits, (fmt, name, hits[:5])
