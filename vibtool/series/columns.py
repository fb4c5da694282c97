"""Which columns of a log are the time and the signal, and how messages speak of cells and columns.

A column is named by its exact name, its name in any case, its 1-based
position, or a looser spelling the log's :class:`ColumnNaming` accepts; without
a name the time column is found by name and the signal is the one numeric
column left. Errors list the columns there are.
"""

from __future__ import annotations

import difflib
import math
import re
import unicodedata
from collections.abc import Collection, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, arg, quote
from .request import SignalRequest

if TYPE_CHECKING:
    import pandas as pd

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
_MAX_LISTED = 20
# Characters of names a list shows, so that the message fits a terminal line.
_LIST_WIDTH = 100


#: Column names taken as the time column when none is named (any case), also
#: with a unit at the end (``time_ms``, ``time [s]``, ``t (us)``, ``stamp_ns``).
TIME_COLUMN_NAMES = ("time", "t", "timestamp", "stamp", "__time", "%time", "time_s", "seconds")
#: The time column of a PlotJuggler CSV export: a row per sample of any topic.
PLOTJUGGLER_TIME = "__time"
# "time_ms", "t [us]", "stamp(ns)": a unit written in the name beats guessing.
_UNIT_IN_NAME = re.compile(r"(?:^|[^a-z0-9])(s|ms|us|µs|ns)[\])]?$")
_INDEX = re.compile(r"\[(\d+)\]")
# "objectLeftFx (N)", "speed [m/s]": a unit in brackets at the end of a column name.
_UNIT_SUFFIX = re.compile(r"\s*[(\[][^()\[\]]*[)\]]\s*$")


def _canonical(name: str) -> str:
    """``name`` in lower case, ``[k]`` written ``k``, without rostopic's ``field.`` prefix."""
    return _INDEX.sub(r"\1", str(name).strip().lower()).removeprefix("field.")


class ColumnNaming:
    """How robot logs name their columns: ROS CSV dialects (``rostopic echo -p``'s
    ``field.`` prefix and ``position0``), units in names, PlotJuggler's sparse rows.
    A family of logs with other habits subclasses it."""

    time_names = TIME_COLUMN_NAMES
    header_stamp_example = "field.header.stamp"  # for the message when none is found

    def is_time_name(self, name: str) -> bool:
        """Whether ``name`` is one of :data:`TIME_COLUMN_NAMES`, in any case, perhaps with a unit."""
        key = str(name).strip().lower()
        if key in self.time_names:
            return True
        match = _UNIT_IN_NAME.search(key)
        return match is not None and key[: match.start(1)].strip(" _-.[(") in self.time_names

    def unit_from_name(self, name: str) -> str | None:
        """The unit at the end of ``name`` (``time_ms``, ``t [us]``, ``stamp(ns)``), if any."""
        match = _UNIT_IN_NAME.search(name.strip().lower())
        if match is None:
            return None
        return "us" if match.group(1) == "µs" else match.group(1)

    def aliases(self, names: Sequence[str], key: str) -> list[str]:
        """Columns ``key`` names once the optional parts of a name are left out."""
        want = _canonical(key)
        same = [n for n in names if _canonical(n) == want]
        if same:
            return same
        return [n for n in names if _UNIT_SUFFIX.sub("", _canonical(n)) == want]

    def header_stamps(self, names: Sequence[str]) -> list[str]:
        """The header stamp columns: ``field.header.stamp`` of ``rostopic echo -p``, or alike."""
        return self.aliases(names, "header.stamp")

    def sparse_rows(self, time_name: str | None) -> str | None:
        """Under PlotJuggler's ``__time``, why an empty signal cell is no sample."""
        if time_name != PLOTJUGGLER_TIME:
            return None
        return (
            f"in a PlotJuggler export (time column {PLOTJUGGLER_TIME!r}) each row is a sample "
            f"of some topic, and an empty cell means this one had none then"
        )


#: The naming every reader and :mod:`vibtool.series` function reads logs with.
LOG_NAMING = ColumnNaming()


def name_of(name: object) -> str:
    """A column name as messages quote it: its ``repr``, cut past :data:`NAME_LIMIT` characters."""
    return quote(name, NAME_LIMIT)


