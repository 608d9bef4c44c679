"""Run the jobs of a sweep as independent tasks, locally in a process pool or on Ray, and record them.

A job runs in a worker and returns its curve and status; the driver writes the files, so a Ray
cluster needs no shared filesystem. Nothing is lost: a job that raises is recorded as failed with
its traceback (as is one whose worker dies) and the sweep goes on; a job whose status says done
with the same spec is skipped, so rerunning the command resumes; every file is written to a
temporary file in its folder and then moved over the final name (``os.replace``), so no reader
ever sees half a file.

On a Ray cluster every node needs the package and its dependencies installed
(``pip install 'sb3-rkhs[zoo,ray]'``); the config entries travel with the jobs.
"""

import contextlib
import csv
import json
import multiprocessing
import os
import platform
import signal
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Generator, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from sb3_rkhs.experiments.grid import EVAL_GAMMA, Job

#: the tidy CSV's columns, one row per evaluation point: the run (algorithm label, Gymnasium id, seed,
#: overridden centre budget or empty), env steps so far (every training step), the model's iteration
#: count (see :func:`~sb3_rkhs.experiments.curves.iteration_of`), training wall seconds so far
#: (evaluation excluded), and the mean undiscounted and discounted (γ = 0.99) evaluation returns of
#: the deterministic policy
COLUMNS = (
    "algo",
    "env",
    "seed",
    "budget",
    "steps",
    "iteration",
    "seconds",
    "return_undiscounted",
    "return_discounted",
)

ENGINES = ("process", "ray")


@dataclass
class RunResult:
    """What a job returns to the driver.

    :param job: the job
    :param state: ``"done"`` or ``"failed"``
    :param rows: the curve, one dict per evaluation point (keys :data:`COLUMNS`)
    :param error: the exception's one-line summary (failed runs)
    :param traceback: the full traceback (failed runs)
    :param started: Unix time the job started
    :param finished: Unix time the job ended
    :param host: the machine that ran it
    """

    job: Job
    state: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    error: str | None = None
    traceback: str | None = None
    started: float = 0.0
    finished: float = 0.0
    host: str = ""

    @property
    def train_seconds(self) -> float | None:
        """Wall seconds of training (evaluation excluded) at the last point."""
        return float(self.rows[-1]["seconds"]) if self.rows else None

    @property
    def final_return(self) -> float | None:
        """Undiscounted evaluation return at the last point."""
        return float(self.rows[-1]["return_undiscounted"]) if self.rows else None


def execute(job: Job) -> RunResult:
    """Train one job and return its curve; any exception becomes a failed result with its traceback.

    Torch and the BLAS (numpy's, scipy's) run single-threaded: the sweep runs one job per core, so
    that a job's wall time does not depend on what runs beside it.

    :param job: the job
    """
    started = time.time()
    host = platform.node()
    try:
        import torch
        from threadpoolctl import threadpool_limits

        torch.set_num_threads(1)
        threadpool_limits(limits=1)
        import sb3_rkhs  # noqa: F401  (registers the rkhs/* envs in this worker)
        from sb3_rkhs.experiments.configs import build_model
        from sb3_rkhs.experiments.curves import CurveCallback

        built = build_model(job.config, job.seed)
        callback = CurveCallback(
            job.env_id, job.eval_every, job.eval_episodes, EVAL_GAMMA, job.eval_seed, built.env_kwargs, built.wrapper
        )
        built.model.learn(built.n_timesteps, callback=[callback, *built.callbacks])
        curve = callback.curve
        rows = [
            {
                "algo": job.label,
                "env": job.env_id,
                "seed": job.seed,
                "budget": "" if job.budget is None else job.budget,
                "steps": steps,
                "iteration": iteration,
                "seconds": round(seconds, 4),
                "return_undiscounted": undiscounted,
                "return_discounted": discounted,
            }
            for steps, iteration, seconds, undiscounted, discounted in zip(
                curve.steps, curve.iterations, curve.seconds, curve.undiscounted, curve.discounted, strict=True
            )
        ]
        return RunResult(job, "done", rows, started=started, finished=time.time(), host=host)
    except Exception as exc:  # recorded, not raised: the sweep goes on
        return RunResult(
            job,
            "failed",
            error=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(),
            started=started,
            finished=time.time(),
            host=host,
        )


