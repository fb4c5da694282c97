"""Complete lines from a byte stream as they arrive, for ``analyze --stream``.

Reads whatever the input has (``os.read`` returns what is available, blocking
only when nothing is) and says whether more input is ready, so that output is
flushed exactly when the input goes quiet, not after every line. Shared by the
CSV stream (:mod:`vibtool.readers.tabular.csv_stream`) and ``ros2 topic echo --csv``
input (:mod:`vibtool.readers.tabular.ros2_csv`).

The bytes read become text as the offline readers' do, through
:class:`~vibtool.readers.tabular.decoding.TextBytes` (encodings, line ends, NUL
bytes, and no line longer than
:data:`~vibtool.readers.tabular.decoding.MAX_LINE_BYTES`, so the buffer stays
bounded whatever the input).
"""

from __future__ import annotations

import os
import select
from typing import BinaryIO

from .decoding import TextBytes

__all__ = ["BLOCK_BYTES", "HEAD_BYTES", "LineInput"]

#: Bytes asked of the input per read.
BLOCK_BYTES = 1 << 16
#: Raw bytes at the start of the input that :meth:`LineInput._check_start` is shown.
HEAD_BYTES = 8


class LineInput:
    """Complete lines from a byte stream, as they arrive, without waiting for its end.

    Subclasses read through ``_fill`` (more input into the buffer ``_buf``) and
    ``_take_lines`` (the complete lines in it); ``_eof`` says the input ended.
    ``_check_start`` sees the first raw bytes before they are decoded (to tell a
    binary format by its magic).

    Parameters
    ----------
    raw : binary file
        Standard input or an open file (must have a file descriptor).
    source : str
        Its name, for messages.

    Raises
    ------
    InputError
        When the input reaches bytes that are not text (see
        :class:`~vibtool.readers.tabular.decoding.TextBytes`).
    """

    def __init__(self, raw: BinaryIO, *, source: str = "<stdin>") -> None:
        self._fd = raw.fileno()
        self._buf = b""
        self._eof = False
        self._text = TextBytes(source)
        self._head = b""
        self._started = False

    def _check_start(self, head: bytes) -> None:
        """Look at the first :data:`HEAD_BYTES` raw bytes (fewer if the input is shorter)."""

    # -- raw input -------------------------------------------------------------
    def _fill(self) -> None:
        """Read what the input has into the buffer; at its end, close the last line."""
        if self._eof:
            return
        block = os.read(self._fd, BLOCK_BYTES)
        if not self._started:
            self._head += block[: HEAD_BYTES - len(self._head)]
            if len(self._head) >= HEAD_BYTES or not block:
                self._started = True
                self._check_start(self._head)
        if block:
            self._buf += self._text.feed(block)
            return
        self._eof = True
        self._buf += self._text.feed(b"", final=True)
        if self._buf and not self._buf.endswith(b"\n"):
            self._buf += b"\n"

    def _take_lines(self) -> bytes:
        """Remove and return the complete lines at the start of the buffer."""
        cut = self._buf.rfind(b"\n") + 1
        block, self._buf = self._buf[:cut], self._buf[cut:]
        return block

    def pending(self) -> bool:
        """True when more input can be read right now without waiting."""
        if b"\n" in self._buf:
            return True
        if self._eof:
            return False
        ready, _, _ = select.select([self._fd], [], [], 0)
        return bool(ready)