def describe(raw: Any) -> str:
    """What a bad cell held, in words a user recognises from the file (``the text 'abc'``)."""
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
    """Mask of cells that hold something (not NaN/None, not blank text)."""
    import pandas as pd

    held = column.notna().to_numpy(dtype=bool)
    if pd.api.types.is_numeric_dtype(column):
        return held
    text = column.astype("string").str.strip()
    return held & (text != "").fillna(False).to_numpy(dtype=bool)


def count_rows(count: int) -> str:
    return f"{count} row" if count == 1 else f"{count} rows"


def list_columns(names: Sequence[str]) -> str:
    """Column names as messages list them: quoted, at most 20 (100 characters), then how many more."""
    shown: list[str] = []
    width = 0
    for name in names[:_MAX_LISTED]:
        quoted = name_of(name)
        if shown and width + len(quoted) > _LIST_WIDTH:
            break
        shown.append(quoted)
        width += len(quoted) + 2
    more = len(names) - len(shown)
    return ", ".join(shown) + (f", … ({more} more)" if more > 0 else "")


def unique_names(columns: Iterable[object]) -> list[str]:
    """Column names as strings, repeats numbered ``a.1``, ``a.2`` as pandas does for CSV."""
    names: list[str] = []
    # A set, and the last number given to each name: thousands of columns stay linear.
    taken: set[str] = set()
    last: dict[str, int] = {}
    for column in columns:
        base = str(column)
        name, k = base, last.get(base, 0)
        while name in taken:
            k += 1
            name = f"{column}.{k}"
        last[base] = k
        names.append(name)
        taken.add(name)
    return names


def _visible(name: str) -> str:
    """``name`` without the format characters no one can see or type (U+FEFF, U+200B)."""
    return "".join(c for c in name if unicodedata.category(c) != "Cf").strip()


def _resolve_column(
    names: list[str], key: str, *, role: str, source: str, naming: ColumnNaming
) -> str:
    """Find ``key`` by exact name, in any case, as a 1-based position, then as an alias."""
    key = str(key).strip()
    if key in names:
        return key
    folded = [n for n in names if n.lower() == key.lower()]
    if not folded:  # a name with an invisible character in it (a BOM mid-header, U+200B)
        folded = [n for n in names if _visible(n).lower() == key.lower()]
    if len(folded) == 1:
        return folded[0]
    if len(folded) > 1:
        raise InputError(
            f"{source}: {role} column {name_of(key)} matches several columns when case is ignored: "
            f"{list_columns(folded)}; give the exact name"
        )
    if key.isdigit():
        # a position has as many digits as the count of columns at most: no int() of a
        # 5000-digit string (Python refuses those), and a short message
        position = int(key) if len(key) <= len(str(len(names))) else None
        if position is not None and 1 <= position <= len(names):
            return names[position - 1]
        raise InputError(
            f"{source}: {role} column position {key if position else quote(key, 20)} is out "
            f"of range; positions "
            f"start at 1 and the file has {len(names)} columns: {list_columns(names)}"
        )
    aliases = naming.aliases(names, key)
    if len(aliases) == 1:
        return aliases[0]
    if aliases:
        raise InputError(
            f"{source}: {role} column {name_of(key)} could be any of {list_columns(aliases)}; "
            f"give the exact name"
        )
    close = difflib.get_close_matches(key, names, n=3)
    hint = f" (did you mean {' or '.join(name_of(c) for c in close)}?)" if close else ""
    raise InputError(
        f"{source} has no {role} column {name_of(key)}{hint}; its columns are: "
        f"{list_columns(names)}. Pass a column name or a 1-based position"
    )


def find_time_column(names: Sequence[str], naming: ColumnNaming = LOG_NAMING) -> str | None:
    """The first column named exactly like a time column, else the first time name with a unit."""
    wanted = set(naming.time_names)
    exact = next((n for n in names if n.strip().lower() in wanted), None)
    return exact if exact is not None else next((n for n in names if naming.is_time_name(n)), None)


