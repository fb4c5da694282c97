"""Where a survey's logs are surveyed: this process, local worker processes, or a Dask cluster.

Each executor runs :func:`~vibtool.survey.run.survey_log` once per
:class:`~vibtool.survey.run.LogTask` and returns the rows in the tasks' order,
whichever finished first; ``done()`` is called as each log finishes. They share
one loop (:func:`_drive`): keep up to ``slots`` logs in flight, take each as it
finishes, until none is left; what differs is how a log is started, how a
finished one is waited for, and what a worker's death means (an :class:`_Executor`).

* :func:`run_inline`: in this process, one log after the other (``jobs=1``).
* :func:`run_local`: a :class:`concurrent.futures.ProcessPoolExecutor` of
  ``jobs`` processes, each given paths, never data, and never more logs than it
  has workers, largest log first (:func:`largest_first`), so that no worker
  queues logs while another idles and the long logs do not come last. Workers
  fork from a ``forkserver`` (so that a caller's threads are not forked) that
  has loaded :mod:`~vibtool.survey.warm`, so a worker starts in milliseconds
  with the kernel and the readers' libraries loaded, and keeps the memory it
  frees for its next log (:func:`_keep_freed_memory`). The workers stay for the
  next survey of this process (:func:`_workers`; they end with it), so a script
  or notebook that surveys again finds them warm. A worker that dies
  (killed, out of memory, a crash in a reader) breaks the pool: the logs it and
  the others were surveying are tried once more, one at a time in a worker of
  their own (a new one after each death), so that a second death is that log's;
  the logs not yet started go on in a new pool. A log that kills its worker
  twice gets rows with the error.
* :func:`run_dask`: the same tasks on a ``dask.distributed`` cluster, submitted
  with ``retries=1``, in the tasks' order. Dask itself reschedules a
  task whose worker died, up to the scheduler's
  ``distributed.scheduler.allowed-failures`` times (default 3; set 1 to retry
  once), then raises ``KilledWorker``, which becomes the log's rows.

Ctrl-C (:class:`KeyboardInterrupt`) stops the workers and is raised again.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import uuid
from collections import deque
from collections.abc import Callable, Collection, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any

from ..errors import InputError, quote
from .run import LogRows, LogTask, died_rows, survey_log

if TYPE_CHECKING:
    from multiprocessing.context import BaseContext

__all__ = ["Rows", "largest_first", "run_dask", "run_inline", "run_local"]

#: The rows of each task, in the tasks' order.
Rows = list[LogRows]
_Results = dict[int, LogRows]

# In a worker process: the survey's array of the log each worker is on (its number + 1, or
# 0) and this worker's place in it, so that after a worker died the survey knows which logs
# were in flight.
_ON: Any = None
_PLACE = 0

# glibc's mallopt parameters, and what a worker sets them to: freed memory is kept
# (a log's arrays come from the heap and go back to it, not to the system)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_KEEP = ((_M_TRIM_THRESHOLD, 2**31 - 1), (_M_MMAP_THRESHOLD, 32 * 2**20))


def _keep_freed_memory() -> None:
    """Have this process's malloc keep what it frees, so the next log reuses it.

    By default glibc gives large blocks (a log's arrays) back to the system, and the
    next log's fault their pages in again, zeroed by the kernel: about a tenth of a
    large log's time on a virtual machine. Nothing where malloc is not glibc's.
    """
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # not glibc (macOS, musl builds without it, Windows)
        return
    for parameter, value in _KEEP:
        mallopt(parameter, value)


def _end_worker(signum: int, frame: object) -> None:
    """SIGTERM (the survey stopping its workers): unwind, so a timeline being written is removed."""
    raise SystemExit(128 + signum)


def _start_worker(on: Any, places: Any) -> None:
    """Initialise a local worker: Ctrl-C is the survey's to handle, not each worker's."""
    global _ON, _PLACE
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _end_worker)
    _keep_freed_memory()
    with places.get_lock():
        _PLACE = places.value
        places.value += 1
    _ON = on


def _run_numbered(number: int, task: LogTask) -> LogRows:
    _ON[_PLACE] = number + 1
    try:
        rows = survey_log(task)
    except SystemExit as stop:  # stopped mid-log: the pool would run its next task, so end here
        os._exit(stop.code if isinstance(stop.code, int) else 1)
    _ON[_PLACE] = 0
    return rows


def _size(path: str) -> int:
    """A log's bytes: its file's, or a bag folder's files'; 0 if it cannot be seen."""
    try:
        if not os.path.isdir(path):
            return os.stat(path).st_size
        with os.scandir(path) as entries:
            return sum(e.stat().st_size for e in entries if e.is_file())
    except OSError:
        return 0


def largest_first(tasks: Sequence[LogTask]) -> list[int]:
    """The tasks' numbers, largest log first (ties in the tasks' order): the longest logs
    do not come last, when one worker would survey them while the others idle."""
    sizes = [_size(t.path) for t in tasks]
    return sorted(range(len(tasks)), key=lambda i: -sizes[i])


class _Executor:
    """How one way of running logs starts them, waits for them and reads what they gave."""

    #: How many logs may be in flight at once.
    slots = 1

    def __init__(self, tasks: Sequence[LogTask]) -> None:
        self.tasks = tasks
        #: Set when the executor can take no more logs (a broken pool).
        self.broken = False

    def submit(self, number: int) -> Any:
        """Start the log ``number``; a future of its rows."""
        raise NotImplementedError

    def wait(self, futures: Collection[Any]) -> Iterable[Any]:
        """Wait until at least one of ``futures`` is done; the done ones."""
        done, _ = wait(futures, return_when=FIRST_COMPLETED)
        return done

    def rows(self, number: int, future: Any) -> LogRows | None:
        """The rows of a finished log; None if it did not finish (to be run again)."""
        return future.result()

    def stop(self, futures: Collection[Any]) -> None:
        """Stop what is in flight now (on an exception: Ctrl-C, a bug)."""

    def close(self) -> None:
        """Release the workers, once all is done."""


def _drive(
    executor: _Executor, numbers: Sequence[int], results: _Results, done: Callable[[], None]
) -> list[int]:
    """Run the logs ``numbers`` in order, ``executor.slots`` at a time; the numbers left undone.

    A log is undone when the executor broke before it finished (its rows were None).
    """
    queue = deque(numbers)
    running: dict[Any, int] = {}
    try:
        while running or (queue and not executor.broken):
            while queue and not executor.broken and len(running) < executor.slots:
                number = queue.popleft()
                running[executor.submit(number)] = number
            for future in executor.wait(list(running)):
                number = running.pop(future)
                rows = executor.rows(number, future)
                if rows is not None:
                    results[number] = rows
                    done()
    except BaseException:
        executor.stop(list(running))
        raise
    executor.close()
    return [i for i in numbers if i not in results]


class _Inline(_Executor):
    """This process: a log is surveyed as it is submitted, its future already done."""

    def submit(self, number: int) -> Future:
        future: Future = Future()
        future.set_result(survey_log(self.tasks[number]))
        return future


def run_inline(tasks: Sequence[LogTask], done: Callable[[], None]) -> Rows:
    """Each task's rows, surveyed in this process one after the other; ``done()`` after each."""
    results: _Results = {}
    _drive(_Inline(tasks), range(len(tasks)), results, done)
    return [results[i] for i in range(len(tasks))]


