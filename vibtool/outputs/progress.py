"""A progress bar on standard error, shown only when standard error is a terminal.

Reading a large bag takes seconds to minutes; a bar tells the user it is
working. When standard error is a file or a pipe (scripts, CI, tests) nothing
is written at all, so logs and captured output stay clean.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from types import TracebackType
from typing import TextIO

__all__ = ["Progress", "silenced"]

# Redraw at most this often: drawing on every message would cost more than reading it.
_REDRAW_S = 0.2
_WIDTH = 30
# How many silenced() blocks are open in this process: bars made inside one draw nothing.
_silence = threading.local()


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """Draw no bar made inside the block (in this thread): a caller draws its own.

    A survey draws one bar over its logs; the bars of reading each log (in this
    process or a worker's, which shares the terminal) would overwrite it.

    Yields
    ------
    None
    """
    _silence.depth = getattr(_silence, "depth", 0) + 1
    try:
        yield
    finally:
        _silence.depth -= 1


class Progress:
    """Count work done out of ``total`` and draw a bar on a terminal.

    Use as a context manager; the bar line is cleared on exit.

    Parameters
    ----------
    label : str
        What is being done, e.g. ``"reading /wrench"``.
    total : int or None
        Expected number of steps; None or 0 draws a plain counter.
    stream : text stream, optional
        Where to draw; ``sys.stderr`` by default. Nothing is drawn unless it is
        a terminal.
    """

    def __init__(self, label: str, total: int | None, stream: TextIO | None = None) -> None:
        self.label = label
        self.total = total or None
        self.done = 0
        self._stream = stream if stream is not None else sys.stderr
        self._active = not getattr(_silence, "depth", 0) and _is_terminal(self._stream)
        self._next_draw = 0.0

    @property
    def active(self) -> bool:
        """True if the bar is drawn (the stream is a terminal)."""
        return self._active

    def update(self, steps: int = 1) -> None:
        """Count ``steps`` more steps done; redraw if it is time."""
        self.done += steps
        if self._active:
            now = time.monotonic()
            if now >= self._next_draw:
                self._next_draw = now + _REDRAW_S
                self._draw()

    def _draw(self) -> None:
        if self.total:
            frac = min(1.0, self.done / self.total)
            filled = int(frac * _WIDTH)
            bar = "#" * filled + "-" * (_WIDTH - filled)
            text = f"\r{self.label} [{bar}] {self.done}/{self.total}"
        else:
            text = f"\r{self.label} {self.done}"
        self._stream.write(text)
        self._stream.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._active and self._next_draw:
            # Clear the line so that messages printed after the bar start clean.
            self._stream.write("\r\x1b[2K")
            self._stream.flush()


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or not a real stream
        return False
