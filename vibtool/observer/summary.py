"""An observer run's figures (peak index, extrema, spans of eta < 1), built from timeline
chunks in constant memory, so a whole run and ``--stream`` report the same."""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..errors import arg, number, spell
from .config import ObserverConfig

#: An index "held above V_max from the first wide window": above it for this share of
#: the two wide windows after the first (a recording starts before contact, a wrong
#: scale or unrejected noise is there from the start) ...
EARLY_FRACTION = 0.8
#: ... and for at least this share of the whole log after the first wide window
#: ("most of the log": a burst is short, a wrong scale is everywhere).
HELD_FRACTION = 0.5


@dataclass(frozen=True)
class Summary:
    """Key figures of an observer run (SI units: s, Hz; index units).

    Attributes
    ----------
    samples : int
    duration_s : float
        Time from first to last sample.
    rate_hz : float
        ``1 / T_s``.
    maxima, minima : int
        Extrema found by the narrow window.
    peak_index_raw : float
    peak_index : float
        Largest rate-limited index, and ``peak_index_time_s`` when it happened.
    min_eta : float
        Smallest control ratio, first reached at ``min_eta_time_s``.
    eta_spans : tuple of (float, float)
        ``(start, end)`` times of the runs of samples where ``eta < 1``.
    time_below_one_s : float
        Total duration of those runs (sample count times ``T_s``).
    signal : str
    eta_recovery_s : tuple of float
        Per span, how long the rate limiter kept the controller acting after the
        vibration stopped: from the raw index falling to ``V_min`` for good (or the
        span's start, if later) to ``eta`` back at 1; 0 if it never fell, nan for a
        span still open; empty when the builder was given no ``V_min``.
    eta_span_min : tuple of float
        Per span, the least ``eta`` in it.
    caveats : tuple of str
        Why the figures should not be acted on (:func:`caveats`).
    judged : bool
        False when the run saw too little to say whether the signal vibrates
        (shorter than the wide window, constant): no ``eta < 1`` then means nothing.
    start_utc : str or None
        ISO 8601 UTC time of the first sample (times are then seconds from it).
    """

    samples: int
    duration_s: float
    rate_hz: float
    maxima: int
    minima: int
    peak_index_raw: float
    peak_index: float
    peak_index_time_s: float
    min_eta: float
    min_eta_time_s: float
    eta_spans: tuple[tuple[float, float], ...]
    time_below_one_s: float
    signal: str = "value"
    eta_recovery_s: tuple[float, ...] = ()
    eta_span_min: tuple[float, ...] = ()
    caveats: tuple[str, ...] = ()
    judged: bool = True
    start_utc: str | None = None

    def with_start(self, start_utc: str | None) -> Summary:
        """This summary with the first sample's absolute time (ISO 8601 UTC), if known."""
        return self if start_utc is None else replace(self, start_utc=start_utc)

    @property
    def worst_recovery_s(self) -> float:
        """The longest recovery of a span that ended (nan when none did)."""
        ended = [r for r in self.eta_recovery_s if math.isfinite(r)]
        return max(ended) if ended else math.nan

    def to_text(self, flag: Callable[[str], str] | None = None) -> str:
        """A few lines for a terminal; ``flag`` spells parameters (:func:`~vibtool.errors.spell`)."""
        lines = [
            f"signal        {self.signal}",
            f"samples       {self.samples} over {self.duration_s:.3f} s at {number(self.rate_hz)} Hz",
            *(
                [f"start         {self.start_utc} (t = 0 is the first sample)"]
                if self.start_utc is not None
                else []
            ),
            f"extrema       {self.maxima + self.minima} ({self.maxima} maxima, {self.minima} minima)",
            f"peak index    {number(self.peak_index, 4)} at t = {self.peak_index_time_s:.3f} s "
            f"(raw peak {number(self.peak_index_raw, 4)})",
            f"smallest eta  {number(self.min_eta, 4)} at t = {self.min_eta_time_s:.3f} s",
        ]
        if self.eta_spans:
            shown = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in self.eta_spans[:8])
            more = f" and {len(self.eta_spans) - 8} more" if len(self.eta_spans) > 8 else ""
            lines.append(
                f"eta < 1       {len(self.eta_spans)} span(s), {self.time_below_one_s:.3f} s in all: "
                f"{shown}{more}"
            )
        elif self.judged:
            lines.append("eta < 1       never (the controller would not act)")
        else:  # the first caveats are the ones that leave a run unjudged
            lines.append(f"eta < 1       not judged: {spell(self.caveats[0], flag)}")
        if math.isfinite(self.worst_recovery_s):
            lines.append(
                f"recovery      eta back to 1 at most {self.worst_recovery_s:.3f} s after the "
                "raw index fell to V_min"
            )
        return "\n".join(lines) + "\n"


