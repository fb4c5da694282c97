"""Delimited text logs: CSV, TSV, semicolon-, pipe- and whitespace-separated.

Leading blank lines and lines starting with ``#`` (comments such as ``# logged
by x``) are skipped; the next line is the header (a line of numbers only is
taken as data and the columns are called ``column_1``, ``column_2``, ...).
Spaces around names and values are stripped, blank cells are missing values,
and in files not separated by commas a cell such as ``0,25`` is a decimal.

The dialect (:class:`Dialect`: delimiter, column names) is decided from the
header and at most :data:`SNIFF_LINES` lines after it, and rows are read by
:meth:`Dialect.read`, so that ``analyze --stream``
(:mod:`vibtool.readers.csv_stream`) reads any chunk of rows exactly as the
whole file is read here.
"""

from __future__ import annotations

import csv
import io
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError
from ..series.timeseries import (
    Signal,
    SignalRequest,
    header_columns,
    is_time_name,
    signal_from_frame,
)
from .base import TableReader, read_bytes, source_name

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "COMMENT",
    "SNIFF_LINES",
    "CsvReader",
    "Dialect",
    "decode",
    "detect_delimiter",
    "find_header",
    "header_delimiters",
    "is_blank",
    "is_comment",
    "no_header_error",
    "parse_csv_text",
    "preamble_request",
    "read_dialect",
]

DELIMITERS = ",;\t|"
#: Non-blank lines after the header that an ambiguous delimiter is guessed from.
SNIFF_LINES = 64
#: Leading lines starting with this (after spaces) are comments, skipped.
COMMENT = "#"
_UNNAMED = re.compile(r"^Unnamed: \d+$")
# "Freq 1000", "rate: 500 Hz", "fs=1kHz" in a header preamble.
_RATE = re.compile(r"(?i)\b(?:freq(?:uency)?|rate|fs)\b\s*[:=]?\s*(\d+(?:\.\d+)?)\s*(k)?(?:hz)?")
# Sample indices at these rates (Hz) are times in these units.
_INDEX_UNITS = {1.0: "s", 1e3: "ms", 1e6: "us", 1e9: "ns"}
_QUOTED = re.compile(r'"[^"]*"')
# Integers from this size on are not all exact in float64.
_EXACT_FLOAT_INTS = 2.0**53


class CsvReader(TableReader):
    """Reader for delimited text; the fallback for any text file."""

    name = "csv"
    suffixes = (".csv", ".tsv", ".txt")

    def sniff(self, head: bytes) -> bool:
        """True if ``head`` is text: no NUL bytes and valid UTF-8 (or Latin-1 letters)."""
        if not head or b"\x00" in head:
            return False
        try:
            head.decode("utf-8")
        except UnicodeDecodeError as exc:
            # A multi-byte character cut off at the end of the head is still text.
            return exc.start >= len(head) - 3 and exc.reason == "unexpected end of data"
        return True

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read delimited text into a table (see :func:`parse_csv_text`).

        Raises
        ------
        InputError
            If the file cannot be read, is empty or is not consistently delimited.
        """
        return parse_csv_text(decode(read_bytes(source)), source=source_name(source))

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the signal ``request`` asks for.

        With ``request.ros2_csv`` the input is ``ros2 topic echo --csv`` output
        (see :mod:`vibtool.readers.ros2_csv`); otherwise as
        :func:`~vibtool.timeseries.signal_from_frame` on the table, with the time
        unit a header preamble implies (see :func:`preamble_request`).
        """
        name = source_name(source)
        if request.ros2_csv is not None:
            from .ros2_csv import read_ros2_csv

            return read_ros2_csv(read_bytes(source), request, source=name)
        dialect, frame = _parse(decode(read_bytes(source)), source=name)
        request, notes = preamble_request(dialect, request, source=name)
        signal = signal_from_frame(frame, request, source=name)
        return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


def decode(data: bytes) -> str:
    """Text of ``data``: UTF-8 (a byte-order mark dropped), else Latin-1."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        # Older loggers write Windows-1252/Latin-1 units such as "°C"; Latin-1
        # never fails and keeps ASCII digits and delimiters intact.
        return data.decode("latin-1")


# --------------------------------------------------------------------------- lines


def is_blank(line: str) -> bool:
    """True for a line the CSV parser skips: nothing but spaces, tabs and line ends."""
    return not line.strip(" \t\r\n")


def is_comment(line: str) -> bool:
    """True for a comment line: its first non-space character is ``#``."""
    return line.lstrip(" \t").startswith(COMMENT)


