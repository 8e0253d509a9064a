"""GIFT import: Moodle's rules for escapes, types, feedback, categories and skips."""

from __future__ import annotations

import io
import zipfile

import pytest

from quizgen.domain import (
    EssayItem,
    MatchingItem,
    MultipleChoiceItem,
    NumericItem,
    ShortAnswerItem,
    SingleChoiceItem,
    TrueFalseItem,
)
from quizgen.errors import ImportError_
from quizgen.exporters.common import MediaImportResult
from quizgen.importers.registry import get_importer

GIFT = r"""// a comment line
$CATEGORY: $course$/top/Physics/Waves

::wave-1::[html]<p>Speed \\(v = f\\lambda\\) \{units\} a\:b \#1 \~2 \=3</p>{
	=\\(3\\times10^8\\) m/s#<p>Right</p>
	~%-50%\\(340\\) m/s#Sound
	~1 m/s
	####<p>Light in vacuum.</p>
}

::mc2::Which two? {~%50%a ~%50%b ~%-100%c}

::tf::Grant is buried in Grant's tomb.{FALSE#No, he is.#Yes!}

::num::Year? {#1822:5}

::range::Pick 1 to 5 {#1..5}

::sa::Who? {=no one =nobody}

::match::Match {=cat -> mammal =frog -> amphibian = -> insect}

::essay::Discuss. {}

::missing::Grant is {~buried =entombed ~living} in Grant's tomb.

This has no answer block at all
"""


def _read(text: str | bytes, name: str = "q.gift") -> MediaImportResult:
    data = text.encode("utf-8") if isinstance(text, str) else text
    r = get_importer("gift").read(data, filename=name)
    assert isinstance(r, MediaImportResult)
    return r


def test_types() -> None:
    r = _read(GIFT)
    assert [type(i) for i in r.items] == [SingleChoiceItem, MultipleChoiceItem, TrueFalseItem,
                                          NumericItem, NumericItem, ShortAnswerItem, MatchingItem,
                                          EssayItem, SingleChoiceItem]
    assert [i.id for i in r.items][:3] == ["wave-1", "mc2", "tf"]
    assert r.skipped == 1
    (p,) = r.problems
    assert "description" in p.message and p.location.line == 27


def test_escapes_math_feedback_category() -> None:
    sc = _read(GIFT).items[0]
    assert isinstance(sc, SingleChoiceItem)
    assert sc.stem == "Speed $v = f\\lambda$ {units} a:b #1 ~2 =3"
    assert sc.topic == "Physics/Waves"
    assert [o.text for o in sc.options] == ["$3\\times10^8$ m/s", "$340$ m/s", "1 m/s"]
    assert sc.options[0].correct and sc.options[0].feedback == "Right"
    assert sc.options[1].fraction == -50 and sc.options[1].feedback == "Sound"
    assert sc.explanation == "Light in vacuum."


def test_tf_feedback_order_follows_moodle() -> None:
    tf = _read(GIFT).items[2]
    assert isinstance(tf, TrueFalseItem) and tf.answer.value is False
    # first feedback is for the wrong answer (here: answering true)
    assert tf.feedback_true == "No, he is." and tf.feedback_false == "Yes!"


def test_numeric_forms_and_others() -> None:
    items = _read(GIFT).items
    num, rng, sa, match, _essay, missing = items[3:9]
    assert isinstance(num, NumericItem) and (num.answer.value, num.answer.tolerance_abs) == (1822, 5)
    assert isinstance(rng, NumericItem) and (rng.answer.value, rng.answer.tolerance_abs) == (3, 2)
    assert isinstance(sa, ShortAnswerItem) and sa.answer.accepted == ["no one", "nobody"]
    assert isinstance(match, MatchingItem) and match.answer.distractors == ["insect"]
    assert isinstance(missing, SingleChoiceItem) and "\\_\\_\\_\\_\\_" in missing.stem
    mc = items[1]
    assert isinstance(mc, MultipleChoiceItem) and [o.correct for o in mc.options] == [True, True, False]


def test_windows_1252_and_crlf() -> None:
    data = "::m::Möbius?{=yes ~no}\r\n".encode("cp1252")
    (item,) = _read(data).items
    assert item.stem == "Möbius?"


def test_zip_with_media() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("q.txt", '::p::[html]<p>Look <img src="@@PLUGINFILE@@/img/a.png" alt="A"></p>{=x ~y}')
        zf.writestr("img/a.png", b"PNGDATA")
    r = _read(buf.getvalue(), "q.zip")
    (item,) = r.items
    (asset,) = item.assets
    assert r.assets[asset.path] == b"PNGDATA" and asset.alt == "A"


def test_zip_without_gift_text_is_refused() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("img/a.png", b"x")
    with pytest.raises(ImportError_):
        _read(buf.getvalue(), "q.zip")


def test_unclosed_block_is_reported() -> None:
    r = _read("::a::Broken {=x ~y\n\n::b::Fine {=x ~y}\n")
    assert [i.id for i in r.items] == ["b"] and r.skipped == 1
    assert r.problems[0].location.line == 1
