schema: quizgen-generator/1
id: momentum.explosion-declarative
aliases: [yaml.explosion-fragment-speed]
version: "1"
title: Explosion at rest — speed of the second fragment
topic: classical-mechanics/system/conservation-laws
difficulty: 2
bloom: apply
tags: [momentum, explosion, yaml]
params:
  - {name: M, unit: kg, low: 2.0, high: 20.0, step: 0.5}
  - {name: m1, unit: kg, low: 0.5, high: 10.0, step: 0.5}
  - {name: v1, unit: m/s, low: 2, high: 40, step: 1}
constraints:
  - "m1 <= M - 0.5"
model: explosion
given: [M, m1, v1]
unknown: v2
answer: {unit: m/s, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  A body of mass $M = {{ M_tex }}$ at rest explodes into two pieces. One piece, of mass
  $m_1 = {{ m1_tex }}$, flies off with speed $v_1 = {{ v1_tex }}$. With what speed does the
  other piece move?
explanation: |
  The total momentum is zero before and after: $m_1 v_1 = (M - m_1) v_2$, the two pieces
  moving in opposite directions.
distractors:
  - misconception: whole-mass-used
    expression: "m1*v1/M"
    feedback: "This divides by the whole mass M: the other piece has mass M − m₁."
  - misconception: inverted-ratio
    expression: "(M - m1)*v1/m1"
    feedback: "The masses are swapped: m₁v₁ = (M − m₁)v₂ gives v₂ = m₁v₁/(M − m₁)."
  - misconception: momentum-not-vector
    expression: "v1"
    feedback: "Equal and opposite momenta, not equal speeds: the lighter piece is faster."
  - misconception: total-momentum-for-velocity
    expression: "m1*v1"
    feedback: "This is the momentum m₁v₁ (in kg m/s): divide it by the other piece's mass M − m₁."
