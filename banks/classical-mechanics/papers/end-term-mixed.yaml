# A 30-question end-term paper in four sets. Bank items are shared by every set (in another
# order); each set draws its own variants of the same generators ("vary: variants"), so
# neighbouring candidates see different numbers. Build with keys, solutions and OMR sheet:
#   quizgen paper build banks/classical-mechanics/papers/end-term-mixed.yaml --out out/ --answer-sheet
title: "Classical Mechanics: End-Term Examination"
institution: "Department of Physics"
course: "B.Sc. III Year Physics, Paper XV"
paper_code: "PHY-XV/ET"
date: 2025-11-28
duration_minutes: 90
instructions:
  - Answer **all** questions. Use $g = {{const:g}}\ \mathrm{m\,s^{-2}}$ where needed.
  - Sections A and B are multiple choice with one correct option each.
  - Non-programmable calculators are allowed.
sets: 4
seed: 28112025
vary: variants
negative_marking: {fraction: 0.25}
sections:
  - title: "Concepts"
    bank: classical-mechanics
    types: [single_choice]
    count: 12
    marks: 1
  - title: "Problems (multiple choice)"
    generator: pendulum.small-angle-period
    count: 2
    marks: 2
  - generator: atwood.acceleration
    count: 2
    marks: 2
  - generator: oscillator.period
    count: 2
    marks: 2
  - generator: momentum.collision-inelastic
    count: 2
    marks: 2
  - generator: energy.incline-speed
    count: 2
    marks: 2
  - title: "Numerical answers"
    instructions: "Write the value with its unit in the space provided."
    generator: atwood.tension
    form: numeric
    count: 2
    marks: 3
  - generator: com.particle-system
    form: numeric
    count: 2
    marks: 3
  - title: "Lagrangian mechanics"
    bank: classical-mechanics
    topic: classical-mechanics/lagrange
    types: [true_false, multiple_choice]
    count: 4
    marks: 2
