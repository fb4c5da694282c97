"""An analysis of a streamed CSV in constant memory: rows out as soon as they are known."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import BinaryIO

from ..errors import DataError, InputError, arg
from ..observer.config import ObserverConfig
from ..observer.summary import SummaryBuilder
from ..observer.timeline import EXTREMA_COLUMNS, TIMELINE_COLUMNS
from ..outputs.writers import RowWriter, open_writer
from ..series.request import SignalRequest
from .inputs import given_period
from .pipeline import DEFAULT_WARMUP, observe_chunks
from .plan import OutputPlan
from .reports import AnalysisReport

__all__ = ["analyze_stream"]


def analyze_stream(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    warmup: int | None = None,
) -> AnalysisReport:
    """Stream a CSV (a path, or ``"-"`` for stdin) through the observer, in constant memory.

    Rows go to the timeline file or to ``stdout`` as soon as they are computed;
    ``stdout`` is flushed whenever the input has nothing more to read at that
    moment (not after every row while input is plentiful). Without a rate
    (``request.rate``) the first ``warmup`` samples are held back to measure
    ``T_s``. Files are moved into place together when the stream ends.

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
    """
    from ..readers import open_stream

    if request.resample:
        raise InputError(
            f"{arg('resample', True)} needs the whole log; run without "
            f"{arg('stream', True)} to resample"
        )
    stdout = stdout or sys.stdout.buffer
    with contextlib.ExitStack() as stack:
        reader = stack.enter_context(open_stream(source, request))
        temps = stack.enter_context(plan.writing())
        out = stack.enter_context(open(temps["timeline"], "wb")) if plan.timeline else stdout
        writer = open_writer(plan.timeline_format, out, list(TIMELINE_COLUMNS))
        ext: RowWriter | None = None
        if plan.extrema is not None:
            ext = open_writer(
                plan["extrema"].format,
                stack.enter_context(open(temps["extrema"], "wb")),
                list(EXTREMA_COLUMNS),
            )
        builder = None
        stream_notes: list[str] = []
        chunks = observe_chunks(
            reader.chunks(),
            config,
            notes=stream_notes,
            sample_period=given_period(request, reader.time_name),
            warmup=DEFAULT_WARMUP if warmup is None else warmup,
        )
        for chunk in chunks:
            name = reader.signal_name or "value"  # known once the header has been read
            builder = builder or SummaryBuilder(name, chunk.sample_period)
            builder.add(chunk.time, chunk.index_raw, chunk.index, chunk.eta, chunk.extrema_kind)
            writer.write(chunk.columns())
            if ext is not None and chunk.extrema_kind.size:
                ext.write(chunk.extrema_columns())
            if not reader.pending():
                out.flush()
        writer.close()
        if ext is not None:
            ext.close()
        if builder is None:
            raise DataError(f"{reader.source} has no data rows")
    return AnalysisReport(builder.summary(), (*reader.notes, *stream_notes))
