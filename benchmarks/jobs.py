"""Benchmark of jobs: individual papers for a class on 1 and 2 ``quizgen worker`` processes.

Run::

    python benchmarks/jobs.py                        # 500 students × 30 questions, Redis
    python benchmarks/jobs.py --broker amqp://guest:guest@127.0.0.1:5672//
    python benchmarks/jobs.py --students 100 --json  # a smaller class; one JSON document

Measured, in a fresh data dir and file store, with the class's banks read as the API reads
them (the shipped bank through the database):

* in-process — ``quizgen.papers.individual.build_individual(workers=1)`` in one limited
               child of this process (the workers' niceness): every copy, then the join;
               the reference time per paper;
* 1 worker / 2 workers — the same build as a job (``POST /v1/papers`` does exactly this:
               ``JobService.submit``), in chunks sized from the class (or
               ``--copies-per-chunk`` students each), on one and then two
               ``quizgen worker --concurrency 1`` processes; from submit to the job's
               result written;
* speed-up   — 1-worker time / 2-worker time (target ≥ 1.8× on 2 cores);
* overhead   — (1-worker time − in-process time) / students, per paper, and as a share of
               the in-process time per paper (target < 5 %): what the queue, the database
               rows, the file store and the limited child per chunk add;
* CPU        — the same three runs counted in CPU seconds (this process's limited child;
               the workers and their children, from /proc, plus this process's submit, not
               its waiting): on a shared machine the wall-clock figures move with the
               others' load, these move much less;
* tiny job   — submit → succeeded for a ``ping`` job (no work), ``--pings`` times in a row on
               the two workers: p50 and p99 (ms).

The three builds' files are compared byte for byte (they must be equal).
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-c", "from quizgen.cli import main; main()"]


def _spec(students: int, questions: int, seed: int) -> Any:
    from quizgen.papers.spec import PaperSpec

    return PaperSpec.model_validate({
        "title": "Benchmark class", "seed": seed,
        "roster": [{"id": f"s{k:04d}", "name": f"Student {k}"} for k in range(1, students + 1)],
        "sections": [{"bank": "classical-mechanics", "count": questions}],
    })


class Workers:
    def __init__(self, env: dict[str, str], logs: Path) -> None:
        self.env = env
        self.logs = logs
        self.procs: list[subprocess.Popen[bytes]] = []

    def start(self) -> None:
        log = self.logs / f"worker-{len(self.procs)}.log"
        with open(log, "wb") as out:
            proc = subprocess.Popen([*CLI, "worker", "--concurrency", "1"], env=self.env,
                                    stdout=out, stderr=subprocess.STDOUT)
        self.procs.append(proc)
        deadline = time.monotonic() + 300
        while b"ready" not in log.read_bytes():
            if proc.poll() is not None or time.monotonic() > deadline:
                raise SystemExit(f"worker did not start: {log.read_text()[-2000:]}")
            time.sleep(0.1)

    def stop(self) -> None:
        for p in self.procs:
            p.send_signal(signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(60)
            except subprocess.TimeoutExpired:
                p.kill()
        self.procs = []


def _cpu_of(pids: list[int]) -> float:
    """CPU seconds (user + system, with reaped children) of live processes, from /proc."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in pids:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        total += sum(int(x) for x in fields[11:15]) / tick  # utime stime cutime cstime
    return total


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _reference(spec: Any, out: Path, candidates: Any) -> tuple[list[str], float, float]:
    """In the limited child: the in-process build's file names, the CPU seconds its copies
    took to build (up to the last copy built, as ``progress`` reports it) and its whole CPU
    seconds (the copies, then the join)."""
    from quizgen.papers.individual import build_individual

    copies = len(spec.roster)
    calls = [0]
    built = [0.0]
    start = time.process_time()

    def progress(_copy: str) -> None:  # once per copy built, then once per copy joined
        calls[0] += 1
        if calls[0] == copies:
            built[0] = time.process_time() - start

    result = build_individual(spec, out, workers=1, candidates=candidates, progress=progress)
    return [p.name for p in result.files], built[0], time.process_time() - start


POLL_SECONDS = 0.1  # a build's finish is seen within this


