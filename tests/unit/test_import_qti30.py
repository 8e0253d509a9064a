"""QTI 3.0 importer: qti- names, text entry (trimmed values), inline choice, essay."""

from __future__ import annotations

from quizgen.importers.registry import get_importer

NS = "http://www.imsglobal.org/xsd/imsqtiasi_v3p0"


def item(body: str, decls: str, rp: str = "") -> bytes:
    return f"""\ufeff<?xml version="1.0" encoding="UTF-8"?>
<qti-assessment-item xmlns="{NS}" identifier="x1" title="t" adaptive="false"
  time-dependent="false" xml:lang="de">{decls}
  <qti-outcome-declaration identifier="SCORE" cardinality="single" base-type="float"/>
  <qti-item-body>{body}</qti-item-body>{rp}</qti-assessment-item>""".encode()


def test_numeric_text_entry_with_tolerance_and_trimmed_value() -> None:
    decl = """<qti-response-declaration identifier="R" cardinality="single" base-type="float">
      <qti-correct-response><qti-value>
         9.81
      </qti-value></qti-correct-response></qti-response-declaration>"""
    rp = """<qti-response-processing><qti-response-condition><qti-response-if>
      <qti-equal tolerance-mode="absolute" tolerance="0.05"><qti-variable identifier="R"/>
      <qti-correct identifier="R"/></qti-equal><qti-set-outcome-value identifier="SCORE">
      <qti-base-value base-type="float">1</qti-base-value></qti-set-outcome-value>
      </qti-response-if></qti-response-condition></qti-response-processing>"""
    data = item('<p>g = <qti-text-entry-interaction response-identifier="R"/> m/s²</p>', decl, rp)
    (it,) = get_importer("qti30").read(data, filename="n.xml").items
    assert it.type == "numeric" and it.answer.value == 9.81 and it.answer.tolerance_abs == 0.05
    assert it.language == "de" and "\\_\\_\\_\\_\\_" in it.stem


def test_short_answer_case_insensitive_mapping() -> None:
    decl = """<qti-response-declaration identifier="R" cardinality="single" base-type="string">
      <qti-correct-response><qti-value>
        Kat </qti-value></qti-correct-response><qti-mapping>
      <qti-map-entry map-key="Kat" mapped-value="1" case-sensitive="false"/>
      <qti-map-entry map-key="poes" mapped-value="1" case-sensitive="false"/></qti-mapping>
      </qti-response-declaration>"""
    data = item('<p>Dier: <qti-text-entry-interaction response-identifier="R"/></p>', decl)
    (it,) = get_importer("qti30").read(data, filename="s.xml").items
    assert it.answer.accepted == ["Kat", "poes"] and not it.answer.case_sensitive


def test_inline_choice_and_feedback() -> None:
    decl = """<qti-response-declaration identifier="R" cardinality="single" base-type="identifier">
      <qti-correct-response><qti-value>J</qti-value></qti-correct-response>
      </qti-response-declaration>"""
    body = """<p>Het is <qti-inline-choice-interaction response-identifier="R" shuffle="false">
      <qti-inline-choice identifier="J">juist</qti-inline-choice>
      <qti-inline-choice identifier="O">onjuist</qti-inline-choice>
      </qti-inline-choice-interaction>.</p>"""
    fb = """<qti-modal-feedback outcome-identifier="FEEDBACK" identifier="c" show-hide="show">
      <qti-content-body>Goed!</qti-content-body></qti-modal-feedback>"""
    data = item(body, decl, fb)
    (it,) = get_importer("qti30").read(data, filename="i.xml").items
    assert it.type == "single_choice" and [o.text for o in it.options] == ["juist", "onjuist"]
    assert it.options[0].correct and not it.shuffle and it.general_feedback == "Goed!"


def test_extended_text_is_essay() -> None:
    decl = """<qti-response-declaration identifier="R" cardinality="single" base-type="string"/>"""
    body = """<p>Explain.</p><qti-extended-text-interaction response-identifier="R"/>"""
    (it,) = get_importer("qti30").read(item(body, decl), filename="e.xml").items
    assert it.type == "essay" and it.stem == "Explain."


def test_two_gaps_split_and_reported() -> None:
    decl = "".join(f"""<qti-response-declaration identifier="R{k}" cardinality="single"
      base-type="string"><qti-correct-response><qti-value>w{k}</qti-value>
      </qti-correct-response></qti-response-declaration>""" for k in (1, 2))
    body = ('<p>a <qti-text-entry-interaction response-identifier="R1"/> b '
            '<qti-text-entry-interaction response-identifier="R2"/></p>')
    res = get_importer("qti30").read(item(body, decl), filename="g.xml")
    assert [i.answer.accepted for i in res.items] == [["w1"], ["w2"]]
    assert [i.id for i in res.items] == ["x1-1", "x1-2"]
    assert any("split" in p.message for p in res.problems)
