"""Accessibility and looks, for every page the browser tests open: axe-core (npm, looked up
under ``$QUIZGEN_NODE_DIR``, default ``.ci/node``) must report no serious or critical
violation, and each audited page is photographed at 1280 and 800 px wide into
``artefacts/browser/`` (git-ignored; ``QUIZGEN_ARTEFACTS`` names another directory).

axe is evaluated through the DevTools protocol, so the page's Content-Security-Policy stays
as strict as users get it (an injected ``<script>`` would need the page's nonce).
"""

from __future__ import annotations

import os
import re
from functools import lru_cache
from pathlib import Path
from typing import Any

from tests.support import require

REPO = Path(__file__).resolve().parents[2]
NODE_DIR = Path(os.environ.get("QUIZGEN_NODE_DIR", str(REPO / ".ci" / "node")))
ARTEFACTS = Path(os.environ.get("QUIZGEN_ARTEFACTS", str(REPO / "artefacts" / "browser")))
WIDTHS = (1280, 800)
SERIOUS = ("serious", "critical")


@lru_cache(maxsize=1)
def axe_source() -> str:
    path = NODE_DIR / "node_modules" / "axe-core" / "axe.min.js"
    require(path.exists(), f"axe-core not found under {NODE_DIR} "
                           f"(npm install --prefix {NODE_DIR} axe-core)")
    return path.read_text(encoding="utf-8")


def violations(page: Any) -> list[dict[str, Any]]:
    """axe-core's serious and critical violations on the page as it is now (WCAG 2.x A/AA
    and best practices)."""
    if not page.evaluate("typeof window.axe === 'object'"):
        page.evaluate(axe_source())
    result = page.evaluate("""async () => {
        const r = await axe.run(document, {resultTypes: ['violations']});
        return r.violations.map(v => ({id: v.id, impact: v.impact, help: v.help,
            nodes: v.nodes.slice(0, 5).map(n => n.target.join(' '))}));
    }""")
    return [v for v in result if v.get("impact") in SERIOUS]


def slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "page"


def audit(page: Any, name: str) -> None:
    """axe at both widths (layouts differ), and a full-page screenshot at each."""
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    size = page.viewport_size or {"width": 1280, "height": 900}
    found: list[str] = []
    try:
        for width in WIDTHS:
            page.set_viewport_size({"width": width, "height": size["height"]})
            page.screenshot(path=str(ARTEFACTS / f"{slug(name)}-{width}.png"), full_page=True)
            found += [f"{width}px {v['impact']} {v['id']}: {v['help']} at {v['nodes']}"
                      for v in violations(page)]
    finally:
        page.set_viewport_size(size)
    assert not found, f"{name}: " + "; ".join(found)
