"""The Celery adapter: one task per chunk, a join task, acknowledged late.

``QUIZGEN_BROKER_URL`` is ``redis://…`` or ``amqp://…``; ``QUIZGEN_QUEUE`` names the queue
(several deployments, or test runs, can share one broker). Tasks carry only a job id and a
chunk number: what to do is in the database and the file store, which every worker shares.

A task is acknowledged after it ran (``acks_late``), and a task whose worker died is given
back (``reject_on_worker_lost``; RabbitMQ requeues a dead connection's messages at once,
Redis after ``QUIZGEN_BROKER_VISIBILITY_TIMEOUT``). Running a chunk twice is harmless (see
:mod:`quizgen.jobs.execute`), so a killed worker costs only the chunks it was running.
Each worker takes one task at a time per slot (prefetch 1), so chunks spread over workers.
"""

from __future__ import annotations

import socket
from typing import TYPE_CHECKING, Any

from quizgen.settings import Settings

if TYPE_CHECKING:
    from celery import Celery

CHUNK = "quizgen.jobs.chunk"
JOIN = "quizgen.jobs.join"
_APPS: dict[tuple[str, str], Celery] = {}


def celery_app(settings: Settings) -> Celery:
    """The Celery application for these settings (one per broker URL and queue)."""
    key = (settings.broker_url, settings.queue)
    app = _APPS.get(key)
    if app is None:
        app = _APPS[key] = _make(settings)
    return app


def _make(settings: Settings) -> Celery:
    from celery import Celery

    app = Celery("quizgen", broker=settings.broker_url, set_as_current=False)
    app.conf.update(
        task_default_queue=settings.queue,
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        task_acks_on_failure_or_timeout=True,
        task_ignore_result=True,
        worker_prefetch_multiplier=1,
        worker_enable_remote_control=False,  # no broadcast queues shared with other apps
        worker_send_task_events=False,
        broker_connection_retry_on_startup=True,
        broker_transport_options={"visibility_timeout": settings.broker_visibility_timeout},
        worker_hijack_root_logger=False,
        task_serializer="json",
        accept_content=["json"],
    )

    def _ctx() -> Any:
        from quizgen.jobs.context import worker_context

        return worker_context(settings)

    @app.task(name=CHUNK, acks_late=True, reject_on_worker_lost=True)  # type: ignore[untyped-decorator]
    def chunk(job_id: str, seq: int) -> None:
        from quizgen.jobs import execute

        worker = f"{socket.gethostname()}:{_pid()}"
        ctx = _ctx()
        try:
            ready = execute.run_chunk(ctx, job_id, int(seq), worker)
        except Exception:  # the job's rows could not be updated: never leave it running
            execute.fail_lost(ctx, job_id)
            raise
        if ready:
            app.send_task(JOIN, args=(job_id,), queue=settings.queue)

    @app.task(name=JOIN, acks_late=True, reject_on_worker_lost=True)  # type: ignore[untyped-decorator]
    def join(job_id: str) -> None:
        from quizgen.jobs import execute

        ctx = _ctx()
        try:
            execute.join(ctx, job_id)
        except Exception:
            execute.fail_lost(ctx, job_id)
            raise

    return app


def _pid() -> int:
    import os

    return os.getpid()


def send_chunks(app: Celery, settings: Settings, job_id: str, chunks: int) -> None:
    with app.producer_or_acquire() as producer:
        if chunks == 0:
            app.send_task(JOIN, args=(job_id,), queue=settings.queue, producer=producer)
        for seq in range(chunks):
            app.send_task(CHUNK, args=(job_id, seq), queue=settings.queue, producer=producer)


def run_worker(settings: Settings, concurrency: int, loglevel: str = "INFO") -> None:
    """``quizgen worker``: consume the queue with ``concurrency`` slots until stopped."""
    import gc
    import os

    from quizgen.jobs.registry import preload

    preload(warm=True)  # before the pool's threads start forking chunk processes
    # what the worker has made so far lives as long as it does: kept out of the collector's
    # generations, it is not scanned again, nor copied page by page into every child
    gc.collect()
    gc.freeze()
    app = celery_app(settings)
    app.worker_main(argv=[
        "worker", f"--concurrency={concurrency}", "--pool=threads",
        f"--queues={settings.queue}", f"--hostname=quizgen-{os.getpid()}@%h",
        "--without-gossip", "--without-mingle", "--without-heartbeat",
        f"--loglevel={loglevel}",
    ])
