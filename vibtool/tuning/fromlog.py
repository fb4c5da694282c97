"""Tuning the observer from a log: Table 1 from the measured bands, then fitted to the data.

The paper's Table 1 turns a frequency band ``[f_l, f_h]`` into parameters but
leaves two things to the engineer: knowing the band, and the narrow window,
which "is largely dependent on the signal noise". Given segments of a log
marked *calm* (normal use) and *vibrating*, :func:`tune_from_signal`

1. estimates both Welch spectra; the **vibration band** is where the vibrating
   spectrum rises at least :data:`RISE_RATIO` above the calm one, around the
   largest excess above the **human band** (the low frequencies holding
   :data:`HUMAN_POWER` of the calm segment's power above its noise floor, at
   most :data:`HUMAN_MAX_HZ`); its
   half-power edges are ``f_l, f_h``;
2. applies Table 1 (:func:`vibtool.tuning.tune_bands`);
3. runs the observer on every segment and compares the calm segment's high
   index (percentile :data:`CALM_PERCENTILE` of the raw index) with the
   vibrating segment's typical one (its median). They are *separated* when the
   ratio is at least :data:`REQUIRED_SEPARATION` = ``MARGIN**2 * MIN_RAMP``:
   room for ``V_min`` a margin above the calm index, ``V_max`` a margin below
   the vibrating one, and a ramp between them;
4. when Table 1's narrow window does not separate them, lengthens ``T_n`` (up
   to a window spanning one period of ``f_h``) or adds an amplitude deadband
   (``min_amplitude``), whichever separates better, with the smallest change
   that reaches the required separation;
5. keeps Table 1's ``V_min`` and ``V_max`` where they already respect the
   margins and moves them to the margin otherwise; the rate limits follow
   ``V_max`` so the index climbs to it as fast, relatively, as with Table 1;
6. verifies the result with the full observer (rate limiter included) on each
   segment: the calm index's peak and the detection delay on the vibrating one.

When the segments cannot be separated, the result says why and holds no tuning.
:func:`survey_signal` reports what a log without segments shows.
"""

from __future__ import annotations

import dataclasses
import math
import re
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataError, InputError
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.windows import sample_period as median_period
from ..observer.windows import window_sizes
from ..outputs.files import atomic_outputs, check_output_path
from ..series.timeseries import SignalRequest
from .table1 import Tuning, tune_bands

__all__ = [
    "CALM_PERCENTILE",
    "MARGIN",
    "REQUIRED_SEPARATION",
    "Bands",
    "Candidate",
    "LogSurvey",
    "LogTuning",
    "Segment",
    "Peak",
    "Spectrum",
    "TuneOutputs",
    "Verification",
    "check_segments",
    "parse_segment",
    "plan_tune_outputs",
    "segment_spectrum",
    "survey_signal",
    "tune_from_log",
    "tune_from_signal",
    "tuning_text",
    "verify",
    "vibration_bands",
    "write_tune_outputs",
]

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
#: The calm segment's "high" index: this percentile of its raw index.
CALM_PERCENTILE = 99.5
#: The vibrating segment's "typical" index: this percentile (the median).
VIBRATING_PERCENTILE = 50.0
#: V_min at least this factor above the calm index; V_max this factor below the vibrating.
MARGIN = 1.25
#: V_max at least this factor above V_min: a ramp, not a switch.
MIN_RAMP = 1.5
#: Calm-to-vibrating index ratio needed to place V_min and V_max with the margins.
REQUIRED_SEPARATION = MARGIN * MARGIN * MIN_RAMP
#: Most narrow-window lengths tried.
MAX_NARROW_CANDIDATES = 12
#: Quantiles of the calm segment's extremum-to-extremum steps tried as deadbands.
DEADBAND_QUANTILES = (0.5, 0.75, 0.9, 0.95, 0.99)
#: The rise limit lets the index reach V_max within this many wide windows.
RISE_WINDOWS = 4.0
#: Segments must last at least this many wide windows (the first one fills the window).
MIN_WIDE_WINDOWS = 2.0

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_SEGMENT = re.compile(rf"^\s*({_NUMBER})\s*:\s*({_NUMBER})\s*$")


# --------------------------------------------------------------------------- segments


@dataclass(frozen=True)
class Segment:
    """A stretch of the log, in seconds from its first sample.

    Attributes
    ----------
    start, end : float
        Seconds from the start of the log, ``start < end``.
    kind : str
        ``calm`` or ``vibrating``.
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

    Raises
    ------
    InputError
        If ``text`` is not two numbers separated by ``:``, a number is not
        finite or negative, or ``T0 >= T1``.
    """
    match = _SEGMENT.match(text)
    if match is None:
        raise InputError(
            f"--{kind} {text!r} is not T0:T1 (two numbers of seconds from the "
            f"start of the log, e.g. 2.5:8)"
        )
    start, end = float(match.group(1)), float(match.group(2))
    if not (math.isfinite(start) and math.isfinite(end)):
        raise InputError(f"--{kind} {text!r}: times must be finite")
    if start < 0:
        raise InputError(
            f"--{kind} {text!r} starts before the log (times are seconds from "
            f"its start, so not negative)"
        )
    if start >= end:
        raise InputError(f"--{kind} {text!r}: T0 must be before T1")
    return Segment(start, end, kind)


def check_segments(segments: Sequence[Segment], duration: float, ts: float = 0.0) -> None:
    """Check that segments lie inside a log of ``duration`` seconds and do not overlap.

    A segment may end up to one sample period ``ts`` after the last sample: a
    log of ``N`` samples lasts ``(N - 1) ts`` but is spoken of as ``N ts`` long.

    Raises
    ------
    InputError
        On a segment ending after the log or two segments that overlap.
    """
    for seg in segments:
        if seg.end > duration + ts * (1 + 1e-9):
            raise InputError(
                f"--{seg.kind} {seg.label} ends after the log, which lasts "
                f"{duration:g} s from its first sample"
            )
    ordered = sorted(segments, key=lambda s: s.start)
    for a, b in zip(ordered, ordered[1:]):
        if b.start < a.end:
            raise InputError(
                f"--{a.kind} {a.label} and --{b.kind} {b.label} overlap; "
                f"segments must not share any time"
            )


