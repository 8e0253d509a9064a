schema: quizgen-generator/1
id: atwood.tension-declarative
aliases: [yaml.atwood-tension]
version: "1"
title: Atwood machine — string tension
topic: classical-mechanics/lagrange/atwood
difficulty: 3
bloom: apply
tags: [atwood, newton, yaml]
params:
  - {name: m1, unit: kg, low: 1.5, high: 10.0, step: 0.5}
  - {name: m2, unit: kg, low: 1.0, high: 9.5, step: 0.5}
  - {name: g, unit: m/s^2, choices: [9.81]}
constraints:
  - "m1 >= m2 + 0.5"
model: atwood
given: [m1, m2, g]
unknown: T
answer: {unit: N, sig_figs: 3, tolerance_rel: 0.01}
figure: {kind: atwood, args: {m1_kg: m1, m2_kg: m2}}
stem: |
  In an ideal Atwood machine the masses $m_1 = {{ m1_tex }}$ and $m_2 = {{ m2_tex }}$ hang
  from a light string over a light frictionless pulley ($g = {{ g_tex }}$). What is the
  tension in the string while the masses move?
explanation: |
  Newton's second law for each mass: $m_1 a = m_1 g - T$ and $m_2 a = T - m_2 g$.
  Eliminating $a$ gives the tension.
distractors:
  - misconception: missing-factor-2
    expression: "m1*m2*g/(m1 + m2)"
    feedback: "This is m₁m₂g/(m₁ + m₂): the factor 2 of T = 2m₁m₂g/(m₁ + m₂) is missing."
  - misconception: tension-equals-weight
    expression: "m1*g"
    feedback: "This is m₁g, the weight of the heavier mass: m₁ accelerates downwards, so the tension is less than m₁g."
  - misconception: tension-equals-weight
    expression: "m2*g"
    feedback: "This is m₂g, the weight of the lighter mass: m₂ accelerates upwards, so the tension exceeds m₂g."
  - misconception: sum-for-difference
    expression: "2*m1*m2*g/(m1 - m2)"
    feedback: "This divides by m₁ − m₂: eliminating a from the two equations of motion gives T = 2m₁m₂g/(m₁ + m₂), with the sum."
