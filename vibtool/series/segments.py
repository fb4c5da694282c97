"""Labelled stretches of a log: ``T0:T1`` in seconds from its first sample.

``tune --from`` and ``compare`` take calm and vibrating segments the same way;
this module is the one definition of the syntax and of the checks against a log.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import InputError, arg, quote

__all__ = ["Segment", "check_segments", "parse_segment"]

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_SEGMENT = re.compile(rf"^\s*({_NUMBER})\s*:\s*({_NUMBER})\s*$")


@dataclass(frozen=True)
class Segment:
    """A stretch of the log, in seconds from its first sample.

    Attributes
    ----------
    start, end : float
        Seconds from the start of the log, ``start < end``.
    kind : str
        ``calm`` or ``vibrating``: the argument that gave it.
    """

    start: float
    end: float
    kind: str

    @property
    def label(self) -> str:
        """``T0:T1`` as the user would write it."""
        return f"{self.start:g}:{self.end:g}"

    @property
    def duration(self) -> float:
        """Length in seconds."""
        return self.end - self.start


def parse_segment(text: str, kind: str) -> Segment:
    """Parse ``T0:T1`` (seconds from the start of the log) into a :class:`Segment`.

    Parameters
    ----------
    text : str
        Two numbers separated by ``:``.
    kind : str
        ``calm`` or ``vibrating``; named in errors as the argument of that name.

    Returns
    -------
    Segment

    Raises
    ------
    InputError
        If ``text`` is not two numbers separated by ``:``, a number is not
        finite or negative, or ``T0 >= T1``.

    Examples
    --------
    >>> parse_segment("2.5:8", "calm")
    Segment(start=2.5, end=8.0, kind='calm')
    """
    match = _SEGMENT.match(text)
    name = arg(kind)
    if match is None:
        raise InputError(
            f"{name} {quote(text)} is not T0:T1 (two numbers of seconds from the "
            f"start of the log, e.g. 2.5:8)"
        )
    start, end = float(match.group(1)), float(match.group(2))
    if not (math.isfinite(start) and math.isfinite(end)):
        raise InputError(f"{name} {quote(text)}: times must be finite")
    if start < 0:
        raise InputError(
            f"{name} {quote(text)} starts before the log (times are seconds from "
            f"its start, so not negative)"
        )
    if start >= end:
        raise InputError(f"{name} {quote(text)}: T0 must be before T1")
    return Segment(start, end, kind)


def check_segments(
    segments: Sequence[Segment], duration: float, sample_period: float = 0.0
) -> None:
    """Check that segments lie inside a log of ``duration`` seconds and do not overlap.

    A segment may end up to one sample period after the last sample: a log of
    ``N`` samples lasts ``(N - 1) T_s`` but is spoken of as ``N T_s`` long.

    Parameters
    ----------
    segments : sequence of Segment
    duration : float
        Seconds from the first to the last sample.
    sample_period : float, optional
        ``T_s`` (s); 0 allows no slack.

    Raises
    ------
    InputError
        On a segment ending after the log or two segments that overlap.
    """
    for seg in segments:
        if seg.end > duration + sample_period * (1 + 1e-9):
            raise InputError(
                f"{arg(seg.kind)} {seg.label} ends after the log, which lasts "
                f"{duration:g} s from its first sample"
            )
    ordered = sorted(segments, key=lambda s: s.start)
    for a, b in zip(ordered, ordered[1:]):
        if b.start < a.end:
            raise InputError(
                f"{arg(a.kind)} {a.label} and {arg(b.kind)} {b.label} overlap; "
                f"segments must not share any time"
            )
