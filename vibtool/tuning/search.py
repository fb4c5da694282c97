"""Steps 3 and 4 of :mod:`.fromlog`: a labelled log's segments, the narrow window and
deadband that separate the calm index from the vibrating one, thresholds and limits.

Each :class:`Candidate` is the raw index (no rate limits) of one narrow window and
deadband, from one observer pass over the whole log read on the segments, so the
windows at a segment's start hold what came before it, as they will when the
tuning runs. :func:`search` tries Table 1's narrow window, longer ones (up to
:data:`LONGEST_NARROW_PERIODS` periods of ``f_h``), deadbands drawn from the calm
segments' extremum-to-extremum steps, and both; :func:`choose` keeps the best.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, DataError, arg, number
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.rounding import significant
from ..series.segments import Segment
from .spectra import MIN_NPERSEG

#: The shortest segment, in seconds: a quarter of a second holds a few periods of any
#: vibration above the human band (2 Hz), and its spectrum resolves 4 Hz ...
MIN_SEGMENT_S = 0.25
#: One segment with its times (s) and values.
Piece = tuple[Segment, np.ndarray, np.ndarray]


def least_length(sample_period: float) -> float:
    """The shortest segment (s) a log sampled every ``sample_period`` can use.

    :data:`MIN_SEGMENT_S`, or :data:`~vibtool.tuning.spectra.MIN_NPERSEG` samples if
    that is longer (a slow log): both known before any tuning, so the least length
    does not move with the band the segments will show.
    """
    return max(MIN_SEGMENT_S, MIN_NPERSEG * sample_period)


@dataclass(frozen=True)
class SegmentSamples:
    """The samples of the calm and vibrating segments (each with its times and values)."""

    calm: tuple[Piece, ...]
    vibrating: tuple[Piece, ...]
    sample_period: float


def segment_samples(
    time: np.ndarray, value: np.ndarray, segments: Sequence[Segment], sample_period: float
) -> SegmentSamples:
    """Cut each segment's samples, ``start`` to ``end`` included, out of a log."""
    t0 = float(time[0])
    calm: list[Piece] = []
    vibrating: list[Piece] = []
    for seg in segments:
        lo = int(np.searchsorted(time, t0 + seg.start, side="left"))
        hi = int(np.searchsorted(time, t0 + seg.end, side="right"))
        (calm if seg.kind == "calm" else vibrating).append((seg, time[lo:hi], value[lo:hi]))
    return SegmentSamples(tuple(calm), tuple(vibrating), sample_period)


def check_sizes(samples: SegmentSamples) -> None:
    """DataError, naming the least length, on a segment shorter than :func:`least_length`."""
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
    """A whole log with its segments as masks: what one observer pass is judged on."""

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
    """A log and its segments (seconds from the first sample) as :class:`LabelledLog`."""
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
#: Quantiles of the calm segment's extremum-to-extremum steps tried as deadbands ...
DEADBAND_QUANTILES = (0.5, 0.75, 0.9, 0.95, 0.99)
#: ... and multiples of the largest calm step, for noise that another recording of the
#: same kind may carry a little larger.
DEADBAND_MULTIPLES = (1.0, 1.25, 1.5)


@dataclass(frozen=True)
class Candidate:
    """The index statistics of one narrow window (``2h + 1`` samples) and deadband.

    ``calm_high`` is :data:`CALM_PERCENTILE` of the calm segments' raw index, and at
    least the index one extremum pair just past the deadband gives across a whole
    wide window (``lambda d / T_w``): a calm stretch where the deadband rejected
    every pair says the calm index is below that, not that it is 0.
    ``vibrating_typical`` is :data:`VIBRATING_PERCENTILE` of the vibrating ones'.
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


def _steps(value: np.ndarray, k: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Extremum-to-extremum steps of consecutive extrema both inside a mask."""
    both = inside[k[:-1]] & inside[k[1:]]
    return np.abs(np.diff(value[k]))[both]


def _candidate(
    logs: Sequence[LabelledLog], wide: float, h: int, d: float, scale: float
) -> tuple[Candidate, np.ndarray, np.ndarray]:
    ts = logs[0].sample_period
    # the raw index only: the rate limits come later
    probe = ObserverConfig(wide_window=wide, narrow_window=2 * h * ts, scale=1.0, min_amplitude=d)
    calm, vib, calm_steps, vib_steps = [], [], [], []
    for log in logs:  # one pass over each whole log
        result = observe(log.time, log.value, probe, sample_period=ts)
        raw = scale * result.index_raw
        calm.append(raw[log.settled_calm(wide)])
        vib.append(raw[log.responding(wide)])
        k = result.extrema_indices()
        calm_steps.append(_steps(log.value, k, log.calm))
        vib_steps.append(_steps(log.value, k, log.vibrating))
    calm_raw, vib_raw = np.concatenate(calm), np.concatenate(vib)
    cand = Candidate(
        h,
        d,
        max(float(np.percentile(calm_raw, CALM_PERCENTILE)), scale * d / wide),
        float(calm_raw.max()),
        float(np.percentile(vib_raw, VIBRATING_PERCENTILE)),
    )
    return cand, np.concatenate(calm_steps), np.concatenate(vib_steps)


