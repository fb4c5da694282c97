"""Where a survey's logs are surveyed: this process, local worker processes, or a Dask cluster.

Each executor runs :func:`~vibtool.survey.run.survey_log` once per
:class:`~vibtool.survey.run.LogTask` and returns the rows in the tasks' order,
whichever finished first; ``done()`` is called as each log finishes.

* :func:`run_inline`: in this process, one log after the other (``jobs=1``).
* :func:`run_local`: a :class:`concurrent.futures.ProcessPoolExecutor` of
  ``jobs`` processes, each given paths, never data. They fork from a
  ``forkserver`` (so that a caller's threads are not forked) that has loaded
  :mod:`~vibtool.survey.warm`, so a worker starts in milliseconds. A worker that
  dies (killed, out of memory, a crash in a reader) breaks the pool: the logs it
  and the others were surveying are tried once more, one at a time in a worker
  of their own (a new one after each death), so that a second death is that
  log's; the logs not yet started go on in a new pool. A log that kills its
  worker twice gets rows with the error.
* :func:`run_dask`: the same tasks on a ``dask.distributed`` cluster, submitted
  with ``retries=1``. Dask itself reschedules a task whose worker died, up to the
  scheduler's ``distributed.scheduler.allowed-failures`` times (default 3; set 1
  to retry once), then raises ``KilledWorker``, which becomes the log's rows.

Ctrl-C (:class:`KeyboardInterrupt`) stops the workers and is raised again.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any

from ..errors import InputError, quote
from .rows import SurveyRow
from .run import LogTask, died_rows, survey_log

if TYPE_CHECKING:
    from multiprocessing.context import BaseContext

__all__ = ["Rows", "run_dask", "run_inline", "run_local"]

#: The rows of each task, in the tasks' order.
Rows = list[tuple[SurveyRow, ...]]

# In a worker process: which tasks it began (1) and ended (2), shared with the survey,
# so that after a worker died the survey knows which logs were in flight.
_STARTED: Any = None


def _end_worker(signum: int, frame: object) -> None:
    """SIGTERM (the survey stopping its workers): unwind, so a timeline being written is removed."""
    raise SystemExit(128 + signum)


def _start_worker(started: Any) -> None:
    """Initialise a local worker: Ctrl-C is the survey's to handle, not each worker's."""
    global _STARTED
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _end_worker)
    _STARTED = started


def _run_numbered(number: int, task: LogTask) -> tuple[SurveyRow, ...]:
    _STARTED[number] = 1
    try:
        rows = survey_log(task)
    except SystemExit as stop:  # stopped mid-log: the pool would run its next task, so end here
        os._exit(stop.code if isinstance(stop.code, int) else 1)
    _STARTED[number] = 2
    return rows


def run_inline(tasks: Sequence[LogTask], done: Callable[[], None]) -> Rows:
    """Survey the logs in this process, one after the other.

    Parameters
    ----------
    tasks : sequence of LogTask
        The logs.
    done : callable
        Called after each log.

    Returns
    -------
    list of tuple of SurveyRow
        Each task's rows, in the tasks' order.
    """
    out = []
    for task in tasks:
        out.append(survey_log(task))
        done()
    return out


def _context() -> BaseContext:
    methods = multiprocessing.get_all_start_methods()
    method = "forkserver" if "forkserver" in methods else "spawn"
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        # workers fork from a server that has loaded vibtool and its kernel once
        ctx.set_forkserver_preload(["vibtool.survey.warm"])
    return ctx


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the pool's workers now, mid-log (on Ctrl-C: nothing they write is kept)."""
    terminate = getattr(pool, "terminate_workers", None)  # Python 3.14
    if terminate is not None:
        terminate()
        return
    # Before 3.14 the executor has no public way to end a busy worker, and shutdown()
    # forgets its processes: end them first, so its manager thread sees them gone
    # and the interpreter's exit does not wait for their logs.
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)


def _pool(ctx: BaseContext, workers: int, started: Any) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(
        workers, mp_context=ctx, initializer=_start_worker, initargs=(started,)
    )


