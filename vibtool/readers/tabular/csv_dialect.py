"""How a delimited text log is written (:class:`Dialect`), and reading its rows by it.

The dialect (delimiter, column names, whether the first line is data, a header
preamble) is decided from the header and at most
:data:`~vibtool.readers.tabular.delimited.SNIFF_LINES` lines after it by
:func:`read_dialect`, and rows are read by :meth:`Dialect.read`, so that
``analyze --stream`` (:mod:`vibtool.readers.tabular.csv_stream`) reads any chunk of
rows exactly as the whole file is read.
"""

from __future__ import annotations

import csv
import io
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ...errors import InputError, quote
from .csv_cells import exact_integers, tidy
from .decoding import check_cells
from .delimited import find_delimiter, is_blank, sample_lines
from .dialects import preamble_rate, split_preamble

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["MAX_COLUMNS", "Dialect", "read_dialect", "split_fields"]

#: The most columns a delimited log may have: each costs the table parser a fixed
#: time, so a line of a million fields would keep it busy for an hour.
MAX_COLUMNS = 10_000


def _csv_options(delimiter: str | None) -> dict[str, Any]:
    return {
        "sep": r"\s+" if delimiter is None else delimiter,
        "skipinitialspace": True,
        "header": None,
        "index_col": False,
    }


def split_fields(line: str, delimiter: str | None) -> list[str]:
    """The fields of one line, tokenised exactly as :meth:`Dialect.read` does.

    Without quotes that is a plain split (spaces after a delimiter are dropped
    by the parser and by the names alike); with quotes the parser itself
    tokenises.

    Parameters
    ----------
    line : str
        One line, perhaps with its line end.
    delimiter : str or None
        None for runs of whitespace.

    Returns
    -------
    list of str
    """
    if '"' not in line:
        line = line.rstrip("\r\n")
        return line.split() if delimiter is None else line.split(delimiter)
    import pandas as pd

    try:
        row = pd.read_csv(
            io.StringIO(line),
            dtype=str,
            keep_default_na=False,
            na_filter=False,
            **_csv_options(delimiter),
        )
    except (pd.errors.ParserError, ValueError):
        # A quote that is never closed: the plain split, and the rows say the rest.
        line = line.rstrip("\r\n")
        return line.split() if delimiter is None else line.split(delimiter)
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
    # A set, and the last number given to each name: thousands of names stay linear.
    taken: set[str] = set()
    last: dict[str, int] = {}
    for k, field in enumerate(fields):
        base = field.strip() or f"Unnamed: {k}"
        name, n = base, last.get(base, 0)
        while name in taken:
            n += 1
            name = f"{base}.{n}"
        last[base] = n
        names.append(name)
        taken.add(name)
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
        (see :func:`~vibtool.readers.tabular.dialects.split_preamble`); empty if none.
    """

    delimiter: str | None
    names: tuple[str, ...]
    headerless: bool
    preamble: str = ""

    @property
    def sample_rate(self) -> float | None:
        """The sample rate (Hz) the :attr:`preamble` states (``Freq 1000``), if any."""
        return preamble_rate(self.preamble)

    @property
    def decimal_comma(self) -> bool:
        """Whether ``0,25`` can be a number: in files not separated by commas."""
        return self.delimiter != ","

    def check_width(self, source: str) -> None:
        """Refuse a header of more than :data:`MAX_COLUMNS` fields.

        Raises
        ------
        InputError
        """
        if len(self.names) > MAX_COLUMNS:
            raise InputError(
                f"{source}: the header has {len(self.names)} fields, more than the "
                f"{MAX_COLUMNS} columns vibtool reads; keep the columns you need (the time "
                f"and the signal) in a copy of the log"
            )

    def split(self, line: str) -> list[str]:
        """The fields of one line, as :meth:`read` tokenises it."""
        return split_fields(line, self.delimiter)

    def count(self, line: str) -> int:
        """The number of fields of one line (for messages and the first-line check)."""
        line = line.rstrip("\r\n")
        if '"' in line:
            try:
                return len(next(csv.reader([line], **self._csv_module()), []))
            except csv.Error:
                pass  # (a line break or NUL inside the line) count the plain fields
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

    def _csv_module(self) -> dict[str, Any]:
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
            If a row has more fields than the header, a quoted cell runs over
            a line break, a cell is longer than
            :data:`~vibtool.readers.tabular.decoding.MAX_CELL_BYTES` (the message
            gives the row), or the text cannot be tokenised.
        """
        import pandas as pd

        check_cells(text, self.delimiter, source=source, first_row=first_row)
        options = {**_csv_options(self.delimiter), "names": list(self.names)}
        if all(is_blank(line) for line in io.StringIO(text)):
            # (no rows: the parser takes seconds over a header of thousands of names)
            empty = pd.DataFrame(columns=list(self.names), dtype=object)
            return tidy(
                empty, decimal_comma=self.decimal_comma, columns=columns, drop_empty=drop_empty
            )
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
                raise InputError(
                    f"{source} is not consistently delimited text: {_said(exc)}"
                ) from exc
        if '"' in text and _has_line_breaks(frame):
            raise self._bad_rows(text, source, first_row)
        frame = tidy(
            frame, decimal_comma=self.decimal_comma, columns=columns, drop_empty=drop_empty
        )
        return exact_integers(frame, text, options)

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
        return InputError(f"{source} is not consistently delimited text: {_said(exc)}")


def _said(exc: Exception | None) -> str:
    """What the parser said, cut to fit a line (its messages can quote the input)."""
    text = str(exc)
    return text if len(text) <= 200 else quote(text, 200)


def _has_line_breaks(frame: pd.DataFrame) -> bool:
    """Whether a text cell holds a line break: a stray quote swallowed the lines after it.

    Such cells are refused: a stream cuts its input at line ends, so it could
    not read them alike.
    """
    import pandas as pd

    types = pd.api.types
    text = [
        n
        for n, dtype in frame.dtypes.items()
        if not (types.is_numeric_dtype(dtype) or types.is_bool_dtype(dtype))
    ]
    if not text:
        return False
    # All text columns as one series: a wide log costs what a narrow one does.
    cells = pd.Series(frame[text].to_numpy(dtype=object).ravel(), dtype=object)
    return bool(cells.astype("string").str.contains("\n", regex=False).fillna(False).any())


def read_dialect(header: str, after: Sequence[str] = ()) -> Dialect:
    """The dialect of a log whose header line is ``header``.

    Names are the header's fields, stripped, blanks called ``Unnamed: k`` and
    repeats numbered ``a.1``; a first line of numbers only is data, and its
    columns are called ``column_1``, ``column_2``, ...

    Parameters
    ----------
    header : str
        The header line (a byte-order mark and the line end are dropped).
    after : sequence of str
        The lines after the header; only the first
        :data:`~vibtool.readers.tabular.delimited.SNIFF_LINES` non-blank ones are used,
        and only when the header holds several candidate delimiters (see
        :func:`~vibtool.readers.tabular.delimited.detect_delimiter`).

    Returns
    -------
    Dialect
    """
    header = header.lstrip("\ufeff").rstrip("\r\n")
    delimiter = find_delimiter(header, sample_lines(after))
    fields = split_fields(header, delimiter)
    headerless = all(_is_number(f, decimal_comma=delimiter != ",") for f in fields)
    if headerless:
        return Dialect(delimiter, tuple(f"column_{k + 1}" for k in range(len(fields))), True)
    preamble, first = split_preamble(fields[0])
    return Dialect(delimiter, _names([first, *fields[1:]]), False, preamble)