def find_header(lines: Sequence[str]) -> int | None:
    """Index in ``lines`` of the header: the first line neither blank nor a comment.

    A byte-order mark at the start of the first line is ignored. None if there
    is no such line (yet).
    """
    for i, line in enumerate(lines):
        text = line.lstrip("\ufeff") if i == 0 else line
        if not is_blank(text) and not is_comment(text):
            return i
    return None


def _sample(lines: Sequence[str]) -> list[str]:
    return [line.rstrip("\r\n") for line in lines if not is_blank(line)][:SNIFF_LINES]


# --------------------------------------------------------------------------- delimiter


def header_delimiters(header: str) -> list[str]:
    """The candidate delimiters ``,;\\t|`` found in ``header`` outside double quotes."""
    outside = _QUOTED.sub("", header)
    return [d for d in DELIMITERS if d in outside]


def _delimiter(header: str, after: Sequence[str]) -> str | None:
    """The delimiter of a file with this header and these (non-blank) lines after it."""
    found = header_delimiters(header)
    if len(found) == 1:
        return found[0]
    if not found:
        return None if len(header.split()) > 1 else ","
    # Several candidates in the header, e.g. "time;vel, m/s": the lines decide.
    sample = "\n".join([header, *after])
    try:
        sniffed = csv.Sniffer().sniff(sample, delimiters=DELIMITERS).delimiter
    except csv.Error:
        sniffed = None
    if sniffed in found:
        return sniffed
    outside = _QUOTED.sub("", header)
    return max(found, key=outside.count)


def detect_delimiter(text: str) -> str | None:
    """The field delimiter of ``text``, or None for runs of whitespace.

    Only the header (the first line neither blank nor a ``#`` comment) and the
    :data:`SNIFF_LINES` non-blank lines after it are looked at. If exactly one
    of ``,;\\t|`` appears in the header outside quotes, that is it; if several
    do, ``csv.Sniffer`` picks among them from those lines (else the one found
    most often in the header wins); a header with none is split on whitespace
    if that gives several names.
    """
    head = _head(text)
    if head is None:
        return ","
    _, header, after = head
    return _delimiter(header.lstrip("\ufeff").rstrip("\r\n"), _sample(after))


def _head(text: str) -> tuple[int, str, list[str]] | None:
    """``(offset, header line, up to SNIFF_LINES non-blank lines after it)``, or None.

    ``offset`` is where the header line starts in ``text``; lines keep their ends.
    """
    lines = io.StringIO(text)
    offset = 0
    for line in lines:
        if find_header([line.lstrip("\ufeff") if offset == 0 else line]) == 0:
            break
        offset += len(line)
    else:
        return None
    after: list[str] = []
    for more in lines:
        if not is_blank(more):
            after.append(more)
            if len(after) >= SNIFF_LINES:
                break
    return offset, line, after


# --------------------------------------------------------------------------- dialect


def _csv_options(delimiter: str | None) -> dict:
    return {
        "sep": r"\s+" if delimiter is None else delimiter,
        "skipinitialspace": True,
        "header": None,
        "index_col": False,
    }


def _split(line: str, delimiter: str | None) -> list[str]:
    """The fields of one line, tokenised exactly as :meth:`Dialect.read` does.

    Without quotes that is a plain split (spaces after a delimiter are dropped
    by the parser and by the names alike, see :func:`_names`); with quotes the
    parser itself tokenises.
    """
    if '"' not in line:
        line = line.rstrip("\r\n")
        return line.split() if delimiter is None else line.split(delimiter)
    import pandas as pd

    row = pd.read_csv(
        io.StringIO(line),
        dtype=str,
        keep_default_na=False,
        na_filter=False,
        **_csv_options(delimiter),
    )
    return [str(f) for f in row.iloc[0]] if len(row) else []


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
    names: list[str] = []
    for k, field in enumerate(fields):
        base = field.strip() or f"Unnamed: {k}"
        name, n = base, 0
        while name in names:
            n += 1
            name = f"{base}.{n}"
        names.append(name)
    return tuple(names)