def _round(
    tasks: Sequence[LogTask],
    numbers: list[int],
    workers: int,
    ctx: BaseContext,
    started: Any,
    results: dict[int, tuple[SurveyRow, ...]],
    done: Callable[[], None],
) -> list[int]:
    """Run ``numbers`` in one pool until all are done or it breaks; the numbers left over."""
    pool = _pool(ctx, workers, started)
    try:
        futures: dict[Future, int] = {pool.submit(_run_numbered, i, tasks[i]): i for i in numbers}
        waiting = set(futures)
        broken = False
        while waiting and not broken:
            finished, waiting = wait(waiting, return_when=FIRST_COMPLETED)
            for fut in finished:
                try:
                    results[futures[fut]] = fut.result()
                except BrokenProcessPool:
                    broken = True
                    continue
                done()
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)
    return [i for i in numbers if i not in results]


def _alone(
    tasks: Sequence[LogTask],
    numbers: list[int],
    ctx: BaseContext,
    started: Any,
    results: dict[int, tuple[SurveyRow, ...]],
    done: Callable[[], None],
) -> None:
    """Run ``numbers`` one at a time in one worker, so that a death is the log's own."""
    left = list(numbers)
    while left:
        pool = _pool(ctx, 1, started)
        try:
            while left:
                i = left.pop(0)
                try:
                    results[i] = pool.submit(_run_numbered, i, tasks[i]).result()
                except BrokenProcessPool:  # its second death: report it, go on in a new worker
                    results[i] = tuple(died_rows(tasks[i], 2))
                    done()
                    break
                done()
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown(wait=True)


def run_local(tasks: Sequence[LogTask], jobs: int, done: Callable[[], None]) -> Rows:
    """Survey the logs in ``jobs`` worker processes.

    Parameters
    ----------
    tasks : sequence of LogTask
        The logs.
    jobs : int
        How many processes at most.
    done : callable
        Called after each log.

    Returns
    -------
    list of tuple of SurveyRow
        Each task's rows, in the tasks' order.
    """
    ctx = _context()
    started = ctx.RawArray("b", max(len(tasks), 1))
    results: dict[int, tuple[SurveyRow, ...]] = {}
    left = list(range(len(tasks)))
    suspects: list[int] = []
    while left:
        before = len(left)
        left = _round(tasks, left, min(jobs, len(left)), ctx, started, results, done)
        # begun and not ended when the pool broke: one of them killed it
        suspects += [i for i in left if started[i] == 1]
        left = [i for i in left if started[i] != 1]
        if len(left) == before:  # the pool broke before any log began: try each alone
            suspects += left
            left = []
    _alone(tasks, suspects, ctx, started, results, done)
    return [results[i] for i in range(len(tasks))]


def _client(scheduler: Any) -> tuple[Any, bool]:
    """A Client for ``scheduler`` (an address or a Client), and whether it is ours to close."""
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(str(scheduler), timeout="10s", set_as_default=False), True
    except OSError as exc:  # no scheduler there: refused, unreachable, timed out
        raise InputError(
            f"cannot reach a Dask scheduler at {quote(str(scheduler))} ({exc}); start one with "
            f"'dask scheduler' and workers with 'dask worker ADDRESS', or check the address"
        ) from None


def run_dask(tasks: Sequence[LogTask], scheduler: Any, done: Callable[[], None]) -> Rows:
    """Survey the logs on a Dask cluster.

    Parameters
    ----------
    tasks : sequence of LogTask
        The logs; their paths must be readable by every worker.
    scheduler : str or distributed.Client
        The scheduler's address (``tcp://HOST:8786``), or a client of the
        caller's (left open).
    done : callable
        Called after each log.

    Returns
    -------
    list of tuple of SurveyRow
        Each task's rows, in the tasks' order.

    Raises
    ------
    InputError
        If no scheduler answers at the address.
    """
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    client, ours = _client(scheduler)
    run = uuid.uuid4().hex[:8]
    try:
        futures = [
            client.submit(survey_log, task, key=f"vibtool-survey-{run}-{i}", retries=1, pure=False)
            for i, task in enumerate(tasks)
        ]
        number = {f.key: i for i, f in enumerate(futures)}
        results: dict[int, tuple[SurveyRow, ...]] = {}
        try:
            for fut in as_completed(futures, loop=client.loop):
                i = number[fut.key]
                try:
                    results[i] = fut.result()
                except KilledWorker as exc:
                    results[i] = tuple(died_rows(tasks[i], exc.allowed_failures + 1))
                done()
        except BaseException:
            client.cancel(futures)
            raise
        return [results[i] for i in range(len(tasks))]
    finally:
        if ours:
            client.close()
