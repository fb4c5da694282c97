"""``tune --from`` without segments: the band whose power comes and goes (docs/tuning.md)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..errors import DataError, arg
from ..observer.budget import check_budget
from ..observer.config import significant
from ..observer.windows import sample_period as median_period
from ..series.segments import Segment, on_log
from .result import LogSurvey
from .search import LabelledLog, least_length
from .spectra import (
    FRAME_S,
    HUMAN_MAX_HZ,
    LOUD_PERCENTILE,
    MIN_NPERSEG,
    QUIET_PERCENTILE,
    RISE_RATIO,
    band_edges,
    segment_spectra,
    segment_spectrum,
    spectrum_peaks,
    vibration_bands,
)

#: Loud over quiet power beyond which the quiet level means nothing (60 dB): a noiseless
#: recording's quiet frames hold rounding errors.
DYNAMIC_RANGE = 1e6
#: Most segments of each kind suggested (the longest).
MAX_SUGGESTED = 3
#: Bytes per point of the short-time spectrum (the frames, their spectra, percentiles).
STFT_BYTES = 48


def _short_time_power(y: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Frequencies, power per frequency and frame (3-bin mean), and the frame (samples)."""
    from scipy.ndimage import uniform_filter1d
    from scipy.signal import butter, sosfiltfilt, spectrogram

    n = min(max(MIN_NPERSEG, round(FRAME_S * rate)), y.size)
    check_budget(
        STFT_BYTES * (2 * y.size // n + 1) * (n // 2 + 1),
        f"a short-time spectrum of {y.size} samples in frames of {n}",
        f"give {arg('calm')} and {arg('vibrating')} segments instead of a survey",
    )
    if HUMAN_MAX_HZ < 0.5 * rate * 0.99:
        # the human band's motion would leak into every frame's lowest bins
        y = sosfiltfilt(butter(8, HUMAN_MAX_HZ, btype="highpass", fs=rate, output="sos"), y)
    freq, _, power = spectrogram(
        y, fs=rate, window="hann", nperseg=n, noverlap=n // 2, detrend="linear"
    )
    # three neighbouring bins: one bin's power over noise scatters like chi-squared
    # with two degrees of freedom, and 95th over 25th percentile would be 10 for noise
    return freq, uniform_filter1d(power, 3, axis=0, mode="nearest"), n


def _contrast(power: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quiet and loud levels of power along its last axis, and their ratio (at most :data:`DYNAMIC_RANGE`)."""
    loud = np.percentile(power, LOUD_PERCENTILE, axis=-1)
    quiet = np.maximum(np.percentile(power, QUIET_PERCENTILE, axis=-1), loud / DYNAMIC_RANGE)
    with np.errstate(divide="ignore", invalid="ignore"):
        return quiet, loud, np.where(loud > 0, loud / quiet, 1.0)


def _runs(cells: np.ndarray, hop_s: float, t0: float, least: float) -> tuple[Segment, ...]:
    """The longest runs of True cells, at least ``least`` s, in time order, the first cell at ``t0``."""
    edges = np.diff(np.concatenate(([0], cells.astype(np.int8), [0])))
    step = 10.0 ** math.floor(math.log10(hop_s))
    step *= max(m for m in (1, 2, 5) if m * step <= hop_s)
    # inward to what a cell resolves, so that a segment holds nothing outside its cells
    runs = [
        (
            significant(math.ceil((t0 + a * hop_s) / step - 1e-9) * step),
            significant(math.floor((t0 + b * hop_s) / step + 1e-9) * step),
        )
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True)
    ]
    kept = sorted((r for r in runs if r[1] - r[0] >= least - 1e-9), key=lambda r: r[0] - r[1])
    return tuple(Segment(a, b, "") for a, b in sorted(kept[:MAX_SUGGESTED]))


def _segments(
    band_power: np.ndarray, hop_s: float, t0: float, least: float
) -> tuple[tuple[Segment, ...], tuple[Segment, ...]]:
    """Calm and vibrating segments: where every frame is within a quarter of the way in decibels
    from the band's quiet level to its loud one, or past halfway."""
    quiet, loud, _ = _contrast(band_power)
    db = np.log(np.maximum(band_power, quiet) / quiet) / math.log(loud / quiet)
    # cell k (hop samples from k hop) lies in frames k - 1 and k
    found = []
    for kind, frames in (("calm", db <= 0.25), ("vibrating", db >= 0.5)):
        cells = np.concatenate((frames, [True])) & np.concatenate(([True], frames))
        found.append(tuple(replace(s, kind=kind) for s in _runs(cells, hop_s, t0, least)))
    return found[0], found[1]


def survey_signal(
    time: np.ndarray, value: np.ndarray, *, sample_period: float | None = None
) -> LogSurvey:
    """What a log shows without segments: peaks, steady lines, the episode band and segments."""
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    if value.size < MIN_NPERSEG:
        raise DataError(
            f"the log holds {value.size} samples; a spectrum needs at least {MIN_NPERSEG}"
        )
    ts = median_period(time) if sample_period is None else float(sample_period)
    rate = 1.0 / ts
    spec = segment_spectrum([value], rate)
    floor = spec.noise_floor()
    peaks = spectrum_peaks(spec, floor)
    freq, power, n = _short_time_power(value, rate)
    survey = LogSurvey(spec, floor, peaks, float(time[-1] - time[0]), frame_s=n * ts)
    if power.shape[1] < 2:
        return survey
    quiet, loud, contrast = _contrast(power)
    steady = [
        (p.frequency_hz, float(contrast[np.abs(freq - p.frequency_hz).argmin()])) for p in peaks
    ]
    lines = tuple((f, c) for f, c in steady if f > HUMAN_MAX_HZ and c < RISE_RATIO)
    survey = replace(survey, lines=lines)
    first = int(np.searchsorted(freq, HUMAN_MAX_HZ + freq[1]))
    # the Nyquist bin is real: its power scatters like chi-squared with one degree of freedom
    bins = np.arange(freq.size)
    ok = (bins >= first) & (bins < freq.size - 1) & (contrast >= RISE_RATIO)
    if not ok.any():
        return survey
    excess = loud - quiet
    k = int(np.argmax(np.where(ok, excess, -np.inf)))
    low, high = band_edges(freq, excess, k, ok, first)
    inside = (freq >= low) & (freq <= high)
    inside[k] = True
    band_power = power[inside].sum(axis=0)
    band_contrast = float(_contrast(band_power)[2])
    if band_contrast < RISE_RATIO:
        return survey
    t0 = float(time[0])
    calm, vib = _segments(band_power, (n - n // 2) * ts, t0, least_length(ts))
    band = (low, high)
    if calm and vib:
        log = LabelledLog(time, value, on_log((*calm, *vib), time, ts), ts)
        measured = vibration_bands(
            *segment_spectra(log.pieces("calm"), log.pieces("vibrating"), rate)
        )
        if measured is not None:
            band = (measured.f_low_hz, measured.f_high_hz)
    return replace(
        survey,
        episodes=(low, high),
        band=band,
        band_contrast=band_contrast,
        calm=calm,
        vibrating=vib,
    )