def _context() -> BaseContext:
    methods = multiprocessing.get_all_start_methods()
    method = "forkserver" if "forkserver" in methods else "spawn"
    ctx = multiprocessing.get_context(method)
    if method == "forkserver":
        # workers fork from a server that has loaded vibtool, its kernel and readers once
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


#: The pool of local workers the last survey left, its size and the logs its workers are on.
_KEPT: list[tuple[int, ProcessPoolExecutor, Any]] = []


def _workers(ctx: BaseContext, size: int, *, kept: bool = True) -> tuple[ProcessPoolExecutor, Any]:
    """``size`` local workers and the logs they are on: the last survey's, if it had as many."""
    if kept and _KEPT:
        had, pool, on = _KEPT.pop()
        if had == size:
            return pool, on
        pool.shutdown(wait=False)
    on, places = ctx.RawArray("q", size), ctx.Value("i", 0)
    pool = ProcessPoolExecutor(
        size, mp_context=ctx, initializer=_start_worker, initargs=(on, places)
    )
    return pool, on


class _Pool(_Executor):
    """Local worker processes, given no more logs than there are workers.

    A death breaks the pool: the logs that finished are kept, the others are
    left undone (:func:`run_local` sorts out whose death it was). ``alone``: one
    worker, and a death is the log's own (its rows say so), the next log going
    on in a new worker; such a pool is not kept.
    """

    def __init__(
        self, tasks: Sequence[LogTask], ctx: BaseContext, workers: int, *, alone: bool = False
    ) -> None:
        super().__init__(tasks)
        self.ctx, self.alone = ctx, alone
        self.slots = 1 if alone else workers
        self.pool, self.on = _workers(ctx, self.slots, kept=not alone)

    def in_flight(self) -> set[int]:
        """The logs the workers were on (when the pool broke)."""
        return {n - 1 for n in self.on if n}

    def submit(self, number: int) -> Future:
        return self.pool.submit(_run_numbered, number, self.tasks[number])

    def rows(self, number: int, future: Any) -> LogRows | None:
        try:
            return future.result()
        except BrokenProcessPool:
            if not self.alone:
                self.broken = True
                return None
        # its second death: report it, go on in a new worker
        self.pool.shutdown(wait=True)
        self.pool, self.on = _workers(self.ctx, 1, kept=False)
        return LogRows(tuple(died_rows(self.tasks[number], 2)))

    def stop(self, futures: Collection[Any]) -> None:
        _stop(self.pool)

    def close(self) -> None:
        if self.alone or self.broken:
            self.pool.shutdown(wait=True)
        else:  # warm, for the next survey
            _KEPT.append((self.slots, self.pool, self.on))


