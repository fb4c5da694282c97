"""A progress bar on standard error, drawn only when it is a terminal (never into logs or pipes)."""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from typing import TextIO

# Redraw at most this often: drawing on every message would cost more than reading it.
_REDRAW_S = 0.2
_WIDTH = 30
# How many silenced() blocks are open in this thread: bars made inside one draw nothing.
_silence = threading.local()


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Draw no bar made inside the block (in this thread): a survey draws its own over its logs."""
    _silence.depth = getattr(_silence, "depth", 0) + 1
    try:
        yield
    finally:
        _silence.depth -= 1


class Progress:
    """Count work done of ``total`` (None or 0: a counter), drawn as a bar on ``stream`` (stderr)
    if it is a terminal; a context manager that clears the line on exit."""

    def __init__(self, label: str, total: int | None, stream: TextIO | None = None) -> None:
        self.label = label
        self.total = total or None
        self.done = 0
        self._stream = stream if stream is not None else sys.stderr
        try:
            terminal = bool(self._stream.isatty())
        except (AttributeError, ValueError):  # closed or not a real stream
            terminal = False
        #: Whether the bar is drawn (the stream is a terminal, not silenced).
        self.active = terminal and not getattr(_silence, "depth", 0)
        self._next_draw = 0.0

    def update(self, steps: int = 1) -> None:
        """Count ``steps`` more steps done; redraw if it is time."""
        self.done += steps
        if self.active and time.monotonic() >= self._next_draw:
            self._next_draw = time.monotonic() + _REDRAW_S
            if self.total:
                filled = int(min(1.0, self.done / self.total) * _WIDTH)
                bar = "#" * filled + "-" * (_WIDTH - filled)
                self._stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total}")
            else:
                self._stream.write(f"\r{self.label} {self.done}")
            self._stream.flush()

    def at(self, done: int, total: int | None) -> None:
        """Count ``done`` steps of ``total`` done; redraw if it is time."""
        self.total = total or None
        self.update(done - self.done)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.active and self._next_draw:
            # Clear the line so that messages printed after the bar start clean.
            self._stream.write("\r\x1b[2K")
            self._stream.flush()
