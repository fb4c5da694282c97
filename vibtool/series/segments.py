"""Labelled stretches of a log: ``T0:T1`` in the log's own times, for ``analyze``, ``tune --from``
and ``compare`` alike.

``T0`` and ``T1`` are times as the summary and timeline print them (the time
model of :mod:`.clock`), so a span copied from one command is a segment of
another; code that measures from the first sample gets them so from :func:`on_log`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, arg, number, quote

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_SEGMENT = re.compile(rf"^\s*({_NUMBER})\s*:\s*({_NUMBER})\s*$")


@dataclass(frozen=True)
class Segment:
    """A stretch of the log.

    Attributes
    ----------
    start, end : float
        Seconds, ``start < end``: log times as :func:`parse_segment` gives them,
        from the first sample once :func:`on_log` placed them on a log.
    kind : str
        ``calm`` or ``vibrating``: the argument that gave it.
    text : str
        ``T0:T1`` as the user wrote it (in log times); empty: made from the numbers.
    origin : str
        Where errors say it came from (a labels table's row); empty: its option.
    """

    start: float
    end: float
    kind: str
    text: str = field(default="", compare=False)
    origin: str = field(default="", compare=False, repr=False)

    @property
    def said(self) -> str:
        """The segment as an error names it: its option, or its labels table's row."""
        return self.origin or f"{arg(self.kind)} {self.label}"

    @property
    def label(self) -> str:
        """``T0:T1`` as the user would write it, in the log's times."""
        return self.text or f"{self.start:g}:{self.end:g}"

    @property
    def duration(self) -> float:
        """Length in seconds."""
        return self.end - self.start


def parse_segment(text: str, kind: str) -> Segment:
    """``T0:T1`` (seconds, the log's times, ``T0 < T1``) as a ``calm`` or ``vibrating`` segment."""
    match = _SEGMENT.match(text)
    name = arg(kind)
    if match is None:
        raise InputError(
            f"{name} {quote(text)} is not T0:T1 (two numbers of seconds, the log's "
            f"times as its summary and timeline give them, e.g. 2.5:8)"
        )
    start, end = float(match.group(1)), float(match.group(2))
    if not (math.isfinite(start) and math.isfinite(end)):
        raise InputError(f"{name} {quote(text)}: times must be finite")
    if start >= end:
        raise InputError(f"{name} {quote(text)}: T0 must be before T1")
    return Segment(start, end, kind, re.sub(r"\s+", "", text))


def on_log(
    segments: Sequence[Segment], time: np.ndarray, sample_period: float = 0.0
) -> tuple[Segment, ...]:
    """Check segments against a log's times (as its timeline gives them); return them in seconds
    from its first sample, labels kept."""
    first, last = float(time[0]), float(time[-1])
    # a log of N samples is spoken of as N T_s long; a segment that starts before the first
    # sample but ends after it starts with the log
    slack = sample_period * (1 + 1e-9) + 1e-9 * max(abs(first), abs(last))
    runs = f"runs from {number(first, 10)} s to {number(last, 10)} s"
    for seg in segments:
        if seg.end <= first:
            raise InputError(f"{seg.said} is before the log, which {runs}")
        if seg.end > last + slack:
            raise InputError(f"{seg.said} ends after the log, which {runs}")
    ordered = sorted(segments, key=lambda s: s.start)
    for a, b in zip(ordered, ordered[1:]):
        if b.start < a.end:
            raise InputError(f"{a.said} and {b.said} overlap; segments must not share any time")
    return tuple(
        Segment(max(s.start - first, 0.0), s.end - first, s.kind, s.label, s.origin)
        for s in segments
    )


#: The columns of a labels table, and the labels it may give.
LABEL_COLUMNS = ("log", "start_s", "end_s", "label")
LABELS = ("calm", "vibrating")


@dataclass(frozen=True)
class Labelled:
    """One recording of a labels table: its path, its name there, its segments (log times)."""

    path: str | Path
    name: str
    segments: tuple[Segment, ...]


def read_labels(path: str | Path) -> tuple[Labelled, ...]:
    """Read a labels table: columns ``log, start_s, end_s, label`` (CSV, Parquet or JSON).

    Parameters
    ----------
    path : str or Path
        The table; ``log`` is relative to its folder, or absolute. Times are the log's
        (as ``analyze`` prints them); ``label`` is ``calm`` or ``vibrating``.

    Returns
    -------
    tuple of Labelled
        One per log, in the order the table first names them.

    Raises
    ------
    InputError
        On an unreadable table, a missing column, an unknown label, a span that is not
        two finite times in order, or a log that does not exist.
    """
    import pandas as pd

    path = Path(path)
    table = _label_table(path)
    missing = [c for c in LABEL_COLUMNS if c not in table.columns]
    if missing:
        raise InputError(
            f"{arg('labels', str(path))}: no column {', '.join(map(repr, missing))}; it has "
            f"{', '.join(map(repr, map(str, table.columns))) or 'none'} (needs "
            f"{', '.join(LABEL_COLUMNS)})"
        )
    found: dict[str, list[Segment]] = {}
    for row, (log, start, end, label) in enumerate(table[list(LABEL_COLUMNS)].itertuples(False), 2):
        where = f"{arg('labels', str(path))} row {row}"
        if label not in LABELS:
            raise InputError(f"{where}: label {quote(label)} is not one of {', '.join(LABELS)}")
        times = pd.to_numeric(pd.Series([start, end]), errors="coerce")
        a, b = float(times[0]), float(times[1])
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise InputError(
                f"{where}: start_s {quote(start)} and end_s {quote(end)} must be finite "
                f"seconds, start_s before end_s"
            )
        text = f"{a:g}:{b:g}"
        origin = f"{where} ({label} {text} of {log})"
        found.setdefault(str(log), []).append(Segment(a, b, label, text, origin))
    labelled = []
    for log, segments in found.items():
        file = Path(log) if Path(log).is_absolute() else path.parent / log
        if not file.exists():
            raise InputError(f"{arg('labels', str(path))}: log {quote(log)} not found ({file})")
        labelled.append(Labelled(file, log, tuple(segments)))
    if not labelled:
        raise InputError(f"{arg('labels', str(path))} holds no segments")
    return tuple(labelled)


def _label_table(path: Path) -> Any:  # a pandas.DataFrame
    import pandas as pd

    readers: dict[str, Callable[..., Any]] = {
        ".csv": pd.read_csv,
        ".parquet": pd.read_parquet,
        ".json": pd.read_json,
    }
    read = readers.get(path.suffix.lower())
    if read is None:
        raise InputError(f"{arg('labels', str(path))}: a labels table is .csv, .parquet or .json")
    try:
        return read(path)
    except (OSError, ValueError) as err:
        raise InputError(f"{arg('labels', str(path))}: cannot read it: {err}") from err