def run_local(tasks: Sequence[LogTask], jobs: int, done: Callable[[], None]) -> Rows:
    """Each task's rows, surveyed in ``jobs`` worker processes; ``done()`` after each."""
    ctx = _context()
    results: _Results = {}
    left = largest_first(tasks)
    suspects: list[int] = []
    while left:
        before = len(left)
        pool = _Pool(tasks, ctx, min(jobs, len(left)))
        left = _drive(pool, left, results, done)
        # begun and not ended when the pool broke: one of them killed it
        flying = pool.in_flight()
        suspects += [i for i in left if i in flying]
        left = [i for i in left if i not in flying]
        if len(left) == before:  # the pool broke before any log began: try each alone
            suspects += left
            left = []
    if suspects:
        _drive(_Pool(tasks, ctx, 1, alone=True), suspects, results, done)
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


class _Dask(_Executor):
    """A Dask cluster: every log submitted at once, in the tasks' order, the scheduler placing them.

    Not largest first: a worker holds more than one task at a time (its
    ``worker-saturation``), and all the tasks on a worker that dies count a
    death, so an order that puts other logs beside one that kills its worker
    would report them as killers too.
    """

    def __init__(self, tasks: Sequence[LogTask], client: Any) -> None:
        super().__init__(tasks)
        self.client = client
        self.slots = max(len(tasks), 1)
        self.run = uuid.uuid4().hex[:8]
        from distributed import as_completed

        self.completed = as_completed(loop=client.loop)

    def submit(self, number: int) -> Any:
        future = self.client.submit(
            survey_log,
            self.tasks[number],
            key=f"vibtool-survey-{self.run}-{number}",
            retries=1,
            pure=False,
        )
        self.completed.add(future)
        return future

    def wait(self, futures: Collection[Any]) -> Iterable[Any]:
        return [next(self.completed)]

    def rows(self, number: int, future: Any) -> LogRows | None:
        from distributed.scheduler import KilledWorker

        try:
            return future.result()
        except KilledWorker as exc:
            return LogRows(tuple(died_rows(self.tasks[number], exc.allowed_failures + 1)))

    def stop(self, futures: Collection[Any]) -> None:
        self.client.cancel(list(futures))


def run_dask(tasks: Sequence[LogTask], scheduler: Any, done: Callable[[], None]) -> Rows:
    """Each task's rows, surveyed on the Dask cluster of ``scheduler`` (an address, or a
    client of the caller's, left open); ``done()`` after each.

    Raises
    ------
    InputError
        If no scheduler answers at the address.
    """
    client, ours = _client(scheduler)
    try:
        results: _Results = {}
        _drive(_Dask(tasks, client), range(len(tasks)), results, done)
        return [results[i] for i in range(len(tasks))]
    finally:
        if ours:
            client.close()
