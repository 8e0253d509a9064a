# A 20-question paper drawn only from the bank's own items (no generators), in two sets
# that hold the same questions in different orders with balanced answer letters.
# Build:  quizgen paper build banks/classical-mechanics/papers/class-test-static.yaml --out out/
title: "Classical Mechanics: Class Test"
institution: "Department of Physics"
course: "B.Sc. III Year Physics, Paper XV"
paper_code: "PHY-XV/CT1"
date: 2025-09-15
duration_minutes: 45
instructions:
  - Answer **all** questions.
  - Each multiple-choice question has exactly one correct option.
  - Mark your answers on the OMR answer sheet with a dark pen.
sets: 2
seed: 15092025
vary: order
negative_marking: {fraction: 0.25}
sections:
  - title: "Multiple choice (from the chapter)"
    bank: classical-mechanics
    tags: [seed]
    types: [single_choice]
    count: 12
    marks: 1
  - title: "True or false"
    bank: classical-mechanics
    types: [true_false]
    count: 5
    marks: 1
  - title: "Short calculations"
    instructions: "Give numerical answers to three significant figures, with units."
    bank: classical-mechanics
    types: [numeric]
    difficulty: [1, 2]
    count: 3
    marks: 2
