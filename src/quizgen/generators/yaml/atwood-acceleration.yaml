schema: quizgen-generator/1
id: atwood.acceleration-declarative
aliases: [yaml.atwood-acceleration]
version: "1"
title: Atwood machine — acceleration
topic: classical-mechanics/lagrange/atwood
difficulty: 2
bloom: apply
tags: [atwood, lagrange, yaml]
params:
  - {name: m1, unit: kg, low: 1.5, high: 10.0, step: 0.5, symbol: "m_1"}
  - {name: m2, unit: kg, low: 1.0, high: 9.5, step: 0.5, symbol: "m_2"}
  - {name: g, unit: m/s^2, choices: [9.81]}
constraints:
  - "m1 >= m2 + 0.5"
model: atwood
given: [m1, m2, g]
unknown: a
answer: {unit: m/s^2, sig_figs: 3, tolerance_rel: 0.01}
figure: {kind: atwood, args: {m1_kg: m1, m2_kg: m2}}
stem: |
  An ideal Atwood machine carries the masses $m_1 = {{ m1_tex }}$ and $m_2 = {{ m2_tex }}$
  on a light inextensible string over a light frictionless pulley. Taking $g = {{ g_tex }}$,
  what is the magnitude of the acceleration of the masses?
explanation: |
  With $x$ the distance $m_1$ has descended, $T = \tfrac12 (m_1 + m_2)\dot x^2$ and
  $V = -(m_1 - m_2) g x$. The Euler–Lagrange equation gives $(m_1 + m_2)\ddot x = (m_1 - m_2) g$.
distractors:
  - misconception: inverted-ratio
    expression: "(m1 + m2)*g/(m1 - m2)"
    feedback: "This is (m₁ + m₂)g/(m₁ − m₂), larger than g: the fraction is upside down; the net force (m₁ − m₂)g is divided by the total mass m₁ + m₂."
  - misconception: sum-for-difference
    expression: "(m1 + m2)*g/(m1 + m2)"
    feedback: "This is free fall: with a sum where the difference belongs, the masses cancel and a = g."
  - misconception: one-mass-only
    expression: "(m1 - m2)*g/m1"
    feedback: "Both masses are accelerated: divide the net force by m₁ + m₂, not by m₁ alone."
  - misconception: doubled
    expression: "2*(m1 - m2)*g/(m1 + m2)"
    feedback: "This is twice the acceleration: a = (m₁ − m₂)g/(m₁ + m₂) has no factor 2."
