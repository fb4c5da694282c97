"""An analysis of a whole log in memory: read, observe, write the planned outputs.

Besides columns (CSV, JSON, Parquet), the timeline may be written as messages:
an MCAP file, a ROS 2 bag, or a copy of an MCAP input with vibtool's channels
added (:mod:`vibtool.outputs.mcapout`, :mod:`~vibtool.outputs.bagout`,
:mod:`~vibtool.outputs.merge`), stamped with the log's absolute times.
"""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import VibtoolWarning
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.timeline import ObserverResult
from ..outputs.plan import BAG, MCAP
from ..outputs.timelines import SignalTimeline, relative_time_note
from ..outputs.writers import write_columns
from ..series.clock import start_utc
from ..series.request import Signal, SignalRequest
from ..series.segments import check_segments, parse_segment
from .inputs import given_period
from .plan import OutputPlan
from .reports import AnalysisReport

if TYPE_CHECKING:
    from ..outputs.figure_options import FigureOptions

__all__ = ["analyze_log", "message_timeline"]


def message_timeline(result: ObserverResult, signal: Signal) -> SignalTimeline:
    """The timeline of ``result`` as the message outputs write it, with ``signal``'s
    unit and absolute start.

    Parameters
    ----------
    result : ObserverResult
        The observer's run on ``signal``.
    signal : Signal
        What was read (its name, unit and ``start_utc_ns``).

    Returns
    -------
    SignalTimeline
    """
    return SignalTimeline.of(
        signal.name,
        result.columns(),
        v_min=result.config.v_min,
        sample_period=result.sample_period,
        unit=signal.unit,
        start_utc_ns=signal.start_utc_ns,
    )


def _file_metadata(source: str | Path, signal: Signal, config: ObserverConfig) -> dict[str, str]:
    """What a message file records of how it was made."""
    return {
        "source": str(source),
        "signal": signal.name,
        "unit": signal.unit or "",
        "time": "absolute" if signal.start_utc_ns is not None else "timeline",
        "observer": json.dumps(asdict(config), sort_keys=True),
    }


def analyze_log(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    calm: Sequence[str] = (),
    vibrating: Sequence[str] = (),
    figure: FigureOptions | None = None,
) -> AnalysisReport:
    """Read a whole log, run the observer, and write what ``plan`` asks for.

    The files are written atomically and together (all or none); the timeline
    goes to ``stdout`` after them when the plan has no file for it (a ``table``
    timeline is the summary, which the caller shows).

    Parameters
    ----------
    source : str or Path
        A log file of any format :func:`vibtool.read_signal` reads, or ``"-"`` for stdin.
    request : SignalRequest
        Which column, time unit, rate, NaN policy.
    config : ObserverConfig
        The observer's parameters.
    plan : OutputPlan
        From :func:`~vibtool.analysis.plan.plan_outputs`.
    stdout : binary file, optional
        Where a timeline without a file goes (default ``sys.stdout.buffer``).
    calm, vibrating : sequence of str
        ``T0:T1`` segments (seconds from the log's first sample) to judge the run
        on, as ``tune --from`` judges a tuning (:func:`vibtool.tuning.verify.check_run`):
        how a tuning made on one recording does on another.
    figure : FigureOptions, optional
        How to draw the figure, if the plan has one (extrema, a stretch of time).

    Returns
    -------
    AnalysisReport
        The summary, the notes on reading, and the whole result.

    Raises
    ------
    InputError, DataError, ConfigError
        From reading the log, the observer's input contract, or the windows.
    """
    from ..readers import read_signal

    segments = [parse_segment(text, "calm") for text in calm]
    segments += [parse_segment(text, "vibrating") for text in vibrating]
    signal = read_signal(source, request)
    result = observe(
        signal.time,
        signal.value,
        config,
        sample_period=given_period(request, signal.time_name),
        signal_name=signal.name,
        signal_unit=signal.unit,
    )
    columns = result.columns()
    fmt = plan.timeline_format
    notes = signal.notes
    messages: list[SignalTimeline] = []
    meta = _file_metadata(source, signal, config)
    if plan.messages:
        messages.append(message_timeline(result, signal))
        if signal.start_utc_ns is None:
            outputs = {MCAP: "the MCAP file", BAG: "the bag"}
            named = [outputs[fmt]] if fmt in outputs else []
            named += ["the merged copy"] if plan.merge is not None else []
            notes += tuple(relative_time_note(what) for what in named)

    def timeline(path: Path) -> None:
        if fmt == MCAP:
            from ..outputs.mcapout import write_mcap

            write_mcap(path, messages, metadata=meta)
        elif fmt == BAG:
            from ..outputs.bagout import write_bag

            write_bag(path, messages, metadata=meta)
        else:
            write_columns(path, fmt, columns)

    def merged(path: Path) -> None:
        from ..outputs.merge import merge_into

        merge_into(source, path, messages, metadata=meta)

    plan.write(
        {
            "timeline": timeline,
            "extrema": lambda path: write_columns(
                path, plan["extrema"].format, result.extrema_columns()
            ),
            "plot": lambda path: result.plot(signal_unit=signal.unit, options=figure).savefig(
                path, format=plan["plot"].format
            ),
            "merge": merged,
        }
    )
    if plan.timeline is None and fmt != "table":
        write_columns(stdout or sys.stdout.buffer, fmt, columns)
    verification = None
    if segments:
        from ..tuning.verify import check_run

        check_segments(segments, float(signal.time[-1] - signal.time[0]), result.sample_period)
        verification = check_run(result, segments)
    summary = result.summary(source=str(source)).with_start(start_utc(signal.start_utc_ns))
    for caveat in summary.caveats:  # a run nobody should act on says so, whatever the output
        warnings.warn(caveat, VibtoolWarning, stacklevel=2)
    return AnalysisReport(summary, notes, result, verification)