#: The longest narrow window tried, in periods of f_h: a sine at f_h keeps its peaks alone
#: in a centred window up to two periods long; 1.5 leaves room for noise on it.
LONGEST_NARROW_PERIODS = 1.5


def _narrow_range(h_table: int, f_high: float, ts: float, w: int) -> list[int]:
    """``h`` from Table 1's up to a narrow window :data:`LONGEST_NARROW_PERIODS` of ``f_high``."""
    longest = LONGEST_NARROW_PERIODS / (2.0 * f_high * ts)
    h_max = max(h_table, min(int(math.floor(longest)), w - 1))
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
    # the larger half of the vibration's pairs must still count, with the margin
    ceiling = float(np.quantile(vib_steps, 0.75)) / MARGIN
    found = {_round2(float(np.quantile(calm_steps, q))) for q in DEADBAND_QUANTILES}
    found |= {_round2(m * float(calm_steps.max())) for m in DEADBAND_MULTIPLES}
    return sorted(d for d in found if 0 < d < ceiling)


@dataclass(frozen=True)
class Search:
    """What the searches found: Table 1's window, longer ones, deadbands, and both."""

    table1: Candidate
    longer: list[Candidate]
    deadband: list[Candidate]
    both: list[Candidate]

    def best(self) -> Candidate:
        """The candidate that separates best of all those tried."""
        every = [self.table1, *self.longer, *self.deadband, *self.both]
        return max(every, key=lambda c: c.separation)


def search(
    logs: Sequence[LabelledLog], wide_window: float, half_narrow: int, f_high: float, scale: float
) -> Search:
    """Measure the index for Table 1's narrow window and, if it does not separate, remedies."""
    p, wide = logs, wide_window
    ts = logs[0].sample_period
    w = int(round(wide / ts))
    base, calm_steps, vib_steps = _candidate(p, wide, half_narrow, 0.0, scale)
    if base.separated:
        return Search(base, [], [], [])
    longer, steps = [], {}
    for h in _narrow_range(half_narrow, f_high, ts, w)[1:]:
        cand, calm_h, vib_h = _candidate(p, wide, h, 0.0, scale)
        longer.append(cand)
        steps[h] = (calm_h, vib_h)
    deadband = [
        _candidate(p, wide, half_narrow, d, scale)[0] for d in _deadbands(calm_steps, vib_steps)
    ]
    both = [
        _candidate(p, wide, h, d, scale)[0]
        for h, (calm_h, vib_h) in steps.items()
        for d in _deadbands(calm_h, vib_h)
    ]
    return Search(base, longer, deadband, both)


def best_separation(cands: list[Candidate]) -> float:
    """The best separation among ``cands`` (0 when nothing was tried)."""
    return max((c.separation for c in cands), default=0.0)


def choose(s: Search) -> tuple[Candidate | None, str]:
    """The candidate to use (None: nothing separates) and its remedy.

    Table 1's narrow window when it separates (``table1``). Otherwise the candidate
    that separates best, of a longer narrow window, a deadband or both (``narrow``,
    ``deadband``, ``both``): a wider separation leaves room on both sides for another
    recording, whose calm noise may be a little larger and whose vibration a little
    weaker.
    """
    if s.table1.separated:
        return s.table1, "table1"
    separated = [c for c in (*s.longer, *s.deadband, *s.both) if c.separated]
    if not separated:
        return None, "none"
    # the best separation; among equals the smallest change: narrow window, then deadband
    best = max(separated, key=lambda c: (c.separation, -c.half_narrow, -c.min_amplitude))
    if best in s.longer:
        return best, "narrow"
    return best, ("deadband" if best in s.deadband else "both")


#: The rise limit lets the index reach V_max within this many wide windows.
RISE_WINDOWS = 0.25