@dataclass(frozen=True)
class Dialect:
    """How a delimited text log is written, as far as reading its rows needs.

    Attributes
    ----------
    delimiter : str or None
        One of ``,;\\t|``, or None for runs of whitespace.
    names : tuple of str
        One name per field of the header (see :func:`read_dialect`).
    headerless : bool
        The first line holds numbers, not names: it is the first data row.
    preamble : str
        Text before the first column name on the header line, such as ``Freq
        1000 --> Features`` in ``Freq 1000 --> Features: time; x (m); ...``
        (see :func:`read_dialect`); empty if none.
    """

    delimiter: str | None
    names: tuple[str, ...]
    headerless: bool
    preamble: str = ""

    @property
    def sample_rate(self) -> float | None:
        """The sample rate (Hz) the :attr:`preamble` states (``Freq 1000``), if any."""
        match = _RATE.search(self.preamble)
        if match is None:
            return None
        return float(match.group(1)) * (1000.0 if match.group(2) else 1.0)

    @property
    def decimal_comma(self) -> bool:
        """Whether ``0,25`` can be a number: in files not separated by commas."""
        return self.delimiter != ","

    def split(self, line: str) -> list[str]:
        """The fields of one line, as :meth:`read` tokenises it."""
        return _split(line, self.delimiter)

    def count(self, line: str) -> int:
        """The number of fields of one line (for messages and the first-line check)."""
        line = line.rstrip("\r\n")
        if '"' in line:
            return len(next(csv.reader([line], **self._csv_module()), []))
        return len(line.split()) if self.delimiter is None else line.count(self.delimiter) + 1

    def opens_quote(self, line: str) -> bool:
        """Whether ``line`` opens a quoted cell it does not close (so it runs on)."""
        if '"' not in line:
            return False
        try:
            list(csv.reader([line.rstrip("\r\n")], strict=True, **self._csv_module()))
        except csv.Error as exc:
            return "unexpected end of data" in str(exc)
        return False

    def _csv_module(self) -> dict:
        return {"delimiter": self.delimiter or " ", "skipinitialspace": True}

    def read(
        self,
        text: str,
        *,
        source: str,
        first_row: int = 1,
        columns: Sequence[str] | None = None,
        drop_empty: bool = True,
    ) -> pd.DataFrame:
        """Parse data lines (no header) into a table with columns :attr:`names`.

        Parameters
        ----------
        text : str
            Complete data lines; blank lines are skipped and not counted as rows.
        source : str
            File name for messages.
        first_row : int
            The 1-based data row of the first line, for messages.
        columns : sequence of str, optional
            Only these columns need their text made numeric; all by default.
        drop_empty : bool
            Drop columns without a name that hold nothing (a delimiter at the end
            of every line makes one).

        Returns
        -------
        pandas.DataFrame
            Numeric columns as int64 (float64 with gaps, nullable Int64 with gaps
            when the integers are too big for float64) or float64; others as
            stripped text, blank cells missing. Each cell is read on its own
            (decimal commas included), so any chunking of rows gives the same cells.

        Raises
        ------
        InputError
            If a row has more fields than the header, or a quoted cell runs over
            a line break (the message gives the row), or the text cannot be
            tokenised.
        """
        import pandas as pd

        options = {**_csv_options(self.delimiter), "names": list(self.names)}
        # pandas lets a first line with too many fields pass (dropping them) when
        # the extra ones are empty; later lines it holds to the count. Check it.
        first = next((line for line in io.StringIO(text) if not is_blank(line)), "")
        if first and self.count(first) > len(self.names):
            raise self._bad_rows(text, source, first_row)
        with warnings.catch_warnings():
            # index_col=False turns a first row with too many fields into this
            # warning (and would drop its extra fields); it is an error here.
            warnings.simplefilter("error", pd.errors.ParserWarning)
            try:
                frame = pd.read_csv(io.StringIO(text), low_memory=False, **options)
            except (pd.errors.ParserWarning, pd.errors.ParserError) as exc:
                raise self._bad_rows(text, source, first_row, exc) from None
            except ValueError as exc:
                raise InputError(f"{source} is not consistently delimited text: {exc}") from exc
        if '"' in text and _has_line_breaks(frame):
            raise self._bad_rows(text, source, first_row)
        frame = _tidy(
            frame, decimal_comma=self.decimal_comma, columns=columns, drop_empty=drop_empty
        )
        return _exact_integers(frame, text, options)

    def _bad_rows(
        self, text: str, source: str, first_row: int, exc: Exception | None = None
    ) -> InputError:
        """The error for the first row of ``text`` that cannot be read alone.

        Either it has more fields than the header, or it opens a quoted cell
        that runs past its line end: found by looking at the lines one by one,
        so a stream's chunk and the whole file name the same row.
        """
        row = first_row - 1
        for line in io.StringIO(text):
            if is_blank(line):
                continue
            row += 1
            if self.opens_quote(line):
                return InputError(
                    f"{source} is not consistently delimited text: row {row} has a quoted "
                    f'cell that runs past the end of its line (a " that is not closed); '
                    f"cells cannot hold line breaks"
                )
            fields = self.count(line)
            if fields > len(self.names):
                return InputError(
                    f"{source} is not consistently delimited text: row {row} has {fields} "
                    f"fields, the header has {len(self.names)}"
                )
        return InputError(f"{source} is not consistently delimited text: {exc}")


