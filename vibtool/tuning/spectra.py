"""Welch spectra of a log's segments, and what they show: the human and vibration bands, peaks."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, arg, number
from ..observer.budget import check_budget
from ..observer.windows import count_text

#: The vibrating spectrum must exceed the calm one by this factor (10 dB) in the band.
RISE_RATIO = 10.0
#: The band's edges are where the excess power falls to this fraction of its peak (-3 dB).
BAND_EDGE = 0.5
#: The human band holds this share of the calm segment's power above its noise floor.
HUMAN_POWER = 0.95
#: Voluntary human motion lies below this (Hz): the human band never reaches above it.
HUMAN_MAX_HZ = 2.0
#: The noise floor is the median spectral density above this fraction of Nyquist.
FLOOR_FROM = 0.5
#: Spectral resolution aimed at (Hz); the FFT length is the power of two that reaches it.
TARGET_RESOLUTION = 0.5
#: Fewest samples per Welch segment.
MIN_NPERSEG = 32
#: Peaks listed are at least this prominent (dB) in the log's spectrum.
PEAK_PROMINENCE_DB = 6.0
#: Peaks listed stand at least this far (dB) above the noise floor.
PEAK_ABOVE_FLOOR_DB = 10.0
#: Most peaks listed.
MAX_PEAKS = 5
#: Frames (s) of a log's short-time spectrum (:mod:`.suggest`): a quarter of a second resolves 4 Hz.
FRAME_S = 0.25
#: Percentiles of a frequency's power over the frames: its quiet level (calm for at
#: least a quarter of the log) and its loud one (an episode of at least 5 % of it).
QUIET_PERCENTILE = 25.0
LOUD_PERCENTILE = 95.0


@dataclass(frozen=True)
class Spectrum:
    """A Welch density (units squared per Hz); ``resolution_hz`` its pieces', weighted by length."""

    frequency: np.ndarray
    psd: np.ndarray
    resolution_hz: float

    def noise_floor(self) -> float:
        """Median density over the upper half of the band: white sensor noise's level."""
        upper = self.frequency >= FLOOR_FROM * self.frequency[-1]
        return float(np.median(self.psd[upper]))


def fft_length(rate: float) -> int:
    """The power-of-two FFT length (at least :data:`MIN_NPERSEG`) that reaches :data:`TARGET_RESOLUTION`."""
    if not (math.isfinite(rate) and rate > 0):
        raise ConfigError(f"the sample rate must be a positive, finite number of Hz, was {rate!r}")
    # below TARGET_RESOLUTION Hz (a sample a day) the log2 is negative: MIN_NPERSEG then
    return max(MIN_NPERSEG, 1 << max(0, math.ceil(math.log2(rate / TARGET_RESOLUTION))))


