"""quizgen: question banks, parametric physics generators, exam papers and LMS exports."""

__version__ = "0.1.0"
