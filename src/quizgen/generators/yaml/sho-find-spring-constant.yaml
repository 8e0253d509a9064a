schema: quizgen-generator/1
id: oscillator.spring-constant
aliases: [yaml.sho-find-spring-constant]
version: "1"
title: Spring–mass oscillator — spring constant from the period
topic: classical-mechanics/lagrange/oscillator
difficulty: 2
bloom: analyze
tags: [oscillator, inverse-problem, yaml]
params:
  - {name: m, unit: g, low: 100, high: 2000, step: 50}
  - {name: T, unit: s, low: 0.3, high: 3.0, step: 0.05}
model: sho
given: [m, T]
unknown: k
answer: {unit: N/m, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  A mass of ${{ m_tex }}$ on an ideal spring oscillates with period $T = {{ T_tex }}$.
  What is the spring constant $k$?
explanation: |
  From $T = 2\pi\sqrt{m/k}$: $k = 4\pi^2 m / T^2$, with $m$ in kilograms.
distractors:
  - misconception: forgot-2pi
    expression: "m/T^2"
    feedback: "This is m/T²: from T = 2π√(m/k), k = 4π²m/T²; the factor 4π² is missing."
  - misconception: wrong-power
    expression: "4*pi^2*m/T"
    feedback: "This divides by T, not T²: squaring T = 2π√(m/k) gives k = 4π²m/T²."
  - misconception: unit-prefix-slip
    expression: "4*pi^2*(1000*m)/T^2"
    feedback: "The mass is given in grams: convert it to kilograms before substituting (1 g = 0.001 kg)."
  - misconception: missing-factor-2
    expression: "2*pi^2*m/T^2"
    feedback: "This is 2π²m/T²: squaring 2π gives 4π², so k = 4π²m/T²."
