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
    import numpy as np
    import pandas as pd

__all__ = ["UNNAMED", "exact_integers", "tidy"]

#: The largest int64; the parser reads larger integers as unsigned.
INT64_MAX = 2**63 - 1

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
    types = pd.api.types
    wanted = None if columns is None else set(columns)
    names = [
        n
        for n, dtype in frame.dtypes.items()
        if (wanted is None or n in wanted)
        and not (types.is_numeric_dtype(dtype) or types.is_bool_dtype(dtype))
    ]
    if not names:
        return frame
    parts = _tidy_text_columns(frame, [str(n) for n in names], decimal_comma=decimal_comma)
    # New tables of many columns each, not a column set at a time: thousands stay cheap.
    order = list(frame.columns)
    return pd.concat([frame.drop(columns=names), *parts], axis=1)[order]


def _tidy_text_columns(
    frame: pd.DataFrame, names: list[str], *, decimal_comma: bool
) -> list[pd.DataFrame]:
    """:func:`_numbers_if_possible` of each column ``names``, for all at once, as tables.

    A wide log (thousands of columns, or a header of thousands of fields and no
    rows) costs the table operations of a few columns, not of each: the cells of
    all columns are read as one series, and the columns that stay text, the
    float columns and the integer columns without gaps are each made one table.
    Only integer columns with gaps or past int64 are made column by column.
    """
    import numpy as np
    import pandas as pd

    rows, k = len(frame), len(names)
    block = frame[names].to_numpy(dtype=object)
    text, numbers = _text_and_numbers(
        pd.Series(block.ravel(order="F"), dtype=object), decimal_comma=decimal_comma
    )
    held = text.notna().to_numpy(dtype=bool).reshape(k, rows)
    count = held.sum(axis=1)
    numeric = numbers.notna().to_numpy(dtype=bool).reshape(k, rows).sum(axis=1) == count
    literal = text.str.fullmatch(r"[+-]?\d+").fillna(True).to_numpy(dtype=bool)
    integral = literal.reshape(k, rows).all(axis=1) & numeric & (count > 0)
    exact = _exact_ints(text, literal.reshape(k, rows) & held, integral)
    index = frame.index

    def table(pick: np.ndarray, cells: np.ndarray) -> pd.DataFrame:
        chosen = [n for n, p in zip(names, pick, strict=True) if p]
        return pd.DataFrame(cells[pick].T, index=index, columns=chosen, dtype=cells.dtype)

    words = np.array(text.astype(object).to_numpy(), dtype=object).reshape(k, rows)
    words[~held] = None
    floats = numeric & (count > 0) & ~integral
    values = numbers.to_numpy(dtype=np.float64, na_value=np.nan).reshape(k, rows)
    parts = [table(~numeric, words), table(floats, values)]
    whole = integral & (count == rows)
    if exact is not None:
        parts.append(table(whole, exact))
    singles: dict[str, pd.Series] = {}
    empty_column = None
    for j, name in enumerate(names):
        if numeric[j] and count[j] == 0:
            if empty_column is None:  # all alike: read one the slow way
                empty_column = _numbers_if_possible(frame[name], decimal_comma=decimal_comma)
            singles[name] = empty_column.copy()
        elif integral[j] and exact is not None and not whole[j]:
            singles[name] = _plain_ints(exact[j], held[j], index)
        elif integral[j] and exact is None:
            singles[name] = _numbers_if_possible(frame[name], decimal_comma=decimal_comma)
    if singles:
        parts.append(pd.DataFrame(singles, index=index))
    return parts


def _text_and_numbers(cells: pd.Series, *, decimal_comma: bool) -> tuple[pd.Series, pd.Series]:
    """Cells as stripped text (blank as missing, decimal commas made points where that
    makes a number) and as numbers."""
    import pandas as pd

    text = cells.astype("string").str.strip().replace({"": pd.NA})
    held = text.notna()
    numbers = pd.to_numeric(text, errors="coerce")
    if decimal_comma:
        comma = text.str.replace(",", ".", n=1, regex=False)
        fixed = numbers.isna() & held & pd.to_numeric(comma, errors="coerce").notna()
        if fixed.any():
            text = text.mask(fixed, comma)
            numbers = pd.to_numeric(text, errors="coerce")
    return text, numbers