def _nperseg(size: int, nfft: int) -> int:
    return min(nfft, max(size // 2, min(size, MIN_NPERSEG)))


def segment_spectrum(
    pieces: Sequence[np.ndarray], rate: float, nperseg: int | None = None
) -> Spectrum:
    """Welch spectrum (Hann, half overlap, linear detrend, one FFT length) of pieces, by length."""
    from scipy.signal import welch

    nfft = fft_length(rate)
    total = None
    weight = 0
    resolution = 0.0
    for y in pieces:
        n = min(_nperseg(y.size, nfft), nperseg or nfft)
        _check_welch(y.size, n, nfft, rate)
        freq, psd = welch(
            y, fs=rate, window="hann", nperseg=n, noverlap=n // 2, nfft=nfft, detrend="linear"
        )
        total = psd * y.size if total is None else total + psd * y.size
        weight += y.size
        resolution += y.size * rate / n
    assert total is not None
    return Spectrum(freq, total / weight, resolution / weight)


def segment_spectra(
    calm: Sequence[np.ndarray], vibrating: Sequence[np.ndarray], rate: float
) -> tuple[Spectrum, Spectrum]:
    """The calm and vibrating pieces' spectra, calm no finer than the coarsest vibrating piece."""
    # finer, a steady line's skirt is narrower in calm, and the vibrating one rises above it
    nfft = fft_length(rate)
    coarsest = min(_nperseg(y.size, nfft) for y in vibrating)
    return segment_spectrum(calm, rate, coarsest), segment_spectrum(vibrating, rate)


#: Bytes per FFT point and Welch segment that scipy's ``welch`` holds (segments, padded
#: copies, the complex spectra).
WELCH_BYTES = 32


def _check_welch(size: int, nperseg: int, nfft: int, rate: float) -> None:
    segments = max(1, (size - nperseg) // max(nperseg // 2, 1) + 1)
    check_budget(
        WELCH_BYTES * segments * nfft,
        f"a spectrum of {TARGET_RESOLUTION:g} Hz resolution at {number(rate)} Hz "
        f"({count_text(segments)} Welch segments of {count_text(nfft)} points)",
        f"check the sample rate ({arg('rate')}, {arg('time_unit')}) or tune from shorter segments",
    )


@dataclass(frozen=True)
class Bands:
    """What the spectra say: the human band's top, the calm noise floor, the vibration band."""

    human_top_hz: float
    noise_floor: float
    peak_hz: float
    f_low_hz: float
    f_high_hz: float
    rise_at_peak: float


def human_band_top(spec: Spectrum) -> float:
    """Below it lies :data:`HUMAN_POWER` of the power above the noise floor, up to 2 Hz at most."""
    excess = np.clip(spec.psd - spec.noise_floor(), 0.0, None)
    excess[0] = 0.0  # the detrended DC bin says nothing about motion
    cumulative = np.cumsum(excess)
    if cumulative[-1] <= 0.0:
        return float(spec.frequency[1])
    k = int(np.searchsorted(cumulative, HUMAN_POWER * cumulative[-1]))
    return min(float(spec.frequency[max(k, 1)]), HUMAN_MAX_HZ)


def _edge(freq: np.ndarray, excess: np.ndarray, inside: int, outside: int, level: float) -> float:
    """Where the excess crosses ``level`` between two neighbouring bins (linear)."""
    a, b = excess[inside], excess[outside]
    if b >= level or a <= b:
        return float(freq[inside])
    return float(freq[inside] + (freq[outside] - freq[inside]) * (a - level) / (a - b))


def band_edges(
    freq: np.ndarray, excess: np.ndarray, k: int, ok: np.ndarray, first: int
) -> tuple[float, float]:
    """The half-power edges of the run of ``ok`` bins around the peak ``k``, from bin ``first``."""
    level = BAND_EDGE * excess[k]
    lo = hi = k
    while lo - 1 >= first and ok[lo - 1] and excess[lo - 1] >= level:
        lo -= 1
    while hi + 1 < freq.size and ok[hi + 1] and excess[hi + 1] >= level:
        hi += 1
    low = _edge(freq, excess, lo, lo - 1, level) if lo > 0 else float(freq[lo])
    high = _edge(freq, excess, hi, hi + 1, level) if hi + 1 < freq.size else float(freq[hi])
    return low, high


def vibration_bands(calm: Spectrum, vibrating: Spectrum) -> Bands | None:
    """The half-power bins around the largest excess :data:`RISE_RATIO` above calm (None: none)."""
    freq = calm.frequency
    human = human_band_top(calm)
    excess = vibrating.psd - calm.psd
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(calm.psd > 0, vibrating.psd / calm.psd, np.inf)
    lowest = human + vibrating.resolution_hz
    ok = (freq > lowest) & (rise >= RISE_RATIO) & (excess > 0)
    # a peak, not the tail of the human band's leakage falling from below
    peaks = ok & np.concatenate(([False], excess[1:] > excess[:-1]))
    if not peaks.any():
        return None
    peak = int(np.argmax(np.where(peaks, excess, -np.inf)))
    f_low, f_high = band_edges(freq, excess, peak, ok, 0)
    f_low = max(f_low, lowest)
    return Bands(human, calm.noise_floor(), float(freq[peak]), f_low, f_high, float(rise[peak]))


@dataclass(frozen=True)
class Peak:
    """A peak of a spectrum: its height above the noise floor and its prominence (dB)."""

    frequency_hz: float
    density: float
    above_floor_db: float
    prominence_db: float


def spectrum_peaks(spec: Spectrum, floor: float) -> tuple[Peak, ...]:
    """At most :data:`MAX_PEAKS` prominent peaks of ``spec`` well above ``floor``, strongest first."""
    from scipy.signal import find_peaks

    db = 10.0 * np.log10(np.maximum(spec.psd, np.finfo(float).tiny))
    found, props = find_peaks(db, prominence=PEAK_PROMINENCE_DB)
    above = db - 10.0 * math.log10(floor) if floor > 0 else np.full(db.shape, math.inf)
    order = np.argsort(props["prominences"])[::-1][:MAX_PEAKS]
    peaks = [
        Peak(
            float(spec.frequency[k]),
            float(spec.psd[k]),
            float(above[k]),
            float(props["prominences"][i]),
        )
        for i, k in ((i, found[i]) for i in order)
        if above[k] >= PEAK_ABOVE_FLOOR_DB
    ]
    return tuple(sorted(peaks, key=lambda p: p.density, reverse=True))
