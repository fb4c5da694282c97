"""What one cell of a log holds, and how messages speak of cells and rows.

Also :data:`EXACT_FLOAT_INTS`, the size from which integers (epoch
nanoseconds) are no longer all exact in float64, which every reader that keeps
such integers exact compares with.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["EXACT_FLOAT_INTS", "count_rows", "describe", "no_negative_zero", "present"]

#: Integers from this size on are not all exact in float64.
EXACT_FLOAT_INTS = 2.0**53


def describe(raw: Any) -> str:
    """Say what a bad cell held, in words a user recognises from the file.

    Parameters
    ----------
    raw : object
        The cell as the table holds it (text, a number, None or NaN).

    Returns
    -------
    str
        E.g. ``the text 'abc'``, ``an empty cell`` or ``the value 1e+300``.
    """
    if isinstance(raw, str):
        return f"the text {raw.strip()!r}" if raw.strip() else "an empty cell"
    if isinstance(raw, np.generic):
        raw = raw.item()
    if isinstance(raw, int | float) and not isinstance(raw, bool) and not math.isnan(raw):
        return f"the value {raw!r}"
    return "a missing value (empty cell or NaN)"


def present(column: pd.Series) -> np.ndarray:
    """Mask of cells that hold something (not NaN/None, not blank text).

    Parameters
    ----------
    column : pandas.Series
        One column of a log.

    Returns
    -------
    ndarray of bool
    """
    import pandas as pd

    held = column.notna().to_numpy(dtype=bool)
    if pd.api.types.is_numeric_dtype(column):
        return held
    text = column.astype("string").str.strip()
    return held & (text != "").fillna(False).to_numpy(dtype=bool)


def no_negative_zero(values: np.ndarray) -> np.ndarray:
    """``values`` with -0.0 made 0.0.

    A cell ``-0`` is -0.0 in a column of floats but 0 in a column of integers,
    so only this makes a cell's value independent of its column.

    Parameters
    ----------
    values : ndarray
        float64 values.

    Returns
    -------
    ndarray
    """
    return values + 0.0


def count_rows(count: int) -> str:
    """``"1 row"`` or ``"n rows"``, for messages.

    Parameters
    ----------
    count : int

    Returns
    -------
    str
    """
    return f"{count} row" if count == 1 else f"{count} rows"
