"""The samples of a log's calm and vibrating segments, and the checks that they can be used."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import DataError, arg, number
from ..series.segments import Segment
from .spectra import MIN_NPERSEG

__all__ = [
    "MIN_SEGMENT_S",
    "LabelledLog",
    "Piece",
    "SegmentSamples",
    "check_sizes",
    "labelled_log",
    "least_length",
    "segment_samples",
]

#: The shortest segment, in seconds: a quarter of a second holds a few periods of any
#: vibration above the human band (2 Hz), and its spectrum resolves 4 Hz ...
MIN_SEGMENT_S = 0.25
#: One segment with its times (s) and values.
Piece = tuple[Segment, np.ndarray, np.ndarray]


def least_length(sample_period: float) -> float:
    """The shortest segment a log sampled every ``sample_period`` can use (s).

    :data:`MIN_SEGMENT_S`, or :data:`~vibtool.tuning.spectra.MIN_NPERSEG`
    samples if that is longer (a slow log): both known before any tuning, so
    the least length does not move with the band the segments will show.

    Parameters
    ----------
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    float
        Seconds.
    """
    return max(MIN_SEGMENT_S, MIN_NPERSEG * sample_period)


@dataclass(frozen=True)
class SegmentSamples:
    """The samples of the calm and vibrating segments, and the sample period.

    Attributes
    ----------
    calm, vibrating : tuple of (Segment, ndarray, ndarray)
        Each segment with its times (s, those of the log) and values.
    sample_period : float
        ``T_s`` (s).
    """

    calm: tuple[Piece, ...]
    vibrating: tuple[Piece, ...]
    sample_period: float


def segment_samples(
    time: np.ndarray, value: np.ndarray, segments: Sequence[Segment], sample_period: float
) -> SegmentSamples:
    """Cut the samples of each segment out of a log.

    Parameters
    ----------
    time, value : ndarray
        The log's samples (s, signal units), times increasing.
    segments : sequence of Segment
        Seconds from the log's first sample; ``kind`` says calm or vibrating.
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    SegmentSamples
        Each segment's samples from ``start`` to ``end``, both included.
    """
    t0 = float(time[0])
    calm: list[Piece] = []
    vibrating: list[Piece] = []
    for seg in segments:
        lo = int(np.searchsorted(time, t0 + seg.start, side="left"))
        hi = int(np.searchsorted(time, t0 + seg.end, side="right"))
        (calm if seg.kind == "calm" else vibrating).append((seg, time[lo:hi], value[lo:hi]))
    return SegmentSamples(tuple(calm), tuple(vibrating), sample_period)


def check_sizes(samples: SegmentSamples) -> None:
    """Check that every segment lasts at least :func:`least_length`.

    Parameters
    ----------
    samples : SegmentSamples

    Raises
    ------
    DataError
        On a shorter segment, naming the least length.
    """
    ts = samples.sample_period
    need = least_length(ts)
    for seg, t, _ in (*samples.calm, *samples.vibrating):
        # a segment of N samples is spoken of as N T_s long
        if t.size * ts < need * (1 - 1e-9):
            raise DataError(
                f"{arg(seg.kind)} {seg.label} holds {t.size} samples ({number(t.size * ts)} s); "
                f"a segment needs at least {number(need)} s (the larger of {MIN_SEGMENT_S:g} s "
                f"and {MIN_NPERSEG} samples). Several short segments of a kind add up: give "
                f"each one with its own {arg(seg.kind)}"
            )


@dataclass(frozen=True)
class LabelledLog:
    """A whole log with its segments as masks: what one observer pass is judged on.

    Attributes
    ----------
    time, value : ndarray
        The log's samples (s, signal units).
    segments : tuple of Segment
    calm, vibrating : ndarray of bool
        Which samples lie in a calm / vibrating segment.
    sample_period : float
        ``T_s`` (s).
    """

    time: np.ndarray
    value: np.ndarray
    segments: tuple[Segment, ...]
    calm: np.ndarray
    vibrating: np.ndarray
    sample_period: float

    def mask(self, seg: Segment) -> np.ndarray:
        """The samples of one segment, its start and end included."""
        since = self.time - self.time[0]
        return (since >= seg.start - 1e-9 * self.sample_period) & (
            since <= seg.end + 1e-9 * self.sample_period
        )

    def settled_calm(self, wide_window: float) -> np.ndarray:
        """Calm samples whose wide window lies inside their calm segment.

        For ``T_w`` after a calm segment begins, its window still holds what came
        before, often the tail of a burst just outside the label: those samples
        say how long the index remembers, not how high calm goes. A segment
        shorter than ``2 T_w`` keeps its second half.
        """
        since = self.time - self.time[0]
        settled = np.zeros_like(self.calm)
        for seg in self.segments:
            if seg.kind == "calm":
                skip = min(wide_window, seg.duration / 2)
                settled |= (since >= seg.start + skip) & (since <= seg.end)
        return settled if settled.any() else self.calm

    def responding(self, wide_window: float) -> np.ndarray:
        """Samples whose index responds to a vibrating segment: the segment, half a wide
        window later.

        The window fills for ``T_w`` after a vibration starts and still holds it for
        ``T_w`` after it ends; half a window on, it is at least half full of it. On
        a segment shorter than ``T_w`` this is what the index of the vibration is.
        """
        since = self.time - self.time[0]
        shift = wide_window / 2
        found = np.zeros_like(self.vibrating)
        for seg in self.segments:
            if seg.kind == "vibrating":
                found |= (since >= seg.start + shift) & (since <= seg.end + shift)
        return found if found.any() else self.vibrating


def labelled_log(
    time: np.ndarray, value: np.ndarray, segments: Sequence[Segment], sample_period: float
) -> LabelledLog:
    """A log and its segments, as :class:`LabelledLog`.

    Parameters
    ----------
    time, value : ndarray
        The log's samples.
    segments : sequence of Segment
        Seconds from the first sample.
    sample_period : float
        ``T_s`` (s).

    Returns
    -------
    LabelledLog
    """
    log = LabelledLog(
        time,
        value,
        tuple(segments),
        np.zeros(time.size, bool),
        np.zeros(time.size, bool),
        sample_period,
    )
    for seg in segments:
        (log.calm if seg.kind == "calm" else log.vibrating)[:] |= log.mask(seg)
    return log
