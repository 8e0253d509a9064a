"""Hypothesis strategies for QTI round trips: every item type, with nasty text.

Text mixes words with characters every format has to escape or keep: XML specials, a CDATA
terminator, GIFT controls, Markdown punctuation, non-ASCII letters and emoji, and LaTeX
(braces, backslashes, ``<``, ``&``). Tokens are joined by single spaces (HTML collapses
runs of spaces, so two spaces are not a distinction any LMS format keeps).
"""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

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

WORDS = ["mass", "spring", "Lagrangian", "velocity", "énergie", "Impuls", "質量", "угол", "x", "q"]
NASTY = ["{x}", "}", "{", "a:b", ":", "#1", "#", "&", "&amp;", "<", ">", "<b>", "]]>", "~",
         "=", "back\\slash", "\\", "*", "_", "a_b", "[1]", "|", "'q'", '"q"', "—", "😀", "ü",
         "100%", "x^2", "a/b", "(a)", "-", "+", "!"]
TEX = [r"\frac{a}{b}", r"\sqrt{k/m}", r"x^{2}_{i}", r"\{x : x > 0\}", r"a < b", r"a > b",
       r"3\,\mathrm{kg}", r"\alpha + \beta", r"\vec{F} \cdot \hat{n}", r"\dot q", r"\ddot{x}",
       r"\text{m/s}", r"\omega^2 = k/m", r"\sum_{i=1}^{n} m_i", r"a \& b", r"\left( x \right)",
       r"\int_0^1 f\,dx", r"\mathbf{p}", r"e^{-t/\tau}"]


OPTION_NASTY = [t for t in NASTY if t != "(a)"]  # "(a)" in an option freezes the order


@st.composite
def inline_text(draw: Any, *, min_tokens: int = 1, max_tokens: int = 8,
                nasty: list[str] = NASTY) -> str:
    tokens = draw(st.lists(
        st.one_of(
            st.sampled_from(WORDS),
            st.sampled_from(WORDS),
            st.sampled_from(nasty),
            st.sampled_from(TEX).map(lambda t: f"${t}$"),
            st.sampled_from(TEX).map(lambda t: f"$${t}$$"),
            st.sampled_from(WORDS).map(lambda w: f"**{w}**"),
            st.sampled_from(WORDS).map(lambda w: f"*{w}*"),
        ),
        min_size=min_tokens, max_size=max_tokens))
    return " ".join([draw(st.sampled_from(WORDS)), *tokens])  # starts with a word


@st.composite
def block_text(draw: Any) -> str:
    paras = draw(st.lists(inline_text(), min_size=1, max_size=3))
    if draw(st.booleans()):
        paras.append("$$" + draw(st.sampled_from(TEX)) + "$$")
    return "\n\n".join(paras)


def maybe(strategy: Any) -> Any:
    return st.one_of(st.just(""), strategy)


def _distinct(texts: list[str]) -> bool:
    norm = [" ".join(t.split()) for t in texts]
    return len(set(norm)) == len(norm)


def _distinct_inline_math(texts: list[str]) -> bool:
    """Distinct also when display math is shown inline (Canvas has no display flag)."""
    return _distinct(texts) and _distinct([t.replace("$$", "$") for t in texts])


def _distinct_plain(texts: list[str]) -> bool:
    """Distinct also without markup (Canvas shows matching sides as plain text)."""
    from quizgen.markup import to_plain

    return _distinct(texts) and _distinct([to_plain(t) for t in texts])


@st.composite
def common(draw: Any, ident: str) -> dict[str, Any]:
    return {
        "id": ident,
        "stem": draw(block_text()),
        "explanation": draw(maybe(block_text())),
        "general_feedback": draw(maybe(block_text())),
        "marks": draw(st.sampled_from([1.0, 2.0, 0.5, 3.0, 10.0])),
    }


@st.composite
def options(draw: Any, n_correct: int | None) -> list[dict[str, Any]]:
    texts = draw(st.lists(inline_text(max_tokens=4, nasty=OPTION_NASTY), min_size=2,
                          max_size=5).filter(_distinct_inline_math))
    k = len(texts)
    if n_correct is None:
        correct = draw(st.sets(st.integers(0, k - 1), min_size=1, max_size=k))
    else:
        correct = {draw(st.integers(0, k - 1))}
    return [{"text": t, "correct": i in correct, "feedback": draw(maybe(inline_text()))}
            for i, t in enumerate(texts)]


