schema: quizgen-model/1
name: sho
description: Mass on an ideal spring (simple harmonic oscillator), L = ½mẋ² − ½kx².
variables:
  m: kg
  k: N/m
  omega: rad/s
  T: s
  f: Hz
positive: [m, k, omega, T, f]
symbols: {omega: "\\omega", T: "T"}
equations:
  - "omega = sqrt(k/m)"
  - "T = 2*pi/omega"
  - "f = 1/T"