@contextlib.contextmanager
def atomic_open(path: Path) -> Iterator[IO[str]]:
    """Open a temporary file beside ``path`` for writing; on success move it over ``path``.

    If the body raises, the temporary file is removed and ``path`` is left as it was (absent, or
    its previous complete version).

    :param path: the final file
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_csv(path: Path, rows: Iterable[dict[str, Any]], columns: tuple[str, ...] = COLUMNS) -> None:
    """Write rows as CSV atomically (see :func:`atomic_open`).

    :param path: the final file
    :param rows: dicts with the keys ``columns``
    :param columns: header and column order
    """
    with atomic_open(path) as f:
        writer = csv.DictWriter(f, fieldnames=list(columns))
        writer.writeheader()
        for row in rows:
            writer.writerow(row)


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write a dict as indented JSON atomically.

    :param path: the final file
    :param data: JSON-serialisable values
    """
    with atomic_open(path) as f:
        json.dump(data, f, indent=2)
        f.write("\n")


def read_status(path: Path) -> dict[str, Any] | None:
    """A run-status JSON, or None if it is absent or unreadable.

    :param path: the status file
    """
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def is_finished(job: Job, results: Path) -> bool:
    """Whether the job's status says done with the same spec and its CSV exists.

    :param job: the job
    :param results: the results folder
    """
    status = read_status(job.status_path(results))
    return (
        status is not None
        and status.get("state") == "done"
        and status.get("spec") == job.spec()
        and job.csv_path(results).is_file()
    )


def record(results: Path, result: RunResult) -> None:
    """Write a result: the CSV of a finished run, then the status JSON (done only once the CSV is complete).

    :param results: the results folder
    :param result: the job's result
    """
    job = result.job
    if result.state == "done":
        write_csv(job.csv_path(results), result.rows)
    status = {
        "state": result.state,
        "algo": job.label,
        "config_set": job.config_set,
        "env": job.env_id,
        "seed": job.seed,
        "budget": job.budget,
        "timesteps": job.timesteps,
        "config_source": job.source,
        "spec": job.spec(),
        "host": result.host,
        "started": result.started,
        "finished": result.finished,
        "train_seconds": result.train_seconds,
        "final_return_undiscounted": result.final_return,
        "final_return_discounted": float(result.rows[-1]["return_discounted"]) if result.rows else None,
        "n_points": len(result.rows),
        "error": result.error,
        "traceback": result.traceback,
    }
    write_json(job.status_path(results), status)


def failed(job: Job, exc: BaseException) -> RunResult:
    """A failed result for a job whose worker died or could not return (driver side).

    :param job: the job
    :param exc: the exception the driver saw
    """
    text = "".join(traceback.format_exception(exc))
    now = time.time()
    return RunResult(job, "failed", error=f"{type(exc).__name__}: {exc}", traceback=text, started=now, finished=now)


@dataclass
class SweepSummary:
    """Counts of a sweep.

    :param done: jobs that finished in this invocation
    :param failed: jobs that failed in this invocation
    :param skipped: jobs already finished by an earlier invocation
    :param failures: names of the failed jobs
    """

    done: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list[str] = field(default_factory=list)


def _progress_line(result: RunResult, k: int, n: int) -> str:
    from sb3_rkhs.envs import REFERENCE_OPTIMA

    head = f"[{k}/{n} done] {result.job.name}"
    if result.state != "done":
        return f"{head}: FAILED ({result.error}); traceback in {result.job.name}.json"
    optimum = REFERENCE_OPTIMA.get(result.job.env_id, {}).get("undiscounted")
    share = f" ({result.final_return / optimum:.0%} of optimum)" if optimum else ""
    steps = result.rows[-1]["steps"]
    return f"{head}: return {result.final_return:.3f}{share} after {steps} steps, {result.train_seconds:.1f} s training"


