schema: quizgen-generator/1
id: atwood.heavier-mass
aliases: [yaml.atwood-find-mass]
version: "1"
title: Atwood machine — find the heavier mass from the acceleration
topic: classical-mechanics/lagrange/atwood
difficulty: 3
bloom: analyze
tags: [atwood, inverse-problem, yaml]
params:
  - {name: a, unit: m/s^2, low: 0.5, high: 6.0, step: 0.1}
  - {name: m2, unit: kg, low: 1.0, high: 5.0, step: 0.5}
  - {name: g, unit: m/s^2, choices: [9.81]}
model: atwood
given: [a, m2, g]
unknown: m1
answer: {unit: kg, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  In an ideal Atwood machine the lighter mass is $m_2 = {{ m2_tex }}$. When released, the
  masses accelerate at $a = {{ a_tex }}$ ($g = {{ g_tex }}$). What is the heavier mass $m_1$?
explanation: |
  The same model as the forward problem, $a = \dfrac{(m_1 - m_2) g}{m_1 + m_2}$, solved for $m_1$.
distractors:
  - misconception: inverted-ratio
    expression: "m2*(g - a)/(g + a)"
    feedback: "This is m₂(g − a)/(g + a), less than m₂: solving a = (m₁ − m₂)g/(m₁ + m₂) for m₁ gives m₁ = m₂(g + a)/(g − a)."
  - misconception: doubled
    expression: "2*m2*(g + a)/(g - a)"
    feedback: "This is twice the heavier mass: m₁ = m₂(g + a)/(g − a) has no factor 2."
  - misconception: sum-for-difference
    expression: "m2*(g + a)/(g + a) + m2*a/g"
    feedback: "Keep the difference m₁ − m₂ when you rearrange a = (m₁ − m₂)g/(m₁ + m₂)."
  - misconception: wrong-sign
    expression: "m2*(g - a)/(a - g) + 2*m2"
    feedback: "This equals m₂: with equal masses the machine would not accelerate at all; m₁ = m₂(g + a)/(g − a)."
