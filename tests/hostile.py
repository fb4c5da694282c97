"""Run hostile cases against ``vibtool`` under a memory and time bound, and judge them.

A case is a command line (and optional stdin) run in a worker process forked
from the test process: the worker lowers its address-space limit
(``resource.setrlimit(RLIMIT_AS)``) once and then runs case after case in
process (as :func:`tests.cli_helpers.run`), so hundreds of cases cost one fork,
not an interpreter start each. A case that does not answer within its time is
killed with its worker, which is forked again for the next case.

:func:`check` runs one case and asserts vibtool kept its promise on it: exit
status 0, 1 or 2 (2 with exactly one ``Error:`` line that fits a terminal), no
traceback, nothing left in the output folder after an error, within the time
and memory bound. :func:`fuzz_budget` says how many mutations a fuzz test runs:
a fixed-seed few in CI, many with ``VIBTOOL_FUZZ=long``.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import time
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path

#: Address space a case may add to the worker's own (numba and LLVM reserve much of theirs).
MEMORY_BUDGET = 2 * 2**30
#: Seconds a case may take, in CI; cases are small files, so this is generous.
TIME_BUDGET = 20.0
#: Longest stderr line a message may be: a wide terminal, with room.
LINE_LIMIT = 400


@dataclass(frozen=True)
class Outcome:
    """What a case did: its exit status and output, or how it failed to finish."""

    args: tuple[str, ...]
    returncode: int | None
    stdout: bytes
    stderr: bytes
    seconds: float
    timed_out: bool = False
    crashed: str = ""  # the worker died (killed by the OS, a signal): why


def _serve(conn: Connection, limit: int) -> None:
    """The worker: bound memory, then run cases from ``conn`` until it closes."""
    from cli_helpers import run

    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    while True:
        try:
            args, stdin, cwd = conn.recv()
        except EOFError:
            return
        start = time.perf_counter()
        try:
            done = run(*args, input=stdin, cwd=None if cwd is None else Path(cwd))
            reply = (done.returncode, done.stdout, done.stderr)
        except BaseException as exc:  # noqa: BLE001 - the harness reports, never hides
            reply = (None, b"", f"harness: {type(exc).__name__}: {exc}".encode())
        conn.send((*reply, time.perf_counter() - start))


def _address_space() -> int:
    """This process's virtual memory size in bytes (Linux)."""
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


class Worker:
    """A forked worker process that runs cases under a memory limit."""

    def __init__(self, budget: int = MEMORY_BUDGET) -> None:
        self.budget = budget
        self.runs = 0  # cases run, for the session's count (conftest)
        self._start()

    def _start(self) -> None:
        # import what the cases will so the child starts warm and the limit is
        # measured with the libraries mapped
        import cli_helpers  # noqa: F401

        import vibtool.analysis.offline  # noqa: F401
        import vibtool.readers  # noqa: F401

        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        limit = _address_space() + self.budget
        self._proc = context.Process(target=_serve, args=(child, limit), daemon=True)
        self._proc.start()
        child.close()

    def run(
        self,
        args: Sequence[object],
        *,
        stdin: bytes | None = None,
        cwd: Path | None = None,
        timeout: float = TIME_BUDGET,
    ) -> Outcome:
        """Run ``vibtool *args``; kill and replace the worker if it takes over ``timeout``."""
        argv = tuple(str(a) for a in args)
        self.runs += 1
        start = time.perf_counter()
        try:
            self._conn.send((argv, stdin, None if cwd is None else str(cwd)))
            ready = self._conn.poll(timeout)
        except (BrokenPipeError, EOFError):
            ready = False
        if ready:
            try:
                code, out, err, seconds = self._conn.recv()
                return Outcome(argv, code, out, err, seconds)
            except EOFError:
                pass
        elapsed = time.perf_counter() - start
        alive = self._proc.is_alive()
        self.close()
        reason = "" if alive else f"worker died (exit {self._proc.exitcode})"
        self._start()
        return Outcome(argv, None, b"", b"", elapsed, timed_out=alive, crashed=reason)

    def close(self) -> None:
        """Stop the worker."""
        self._conn.close()
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join(5)


def problems(outcome: Outcome, outdir: Path | None = None) -> list[str]:
    """What is wrong with how vibtool handled a case: empty when it kept its promise."""
    found = []
    err = outcome.stderr.decode("utf-8", "replace")
    if outcome.timed_out:
        found.append(f"no answer within {outcome.seconds:.0f} s")
    if outcome.crashed:
        found.append(outcome.crashed)
    if outcome.returncode is None and not (outcome.timed_out or outcome.crashed):
        found.append(err)
    if "Traceback" in err or "harness:" in err:
        found.append("traceback:\n" + err[-3000:])
    if outcome.returncode not in (None, 0, 1, 2):
        found.append(f"exit status {outcome.returncode}")
    if outcome.returncode == 2:
        errors = [line for line in err.splitlines() if line.startswith("Error: ")]
        if len(errors) != 1:
            found.append(f"{len(errors)} Error: lines in {err[-2000:]!r}")
        if outcome.stdout:
            found.append(f"stdout after an error: {outcome.stdout[:200]!r}")
        if outdir is not None and any(outdir.iterdir()):
            found.append(f"left behind: {sorted(p.name for p in outdir.iterdir())}")
    long = [line for line in err.splitlines() if len(line) > LINE_LIMIT]
    if long:
        found.append(f"stderr line of {len(long[0])} characters: {long[0][:200]}…")
    return found


def fuzz_budget(ci: int, long: int) -> int:
    """Cases a fuzz test runs: ``ci`` by default, ``long`` when ``VIBTOOL_FUZZ=long``."""
    return long if os.environ.get("VIBTOOL_FUZZ") == "long" else ci


def fuzz_seed(default: int) -> int:
    """A fuzz test's seed: fixed (``default``), so CI runs the same cases every time;
    ``VIBTOOL_FUZZ_SEED=N`` moves every fuzz test to other cases, to explore."""
    return default + int(os.environ.get("VIBTOOL_FUZZ_SEED", "0"))


def describe(outcome: Outcome, found: list[str]) -> str:
    """A failure report for one case: its command line and what went wrong."""
    shown = " ".join(a if len(a) < 80 else a[:77] + "…" for a in outcome.args)
    return f"vibtool {shown}\n  " + "\n  ".join(found)
