"""The samples of a log's calm and vibrating segments, and the checks that they can be used."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import DataError, arg
from ..series.segments import Segment
from .spectra import MIN_NPERSEG

__all__ = [
    "MIN_WIDE_WINDOWS",
    "Piece",
    "SegmentSamples",
    "check_lengths",
    "check_sizes",
    "segment_samples",
]

#: Segments must last at least this many wide windows (the first one fills the window).
MIN_WIDE_WINDOWS = 2.0

#: One segment with its times (s) and values.
Piece = tuple[Segment, np.ndarray, np.ndarray]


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
    """Check that every segment holds enough samples for a spectrum.

    Parameters
    ----------
    samples : SegmentSamples

    Raises
    ------
    DataError
        On a segment of fewer than :data:`~vibtool.tuning.spectra.MIN_NPERSEG` samples.
    """
    for seg, _, y in (*samples.calm, *samples.vibrating):
        if y.size < MIN_NPERSEG:
            raise DataError(
                f"{arg(seg.kind)} {seg.label} holds {y.size} samples; a segment needs "
                f"at least {MIN_NPERSEG} for a spectrum"
            )


def check_lengths(segments: Sequence[Segment], wide_window: float) -> None:
    """Check that every segment spans :data:`MIN_WIDE_WINDOWS` wide windows (one fills it).

    Parameters
    ----------
    segments : sequence of Segment
    wide_window : float
        ``T_w`` (s).

    Raises
    ------
    DataError
        On a segment shorter than that.
    """
    need = MIN_WIDE_WINDOWS * wide_window
    for seg in segments:
        if seg.duration < need:
            raise DataError(
                f"{arg(seg.kind)} {seg.label} lasts {seg.duration:g} s, shorter than "
                f"{MIN_WIDE_WINDOWS:g} wide windows ({need:.3g} s; T_w = {wide_window:.3g} s "
                f"for the measured band): the first wide window of a segment only fills it"
            )
