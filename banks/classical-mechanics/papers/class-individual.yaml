# One individual paper per student of a class list: each student gets their own question
# order, option order and generator variants, drawn from (seed, student id), so a lost
# paper can be rebuilt exactly. print.pdf holds every student's paper in roster order, each
# padded to an even page count for two-sided printing and followed by their answer sheet.
# Build:  quizgen paper build banks/classical-mechanics/papers/class-individual.yaml --out class/
title: "Classical Mechanics: Mid-Term Test"
institution: "Department of Physics"
course: "B.Sc. III Year Physics, Paper XV"
paper_code: "PHY-XV/MT"
date: 2025-10-20
duration_minutes: 45
instructions:
  - Answer **all** questions. Use $g = {{const:g}}\ \mathrm{m\,s^{-2}}$ where needed.
  - Mark your answers on the answer sheet after your paper, with a dark pen.
seed: 20102025
vary: variants
roster: class-list.csv      # columns id,name (and any others); or `copies: 40` for anonymous papers
answer_sheets: inline       # or `separate`: every sheet in sheets.pdf
negative_marking: {fraction: 0.25}
sections:
  - title: "Concepts"
    bank: classical-mechanics
    types: [single_choice]
    count: 6
    marks: 1
  - title: "Problems"
    generator: atwood.acceleration
    count: 1
    marks: 2
  - generator: pendulum.small-angle-period
    count: 1
    marks: 2
  - title: "Numerical answers"
    instructions: "Write the value with its unit in the space provided."
    generator: atwood.tension
    form: numeric
    count: 1
    marks: 2
