"""An analysis of a streamed CSV in constant memory: rows out as soon as they are known."""

from __future__ import annotations

import contextlib
import dataclasses
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from ..errors import DataError, InputError, arg
from ..observer.config import ObserverConfig
from ..observer.summary import Summary, SummaryBuilder
from ..observer.timeline import EXTREMA_COLUMNS, TIMELINE_COLUMNS, StreamChunk
from ..outputs.writers import RowWriter, open_writer
from ..series.clock import start_utc
from ..series.request import SignalRequest
from .inputs import given_period
from .pipeline import DEFAULT_WARMUP, observe_chunks
from .plan import OutputPlan
from .reports import AnalysisReport

if TYPE_CHECKING:
    from ..outputs.live import LiveSignal, LiveView

__all__ = ["StreamInterrupted", "analyze_stream", "first_above"]


class StreamInterrupted(KeyboardInterrupt):
    """Ctrl-C ended a stream: a KeyboardInterrupt that carries what was seen until then.

    Attributes
    ----------
    report : AnalysisReport
        The summary of the rows written before the interrupt (no files are kept).
    """

    def __init__(self, report: AnalysisReport) -> None:
        super().__init__()
        self.report = report


def first_above(index: np.ndarray, limit: float | None) -> int | None:
    """Position of the first value of ``index`` above ``limit``.

    Parameters
    ----------
    index : ndarray
        Index values, in time order.
    limit : float or None
        The gate (None: no gate).

    Returns
    -------
    int or None
        The position, or None if no value exceeds ``limit`` (or there is none).
    """
    if limit is None:
        return None
    above = np.flatnonzero(np.asarray(index) > limit)
    return int(above[0]) if above.size else None


def _head(chunk: StreamChunk, rows: int) -> StreamChunk:
    """The chunk's first ``rows`` rows, and the extrema decided with them."""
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

    Rows go to the timeline file or to ``stdout`` as soon as they are computed;
    ``stdout`` is flushed whenever the input has nothing more to read at that
    moment (not after every row while input is plentiful). Without a rate
    (``request.rate``) the first ``warmup`` samples are held back to measure
    ``T_s``. Files are moved into place together when the stream ends, or
    when the gate ``fail_above`` ends it.

    Parameters
    ----------
    source : str or Path
        A CSV file (or ``ros2 topic echo --csv`` text), or ``"-"`` for stdin.
    request : SignalRequest
        Which column, time unit, rate, NaN policy; not ``resample``.
    config : ObserverConfig
        The observer's parameters.
    plan : OutputPlan
        From :func:`~vibtool.analysis.plan.plan_outputs` with ``stream=True``.
    stdout : binary file, optional
        Where a timeline without a file goes (default ``sys.stdout.buffer``).
    warmup : int, optional
        Samples held back to measure ``T_s`` (default
        :data:`~vibtool.analysis.pipeline.DEFAULT_WARMUP`).
    fail_above : float, optional
        End the stream at the first sample whose index exceeds this, after
        writing (and flushing) the rows up to and including it; the input is
        not read further. The report's summary then covers those rows, so its
        peak is that sample (``report.exceeds(fail_above)`` is true).
    live : LiveView, optional
        Also publish the rows as they come, and the spans of η < 1 as they close,
        on this view's channels for the signal (left serving at the end).
    unit : str, optional
        The signal's unit where its column names none.

    Returns
    -------
    AnalysisReport
        The summary and the notes (reading, gaps); no result (nothing is kept).

    Raises
    ------
    InputError
        For ``request.resample``, or a source that cannot be streamed (see
        :func:`vibtool.readers.open_stream`).
    DataError
        If the stream has no data rows, or bad samples.
    StreamInterrupted
        On Ctrl-C (a KeyboardInterrupt) after some rows: their summary, for the
        caller to show; no file is kept.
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
                stop = first_above(chunk.index, fail_above)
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
            stack.enter_context(open(self.temps["timeline"], "wb")) if plan.timeline else stdout
        )
        # opened at the first rows: an input refused at its header leaves stdout empty
        self.writer: RowWriter | None = None
        self.ext: RowWriter | None = None
        self.builder: SummaryBuilder | None = None
        self.feed: LiveSignal | None = None

    def write(self, config: ObserverConfig, chunk: StreamChunk, stop: int | None) -> None:
        """One chunk's rows out (flushed at the gate or when the input waits)."""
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
            if self.plan.extrema is not None:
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
        """End the live feed and the writers; DataError if no row came."""
        if self.feed is not None:
            self.feed.finish()
        if self.builder is None or self.writer is None:
            raise DataError(f"{source} has no data rows")
        self.writer.close()
        if self.ext is not None:
            self.ext.close()

    def report(self, notes: list[str]) -> AnalysisReport:
        """The summary of the rows out so far, and the notes."""
        assert self.builder is not None
        return AnalysisReport(_summary(self.builder, self.reader), (*self.reader.notes, *notes))


def _summary(builder: SummaryBuilder, reader: object) -> Summary:
    """The stream's summary, with its absolute start where the reader knows it."""
    return builder.summary().with_start(start_utc(getattr(reader, "start_utc_ns", None)))