def thresholds(cand: Candidate, table: ObserverConfig) -> tuple[float, float]:
    """V_min and V_max: Table 1's where they keep the margins, else centred between the data.

    Centred: ``V_max = MIN_RAMP V_min`` and both the same factor from the data,
    ``V_min / calm_high = vibrating_typical / V_max``, so another recording has as
    much room for louder calm noise as for weaker vibration. Three significant
    digits, rounded away from the margin.
    """
    lowest_vmin = MARGIN * cand.calm_high
    highest_vmax = cand.vibrating_typical / MARGIN
    if lowest_vmin <= table.v_min and MIN_RAMP * table.v_min <= table.v_max <= highest_vmax:
        return table.v_min, table.v_max
    room = math.sqrt(cand.vibrating_typical / (MIN_RAMP * cand.calm_high))
    v_min = _round_sig(cand.calm_high * room, up=True)
    return v_min, _round_sig(MIN_RAMP * v_min, up=True)


def _round_sig(x: float, *, up: bool) -> float:
    """Three significant digits, rounded away from the side the margin protects."""
    if not x >= sys.float_info.min:  # zero, or subnormal: 10**e below would be 0
        return x
    e = math.floor(math.log10(x)) - 2
    q = 10.0**e
    return float(f"{(math.ceil(x / q) if up else math.floor(x / q)) * q:.3g}")


def rate_limits(table: ObserverConfig, v_max: float) -> tuple[float | None, float | None]:
    """``L_r, L_f``: Table 1's, in the index units of the fitted V_max, and fast enough.

    Table 1's limits are in the index units its thresholds assume, so they are
    scaled by ``v_max / V_max(Table 1)``; and ``L_r`` is raised, if need be, so the
    index can climb from 0 to ``v_max`` within :data:`RISE_WINDOWS` wide windows
    (Table 1's ``L_r = T_w lambda`` needs ``V_max / L_r = 1.5 / T_w = f_l / 2``
    seconds: 10 s for a 20 Hz band). ``L_f`` keeps Table 1's ratio ``L_r / 20``.
    """
    if table.rise_limit is None or table.fall_limit is None:
        return table.rise_limit, table.fall_limit
    rise = table.rise_limit * v_max / table.v_max
    rise = max(rise, v_max / (RISE_WINDOWS * table.wide_window))
    if math.isclose(rise, table.rise_limit, rel_tol=1e-12):
        return table.rise_limit, table.fall_limit
    rise = _round_sig(rise, up=True)
    return rise, rise * table.fall_limit / table.rise_limit


def recovery_limits(v_min: float, v_max: float, recovery: float) -> tuple[float, float]:
    """``V_sat`` and ``L_f`` that bring the index from ``V_sat`` back to ``V_min`` in ``recovery``.

    ``V_sat = V_max + (V_max - V_min)``: the index can go one ramp beyond full
    suppression, so a strong vibration holds ``eta = eta_min`` through short dips,
    but no further, so that it comes back within ``recovery`` seconds once the raw
    index has fallen to ``V_min``: ``L_f = (V_sat - V_min) / recovery``.
    """
    saturation = significant(2.0 * v_max - v_min)
    return saturation, significant((saturation - v_min) / recovery)


#: The index's calm and vibrating figures a tuning is fitted to lie within these, or the
#: thresholds and limits made from them underflow or overflow a double.
INDEX_RANGE = (1e-100, 1e100)


def _check_index_scale(cand: Candidate, table: ObserverConfig) -> None:
    """Refuse a scale that puts the log's index where no tuning can be fitted."""
    low, high = cand.calm_high, cand.vibrating_typical
    if 0 < low < INDEX_RANGE[0] or not INDEX_RANGE[0] <= high <= INDEX_RANGE[1]:
        raise ConfigError(
            f"with {arg('scale', table.scale)} this log's index is {number(low)} when calm "
            f"and {number(high)} when vibrating, beyond what a tuning can hold "
            f"({number(INDEX_RANGE[0])} to {number(INDEX_RANGE[1])}); leave out "
            f"{arg('scale')} (Table 1's) or give one nearer 1"
        )


def fitted_config(
    cand: Candidate,
    table: ObserverConfig,
    sample_period: float,
    *,
    keep_narrow: bool,
    recovery: float,
) -> ObserverConfig:
    """Table 1's parameters with the chosen narrow window, deadband, thresholds and limits.

    ``keep_narrow`` keeps Table 1's narrow window rather than ``2 h T_s``. Every value
    to six significant digits, so the file written and the parameters judged are
    the same.
    """
    _check_index_scale(cand, table)
    v_min, v_max = thresholds(cand, table)
    rise, _ = rate_limits(table, v_max)
    saturation, fall = recovery_limits(v_min, v_max, recovery)
    narrow = table.narrow_window if keep_narrow else 2 * cand.half_narrow * sample_period
    return table.replace(
        wide_window=significant(table.wide_window),
        narrow_window=significant(narrow),
        rise_limit=None if rise is None else significant(rise),
        fall_limit=fall,
        saturation=saturation,
        v_min=v_min,
        v_max=v_max,
        min_amplitude=cand.min_amplitude,
    )
