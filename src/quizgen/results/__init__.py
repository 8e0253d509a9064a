"""The files of marking and analysis: results and gradebook CSVs, feedback PDFs, reports.

The edge of :mod:`quizgen.exam`: it reads manifests, responses and key-fix files, and writes
what the pure core computed. Student-facing output (feedback PDFs, the results link) shows a
student their own answers, the key and the worked solution of their own variant only.
"""