def _slice(t0: float, seg: Segment, t: np.ndarray) -> slice:
    """Sample numbers of ``seg`` in times ``t`` (the log starting at ``t0``)."""
    lo = int(np.searchsorted(t, t0 + seg.start, side="left"))
    hi = int(np.searchsorted(t, t0 + seg.end, side="right"))
    return slice(lo, hi)


# --------------------------------------------------------------------------- spectra


@dataclass(frozen=True)
class Spectrum:
    """A Welch power spectral density, averaged over segments.

    Attributes
    ----------
    frequency : ndarray
        Hz, from 0 to Nyquist.
    psd : ndarray
        Signal units squared per Hz.
    resolution_hz : float
        ``rate / nperseg`` of the shortest Welch segment used (the coarsest).
    """

    frequency: np.ndarray
    psd: np.ndarray
    resolution_hz: float

    def noise_floor(self) -> float:
        """Median density over the upper half of the band: white sensor noise's level."""
        upper = self.frequency >= FLOOR_FROM * self.frequency[-1]
        return float(np.median(self.psd[upper]))


def fft_length(rate: float) -> int:
    """The power-of-two FFT length that reaches :data:`TARGET_RESOLUTION` at ``rate`` Hz."""
    return max(MIN_NPERSEG, 1 << math.ceil(math.log2(rate / TARGET_RESOLUTION)))