def _has_line_breaks(frame: pd.DataFrame) -> bool:
    """Whether a text cell holds a line break: a stray quote swallowed the lines after it.

    Such cells are refused: a stream cuts its input at line ends, so it could
    not read them alike.
    """
    import pandas as pd

    for name in frame.columns:
        column = frame[name]
        if pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
            continue
        if column.astype("string").str.contains("\n", regex=False).fillna(False).any():
            return True
    return False


def read_dialect(header: str, after: Sequence[str] = ()) -> Dialect:
    """The dialect of a log whose header line is ``header``.

    ``after`` are the lines after the header; only the first :data:`SNIFF_LINES`
    non-blank ones are used, and only when the header holds several candidate
    delimiters (see :func:`detect_delimiter`). Names are the header's fields,
    stripped, blanks called ``Unnamed: k`` and repeats numbered ``a.1``.
    """
    header = header.lstrip("\ufeff").rstrip("\r\n")
    delimiter = _delimiter(header, _sample(after))
    fields = _split(header, delimiter)
    headerless = all(_is_number(f, decimal_comma=delimiter != ",") for f in fields)
    if headerless:
        return Dialect(delimiter, tuple(f"column_{k + 1}" for k in range(len(fields))), True)
    preamble, first = _split_preamble(fields[0])
    return Dialect(delimiter, _names([first, *fields[1:]]), False, preamble)


def _split_preamble(field: str) -> tuple[str, str]:
    """``(preamble, name)`` of a first header field such as ``Freq 1000 --> Features: time``.

    Only a time name after the last colon counts (``Features: time``), so that
    an ordinary name with a colon in it (``pos: x``) stays whole.
    """
    before, colon, after = field.rpartition(":")
    if colon and before.strip() and is_time_name(after):
        return before.strip(), after.strip()
    return "", field


def preamble_request(
    dialect: Dialect, request: SignalRequest, *, source: str
) -> tuple[SignalRequest, list[str]]:
    """``request`` with the time unit a header preamble implies, and the note saying so.

    A preamble that states a sample rate (``Freq 1000 --> Features: time; ...``)
    says the first column counts samples: at 1 Hz, 1 kHz, 1 MHz or 1 GHz its
    numbers are then read as s, ms, us or ns. This applies when that column is
    the time column and neither ``--time-unit`` nor ``--rate`` was given; at
    other rates the note suggests ``--rate``.
    """
    rate = dialect.sample_rate
    if rate is None or request.time_unit != "auto" or request.rate is not None:
        return request, []
    _, time_name = header_columns(list(dialect.names), request, source=source)
    if time_name != dialect.names[0]:
        return request, []
    said = f"the header says {dialect.preamble!r}, a sample rate of {rate:g} Hz"
    unit = _INDEX_UNITS.get(rate)
    if unit is None:
        return request, [
            f"{said}, but time column {time_name!r} was read as it stands; pass --rate "
            f"{rate:g} if it counts samples"
        ]
    note = f"time column {time_name!r} read as sample indices in {unit} ({said})"
    return replace(request, time_unit=unit), [note]


def no_header_error(source: str, *, comments: bool) -> InputError:
    """The error for a log without a header row (empty, or comments only)."""
    if comments:
        return InputError(f"{source} has only comment lines (starting with #), no header row")
    return InputError(f"{source} is empty")


