"""A header preamble (``Freq 1000 --> Features: time; ...``): the sample rate it states."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

from ...errors import quote
from ...series.columns import LOG_NAMING, header_columns, name_of
from ...series.request import SignalRequest

# "Freq 1000", "rate: 500 Hz", "fs=1kHz" in a header preamble.
_RATE = re.compile(r"(?i)\b(?:freq(?:uency)?|rate|fs)\b\s*[:=]?\s*(\d+(?:\.\d+)?)\s*(k)?(?:hz)?")
# Sample indices at these rates (Hz) are times in these units.
_INDEX_UNITS = {1.0: "s", 1e3: "ms", 1e6: "us", 1e9: "ns"}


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
    _, time_name = header_columns(list(names), request, source=source)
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
