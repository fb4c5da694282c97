"""An analysis of a whole log in memory, one signal or several: read, observe, write the plan.

With several signals the columns outputs are in long form (a first column ``signal``),
message outputs get a channel per signal, the figure a row per signal.
"""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import VibtoolWarning
from ..observer.config import ObserverConfig
from ..observer.timeline import ObserverResult
from ..outputs.plan import BAG, MCAP
from ..outputs.timelines import SignalTimeline, relative_time_note
from ..outputs.writers import write_parts
from ..series.request import Signal, SignalRequest
from ..series.segments import Labelled, Segment, on_log, parse_segment
from .plan import OutputPlan
from .reports import AnalysisReport, SignalsReport
from .several import ConfigLookup, SignalRun, expand_signals, observe_signals
from .summaries import summary_document, write_summary

if TYPE_CHECKING:
    from ..outputs.plotting import FigureOptions
    from ..tuning.verify import Verification

__all__ = ["analyze_signals", "judge_labels", "message_timeline"]


def message_timeline(result: ObserverResult, signal: Signal) -> SignalTimeline:
    """The timeline of ``result`` as the message outputs write it, with ``signal``'s
    unit and absolute start.

    Parameters
    ----------
    result : ObserverResult
        The observer's run on ``signal``.
    signal : Signal
        What was read (its name, unit, ``start_utc_ns`` and ``log_clock``).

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
        log_clock=signal.log_clock if signal.start_utc_ns is not None else None,
    )


def _file_metadata(
    source: str | Path, runs: Sequence[SignalRun], config: ObserverConfig
) -> dict[str, str]:
    """What a message file records of how it was made (of several signals: each)."""
    signals = [run.signal for run in runs]
    meta = {
        "source": str(source),
        "signal": ", ".join(s.name for s in signals),
        "unit": ", ".join(s.unit or "" for s in signals),
        "time": "absolute" if all(s.start_utc_ns is not None for s in signals) else "timeline",
        "observer": json.dumps(asdict(config), sort_keys=True),
    }
    if len(runs) > 1:
        meta["signals"] = json.dumps([s.name for s in signals])
        meta["observers"] = json.dumps(
            {run.name: asdict(run.config) for run in runs}, sort_keys=True
        )
    return meta


def _notes(runs: Sequence[SignalRun], plan: OutputPlan) -> tuple[str, ...]:
    """The notes of reading every signal, each once, and of times the message files lack."""
    notes = [note for run in runs for note in run.signal.notes]
    if plan.messages and any(run.signal.start_utc_ns is None for run in runs):
        outputs = {MCAP: "the MCAP file", BAG: "the bag"}
        fmt = plan.timeline_format
        named = [outputs[fmt]] if fmt in outputs else []
        named += ["the merged copy"] if plan.merge is not None else []
        notes += [relative_time_note(what) for what in named]
    return tuple(dict.fromkeys(notes))


def _verify(run: SignalRun, segments: Sequence[Segment], log: str = "") -> Verification | None:
    if not segments:
        return None
    from ..tuning.verify import check_run

    signal, result = run.signal, run.result
    return check_run(result, on_log(segments, signal.time, result.sample_period), log)


def judge_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    signals: Sequence[str],
    config: ObserverConfig | ConfigLookup,
) -> dict[str, Verification]:
    """Run the observer once over each log of a labels table and judge it on its segments.

    Parameters
    ----------
    labels : sequence of Labelled
        From :func:`vibtool.series.segments.read_labels`.
    request, signals, config
        As :func:`analyze_signals`; the same signals are read from every log.

    Returns
    -------
    dict of str to Verification
        Per signal, every log's figures (:func:`vibtool.tuning.verify.judge`).

    Raises
    ------
    InputError, DataError, ConfigError
        From reading a log, the observer, or a segment outside its log.
    """
    from ..tuning.verify import Verification

    judged: dict[str, list[Verification]] = {}
    for lab in labels:
        runs, _ = observe_signals(
            lab.path, request, expand_signals(lab.path, request, signals), config
        )
        for run in runs:
            checked = _verify(run, lab.segments, lab.name)
            assert checked is not None  # a labels table has segments
            judged.setdefault(run.name, []).append(checked)
    return {name: Verification.of_logs(parts) for name, parts in judged.items()}


def analyze_signals(
    source: str | Path,
    request: SignalRequest,
    signals: Sequence[str],
    config: ObserverConfig | ConfigLookup,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    calm: Sequence[str] = (),
    vibrating: Sequence[str] = (),
    figure: FigureOptions | None = None,
    flag: Callable[[str], str] | None = None,
    unit: str | None = None,
) -> SignalsReport:
    """Read several signals of a log at once, run the observer on each, write what ``plan`` asks for.

    The files are written atomically and together (all or none); the timeline
    (or, with ``--summary``, the summary) goes to ``stdout`` after them when
    the plan has no file for it (a ``table`` timeline is the summary, which the
    caller shows). With several signals, each signal's rows in the
    long-form timeline and extrema (first column ``signal``) are the rows of
    its own run, its summary is its own run's, and its caveats are said.

    Parameters
    ----------
    source : str or Path
        A log file of any format :func:`vibtool.read_signal` reads, or ``"-"`` for stdin.
    request : SignalRequest
        Time column and unit, rate, NaN policy; its ``signal`` is the one signal
        when ``signals`` is empty.
    signals : sequence of str
        Names and patterns (:func:`~vibtool.analysis.several.expand_signals`).
    config : ObserverConfig or ConfigLookup
        One config for all signals, or a lookup by signal (``for_signal``).
    plan : OutputPlan
        From :func:`~vibtool.analysis.plan.plan_outputs`.
    stdout : binary file, optional
        Where a timeline or summary without a file goes (default ``sys.stdout.buffer``).
    calm, vibrating : sequence of str
        ``T0:T1`` segments (s, the log's times) to judge each signal's
        run on (:func:`vibtool.tuning.verify.check_run`).
    figure : FigureOptions, optional
        How to draw the figure, if the plan has one (a row per signal).
    flag : callable, optional
        Spells parameter references in the summary (:func:`~vibtool.errors.spell`).
    unit : str, optional
        The signals' unit where their columns name none.

    Returns
    -------
    SignalsReport
        A report per signal, the notes, and the summary document.

    Raises
    ------
    InputError, DataError, ConfigError
        From the patterns (one that names nothing lists what the log has),
        reading the log, the observer's input contract, or the segments.
    """
    segments = [parse_segment(text, "calm") for text in calm]
    segments += [parse_segment(text, "vibrating") for text in vibrating]
    names = expand_signals(source, request, signals)
    runs, read_warnings = observe_signals(source, request, names, config, unit)
    verifications = [_verify(run, segments) for run in runs]
    fmt = plan.timeline_format
    first = runs[0]
    meta = _file_metadata(source, runs, first.config)
    messages = [message_timeline(run.result, run.signal) for run in runs] if plan.messages else []
    document = summary_document(source, runs, read_warnings, flag)
    timelines = [(run.name, run.result.columns()) for run in runs]

    def timeline(path: Path) -> None:
        if fmt == MCAP:
            from ..outputs.mcapout import write_mcap

            write_mcap(path, messages, metadata=meta)
        elif fmt == BAG:
            from ..outputs.bagout import write_bag

            write_bag(path, messages, metadata=meta)
        else:
            write_parts(path, fmt, timelines)

    def merged(path: Path) -> None:
        from ..outputs.merge import merge_into

        merge_into(source, path, messages, metadata=meta)

    def plot(path: Path) -> None:
        from ..outputs.plotting import plot_result

        fig = plot_result(
            [run.result for run in runs],
            signal_unit=[run.signal.unit for run in runs],
            options=figure,
        )
        fig.savefig(path, format=plan["plot"].format)

    plan.write(
        {
            "timeline": timeline,
            "extrema": lambda path: write_parts(
                path,
                plan["extrema"].format,
                [(run.name, run.result.extrema_columns()) for run in runs],
            ),
            "plot": plot,
            "merge": merged,
            "summary": lambda path: write_summary(path, plan["summary"].format, document),
        }
    )
    out = stdout or sys.stdout.buffer
    if plan.timeline_to_stdout:
        write_parts(out, fmt, timelines)
    summary_out = plan.get("summary")
    if summary_out is not None and summary_out.path is None:
        write_summary(out, summary_out.format, document)
    reports = []
    for run, verification in zip(runs, verifications):
        for (
            caveat
        ) in run.summary.caveats:  # a run nobody should act on says so, whatever the output
            warnings.warn(caveat, VibtoolWarning, stacklevel=2)
        notes = _notes([run], plan)
        reports.append(AnalysisReport(run.summary, notes, run.result, verification))
    return SignalsReport(tuple(reports), _notes(runs, plan), document)
