"""Item analysis: how each question worked, from marks and the options students chose.

Pure: numpy and scipy on plain data. The input (:class:`Responses`) is one row per student and
one column per *unit* — a bank item, or a generator whose variants are pooled (each variant is
kept apart for the variant test) — so individual papers, where students answer different
items at each position, are analysed item by item. A student who did not get a unit, or whose
answer is still to be reviewed, has no value there (NaN) and is left out of that unit's
statistics.

Statistics per unit (over the students who answered it):

* **facility** p — mean score as a share of the unit's marks (the proportion correct when
  marks are all or nothing); a negative mark (a penalty) counts as 0 here and in D, so p
  and D stay within [0, 1] and [−1, 1];
* **corrected point-biserial** — Pearson's r between the unit's score and the *rest score*
  (the student's total without this unit, penalties included), so an item does not
  correlate with itself;
* **upper–lower discrimination** D — facility in the top 27 % of students by total minus
  facility in the bottom 27 % (groups of ``round(0.27·N)`` students; ties keep input order);
* **option choice rates** — the share of students choosing each option, with its
  misconception tag, and the share leaving it blank.

For the paper: mean and sample standard deviation of the totals, and Cronbach's α (KR-20 when
every unit is scored all-or-nothing, the same formula) over the units every student answered.

Flags: negative discrimination (r < 0); a distractor nobody chose (with at least
``MIN_FOR_FLAGS`` answers); a wrong option chosen more often than the key (a possible wrong
key); a generator whose variants differ in facility by more than chance (χ² test of
independence of variant and correct/incorrect, Fisher's exact test for two variants; p < 0.05; not tested
when every variant was answered once).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

UPPER_LOWER = 0.27
MIN_FOR_FLAGS = 10
VARIANT_ALPHA = 0.05


@dataclass(frozen=True)
class OptionInfo:
    option_id: str
    label: str  # as shown to students (the first copy's letter, or the LMS's text)
    correct: bool
    misconception: str | None = None
    text: str = ""


@dataclass(frozen=True)
class UnitInfo:
    """A column of the analysis: one item, or one generator with its variants pooled."""

    key: str  # item id, or "generator:ID"
    item_id: str | None
    generator: str | None
    kind: str
    max_marks: float
    options: tuple[OptionInfo, ...] = ()
    version: str | None = None
    label: str = ""
    bank: str | None = None


@dataclass
class Responses:
    """Scores (students × units, NaN = not answered by this student) and choices."""

    students: list[str]
    units: list[UnitInfo]
    scores: np.ndarray  # float, shape (students, units)
    totals: np.ndarray  # each student's total over the whole paper
    choices: list[list[tuple[str, ...] | None]]  # option ids chosen; None = no choice data
    variants: list[list[str | None]] = field(default_factory=list)  # variant id per cell


@dataclass(frozen=True)
class OptionStat:
    option_id: str
    label: str
    correct: bool
    misconception: str | None
    chosen: int
    rate: float


@dataclass(frozen=True)
class VariantTest:
    variants: int
    facilities: dict[str, float]
    counts: dict[str, int]
    test: str  # "chi2", "fisher" or "" (not enough data)
    statistic: float | None
    p_value: float | None


@dataclass(frozen=True)
class UnitStat:
    key: str
    item_id: str | None
    generator: str | None
    version: str | None
    kind: str
    label: str
    n: int
    max_marks: float
    facility: float | None
    point_biserial: float | None
    discrimination_27: float | None
    blank_rate: float | None
    options: tuple[OptionStat, ...]
    variant_test: VariantTest | None
    flags: tuple[str, ...]
    bank: str | None = None


@dataclass(frozen=True)
class Analysis:
    students: int
    units: tuple[UnitStat, ...]
    mean: float | None
    sd: float | None
    highest: float | None
    alpha: float | None
    alpha_units: int
    kr20: float | None
    histogram: tuple[tuple[float, ...], tuple[int, ...]]

    def flagged(self) -> list[UnitStat]:
        return [u for u in self.units if u.flags]

    def to_dict(self) -> dict[str, Any]:
        def clean(x: Any) -> Any:
            if isinstance(x, float) and not np.isfinite(x):
                return None
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            if isinstance(x, list | tuple):
                return [clean(v) for v in x]
            return x

        units = []
        for u in self.units:
            d = dict(u.__dict__)
            d["options"] = [o.__dict__ for o in u.options]
            d["variant_test"] = u.variant_test.__dict__ if u.variant_test else None
            d["flags"] = list(u.flags)
            units.append(d)
        out: dict[str, Any] = clean({
            "format": "quizgen-analysis/1", "students": self.students, "mean": self.mean,
            "sd": self.sd, "highest": self.highest, "alpha": self.alpha,
            "alpha_units": self.alpha_units, "kr20": self.kr20,
            "histogram": {"edges": list(self.histogram[0]), "counts": list(self.histogram[1])},
            "units": units,
        })
        return out


def _pearson(x: np.ndarray, y: np.ndarray) -> float | None:
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    return float(np.corrcoef(x, y)[0, 1])


def upper_lower(totals: np.ndarray, scores: np.ndarray, max_marks: float) -> float | None:
    """D: facility of the top 27 % by total minus that of the bottom 27 %."""
    n = len(totals)
    g = int(round(UPPER_LOWER * n))
    if g < 1 or max_marks <= 0:
        return None
    order = np.argsort(-totals, kind="stable")
    upper = scores[order[:g]].mean() / max_marks
    lower = scores[order[-g:]].mean() / max_marks
    return float(upper - lower)


def cronbach_alpha(matrix: np.ndarray) -> float | None:
    """α = k/(k−1)·(1 − Σ var(item) / var(total)); sample variances (ddof=1)."""
    n, k = matrix.shape
    if k < 2 or n < 2:
        return None
    total_var = matrix.sum(axis=1).var(ddof=1)
    if total_var == 0:
        return None
    return float(k / (k - 1) * (1 - matrix.var(axis=0, ddof=1).sum() / total_var))


def _variant_test(variants: list[str | None], correct: np.ndarray) -> VariantTest | None:
    names = sorted({v for v in variants if v is not None})
    if len(names) < 2:
        return None
    counts = {v: 0 for v in names}
    right = {v: 0 for v in names}
    for v, c in zip(variants, correct, strict=True):
        if v is None:
            continue
        counts[v] += 1
        right[v] += int(c)
    fac = {v: right[v] / counts[v] for v in names}
    table = np.array([[right[v], counts[v] - right[v]] for v in names])
    kind, stat, p = "", None, None
    if max(counts.values()) < 2:
        pass  # one answer per variant (every student their own): nothing to compare
    elif table[:, 0].sum() and table[:, 1].sum():  # both outcomes occur
        if len(names) == 2:
            res = stats.fisher_exact(table)
            kind, stat, p = "fisher", float(res.statistic), float(res.pvalue)
        else:
            chi = stats.chi2_contingency(table, correction=False)
            kind, stat, p = "chi2", float(chi.statistic), float(chi.pvalue)
    elif table.sum():
        kind, stat, p = "none", 0.0, 1.0  # every answer right (or wrong): no difference
    return VariantTest(variants=len(names), facilities=fac, counts=counts, test=kind,
                       statistic=stat, p_value=p)


def analyse(data: Responses) -> Analysis:
    """Every statistic and flag of the module docstring."""
    scores = np.asarray(data.scores, dtype=float)
    totals = np.asarray(data.totals, dtype=float)
    n_students = len(data.students)
    units: list[UnitStat] = []
    for j, unit in enumerate(data.units):
        col = scores[:, j]
        seen = ~np.isnan(col)
        x, tot = col[seen], totals[seen]
        n = int(seen.sum())
        credit = np.clip(x, 0.0, unit.max_marks)  # a penalty counts as no credit here
        fac = float(credit.mean() / unit.max_marks) if n and unit.max_marks > 0 else None
        rest = tot - x
        rpb = _pearson(x, rest) if n else None
        d27 = upper_lower(tot, credit, unit.max_marks) if n else None
        rows = [i for i in range(n_students) if seen[i]]
        picks = [data.choices[i][j] for i in rows]
        option_stats: list[OptionStat] = []
        blank_rate = None
        with_choices = [p for p in picks if p is not None]
        if unit.options and with_choices:
            m = len(with_choices)
            for o in unit.options:
                c = sum(o.option_id in p for p in with_choices)
                option_stats.append(OptionStat(o.option_id, o.label, o.correct, o.misconception,
                                               c, c / m))
            blank_rate = sum(not p for p in with_choices) / m
        flags: list[str] = []
        if rpb is not None and rpb < 0:
            flags.append("negative discrimination")
        if option_stats and len(with_choices) >= MIN_FOR_FLAGS:
            for st in option_stats:
                if not st.correct and st.chosen == 0:
                    flags.append(f"distractor {st.label} chosen by nobody")
            key_rate = max((st.rate for st in option_stats if st.correct), default=0.0)
            for st in option_stats:
                if not st.correct and st.rate > key_rate:
                    flags.append(f"wrong option {st.label} chosen more than the key "
                                 "(check the key)")
        vtest = None
        if unit.generator is not None and data.variants:
            vs = [data.variants[i][j] for i in rows]
            vtest = _variant_test(vs, x >= unit.max_marks)
            if vtest is not None and vtest.p_value is not None and vtest.p_value < VARIANT_ALPHA:
                flags.append(f"variants differ in facility (p = {vtest.p_value:.3g})")
        units.append(UnitStat(key=unit.key, item_id=unit.item_id, generator=unit.generator,
                              version=unit.version, kind=unit.kind, label=unit.label, n=n,
                              max_marks=unit.max_marks, facility=fac, point_biserial=rpb,
                              discrimination_27=d27, blank_rate=blank_rate,
                              options=tuple(option_stats), variant_test=vtest,
                              flags=tuple(flags), bank=unit.bank))
    complete = [j for j in range(len(data.units)) if not np.isnan(scores[:, j]).any()]
    matrix = scores[:, complete] if complete else np.zeros((n_students, 0))
    alpha = cronbach_alpha(matrix)
    dich = bool(complete) and all(
        set(np.unique(matrix[:, k])) <= {0.0, data.units[j].max_marks}
        for k, j in enumerate(complete))
    mean = float(totals.mean()) if n_students else None
    sd = float(totals.std(ddof=1)) if n_students > 1 else None
    hist: tuple[tuple[float, ...], tuple[int, ...]] = ((), ())
    if n_students:
        counts, edges = np.histogram(totals, bins=min(20, max(5, n_students // 5)))
        hist = (tuple(float(e) for e in edges), tuple(int(c) for c in counts))
    highest = float(np.nanmax(totals)) if n_students else None
    return Analysis(students=n_students, units=tuple(units), mean=mean, sd=sd,
                    highest=highest, alpha=alpha, alpha_units=len(complete),
                    kr20=alpha if dich else None, histogram=hist)


def facility_table(analysis: Analysis) -> list[Sequence[str]]:
    """Rows for a printed table: unit, n, p, r_pb, D, flags."""
    def f(x: float | None) -> str:
        return "—" if x is None else f"{x:.2f}"

    rows: list[Sequence[str]] = [("question", "n", "p", "r_pb", "D27", "flags")]
    for u in analysis.units:
        rows.append((u.label or u.key, str(u.n), f(u.facility), f(u.point_biserial),
                     f(u.discrimination_27), "; ".join(u.flags)))
    return rows


__all__ = [
    "Analysis",
    "OptionInfo",
    "OptionStat",
    "Responses",
    "UnitInfo",
    "UnitStat",
    "VariantTest",
    "analyse",
    "cronbach_alpha",
    "facility_table",
    "upper_lower",
]
