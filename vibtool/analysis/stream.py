"""``analyze --stream``: a CSV through the observer in constant memory, rows out as they are known."""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import warnings
from collections.abc import Generator, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from ..errors import DataError, InputError, VibtoolWarning, arg
from ..observer.config import ObserverConfig
from ..observer.offline import check_samples
from ..observer.streaming import StreamingObserver
from ..observer.summary import SummaryBuilder
from ..observer.timeline import EXTREMA_COLUMNS, TIMELINE_COLUMNS, StreamChunk
from ..observer.windows import sample_period as median_period
from ..outputs.writers import RowWriter, open_writer
from ..series.clock import start_utc
from ..series.request import SignalRequest
from ..series.sampling import GAP_FACTOR, JITTER_TOLERANCE, jitter_message
from .inputs import given_period
from .plan import OutputPlan
from .reports import AnalysisReport

if TYPE_CHECKING:
    from ..outputs.live import LiveSignal, LiveView

__all__ = ["DEFAULT_WARMUP", "StreamInterrupted", "analyze_stream", "observe_chunks"]

#: Samples held back to estimate the sample period when no rate is given.
DEFAULT_WARMUP = 256


class _Online:
    """A streaming observer, and what the stream's steps were (one warning on jitter, gaps)."""

    def __init__(self, config: ObserverConfig, ts: float) -> None:
        self.observer = StreamingObserver(config, ts)
        self.ts = ts
        self.last_t = np.empty(0)  # the previous chunk's last time, if any
        self.jitter_warned = False
        self.gaps = 0
        self.largest_gap = (0.0, 0.0)  # (step, time of the sample after it), s

    def step(self, t: np.ndarray, y: np.ndarray) -> StreamChunk:
        chunk = self.observer.process(t, y)  # first: it rejects times that do not increase
        t = chunk.time
        steps = np.diff(np.concatenate((self.last_t, t)))
        if t.size:
            self.last_t = t[-1:]
        if not steps.size:
            return chunk
        long = steps > GAP_FACTOR * self.ts
        if long.any():
            self.gaps += int(long.sum())
            k = int(np.argmax(np.where(long, steps, 0.0)))
            if steps[k] > self.largest_gap[0]:
                self.largest_gap = (float(steps[k]), float(t[k - steps.size + t.size]))
        k = int(np.argmax(np.abs(steps - self.ts)))
        if not self.jitter_warned and abs(steps[k] - self.ts) > JITTER_TOLERANCE * self.ts:
            fix = (
                f"run without {arg('stream', True)} and with {arg('resample', True)} to put "
                "the log on a uniform grid"
            )
            at = f"at t = {float(t[max(k - 1, 0)])!r} s"
            text = jitter_message("stream", at, float(steps[k]), self.ts, fix)
            warnings.warn(text, VibtoolWarning, stacklevel=2)
            self.jitter_warned = True
        return chunk

    def gap_note(self) -> str | None:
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
    """Each ``(t, y)`` chunk's rows and the extrema decided with them: concatenated, what
    :func:`vibtool.observe` gives (``T_s``: ``sample_period``, or the median step of the
    first ``warmup`` samples); a note on the stream's gaps is appended to ``notes``."""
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


class StreamInterrupted(KeyboardInterrupt):
    """Ctrl-C ended a stream: its ``report`` sums up the rows written before (no file is kept)."""

    def __init__(self, report: AnalysisReport) -> None:
        super().__init__()
        self.report = report


def _first_above(index: np.ndarray, limit: float | None) -> int | None:
    if limit is None:
        return None
    above = np.flatnonzero(np.asarray(index) > limit)
    return int(above[0]) if above.size else None


def _head(chunk: StreamChunk, rows: int) -> StreamChunk:
    cut = slice(0, rows)
    return dataclasses.replace(
        chunk,
        time=chunk.time[cut],
        value=chunk.value[cut],
        index_raw=chunk.index_raw[cut],
        index=chunk.index[cut],
        eta=chunk.eta[cut],
        kind=chunk.kind[cut],
    )


