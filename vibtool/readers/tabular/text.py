"""Bytes of a text log made lines, and the dialect read from its header."""

from __future__ import annotations

import codecs
import csv
import os
import re
import select
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, BinaryIO

import numpy as np

from ...errors import InputError, arg
from ...series.columns import unique_names
from ...series.request import SignalRequest
from .dialects import split_preamble

#: The longest line of a text log, in bytes (1 MiB): MAX_COLUMNS fields of a normal width
#: fit in it, and no parser is slow on a cell of it.
MAX_LINE_BYTES = 1 << 20
#: The most columns: each costs a fixed time, so a line of a million fields would take an hour.
MAX_COLUMNS = 10_000
#: Non-blank lines after the header that an ambiguous delimiter is guessed from.
SNIFF_LINES = 64
#: Bytes asked of a stream per read.
BLOCK_BYTES = 1 << 16
#: The candidate field delimiters (besides runs of whitespace).
DELIMITERS = ",;\t|"

#: The marks of UTF-16 and UTF-32, whose text holds NUL bytes.
UNICODE_MARKS = (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE, codecs.BOM_UTF32_BE)
_QUOTED = re.compile(r'"[^"]*"')


def decode(data: bytes) -> str:
    """Text of bytes :class:`TextBytes` passed: UTF-8, else Latin-1."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def decode_log(data: bytes, *, source: str) -> str:
    """The text of a whole text log; raises :class:`InputError` as :class:`TextBytes`."""
    return decode(TextBytes(source).feed(data, final=True))


class TextBytes:
    """Bytes of a text log, block by block, as UTF-8 or Latin-1 with every line ending in
    ``\n``; refuses NUL bytes, lines past :data:`MAX_LINE_BYTES` and (``stream``) Parquet."""

    def __init__(self, source: str, *, stream: bool = False) -> None:
        self.source, self.stream = source, stream
        self.lines = 0  # line ends passed on so far
        self._first: bytes | None = b""  # the first bytes, until they can hold a mark
        self._cr = b""  # a "\r" that ended the bytes so far: is "\n" next?
        self._decoder: Any = None
        self._name = ""
        self._tail = 0  # length of the unfinished last line passed on

    def feed(self, data: bytes, *, final: bool = False) -> bytes:
        """The next bytes of text from the next bytes of input (a few may be held back)."""
        if self._first is not None:
            data, self._first = self._first + data, None
            if len(data) < 4 and not final:
                self._first = data
                return b""
            if self.stream and data.startswith(b"PAR1"):
                raise InputError(
                    f"{self.source} is Parquet; {arg('stream', True)} reads CSV: run without "
                    f"{arg('stream', True)}"
                )
            # (UTF-32-LE's mark starts with UTF-16-LE's); the codec reads it, and the byte order
            thirty_two = data.startswith((codecs.BOM_UTF32_LE, codecs.BOM_UTF32_BE))
            if thirty_two or data.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
                self._name = "UTF-32" if thirty_two else "UTF-16"
                self._decoder = codecs.getincrementaldecoder(self._name)("strict")
            data = data.removeprefix(codecs.BOM_UTF8)
        if self._decoder is not None:
            try:
                data = str(self._decoder.decode(data, final)).encode("utf-8", "surrogatepass")
            except UnicodeDecodeError as exc:
                raise InputError(
                    f"{self.source} starts with a {self._name} byte-order mark but is not "
                    f"{self._name} text ({exc.reason}, after line {self.lines}); save it as UTF-8"
                ) from None
        data, self._cr = self._cr + data, b""
        if data.endswith(b"\r") and not final:
            data, self._cr = data[:-1], b"\r"
        if b"\r" in data:
            data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        self._check(data)
        return data

    def _check(self, data: bytes) -> None:
        nul = data.find(b"\x00")
        if nul >= 0:
            line = self.lines + data.count(b"\n", 0, nul) + 1
            raise InputError(
                f"{self.source} is not text: line {line} "
                f"holds a NUL byte (binary files, UTF-16 text without a byte-order mark and "
                f"files cut short by a crash hold them; a text log never does)"
            )
        last = data.rfind(b"\n")
        if self._tail + len(data) > MAX_LINE_BYTES:
            ends = np.flatnonzero(np.frombuffer(data, np.uint8) == 10)
            lengths = np.diff(ends, prepend=-1 - self._tail, append=len(data)) - 1
            long = np.flatnonzero(lengths > MAX_LINE_BYTES)
            if long.size:
                raise InputError(
                    f"{self.source}: line {self.lines + int(long[0]) + 1} is longer than "
                    f"{MAX_LINE_BYTES} bytes; the lines of a text log are far shorter, so it is "
                    f"not one (or its lines do not end in \\n, \\r\\n or \\r)"
                )
        self._tail = self._tail + len(data) if last < 0 else len(data) - last - 1
        self.lines += data.count(b"\n")


class LineInput:
    """Complete lines from a byte stream as they arrive (``os.read`` takes what is there)."""

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str) -> None:
        if request.nan == "interpolate":
            raise InputError(
                f"{arg('nan', 'interpolate')} needs the whole log; use {arg('nan', 'drop')} "
                f"with {arg('stream', True)}"
            )
        self.source = source
        self._fd = raw.fileno()
        self._buf = b""
        self._eof = False
        self._text = TextBytes(source, stream=True)

    def _fill(self) -> None:
        """Read what the input has; at its end, close the last line."""
        if not self._eof:
            block = os.read(self._fd, BLOCK_BYTES)
            self._eof = not block
            self._buf += self._text.feed(block, final=self._eof)
            if self._eof and self._buf and not self._buf.endswith(b"\n"):
                self._buf += b"\n"

    def blocks(self) -> Iterator[bytes]:
        """Yield the complete lines read so far, block by block, until the input ends."""
        while True:
            cut = self._buf.rfind(b"\n") + 1
            block, self._buf = self._buf[:cut], self._buf[cut:]
            if block:
                yield block
            if self._eof and not self._buf:
                return
            self._fill()

    def pending(self) -> bool:
        """True when more input can be read right now without waiting."""
        if b"\n" in self._buf:
            return True
        return not self._eof and bool(select.select([self._fd], [], [], 0)[0])


def is_blank(line: str) -> bool:
    """True for a line of nothing but spaces, tabs and line ends (skipped, not a row)."""
    return not line.strip(" \t\n")


def is_header(line: str) -> bool:
    """True for the header line: neither blank nor a ``#`` comment (a byte-order mark ignored)."""
    line = line.lstrip("\ufeff")
    return not is_blank(line) and not line.lstrip(" \t").startswith("#")


