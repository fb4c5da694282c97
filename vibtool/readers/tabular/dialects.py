"""The naming habits of the robot logs vibtool reads: ROS CSV dialects, units, preambles."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

from ...errors import quote
from ...series.columns import ColumnNaming, header_columns, name_of
from ...series.request import SignalRequest

#: Column names taken as the time column when none is named (any case), also
#: with a unit at the end (``time_ms``, ``time [s]``, ``t (us)``, ``stamp_ns``).
TIME_COLUMN_NAMES = ("time", "t", "timestamp", "stamp", "__time", "%time", "time_s", "seconds")
#: The time column of a PlotJuggler CSV export: a row per sample of any topic.
PLOTJUGGLER_TIME = "__time"

# "time_ms", "t [us]", "stamp(ns)": a unit written in the name beats guessing.
_UNIT_IN_NAME = re.compile(r"(?:^|[^a-z0-9])(s|ms|us|µs|ns)[\])]?$")
# rostopic echo -p names fields "field.position0" for position[0].
_FIELD_PREFIX = "field."
_INDEX = re.compile(r"\[(\d+)\]")
# "objectLeftFx (N)", "speed [m/s]": a unit in brackets at the end of a column name.
_UNIT_SUFFIX = re.compile(r"\s*[(\[][^()\[\]]*[)\]]\s*$")
# "Freq 1000", "rate: 500 Hz", "fs=1kHz" in a header preamble.
_RATE = re.compile(r"(?i)\b(?:freq(?:uency)?|rate|fs)\b\s*[:=]?\s*(\d+(?:\.\d+)?)\s*(k)?(?:hz)?")
# Sample indices at these rates (Hz) are times in these units.
_INDEX_UNITS = {1.0: "s", 1e3: "ms", 1e6: "us", 1e9: "ns"}


def _canonical(name: str) -> str:
    """``name`` in lower case, ``[k]`` written ``k``, without rostopic's ``field.`` prefix."""
    key = _INDEX.sub(r"\1", str(name).strip().lower())
    return key.removeprefix(_FIELD_PREFIX)


class LogNaming(ColumnNaming):
    """The naming of robot logs: ROS CSV dialects and units in names (see the module)."""

    time_names = TIME_COLUMN_NAMES
    header_stamp_example = "field.header.stamp"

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


#: The naming every table reader reads its logs with.
LOG_NAMING = LogNaming()


def split_preamble(field: str) -> tuple[str, str]:
    """``(preamble, name)`` of a first header field such as ``Freq 1000 --> Features: time``."""
    before, colon, after = field.rpartition(":")
    if colon and before.strip() and LOG_NAMING.is_time_name(after):
        return before.strip(), after.strip()
    return "", field


def preamble_rate(preamble: str) -> float | None:
    """The sample rate (Hz) a header preamble states (``Freq 1000``, ``fs=1kHz``), if any."""
    match = _RATE.search(preamble)
    if match is None:
        return None
    return float(match.group(1)) * (1000.0 if match.group(2) else 1.0)


def preamble_request(
    names: Sequence[str], preamble: str, request: SignalRequest, *, source: str
) -> tuple[SignalRequest, list[str]]:
    """``request`` with the time unit a header preamble implies, and the note saying so."""
    rate = preamble_rate(preamble)
    if rate is None or request.time_unit != "auto" or request.rate is not None:
        return request, []
    _, time_name = header_columns(list(names), request, source=source, naming=LOG_NAMING)
    if time_name != names[0]:
        return request, []
    said = f"the header says {quote(preamble)}, a sample rate of {rate:g} Hz"
    unit = _INDEX_UNITS.get(rate)
    if unit is None:
        # A note, not an error: notes are printed as they are, so the flag is spelled out.
        return request, [
            f"{said}, but time column {name_of(time_name)} was read as it stands; pass --rate "
            f"{rate:g} if it counts samples"
        ]
    note = f"time column {name_of(time_name)} read as sample indices in {unit} ({said})"
    return replace(request, time_unit=unit), [note]