def analyze_stream(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    warmup: int | None = None,
    fail_above: float | None = None,
    live: LiveView | None = None,
    unit: str | None = None,
) -> AnalysisReport:
    """Stream a CSV (a path, or ``"-"`` for stdin) through the observer, in constant memory.

    Rows go to the timeline file or to ``stdout`` (default ``sys.stdout.buffer``) as
    soon as they are computed, flushed whenever the input has nothing more to read at
    that moment; files are moved into place together when the stream ends.

    Parameters
    ----------
    source, request, config, plan
        As for :func:`~vibtool.analysis.offline.analyze_signals` (a CSV or ``ros2 topic
        echo --csv`` text; no ``resample``; a plan with ``stream=True``).
    warmup : int, optional
        Samples held back to measure ``T_s`` without a rate (default :data:`DEFAULT_WARMUP`).
    fail_above : float, optional
        End the stream after the first sample whose index exceeds this.
    live : LiveView, optional
        Also publish the rows, and the spans of η < 1 as they close, on this view.
    unit : str, optional
        The signal's unit where its column names none.

    Returns
    -------
    AnalysisReport
        The summary and the notes (reading, gaps); no result (nothing is kept).

    Raises
    ------
    InputError, DataError
        For ``resample``, a source that cannot be streamed, no data rows, bad samples.
    StreamInterrupted
        On Ctrl-C after some rows.
    """
    from ..readers import open_stream

    if request.resample:
        raise InputError(
            f"{arg('resample', True)} needs the whole log; run without "
            f"{arg('stream', True)} to resample"
        )
    with contextlib.ExitStack() as stack:
        reader = stack.enter_context(open_stream(source, request))
        out = _StreamOut(stack, plan, stdout or sys.stdout.buffer, reader, live)
        # a stream that knows its unit or absolute start offers them as a Signal does
        out.unit = getattr(reader, "unit", None) or unit
        out.source = request.command(str(source))
        notes: list[str] = []
        chunks = observe_chunks(
            reader.chunks(),
            config,
            notes=notes,
            sample_period=given_period(request, reader.time_name),
            warmup=DEFAULT_WARMUP if warmup is None else warmup,
        )
        stack.enter_context(contextlib.closing(chunks))
        try:
            for chunk in chunks:
                stop = _first_above(chunk.index, fail_above)
                out.write(config, chunk if stop is None else _head(chunk, stop + 1), stop)
                if stop is not None:
                    break
        except KeyboardInterrupt as exc:
            if out.builder is None:
                raise
            raise StreamInterrupted(out.report(notes)) from exc
        out.close(reader.source)
    return out.report(notes)


class _StreamOut:
    """Where a stream's rows go as they come: timeline, extrema, live view, summary."""

    unit: str | None = None
    source: str = ""

    def __init__(
        self,
        stack: contextlib.ExitStack,
        plan: OutputPlan,
        stdout: BinaryIO,
        reader: Any,
        live: LiveView | None,
    ) -> None:
        self.stack, self.plan, self.reader, self.live = stack, plan, reader, live
        self.temps = stack.enter_context(plan.writing())
        self.out = (
            stack.enter_context(open(self.temps["timeline"], "wb"))
            if "timeline" in self.temps
            else stdout
        )
        # opened at the first rows: an input refused at its header leaves stdout empty
        self.writer: RowWriter | None = None
        self.ext: RowWriter | None = None
        self.builder: SummaryBuilder | None = None
        self.feed: LiveSignal | None = None

    def write(self, config: ObserverConfig, chunk: StreamChunk, stop: int | None) -> None:
        name = self.reader.signal_name or "value"  # known once the header has been read
        # as the offline analysis does, so that both modes say the same
        self.builder = self.builder or SummaryBuilder(
            name, chunk.sample_period, config, unit=self.unit, source=self.source
        )
        self.builder.add(
            chunk.time, chunk.index_raw, chunk.index, chunk.eta, chunk.extrema_kind,
            value=chunk.value,
        )  # fmt: skip
        if self.writer is None:
            self.writer = open_writer(self.plan.timeline_format, self.out, list(TIMELINE_COLUMNS))
            if "extrema" in self.temps:
                extrema = self.stack.enter_context(open(self.temps["extrema"], "wb"))
                fmt = self.plan["extrema"].format
                self.ext = open_writer(fmt, extrema, list(EXTREMA_COLUMNS))
        self.writer.write(chunk.columns())
        if self.ext is not None and chunk.extrema_kind.size:
            self.ext.write(chunk.extrema_columns())
        if stop is not None or not self.reader.pending():
            self.out.flush()
        if self.live is not None:
            self.feed = self.feed or self.live.signal(name, v_min=config.v_min, unit=self.unit)
            self.feed.publish(chunk, start_ns=getattr(self.reader, "start_utc_ns", None))

    def close(self, source: str) -> None:
        if self.feed is not None:
            self.feed.finish()
        if self.builder is None or self.writer is None:
            raise DataError(f"{source} has no data rows")
        self.writer.close()
        if self.ext is not None:
            self.ext.close()

    def report(self, notes: list[str]) -> AnalysisReport:
        assert self.builder is not None
        start = start_utc(getattr(self.reader, "start_utc_ns", None))
        return AnalysisReport(
            self.builder.summary().with_start(start), (*self.reader.notes, *notes)
        )
