"""Run the ``vibtool`` command: in this process (fast, the default) or as a real process.

:func:`run` calls the command in the test process with click's ``CliRunner`` and
returns what a finished process would (``returncode``, ``stdout`` and ``stderr``
bytes): stdout and stdin are not terminals, as with a pipe. It saves starting an
interpreter per call (1.5-2.5 s each, most of the suite's time).

:func:`run_process` starts the installed console script: for what only a real
process shows (its exit status from the script, ``| head`` and SIGPIPE,
terminals, a pipe held open, ``python -m vibtool``, shell completion).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
import traceback
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import click.formatting
from click.testing import CliRunner

from vibtool.cli.app import cli

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_data"
STIFF_CSV = SAMPLE / "stiff_interaction.csv"
SMOOTH_CSV = SAMPLE / "smooth_interaction.csv"


def vibtool_command() -> list[str]:
    """The installed console script beside this interpreter, else ``python -m vibtool``."""
    beside = Path(sys.executable).with_name("vibtool")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("vibtool")
    return [found] if found else [sys.executable, "-m", "vibtool"]


def run_process(
    *args: object,
    input: bytes | None = None,
    cwd: Path | None = None,
    timeout: float = 120,
    env: Mapping[str, str] | None = None,
) -> subprocess.CompletedProcess[bytes]:
    """Run ``vibtool *args`` as a real process; return the CompletedProcess (bytes)."""
    return subprocess.run(
        [*vibtool_command(), *map(str, args)],
        input=input,
        capture_output=True,
        cwd=cwd,
        timeout=timeout,
        check=False,
        env=None if env is None else {**os.environ, **env},
    )


@dataclass
class Completed:
    """What :func:`run` returns: the attributes of a finished process that tests read."""

    args: list[str]
    returncode: int
    stdout: bytes
    stderr: bytes
    exception: BaseException | None = field(default=None, repr=False)


class _PipeRunner(CliRunner):
    """A ``CliRunner`` whose help is as wide as a real process's writing to a pipe.

    ``CliRunner`` forces 80 columns; a process on a pipe asks the terminal size,
    which is ``COLUMNS`` when set and 80 otherwise (see :func:`_columns`).
    """

    @contextlib.contextmanager
    def isolation(self, *args: Any, **kwargs: Any) -> Iterator[Any]:
        with super().isolation(*args, **kwargs) as streams:
            forced, click.formatting.FORCED_WIDTH = click.formatting.FORCED_WIDTH, None
            try:
                yield streams
            finally:
                click.formatting.FORCED_WIDTH = forced


def _columns() -> str:
    """``COLUMNS`` of a child process whose stdout is a pipe: as inherited, else 80."""
    value = os.environ.get("COLUMNS", "")
    return value if value.isdigit() and int(value) > 0 else "80"


@contextlib.contextmanager
def _warning_filters_of_a_new_process() -> Iterator[None]:
    """The interpreter's default warning filters, not pytest's (which show more)."""
    with warnings.catch_warnings():
        warnings.resetwarnings()
        for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning):
            warnings.filterwarnings("ignore", category=category, append=True)
        warnings.filterwarnings("ignore", category=ResourceWarning, append=True)
        yield


def run(
    *args: object,
    input: bytes | None = None,
    cwd: Path | None = None,
    timeout: float = 120,
    env: Mapping[str, str] | None = None,
) -> Completed:
    """Run ``vibtool *args`` in this process, as a process would see it.

    Parameters
    ----------
    *args
        Command-line arguments (converted with ``str``).
    input : bytes, optional
        Standard input (a real file, so that ``--stream`` can wait on it).
    cwd : Path, optional
        Working directory for the call; the previous one is restored.
    timeout : float
        Accepted for :func:`run_process`'s signature; an in-process run is not cut short.
    env : mapping, optional
        Environment variables to set for the call.

    Returns
    -------
    Completed
        ``returncode``, ``stdout`` and ``stderr`` (bytes). An exception that
        escapes the command is reported as Python would: a traceback on
        stderr and status 1.
    """
    del timeout
    argv = [str(a) for a in args]
    with contextlib.ExitStack() as stack:
        if cwd is not None:
            stack.enter_context(contextlib.chdir(cwd))
        stdin = stack.enter_context(tempfile.TemporaryFile())
        stdin.write(input or b"")
        stdin.seek(0)
        stack.enter_context(_warning_filters_of_a_new_process())
        result = _PipeRunner().invoke(
            cli,
            argv,
            input=stdin,
            env={"COLUMNS": _columns(), **(env or {})},
            prog_name="vibtool",
            catch_exceptions=True,
        )
    stderr = result.stderr_bytes
    exception = result.exception
    if exception is not None and not isinstance(exception, SystemExit):
        stderr += "".join(traceback.format_exception(exception)).encode()
    return Completed(argv, result.exit_code, result.stdout_bytes, stderr, exception)


def assert_clean_error(proc: Completed | subprocess.CompletedProcess[bytes]) -> str:
    """Exit 2, nothing on stdout, one ``Error:`` line on stderr, no traceback."""
    err = proc.stderr.decode()
    assert proc.returncode == 2, (proc.returncode, err)
    assert "Traceback" not in err, err
    assert not proc.stdout, f"stdout before the error: {proc.stdout[:200]!r}"
    lines = [line for line in err.splitlines() if not line.startswith("Warning:")]
    assert len(lines) == 1, err
    assert lines[0].startswith("Error: "), err
    return lines[0]


def read_terminal(master: int) -> bytes:
    """All a pseudo-terminal's other side wrote, once that side is closed (one read may
    return only part of it)."""
    drawn = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except OSError:  # the terminal's other side is closed: all is read
            return drawn
        if not chunk:
            return drawn
        drawn += chunk


def run_on_a_terminal(*args: object) -> tuple[int, str]:
    """Run ``vibtool *args`` as a real process, stdout and stderr on a pseudo-terminal.

    Returns
    -------
    tuple of (int, str)
        Its exit status and everything it drew on the terminal.
    """
    import pty

    master, slave = pty.openpty()
    try:
        proc = subprocess.run(
            [*vibtool_command(), *map(str, args)],
            stdin=subprocess.DEVNULL,
            stdout=slave,
            stderr=slave,
            timeout=120,
            check=False,
        )
        os.close(slave)
        slave = -1
        drawn = read_terminal(master)
    finally:
        os.close(master)
        if slave >= 0:
            os.close(slave)
    return proc.returncode, drawn.decode()
