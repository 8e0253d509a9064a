schema: quizgen-model/1
name: inelastic
description: Perfectly inelastic collision in one dimension; momentum is conserved.
variables:
  m1: kg
  m2: kg
  v1: m/s
  v2: m/s
  v: m/s
positive: [m1, m2]
symbols: {m1: "m_1", m2: "m_2", v1: "v_1", v2: "v_2", v: "v"}
equations:
  - "(m1 + m2)*v = m1*v1 + m2*v2"
