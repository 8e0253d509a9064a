"""One router module per resource; :func:`quizgen.api.app.create_app` includes them all."""