@st.composite
def single_choice(draw: Any, ident: str) -> Item:
    opts = draw(options(1))
    for o in opts:
        if not o["correct"] and draw(st.booleans()):
            o["fraction"] = draw(st.sampled_from([-25.0, -50.0, -100.0, -33.33333]))
    return SingleChoiceItem(options=[Option(**o) for o in opts], shuffle=draw(st.booleans()),
                            negative_marks=draw(st.sampled_from([0.0, 0.0, 0.25])),
                            **draw(common(ident)))


@st.composite
def multiple_choice(draw: Any, ident: str) -> Item:
    opts = draw(options(None))
    if draw(st.booleans()):
        correct = [o for o in opts if o["correct"]]
        weights = draw(st.lists(st.integers(1, 4), min_size=len(correct), max_size=len(correct)))
        for o, w in zip(correct, weights, strict=True):
            o["fraction"] = round(100.0 * w / sum(weights), 5)
        correct[-1]["fraction"] = round(100.0 - sum(o["fraction"] for o in correct[:-1]), 5)
        for o in opts:
            if not o["correct"]:
                o["fraction"] = draw(st.sampled_from([0.0, -50.0, -100.0]))
    return MultipleChoiceItem(options=[Option(**o) for o in opts], shuffle=draw(st.booleans()),
                              **draw(common(ident)))


@st.composite
def true_false(draw: Any, ident: str) -> Item:
    return TrueFalseItem(answer=TrueFalseAnswer(value=draw(st.booleans())),
                         feedback_true=draw(maybe(inline_text())),
                         feedback_false=draw(maybe(inline_text())), **draw(common(ident)))


@st.composite
def numeric(draw: Any, ident: str) -> Item:
    value = draw(st.one_of(st.integers(-1000, 1000).map(float),
                           st.floats(-1e4, 1e4, allow_nan=False).map(lambda x: round(x, 3))))
    kind = draw(st.sampled_from(["none", "abs", "rel"]))
    tol_abs = draw(st.sampled_from([0.01, 0.5, 2.0])) if kind == "abs" else None
    tol_rel = draw(st.sampled_from([0.01, 0.05])) if kind == "rel" else None
    unit = draw(st.sampled_from(["", "m/s", "kg m/s", "N·m", "m/s^2", "J & <W>"]))
    return NumericItem(answer=NumericAnswer(value=value, tolerance_abs=tol_abs,
                                            tolerance_rel=tol_rel, unit=unit),
                       **draw(common(ident)))


ANSWERS = ["d'Alembert", "Lagrange & Hamilton", "x<y", "kg·m/s", "ω", "q_1", "{a}", "]]>", "Énergie"]


@st.composite
def short_answer(draw: Any, ident: str) -> Item:
    accepted = draw(st.lists(st.sampled_from(ANSWERS), min_size=1, max_size=3, unique=True))
    return ShortAnswerItem(answer=ShortAnswer(accepted=accepted,
                                              case_sensitive=draw(st.booleans())),
                           **draw(common(ident)))


@st.composite
def matching(draw: Any, ident: str) -> Item:
    prompts = draw(st.lists(inline_text(max_tokens=3), min_size=2, max_size=4)
                   .filter(_distinct_plain))
    matches = draw(st.lists(inline_text(max_tokens=2), min_size=len(prompts),
                            max_size=len(prompts) + 2).filter(_distinct_plain))
    pairs = [MatchPair(prompt=p, match=m) for p, m in zip(prompts, matches, strict=False)]
    return MatchingItem(answer=MatchingAnswer(pairs=pairs, distractors=matches[len(prompts):]),
                        shuffle=draw(st.booleans()), **draw(common(ident)))


@st.composite
def essay(draw: Any, ident: str) -> Item:
    return EssayItem(answer=EssayAnswer(grader_info=draw(maybe(block_text())),
                                        response_template=draw(st.sampled_from(
                                            ["", "L = ...", "Start: {x} & <y>"]))),
                     **draw(common(ident)))


KINDS = {
    "single_choice": single_choice,
    "multiple_choice": multiple_choice,
    "true_false": true_false,
    "numeric": numeric,
    "short_answer": short_answer,
    "matching": matching,
    "essay": essay,
}


@st.composite
def item_batch(draw: Any, kinds: tuple[str, ...], size: int = 10) -> list[Item]:
    """``size`` items of the given kinds, with unique ids."""
    out = []
    for k in range(size):
        kind = draw(st.sampled_from(kinds))
        out.append(draw(KINDS[kind](f"q-{k:03d}-{kind[:2]}")))
    return out
