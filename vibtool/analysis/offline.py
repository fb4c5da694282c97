"""An analysis of a whole log in memory, one signal or several, read at once; with several
the columns outputs are in long form (a first column ``signal``), message outputs get a
channel per signal, the figure a row per signal."""

from __future__ import annotations

import dataclasses
import json
import shlex
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError, VibtoolWarning, arg, quote
from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..observer.timeline import ObserverResult
from ..outputs.plan import BAG, MCAP
from ..outputs.timelines import SignalTimeline, relative_time_note
from ..outputs.writers import write_parts
from ..readers.patterns import candidates, expand, is_pattern, listed
from ..series.clock import start_utc
from ..series.request import Signal, SignalRequest
from ..series.segments import Labelled, Segment, on_log, parse_segment
from .inputs import given_period
from .plan import OutputPlan
from .reports import AnalysisReport, SignalRun, SignalsReport
from .summaries import summary_document, write_summary

if TYPE_CHECKING:
    from ..outputs.plotting import FigureOptions
    from ..survey.configs import SignalConfigs
    from ..tuning.verify import Verification

__all__ = [
    "analyze_signals",
    "expand_signals",
    "judge_labels",
    "message_timeline",
    "observe_signals",
]


def expand_signals(
    source: str | Path, request: SignalRequest, signals: Sequence[str]
) -> list[str | None]:
    """The signals ``signals`` (names kept as given, patterns expanded) names in ``source``, in
    order, each once; InputError for a pattern that names none or is given with stdin."""
    if not signals:
        return [request.signal]
    # stdin is read as a message log (velocity[elbow_joint]); a file's listing says which it is
    patterns = [s for s in signals if is_pattern(s, table=str(source) != "-")]
    if not patterns:
        return list(dict.fromkeys(signals))
    if str(source) == "-":
        raise InputError(
            f"{arg('signal', patterns[0])} is a pattern, matched against what a log holds; "
            "standard input cannot be listed first: name each signal, or pass the file"
        )
    from ..readers import inventory

    inv = inventory(source, ros_distro=request.ros_distro, timing=False)
    found, unmatched = expand(signals, inv, time=request.time)
    if unmatched:
        hint = quote("vibtool topics " + shlex.quote(str(source)), 200)
        raise InputError(
            f"no signal matches {arg('signal', unmatched[0])} in {quote(str(source))}; it has "
            f"{listed(candidates(inv, time=request.time))} (see {hint})"
        )
    return list(found)


def observe_signal(
    signal: Signal,
    request: SignalRequest,
    config: ObserverConfig,
    source: str,
    measured: float | None = None,
) -> SignalRun:
    """One signal's run, its observer's warnings kept (not said); ``measured``: a known ``T_s``."""
    from ..readers.base import texts

    given = given_period(request, signal.time_name)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        result = observe(
            signal.time,
            signal.value,
            config,
            sample_period=measured if given is None else given,
            signal_name=signal.name,
            signal_unit=signal.unit,
        )
    summary = result.summary(source=request.command(source))
    return SignalRun(
        signal, result, summary.with_start(start_utc(signal.start_utc_ns)), texts(seen)
    )


def observe_signals(
    source: str | Path,
    request: SignalRequest,
    signals: Sequence[str | None],
    config: ObserverConfig | SignalConfigs,
    unit: str | None = None,
) -> tuple[list[SignalRun], tuple[str, ...]]:
    """The runs of ``signals`` (from :func:`expand_signals`), read at once, each signal once
    and with its config, and what reading the log said; every warning is said as it comes."""
    from ..readers import read_signals

    requests = [dataclasses.replace(request, signal=name) for name in signals]
    read = read_signals(source, requests)
    said = tuple(dict.fromkeys(w for s in read for w in s.warnings))
    runs: dict[str, SignalRun] = {}
    # signals of one topic share their times: the median step is measured once
    periods: dict[int, float] = {}
    for req, signal in zip(requests, read):
        if signal.name not in runs:
            if unit and not signal.unit:
                signal = dataclasses.replace(signal, unit=unit)
            one = config if isinstance(config, ObserverConfig) else config.for_signal(signal.name)
            run = observe_signal(signal, req, one, str(source), periods.get(id(signal.time)))
            for text in run.warnings:
                warnings.warn(text, VibtoolWarning, stacklevel=2)
            if given_period(req, signal.time_name) is None:
                periods[id(signal.time)] = run.result.sample_period
            runs[signal.name] = run
    return list(runs.values()), said


