"""The exam loop: individual copies of a paper, their answer sheets' responses, marks, analysis.

Pure core: nothing here reads files, databases or images. :mod:`quizgen.exam.manifest` is what a
build writes down about every copy (the keys included); :mod:`quizgen.exam.responses` is what a
scan, a review or an LMS report says each student answered.
"""
