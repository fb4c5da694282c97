"""The cells of delimited text as numbers: decimal commas, integer dtypes, exact big integers.

Each cell is read on its own, so that any chunking of the rows (``analyze
--stream``) gives the same cells as the whole file.
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ...series.cells import EXACT_FLOAT_INTS

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["UNNAMED", "exact_integers", "tidy"]

#: The name pandas (and :func:`~vibtool.readers.tabular.csv_dialect.read_dialect`) gives a
#: column whose header field is blank: ``Unnamed: k``.
UNNAMED = re.compile(r"^Unnamed: \d+$")


def tidy(
    frame: pd.DataFrame,
    *,
    decimal_comma: bool,
    columns: Sequence[str] | None = None,
    drop_empty: bool = True,
) -> pd.DataFrame:
    """Make numeric text numeric, drop empty unnamed columns.

    Parameters
    ----------
    frame : pandas.DataFrame
        Rows as the CSV parser read them.
    decimal_comma : bool
        Whether a cell such as ``0,25`` can be a number.
    columns : sequence of str, optional
        Only these columns are made numeric; all by default.
    drop_empty : bool
        Drop unnamed columns that hold nothing (a delimiter at the end of every line).

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    if drop_empty:
        # A delimiter at the end of every line makes an unnamed, empty last column.
        empty = [c for c in frame.columns if UNNAMED.match(str(c)) and frame[c].isna().all()]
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

    text = column.astype("string").str.strip().replace({"": pd.NA})
    held = text.notna()
    numbers = pd.to_numeric(text, errors="coerce")
    if decimal_comma:
        comma = text.str.replace(",", ".", n=1, regex=False)
        fixed = numbers.isna() & held & pd.to_numeric(comma, errors="coerce").notna()
        if fixed.any():
            text = text.mask(fixed, comma)
            numbers = pd.to_numeric(text, errors="coerce")
    if numbers.notna().sum() == held.sum():
        return _plain_numbers(numbers)
    return text.astype(object).where(held, None)


def _plain_numbers(numbers: pd.Series) -> pd.Series:
    """NumPy dtypes rather than nullable ones: int64 without gaps, else float64.

    Integers with gaps stay nullable Int64 when some are too big for float64
    (epoch nanoseconds), so that no digit is lost.
    """
    import pandas as pd

    if pd.api.types.is_integer_dtype(numbers):
        if not numbers.isna().any():
            return numbers.astype("int64")
        if (numbers.abs() >= EXACT_FLOAT_INTS).any():
            return numbers.astype("Int64")
    return numbers.astype("float64")


def exact_integers(frame: pd.DataFrame, text: str, options: dict[str, Any]) -> pd.DataFrame:
    """Re-read float columns of big integers with gaps as exact integers.

    The CSV parser makes an integer column with an empty cell float64, which
    rounds integers of 2**53 and more (epoch nanoseconds); read alone, the
    same cells would be exact. Such columns are read again as text.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table parsed from ``text``.
    text : str
        The data lines it was parsed from.
    options : dict
        The ``pandas.read_csv`` options it was parsed with.

    Returns
    -------
    pandas.DataFrame
        ``frame``, such columns as nullable Int64.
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
            and (np.abs(finite) >= EXACT_FLOAT_INTS).any()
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
