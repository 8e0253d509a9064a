schema: quizgen-generator/1
id: energy.spring-launch-speed
aliases: [yaml.spring-launch-speed]
version: "1"
title: Spring launcher — speed from energy conservation
topic: classical-mechanics/particle/energy-conservation
difficulty: 2
bloom: apply
tags: [energy, spring, yaml]
params:
  - {name: k, unit: N/m, low: 50, high: 1000, step: 25}
  - {name: x, unit: cm, low: 2.0, high: 20.0, step: 0.5}
  - {name: m, unit: kg, low: 0.10, high: 2.00, step: 0.05}
model: spring-launch
given: [k, x, m]
unknown: v
answer: {unit: m/s, sig_figs: 3, tolerance_rel: 0.01}
figure: {kind: spring_mass, args: {k_n_per_m: k, m_kg: m}}
stem: |
  A block of mass $m = {{ m_tex }}$ rests against an ideal spring of stiffness $k = {{ k_tex }}$
  compressed by ${{ x_tex }}$ on a frictionless horizontal surface. The spring is released.
  With what speed does the block leave the spring?
explanation: |
  Only the conservative spring force does work, so the energy is conserved:
  $\tfrac12 k x^2 = \tfrac12 m v^2$; take the positive root and $x$ in metres.
distractors:
  - misconception: wrong-power
    expression: "k*x^2/m"
    feedback: "That is v², not v: take the square root."
  - misconception: missing-half
    expression: "sqrt(k*x^2/(2*m))"
    feedback: "The factor ½ appears on both sides (½kx² = ½mv²) and cancels."
  - misconception: unit-prefix-slip
    expression: "sqrt(k/m)*(100*x)"
    feedback: "The compression is given in centimetres: convert it to metres (1 cm = 0.01 m)."
  - misconception: inverted-ratio
    expression: "sqrt(m/k)*x"
    feedback: "This uses √(m/k): ½kx² = ½mv² gives v = x√(k/m)."