def _run_job(service: Any, owner: int, doc: dict[str, Any]) -> tuple[float, float, Any]:
    """Submit, wait: (seconds to the result, CPU seconds of the submit in this process, job).
    The waiting loop's own CPU is not counted: it is the benchmark's, not the queue's."""
    t0, c0 = time.perf_counter(), time.process_time()
    job = service.submit("paper", owner, doc)
    submit_cpu = time.process_time() - c0
    while True:
        job = service.ctx.jobs.get(job.id)
        if not job.active:
            break
        time.sleep(POLL_SECONDS)
    elapsed = time.perf_counter() - t0
    if job.state != "succeeded":
        raise SystemExit(f"job {job.id} {job.state}: {job.error}")
    return elapsed, submit_cpu, job


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--students", type=int, default=500)
    ap.add_argument("--questions", type=int, default=30)
    ap.add_argument("--copies-per-chunk", type=int, default=0,
                    help="students per chunk (default: the job kind's)")
    ap.add_argument("--broker", default=os.environ.get("QUIZGEN_BENCH_BROKER",
                                                       "redis://127.0.0.1:6379/9"))
    ap.add_argument("--database-url", default="", help="default: a SQLite file in the temp dir")
    ap.add_argument("--pings", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    tmp = Path(tempfile.mkdtemp(prefix="quizgen-jobs-bench-"))
    os.environ["QUIZGEN_DATA_DIR"] = str(tmp / "data")
    url = args.database_url or f"sqlite:///{tmp / 'quizgen.sqlite3'}"
    queue = f"quizgen-bench-{secrets.token_hex(4)}"
    env = {**os.environ, "QUIZGEN_DATABASE_URL": url, "QUIZGEN_BROKER_URL": args.broker,
           "QUIZGEN_QUEUE": queue, "QUIZGEN_FILE_STORE": str(tmp / "files"),
           "QUIZGEN_REQUEST_TIMEOUT_SECONDS": "3600"}
    os.environ.update({k: v for k, v in env.items() if k.startswith("QUIZGEN_")})

    from quizgen.bank import service as svc
    from quizgen.bank.catalog import BankCatalog
    from quizgen.bank.sql import SqlRepository
    from quizgen.db import upgrade
    from quizgen.jobs.kinds import paper as paper_job
    from quizgen.jobs.service import JobService
    from quizgen.papers.individual import build_individual
    from quizgen.settings import Settings

    upgrade(url)
    repo = SqlRepository.from_url(url)
    svc.load_shipped_banks(repo)
    owner = svc.system_user(repo).id
    items = BankCatalog(repo, shipped=False).open("classical-mechanics").items
    candidates = {"classical-mechanics": items}
    spec = _spec(args.students, args.questions, seed=2026)
    extra = {"copies_per_chunk": args.copies_per_chunk} if args.copies_per_chunk else {}
    doc = paper_job.input_document(spec, candidates, **extra)

    # warm the on-disk caches (formula layouts, variants) once, as a running service has them
    build_individual(_spec(4, args.questions, seed=1), tmp / "warm", workers=1,
                     candidates=candidates)

    # the reference runs where a chunk runs: in a limited child at the workers' niceness (on a
    # shared machine the priority, not the queue, would otherwise decide the comparison)
    from quizgen.api.limits import run_stoppable

    t0, c0 = time.perf_counter(), _children_cpu()
    names, build_ref, inside_ref = run_stoppable(3600, _reference, spec, tmp / "ref", candidates)
    t_ref, cpu_ref = time.perf_counter() - t0, _children_cpu() - c0
    ref_files = {n: (tmp / "ref" / n).read_bytes() for n in names}

    settings = Settings(database_url=url, broker_url=args.broker, queue=queue,
                        file_store=tmp / "files", request_timeout_seconds=3600)
    service = JobService.for_repo(settings, repo)
    workers = Workers(env, tmp)
    out: dict[str, Any] = {"students": args.students, "questions": args.questions,
                           "chunks": len(paper_job.plan(doc)), "broker": args.broker.split(":")[0],
                           "database": url.split(":")[0], "cpus": os.cpu_count(),
                           "load_average_before": os.getloadavg()}
    try:
        workers.start()
        c0 = _cpu_of([p.pid for p in workers.procs])
        t_one, submit_cpu, job1 = _run_job(service, owner, doc)
        cpu_one = _cpu_of([p.pid for p in workers.procs]) - c0 + submit_cpu
        workers.start()
        c0 = _cpu_of([p.pid for p in workers.procs])
        t_two, submit_cpu, job2 = _run_job(service, owner, doc)
        cpu_two = _cpu_of([p.pid for p in workers.procs]) - c0 + submit_cpu
        for job in (job1, job2):
            got = {n: service.ctx.files.get(d) for n, d in job.result["files"].items()}
            if got != ref_files:
                raise SystemExit("a job's files differ from the in-process build")
        # Where the two workers' run spends its time past half the one worker's: the gap
        # between the two workers' last chunks, and the join after the last one.
        times = service.ctx.jobs.chunk_times(job2.id)
        last = {}
        for _, worker, _, finished in times:
            if finished is not None:
                last[worker] = max(last.get(worker, finished), finished)
        chunks_end = max(last.values())
        tail_gap = (chunks_end - min(last.values())).total_seconds()
        join_s = (job2.finished - chunks_end).total_seconds() if job2.finished else None
        # The copies' own build, in CPU seconds, as each chunk measured it in its child.
        build_one, build_two = (sum(o["build_cpu_s"] for o in service.ctx.jobs.outputs(j.id))
                                for j in (job1, job2))
        latencies = []
        for _ in range(args.pings):
            t = time.perf_counter()
            job = service.submit("ping", owner, {})
            while (job := service.ctx.jobs.get(job.id)).active:
                time.sleep(0.001)
            latencies.append((time.perf_counter() - t) * 1000)
    finally:
        workers.stop()
        service.close()
    per_paper = t_ref / args.students
    overhead = (t_one - t_ref) / args.students
    latencies.sort()
    out.update({
        "in_process_s": round(t_ref, 2), "one_worker_s": round(t_one, 2),
        "two_workers_s": round(t_two, 2), "speedup": round(t_one / t_two, 2),
        "paper_ms": round(per_paper * 1000, 1), "overhead_per_paper_ms": round(overhead * 1000, 1),
        "overhead_share": round(overhead / per_paper, 4),
        "cpu_in_process_s": round(cpu_ref, 2), "cpu_one_worker_s": round(cpu_one, 2),
        "cpu_two_workers_s": round(cpu_two, 2),
        "cpu_overhead_per_paper_ms": round((cpu_one - cpu_ref) / args.students * 1000, 1),
        "cpu_overhead_share": round((cpu_one - cpu_ref) / cpu_ref, 4),
        # Within each run: CPU outside the copies' own build. What the queue adds is the
        # job's share less the in-process build's (its join, its planning), per copy built;
        # it does not move with how fast the machine builds papers that minute.
        "cpu_build_in_process_s": round(build_ref, 2),
        "cpu_build_one_worker_s": round(build_one, 2),
        "cpu_build_two_workers_s": round(build_two, 2),
        "cpu_outside_build_in_process_s": round(cpu_ref - build_ref, 2),
        "cpu_outside_build_one_worker_s": round(cpu_one - build_one, 2),
        "cpu_outside_build_two_workers_s": round(cpu_two - build_two, 2),
        "queue_cpu_per_paper_ms": round(((cpu_one - build_one) - (cpu_ref - build_ref))
                                        / args.students * 1000, 1),
        "queue_cpu_share": round(((cpu_one - build_one) - (cpu_ref - build_ref)) / build_one, 4),
        "queue_cpu_share_two_workers": round(
            ((cpu_two - build_two) - (cpu_ref - build_ref)) / build_two, 4),
        "in_process_child_cpu_s": round(inside_ref, 2),
        "two_workers_last_chunks_gap_s": round(tail_gap, 2),
        "two_workers_join_s": None if join_s is None else round(join_s, 2),
        "tiny_job_p50_ms": round(statistics.median(latencies), 1),
        "tiny_job_p99_ms": round(latencies[min(len(latencies) - 1,
                                               int(0.99 * len(latencies)))], 1),
        "load_average_after": os.getloadavg(), "byte_identical": True,
    })
    shutil.rmtree(tmp, ignore_errors=True)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"{args.students} students × {args.questions} questions, {out['chunks']} chunks, "
          f"{out['broker']} broker, {out['database']} database, {out['cpus']} cpus "
          f"(load {out['load_average_before'][0]:.1f})")
    print(f"  in-process   {t_ref:8.1f} s   {per_paper * 1000:7.0f} ms/paper")
    print(f"  1 worker     {t_one:8.1f} s   overhead {overhead * 1000:+.0f} ms/paper "
          f"({out['overhead_share']:+.1%} of a paper)")
    print(f"  2 workers    {t_two:8.1f} s   speed-up {out['speedup']:.2f}× (the workers' last "
          f"chunks {tail_gap:.1f} s apart, then the join {out['two_workers_join_s']} s)")
    print(f"  CPU          in-process {cpu_ref:.1f} s, 1 worker {cpu_one:.1f} s, 2 workers "
          f"{cpu_two:.1f} s: overhead {out['cpu_overhead_per_paper_ms']:+.0f} ms/paper "
          f"({out['cpu_overhead_share']:+.1%} of a paper)")
    print(f"  within runs  copies built in {build_ref:.1f} / {build_one:.1f} / {build_two:.1f} CPU s; "
          f"outside them {cpu_ref - build_ref:.1f} / {cpu_one - build_one:.1f} / "
          f"{cpu_two - build_two:.1f} CPU s: the queue adds "
          f"{out['queue_cpu_per_paper_ms']:+.1f} ms/paper ({out['queue_cpu_share']:+.1%} of a "
          f"paper; 2 workers {out['queue_cpu_share_two_workers']:+.1%})")
    print(f"  tiny job     p50 {out['tiny_job_p50_ms']:.0f} ms   p99 {out['tiny_job_p99_ms']:.0f} ms")


if __name__ == "__main__":
    main()