def _exact_ints(text: pd.Series, literal: np.ndarray, integral: np.ndarray) -> np.ndarray | None:
    """The integer cells of the ``integral`` columns as exact int64 (0 elsewhere), or None
    if one does not fit int64."""
    import numpy as np
    import pandas as pd

    if not integral.any():
        return None
    pick = (literal & integral[:, None]).ravel()
    ints = pd.to_numeric(text[pick], errors="coerce")
    if not (pd.api.types.is_signed_integer_dtype(ints) and not ints.isna().any()):
        return None
    out = np.zeros(pick.size, dtype=np.int64)
    out[pick] = ints.to_numpy(dtype=np.int64)
    return out.reshape(literal.shape)


def _plain_ints(values: np.ndarray, held: np.ndarray, index: pd.Index) -> pd.Series:
    """A column of exact integers as :func:`_plain_numbers` makes it (gaps where not held)."""
    import numpy as np
    import pandas as pd

    if held.all():
        return pd.Series(values, index=index, dtype="int64")
    if (np.abs(values[held]) >= EXACT_FLOAT_INTS).any():
        return pd.Series(pd.array(values, dtype="Int64"), index=index).mask(~held)
    return pd.Series(np.where(held, values.astype(np.float64), np.nan), index=index)


def _numbers_if_possible(column: pd.Series, *, decimal_comma: bool) -> pd.Series:
    """Numbers if every cell with something in it is one, else stripped text.

    With ``decimal_comma`` a cell such as ``0,25`` that is not a number as it
    stands is read as ``0.25`` (also in a column that stays text), cell by cell.
    """
    text, numbers = _text_and_numbers(column, decimal_comma=decimal_comma)
    held = text.notna()
    if numbers.notna().sum() == held.sum():
        return _plain_numbers(numbers)
    return text.astype(object).where(held, None)


def _plain_numbers(numbers: pd.Series) -> pd.Series:
    """NumPy dtypes rather than nullable ones: int64 without gaps, else float64.

    Integers with gaps stay nullable Int64 when some are too big for float64
    (epoch nanoseconds), so that no digit is lost; integers past int64 stay
    unsigned (uint64, or UInt64 with gaps).
    """
    import pandas as pd

    if pd.api.types.is_integer_dtype(numbers):
        # Integers from 2**63 on (read as unsigned) stay unsigned: int64 would wrap them.
        unsigned = pd.api.types.is_unsigned_integer_dtype(numbers) and bool(
            (numbers > INT64_MAX).any()
        )
        if not numbers.isna().any():
            return numbers.astype("uint64" if unsigned else "int64")
        if unsigned:
            return numbers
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

    floats = [n for n, dtype in frame.dtypes.items() if dtype == np.float64]
    if not floats:
        return frame
    # All float columns at once (a wide log has thousands).
    values = frame[floats].to_numpy(dtype=np.float64)
    finite = np.isfinite(values)
    with np.errstate(invalid="ignore"):
        whole = np.asarray(np.where(finite, values == np.round(values), True).all(axis=0))
        big = np.asarray((finite & (np.abs(values) >= EXACT_FLOAT_INTS)).any(axis=0))
    gaps = np.asarray(np.isnan(values).any(axis=0))
    redo = [n for n, w, b, g in zip(floats, whole, big, gaps, strict=True) if w and b and g]
    if not redo:
        return frame
    try:
        again = pd.read_csv(io.StringIO(text), low_memory=False, dtype=str, usecols=redo, **options)
    except pd.errors.ParserError:
        # usecols holds rows shorter than the header to the count the first read let pass
        again = pd.read_csv(io.StringIO(text), low_memory=False, dtype=str, **options)[redo]
    for name in redo:
        numbers = pd.to_numeric(again[name].astype("string").str.strip(), errors="coerce")
        if pd.api.types.is_unsigned_integer_dtype(numbers) and (numbers > INT64_MAX).any():
            frame[name] = numbers  # UInt64: Int64 would not hold them
        elif pd.api.types.is_integer_dtype(numbers):
            frame[name] = numbers.astype("Int64")
    return frame
