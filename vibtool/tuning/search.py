"""The narrow window and deadband that separate the calm index from the vibrating one.

Each :class:`Candidate` is the raw index (no rate limits) of one narrow window
and amplitude deadband, from one observer pass over the whole log, read on the
segments: the windows at a segment's start hold what came before it, as they
will when the tuning runs. :func:`search` tries Table 1's narrow
window, longer ones (up to :data:`LONGEST_NARROW_PERIODS` periods of ``f_h``) and deadbands drawn from the
calm segments' extremum-to-extremum steps, and both together; :func:`choose`
keeps the candidate that separates best.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..observer.config import ObserverConfig
from ..observer.offline import observe
from .samples import LabelledLog

__all__ = [
    "CALM_PERCENTILE",
    "MARGIN",
    "MIN_RAMP",
    "REQUIRED_SEPARATION",
    "VIBRATING_PERCENTILE",
    "Candidate",
    "Search",
    "best_separation",
    "choose",
    "search",
]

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
#: Separations beyond this are all as good: past it, the choice goes to the smallest change.
ENOUGH_SEPARATION = math.inf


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
        :data:`CALM_PERCENTILE` of the calm segments' raw index, and at least the
        index one extremum pair just past the deadband gives across a whole wide
        window (``lambda d / T_w``): a calm stretch where the deadband rejected
        every pair says the calm index is below that, not that it is 0.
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


def _probe_config(wide: float, h: int, ts: float, min_amplitude: float) -> ObserverConfig:
    """A config measuring the raw index only: no rate limits (they come later)."""
    return ObserverConfig(
        wide_window=wide, narrow_window=2 * h * ts, scale=1.0, min_amplitude=min_amplitude
    )


def _steps(value: np.ndarray, k: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Extremum-to-extremum steps of consecutive extrema both inside a mask."""
    both = inside[k[:-1]] & inside[k[1:]]
    return np.abs(np.diff(value[k]))[both]


def _candidate(
    log: LabelledLog, wide: float, h: int, d: float, scale: float
) -> tuple[Candidate, np.ndarray, np.ndarray]:
    ts = log.sample_period
    result = observe(log.time, log.value, _probe_config(wide, h, ts, d), sample_period=ts)
    raw = scale * result.index_raw
    calm = raw[log.settled_calm(wide)]
    vib = raw[log.responding(wide)]
    k = result.extrema_indices()
    cand = Candidate(
        h,
        d,
        max(float(np.percentile(calm, CALM_PERCENTILE)), scale * d / wide),
        float(calm.max()),
        float(np.percentile(vib, VIBRATING_PERCENTILE)),
    )
    return cand, _steps(log.value, k, log.calm), _steps(log.value, k, log.vibrating)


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
    """What the narrow-window and deadband searches found.

    Attributes
    ----------
    table1 : Candidate
        Table 1's narrow window, no deadband.
    longer : list of Candidate
        Longer narrow windows, shortest first (empty when Table 1's separates).
    deadband : list of Candidate
        Table 1's narrow window with deadbands, smallest first.
    both : list of Candidate
        Every longer window with deadbands.
    """

    table1: Candidate
    longer: list[Candidate]
    deadband: list[Candidate]
    both: list[Candidate]

    def best(self) -> Candidate:
        """The candidate that separates best of all those tried."""
        every = [self.table1, *self.longer, *self.deadband, *self.both]
        return max(every, key=lambda c: c.separation)


def search(
    log: LabelledLog, wide_window: float, half_narrow: int, f_high: float, scale: float
) -> Search:
    """Measure the index for Table 1's narrow window and, if it does not separate, remedies.

    Parameters
    ----------
    log : LabelledLog
        The whole log and its segments.
    wide_window : float
        ``T_w`` (s), Table 1's.
    half_narrow : int
        Table 1's ``h`` at the log's rate.
    f_high : float
        Top of the vibration band (Hz): the longest narrow window spans one period of it.
    scale : float
        ``lambda``.

    Returns
    -------
    Search
    """
    p, wide = log, wide_window
    w = int(round(wide / p.sample_period))
    base, calm_steps, vib_steps = _candidate(p, wide, half_narrow, 0.0, scale)
    if base.separated:
        return Search(base, [], [], [])
    longer, steps = [], {}
    for h in _narrow_range(half_narrow, f_high, p.sample_period, w)[1:]:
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
    """The best separation among ``cands``.

    Parameters
    ----------
    cands : list of Candidate

    Returns
    -------
    float
        0 when ``cands`` is empty (nothing was tried).
    """
    return max((c.separation for c in cands), default=0.0)


def _change(c: Candidate) -> tuple[int, float]:
    """How far a candidate is from Table 1: its narrow window, then its deadband."""
    return c.half_narrow, c.min_amplitude


def _pick(cands: list[Candidate]) -> Candidate | None:
    """The separated candidate with the best separation (all past :data:`ENOUGH_SEPARATION`
    count alike), the smallest change among equals."""
    separated = [c for c in cands if c.separated]
    if not separated:
        return None
    return max(
        separated,
        key=lambda c: (min(c.separation, ENOUGH_SEPARATION), [-x for x in _change(c)]),
    )


def choose(s: Search) -> tuple[Candidate | None, str]:
    """The candidate to use and which remedy it is.

    Table 1's narrow window when it separates. Otherwise the candidate that
    separates best, of a longer narrow window, a deadband or both: a wider
    separation leaves room on both sides for another recording, whose calm
    noise may be a little larger and whose vibration a little weaker.

    Parameters
    ----------
    s : Search

    Returns
    -------
    tuple
        The candidate (None when nothing separates) and the remedy: ``table1``,
        ``narrow``, ``deadband``, ``both`` or ``none``.
    """
    if s.table1.separated:
        return s.table1, "table1"
    best = _pick([*s.longer, *s.deadband, *s.both])
    if best is None:
        return None, "none"
    if best in s.longer:
        return best, "narrow"
    return best, ("deadband" if best in s.deadband else "both")
