"""Release the renderers' in-memory layout caches.

The caches are sized for a paper in a few sets, whose questions repeat from set to set. A class
of individual papers with new variants on every paper repeats little, so a long build empties
them now and then (:func:`release_layout_caches`) to keep its memory flat; formula layouts
stay on disk, so what is laid out again is cheap.
"""

from __future__ import annotations


def release_layout_caches() -> None:
    """Empty the text, line-break, figure-label and in-memory formula caches."""
    from quizgen.render import figure_labels, pdf_text
    from quizgen.render.formula_cache import default_cache

    pdf_text._atoms_cached.cache_clear()
    pdf_text._BREAK_CACHE.clear()
    figure_labels._CACHE.clear()
    figure_labels._OBSTACLES.clear()
    cache = default_cache()
    cache.flush()
    cache.clear_memory()
