"""Labelled stretches of a log: ``T0:T1`` in the log's own times, for ``analyze``, ``tune --from``
and ``compare`` alike.

``T0`` and ``T1`` are times as the summary and timeline print them (the time
model of :mod:`.clock`), so a span copied from one command is a segment of
another; code that measures from the first sample gets them so from :func:`on_log`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, arg, number, quote

__all__ = ["Segment", "on_log", "parse_segment"]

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
    """

    start: float
    end: float
    kind: str
    text: str = field(default="", compare=False)

    @property
    def label(self) -> str:
        """``T0:T1`` as the user would write it, in the log's times."""
        return self.text or f"{self.start:g}:{self.end:g}"

    def shifted(self, by: float) -> Segment:
        """The same stretch ``by`` seconds later, its label in the new times."""
        return Segment(self.start + by, self.end + by, self.kind)

    @property
    def duration(self) -> float:
        """Length in seconds."""
        return self.end - self.start


def parse_segment(text: str, kind: str) -> Segment:
    """Parse ``T0:T1`` (seconds, the log's times) into a ``calm`` or ``vibrating`` :class:`Segment`;
    InputError unless two finite numbers with ``T0 < T1``.

    Examples
    --------
    >>> parse_segment("2.5:8", "calm")
    Segment(start=2.5, end=8.0, kind='calm', text='2.5:8')
    """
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
    from its first sample, labels kept.

    A segment may end up to one ``sample_period`` after the last sample (a log of
    ``N`` samples is spoken of as ``N T_s`` long); one that starts before the
    first sample but ends after it starts with the log. InputError on a segment
    before the log, one ending after it, or two that overlap.
    """
    first, last = float(time[0]), float(time[-1])
    slack = sample_period * (1 + 1e-9) + 1e-9 * max(abs(first), abs(last))
    runs = f"runs from {number(first, 10)} s to {number(last, 10)} s"
    for seg in segments:
        if seg.end <= first:
            raise InputError(f"{arg(seg.kind)} {seg.label} is before the log, which {runs}")
        if seg.end > last + slack:
            raise InputError(f"{arg(seg.kind)} {seg.label} ends after the log, which {runs}")
    ordered = sorted(segments, key=lambda s: s.start)
    for a, b in zip(ordered, ordered[1:]):
        if b.start < a.end:
            raise InputError(
                f"{arg(a.kind)} {a.label} and {arg(b.kind)} {b.label} overlap; "
                f"segments must not share any time"
            )
    return tuple(
        Segment(max(s.start - first, 0.0), s.end - first, s.kind, s.label) for s in segments
    )
