schema: quizgen-generator/1
id: energy.free-fall-speed
aliases: [yaml.free-fall-speed]
version: "1"
title: Free fall — speed from energy conservation
topic: classical-mechanics/particle/work-energy
difficulty: 1
bloom: apply
tags: [energy, gravity, yaml]
params:
  - {name: m, unit: kg, low: 0.5, high: 10.0, step: 0.5}
  - {name: h, unit: m, low: 1.0, high: 50.0, step: 0.5}
  - {name: g, unit: m/s^2, choices: [9.81]}
model: free-fall
given: [m, g, h]
unknown: v
answer: {unit: m/s, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  A stone of mass $m = {{ m_tex }}$ is released from rest at a height $h = {{ h_tex }}$ above
  the ground. Neglecting air resistance and taking $g = {{ g_tex }}$, with what speed does it
  reach the ground?
explanation: |
  The work done by gravity, $mgh$, equals the gain in kinetic energy $\tfrac12 m v^2$; the
  mass cancels.
distractors:
  - misconception: missing-half
    expression: "sqrt(g*h)"
    feedback: "This is √(gh): mgh = ½mv² gives v² = 2gh; the factor 2 under the root is missing."
  - misconception: wrong-power
    expression: "2*g*h"
    feedback: "That is v², not v: take the square root."
  - misconception: mass-for-weight
    expression: "sqrt(2*m*g*h)"
    feedback: "The mass cancels: mgh = ½mv² gives v = √(2gh) for any mass."
  - misconception: doubled
    expression: "2*sqrt(2*g*h)"
    feedback: "This is twice the speed: v = √(2gh)."
