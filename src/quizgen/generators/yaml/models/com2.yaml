schema: quizgen-model/1
name: com2
description: Centre of mass of two particles on a line.
variables:
  m1: kg
  m2: kg
  x1: m
  x2: m
  X: m
positive: [m1, m2]
symbols: {m1: "m_1", m2: "m_2", x1: "x_1", x2: "x_2", X: "X_{\\mathrm{cm}}"}
equations:
  - "X = (m1*x1 + m2*x2)/(m1 + m2)"
