"""Long work as jobs: paper builds, exports and imports run outside the request.

``service.JobService`` (submit, get, list, cancel, retry, wait — with owner checks) is what
the API and the CLI call. A job is split into chunks (a kind's ``plan``), each run by a
runner and recorded in the database, then joined into one result:

* ``runners.EmbeddedRunner`` — no broker configured: threads of this process, each chunk in
  a limited, killable child process (``quizgen.api.limits.run_stoppable``);
* ``celery_app`` — ``QUIZGEN_BROKER_URL=redis://…|amqp://…``: ``quizgen worker`` processes on
  any machine that shares the database and the file store.

Kinds register in ``registry`` (``kinds/paper.py``, ``kinds/export.py``, ``kinds/imports.py``).
"""
