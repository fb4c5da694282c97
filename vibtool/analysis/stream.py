"""``analyze --stream``: a CSV through the observer in constant memory, rows out as they are known."""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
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
    checked = (check_samples(t, y) for t, y in chunks)
    first: list[tuple[np.ndarray, np.ndarray]] = []
    if sample_period is None:  # the first samples held back to measure T_s
        held = 0
        for t, y in checked:
            first.append((t, y))
            held += t.size
            if held >= warmup:
                break
        if not held:
            return
        t, y = check_samples(
            np.concatenate([t for t, _ in first]), np.concatenate([y for _, y in first])
        )
        first, sample_period = [(t, y)], median_period(t)
    ts = float(sample_period)
    observer = StreamingObserver(config, ts)
    last_t = np.empty(0)  # the previous chunk's last time, if any
    warned, gaps, largest = False, 0, (0.0, 0.0)  # largest: its step, the time after it (s)
    for t, y in itertools.chain(first, checked):
        chunk = observer.process(t, y)  # first: it rejects times that do not increase
        t = chunk.time
        steps = np.diff(np.concatenate((last_t, t)))
        last_t = t[-1:] if t.size else last_t
        long = steps > GAP_FACTOR * ts
        if long.any():
            gaps += int(long.sum())
            k = int(np.argmax(np.where(long, steps, 0.0)))
            if steps[k] > largest[0]:
                largest = (float(steps[k]), float(t[k - steps.size + t.size]))
        k = int(np.argmax(np.abs(steps - ts))) if steps.size else 0
        if not warned and steps.size and abs(steps[k] - ts) > JITTER_TOLERANCE * ts:
            fix = (
                f"run without {arg('stream', True)} and with {arg('resample', True)} to put "
                "the log on a uniform grid"
            )
            at = f"at t = {float(t[max(k - 1, 0)])!r} s"
            text = jitter_message("stream", at, float(steps[k]), ts, fix)
            warnings.warn(text, VibtoolWarning, stacklevel=2)
            warned = True
        yield chunk
    if gaps and notes is not None:
        step, after = largest
        notes.append(
            f"{gaps} {'gap' if gaps == 1 else 'gaps'} in the stream (steps longer than "
            f"{GAP_FACTOR:g} T_s = {ts:.6g} s); the largest was {step:.6g} s "
            f"({step / ts:.3g} T_s) before t = {after!r} s"
        )


class StreamInterrupted(KeyboardInterrupt):
    """Ctrl-C ended a stream: its ``report`` sums up the rows written before (no file is kept)."""

    def __init__(self, report: AnalysisReport) -> None:
        super().__init__()
        self.report = report


def _head(chunk: StreamChunk, rows: int) -> StreamChunk:
    cut = ("time", "value", "index_raw", "index", "eta", "kind")
    return dataclasses.replace(chunk, **{name: getattr(chunk, name)[:rows] for name in cut})


def analyze_stream(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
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
        For ``resample``, a source that cannot be streamed, no data rows, bad samples;
        :class:`StreamInterrupted` on Ctrl-C after some rows.
    """
    from ..readers import open_stream

    if request.resample:
        raise InputError(
            f"{arg('resample', True)} needs the whole log; run without "
            f"{arg('stream', True)} to resample"
        )
    with contextlib.ExitStack() as stack:
        reader = stack.enter_context(open_stream(source, request))
        # a stream that knows its unit or absolute start offers them as a Signal does
        unit = getattr(reader, "unit", None) or unit
        out = _StreamOut(stack, plan, stdout or sys.stdout.buffer, reader, live, config, unit)
        out.source = request.command(str(source))
        notes: list[str] = []
        chunks = observe_chunks(
            reader.chunks(),
            config,
            notes=notes,
            sample_period=given_period(request, reader.time_name),
        )
        stack.enter_context(contextlib.closing(chunks))
        try:
            for chunk in chunks:
                above = np.flatnonzero(chunk.index > (np.inf if fail_above is None else fail_above))
                stop = int(above[0]) if above.size else None
                out.write(chunk if stop is None else _head(chunk, stop + 1), stop)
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

    source = ""

    def __init__(
        self,
        stack: contextlib.ExitStack,
        plan: OutputPlan,
        stdout: BinaryIO,
        reader: Any,
        live: LiveView | None,
        config: ObserverConfig,
        unit: str | None,
    ) -> None:
        self.stack, self.plan, self.reader, self.live = stack, plan, reader, live
        self.config, self.unit = config, unit
        self.temps = stack.enter_context(plan.writing())
        timeline = self.temps.get("timeline")
        self.out = stdout if timeline is None else stack.enter_context(open(timeline, "wb"))
        # opened at the first rows: an input refused at its header leaves stdout empty
        self.writer: RowWriter | None = None
        self.ext: RowWriter | None = None
        self.builder: SummaryBuilder | None = None
        self.feed: LiveSignal | None = None

    def write(self, chunk: StreamChunk, stop: int | None) -> None:
        name = self.reader.signal_name or "value"  # known once the header has been read
        # as the offline analysis does, so that both modes say the same
        self.builder = self.builder or SummaryBuilder(
            name, chunk.sample_period, self.config, unit=self.unit, source=self.source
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
            self.feed = self.feed or self.live.signal(name, v_min=self.config.v_min, unit=self.unit)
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
