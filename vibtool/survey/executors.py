"""Where a survey's logs are surveyed: this process, local worker processes, or a Dask cluster,
both an :class:`~concurrent.futures.Executor` run by one loop (:func:`_drive`); docs/survey.md
("In parallel") says how logs are handed out and what a worker's death means."""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..errors import InputError, quote
from .run import LogRows, LogTask, died_rows, survey_log

__all__ = ["largest_first", "run_dask", "run_inline", "run_local"]

Done = Callable[[], None]

# glibc's mallopt M_TRIM_THRESHOLD and M_MMAP_THRESHOLD: a worker keeps the memory it
# frees, so the next log's arrays do not fault fresh zeroed pages in (a tenth of a
# large log's time on a virtual machine)
_KEEP = ((-1, 2**31 - 1), (-3, 32 * 2**20))


def _start_worker() -> None:
    """Ctrl-C is the survey's to handle; SIGTERM unwinds (a timeline being written is removed)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, _: sys.exit(128 + signum))
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # not glibc
        return
    for parameter, value in _KEEP:
        mallopt(parameter, value)


def _in_worker(task: LogTask) -> LogRows:
    try:
        return survey_log(task)
    except SystemExit as stop:  # stopped mid-log: the pool would run its next task, so end here
        os._exit(stop.code if isinstance(stop.code, int) else 1)


def _size(path: str) -> int:
    try:
        if not os.path.isdir(path):
            return os.stat(path).st_size
        with os.scandir(path) as entries:
            return sum(e.stat().st_size for e in entries if e.is_file())
    except OSError:
        return 0


def largest_first(tasks: Sequence[LogTask]) -> list[int]:
    """The tasks' numbers, largest log first (the longest do not come last while others idle)."""
    sizes = [_size(t.path) for t in tasks]
    return sorted(range(len(tasks)), key=lambda i: -sizes[i])


def _drive(
    executor: Executor,
    fn: Callable[[LogTask], LogRows],
    tasks: Sequence[LogTask],
    numbers: Sequence[int],
    slots: int,
    results: dict[int, LogRows],
    done: Done,
    killed: tuple[type[BaseException], ...] = (BrokenProcessPool,),
) -> tuple[dict[int, BaseException], list[int]]:
    """Survey the logs ``numbers``, ``slots`` in flight at a time, into ``results``; the
    logs whose worker died (how: ``killed``), and those not begun once the pool broke."""
    from_queue = deque(numbers)
    running: dict[Future, int] = {}
    deaths: dict[int, BaseException] = {}
    broken = False
    try:
        while running or (from_queue and not broken):
            while from_queue and not broken and len(running) < slots:
                number = from_queue.popleft()
                try:
                    running[executor.submit(fn, tasks[number])] = number
                except BrokenProcessPool:  # a worker died since the last log finished
                    from_queue.appendleft(number)
                    broken = True
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                number = running.pop(future)
                try:
                    results[number] = future.result()
                except killed as death:
                    deaths[number] = death
                    broken = broken or isinstance(death, BrokenProcessPool)
                    continue
                done()
    except BaseException:
        _stop(executor)
        raise
    return deaths, list(from_queue)


def _stop(executor: Executor) -> None:
    """End what is in flight now (Ctrl-C: nothing the workers write is kept)."""
    if not isinstance(executor, ProcessPoolExecutor):
        executor.shutdown(wait=False)  # a Dask executor cancels its futures
        return
    # shutdown() forgets busy workers: end them first, so that the interpreter's exit
    # does not wait for their logs
    for process in list((getattr(executor, "_processes", None) or {}).values()):
        process.terminate()
    executor.shutdown(wait=False, cancel_futures=True)


def run_inline(tasks: Sequence[LogTask], done: Done) -> list[LogRows]:
    rows = []
    for task in tasks:
        rows.append(survey_log(task))
        done()
    return rows


#: The local workers the last survey left (their number, the pool), warm for the next.
_KEPT: list[tuple[int, ProcessPoolExecutor]] = []


def _workers(size: int, *, kept: bool = True) -> ProcessPoolExecutor:
    if kept and _KEPT:
        had, pool = _KEPT.pop()
        if had == size:
            return pool
        pool.shutdown(wait=False)
    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":  # workers fork from a server that loaded the readers once
        ctx.set_forkserver_preload(["vibtool.survey.warm"])
    return ProcessPoolExecutor(size, mp_context=ctx, initializer=_start_worker)


def run_local(tasks: Sequence[LogTask], jobs: int, done: Done) -> list[LogRows]:
    results: dict[int, LogRows] = {}
    left = largest_first(tasks)
    suspects: list[int] = []
    while left:
        size = min(jobs, len(left))
        pool = _workers(size)
        deaths, left = _drive(pool, _in_worker, tasks, left, size, results, done)
        suspects += deaths
        if deaths or left:  # broken
            pool.shutdown(wait=True)
        else:
            _KEPT.append((size, pool))
    while suspects:  # each alone: a death now is its own, the second
        pool = _workers(1, kept=False)
        deaths, suspects = _drive(pool, _in_worker, tasks, suspects, 1, results, done)
        pool.shutdown(wait=True)
        for number in deaths:
            results[number] = LogRows(tuple(died_rows(tasks[number], 2)))
            done()
    return [results[i] for i in range(len(tasks))]


def run_dask(tasks: Sequence[LogTask], scheduler: str, done: Done) -> list[LogRows]:
    """Each task's rows, surveyed on the Dask cluster at ``scheduler``; InputError if none answers."""
    from distributed import Client
    from distributed.scheduler import KilledWorker

    try:
        client = Client(scheduler, timeout="10s", set_as_default=False)
    except OSError as exc:  # no scheduler there: refused, unreachable, timed out
        raise InputError(
            f"cannot reach a Dask scheduler at {quote(scheduler)} ({exc}); start one with "
            f"'dask scheduler' and workers with 'dask worker ADDRESS', or check the address"
        ) from None
    with client:
        results: dict[int, LogRows] = {}
        executor = client.get_executor(retries=1, pure=False)
        # all at once, in order: a dying Dask worker charges a death to every task it holds,
        # so largest first would charge the killer's deaths to the logs beside it
        numbers = range(len(tasks))
        deaths, _ = _drive(
            executor, survey_log, tasks, numbers, len(tasks), results, done, (KilledWorker,)
        )
        for number, death in deaths.items():
            assert isinstance(death, KilledWorker)
            results[number] = LogRows(tuple(died_rows(tasks[number], death.allowed_failures + 1)))
            done()
        return [results[i] for i in range(len(tasks))]