def parse_csv_text(text: str, *, source: str) -> pd.DataFrame:
    """Parse delimited text with a header row into a table.

    Parameters
    ----------
    text : str
        The whole file. Leading blank lines and ``#`` comment lines are skipped.
    source : str
        File name for messages.

    Returns
    -------
    pandas.DataFrame
        Columns in file order, names stripped; numeric columns as numbers,
        other columns as stripped text with blank cells missing. Zero rows if
        the file has only a header.

    Raises
    ------
    InputError
        If the text is empty, holds only comments, or a row has more fields
        than the header.
    """
    return _parse(text, source=source)[1]


def _parse(text: str, *, source: str) -> tuple[Dialect, pd.DataFrame]:
    """The dialect and the table of a whole file (see :func:`parse_csv_text`)."""
    if not text.strip():
        raise no_header_error(source, comments=False)
    head = _head(text)
    if head is None:
        raise no_header_error(source, comments=True)
    offset, header, after = head
    dialect = read_dialect(header, after)
    data = text[offset:] if dialect.headerless else text[offset + len(header) :]
    return dialect, dialect.read(data, source=source)


# --------------------------------------------------------------------------- cells


def _tidy(
    frame: pd.DataFrame,
    *,
    decimal_comma: bool,
    columns: Sequence[str] | None = None,
    drop_empty: bool = True,
) -> pd.DataFrame:
    """Make numeric text numeric, drop empty unnamed columns."""
    import pandas as pd

    if drop_empty:
        # A delimiter at the end of every line makes an unnamed, empty last column.
        empty = [c for c in frame.columns if _UNNAMED.match(str(c)) and frame[c].isna().all()]
        frame = frame.drop(columns=empty)
    for name in frame.columns if columns is None else columns:
        if name not in frame.columns:
            continue
        column = frame[name]
        if pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
            continue
        frame[name] = _numbers_if_possible(column, decimal_comma=decimal_comma)
    return frame


def _numbers_if_possible(column: pd.Series, *, decimal_comma: bool) -> pd.Series:
    """Numbers if every cell with something in it is one, else stripped text.

    With ``decimal_comma`` a cell such as ``0,25`` that is not a number as it
    stands is read as ``0.25`` (also in a column that stays text), cell by cell.
    """
    import pandas as pd

    text = column.astype("string").str.strip().replace("", pd.NA)
    present = text.notna()
    numbers = pd.to_numeric(text, errors="coerce")
    if decimal_comma:
        comma = text.str.replace(",", ".", n=1, regex=False)
        fixed = numbers.isna() & present & pd.to_numeric(comma, errors="coerce").notna()
        if fixed.any():
            text = text.mask(fixed, comma)
            numbers = pd.to_numeric(text, errors="coerce")
    if numbers.notna().sum() == present.sum():
        return _plain_numbers(numbers)
    return text.astype(object).where(present, None)


def _plain_numbers(numbers: pd.Series) -> pd.Series:
    """NumPy dtypes rather than nullable ones: int64 without gaps, else float64.

    Integers with gaps stay nullable Int64 when some are too big for float64
    (epoch nanoseconds), so that no digit is lost.
    """
    import pandas as pd

    if pd.api.types.is_integer_dtype(numbers):
        if not numbers.isna().any():
            return numbers.astype("int64")
        if (numbers.abs() >= _EXACT_FLOAT_INTS).any():
            return numbers.astype("Int64")
    return numbers.astype("float64")


def _exact_integers(frame: pd.DataFrame, text: str, options: dict) -> pd.DataFrame:
    """Re-read float columns of big integers with gaps as exact integers.

    The CSV parser makes an integer column with an empty cell float64, which
    rounds integers of 2**53 and more (epoch nanoseconds); read alone, the
    same cells would be exact. Such columns are read again as text.
    """
    import numpy as np
    import pandas as pd

    redo = []
    for name in frame.columns:
        column = frame[name]
        if column.dtype != np.float64 or not column.isna().any():
            continue
        values = column.to_numpy()
        finite = values[np.isfinite(values)]
        if (
            finite.size
            and np.all(finite == np.round(finite))
            and (np.abs(finite) >= _EXACT_FLOAT_INTS).any()
        ):
            redo.append(name)
    if not redo:
        return frame
    again = pd.read_csv(io.StringIO(text), low_memory=False, dtype=str, usecols=redo, **options)
    for name in redo:
        numbers = pd.to_numeric(again[name].astype("string").str.strip(), errors="coerce")
        if pd.api.types.is_integer_dtype(numbers):
            frame[name] = numbers.astype("Int64")
    return frame
