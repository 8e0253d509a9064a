schema: quizgen-generator/1
id: com.two-particles
aliases: [yaml.com-two-particles]
version: "1"
title: Centre of mass of two particles on a line
topic: classical-mechanics/system/centre-of-mass
difficulty: 1
bloom: apply
tags: [centre-of-mass, yaml]
params:
  - {name: m1, unit: kg, low: 0.5, high: 6.0, step: 0.5}
  - {name: m2, unit: kg, low: 0.5, high: 6.0, step: 0.5}
  - {name: x1, unit: m, low: 0.0, high: 2.0, step: 0.1}
  - {name: x2, unit: m, low: 3.0, high: 8.0, step: 0.1}
constraints:
  - "m1 >= m2 + 0.5"
model: com2
given: [m1, m2, x1, x2]
unknown: X
answer: {unit: m, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  A particle of mass $m_1 = {{ m1_tex }}$ sits at $x_1 = {{ x1_tex }}$ and a particle of mass
  $m_2 = {{ m2_tex }}$ at $x_2 = {{ x2_tex }}$ on the $x$ axis. Where is their centre of mass?
explanation: |
  The centre of mass is the mass-weighted mean position, $X_{\mathrm{cm}} = \sum m_i x_i / \sum m_i$.
distractors:
  - misconception: mass-not-weighted
    expression: "(x1 + x2)/2"
    feedback: "This is the midpoint (x₁ + x₂)/2: weight each position by its mass, X = (m₁x₁ + m₂x₂)/(m₁ + m₂)."
  - misconception: lever-arm-inverted
    expression: "(m2*x1 + m1*x2)/(m1 + m2)"
    feedback: "Each position is weighted by its own mass: the masses were swapped."
  - misconception: total-momentum-for-velocity
    expression: "m1*x1 + m2*x2"
    feedback: "Σmᵢxᵢ must still be divided by the total mass M = m₁ + m₂."
  - misconception: one-mass-only
    expression: "(m1*x1 + m2*x2)/m1"
    feedback: "This divides by m₁ only: divide Σmᵢxᵢ by the total mass m₁ + m₂."
