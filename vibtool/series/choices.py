"""The choice lists of a signal request, in a module that imports nothing heavy.

The command line builds its options from these at start-up, before numpy loads.
"""

from __future__ import annotations

__all__ = ["NAN_POLICIES", "TIME_SOURCES", "TIME_UNITS"]

#: Units of a time column: ``auto`` guesses (see :func:`~vibtool.series.timebase.parse_time_unit`).
TIME_UNITS = ("auto", "s", "ms", "us", "ns", "datetime")
#: What to do with missing or non-numeric values.
NAN_POLICIES = ("error", "drop", "interpolate")
#: Where message logs take a sample's time: ``header`` (``header.stamp``), ``log``
#: (when the recorder logged it), or ``auto`` (the header where there is one).
TIME_SOURCES = ("auto", "header", "log")