def segment_spectrum(pieces: Sequence[np.ndarray], rate: float) -> Spectrum:
    """Welch spectrum (Hann, half overlap, linear detrend) of pieces of signal, averaged.

    Every piece is transformed with the same FFT length, so the spectra share one
    frequency grid; a piece shorter than twice that length uses Welch segments
    of half its length (at least :data:`MIN_NPERSEG`); pieces are weighted by length.
    """
    from scipy.signal import welch

    nfft = fft_length(rate)
    total = None
    weight = 0
    coarsest = 0.0
    for y in pieces:
        nperseg = min(nfft, max(y.size // 2, min(y.size, MIN_NPERSEG)))
        freq, psd = welch(
            y,
            fs=rate,
            window="hann",
            nperseg=nperseg,
            noverlap=nperseg // 2,
            nfft=nfft,
            detrend="linear",
        )
        total = psd * y.size if total is None else total + psd * y.size
        weight += y.size
        coarsest = max(coarsest, rate / nperseg)
    assert total is not None
    return Spectrum(freq, total / weight, coarsest)


@dataclass(frozen=True)
class Bands:
    """What the spectra say.

    Attributes
    ----------
    human_top_hz : float
        Top of the human band: below it lies :data:`HUMAN_POWER` of the calm power.
    noise_floor : float
        The calm spectrum's noise floor (signal units squared per Hz).
    peak_hz : float
        Frequency of the largest excess of the vibrating spectrum over the calm one.
    f_low_hz, f_high_hz : float
        Half-power edges of the excess around the peak: the vibration band.
    rise_at_peak : float
        Vibrating over calm density at the peak.
    """

    human_top_hz: float
    noise_floor: float
    peak_hz: float
    f_low_hz: float
    f_high_hz: float
    rise_at_peak: float


def human_band_top(spec: Spectrum) -> float:
    """Frequency below which :data:`HUMAN_POWER` of the power above the noise floor lies.

    At most :data:`HUMAN_MAX_HZ`: a narrow disturbance in the calm segment (a hum,
    a resonance) can hold more than the rest of the power once the linear
    detrend of each Welch segment has taken the slowest motion out.
    """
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


def vibration_bands(calm: Spectrum, vibrating: Spectrum) -> Bands | None:
    """The vibration band and human band from the two spectra; None if nothing rises.

    The band is the run of bins around the largest excess (above the human band)
    where the vibrating density is at least :data:`RISE_RATIO` times the calm one
    and the excess is at least :data:`BAND_EDGE` of its peak; its edges are
    interpolated to the half-power crossing.
    """
    freq = calm.frequency
    human = human_band_top(calm)
    excess = vibrating.psd - calm.psd
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(calm.psd > 0, vibrating.psd / calm.psd, np.inf)
    ok = (freq > human) & (rise >= RISE_RATIO) & (excess > 0)
    if not ok.any():
        return None
    peak = int(np.argmax(np.where(ok, excess, -np.inf)))
    level = BAND_EDGE * excess[peak]
    lo = peak
    while lo - 1 >= 0 and ok[lo - 1] and excess[lo - 1] >= level:
        lo -= 1
    hi = peak
    while hi + 1 < freq.size and ok[hi + 1] and excess[hi + 1] >= level:
        hi += 1
    f_low = _edge(freq, excess, lo, lo - 1, level) if lo > 0 else float(freq[lo])
    f_high = _edge(freq, excess, hi, hi + 1, level) if hi + 1 < freq.size else float(freq[hi])
    f_low = max(f_low, human)
    return Bands(human, calm.noise_floor(), float(freq[peak]), f_low, f_high, float(rise[peak]))


# --------------------------------------------------------------------------- index statistics


@dataclass(frozen=True)
class Candidate:
    """The index statistics of one narrow window and deadband on the segments.

    Attributes
    ----------
    half_narrow : int
        ``h``: the narrow window is ``2h + 1`` samples.
    min_amplitude : float
        Deadband in signal units (0: off).
    calm_high : float
        :data:`CALM_PERCENTILE` of the calm segments' raw index.
    calm_max : float
        Largest raw index on the calm segments.
    vibrating_typical : float
        :data:`VIBRATING_PERCENTILE` of the vibrating segments' raw index.
    """

    half_narrow: int
    min_amplitude: float
    calm_high: float
    calm_max: float
    vibrating_typical: float

    @property
    def separation(self) -> float:
        """Typical vibrating index over the calm segment's high index."""
        if self.calm_high <= 0.0:
            return math.inf if self.vibrating_typical > 0 else 0.0
        return self.vibrating_typical / self.calm_high

    @property
    def separated(self) -> bool:
        """Whether V_min and V_max fit between the two with the margins."""
        return self.separation >= REQUIRED_SEPARATION


@dataclass(frozen=True)
class _Pieces:
    """The samples of the calm and vibrating segments, and the sample period."""

    calm: tuple[tuple[Segment, np.ndarray, np.ndarray], ...]
    vibrating: tuple[tuple[Segment, np.ndarray, np.ndarray], ...]
    ts: float


def _probe_config(wide: float, h: int, ts: float, min_amplitude: float) -> ObserverConfig:
    """A config measuring the raw index only: no rate limits (they come later)."""
    return ObserverConfig(
        wide_window=wide, narrow_window=2 * h * ts, scale=1.0, min_amplitude=min_amplitude
    )


def _settled(pieces, config: ObserverConfig, ts: float, scale: float):
    """Raw index (times ``scale``) after the first wide window of each piece; extrema steps."""
    values, steps = [], []
    skip = int(round(config.wide_window / ts))
    for _, t, y in pieces:
        result = observe(t, y, config, sample_period=ts)
        values.append(scale * result.index_raw[skip:])
        k = result.extrema_indices()
        steps.append(np.abs(np.diff(y[k])))
    return np.concatenate(values), np.concatenate(steps)


def _candidate(p: _Pieces, wide: float, h: int, d: float, scale: float):
    config = _probe_config(wide, h, p.ts, d)
    calm, calm_steps = _settled(p.calm, config, p.ts, scale)
    vib, vib_steps = _settled(p.vibrating, config, p.ts, scale)
    cand = Candidate(
        h,
        d,
        float(np.percentile(calm, CALM_PERCENTILE)),
        float(calm.max()),
        float(np.percentile(vib, VIBRATING_PERCENTILE)),
    )
    return cand, calm_steps, vib_steps


def _narrow_range(h_table: int, f_high: float, ts: float, w: int) -> list[int]:
    """``h`` from Table 1's up to a narrow window one period of ``f_high`` long."""
    h_max = max(h_table, min(int(math.floor(1.0 / (2.0 * f_high * ts))), w - 1))
    hs = np.unique(np.round(np.linspace(h_table, h_max, MAX_NARROW_CANDIDATES)).astype(int))
    return [int(h) for h in hs]


def _round2(x: float) -> float:
    """``x`` to two significant digits: a deadband a person can read and type."""
    if x <= 0:
        return 0.0
    return float(f"{x:.2g}")


def _deadbands(calm_steps: np.ndarray, vib_steps: np.ndarray) -> list[float]:
    """Deadbands to try: quantiles of the calm steps, well below the vibrating ones."""
    if calm_steps.size == 0 or vib_steps.size == 0:
        return []
    ceiling = float(np.median(vib_steps)) / MARGIN  # typical vibration pairs must still count
    found = {_round2(float(np.quantile(calm_steps, q))) for q in DEADBAND_QUANTILES}
    return sorted(d for d in found if 0 < d < ceiling)


@dataclass(frozen=True)
class _Search:
    """What the narrow-window and deadband searches found."""

    table1: Candidate
    longer: list[Candidate]
    deadband: list[Candidate]
    both: list[Candidate]


def _search(p: _Pieces, wide: float, h_table: int, f_high: float, scale: float) -> _Search:
    w = int(round(wide / p.ts))
    base, calm_steps, vib_steps = _candidate(p, wide, h_table, 0.0, scale)
    if base.separated:
        return _Search(base, [], [], [])
    longer = [
        _candidate(p, wide, h, 0.0, scale)[0] for h in _narrow_range(h_table, f_high, p.ts, w)[1:]
    ]
    deadband = [
        _candidate(p, wide, h_table, d, scale)[0] for d in _deadbands(calm_steps, vib_steps)
    ]
    both: list[Candidate] = []
    if not any(c.separated for c in longer + deadband) and longer:
        best = max(longer, key=lambda c: c.separation)
        _, calm_steps, vib_steps = _candidate(p, wide, best.half_narrow, 0.0, scale)
        both = [
            _candidate(p, wide, best.half_narrow, d, scale)[0]
            for d in _deadbands(calm_steps, vib_steps)
        ]
    return _Search(base, longer, deadband, both)


def _smallest_separated(cands: list[Candidate]) -> Candidate | None:
    return next((c for c in cands if c.separated), None)


def _best(cands: list[Candidate]) -> float:
    return max((c.separation for c in cands), default=0.0)


def _choose(s: _Search) -> tuple[Candidate | None, str]:
    """The candidate to use and which remedy it is: table1, narrow, deadband or both.

    A longer narrow window and a deadband are compared by the best separation
    each can reach; the one that separates better is used, with its smallest
    change that reaches :data:`REQUIRED_SEPARATION`.
    """
    if s.table1.separated:
        return s.table1, "table1"
    longer, deadband = _smallest_separated(s.longer), _smallest_separated(s.deadband)
    if longer and deadband:
        if _best(s.deadband) > _best(s.longer):
            return deadband, "deadband"
        return longer, "narrow"
    if longer or deadband:
        return (longer, "narrow") if longer else (deadband, "deadband")
    both = _smallest_separated(s.both)
    return (both, "both") if both else (None, "none")


# --------------------------------------------------------------------------- thresholds


def _thresholds(cand: Candidate, table: ObserverConfig) -> tuple[float, float]:
    """V_min and V_max: Table 1's where they keep the margins, else at the margin."""
    lowest_vmin = MARGIN * cand.calm_high
    highest_vmax = cand.vibrating_typical / MARGIN
    v_min = table.v_min if lowest_vmin <= table.v_min <= highest_vmax / MIN_RAMP else lowest_vmin
    v_max = table.v_max if MIN_RAMP * v_min <= table.v_max <= highest_vmax else highest_vmax
    return _round_sig(v_min, up=True), _round_sig(v_max, up=False)


def _round_sig(x: float, *, up: bool) -> float:
    """Three significant digits, rounded away from the side the margin protects."""
    if x <= 0:
        return x
    e = math.floor(math.log10(x)) - 2
    q = 10.0**e
    return float(f"{(math.ceil(x / q) if up else math.floor(x / q)) * q:.3g}")


def _rate_limits(table: ObserverConfig, v_max: float) -> tuple[float | None, float | None]:
    """``L_r, L_f``: Table 1's, in the index units of the fitted V_max, and fast enough.

    Table 1's limits are in the index units its thresholds assume, so they are
    scaled by ``v_max / V_max(Table 1)``; and ``L_r`` is raised, if need be, so
    the index can climb from 0 to ``v_max`` within :data:`RISE_WINDOWS` wide
    windows (Table 1's ``L_r = T_w lambda`` needs ``V_max / L_r = 1.5 / T_w =
    f_l / 2`` seconds: 10 s for a 20 Hz band). ``L_f`` keeps Table 1's ratio
    ``L_r / 20``.
    """
    if table.rise_limit is None or table.fall_limit is None:
        return table.rise_limit, table.fall_limit
    rise = table.rise_limit * v_max / table.v_max
    rise = max(rise, v_max / (RISE_WINDOWS * table.wide_window))
    if math.isclose(rise, table.rise_limit, rel_tol=1e-12):
        return table.rise_limit, table.fall_limit
    rise = _round_sig(rise, up=True)
    return rise, rise * table.fall_limit / table.rise_limit


def _fitted_config(cand: Candidate, table: ObserverConfig, ts: float, keep_tn: bool):
    v_min, v_max = _thresholds(cand, table)
    rise, fall = _rate_limits(table, v_max)
    narrow = table.narrow_window if keep_tn else 2 * cand.half_narrow * ts
    return table.replace(
        narrow_window=narrow,
        rise_limit=rise,
        fall_limit=fall,
        v_min=v_min,
        v_max=v_max,
        min_amplitude=cand.min_amplitude,
    )


# --------------------------------------------------------------------------- verification


@dataclass(frozen=True)
class Verification:
    """The tuned observer, rate limiter included, run on each segment from its start.

    Attributes
    ----------
    calm_peak_index : float
        Largest index on the calm segments.
    calm_alarm_s : float
        Seconds of calm segments with ``eta < 1`` (false alarms).
    delays_s : tuple of (float or None)
        Per vibrating segment, seconds from its start until ``eta < 1``; None: never.
    vibrating_peak_index : float
        Largest index on the vibrating segments.
    full_suppression_s : tuple of (float or None)
        Per vibrating segment, seconds from its start until the index reaches V_max.
    calm_index, vibrating_index : ndarray
        The raw index (eq. 6, with the tuned scale and deadband) after the first
        wide window of each segment: the distributions V_min and V_max are set against.
    """

    calm_peak_index: float
    calm_alarm_s: float
    delays_s: tuple[float | None, ...]
    vibrating_peak_index: float
    full_suppression_s: tuple[float | None, ...]
    calm_index: np.ndarray
    vibrating_index: np.ndarray


def _first_time(t: np.ndarray, hit: np.ndarray) -> float | None:
    k = np.flatnonzero(hit)
    return float(t[k[0]] - t[0]) if k.size else None


def verify(config: ObserverConfig, pieces: _Pieces) -> Verification:
    """Run ``config`` on each segment on its own and measure alarms and delays."""
    skip = int(round(config.wide_window / pieces.ts))
    calm_peak, alarm, calm_raw = 0.0, 0.0, []
    for _, t, y in pieces.calm:
        r = observe(t, y, config, sample_period=pieces.ts)
        calm_peak = max(calm_peak, float(r.index.max()))
        alarm += float(np.count_nonzero(r.eta < 1.0)) * pieces.ts
        calm_raw.append(r.index_raw[skip:])
    delays, full, vib_peak, vib_raw = [], [], 0.0, []
    for _, t, y in pieces.vibrating:
        r = observe(t, y, config, sample_period=pieces.ts)
        vib_peak = max(vib_peak, float(r.index.max()))
        delays.append(_first_time(t, r.eta < 1.0))
        full.append(_first_time(t, r.index >= config.v_max))
        vib_raw.append(r.index_raw[skip:])
    return Verification(
        calm_peak,
        alarm,
        tuple(delays),
        vib_peak,
        tuple(full),
        np.concatenate(calm_raw),
        np.concatenate(vib_raw),
    )


# --------------------------------------------------------------------------- the result


@dataclass(frozen=True)
class LogTuning:
    """A tuning from a log, with what it rests on; ``tuning`` is None if it failed.

    Attributes
    ----------
    segments : tuple of Segment
    calm_spectrum, vibrating_spectrum : Spectrum
    bands : Bands or None
        None when the vibrating spectrum rises nowhere above the calm one.
    table1 : Tuning or None
        Table 1 for the measured band.
    tuning : Tuning or None
        The tuning fitted to the data (None: the segments cannot be separated).
    chosen : Candidate or None
        The narrow window and deadband used.
    remedy : str
        ``table1`` (Table 1's T_n separates), ``narrow`` (longer T_n),
        ``deadband`` (min_amplitude), ``both`` or ``none``.
    best_longer, best_deadband : float
        Best separation a longer T_n / a deadband reached (0: not tried).
    table1_separation : float
        The separation with Table 1's narrow window and no deadband.
    verification : Verification or None
    changes : tuple of str
        What differs from Table 1, and why.
    problem : str or None
        Why no tuning was made.
    """

    segments: tuple[Segment, ...]
    calm_spectrum: Spectrum
    vibrating_spectrum: Spectrum
    bands: Bands | None
    table1: Tuning | None = None
    tuning: Tuning | None = None
    chosen: Candidate | None = None
    remedy: str = "none"
    best_longer: float = 0.0
    best_deadband: float = 0.0
    table1_separation: float = 0.0
    verification: Verification | None = None
    changes: tuple[str, ...] = ()
    problem: str | None = None

    @property
    def ok(self) -> bool:
        """Whether a tuning was made."""
        return self.tuning is not None

    def margins(self) -> tuple[float, float]:
        """``V_min / calm high index`` and ``vibrating typical index / V_max``."""
        assert self.tuning is not None and self.chosen is not None
        cfg, c = self.tuning.config, self.chosen
        calm = cfg.v_min / c.calm_high if c.calm_high > 0 else math.inf
        return calm, c.vibrating_typical / cfg.v_max

    def report_items(self) -> dict[str, object]:
        """The ``[report]`` table of the tuning file: flat, TOML-friendly values."""
        items: dict[str, object] = {
            "method": "tune --from: Table 1 for the measured band, fitted to the segments",
            "calm_segments": " ".join(s.label for s in self.segments if s.kind == "calm"),
            "vibrating_segments": " ".join(s.label for s in self.segments if s.kind == "vibrating"),
            "resolution_hz": self.calm_spectrum.resolution_hz,
        }
        if self.bands is not None:
            b = self.bands
            items.update(
                peak_hz=b.peak_hz,
                human_band_top_hz=b.human_top_hz,
                noise_floor=b.noise_floor,
                rise_at_peak=b.rise_at_peak,
            )
        if self.chosen is not None and self.tuning is not None:
            calm_margin, vib_margin = self.margins()
            items.update(
                remedy=self.remedy,
                calm_index_p99_5=self.chosen.calm_high,
                calm_index_max=self.chosen.calm_max,
                vibrating_index_median=self.chosen.vibrating_typical,
                separation=self.chosen.separation,
                calm_margin=calm_margin,
                vibrating_margin=vib_margin,
            )
        if self.verification is not None:
            v = self.verification
            items.update(calm_peak_index=v.calm_peak_index, calm_alarm_s=v.calm_alarm_s)
            known = [d for d in v.delays_s if d is not None]
            if known:
                items["detection_delay_s"] = max(known)
            items["detected_segments"] = f"{len(known)} of {len(v.delays_s)}"
        if self.changes:
            items["changes"] = "; ".join(self.changes)
        return items

    def to_text(self) -> str:
        """A report for people."""
        return _tuning_text(self)


def tune_from_signal(
    time: np.ndarray,
    value: np.ndarray,
    calm: Sequence[Segment],
    vibrating: Sequence[Segment],
    *,
    scale: float = 20.0,
    sample_period: float | None = None,
) -> LogTuning:
    """Tune the observer from calm and vibrating segments of one signal.

    Parameters
    ----------
    time, value : ndarray
        The log's samples (s, signal units), times strictly increasing.
    calm, vibrating : sequence of Segment
        At least one of each, seconds from the first sample, not overlapping.
    scale : float
        ``lambda`` (Table 1: 20).
    sample_period : float, optional
        ``T_s``; by default the median step of ``time``.

    Returns
    -------
    LogTuning
        With ``tuning`` None (and ``problem`` saying why) when the segments
        cannot be separated.

    Raises
    ------
    InputError
        On a missing kind of segment, a segment outside the log, or overlapping segments.
    DataError
        On a segment too short for its spectrum or for two wide windows.
    """
    if not calm or not vibrating:
        raise InputError("give at least one --calm and one --vibrating segment")
    segments = (*calm, *vibrating)
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    ts = median_period(time) if sample_period is None else float(sample_period)
    check_segments(segments, float(time[-1] - time[0]), ts)
    p = _pieces(time, value, segments, ts)
    _check_sizes(p)
    calm_spec, vib_spec = _spectra(p)
    bands = vibration_bands(calm_spec, vib_spec)
    result = LogTuning(segments, calm_spec, vib_spec, bands)
    if bands is None:
        return dataclasses.replace(
            result,
            problem=(
                f"the vibrating segments' spectrum nowhere rises {10 * math.log10(RISE_RATIO):.0f} "
                f"dB above the calm one above the human band (up to "
                f"{human_band_top(calm_spec):.3g} Hz): there is no vibration band to tune for"
            ),
        )
    table = tune_bands(bands.f_low_hz, bands.f_high_hz, scale=scale, rate=1.0 / ts)
    assert table.windows is not None
    _check_lengths(segments, table.config.wide_window)
    search = _search(p, table.config.wide_window, table.windows.half_narrow, bands.f_high_hz, scale)
    chosen, remedy = _choose(search)
    result = dataclasses.replace(
        result,
        table1=table,
        chosen=chosen,
        remedy=remedy,
        best_longer=_best(search.longer),
        best_deadband=_best(search.deadband),
        table1_separation=search.table1.separation,
    )
    if chosen is None:
        best = max(
            [search.table1, *search.longer, *search.deadband, *search.both],
            key=lambda c: c.separation,
        )
        return dataclasses.replace(result, problem=_inseparable(best))
    config = _fitted_config(chosen, table.config, ts, keep_tn=remedy in ("table1", "deadband"))
    windows = window_sizes(config.wide_window, config.narrow_window, ts)
    checked = verify(config, p)
    result = dataclasses.replace(
        result, verification=checked, changes=_changes(table.config, config, chosen, result)
    )
    missed = [seg.label for (seg, _, _), d in zip(p.vibrating, checked.delays_s) if d is None]
    if missed:
        return dataclasses.replace(
            result,
            problem=(
                f"with the fitted parameters eta never falls below 1 on --vibrating "
                f"{', '.join(missed)}: the tuning would not react to that vibration"
            ),
        )
    plain = Tuning(config, bands.f_low_hz, bands.f_high_hz, 1.0 / ts, windows)
    report = dataclasses.replace(result, tuning=plain).report_items()
    tuning = dataclasses.replace(plain, report=tuple(report.items()))
    return dataclasses.replace(result, tuning=tuning)


def _pieces(t: np.ndarray, y: np.ndarray, segments: Sequence[Segment], ts: float) -> _Pieces:
    calm, vib = [], []
    for seg in segments:
        sl = _slice(float(t[0]), seg, t)
        (calm if seg.kind == "calm" else vib).append((seg, t[sl], y[sl]))
    return _Pieces(tuple(calm), tuple(vib), ts)


def _check_sizes(p: _Pieces) -> None:
    for seg, _, y in (*p.calm, *p.vibrating):
        if y.size < MIN_NPERSEG:
            raise DataError(
                f"--{seg.kind} {seg.label} holds {y.size} samples; a segment needs "
                f"at least {MIN_NPERSEG} for a spectrum"
            )


def _check_lengths(segments: Sequence[Segment], wide: float) -> None:
    """Every segment must span :data:`MIN_WIDE_WINDOWS` wide windows (one fills it)."""
    need = MIN_WIDE_WINDOWS * wide
    for seg in segments:
        if seg.duration < need:
            raise DataError(
                f"--{seg.kind} {seg.label} lasts {seg.duration:g} s, shorter than "
                f"{MIN_WIDE_WINDOWS:g} wide windows ({need:.3g} s; T_w = {wide:.3g} s for "
                f"the measured band): the first wide window of a segment only fills it"
            )


def _spectra(p: _Pieces) -> tuple[Spectrum, Spectrum]:
    rate = 1.0 / p.ts
    return (
        segment_spectrum([y for _, _, y in p.calm], rate),
        segment_spectrum([y for _, _, y in p.vibrating], rate),
    )


def _inseparable(best: Candidate) -> str:
    return (
        f"the calm and vibrating segments cannot be separated: at best (narrow window "
        f"{2 * best.half_narrow + 1} samples, min_amplitude {best.min_amplitude:g}) the "
        f"vibrating segments' median index is {best.separation:.2f} times the calm "
        f"segments' {CALM_PERCENTILE:g}th percentile, and a tuning needs "
        f"{REQUIRED_SEPARATION:.2f} (V_min {MARGIN:g}x above calm, V_max {MARGIN:g}x below "
        f"vibrating, V_max >= {MIN_RAMP:g} V_min); check the segments or observe another "
        f"signal"
    )


def _changes(
    table: ObserverConfig, config: ObserverConfig, c: Candidate, r: LogTuning
) -> tuple[str, ...]:
    """What the data changed in Table 1's parameters, and why, in words."""
    out: list[str] = []
    if r.remedy in ("narrow", "both"):
        out.append(
            f"narrow_window {table.narrow_window:.4g} -> {config.narrow_window:.4g} s: "
            f"with Table 1's, calm noise extrema put the calm index within "
            f"{r.table1_separation:.2f}x of the vibrating one; the longer window "
            f"separates them {c.separation:.2f}x"
        )
    if r.remedy in ("deadband", "both"):
        out.append(
            f"min_amplitude 0 -> {config.min_amplitude:g}: calm extrema closer than it "
            f"are noise; a deadband separates better ({r.best_deadband:.2f}x at best) "
            f"than a longer narrow window ({r.best_longer:.2f}x at best)"
        )
    elif r.remedy == "narrow" and r.best_deadband > 0:
        out.append(
            f"no min_amplitude: a longer narrow window separates better "
            f"({r.best_longer:.2f}x at best) than a deadband ({r.best_deadband:.2f}x)"
        )
    if config.v_min != table.v_min:
        out.append(
            f"v_min {table.v_min:g} -> {config.v_min:g}: {MARGIN:g}x the calm index's "
            f"{CALM_PERCENTILE:g}th percentile ({c.calm_high:.3g})"
        )
    if config.v_max != table.v_max:
        out.append(
            f"v_max {table.v_max:g} -> {config.v_max:g}: the vibrating index's median "
            f"({c.vibrating_typical:.3g}) over {MARGIN:g}, or {MIN_RAMP:g} v_min"
        )
    if config.rise_limit != table.rise_limit:
        out.append(
            f"rise_limit {table.rise_limit:.4g} -> {config.rise_limit:.4g} and "
            f"fall_limit {table.fall_limit:.4g} -> {config.fall_limit:.4g} (L_r/20 as in "
            f"Table 1): scaled with v_max and fast enough to reach it within "
            f"{RISE_WINDOWS:g} wide windows"
        )
    return tuple(out)


# --------------------------------------------------------------------------- text


def _delay_text(d: float | None) -> str:
    return "never" if d is None else f"{d:.3g} s"


def _tuning_text(r: LogTuning) -> str:
    lines = [
        f"calm: {' '.join(s.label for s in r.segments if s.kind == 'calm')}   "
        f"vibrating: {' '.join(s.label for s in r.segments if s.kind == 'vibrating')}   "
        f"(s from the start of the log)",
        f"spectral resolution {r.calm_spectrum.resolution_hz:.3g} Hz",
    ]
    b = r.bands
    if b is not None:
        lines += [
            f"human band: up to {b.human_top_hz:.3g} Hz; calm noise floor "
            f"{b.noise_floor:.3g} (units^2/Hz)",
            f"vibration band: {b.f_low_hz:.3g} to {b.f_high_hz:.3g} Hz, peak "
            f"{b.peak_hz:.3g} Hz, {10 * math.log10(b.rise_at_peak):.0f} dB above calm",
        ]
    if r.table1 is not None:
        t = r.table1.config
        lines.append(
            f"Table 1: T_w {t.wide_window:.4g} s, T_n {t.narrow_window:.4g} s, "
            f"V_min {t.v_min:g}, V_max {t.v_max:g}; separation "
            f"{r.table1_separation:.3g}x (needed {REQUIRED_SEPARATION:.3g}x)"
        )
    if r.tuning is None:
        lines.append(f"no tuning: {r.problem}")
        return "\n".join(lines) + "\n"
    c, cfg = r.chosen, r.tuning.config
    assert c is not None and r.verification is not None
    calm_m, vib_m = r.margins()
    v = r.verification
    lines += [
        f"chosen: {_REMEDY[r.remedy]} (T_n {cfg.narrow_window:.4g} s, min_amplitude "
        f"{cfg.min_amplitude:g}); separation {c.separation:.3g}x",
        f"calm index: {CALM_PERCENTILE:g}th percentile {c.calm_high:.3g}, max {c.calm_max:.3g};"
        f" V_min {cfg.v_min:g} is {calm_m:.2f}x above",
        f"vibrating index: median {c.vibrating_typical:.3g}; V_max {cfg.v_max:g} is "
        f"{vib_m:.2f}x below",
        f"with the rate limiter: calm peak {v.calm_peak_index:.3g}, eta < 1 for "
        f"{v.calm_alarm_s:.3g} s of calm; detection delay "
        f"{', '.join(_delay_text(d) for d in v.delays_s)}; V_max reached after "
        f"{', '.join(_delay_text(d) for d in v.full_suppression_s)}",
    ]
    lines += (
        ["changed from Table 1:"] + [f"  {x}" for x in r.changes]
        if r.changes
        else ["nothing changed from Table 1"]
    )
    return "\n".join(lines) + "\n"


_REMEDY = {
    "table1": "Table 1's narrow window",
    "narrow": "a longer narrow window",
    "deadband": "an amplitude deadband",
    "both": "a longer narrow window and a deadband",
}


# --------------------------------------------------------------------------- survey

#: Peaks listed are at least this prominent (dB) in the log's spectrum.
PEAK_PROMINENCE_DB = 6.0
#: Peaks listed stand at least this far (dB) above the noise floor.
PEAK_ABOVE_FLOOR_DB = 10.0
#: Most peaks listed.
MAX_PEAKS = 5
#: Frames (s) over which the survey measures vibration-band power in time.
SURVEY_FRAME_S = 0.5
#: A frame is vibrating when its band power exceeds the quietest frames' by this factor.
VIBRATING_FRAME_RATIO = 10.0
#: A frame is calm when its band power is within this factor of the quietest frames'.
CALM_FRAME_RATIO = 3.0


@dataclass(frozen=True)
class Peak:
    """A peak of a spectrum.

    Attributes
    ----------
    frequency_hz : float
    density : float
        Signal units squared per Hz.
    above_floor_db : float
        Height above the noise floor.
    prominence_db : float
        Height above the surrounding spectrum (:func:`scipy.signal.find_peaks`).
    """

    frequency_hz: float
    density: float
    above_floor_db: float
    prominence_db: float


@dataclass(frozen=True)
class LogSurvey:
    """What a log shows without segments: spectrum, peaks, a band and segments to try.

    Attributes
    ----------
    spectrum : Spectrum
        The whole log's Welch spectrum.
    noise_floor : float
    peaks : tuple of Peak
        The most prominent peaks, strongest first.
    band : tuple of float or None
        ``(f_l, f_h)``: half-power edges of the strongest peak above
        :data:`HUMAN_MAX_HZ`; None if there is none.
    calm, vibrating : Segment or None
        The longest stretches whose power in ``band`` is low / high: segments to try.
    duration_s : float
    signal_name : str or None
        The signal's column, for the command the report suggests.
    """

    spectrum: Spectrum
    noise_floor: float
    peaks: tuple[Peak, ...]
    band: tuple[float, float] | None
    calm: Segment | None
    vibrating: Segment | None
    duration_s: float
    signal_name: str | None = None

    def to_text(self, source: str = "LOG") -> str:
        """A report for people, ending with the command to run next."""
        lines = [
            f"log: {self.duration_s:g} s; spectral resolution "
            f"{self.spectrum.resolution_hz:.3g} Hz; noise floor {self.noise_floor:.3g} "
            f"(units^2/Hz, RMS {math.sqrt(self.noise_floor * self.spectrum.frequency[-1]):.3g})"
        ]
        lines.append("spectrum peaks:" if self.peaks else "spectrum peaks: none")
        lines += [
            f"  {p.frequency_hz:7.3g} Hz  {p.above_floor_db:5.1f} dB above the floor, "
            f"prominence {p.prominence_db:.1f} dB"
            for p in self.peaks
        ]
        if self.band is None:
            lines.append(f"suggested band: none (no peak above {HUMAN_MAX_HZ:g} Hz)")
        else:
            lines.append(
                f"suggested band: --fl {self.band[0]:.3g} --fh {self.band[1]:.3g} "
                f"(half-power edges of the strongest peak above "
                f"{HUMAN_MAX_HZ:g} Hz; the human band is below it)"
            )
        lines.append(
            "to tune from the data, mark a segment of normal use and one with "
            "vibration (seconds from the start of the log):"
        )
        calm = self.calm.label if self.calm else "T0:T1"
        vib = self.vibrating.label if self.vibrating else "T2:T3"
        hint = "" if self.calm and self.vibrating else "  (no clear segments found)"
        signal = f" --signal {shlex.quote(self.signal_name)}" if self.signal_name else ""
        lines.append(
            f"  vibtool tune --from {shlex.quote(source)}{signal} --calm {calm} "
            f"--vibrating {vib}{hint}"
        )
        return "\n".join(lines) + "\n"


def _peaks(spec: Spectrum, floor: float) -> tuple[Peak, ...]:
    from scipy.signal import find_peaks

    db = 10.0 * np.log10(np.maximum(spec.psd, np.finfo(float).tiny))
    found, props = find_peaks(db, prominence=PEAK_PROMINENCE_DB)
    order = np.argsort(props["prominences"])[::-1][:MAX_PEAKS]
    peaks = [
        Peak(
            float(spec.frequency[k]),
            float(spec.psd[k]),
            float(db[k] - 10.0 * math.log10(floor)) if floor > 0 else math.inf,
            float(props["prominences"][i]),
        )
        for i, k in ((i, found[i]) for i in order)
    ]
    peaks = [p for p in peaks if p.above_floor_db >= PEAK_ABOVE_FLOOR_DB]
    return tuple(sorted(peaks, key=lambda p: p.density, reverse=True))


def _half_power_band(spec: Spectrum, k: int, floor: float) -> tuple[float, float]:
    excess = spec.psd - floor
    level = BAND_EDGE * excess[k]
    lo, hi = k, k
    while lo - 1 > 0 and excess[lo - 1] >= level:
        lo -= 1
    while hi + 1 < excess.size and excess[hi + 1] >= level:
        hi += 1
    f = spec.frequency
    low = _edge(f, excess, lo, lo - 1, level) if lo > 0 else float(f[lo])
    high = _edge(f, excess, hi, hi + 1, level) if hi + 1 < f.size else float(f[hi])
    return low, high


def _longest_run(mask: np.ndarray) -> tuple[int, int] | None:
    """``(first, end)`` of the longest run of True in ``mask``; None if there is none."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if starts.size == 0:
        return None
    i = int(np.argmax(ends - starts))
    return int(starts[i]), int(ends[i])


def _suggest_segments(y: np.ndarray, rate: float, band: tuple[float, float]):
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

    The suggested band is the half-power width of the strongest peak above
    :data:`HUMAN_MAX_HZ`; the suggested segments are the longest stretches
    (in :data:`SURVEY_FRAME_S` frames) whose power in that band is near the
    quietest frames' (calm) or :data:`VIBRATING_FRAME_RATIO` times above it.

    Raises
    ------
    DataError
        If the log holds fewer than :data:`MIN_NPERSEG` samples.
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
    peaks = _peaks(spec, floor)
    above = [p for p in peaks if p.frequency_hz > HUMAN_MAX_HZ]
    band = calm = vib = None
    if above:
        k = int(np.argmin(np.abs(spec.frequency - above[0].frequency_hz)))
        band = _half_power_band(spec, k, floor)
        calm, vib = _suggest_segments(value, 1.0 / ts, band)
    return LogSurvey(spec, floor, peaks, band, calm, vib, float(time[-1] - time[0]))


# --------------------------------------------------------------------------- logs and files


def tune_from_log(
    source: str,
    request: SignalRequest,
    calm: Sequence[str] = (),
    vibrating: Sequence[str] = (),
    *,
    scale: float = 20.0,
) -> LogTuning | LogSurvey:
    """Read one signal of a log and tune from its segments, or survey it without any.

    ``calm`` and ``vibrating`` are ``T0:T1`` texts (seconds from the start of
    the log); with neither, the log is surveyed (:func:`survey_signal`).

    Raises
    ------
    InputError
        On an unparseable segment, only one kind of segment, or an unreadable log.
    DataError
        On unusable samples or segments (see :func:`tune_from_signal`).
    """
    from ..readers import read_signal

    calm_segs = [parse_segment(text, "calm") for text in calm]
    vib_segs = [parse_segment(text, "vibrating") for text in vibrating]
    if bool(calm_segs) != bool(vib_segs):
        raise InputError(
            "give both --calm and --vibrating segments (or neither, to see what the log shows)"
        )
    signal = read_signal(source, request)
    ts = 1.0 / request.rate if signal.time_name is None and request.rate else None
    if not calm_segs:
        survey = survey_signal(signal.time, signal.value, sample_period=ts)
        return dataclasses.replace(survey, signal_name=signal.name)
    return tune_from_signal(
        signal.time, signal.value, calm_segs, vib_segs, scale=scale, sample_period=ts
    )


@dataclass(frozen=True)
class TuneOutputs:
    """Where ``tune --from`` writes: the tuning (and its format) and the figure."""

    fmt: str
    output: Path | None = None
    plot: Path | None = None
    overwrite: bool = False

    def files(self) -> dict[str, Path]:
        """Output files by role."""
        roles = {"output": self.output, "plot": self.plot}
        return {role: path for role, path in roles.items() if path is not None}


def plan_tune_outputs(
    source: str,
    *,
    output: str | None,
    plot: str | None,
    fmt: str | None,
    overwrite: bool,
    segments: bool,
) -> TuneOutputs:
    """Check every output of ``tune --from`` before any work.

    Raises
    ------
    InputError
        On an existing file (without ``overwrite``), a missing folder, a figure
        suffix that is no format, an output that is the input or the other
        output, or ``--output`` without segments (there is nothing to write).
    ConfigError
        When ``fmt`` contradicts the output's suffix.
    """
    from ..outputs.plotting import plot_format
    from .table1 import tuning_format

    if output is not None and not segments:
        raise InputError(
            "--output needs --calm and --vibrating segments: without them "
            "there is no tuning to write"
        )
    if plot is not None:
        plot_format(plot)
    plan = TuneOutputs(
        tuning_format(output, fmt),
        Path(output) if output else None,
        Path(plot) if plot else None,
        overwrite,
    )
    inp = None if source == "-" else Path(source).resolve()
    for role, path in plan.files().items():
        check_output_path(path, overwrite=overwrite)
        if path.resolve() == inp:
            raise InputError(f"the {role} file {str(path)!r} is the input; choose another path")
    if plan.output and plan.plot and plan.output.resolve() == plan.plot.resolve():
        raise InputError(f"--output and --plot are both {str(plan.output)!r}")
    return plan


def tuning_text(result: LogTuning, fmt: str) -> str:
    """The tuning file's text (TOML or JSON, as ``tune --fl --fh`` writes, plus the report)."""
    assert result.tuning is not None
    return result.tuning.to_toml() if fmt == "toml" else result.tuning.to_json()


def write_tune_outputs(result: LogTuning | LogSurvey, plan: TuneOutputs) -> list[Path]:
    """Write the tuning and the figure, all or nothing; return the paths written.

    Nothing is written for a failed tuning (no tuning that would not work, and
    no figure: its run did not succeed). A survey writes only its figure.
    """
    from ..outputs.plotting import plot_format
    from .plot import plot_log_tuning, plot_survey

    if isinstance(result, LogTuning) and not result.ok:
        return []
    files = plan.files()
    if isinstance(result, LogSurvey):
        files.pop("output", None)
    with atomic_outputs(files, overwrite=plan.overwrite) as temps:
        if "output" in temps:
            assert isinstance(result, LogTuning)
            temps["output"].write_text(tuning_text(result, plan.fmt), encoding="utf-8")
        if "plot" in temps:
            fig = plot_survey(result) if isinstance(result, LogSurvey) else plot_log_tuning(result)
            fig.savefig(temps["plot"], format=plot_format(files["plot"]))
    return list(files.values())
