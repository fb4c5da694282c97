"""The online pipeline behind ``analyze --stream``: ``(t, y)`` chunks in, timeline chunks out.

A stream's sample period is not known in advance. Unless it is given (``1 /
rate``), the first ``warmup`` samples are held back and ``T_s`` is the median
of their steps; for a uniformly sampled log this is the ``T_s`` of the offline
run, so the timelines are the same. Afterwards every chunk is passed to a
:class:`~vibtool.observer.streaming.StreamingObserver` as soon as it arrives,
and its :class:`~vibtool.observer.timeline.StreamChunk` (rows and placed
extrema) is passed on as it is. The pipeline adds what only a stream needs:
one live warning on jitter, and a closing note on the gaps.
"""

from __future__ import annotations

import warnings
from collections.abc import Generator, Iterable

import numpy as np

from ..errors import VibtoolWarning, arg
from ..observer.config import ObserverConfig
from ..observer.offline import check_samples
from ..observer.streaming import StreamingObserver
from ..observer.timeline import StreamChunk
from ..observer.windows import sample_period as median_period
from ..series.sampling import GAP_FACTOR, JITTER_TOLERANCE, jitter_message

__all__ = ["DEFAULT_WARMUP", "StreamChunk", "TimelineChunk", "observe_chunks"]

#: Samples held back to estimate the sample period when no rate is given.
DEFAULT_WARMUP = 256

#: The former name of the chunks :func:`observe_chunks` yields (they are StreamChunks).
TimelineChunk = StreamChunk


class _Online:
    """A streaming observer, and what the stream's steps were (jitter, gaps)."""

    def __init__(self, config: ObserverConfig, ts: float) -> None:
        self.observer = StreamingObserver(config, ts)
        self.ts = ts
        self.last_t = np.empty(0)  # the previous chunk's last time, if any
        self.jitter_warned = False
        self.gaps = 0
        self.largest_gap = (0.0, 0.0)  # (step, time of the sample after it), s

    def step(self, t: np.ndarray, y: np.ndarray) -> StreamChunk:
        chunk = self.observer.process(t, y)  # first: it rejects times that do not increase
        self._check_jitter(chunk.time)
        if chunk.time.size:
            self.last_t = chunk.time[-1:]
        return chunk

    def _check_jitter(self, t: np.ndarray) -> None:
        if t.size == 0:
            return
        steps = np.diff(np.concatenate((self.last_t, t)))
        if not steps.size:
            return
        self._count_gaps(steps, t)
        if self.jitter_warned:
            return
        k = int(np.argmax(np.abs(steps - self.ts)))
        if abs(steps[k] - self.ts) > JITTER_TOLERANCE * self.ts:
            fix = (
                f"run without {arg('stream', True)} and with {arg('resample', True)} to put "
                "the log on a uniform grid"
            )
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
) -> Generator[StreamChunk, None, None]:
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

    Yields
    ------
    StreamChunk
        Rows as they are computed (the same, concatenated, as :func:`vibtool.observe`
        gives for the whole signal) and the extrema decided with them.

    Raises
    ------
    DataError
        If the samples break the observer's input contract, across chunks too.

    Warns
    -----
    VibtoolWarning
        Once, at the first step that is not ``T_s`` (jitter).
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


def _start(
    config: ObserverConfig, held_t: list[np.ndarray], held_y: list[np.ndarray]
) -> tuple[_Online, np.ndarray, np.ndarray]:
    t, y = check_samples(np.concatenate(held_t), np.concatenate(held_y))
    return _Online(config, median_period(t)), t, y
