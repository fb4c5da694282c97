"""Complete lines from a byte stream as they arrive, for ``analyze --stream``.

Reads whatever the input has (``os.read`` returns what is available, blocking
only when nothing is) and says whether more input is ready, so that output is
flushed exactly when the input goes quiet, not after every line. Shared by the
CSV stream (:mod:`vibtool.readers.tabular.csv_stream`) and ``ros2 topic echo --csv``
input (:mod:`vibtool.readers.tabular.ros2_csv`).
"""

from __future__ import annotations

import os
import select
from typing import BinaryIO

__all__ = ["BLOCK_BYTES", "LineInput"]

#: Bytes asked of the input per read.
BLOCK_BYTES = 1 << 16


class LineInput:
    """Complete lines from a byte stream, as they arrive, without waiting for its end.

    Subclasses read through ``_fill`` (more input into the buffer ``_buf``) and
    ``_take_lines`` (the complete lines in it); ``_eof`` says the input ended.

    Parameters
    ----------
    raw : binary file
        Standard input or an open file (must have a file descriptor).
    """

    def __init__(self, raw: BinaryIO) -> None:
        self._fd = raw.fileno()
        self._buf = b""
        self._eof = False

    # -- raw input -------------------------------------------------------------
    def _fill(self) -> None:
        """Read what the input has into the buffer; at its end, close the last line."""
        if self._eof:
            return
        block = os.read(self._fd, BLOCK_BYTES)
        if block:
            self._buf += block
            return
        self._eof = True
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
