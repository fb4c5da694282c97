"""Where the bytes of a text log become text: encodings, line ends, NUL bytes and sizes.

Every text reader (CSV offline and ``--stream``, ``ros2 topic echo --csv``) turns
the bytes it was given into text through :class:`TextBytes` (a stream, block by
block) or :func:`decode_log` (a whole file), so the same bytes read alike either
way and every failure to decode is an :class:`~vibtool.errors.InputError` that
names the input and the line:

* **encoding**: a byte-order mark decides (UTF-8, UTF-16 or UTF-32, either byte
  order: UTF-16 and UTF-32 are read as such, not refused); without one, UTF-8,
  else Latin-1 (:func:`decode`: older loggers write Windows-1252 units such as
  ``°C``, and Latin-1 never fails and keeps ASCII digits and delimiters);
* **NUL bytes** are refused wherever they are: no text log holds one, while a
  binary file, UTF-16 without a byte-order mark, and the zeros a power cut leaves
  at the end of a file all do;
* **line ends** are ``\\n``, ``\\r\\n`` and a lone ``\\r`` (classic Mac OS), which is
  made ``\\n``: the table parser ends lines there too, so every reader counts the
  same lines (a quoted cell with a ``\\r`` in it then runs past its line, an error);
* **sizes**: no line may be longer than :data:`MAX_LINE_BYTES` (so a stream holds
  bounded memory) and no cell longer than :data:`MAX_CELL_BYTES`
  (:func:`check_cells`), checked in linear time before anything parses them, so a
  million-digit "number" is refused at once instead of keeping a parser busy.
"""

from __future__ import annotations

import codecs
import re
from typing import Any

from ...errors import InputError, quote

__all__ = [
    "MAX_CELL_BYTES",
    "MAX_LINE_BYTES",
    "UNICODE_MARKS",
    "TextBytes",
    "cell_error",
    "check_cells",
    "cells_fit",
    "decode",
    "decode_log",
]

#: The longest line a text log may have, in bytes (16 MiB): a stream holds at most
#: this much of an unfinished line; a longer one is refused.
MAX_LINE_BYTES = 1 << 24
#: The longest cell (field of a line) a text log may have, in bytes (UTF-8). No
#: number, time or name comes near it; the cells of a damaged or foreign file do.
MAX_CELL_BYTES = 1 << 16

# Byte-order marks, longest first (UTF-32-LE's starts with UTF-16-LE's).
_BOMS = (
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF8, "utf-8"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
)
_NAMES = {"utf-16": "UTF-16", "utf-32": "UTF-32"}
#: The byte-order marks of UTF-16 and UTF-32, which start text that holds NUL bytes.
UNICODE_MARKS = (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE, codecs.BOM_UTF32_BE)
_LONE_CR = re.compile(rb"\r(?!\n)")