def no_header_error(source: str, *, comments: bool) -> InputError:
    """The error for a log without a header row (empty, or comments only)."""
    if comments:
        return InputError(f"{source} has only comment lines (starting with #), no header row")
    return InputError(f"{source} is empty")


def head(text: str) -> tuple[int, str, list[str]] | None:
    """``(offset, header line, up to SNIFF_LINES non-blank lines after it)`` of ``text``, or None."""
    offset = 0
    while offset < len(text):
        end = text.find("\n", offset) + 1 or len(text)
        line = text[offset:end]
        if is_header(line):
            after: list[str] = []
            while end < len(text) and len(after) < SNIFF_LINES:
                stop = text.find("\n", end) + 1 or len(text)
                if not is_blank(text[end:stop]):
                    after.append(text[end:stop])
                end = stop
            return offset, line, after
        offset = end
    return None


def _candidates(header: str) -> list[str]:
    outside = _QUOTED.sub("", header)
    return [d for d in DELIMITERS if d in outside]


def needs_lines(header: str) -> bool:
    """Whether the delimiter of a log with this header needs the lines after it (several candidates)."""
    return len(_candidates(header)) > 1


def _find_delimiter(header: str, after: Sequence[str]) -> str | None:
    outside = _QUOTED.sub("", header)
    found = _candidates(header)
    if len(found) == 1:
        return found[0]
    if not found:
        return None if len(header.split()) > 1 else ","
    # Several candidates in the header, e.g. "time;vel, m/s": the lines decide.
    sample = [line.rstrip("\n") for line in after if not is_blank(line)][:SNIFF_LINES]
    try:
        sniffed = csv.Sniffer().sniff("\n".join([header, *sample]), delimiters=DELIMITERS)
    except csv.Error:
        return max(found, key=outside.count)
    return sniffed.delimiter if sniffed.delimiter in found else max(found, key=outside.count)


def _is_number(text: str, *, decimal_comma: bool) -> bool:
    text = text.strip()
    for candidate in (text, text.replace(",", ".", 1)) if decimal_comma else (text,):
        try:
            float(candidate)
        except ValueError:
            continue
        return True
    return False


def _names(fields: Sequence[str]) -> tuple[str, ...]:
    """Stripped names; blanks called ``Unnamed: k`` and repeats ``a.1``, as pandas does."""
    return tuple(unique_names(f.strip() or f"Unnamed: {k}" for k, f in enumerate(fields)))


@dataclass(frozen=True)
class Dialect:
    """How a delimited text log is written."""

    delimiter: str | None
    names: tuple[str, ...]
    headerless: bool
    preamble: str = ""

    @property
    def decimal_comma(self) -> bool:
        """Whether ``0,25`` can be a number: in files not separated by commas."""
        return self.delimiter != ","

    def split(self, line: str) -> list[str]:
        """The fields of one line (without its end); raises ``csv.Error`` on a quote not closed."""
        if '"' not in line:
            return line.split() if self.delimiter is None else line.split(self.delimiter)
        line = line.lstrip(" \t")  # (spaces before a quote at the start, as after a delimiter)
        if self.delimiter is None:
            line = line.rstrip(" \t").replace("\t", " ")
        options = {"delimiter": self.delimiter or " ", "skipinitialspace": True}
        try:
            return next(csv.reader([line], strict=True, **options), [])  # type: ignore[arg-type]
        except csv.Error as exc:
            if "unexpected end of data" in str(exc):
                raise
        # Text after a closing quote (`"a" ,b`, `"a"b`) joins the cell.
        return next(csv.reader([line], **options), [])  # type: ignore[arg-type]


def read_dialect(header: str, after: Sequence[str] = (), *, source: str = "the log") -> Dialect:
    """The dialect of a header line (``after``: the lines after it); InputError past the limits."""
    header = header.lstrip("\ufeff").rstrip("\n")
    delimiter = _find_delimiter(header, after)
    try:
        fields = Dialect(delimiter, (), False).split(header)
    except csv.Error:  # a quote never closed: the plain fields
        fields = header.split() if delimiter is None else header.split(delimiter)
    if len(fields) > MAX_COLUMNS:
        raise InputError(
            f"{source}: the header has {len(fields)} fields, more than the "
            f"{MAX_COLUMNS} columns vibtool reads; keep the columns you need (the time "
            f"and the signal) in a copy of the log"
        )
    if all(_is_number(f, decimal_comma=delimiter != ",") for f in fields):
        return Dialect(delimiter, tuple(f"column_{k + 1}" for k in range(len(fields))), True)
    preamble, first = split_preamble(fields[0])
    return Dialect(delimiter, _names([first, *fields[1:]]), False, preamble)
