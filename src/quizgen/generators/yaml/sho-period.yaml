schema: quizgen-generator/1
id: oscillator.period-declarative
aliases: [yaml.sho-period]
version: "1"
title: Spring–mass oscillator — period
topic: classical-mechanics/lagrange/oscillator
difficulty: 1
bloom: apply
tags: [oscillator, period, yaml]
params:
  - {name: m, unit: kg, low: 0.2, high: 5.0, step: 0.1}
  - {name: k, unit: N/m, low: 10, high: 500, step: 10}
model: sho
given: [m, k]
unknown: T
answer: {unit: s, sig_figs: 3, tolerance_rel: 0.01}
figure: {kind: spring_mass, args: {k_n_per_m: k, m_kg: m}}
stem: |
  A block of mass $m = {{ m_tex }}$ on a frictionless surface is attached to an ideal spring
  of stiffness $k = {{ k_tex }}$. What is the period of its oscillations?
explanation: |
  $L = \tfrac12 m\dot x^2 - \tfrac12 k x^2$ gives $m\ddot x + kx = 0$, so $\omega = \sqrt{k/m}$
  and $T = 2\pi/\omega$.
distractors:
  - misconception: forgot-2pi
    expression: "sqrt(m/k)"
    feedback: "This is √(m/k) = 1/ω: the period is T = 2π√(m/k)."
  - misconception: inverted-ratio
    expression: "2*pi*sqrt(k/m)"
    feedback: "This uses √(k/m): the period is T = 2π√(m/k)."
  - misconception: period-for-frequency
    expression: "sqrt(k/m)/(2*pi)"
    feedback: "This is the frequency f = 1/T in Hz: the question asks for the period."
  - misconception: wrong-power
    expression: "2*pi*m/k"
    feedback: "This is 2πm/k without the square root: T = 2π√(m/k)."
