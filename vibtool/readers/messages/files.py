"""Log files opened once per run (:func:`keep_open`), and read only where they hold bytes."""

from __future__ import annotations

import io
import os
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import Any

from ..base import DamagedLogError


class LogFile(io.BufferedReader):
    """A log file whose reads never ask for more than it holds: a length a damaged log
    declares would otherwise be allocated (a MemoryError, or the machine's memory)."""

    def __init__(self, path: str) -> None:
        super().__init__(io.FileIO(path, "rb"))
        self.size = os.fstat(self.fileno()).st_size

    def read(self, size: int | None = -1) -> bytes:
        """``size`` bytes (all that is left if negative); refused if the file ends sooner."""
        at = self.tell()
        if size is not None and size > self.size - at:
            raise DamagedLogError(
                f"cannot read {self.name}: the file says {size} bytes follow at byte {at}, "
                f"more than the {max(self.size - at, 0)} left of its {self.size}: it is "
                f"truncated or damaged"
            )
        return super().read(size)

    def seek(self, offset: int, whence: int = 0) -> int:
        """Go to a position inside the file; one outside it is a damaged position (refused)."""
        at = offset + (0, self.tell(), self.size)[whence]
        if not 0 <= at <= self.size:
            raise DamagedLogError(
                f"cannot read {self.name}: the file says its data go on at byte {at}, outside "
                f"its {self.size} bytes: it is truncated or damaged"
            )
        return super().seek(at)

    def close(self) -> None:
        """Nothing: the libraries that read the file close it when done, the run closes it."""


#: The files and texts of this thread's (or task's) run; None: no run keeps files open.
_RUN: ContextVar[tuple[dict[str, LogFile], dict[str, str]] | None] = ContextVar(
    "vibtool_run", default=None
)


@contextmanager
def keep_open() -> Iterator[None]:
    """Within the block each log file is opened once, at its first read, and kept open.

    Reentrant: the outermost block closes the files. Each thread has its own.

    Yields
    ------
    None
    """
    if _RUN.get() is not None:
        yield
        return
    token = _RUN.set(({}, {}))
    try:
        yield
    finally:
        files = _RUN.get()[0]  # type: ignore[index]
        _RUN.reset(token)
        for held in files.values():
            io.BufferedReader.close(held)


def log_file(path: str | Path) -> LogFile:
    """The run's open file of ``path``, at its start (opened now if it is not yet)."""
    name, run = str(path), _RUN.get()
    held = run[0].get(name) if run is not None else None
    if held is None:
        held = LogFile(name)
        if run is not None:
            run[0][name] = held
        else:
            weakref.finalize(held, held.raw.close)
    held.seek(0)
    return held


class HeldPath(type(Path())):  # type: ignore[misc]
    """A path whose binary ``open`` gives the run's one open :class:`LogFile` of it,
    and whose text is read once a run."""

    def read_text(self, *args: Any, **kwargs: Any) -> str:
        run = _RUN.get()
        if run is None:
            return super().read_text(*args, **kwargs)
        if str(self) not in run[1]:
            run[1][str(self)] = super().read_text(*args, **kwargs)
        return run[1][str(self)]

    def open(self, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
        if mode == "rb" and _RUN.get() is not None:
            return log_file(self)
        return super().open(mode, *args, **kwargs)


def read_head(path: str | Path, size: int) -> bytes:
    """The first ``size`` bytes of ``path`` (fewer if it is shorter), through the run's open file."""
    if _RUN.get() is None:
        with open(path, "rb") as handle:
            return handle.read(size)
    handle = log_file(path)
    return handle.read(min(size, handle.size))
