"""``tune --from``'s fit: the narrow window, deadband, thresholds and limits (docs/tuning.md)."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, DataError, arg, number
from ..observer.config import ObserverConfig, significant
from ..observer.offline import observe
from ..series.segments import Segment
from .spectra import MIN_NPERSEG

#: The shortest segment, in seconds: a quarter of a second holds a few periods of any
#: vibration above the human band (2 Hz), and its spectrum resolves 4 Hz ...
MIN_SEGMENT_S = 0.25


def least_length(sample_period: float) -> float:
    """The shortest segment (s): known before any tuning, so it does not move with the band."""
    return max(MIN_SEGMENT_S, MIN_NPERSEG * sample_period)


def inside(since: np.ndarray, seg: Segment, ts: float) -> np.ndarray:
    """The samples (``since`` the first, s) of one segment, its start and end included."""
    return (since >= seg.start - 1e-9 * ts) & (since <= seg.end + 1e-9 * ts)


@dataclass(frozen=True)
class LabelledLog:
    """A whole log with its segments as masks: what one observer pass is judged on."""

    time: np.ndarray
    value: np.ndarray
    segments: tuple[Segment, ...]
    sample_period: float

    def mask(self, seg: Segment) -> np.ndarray:
        return inside(self.time - self.time[0], seg, self.sample_period)

    def of_kind(self, kind: str) -> np.ndarray:
        """The samples of every segment of one kind."""
        found = np.zeros(self.time.size, bool)
        for seg in self.segments:
            if seg.kind == kind:
                found |= self.mask(seg)
        return found

    def pieces(self, kind: str) -> list[np.ndarray]:
        return [self.value[self.mask(s)] for s in self.segments if s.kind == kind]

    def check_sizes(self) -> None:
        """DataError, naming the least length, on a segment shorter than :func:`least_length`."""
        ts = self.sample_period
        need = least_length(ts)
        for seg in self.segments:
            size = int(np.count_nonzero(self.mask(seg)))
            # a segment of N samples is spoken of as N T_s long
            if size * ts < need * (1 - 1e-9):
                raise DataError(
                    f"{arg(seg.kind)} {seg.label} holds {size} samples ({number(size * ts)} s); "
                    f"a segment needs at least {number(need)} s (the larger of {MIN_SEGMENT_S:g} "
                    f"s and {MIN_NPERSEG} samples). Several short segments of a kind add up: "
                    f"give each one with its own {arg(seg.kind)}"
                )

    def _shifted(self, kind: str, shift: Callable[[Segment], tuple[float, float]]) -> np.ndarray:
        """The segments of one kind with their start and end moved by ``shift`` (none left: as they are)."""
        since = self.time - self.time[0]
        found = np.zeros(since.size, bool)
        for seg in self.segments:
            if seg.kind == kind:
                start, end = shift(seg)
                found |= (since >= seg.start + start) & (since <= seg.end + end)
        return found if found.any() else self.of_kind(kind)

    def settled_calm(self, wide_window: float) -> np.ndarray:
        """Calm samples whose wide window holds no burst's tail (a short segment's second half)."""
        return self._shifted("calm", lambda seg: (min(wide_window, seg.duration / 2), 0.0))

    def responding(self, wide_window: float) -> np.ndarray:
        """The vibrating segments half a wide window later, where the window is half full of them."""
        return self._shifted("vibrating", lambda seg: (wide_window / 2, wide_window / 2))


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
    """The raw index on the segments for one narrow window (``2h + 1`` samples) and deadband."""

    half_narrow: int
    min_amplitude: float
    calm_percentile: float
    calm_max: float
    calm_floor: float
    vibrating_typical: float

    @property
    def calm_high(self) -> float:
        """The calm index the thresholds keep clear of: a deadband that rejected every calm
        pair says the index is below the floor, not that it is 0."""
        return max(self.calm_percentile, self.calm_floor)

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


def _steps(value: np.ndarray, k: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Extremum-to-extremum steps of consecutive extrema both inside a mask."""
    both = mask[k[:-1]] & mask[k[1:]]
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
        calm_steps.append(_steps(log.value, k, log.of_kind("calm")))
        vib_steps.append(_steps(log.value, k, log.of_kind("vibrating")))
    calm_raw, vib_raw = np.concatenate(calm), np.concatenate(vib)
    cand = Candidate(
        h,
        d,
        float(np.percentile(calm_raw, CALM_PERCENTILE)),
        float(calm_raw.max()),
        scale * d / wide,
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


def _deadbands(calm_steps: np.ndarray, vib_steps: np.ndarray) -> list[float]:
    """Deadbands to try: quantiles of the calm steps, well below the vibrating ones."""
    if calm_steps.size == 0 or vib_steps.size == 0:
        return []
    # the larger half of the vibration's pairs must still count, with the margin
    ceiling = float(np.quantile(vib_steps, 0.75)) / MARGIN
    # two digits: a deadband a person can read and type
    found = {significant(float(np.quantile(calm_steps, q)), 2) for q in DEADBAND_QUANTILES}
    found |= {significant(m * float(calm_steps.max()), 2) for m in DEADBAND_MULTIPLES}
    return sorted(d for d in found if 0 < d < ceiling)


#: What :func:`search` finds: each candidate by the remedy it tries (``table1``: Table 1's
#: narrow window; ``narrow``: a longer one; ``deadband``; ``both``), Table 1's first.
Found = list[tuple[str, Candidate]]


def search(
    logs: Sequence[LabelledLog], wide_window: float, half_narrow: int, f_high: float, scale: float
) -> Found:
    """Measure the index for Table 1's narrow window and, if it does not separate, remedies."""
    ts = logs[0].sample_period
    w = int(round(wide_window / ts))

    def candidate(h: int, d: float) -> tuple[Candidate, np.ndarray, np.ndarray]:
        return _candidate(logs, wide_window, h, d, scale)

    base, calm_steps, vib_steps = candidate(half_narrow, 0.0)
    found: Found = [("table1", base)]
    if base.separated:
        return found
    steps = {}
    for h in _narrow_range(half_narrow, f_high, ts, w)[1:]:
        cand, calm_h, vib_h = candidate(h, 0.0)
        found.append(("narrow", cand))
        steps[h] = (calm_h, vib_h)
    found += [("deadband", candidate(half_narrow, d)[0]) for d in _deadbands(calm_steps, vib_steps)]
    found += [
        ("both", candidate(h, d)[0])
        for h, (calm_h, vib_h) in steps.items()
        for d in _deadbands(calm_h, vib_h)
    ]
    return found


def separations(found: Found) -> tuple[tuple[str, float], ...]:
    """The best separation of each remedy tried."""
    best: dict[str, float] = {}
    for remedy, c in found:
        best[remedy] = max(best[remedy], c.separation) if remedy in best else c.separation
    return tuple(best.items())


def choose(found: Found) -> tuple[Candidate | None, str]:
    """Table 1's narrow window if it separates, else the best separation (None: none does), and its remedy."""
    if found[0][1].separated:
        return found[0][1], "table1"
    separated = [(remedy, c) for remedy, c in found[1:] if c.separated]
    if not separated:
        return None, "none"
    # the best separation; among equals the smallest change: narrow window, then deadband
    remedy, best = max(
        separated, key=lambda rc: (rc[1].separation, -rc[1].half_narrow, -rc[1].min_amplitude)
    )
    return best, remedy


#: The rise limit lets the index reach V_max within this many wide windows.
RISE_WINDOWS = 0.25


def thresholds(cand: Candidate, table: ObserverConfig) -> tuple[float, float]:
    """V_min and V_max: Table 1's where they keep the margins, else centred between the data."""
    lowest_vmin = MARGIN * cand.calm_high
    highest_vmax = cand.vibrating_typical / MARGIN
    if lowest_vmin <= table.v_min and MIN_RAMP * table.v_min <= table.v_max <= highest_vmax:
        return table.v_min, table.v_max
    # V_min / calm = vibrating / V_max: as much room for louder calm as for weaker vibration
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


def rise_limit(table: ObserverConfig, v_max: float) -> float | None:
    """``L_r``: Table 1's in the units of the fitted V_max, reaching it within :data:`RISE_WINDOWS` wide windows."""
    if table.rise_limit is None:
        return None
    # Table 1's L_r = T_w lambda needs V_max / L_r = f_l / 2 seconds: 10 s for a 20 Hz band
    rise = max(table.rise_limit * v_max / table.v_max, v_max / (RISE_WINDOWS * table.wide_window))
    if math.isclose(rise, table.rise_limit, rel_tol=1e-12):
        return table.rise_limit
    return _round_sig(rise, up=True)


def recovery_limits(v_min: float, v_max: float, recovery: float) -> tuple[float, float]:
    """``V_sat = 2 V_max - V_min`` (holds ``eta_min`` through short dips) and ``L_f`` to fall."""
    saturation = significant(2.0 * v_max - v_min)
    return saturation, significant((saturation - v_min) / recovery)


#: The index's calm and vibrating figures a tuning is fitted to lie within these, or the
#: thresholds and limits made from them underflow or overflow a double.
INDEX_RANGE = (1e-100, 1e100)


def _check_index_scale(cand: Candidate, table: ObserverConfig) -> None:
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
    """Table 1's with the chosen window, deadband, thresholds and limits, to six digits."""
    _check_index_scale(cand, table)
    v_min, v_max = thresholds(cand, table)
    rise = rise_limit(table, v_max)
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
