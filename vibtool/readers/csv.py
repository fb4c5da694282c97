"""Delimited text logs: CSV, TSV, semicolon-, pipe- and whitespace-separated.

The first non-blank line is the header (a first line of numbers only is taken
as data and the columns are called ``column_1``, ``column_2``, ...). Spaces
around names and values are stripped and blank cells are missing values.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError
from .base import TableReader, read_bytes, source_name

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["CsvReader", "parse_csv_text"]

DELIMITERS = ",;\t|"
#: Bytes of text the delimiter is guessed from.
SNIFF_BYTES = 64 * 1024
_UNNAMED = re.compile(r"^Unnamed: \d+$")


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
        return parse_csv_text(_decode(read_bytes(source)), source=source_name(source))


def _decode(data: bytes) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        # Older loggers write Windows-1252/Latin-1 units such as "°C"; Latin-1
        # never fails and keeps ASCII digits and delimiters intact.
        return data.decode("latin-1")


def _first_line(text: str) -> str:
    # Iterating a StringIO stops at the header instead of splitting the whole file.
    return next((line.rstrip("\r\n") for line in io.StringIO(text) if line.strip()), "")


def detect_delimiter(text: str) -> str | None:
    """The field delimiter of ``text``, or None for runs of whitespace.

    ``csv.Sniffer`` picks among ``,;\\t|``; when it fails (short or ragged
    samples) the delimiter found most often in the header wins; a header
    without any is split on whitespace if that gives several names.
    """
    sample = text[:SNIFF_BYTES]
    if len(text) > SNIFF_BYTES and "\n" in sample:
        sample = sample[: sample.rindex("\n")]
    header = _first_line(sample)
    try:
        found = csv.Sniffer().sniff(sample, delimiters=DELIMITERS).delimiter
    except csv.Error:
        found = None
    if found and found in header:
        return found
    counts = {d: header.count(d) for d in DELIMITERS}
    best = max(counts, key=counts.__getitem__)
    if counts[best]:
        return best
    return None if len(header.split()) > 1 else ","


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _header_fields(header: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return header.split()
    return next(csv.reader([header], delimiter=delimiter))


def parse_csv_text(text: str, *, source: str) -> pd.DataFrame:
    """Parse delimited text with a header row into a table.

    Parameters
    ----------
    text : str
        The whole file.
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
        If the text is empty or a row has more fields than the header.
    """
    import pandas as pd

    if not text.strip():
        raise InputError(f"{source} is empty")
    delimiter = detect_delimiter(text)
    fields = _header_fields(_first_line(text), delimiter)
    headerless = all(_is_number(f.strip()) for f in fields)
    options = {
        "sep": r"\s+" if delimiter is None else delimiter,
        "skipinitialspace": True,
        "header": None if headerless else 0,
        "names": [f"column_{k + 1}" for k in range(len(fields))] if headerless else None,
    }
    try:
        frame = pd.read_csv(io.StringIO(text), low_memory=False, **options)
    except (pd.errors.ParserError, ValueError) as exc:
        raise InputError(f"{source} is not consistently delimited text: {exc}") from exc
    return _tidy(frame, decimal_comma=delimiter != ",")


def _tidy(frame: pd.DataFrame, *, decimal_comma: bool) -> pd.DataFrame:
    """Strip names and text, make numeric text numeric, drop empty trailing columns."""
    import pandas as pd

    frame = frame.set_axis([str(c).strip() for c in frame.columns], axis=1)
    # A delimiter at the end of every line makes an unnamed, empty last column.
    empty = [c for c in frame.columns if _UNNAMED.match(c) and frame[c].isna().all()]
    frame = frame.drop(columns=empty)
    for name in frame.columns:
        column = frame[name]
        if pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
            continue
        frame[name] = _numbers_if_possible(column, decimal_comma=decimal_comma)
    return frame


def _numbers_if_possible(column: pd.Series, *, decimal_comma: bool) -> pd.Series:
    import pandas as pd

    text = column.astype("string").str.strip().replace("", pd.NA)
    present = text.notna()
    candidates = [text]
    if decimal_comma:
        # "0,25" in a semicolon- or tab-separated file is a European decimal.
        candidates.append(text.str.replace(",", ".", regex=False))
    for candidate in candidates:
        numbers = pd.to_numeric(candidate, errors="coerce")
        if numbers.notna().sum() == present.sum():
            return _plain_numbers(numbers)
    return text.astype(object).where(present, None)


def _plain_numbers(numbers: pd.Series) -> pd.Series:
    """NumPy dtypes rather than nullable ones: int64 without gaps, else float64."""
    import pandas as pd

    if pd.api.types.is_integer_dtype(numbers) and not numbers.isna().any():
        return numbers.astype("int64")
    return numbers.astype("float64")
