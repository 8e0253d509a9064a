"""An item as the instructor's generator and preview pages show it: the stem and options as
safe HTML with MathML, the figure as inline SVG, the key, each wrong option's misconception
(name and title from the catalogue), the worked solution and the variant's parameters.

Values are formatted here from what the item holds (the key through the papers' formatter);
nothing is computed.
"""

from __future__ import annotations

from typing import Any

from markupsafe import Markup

from quizgen.assemble import answer_key
from quizgen.domain.items import Item
from quizgen.render.html import text_html

LETTERS = "abcdefghijklmnopqrstuvwxyz"


def _misconception(name: str | None) -> dict[str, str] | None:
    if not name:
        return None
    from quizgen.generators.distractors import CATALOGUE

    entry = CATALOGUE.get(name)
    return {"name": name, "title": entry.title if entry else ""}


def item_view(item: Item, *, instructor: bool) -> dict[str, Any]:
    """What the templates need of ``item``; ``instructor=False`` leaves out every key,
    correct flag, feedback, misconception, solution, parameter and seed."""
    from quizgen.render.svg import figure_to_svg

    view: dict[str, Any] = {
        "id": item.id,
        "type": item.type,
        "stem": text_html(item.stem),
        "figure": Markup(figure_to_svg(item.figure, width_px=300)) if item.figure else None,
        "figure_alt": item.figure.alt if item.figure else "",
        "options": [],
    }
    for k, o in enumerate(getattr(item, "options", None) or []):
        opt: dict[str, Any] = {"label": LETTERS[k], "html": text_html(o.text, inline=True)}
        if instructor:
            opt.update(correct=bool(o.correct), misconception=_misconception(o.misconception),
                       feedback=text_html(o.feedback, inline=True) if o.feedback else None)
        view["options"].append(opt)
    if instructor:
        key, key_value = answer_key(item)
        v = item.variant
        view.update(
            key=key, key_value=text_html(key_value, inline=True) if key_value else None,
            solution=text_html(item.explanation) if item.explanation else None,
            params=dict(v.params) if v else {}, variant_id=v.variant_id if v else "",
            seed=v.seed if v else None, index=v.index if v else None,
        )
    return view
