"""2,000 simulated scans with known truth: the reader must read marks, and flag what is unclear.

Sheets are drawn from four copies (named and anonymous, every kind of answer), rendered once per
dpi, filled as a pen would (blobs of varied size and darkness; light marks, erasures, ticks and
crosses that must be flagged; two fills in some one-answer rows) in grey, black or blue
ballpoint or pencil, and degraded (rotation ±10°, a
fifth upside down, scale 0.9–1.1, phone perspective, blur, uneven light, noise, grey or colour,
JPEG quality 40–90, 150–300 dpi). The run is split in chunks so both CI cores share it.

Targets (issue 14): ≥ 99.9 % of marks read correctly; no wrong mark on a sheet the reader did
not flag; every deliberately unclear mark flagged. The expected answers are derived from the
simulator's truth by the test's own rules, not by the reader's code.
"""

from __future__ import annotations

from collections import Counter
from decimal import Decimal

import cv2
import numpy as np
import pytest
from tests.scan_sim import INKS, Sheet, degrade, fill_page, jpeg
from tests.sheet_fixtures import PAPER_ID, TITLE, sample_copy

from quizgen.exam.manifest import CopyQuestion
from quizgen.scan.answers import read_question
from quizgen.scan.page import read_page
from quizgen.scan.sources import decode_image
from quizgen.sheets.layout import Block, SheetLayout, layout_copy

SHEETS = 2000
CHUNKS = 8
DPIS = (150,) * 16 + (200,) * 3 + (300,)  # 150–300 dpi, most at the scanner default


def _layouts() -> list[tuple[SheetLayout, dict[int, CopyQuestion]]]:
    out = []
    for k in range(4):
        c = sample_copy(100 + k, anonymous=(k == 3))
        out.append((layout_copy(PAPER_ID, TITLE, c), {q.number: q for q in c.questions}))
    return out


def _expected(q: CopyQuestion, blocks: list[Block], truth: dict[str, list[str]]
              ) -> tuple[str, object] | None:
    """(status, answer) the truth calls for; None when a person must look."""
    rows = [r for b in blocks for r in b.rows]
    marks = [truth[r.key] for r in rows]
    if any("unclear" in t for t in marks):
        return None
    picked = [[b.value for b, s in zip(r.bubbles, t, strict=True) if s == "filled"]
              for r, t in zip(rows, marks, strict=True)]
    if any(len(p) > 1 for r, p in zip(rows, picked, strict=True) if r.select == "one"):
        return None
    if q.kind in ("single", "multiple"):
        return ("read", tuple(picked[0])) if picked[0] else ("blank", ())
    if q.kind == "numeric":
        blk = blocks[0]
        sign = bool(picked[0]) if blk.sign else False
        cols = [p[0] if p else None for p in picked[int(blk.sign):]]
        if all(c is None for c in cols):
            return None if sign else ("blank", None)
        text = "".join(c or " " for c in cols)
        ints, fracs = text[:blk.int_digits].lstrip(), text[blk.int_digits:].rstrip()
        if " " in ints + fracs:
            return None
        number = Decimal((ints or "0") + ("." + fracs if fracs else ""))
        return "read", -number if sign else number
    if q.kind == "matching":
        letters = tuple(p[0] if p else None for p in picked)
        return ("blank" if all(x is None for x in letters) else "read"), letters
    if len(rows) == 1 and picked[0]:
        return "read", float(picked[0][0])
    return None


@pytest.mark.parametrize("chunk", range(CHUNKS))
def test_simulated_scans(chunk: int) -> None:
    cv2.setNumThreads(1)
    layouts = _layouts()
    by_copy = {lay.copy_id: lay for lay, _ in layouts}
    rng = np.random.default_rng(2026 + chunk)
    states = Counter[tuple[str, str]]()
    combos = Counter[tuple[str, bool]]()
    ink_errors = Counter[str]()
    kinds_missed: list[str] = []
    wrong_unflagged = 0
    questions_checked = 0
    n = SHEETS // CHUNKS
    for k in range(n):
        lay, qs = layouts[k % len(layouts)]
        dpi = DPIS[int(rng.integers(len(DPIS)))]
        ink = INKS[int(rng.integers(len(INKS)))]
        sheet: Sheet = fill_page(lay, 1, dpi, rng, ink=ink)
        colour = rng.uniform() < 0.4
        img, params = degrade(sheet.image, rng, upside_down=rng.uniform() < 0.2,
                              colour=colour, phone=rng.uniform() < 0.2)
        params = {**params, "ink": ink, "colour": colour}
        combos[(ink, colour)] += 1
        data = jpeg(img, int(rng.integers(40, 91)))
        read = read_page(f"sim{chunk}-{k}.jpg:1", decode_image(data), PAPER_ID, by_copy.get)
        assert read.status == "ok", (read.reason, params)
        assert (read.copy_id, read.page) == (lay.copy_id, 1)
        sheet_ok = True
        for key, truth in sheet.truth.items():
            for i, (t, s) in enumerate(zip(truth, read.states[key], strict=True)):
                states[(t, s)] += 1
                if t != s:
                    sheet_ok = False
                    ink_errors[ink] += 1
                if t == "unclear" and s != "unclear":
                    kinds_missed.append(f"{sheet.kinds[(key, i)]} read {s} ({key}, {params})")
        flagged = False
        for number, q in qs.items():
            placed = lay.blocks_of(number)
            if any(p != 1 for p, _ in placed):
                continue  # on a later sheet page (only page 1 is simulated)
            blocks = [b for _, b in placed]
            got = read_question(q, blocks, read.states)
            want = _expected(q, blocks, sheet.truth)  # type: ignore[arg-type]
            if got.status == "review":
                flagged = True
                continue
            if want is None:
                wrong_unflagged += 1  # a person should have been asked
                continue
            answer: object = {"single": got.labels, "multiple": got.labels,
                              "numeric": None if got.value is None else Decimal(got.value),
                              "matching": got.rows, "hand": got.score}[q.kind]
            questions_checked += 1
            if (got.status, answer) != want:
                wrong_unflagged += 1
        flagged = flagged or any("unclear" in v for v in read.states.values())
        if not flagged and not sheet_ok:
            wrong_unflagged += 1
    marks = sum(v for (t, _), v in states.items() if t != "empty")
    errors = sum(v for (t, s), v in states.items() if t != s)
    print(f"chunk {chunk}: {n} sheets, {marks} marks, {errors} misread, "
          f"{questions_checked} answers checked, states {dict(states)}, misread by ink "
          f"{dict(ink_errors)}, sheets by (ink, colour scan) {dict(combos)}")
    assert len(combos) == 2 * len(INKS)  # every ink in grey and in colour scans
    assert not kinds_missed, kinds_missed[:5]
    assert wrong_unflagged == 0
    assert errors <= 0.001 * marks, dict(states)
    assert questions_checked > 15 * n