def number_columns(frame: pd.DataFrame) -> set[str]:
    """The columns of ``frame`` that hold numbers, or text whose cells are mostly numbers."""
    import pandas as pd

    types = pd.api.types
    found: set[str] = set()
    text: list[str] = []
    for name, dtype in frame.dtypes.items():
        if types.is_bool_dtype(dtype) or types.is_datetime64_any_dtype(dtype):
            continue
        if types.is_numeric_dtype(dtype):
            found.add(str(name))
        elif not types.is_timedelta64_dtype(dtype):
            text.append(str(name))
    if text and len(frame):
        # The cells of all text columns as one series: a wide log costs what a narrow one does.
        cells = pd.Series(frame[text].to_numpy(dtype=object).ravel(order="F"), dtype=object)
        words = cells.astype("string").str.strip().replace({"": pd.NA})
        held = words.notna().to_numpy(dtype=bool).reshape(len(text), len(frame)).sum(axis=1)
        numbers = pd.to_numeric(words, errors="coerce").notna().to_numpy(dtype=bool)
        count = numbers.reshape(len(text), len(frame)).sum(axis=1)
        found.update(n for n, c, h in zip(text, count, held, strict=True) if c * 2 > h)
    return found


def _pick_signal(
    names: list[str],
    numeric: Collection[str] | None,
    exclude: Collection[str | None],
    source: str,
) -> str:
    """The only numeric column that is not the time, or an error listing the choices."""
    kind = "numeric " if numeric is not None else ""
    choices = [n for n in names if n not in exclude and (numeric is None or n in numeric)]
    if len(choices) == 1:
        return choices[0]
    if not choices:
        raise InputError(
            f"{source} has no {kind}column to use as the signal; its columns are: "
            f"{list_columns(names)}. Pass {arg('signal', 'NAME')}"
        )
    raise InputError(
        f"{source} has {len(choices)} {kind}columns besides the time: {list_columns(choices)}; "
        f"choose one with {arg('signal', 'NAME')} (or a 1-based column position)"
    )


def _time_column(
    names: list[str], request: SignalRequest, source: str, naming: ColumnNaming
) -> str | None:
    if request.time is not None:
        return _resolve_column(names, request.time, role="time", source=source, naming=naming)
    if request.time_source == "header" and request.rate is None:
        found = naming.header_stamps(names)
        if len(found) != 1:
            raise InputError(
                f"{source}: {arg('time_source', 'header')} needs one header stamp column such as "
                f"{name_of(naming.header_stamp_example)}; its columns are: {list_columns(names)}. "
                f"Pass {arg('time', 'NAME')}"
            )
        return found[0]
    found_time = find_time_column(names, naming)
    if found_time is None and request.rate is None:
        raise InputError(
            f"{source} has no time column (looked for {', '.join(naming.time_names)}); "
            f"its columns: {list_columns(names)}. Pass {arg('time', 'NAME')}, or "
            f"{arg('rate', 'HZ')} if it was sampled at a fixed rate"
        )
    return found_time


def choose_columns(
    names: list[str],
    request: SignalRequest,
    *,
    numeric: Collection[str] | None = None,
    source: str,
    naming: ColumnNaming = LOG_NAMING,
) -> tuple[str, str | None]:
    """The signal and time columns ``request`` asks for among ``names``."""
    time_name = _time_column(names, request, source, naming)
    # Even when a rate replaces it, a time column is never offered as the signal.
    exclude = {time_name} if time_name is not None else set()
    if request.signal is None:
        signal_name = _pick_signal(names, numeric, exclude, source)
    else:
        signal_name = _resolve_column(
            names, request.signal, role="signal", source=source, naming=naming
        )
        if signal_name in exclude and request.rate is None:
            raise InputError(
                f"{source}: column {name_of(signal_name)} is the time column and cannot also be the "
                f"signal; pass {arg('time', 'NAME')} to use another time column, "
                f"or {arg('rate', 'HZ')}"
            )
    return signal_name, (None if request.rate is not None else time_name)


def header_columns(
    names: list[str],
    request: SignalRequest,
    *,
    source: str,
    naming: ColumnNaming = LOG_NAMING,
) -> tuple[str | None, str | None]:
    """:func:`choose_columns` for a stream that has read only its header."""
    time_name = _time_column(names, request, source, naming)
    if request.signal is None:
        if not [n for n in names if n != time_name]:
            _pick_signal(names, None, {time_name}, source)  # raises: no candidate
        return None, (None if request.rate is not None else time_name)
    return choose_columns(names, request, source=source, naming=naming)
