"""What one cell of a log holds, and how messages speak of cells and rows.

Also :data:`EXACT_FLOAT_INTS`, the size from which integers (epoch
nanoseconds) are no longer all exact in float64, which every reader that keeps
such integers exact compares with, and :data:`EPOCH_RANGE_S`, how far from 1970
an absolute time may be. Cells and names are quoted cut to fit a terminal
(:func:`~vibtool.errors.quote`, :func:`name_of`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import quote

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "EPOCH_FROM_S",
    "EPOCH_RANGE_S",
    "EPOCH_UNTIL_S",
    "EXACT_FLOAT_INTS",
    "NAME_LIMIT",
    "RANGE_NOTE",
    "count_rows",
    "describe",
    "name_of",
    "no_negative_zero",
    "present",
]

#: Integers from this size on are not all exact in float64.
EXACT_FLOAT_INTS = 2.0**53
#: The farthest an absolute time (a date, a stamp in ms, us or ns) may be from
#: 1970-01-01 UTC, in s: what int64 nanoseconds hold (1677-09-21 to 2262-04-11).
EPOCH_RANGE_S = 2**63 / 1e9
#: A first time at or after this many seconds since 1970 (2001-09-09T01:46:40Z) ...
EPOCH_FROM_S = 1e9
#: ... and before this one (2100-01-01T00:00:00Z) is a time stamp since 1970.
EPOCH_UNTIL_S = 4102444800.0
#: Why an absolute time outside :data:`EPOCH_RANGE_S` is refused, for messages.
RANGE_NOTE = "outside 1677-2262, the times int64 nanoseconds since 1970 hold"
#: Characters of a column name a message quotes before cutting it (names run longer
#: than cells: ``/panda/franka_state_controller/franka_states/O_F_ext_hat_K/0``).
NAME_LIMIT = 120


def name_of(name: object) -> str:
    """A column name as messages quote it: its ``repr``, cut past :data:`NAME_LIMIT` characters.

    Parameters
    ----------
    name : object
        A column name (a header field, so outside input).

    Returns
    -------
    str
    """
    return quote(name, NAME_LIMIT)


def describe(raw: Any) -> str:
    """Say what a bad cell held, in words a user recognises from the file.

    Parameters
    ----------
    raw : object
        The cell as the table holds it (text, a number, None or NaN).

    Returns
    -------
    str
        E.g. ``the text 'abc'``, ``an empty cell`` or ``the value 1e+300``;
        long text is cut (see :func:`~vibtool.errors.quote`).
    """
    if isinstance(raw, str):
        return f"the text {quote(raw.strip())}" if raw.strip() else "an empty cell"
    if isinstance(raw, np.generic):
        raw = raw.item()
    if isinstance(raw, int) and not isinstance(raw, bool) and abs(raw) >= 10**30:
        # (str() of an int past 4300 digits raises)
        return f"an integer of about {int(raw.bit_length() * 0.30103) + 1} digits"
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
