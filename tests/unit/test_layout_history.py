"""A formula's layout does not depend on what the process laid out or drew before it."""

from __future__ import annotations

import subprocess
import sys

from quizgen.render.mathtext import REFERENCE_SIZE, layout_uncached

# Pairs the fonts kern (A V, W a, T o), beside smaller sizes in the same formula.
KERNED = [r"AV\ \mathrm{AVaWaTo}", r"\mathrm{Wa}^{\mathrm{To}}", r"T_{\mathrm{AV}} = 2\pi",
          r"0.50\ \mathrm{kg}", r"Q_\theta=\sum_i\vec{F}_i\cdot\frac{\partial\vec{r}_i}{\partial\theta}"]


def test_the_same_formula_after_other_sizes_and_a_plot() -> None:
    first = [layout_uncached(f, REFERENCE_SIZE) for f in KERNED]
    for size in (5.0, 7.3, 23.0):  # the font objects are left at other sizes
        for f in KERNED:
            layout_uncached(f, size)
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()  # matplotlib's own text, on the same font objects
    ax.set_title("AVaWaTo $x^2$")
    fig.canvas.draw()
    plt.close(fig)
    assert [layout_uncached(f, REFERENCE_SIZE) for f in KERNED] == first


def test_the_same_formula_in_a_fresh_process() -> None:
    here = [layout_uncached(f, REFERENCE_SIZE) for f in reversed(KERNED)][::-1]
    code = ("from quizgen.render.mathtext import layout_uncached, REFERENCE_SIZE\n"
            f"print(repr([layout_uncached(f, REFERENCE_SIZE) for f in {KERNED!r}]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert out.strip() == repr(here)
