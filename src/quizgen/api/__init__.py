"""The REST API (FastAPI): ``create_app()`` in :mod:`quizgen.api.app`."""
