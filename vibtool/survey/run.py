"""One log of a survey: its signals read, observed and summed up as rows, in the process that runs it.

:func:`survey_log` is what every executor runs, in this process, a local worker
process or a Dask worker: it gets a :class:`LogTask` (paths and options, never
data) and returns the log's rows, so a worker holds one log's chosen signals at
a time. The log is read once for all its signals
(:func:`vibtool.readers.read_signal_outcomes`), which keeps each signal's
warnings and error with it, so that each row holds those of reading its signal
alone. Each row is computed as ``vibtool analyze LOG --signal S`` computes its
summary (:func:`vibtool.analysis.offline.analyze_signals`): the same reader, the
same given or measured ``T_s`` (:func:`~vibtool.analysis.inputs.given_period`),
the same observer. Library errors (:class:`~vibtool.errors.VibtoolError`)
become the row's ``error``; warnings become its ``warnings``; messages keep
their parameter references, which the survey spells at the end.
"""

from __future__ import annotations

import dataclasses
import shlex
import threading
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..analysis.inputs import given_period
from ..analysis.several import log_is_table
from ..errors import VibtoolError, VibtoolWarning, quote
from ..observer.offline import observe
from ..outputs.files import atomic_output
from ..outputs.progress import silenced
from ..outputs.writers import write_columns
from ..readers import SignalOutcome, keep_open, read_signal, read_signal_outcomes
from ..readers.contents import LogInventory, iso_utc
from ..readers.inventory import inventory
from ..readers.patterns import candidates, expand, is_pattern, listed
from ..series.request import SignalRequest
from .configs import SignalConfigs, config_json
from .names import safe_part, timeline_name, unique_parts
from .rows import SurveyRow

__all__ = ["LogRows", "LogTask", "died_rows", "error_rows", "survey_log"]

# Warnings are collected per process (warnings.catch_warnings is process state), so the
# logs of one process are surveyed one at a time, whatever threads a Dask worker runs.
_ONE_AT_A_TIME = threading.Lock()


@dataclass(frozen=True)
class LogTask:
    """What a worker needs to survey one log: its path and the survey's options, no data."""

    log: str  # as the rows show it
    path: str  # absolute, so that any worker finds it
    signals: tuple[str, ...]  # empty: the reader chooses, as analyze without --signal
    request: SignalRequest  # its signal is replaced by each signal's name
    configs: SignalConfigs
    timelines: str | None = None  # the folder (absolute)
    timeline_part: str = "log"  # the log's part of its timelines' names
    overwrite: bool = False
    before_read: Callable[[str], None] | None = None
    strict: bool = False


@dataclass(frozen=True)
class LogRows:
    """What surveying one log gives, sent back from a worker as data: its rows, and the
    warnings that are no one row's (listing the log for the patterns, say), which the
    survey says again where it runs; messages unspelled (parameter references kept)."""

    rows: tuple[SurveyRow, ...]
    warnings: tuple[str, ...] = ()


def error_rows(
    log: str, signals: Sequence[str], configs: SignalConfigs, message: str
) -> list[SurveyRow]:
    """One row per signal pattern (one row when none) of a log, each with ``message`` as its error."""
    return [
        SurveyRow(log, s, error=message, config=config_json(configs.for_signal(s)))
        for s in (signals or ("",))
    ]


def died_rows(task: LogTask, times: int) -> list[SurveyRow]:
    """The error rows of a log whose worker process died ``times`` times while surveying it."""
    message = (
        f"the worker process surveying this log died {times} time(s) (killed, out of memory, "
        f"or a crash while reading); look at it alone with "
        f"{quote('vibtool topics ' + shlex.quote(task.log), 200)}"
    )
    return error_rows(task.log, task.signals, task.configs, message)


def _text(message: Warning | str) -> str:
    """A warning's text with its parameter references kept."""
    return str(message.args[0]) if isinstance(message, Warning) and message.args else str(message)


def _order(task: LogTask, inv: LogInventory) -> list[str]:
    """The rows' signals in the order ``analyze`` gives them: the patterns' order, each
    pattern's signals as it expands them, a pattern that names none in its place."""
    order: list[str] = []
    for p in task.signals:
        names, unmatched = expand([p], inv, time=task.request.time)
        order += unmatched or names
    return list(dict.fromkeys(order))


