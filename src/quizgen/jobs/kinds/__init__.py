"""The built-in job kinds, one module each (listed in ``quizgen.jobs.registry.BUILTIN``)."""