def run_sweep(
    jobs: list[Job],
    results: Path,
    engine: str = "process",
    workers: int | None = None,
    address: str | None = None,
    log: Callable[[str], None] = print,
) -> SweepSummary:
    """Run the jobs not finished yet, record each as it ends, and print a line per finished run.

    :param jobs: the sweep
    :param results: the results folder
    :param engine: ``"process"`` (a local process pool) or ``"ray"`` (Ray tasks)
    :param workers: parallel jobs (None: one per core); with Ray, the CPUs of a local instance
    :param address: Ray cluster to join (None: start Ray locally); only with ``engine="ray"``
    :param log: where progress lines go
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; valid: {', '.join(ENGINES)}")
    if address is not None and engine != "ray":
        raise ValueError("--address joins a Ray cluster: use it with --engine ray")
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    names = [job.name for job in jobs]
    if len(set(names)) != len(names):
        raise ValueError("the sweep has duplicate jobs")
    results = Path(results)
    summary = SweepSummary()
    pending = [job for job in jobs if not is_finished(job, results)]
    summary.skipped = len(jobs) - len(pending)
    if summary.skipped:
        log(f"{summary.skipped} of {len(jobs)} runs already finished in {results}: skipping them")
    stale = [job.name for job in pending if (read_status(job.status_path(results)) or {}).get("state") == "done"]
    if stale:
        log(
            f"{len(stale)} finished runs were made with other settings (config, budget or evaluation): rerunning "
            f"and overwriting them: {', '.join(stale)}"
        )
    if not pending:
        return summary
    log(f"running {len(pending)} runs with engine {engine} ({workers if address is None else 'cluster'} workers)")
    runner = _run_process if engine == "process" else _run_ray
    finished = runner(pending, workers, address)
    with _sigterm_raises():
        try:
            for k, result in enumerate(finished, start=1):
                record(results, result)
                if result.state == "done":
                    summary.done += 1
                else:
                    summary.failed += 1
                    summary.failures.append(result.job.name)
                log(_progress_line(result, k, len(pending)))
        finally:
            finished.close()  # an interruption outside the generator still stops the workers
    log(f"sweep: {summary.done} done, {summary.failed} failed, {summary.skipped} skipped (results in {results})")
    return summary


#: imported once by the fork server, so that each worker starts with them loaded
WORKER_PRELOAD = ["sb3_rkhs", "sb3_rkhs.experiments.runner", "rl_zoo3.exp_manager", "stable_baselines3"]


def _run_process(jobs: list[Job], workers: int, address: str | None) -> Generator[RunResult, None, None]:
    """Results in completion order from a process pool.

    The workers are forked from a clean single-threaded fork server (never from the driver, whose
    threads fork would copy) that has imported :data:`WORKER_PRELOAD` once.
    """
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(WORKER_PRELOAD)
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context) as pool:
        futures = {pool.submit(execute, job): job for job in jobs}
        try:
            for future in as_completed(futures):
                try:
                    result = future.result()
                except Exception as exc:  # the worker died (BrokenProcessPool) or the result did not pickle
                    result = failed(futures[future], exc)
                yield result
        except BaseException:  # interrupted: finished runs are recorded; drop the queued ones, stop the running ones
            processes = dict(getattr(pool, "_processes", None) or {})  # shutdown() forgets them
            pool.shutdown(wait=False, cancel_futures=True)
            _terminate_workers(processes)
            raise


def _terminate_workers(workers: dict[int, Any]) -> None:
    """Terminate the pool's worker processes (their runs are lost and stay unrecorded, so a rerun retries them).

    ``shutdown`` does not stop a worker in the middle of a job, and the workers are children of the
    fork server, not of this process, so they would otherwise train on to the end of their run after
    the sweep was stopped. Python 3.14 has ``ProcessPoolExecutor.terminate_workers``; before it the
    pool's ``_processes`` map (taken before ``shutdown``, which clears it) is the only handle on them.

    :param workers: the pool's ``_processes`` map (pid -> process) from before ``shutdown``
    """
    for process in workers.values():
        if process.is_alive():
            process.terminate()
    for process in workers.values():
        process.join(timeout=5)


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Turn SIGTERM into ``SystemExit`` while the sweep runs, so that ``kill`` stops it cleanly.

    Python's default SIGTERM action ends the process at once, skipping the ``finally`` and ``except``
    blocks that stop the workers. Only the main thread may set signal handlers; elsewhere this does
    nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_ray(jobs: list[Job], workers: int, address: str | None) -> Generator[RunResult, None, None]:
    """Results in completion order from Ray tasks (one CPU each); joins ``address`` or starts Ray locally."""
    try:
        import ray
    except ImportError as exc:
        raise RuntimeError("--engine ray needs Ray: pip install 'sb3-rkhs[ray]' (or ray==2.60.0)") from exc
    started_here = not ray.is_initialized()
    if started_here:
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1, max_retries=0)(execute)
        refs = {task.remote(job): job for job in jobs}
        remaining = list(refs)
        while remaining:
            ready, remaining = ray.wait(remaining, num_returns=1)
            try:
                yield ray.get(ready[0])
            except Exception as exc:  # a crashed worker or a lost node
                yield failed(refs[ready[0]], exc)
    finally:
        if started_here:
            ray.shutdown()