def message_timeline(result: ObserverResult, signal: Signal) -> SignalTimeline:
    """The timeline of ``result`` as the message outputs write it."""
    return SignalTimeline.of(
        signal.name,
        result.columns(),
        v_min=result.config.v_min,
        sample_period=result.sample_period,
        unit=signal.unit,
        start_utc_ns=signal.start_utc_ns,
        log_clock=signal.log_clock if signal.start_utc_ns is not None else None,
    )


def _file_metadata(source: str | Path, runs: Sequence[SignalRun]) -> dict[str, str]:
    signals = [run.signal for run in runs]
    meta = {
        "source": str(source),
        "signal": ", ".join(s.name for s in signals),
        "unit": ", ".join(s.unit or "" for s in signals),
        "time": "absolute" if all(s.start_utc_ns is not None for s in signals) else "timeline",
        "observer": json.dumps(dataclasses.asdict(runs[0].result.config), sort_keys=True),
    }
    if len(runs) > 1:
        meta["signals"] = json.dumps([s.name for s in signals])
        meta["observers"] = json.dumps(
            {run.signal.name: dataclasses.asdict(run.result.config) for run in runs}, sort_keys=True
        )
    return meta


def _notes(runs: Sequence[SignalRun], plan: OutputPlan) -> tuple[str, ...]:
    """The notes of reading every signal, each once, and of times the message files lack."""
    notes = [note for run in runs for note in run.signal.notes]
    if plan.messages and any(run.signal.start_utc_ns is None for run in runs):
        named = [{MCAP: "the MCAP file", BAG: "the bag"}.get(plan.timeline_format)]
        named += ["the merged copy"] if "merge" in plan else []
        notes += [relative_time_note(what) for what in named if what]
    return tuple(dict.fromkeys(notes))


def _verify(run: SignalRun, segments: Sequence[Segment], log: str = "") -> Verification:
    from ..tuning.verify import check_run

    return check_run(run.result, on_log(segments, run.signal.time, run.result.sample_period), log)


def judge_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    signals: Sequence[str],
    config: ObserverConfig | SignalConfigs,
) -> dict[str, Verification]:
    """Per signal, its judgement on the segments of every log of a labels table (each log read
    once; ``request``, ``signals``, ``config`` as for :func:`analyze_signals`)."""
    from ..tuning.verify import Verification

    judged: dict[str, list[Verification]] = {}
    for lab in labels:
        runs, _ = observe_signals(
            lab.path, request, expand_signals(lab.path, request, signals), config
        )
        for run in runs:
            judged.setdefault(run.signal.name, []).append(_verify(run, lab.segments, lab.name))
    return {name: Verification.of_logs(parts) for name, parts in judged.items()}


def analyze_signals(
    source: str | Path,
    request: SignalRequest,
    signals: Sequence[str],
    config: ObserverConfig | SignalConfigs,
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

    The files are written atomically and together (all or none); the timeline (or,
    with ``--summary``, the summary) goes to ``stdout`` (default ``sys.stdout.buffer``)
    when the plan has no file for it; a ``table`` timeline is the summary, which the
    caller shows. Each signal's rows, summary and caveats are those of its own run.

    Parameters
    ----------
    source, request, signals, config
        As for :func:`expand_signals` and :func:`observe_signals`.
    plan : OutputPlan
        From :func:`~vibtool.analysis.plan.plan_outputs`.
    calm, vibrating : sequence of str
        ``T0:T1`` segments (s) to judge each signal's run on.
    figure : FigureOptions, optional
        How to draw the figure (a row per signal).
    flag : callable, optional
        Spells parameter references in the summary (:func:`~vibtool.errors.spell`).
    unit : str, optional
        The signals' unit where their columns name none.

    Raises
    ------
    InputError, DataError, ConfigError
        From the patterns, reading the log, the observer, or the segments.
    """
    segments = [parse_segment(text, "calm") for text in calm]
    segments += [parse_segment(text, "vibrating") for text in vibrating]
    names = expand_signals(source, request, signals)
    runs, read_warnings = observe_signals(source, request, names, config, unit)
    verifications = [_verify(run, segments) if segments else None for run in runs]
    fmt = plan.timeline_format
    meta = _file_metadata(source, runs)
    messages = [message_timeline(run.result, run.signal) for run in runs] if plan.messages else []
    document = summary_document(source, runs, read_warnings, flag)
    timelines = [(run.signal.name, run.result.columns()) for run in runs]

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
        from ..outputs.mcapout import merge_into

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
                [(run.signal.name, run.result.extrema_columns()) for run in runs],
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
        # a run nobody should act on says so, whatever the output
        for caveat in run.summary.caveats:
            warnings.warn(caveat, VibtoolWarning, stacklevel=2)
        reports.append(AnalysisReport(run.summary, _notes([run], plan), run.result, verification))
    return SignalsReport(tuple(reports), _notes(runs, plan), document)
