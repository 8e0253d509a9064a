schema: quizgen-generator/1
id: pendulum.small-angle-period-declarative
aliases: [yaml.pendulum-small-angle-period]
version: "1"
title: Simple pendulum — small-angle period
topic: classical-mechanics/lagrange/pendulum
difficulty: 1
bloom: apply
tags: [pendulum, small-angle, yaml]
params:
  - {name: l, unit: m, low: 0.20, high: 3.00, step: 0.05}
  - {name: theta0, unit: deg, low: 2, high: 10, step: 1, symbol: "\\theta_0"}
  - {name: g, unit: m/s^2, choices: [9.81]}
model: pendulum
given: [l, g]
unknown: T
answer: {unit: s, sig_figs: 3, tolerance_rel: 0.01}
figure: {kind: pendulum, args: {length_m: l, theta_deg: theta0}}
stem: |
  A simple pendulum of length $l = {{ l_tex }}$ is released from rest at an amplitude
  $\theta_0 = {{ theta0_tex }}$. Using the small-angle approximation $\sin\theta \approx \theta$
  (valid here because $\theta_0 \le 10^\circ$) and $g = {{ g_tex }}$, what is its period?
explanation: |
  $L = \tfrac12 m l^2 \dot\theta^2 + m g l\cos\theta$ gives $\ddot\theta + (g/l)\sin\theta = 0$;
  with $\sin\theta \approx \theta$ the motion is harmonic with $\omega = \sqrt{g/l}$.
distractors:
  - misconception: forgot-2pi
    expression: "sqrt(l/g)"
    feedback: "This is √(l/g) = 1/ω: the period is T = 2π√(l/g)."
  - misconception: inverted-ratio
    expression: "2*pi*sqrt(g/l)"
    feedback: "This uses √(g/l): the period is T = 2π√(l/g)."
  - misconception: wrong-power
    expression: "2*pi*l/g"
    feedback: "This is 2πl/g without the square root: T = 2π√(l/g)."
  - misconception: period-for-frequency
    expression: "sqrt(g/l)/(2*pi)"
    feedback: "This is the frequency f = 1/T in Hz: the question asks for the period."
