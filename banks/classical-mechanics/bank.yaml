schema: quizgen-bank/1
name: classical-mechanics
title: "Classical Mechanics (B.Sc. III Physics Paper XV, Ch. 1)"
description: >-
  Questions on Newtonian mechanics of a particle and of a system of particles,
  constraints, virtual work, D'Alembert's principle, Lagrange's equations and their
  simple applications (simple pendulum, linear harmonic oscillator, Atwood's machine).
  items/00-seed-mcq.yaml holds the 21 multiple-choice questions printed at the end of the
  seed chapter (source/000_177a6ea2e813786c.txt, an OCR transcript of "B. Sc. III Year
  Physics Paper XV, Ch. 1 Classical Mechanics"), in document order with the seed's keys;
  their wording is the seed's, cleaned of OCR damage, and their explanations are drawn
  from the chapter with its physics corrected (see NOTES.md). The remaining items and all
  explanations are hand-authored for this bank and licensed CC-BY-4.0.
language: en
licence: CC-BY-4.0
sources:
  - document: source/000_177a6ea2e813786c.txt
    title: "B. Sc. III Year Physics Paper XV, Ch. 1 Classical Mechanics"
