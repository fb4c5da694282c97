"""The online pipeline behind ``analyze --stream``: chunks in, timeline chunks out.

A stream's sample period is not known in advance. Unless it is given (``1 /
rate``), the first ``warmup`` samples are held back and ``T_s`` is the median
of their steps; for a uniformly sampled log this is the ``T_s`` of the offline
run, so the timelines are the same. Afterwards every chunk is passed to a
:class:`~vibtool.streaming.StreamingObserver` as soon as it arrives.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from .config import ObserverConfig
from .errors import DataError, VibtoolWarning
from .observer import check_samples
from .streaming import StreamingObserver

__all__ = ["TimelineChunk", "observe_chunks"]

#: Samples held back to estimate the sample period when no rate is given.
DEFAULT_WARMUP = 256
#: Largest deviation of a step from ``T_s`` (relative) before a jitter warning.
JITTER_TOLERANCE = 0.05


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

    def columns(self) -> dict[str, np.ndarray]:
        """The rows as the timeline's columns ``time,value,index_raw,index,eta``."""
        return {"time": self.time, "value": self.value, "index_raw": self.index_raw,
                "index": self.index, "eta": self.eta}

    def extrema_columns(self) -> dict[str, np.ndarray]:
        """Extrema as columns ``time,value,kind`` (kind ``max``/``min``)."""
        kinds = np.where(self.extrema_kind > 0, "max", "min")
        return {"time": self.extrema_time, "value": self.extrema_value, "kind": kinds}


class _Online:
    """A streaming observer plus the last ``h`` samples, to place decided extrema."""

    def __init__(self, config: ObserverConfig, ts: float) -> None:
        self.observer = StreamingObserver(config, ts)
        self.ts = ts
        self.h = self.observer.windows.half_narrow
        self.hist_t = np.empty(0)
        self.hist_y = np.empty(0)
        self.jitter_warned = False

    def step(self, t: np.ndarray, y: np.ndarray) -> TimelineChunk:
        self._check_jitter(t)
        out = self.observer.process(t, y)
        all_t = np.concatenate((self.hist_t, t))
        all_y = np.concatenate((self.hist_y, y))
        # kind[i] belongs to the sample h before the i-th of this chunk
        hit = np.flatnonzero(out.kind)
        pos = hit + self.hist_t.size - self.h
        self.hist_t = all_t[-self.h :]
        self.hist_y = all_y[-self.h :]
        return TimelineChunk(t, y, out.index_raw, out.index, out.eta,
                             all_t[pos], all_y[pos], out.kind[hit])

    def _check_jitter(self, t: np.ndarray) -> None:
        if self.jitter_warned or t.size == 0:
            return
        steps = np.diff(np.concatenate((self.hist_t[-1:], t)))
        if steps.size and np.max(np.abs(steps - self.ts)) > JITTER_TOLERANCE * self.ts:
            worst = float(steps[np.argmax(np.abs(steps - self.ts))])
            warnings.warn(
                f"irregular sampling: a step of {worst!r} s differs from T_s = {self.ts!r} s "
                f"by more than {JITTER_TOLERANCE:.0%}; run without --stream and with "
                f"--resample to put the log on a uniform grid",
                VibtoolWarning, stacklevel=2,
            )
            self.jitter_warned = True


def observe_chunks(
    chunks: Iterable[tuple[np.ndarray, np.ndarray]],
    config: ObserverConfig,
    *,
    sample_period: float | None = None,
    warmup: int = DEFAULT_WARMUP,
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


def _start(config, held_t, held_y) -> tuple[_Online, np.ndarray, np.ndarray]:
    t = np.concatenate(held_t)
    y = np.concatenate(held_y)
    if t.size < 2:
        raise DataError(f"need at least 2 samples to find the sample period, got {t.size}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise DataError(f"times must strictly increase: sample {k} has t = {t[k]!r} s "
                        f"after t = {t[k - 1]!r} s")
    ts = float(np.median(steps))
    if not math.isfinite(ts):
        raise DataError(f"the median time step is {ts!r} s")
    return _Online(config, ts), t, y


@dataclass(frozen=True)
class StreamReport:
    """What a finished stream run reports: enough for ``--fail-above`` and a message."""

    samples: int
    peak_index: float
    peak_index_time_s: float
    min_eta: float
    notes: tuple[str, ...] = ()


def run_stream(
    source: str,
    request,
    config: ObserverConfig,
    *,
    fmt: str,
    stdout,
    output=None,
    extrema=None,
    overwrite: bool = False,
    warmup: int = DEFAULT_WARMUP,
) -> StreamReport:
    """Stream a CSV (a path, or ``-`` for stdin) through the observer into writers.

    Rows go to ``output`` (atomically, when given) or to ``stdout`` as soon as
    they are computed; ``stdout`` is flushed whenever the input has nothing more
    to read at that moment.
    """
    import contextlib
    import sys

    from .fileio import atomic_output
    from .observer import TIMELINE_COLUMNS
    from .readers.csv_stream import CsvStream
    from .writers import format_for_path, open_writer

    with contextlib.ExitStack() as stack:
        if source == "-":
            raw = sys.stdin.buffer
            name = "<stdin>"
        else:
            raw = stack.enter_context(_open_input(source))
            name = source
        reader = CsvStream(raw, request, source=name)
        out = stdout
        if output is not None:
            tmp = stack.enter_context(atomic_output(output, overwrite=overwrite))
            out = stack.enter_context(open(tmp, "wb"))
        ext_out = None
        if extrema is not None:
            tmp_ext = stack.enter_context(atomic_output(extrema, overwrite=overwrite))
            ext_out = open_writer(format_for_path(extrema), stack.enter_context(open(tmp_ext, "wb")),
                                  ["time", "value", "kind"])
        writer = open_writer(fmt, out, list(TIMELINE_COLUMNS))
        rate = request.rate if request.time is None else None
        ts = None if rate is None else 1.0 / rate
        samples, peak, peak_t, min_eta = 0, -math.inf, math.nan, math.inf
        for chunk in observe_chunks(reader.chunks(), config, sample_period=ts, warmup=warmup):
            writer.write(chunk.columns())
            if ext_out is not None and chunk.extrema_kind.size:
                ext_out.write(chunk.extrema_columns())
            if chunk.time.size:
                samples += chunk.time.size
                i = int(np.argmax(chunk.index))
                if chunk.index[i] > peak:
                    peak, peak_t = float(chunk.index[i]), float(chunk.time[i])
                min_eta = min(min_eta, float(chunk.eta.min()))
            if not reader.pending():
                out.flush()
        writer.close()
        if ext_out is not None:
            ext_out.close()
    return StreamReport(samples, peak, peak_t, min_eta, tuple(reader.notes))


def _open_input(path: str):
    from .errors import InputError

    try:
        return open(path, "rb")
    except FileNotFoundError:
        raise InputError(f"input file {path!r} does not exist") from None
    except IsADirectoryError:
        raise InputError(f"input {path!r} is a directory, not a log file") from None
    except OSError as exc:
        raise InputError(f"cannot open {path!r}: {exc.strerror}") from None
