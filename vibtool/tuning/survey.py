"""What a log shows without segments: its spectrum's peaks, a band, and segments to try.

The suggested band is the half-power width of the strongest peak above
:data:`~vibtool.tuning.spectra.HUMAN_MAX_HZ`; the suggested segments are the
longest stretches, in :data:`SURVEY_FRAME_S` frames, whose power in that band
is near the quietest frames' (calm) or :data:`VIBRATING_FRAME_RATIO` times above it.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataError
from ..observer.windows import sample_period as median_period
from ..series.segments import Segment
from .result import LogSurvey
from .spectra import HUMAN_MAX_HZ, MIN_NPERSEG, half_power_band, segment_spectrum, spectrum_peaks

__all__ = ["CALM_FRAME_RATIO", "SURVEY_FRAME_S", "VIBRATING_FRAME_RATIO", "survey_signal"]

#: Frames (s) over which the survey measures vibration-band power in time.
SURVEY_FRAME_S = 0.5
#: A frame is vibrating when its band power exceeds the quietest frames' by this factor.
VIBRATING_FRAME_RATIO = 10.0
#: A frame is calm when its band power is within this factor of the quietest frames'.
CALM_FRAME_RATIO = 3.0


def _longest_run(mask: np.ndarray) -> tuple[int, int] | None:
    """``(first, end)`` of the longest run of True in ``mask``; None if there is none."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if starts.size == 0:
        return None
    i = int(np.argmax(ends - starts))
    return int(starts[i]), int(ends[i])


def _suggest_segments(
    y: np.ndarray, rate: float, band: tuple[float, float]
) -> tuple[Segment | None, Segment | None]:
    """The longest quiet and loud stretches of power in ``band``, frame by frame."""
    from scipy.signal import butter, sosfiltfilt

    frame = max(int(SURVEY_FRAME_S * rate), 1)
    frames = y.size // frame
    if frames < 4:
        return None, None
    nyquist = rate / 2.0
    lo, hi = max(band[0] * 0.8, 1e-3 * nyquist), min(band[1] * 1.25, 0.99 * nyquist)
    sos = butter(4, [lo, hi], btype="bandpass", fs=rate, output="sos")
    power = (sosfiltfilt(sos, y)[: frames * frame].reshape(frames, frame) ** 2).mean(axis=1)
    quiet = float(np.median(np.sort(power)[: max(frames // 4, 1)]))
    segments = []
    for kind, mask in (
        ("calm", power <= CALM_FRAME_RATIO * quiet),
        ("vibrating", power >= VIBRATING_FRAME_RATIO * quiet),
    ):
        run = _longest_run(mask)
        if run is not None and run[1] - run[0] >= 4:
            run = (run[0] + 1, run[1] - 1)  # a frame off each end: edges are transitions
        ok = run is not None and run[1] - run[0] >= 2
        segments.append(
            Segment(run[0] * frame / rate, run[1] * frame / rate, kind)
            if ok and run is not None
            else None
        )
    return segments[0], segments[1]


def survey_signal(
    time: np.ndarray, value: np.ndarray, *, sample_period: float | None = None
) -> LogSurvey:
    """What a log shows without segments: its spectrum's peaks, noise floor, a band, segments.

    Parameters
    ----------
    time, value : ndarray
        The log's samples (s, signal units), times strictly increasing.
    sample_period : float, optional
        ``T_s`` (s); by default the median step of ``time``.

    Returns
    -------
    LogSurvey
        Without ``signal_name`` (the samples do not know it).

    Raises
    ------
    DataError
        If the log holds fewer than :data:`~vibtool.tuning.spectra.MIN_NPERSEG` samples.
    """
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    if value.size < MIN_NPERSEG:
        raise DataError(
            f"the log holds {value.size} samples; a spectrum needs at least {MIN_NPERSEG}"
        )
    ts = median_period(time) if sample_period is None else float(sample_period)
    spec = segment_spectrum([value], 1.0 / ts)
    floor = spec.noise_floor()
    peaks = spectrum_peaks(spec, floor)
    above = [p for p in peaks if p.frequency_hz > HUMAN_MAX_HZ]
    band = calm = vib = None
    if above:
        k = int(np.argmin(np.abs(spec.frequency - above[0].frequency_hz)))
        band = half_power_band(spec, k, floor)
        found = _suggest_segments(value, 1.0 / ts, band)
        # found from the first sample; suggested in the log's times, as --calm takes them
        calm, vib = (None if s is None else s.shifted(float(time[0])) for s in found)
    return LogSurvey(spec, floor, peaks, band, calm, vib, float(time[-1] - time[0]))