def _signals(task: LogTask) -> tuple[list[str | None], list[SurveyRow], list[str]]:
    """The signals the task's patterns name in its log, rows for patterns naming none, the order."""
    if not task.signals:
        return [None], [], []
    try:  # in a message log a bracket is an element's name (velocity[elbow_joint])
        table = log_is_table(task.path, task.request, task.signals)
    except VibtoolError:
        table = True  # the log's own error comes with its rows
    if not any(is_pattern(s, table=table) for s in task.signals):
        return list(dict.fromkeys(task.signals)), [], list(task.signals)
    try:
        inv = inventory(task.path, ros_distro=task.request.ros_distro, timing=False)
    except VibtoolError as exc:
        # the names can still be read (and fail on their own); the patterns cannot be expanded
        names = [s for s in task.signals if not is_pattern(s, table=table)]
        bad = [s for s in task.signals if is_pattern(s, table=table)]
        rows = error_rows(task.log, bad, task.configs, exc.unspelled)
        return list(dict.fromkeys(names)), rows, list(task.signals)
    names, unmatched = expand(task.signals, inv, time=task.request.time)
    have = listed(candidates(inv, time=task.request.time))
    rows = []
    for p in unmatched:
        why = (
            f"no signal matches {quote(p)} in {quote(task.log)}; it has {have} "
            f"(see {quote('vibtool topics ' + shlex.quote(task.log), 200)})"
        )
        if task.strict or not names:  # an error only where the log gives no row at all
            rows += error_rows(task.log, [p], task.configs, why)
        else:
            config = config_json(task.configs.for_signal(p))
            rows.append(SurveyRow(task.log, p, unmatched=why, config=config))
    return list(names), rows, _order(task, inv)


def _recorded_vibtool(seen: list[warnings.WarningMessage]) -> tuple[str, ...]:
    """The texts of vibtool's warnings in ``seen``; the others shown again, as they would have been."""
    for w in seen:
        if not issubclass(w.category, VibtoolWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return tuple(_text(w.message) for w in seen if issubclass(w.category, VibtoolWarning))


def _row(
    task: LogTask, name: str | None, part: str | None, read: SignalOutcome | None = None
) -> SurveyRow:
    """The row of one signal: read (unless ``read``, what reading it gave, is given), observed, summed up.

    Its timeline is written too. What reading it with the others of its log gave
    holds its own warnings and error, so its row is the one reading it alone gives.
    """
    shown = name or ""
    config = task.configs.for_signal(shown)
    request = dataclasses.replace(task.request, signal=name)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        try:
            signal = read_signal(task.path, request) if read is None else read.result()
            result = observe(
                signal.time,
                signal.value,
                config,
                sample_period=given_period(request, signal.time_name),
                signal_name=signal.name,
            )
            if task.timelines is not None:
                stem = part or safe_part(signal.name, "signal")
                target = Path(task.timelines) / timeline_name(task.timeline_part, stem)
                with atomic_output(target, overwrite=task.overwrite) as tmp:
                    write_columns(tmp, "csv", result.columns())
        except VibtoolError as exc:
            return SurveyRow(task.log, shown, error=exc.unspelled, config=config_json(config))
    summary = result.summary(unit=signal.unit, source=task.request.command(task.log))
    said = tuple(dict.fromkeys((*signal.warnings, *_recorded_vibtool(seen))))
    return SurveyRow.of_summary(
        task.log,
        name if name is not None else signal.name,
        summary,
        start_utc=None if signal.start_utc_ns is None else iso_utc(signal.start_utc_ns),
        unit=signal.unit,
        warnings=(*said, *summary.caveats),
        notes=tuple(signal.notes),
        config=config_json(config),
    )


def _read_once(task: LogTask, names: Sequence[str | None]) -> list[SignalOutcome]:
    """What reading each of the signals ``names`` alone gives, from one reading of the log.

    An error of the whole log (missing, damaged) is every signal's, as each
    alone would raise it.
    """
    requests = [dataclasses.replace(task.request, signal=n) for n in names]
    try:
        return read_signal_outcomes(task.path, requests)
    except VibtoolError as exc:
        return [SignalOutcome(error=exc) for _ in requests]


def survey_log(task: LogTask) -> LogRows:
    """One log's rows, a row per signal its patterns name, in the order ``analyze`` gives them.

    That is the patterns' order, each pattern's signals in its order (the elements
    of an array as the first message names them), each once; a pattern that names
    none has its error row in its place. Messages are unspelled (parameter
    references kept). A :class:`~vibtool.errors.VibtoolError` becomes the rows'
    ``error``; any other exception (a bug, or what ``task.before_read`` raises) is
    not caught.
    """
    # the survey's bar is over logs: no bar per log; each row records its own warnings;
    # the log is opened once, for its listing (patterns) and its reading alike
    with _ONE_AT_A_TIME, silenced(), keep_open(), warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        rows = _survey_log(task)
    return LogRows(rows, tuple(dict.fromkeys(_recorded_vibtool(seen))))


def _survey_log(task: LogTask) -> tuple[SurveyRow, ...]:
    if task.before_read is not None:
        try:
            task.before_read(task.path)
        except VibtoolError as exc:  # e.g. a log that could not be fetched: its rows say so
            return tuple(error_rows(task.log, task.signals, task.configs, exc.unspelled))
    names, rows, order = _signals(task)
    parts: list[str | None] = [None]
    if names != [None]:
        parts = list(unique_parts((n or "" for n in names), "signal"))
    if len(names) > 1:
        read = _read_once(task, names)
        read.reverse()  # popped in order: each signal let go once observed
        rows += [_row(task, name, part, read.pop()) for name, part in zip(names, parts)]
    else:
        rows += [_row(task, name, part) for name, part in zip(names, parts)]
    place = {signal: k for k, signal in enumerate(order)}
    return tuple(sorted(rows, key=lambda r: place.get(r.signal, len(place))))
