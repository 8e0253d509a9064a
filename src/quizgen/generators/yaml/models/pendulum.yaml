schema: quizgen-model/1
name: pendulum
description: Simple pendulum in the small-angle approximation (sin θ ≈ θ), θ̈ + (g/l) θ = 0.
variables:
  l: m
  g: m/s^2
  T: s
positive: [l, g, T]
equations:
  - "T = 2*pi*sqrt(l/g)"
