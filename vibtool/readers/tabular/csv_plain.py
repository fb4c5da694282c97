"""A small delimited log read whole without pandas, when its cells are plain numbers.

Importing pandas takes a process a third of a second, more than reading and
observing a log of thousands of rows. So :class:`~vibtool.readers.tabular.csv.CsvReader`
first offers a log of at most :data:`PLAIN_BYTES` to :func:`plain_signal`,
which reads the rows as ``analyze --stream`` reads a block of plain numbers
(:mod:`~vibtool.readers.tabular.csv_numbers`: ``numpy.loadtxt``, which reads a
cell as the table parser does) and builds the :class:`~vibtool.series.request.Signal`
with the same :class:`~vibtool.series.builder.SampleBuilder` checks, so it
gives the same times, values, notes, warnings and errors as the table.

It answers None, and the table reads the log, whenever the table might decide
otherwise or say something else first:

* a header with quotes (the table parser tokenises it) or a column without a
  name (``Unnamed: k``, which the table may drop);
* a column the request names that the header does not have, or no obvious
  signal column (the table's error lists the columns in its own words);
* a used cell that is not a plain finite number (blank, ``nan``, text, a date,
  a quoted cell that runs on), a row without the header's number of fields,
  a blank line between rows, a lone carriage return, a cell that is too long;
* times whose unit needs the whole column (whole numbers with ``auto``: seconds
  or nanoseconds), or times in ms, us or ns of 2**53 and more (exact only as
  text) or out of the range of dates.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...series.cells import EPOCH_RANGE_S, EXACT_FLOAT_INTS
from ...series.columns import header_columns
from ...series.request import Signal, SignalRequest
from ...series.whole import signal_from_plain
from .csv_cells import UNNAMED
from .csv_dialect import Dialect
from .csv_numbers import decided_numbers
from .delimited import is_blank
from .dialects import LOG_NAMING

__all__ = ["PLAIN_BYTES", "plain_signal"]

#: The largest log (bytes) read as plain numbers before the table is tried:
#: about 200,000 rows of a few columns, as many samples as the observer runs
#: interpreted (:data:`vibtool.observer.engine.PYTHON_SAMPLES`). A larger log
#: pays for pandas and numba anyway, and a late surprise (a blank cell in the
#: last row) then costs a second read.
PLAIN_BYTES = 8 << 20

# Seconds per unit, as the table converts them.
_DIVISORS = {"ms": 1e3, "us": 1e6, "ns": 1e9}


def plain_signal(
    dialect: Dialect, data: str, request: SignalRequest, *, source: str
) -> Signal | None:
    """The signal the table of ``data`` would give, read as plain numbers; None if unsure.

    Parameters
    ----------
    dialect : Dialect
        The log's dialect (from its header).
    data : str
        The data lines after the header (the whole text if the log has none).
    request : SignalRequest
        The request, after the header's preamble
        (:func:`~vibtool.readers.tabular.dialects.preamble_request`).
    source : str
        Name for messages.

    Returns
    -------
    Signal or None
        What :func:`~vibtool.series.whole.signal_from_frame` gives for the table
        of ``data`` (raising what it raises), or None when the table must decide
        (see the module).

    Raises
    ------
    DataError
        As the table would: times that do not increase, too few samples, an
        absurd time scale.
    """
    names = list(dialect.names)
    if request.ros2_csv is not None or any(UNNAMED.match(n) for n in names):
        return None
    try:
        signal, time = header_columns(names, request, source=source, naming=LOG_NAMING)
    except InputError:
        return None  # the table says what is wrong, in its order
    lines = data.splitlines(keepends=True)
    while lines and is_blank(lines[-1]):
        lines.pop()  # blank lines after the last row are no rows
    start = 0
    while start < len(lines) and is_blank(lines[start]):
        start += 1  # nor before the first
    if start == len(lines):
        return None  # no rows: the table says so
    block = "".join(lines[start:])
    if not block.endswith("\n"):
        block += "\n"
    decided, numbers = decided_numbers(block.encode(), dialect, request, signal, time)
    if not decided or numbers is None:
        return None
    times, values = numbers
    try:
        if times is not None and not _exact_times(times, request, time):
            return None
        return signal_from_plain(names, times, values, request, source=source, naming=LOG_NAMING)
    except ValueError:
        return None  # (whole-number times: the table decides their unit)


def _exact_times(times: np.ndarray, request: SignalRequest, time: str | None) -> bool:
    """Whether times in a unit other than seconds convert as the table converts them."""
    unit = request.time_unit
    if unit == "auto" and time is not None:
        unit = LOG_NAMING.unit_from_name(time) or "s"
    if unit not in _DIVISORS:
        return True
    top = float(np.max(np.abs(times))) if times.size else 0.0
    return top < EXACT_FLOAT_INTS and top / _DIVISORS[unit] <= EPOCH_RANGE_S
