schema: quizgen-model/1
name: atwood
description: >
  Ideal Atwood machine: two masses on a light inextensible string over a light frictionless
  pulley; m1 descends. From the Lagrangian L = ½(m1 + m2)ẋ² + (m1 − m2) g x.
variables:
  m1: kg
  m2: kg
  g: m/s^2
  a: m/s^2
  T: N
positive: [m1, m2, g, T]
symbols: {m1: "m_1", m2: "m_2", T: "T"}
equations:
  - "a = (m1 - m2)*g/(m1 + m2)"
  - "T = 2*m1*m2*g/(m1 + m2)"
