schema: quizgen-generator/1
id: momentum.collision-inelastic-declarative
aliases: [yaml.collision-inelastic]
version: "1"
title: Perfectly inelastic collision — common final velocity
topic: classical-mechanics/particle/linear-momentum
difficulty: 2
bloom: apply
tags: [momentum, collision, yaml]
params:
  - {name: m1, unit: kg, low: 0.5, high: 5.0, step: 0.5}
  - {name: m2, unit: kg, low: 0.5, high: 5.0, step: 0.5}
  - {name: v1, unit: m/s, low: 1.0, high: 10.0, step: 0.5}
  - {name: v2, unit: m/s, low: -3.0, high: 0.0, step: 0.5}
constraints:
  - "m1*v1 + m2*v2 >= 0.5"
model: inelastic
given: [m1, m2, v1, v2]
unknown: v
answer: {unit: m/s, sig_figs: 3, tolerance_rel: 0.01}
stem: |
  A cart of mass $m_1 = {{ m1_tex }}$ moving with velocity $v_1 = {{ v1_tex }}$ collides
  with a cart of mass $m_2 = {{ m2_tex }}$
  {%- if v2 < 0 %} whose velocity is $v_2 = {{ v2_tex }}$ (velocities along the same axis;
  the negative sign means this cart moves towards the first){% else %} that is at rest{% endif %}.
  The carts stick together. What is their common velocity just after the collision?
explanation: |
  No external horizontal force acts, so the total momentum is conserved:
  $(m_1 + m_2) v = m_1 v_1 + m_2 v_2$.
distractors:
  - misconception: one-mass-only
    expression: "(m1*v1 + m2*v2)/m1"
    feedback: "The carts move off together: divide the total momentum by m₁ + m₂, not by m₁ alone."
  - misconception: momentum-not-vector
    expression: "(m1*v1 - m2*v2)/(m1 + m2)"
    feedback: "The velocity v₂ already carries its sign: the total momentum is m₁v₁ + m₂v₂, not m₁v₁ − m₂v₂."
  - misconception: mass-not-weighted
    expression: "(v1 + v2)/2"
    feedback: "This is the plain average of the velocities: weight each by its mass, v = (m₁v₁ + m₂v₂)/(m₁ + m₂)."
  - misconception: total-momentum-for-velocity
    expression: "m1*v1 + m2*v2"
    feedback: "This is the total momentum m₁v₁ + m₂v₂ (in kg m/s): divide by m₁ + m₂ to get the common velocity."
