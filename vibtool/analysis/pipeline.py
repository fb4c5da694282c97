"""The online pipeline behind ``analyze --stream``: chunks in, timeline chunks out.

A stream's sample period is not known in advance. Unless it is given (``1 /
rate``), the first ``warmup`` samples are held back and ``T_s`` is the median
of their steps; for a uniformly sampled log this is the ``T_s`` of the offline
run, so the timelines are the same. Afterwards every chunk is passed to a
:class:`~vibtool.streaming.StreamingObserver` as soon as it arrives.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import VibtoolWarning
from ..observer.config import ObserverConfig
from ..observer.offline import TIMELINE_COLUMNS, check_samples, extrema_columns
from ..observer.streaming import StreamingObserver
from ..observer.windows import sample_period as median_period
from ..series.timeseries import GAP_FACTOR, JITTER_TOLERANCE, jitter_message

__all__ = ["TimelineChunk", "observe_chunks"]

#: Samples held back to estimate the sample period when no rate is given.
DEFAULT_WARMUP = 256


@dataclass(frozen=True)
class TimelineChunk:
    """Consecutive timeline rows, plus the extrema decided while computing them."""

    time: np.ndarray
    value: np.ndarray
    index_raw: np.ndarray
    index: np.ndarray
    eta: np.ndarray
    extrema_time: np.ndarray
    extrema_value: np.ndarray
    extrema_kind: np.ndarray
    sample_period: float

    def columns(self) -> dict[str, np.ndarray]:
        """The rows as the timeline's columns ``time,value,index_raw,index,eta``."""
        return {name: getattr(self, name) for name in TIMELINE_COLUMNS}

    def extrema_columns(self) -> dict[str, np.ndarray]:
        """Extrema as columns ``time,value,kind`` (kind ``max``/``min``)."""
        return extrema_columns(self.extrema_time, self.extrema_value, self.extrema_kind)


class _Online:
    """A streaming observer plus the last ``h`` samples, to place decided extrema."""

    def __init__(self, config: ObserverConfig, ts: float) -> None:
        self.observer = StreamingObserver(config, ts)
        self.ts = ts
        self.h = self.observer.windows.half_narrow
        self.hist_t = np.empty(0)
        self.hist_y = np.empty(0)
        self.jitter_warned = False
        self.gaps = 0
        self.largest_gap = (0.0, 0.0)  # (step, time of the sample after it), s

    def step(self, t: np.ndarray, y: np.ndarray) -> TimelineChunk:
        out = self.observer.process(t, y)  # first: it rejects times that do not increase
        self._check_jitter(t)
        all_t = np.concatenate((self.hist_t, t))
        all_y = np.concatenate((self.hist_y, y))
        # kind[i] belongs to the sample h before the i-th of this chunk
        hit = np.flatnonzero(out.kind)
        pos = hit + self.hist_t.size - self.h
        self.hist_t = all_t[-self.h :]
        self.hist_y = all_y[-self.h :]
        return TimelineChunk(
            t, y, out.index_raw, out.index, out.eta, all_t[pos], all_y[pos], out.kind[hit], self.ts
        )

    def _check_jitter(self, t: np.ndarray) -> None:
        if t.size == 0:
            return
        steps = np.diff(np.concatenate((self.hist_t[-1:], t)))
        if not steps.size:
            return
        self._count_gaps(steps, t)
        if self.jitter_warned:
            return
        k = int(np.argmax(np.abs(steps - self.ts)))
        if abs(steps[k] - self.ts) > JITTER_TOLERANCE * self.ts:
            fix = "run without --stream and with --resample to put the log on a uniform grid"
            warnings.warn(
                jitter_message(
                    "stream", f"at t = {float(t[max(k - 1, 0)])!r} s", float(steps[k]), self.ts, fix
                ),
                VibtoolWarning,
                stacklevel=2,
            )
            self.jitter_warned = True

    def _count_gaps(self, steps: np.ndarray, t: np.ndarray) -> None:
        long = steps > GAP_FACTOR * self.ts
        if long.any():
            self.gaps += int(long.sum())
            k = int(np.argmax(np.where(long, steps, 0.0)))
            if steps[k] > self.largest_gap[0]:
                self.largest_gap = (float(steps[k]), float(t[k - steps.size + t.size]))

    def gap_note(self) -> str | None:
        """What the stream's gaps were, once it has ended (the live warning came at the first)."""
        if not self.gaps:
            return None
        step, at = self.largest_gap
        return (
            f"{self.gaps} {'gap' if self.gaps == 1 else 'gaps'} in the stream (steps longer "
            f"than {GAP_FACTOR:g} T_s = {self.ts:.6g} s); the largest was {step:.6g} s "
            f"({step / self.ts:.3g} T_s) before t = {at!r} s"
        )


def observe_chunks(
    chunks: Iterable[tuple[np.ndarray, np.ndarray]],
    config: ObserverConfig,
    *,
    sample_period: float | None = None,
    warmup: int = DEFAULT_WARMUP,
    notes: list[str] | None = None,
) -> Iterator[TimelineChunk]:
    """Run the observer over ``(t, y)`` chunks as they come, yielding timeline chunks.

    Parameters
    ----------
    chunks : iterable of (ndarray, ndarray)
        Times (s) and values, in order; chunks may have any length, even 0.
    config : ObserverConfig
    sample_period : float, optional
        ``T_s`` (s). If omitted, the median step of the first ``warmup`` samples.
    warmup : int
        Samples held back to estimate ``T_s`` when it is not given.
    notes : list of str, optional
        When the chunks run out, how many gaps the stream had is appended here.
    """
    online = None if sample_period is None else _Online(config, float(sample_period))
    held_t: list[np.ndarray] = []
    held_y: list[np.ndarray] = []
    held = 0
    for t, y in chunks:
        t, y = check_samples(t, y)
        if online is None:
            held_t.append(t)
            held_y.append(y)
            held += t.size
            if held < warmup:
                continue
            online, t, y = _start(config, held_t, held_y)
        yield online.step(t, y)
    if online is None and held:
        online, t, y = _start(config, held_t, held_y)
        yield online.step(t, y)
    note = online.gap_note() if online is not None else None
    if note and notes is not None:
        notes.append(note)


def _start(config, held_t, held_y) -> tuple[_Online, np.ndarray, np.ndarray]:
    t, y = check_samples(np.concatenate(held_t), np.concatenate(held_y))
    return _Online(config, median_period(t)), t, y
