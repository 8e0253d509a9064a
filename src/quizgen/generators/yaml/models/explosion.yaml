schema: quizgen-model/1
name: explosion
description: >
  A body of mass M at rest splits into two fragments moving in opposite directions;
  the total momentum stays zero (speeds v1 and v2 are magnitudes).
variables:
  M: kg
  m1: kg
  v1: m/s
  v2: m/s
positive: [M, m1, v1, v2]
symbols: {M: "M", m1: "m_1", v1: "v_1", v2: "v_2"}
equations:
  - "m1*v1 = (M - m1)*v2"