class SummaryBuilder:
    """Builds a :class:`Summary` from timeline chunks, in constant memory (the offline
    summary is one chunk, so ``--stream`` reports the same figures)."""

    def __init__(
        self,
        signal: str,
        sample_period: float,
        config: ObserverConfig | None = None,
        *,
        unit: str | None = None,
        source: str = "LOG",
        v_min: float | None = None,
    ) -> None:
        self._signal = signal
        self._ts = sample_period
        self._config = config
        self._unit, self._source = unit, source
        # V_min for the recoveries: the config's, or given alone (spans without a summary)
        self._v_min = v_min if config is None else config.v_min
        self._constant: float | None = None  # the first value while none differs
        self._varies = False
        self._after = self._above = 0  # samples after the first wide window; raw > V_max
        self._early = self._early_above = 0  # the same over the two wide windows after it
        self._after_sum = 0.0
        self._calm_from = math.nan  # when the raw index last fell to V_min; nan: above it
        self._n = 0
        self._first = self._last = math.nan
        self._maxima = self._minima = 0
        self._peak_raw = self._peak = -math.inf
        self._eta = math.inf
        self._peak_t = self._eta_t = math.nan  # when they were reached
        self._below = 0
        self._ended: list[tuple[float, float, float, float]] = []  # as span() gives them
        self._open: float | None = None  # start of a run of eta < 1 still going on
        self._open_eta = math.inf  # its least eta so far
        self._prev_t = math.nan  # time of the last sample added

    def add(self, time, index_raw, index, eta, kinds, value=None) -> None:
        """Add consecutive rows, the kinds (1 / -1) of the extrema decided with them, and
        (to tell a constant signal) their values."""
        kinds = np.asarray(kinds)
        self._maxima += int(np.count_nonzero(kinds > 0))
        self._minima += int(np.count_nonzero(kinds < 0))
        if len(time) == 0:
            return
        if self._n == 0:
            self._first = float(time[0])
        self._n += len(time)
        self._last = float(time[-1])
        self._peak_raw = max(self._peak_raw, float(np.max(index_raw)))
        i = int(np.argmax(index))
        if index[i] > self._peak:
            self._peak, self._peak_t = float(index[i]), float(time[i])
        i = int(np.argmin(eta))
        if eta[i] < self._eta:
            self._eta, self._eta_t = float(eta[i]), float(time[i])
        below = np.asarray(eta) < 1.0
        if self._config is not None:
            self._add_stats(np.asarray(time), np.asarray(index_raw), value)
        calm = None if self._v_min is None else np.asarray(index_raw) <= self._v_min
        self._add_spans(np.asarray(time), below, np.asarray(eta), calm)

    def _add_stats(self, time: np.ndarray, index_raw: np.ndarray, value) -> None:
        assert self._config is not None
        if value is not None and not self._varies and len(value):
            if self._constant is None:
                self._constant = float(value[0])
            self._varies = bool(np.any(np.asarray(value) != self._constant))
        wide, v_max = self._config.wide_window, self._config.v_max
        # times increase, so the rows past each bound are a tail: slices, not masks and copies;
        # the bounds are on time - first itself (first + bound would round)
        since = np.searchsorted(time - self._first, (wide, 3 * wide))
        after = index_raw[since[0] :]
        early = index_raw[since[0] : since[1]]
        self._after += after.size
        self._above += int(np.count_nonzero(after > v_max))
        self._after_sum += float(after.sum())
        self._early += early.size
        self._early_above += int(np.count_nonzero(early > v_max))

    def _add_spans(
        self, time: np.ndarray, below: np.ndarray, eta: np.ndarray, calm: np.ndarray | None
    ) -> None:
        # runs of eta < 1, and with calm (raw index <= V_min) each one's recovery
        self._below += int(np.count_nonzero(below))
        if calm is not None:
            # runs of calm begin at `starts`; one carried in has none here
            was_calm = not math.isnan(self._calm_from)
            starts = np.flatnonzero(calm & ~np.concatenate(([was_calm], calm[:-1])))

        def calm_from(j: int) -> float:
            # when the calm run of row j began (j < 0: the previous rows'); nan if none
            assert calm is not None
            if j < 0:
                return self._calm_from
            if not calm[j]:
                return math.nan
            k = int(np.searchsorted(starts, j, side="right")) - 1
            return float(time[starts[k]]) if k >= 0 else self._calm_from

        was_below = self._open is not None
        edges = np.diff(below.astype(np.int8), prepend=np.int8(was_below))
        # each run as (first row in this chunk, or -1 for the run carried in; one past its last)
        firsts = [-1] if was_below else []
        firsts += np.flatnonzero(edges == 1).tolist()
        stops = np.flatnonzero(edges == -1).tolist() + [len(time)]
        for first, stop in zip(firsts, stops):
            least = float(np.min(eta[max(first, 0) : stop])) if stop > max(first, 0) else math.inf
            if first < 0:
                least = min(least, self._open_eta)
            else:
                self._open = float(time[first])
            assert self._open is not None
            if stop == len(time):  # still below at the end of these rows
                self._open_eta = least
                break
            # a run ending at row `stop` ended on the row before, maybe the previous chunk's last
            end = float(time[stop - 1]) if stop > 0 else self._prev_t
            recovery = math.nan
            if calm is not None:
                # from the later of: the raw index calm for good (the calm run of the span's
                # last row), the span's own start
                since = calm_from(stop - 1)
                recovery = float(time[stop]) - max(since, self._open)
                recovery = recovery if math.isfinite(since) else 0.0
            self._ended.append((self._open, end, least, recovery))
            self._open, self._open_eta = None, math.inf
        if calm is not None:
            self._calm_from = calm_from(time.size - 1)
        self._prev_t = float(time[-1])

    def spans(self) -> tuple[tuple[float, float, float, float], ...]:
        """Runs of ``eta < 1`` so far as :meth:`span` gives them, the last maybe still open."""
        still = () if self._open is None else ((self._open, self._last, self._open_eta, math.nan),)
        return (*self._ended, *still)

    def summary(self) -> Summary:
        """The figures of all rows added so far."""
        found: tuple[tuple[str, ...], bool] = ((), True)
        spans = self.spans()
        if self._config is not None and self._n:
            found = self._caveats(self._config)
        return Summary(
            samples=self._n,
            duration_s=self._last - self._first,
            rate_hz=1.0 / self._ts,
            maxima=self._maxima,
            minima=self._minima,
            peak_index_raw=self._peak_raw,
            peak_index=self._peak,
            peak_index_time_s=self._peak_t,
            min_eta=self._eta,
            min_eta_time_s=self._eta_t,
            eta_spans=tuple((start, end) for start, end, _, _ in spans),
            time_below_one_s=self._below * self._ts,
            signal=self._signal,
            eta_recovery_s=() if self._v_min is None else tuple(r for *_, r in spans),
            eta_span_min=tuple(least for _, _, least, _ in spans),
            caveats=found[0],
            judged=found[1],
        )

    def _caveats(self, config: ObserverConfig) -> tuple[tuple[str, ...], bool]:
        """What makes the figures untrustworthy (too little data, no change, a wrong scale),
        one sentence each, and whether the run is judged at all (not too short, not constant)."""
        signal, duration = self._signal, self._last - self._first
        constant = None if self._varies else self._constant
        messages = []
        too_short = duration < config.wide_window
        if too_short:
            messages.append(
                f"{signal}: the log lasts {number(duration, 3)} s, shorter than the wide window "
                f"T_w = {number(config.wide_window)} s ({arg('wide_window')}): the index never "
                "saw a whole window, so it cannot say whether the signal vibrates"
            )
        if constant is not None:
            messages.append(
                f"{signal}: the signal is constant ({number(constant)} throughout): "
                "there is nothing to observe"
            )
        # (nan, so no caveat, for a run shorter than the first wide window)
        held = self._above / self._after if self._after else math.nan
        early = self._early_above / self._early if self._early else math.nan
        if held >= HELD_FRACTION and early >= EARLY_FRACTION and constant is None:
            said = f" (the log says {self._unit})" if self._unit else ""
            messages.append(
                f"{signal}: raw index over V_max = {number(config.v_max)} ({arg('v_max')}) from "
                f"the start, {number(100 * held, 3)} % of the log (mean "
                f"{number(self._after_sum / self._after, 3)}): other units than the "
                f"tuning's{said}, or noise the narrow window passes. Tune on it: vibtool tune "
                f"--from {self._source} --signal {shlex.quote(signal)} (or set {arg('scale')})"
            )
        return tuple(messages), not (too_short or constant is not None)

    def ended(self) -> int:
        """How many spans of ``eta < 1`` have ended so far."""
        return len(self._ended)

    def span(self, k: int) -> tuple[float, float, float, float]:
        """Span ``k``: start, end (s), least eta, recovery (s; nan without ``V_min`` or while
        open), as every output publishes it; ``k == ended()`` is the span still open, if any."""
        return self.spans()[k]