def decode(data: bytes) -> str:
    """Text of bytes that :class:`TextBytes` passed: UTF-8, else Latin-1.

    Parameters
    ----------
    data : bytes
        Whole lines, as :meth:`TextBytes.feed` returns them.

    Returns
    -------
    str
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        # Older loggers write Windows-1252/Latin-1 units such as "°C"; Latin-1
        # never fails and keeps ASCII digits and delimiters intact.
        return data.decode("latin-1")


def decode_log(data: bytes, *, source: str) -> str:
    """The text of a whole text log (see the module).

    Parameters
    ----------
    data : bytes
        The whole file.
    source : str
        Its name, for messages.

    Returns
    -------
    str
        Lines end in ``\\n`` (or ``\\r\\n``); no byte-order mark.

    Raises
    ------
    InputError
        On a NUL byte, a line longer than :data:`MAX_LINE_BYTES`, or bytes after
        a UTF-16 or UTF-32 byte-order mark that are not that encoding.
    """
    return decode(TextBytes(source).feed(data, final=True))


def _line_of(data: bytes, offset: int, before: int) -> int:
    """The 1-based line of byte ``offset`` of ``data``, after ``before`` earlier lines."""
    return before + data.count(b"\n", 0, offset) + 1


class TextBytes:
    """Bytes of a text log, block by block, made into what :func:`decode` reads.

    Parameters
    ----------
    source : str
        The input's name, for messages.

    Attributes
    ----------
    encoding : str or None
        ``"utf-16"`` or ``"utf-32"`` when a byte-order mark said so (the text is
        passed on as UTF-8), else None; known after the first bytes.
    lines : int
        Line ends passed on so far.
    """

    def __init__(self, source: str) -> None:
        self.source = source
        self.encoding: str | None = None
        self.lines = 0
        self._started = False
        self._first = b""  # the first bytes, kept until there are enough to hold a mark
        self._cr = b""  # a "\r" that ended the bytes so far: is "\n" next?
        self._decoder: Any = None
        self._tail = 0  # length of the unfinished last line passed on

    def feed(self, data: bytes, *, final: bool = False) -> bytes:
        """The next bytes of text, from the next bytes of the input.

        Parameters
        ----------
        data : bytes
            The next bytes of the input (any split of it gives the same result).
        final : bool
            No more input follows.

        Returns
        -------
        bytes
            UTF-8 or Latin-1 bytes for :func:`decode`, line ends ``\\n`` or ``\\r\\n``;
            a few bytes may be held back until more input (or ``final``) comes.

        Raises
        ------
        InputError
            See :func:`decode_log`.
        """
        if not self._started:
            data = self._first + data
            if len(data) < 4 and not final:
                self._first = data
                return b""
            self._first = b""
            data = self._start(data)
        if self._decoder is not None:
            data = self._transcode(data, final)
        data, self._cr = self._cr + data, b""
        if data.endswith(b"\r") and not final:
            data, self._cr = data[:-1], b"\r"  # is it "\r\n"? the next byte says
        if b"\r" in data:
            data = _LONE_CR.sub(b"\n", data)
        self._check(data)
        return data

    def _start(self, data: bytes) -> bytes:
        self._started = True
        for mark, codec in _BOMS:
            if data.startswith(mark):
                if codec == "utf-8":
                    return data[len(mark) :]
                self.encoding = codec
                # The codec reads the mark itself, and from it the byte order.
                self._decoder = codecs.getincrementaldecoder(codec)("strict")
                return data
        return data

    def _transcode(self, data: bytes, final: bool) -> bytes:
        try:
            return str(self._decoder.decode(data, final)).encode("utf-8", "surrogatepass")
        except UnicodeDecodeError as exc:
            name = _NAMES.get(self.encoding or "", self.encoding)
            raise InputError(
                f"{self.source} starts with a {name} byte-order mark but is not {name} text "
                f"({exc.reason}, after line {self.lines}); save it as UTF-8"
            ) from None

    def _check(self, data: bytes) -> None:
        """Refuse NUL bytes and over-long lines; count the lines."""
        nul = data.find(b"\x00")
        if nul >= 0:
            line = _line_of(data, nul, self.lines)
            raise InputError(
                f"{self.source} is not text: line {line} holds a NUL byte (binary files, "
                f"UTF-16 text without a byte-order mark and files cut short by a crash hold "
                f"them; a text log never does)"
            )
        first, last = data.find(b"\n"), data.rfind(b"\n")
        if self._tail + (len(data) if first < 0 else first) > MAX_LINE_BYTES:
            self._long_line(self.lines + 1)  # the line the bytes before continued
        if self._tail + len(data) > MAX_LINE_BYTES:
            found = _long_run(data, b"\n", MAX_LINE_BYTES)
            if found is not None:
                self._long_line(self.lines + data.count(b"\n", 0, found[1]) + 1)
        self._tail = self._tail + len(data) if last < 0 else len(data) - last - 1
        self.lines += data.count(b"\n")

    def _long_line(self, line: int) -> None:
        raise InputError(
            f"{self.source}: line {line} is longer than {MAX_LINE_BYTES} bytes; the lines of "
            f"a text log are far shorter, so it is not one (or its lines do not end in "
            f"\\n, \\r\\n or \\r)"
        )


# --------------------------------------------------------------------------- cells


def _separators(delimiter: str | None) -> bytes:
    return b" \t\r\n" if delimiter is None else delimiter.encode() + b"\r\n"


def _long_run(
    data: bytes, separators: bytes, limit: int = MAX_CELL_BYTES
) -> tuple[int, int] | None:
    """``(length, start)`` of a run of ``data`` without ``separators`` longer than ``limit``.

    Looks at blocks of half the limit: a longer run holds one whole block, so
    only a block without a separator is looked at closer. Linear, and for
    ordinary text a few ``bytes.find`` calls per block.
    """
    half = limit // 2 + 1
    marks = [bytes([b]) for b in separators]
    for at in range(0, len(data), half):
        end = min(at + half, len(data))
        if any(data.find(m, at, end) >= 0 for m in marks):
            continue
        start = max(data.rfind(m, 0, at) for m in marks) + 1
        after = [i for i in (data.find(m, end) for m in marks) if i >= 0]
        stop = min(after, default=len(data))
        if stop - start > limit:
            return stop - start, start
    return None


def cells_fit(data: bytes, delimiter: str | None) -> bool:
    """Whether no cell of ``data`` is longer than :data:`MAX_CELL_BYTES` (see :func:`check_cells`).

    Parameters
    ----------
    data : bytes
        Lines of a log.
    delimiter : str or None
        The field delimiter; None for runs of whitespace.

    Returns
    -------
    bool
    """
    return len(data) <= MAX_CELL_BYTES or _long_run(data, _separators(delimiter)) is None


def check_cells(text: str, delimiter: str | None, *, source: str, first_row: int) -> None:
    """Refuse a cell longer than :data:`MAX_CELL_BYTES`, before any parser reads it.

    A cell is the text between delimiters or line ends (a quoted cell with
    delimiters in it counts as its pieces). Linear time in ``text``.

    Parameters
    ----------
    text : str
        Lines of a log.
    delimiter : str or None
        The field delimiter; None for runs of whitespace.
    source : str
        File name, for the message.
    first_row : int
        The 1-based data row of the first line of ``text`` (0 for the header),
        for the message; blank lines are not counted.

    Returns
    -------
    None

    Raises
    ------
    InputError
        Naming the row and quoting the start of the cell.
    """
    if len(text) <= MAX_CELL_BYTES:
        return
    data = text.encode("utf-8", "surrogatepass")
    found = _long_run(data, _separators(delimiter))
    if found is None:
        return
    size, start = found
    before = data[:start].split(b"\n")
    row = first_row - 1 + sum(1 for line in before[:-1] if line.strip(b" \t\r")) + 1
    where = "the header" if row < 1 else f"row {row}"
    raise cell_error(source, where, data[start : start + size].decode("utf-8", "replace"), size)


def cell_error(source: str, where: str, cell: str, size: int) -> InputError:
    """The error for a cell longer than :data:`MAX_CELL_BYTES` (see :func:`check_cells`).

    Parameters
    ----------
    source : str
        File name.
    where : str
        E.g. ``"row 3"`` or ``"the header"``.
    cell : str
        The cell (quoted cut short).
    size : int
        Its length in bytes.

    Returns
    -------
    InputError
    """
    return InputError(
        f"{source}: {where} has a cell of {size} bytes, {quote(cell, 40)}, over the "
        f"{MAX_CELL_BYTES} a log's cell may hold: no number, time or name is that long "
        f"(check the file, its delimiter and its quotes)"
    )
