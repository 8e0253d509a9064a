"""The item-analysis report: ``analysis.json`` and a self-contained ``analysis.html`` with plots.

Plots (matplotlib, Agg, inline SVG): the score histogram, facility against discrimination,
and the option-choice bars of every flagged question. Every text from a bank or an LMS file
is HTML-escaped.
"""

from __future__ import annotations

import html
import io
import json
from pathlib import Path

from quizgen.exam.analysis import Analysis, UnitStat, facility_table


def _svg(fig: object) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight")  # type: ignore[attr-defined]
    import matplotlib.pyplot as plt

    plt.close(fig)  # type: ignore[arg-type]
    text = buf.getvalue()
    return text[text.index("<svg"):]


def _mpl(text: str, limit: int = 40) -> str:
    """Text for a plot, shown as written: matplotlib would read ``$…$`` as mathtext."""
    t = " ".join(text.split())
    t = t if len(t) <= limit else t[: limit - 1] + "…"
    return t.replace("$", r"\$")


def _plots(analysis: Analysis) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    out: dict[str, str] = {}
    edges, counts = analysis.histogram
    if counts:
        fig, ax = plt.subplots(figsize=(6, 3))
        widths = [edges[k + 1] - edges[k] for k in range(len(counts))]
        ax.bar(edges[:-1], counts, width=widths, align="edge", edgecolor="black")
        ax.set_xlabel("total marks")
        ax.set_ylabel("students")
        ax.set_title("Score distribution")
        out["histogram"] = _svg(fig)
    pts = [(u.facility, u.point_biserial, u) for u in analysis.units
           if u.facility is not None and u.point_biserial is not None]
    if pts:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.scatter([p[0] for p in pts], [p[1] for p in pts],
                   c=["tab:red" if p[2].flags else "tab:blue" for p in pts])
        for f, r, u in pts:
            if u.flags:
                ax.annotate(_mpl(u.label or u.key), (f, r), fontsize=7)
        ax.axhline(0, color="grey", linewidth=0.8)
        ax.set_xlabel("facility p")
        ax.set_ylabel("corrected point-biserial")
        ax.set_title("Facility and discrimination (red: flagged)")
        out["scatter"] = _svg(fig)
    for u in analysis.flagged():
        if not u.options:
            continue
        fig, ax = plt.subplots(figsize=(5, 2.6))
        labels = [_mpl(o.label, 20) + (" *" if o.correct else "") for o in u.options]
        ax.bar(labels, [o.rate for o in u.options],
               color=["tab:green" if o.correct else "tab:grey" for o in u.options])
        ax.set_ylim(0, 1)
        ax.set_ylabel("share choosing")
        ax.set_title(f"{_mpl(u.label or u.key)} (* key)", fontsize=9)
        ax.tick_params(axis="x", labelsize=7)
        out[f"options:{u.key}"] = _svg(fig)
    return out


def _f(x: float | None) -> str:
    return "—" if x is None else f"{x:.3f}"


def _option_rows(u: UnitStat) -> str:
    rows = []
    for o in u.options:
        rows.append(f"<tr><td>{html.escape(o.label)}{' (key)' if o.correct else ''}</td>"
                    f"<td>{o.chosen}</td><td>{o.rate:.2f}</td>"
                    f"<td>{html.escape(o.misconception or '')}</td></tr>")
    return "".join(rows)


def analysis_html(analysis: Analysis, title: str) -> str:
    plots = _plots(analysis)
    esc = html.escape
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{esc(title)} — item analysis</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:70em}"
        "table{border-collapse:collapse}td,th{border:1px solid #aaa;padding:2px 6px}"
        ".flag{color:#b00}</style></head><body>",
        f"<h1>{esc(title)} — item analysis</h1>",
        f"<p>{analysis.students} students; mean {_f(analysis.mean)}, SD {_f(analysis.sd)}; "
        f"Cronbach's α {_f(analysis.alpha)} over {analysis.alpha_units} questions every "
        f"student answered" + (f" (KR-20 {_f(analysis.kr20)})" if analysis.kr20 is not None
                               else "") + ".</p>",
    ]
    if "histogram" in plots:
        parts.append(plots["histogram"])
    if "scatter" in plots:
        parts.append(plots["scatter"])
    parts.append("<h2>Questions</h2><table><tr>")
    head, *rows = facility_table(analysis)
    parts.append("".join(f"<th>{esc(h)}</th>" for h in head) + "</tr>")
    for row in rows:
        parts.append("<tr>" + "".join(
            f"<td class='flag'>{esc(c)}</td>" if k == 5 and c else f"<td>{esc(c)}</td>"
            for k, c in enumerate(row)) + "</tr>")
    parts.append("</table>")
    flagged = analysis.flagged()
    if flagged:
        parts.append("<h2>Flagged questions</h2>")
    for u in flagged:
        parts.append(f"<h3>{esc(u.label or u.key)}</h3><ul>"
                     + "".join(f"<li class='flag'>{esc(f)}</li>" for f in u.flags) + "</ul>")
        if u.options:
            parts.append("<table><tr><th>option</th><th>chosen</th><th>share</th>"
                         f"<th>misconception</th></tr>{_option_rows(u)}</table>")
        if f"options:{u.key}" in plots:
            parts.append(plots[f"options:{u.key}"])
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_analysis(out: Path, analysis: Analysis, title: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    j = out / "analysis.json"
    j.write_text(json.dumps(analysis.to_dict(), ensure_ascii=False, indent=2) + "\n",
                 encoding="utf-8")
    h = out / "analysis.html"
    h.write_text(analysis_html(analysis, title), encoding="utf-8")
    return [j, h]


__all__ = ["analysis_html", "write_analysis"]
