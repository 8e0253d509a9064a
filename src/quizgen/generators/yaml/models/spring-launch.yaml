schema: quizgen-model/1
name: spring-launch
description: >
  A compressed ideal spring launches a block on a frictionless horizontal surface:
  the spring energy ½kx² becomes kinetic energy ½mv².
variables:
  k: N/m
  x: m
  m: kg
  v: m/s
positive: [k, x, m, v]
equations:
  - "1/2*k*x^2 = 1/2*m*v^2"
