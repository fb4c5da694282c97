"""One log of a survey, in the process that runs it: read once, observed, a row per signal
as ``vibtool analyze LOG --signal S`` sums it up; a VibtoolError is the row's ``error``, a
warning in its ``warnings``, messages unspelled (the survey spells them at the end)."""

from __future__ import annotations

import dataclasses
import hashlib
import re
import shlex
import threading
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..analysis.offline import observe_signal
from ..errors import VibtoolError, VibtoolWarning, quote
from ..outputs.files import atomic_output
from ..outputs.progress import silenced
from ..outputs.writers import write_columns
from ..readers import SignalOutcome, inventory, keep_open, read_signal_outcomes
from ..readers.base import texts
from ..readers.patterns import candidates, expand, is_pattern, listed
from ..series.request import SignalRequest
from .configs import SignalConfigs, config_json
from .rows import SurveyRow

__all__ = [
    "LogRows",
    "LogTask",
    "died_rows",
    "error_rows",
    "safe_part",
    "survey_log",
    "unique_parts",
]

# Warnings are collected per process (warnings.catch_warnings is process state), so the
# logs of one process are surveyed one at a time, whatever threads a Dask worker runs.
_ONE_AT_A_TIME = threading.Lock()


# Timelines are DIR/<log>__<signal>.csv, each part safe (docs/survey.md, "Files"): no
# part holds "__", starts with a dot or holds a separator.
PART_LIMIT = 100
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
_UNDERSCORES = re.compile(r"_{2,}")


def safe_part(text: str, fallback: str = "log") -> str:
    """``text`` (a log's path, a signal's name) as one part of a timeline's file name.

    >>> safe_part("../logs/robot 1/run.bag"), safe_part("/joint_states.velocity[2]")
    ('logs_robot_1_run.bag', 'joint_states.velocity_2')
    """
    part = _UNDERSCORES.sub("_", _UNSAFE.sub("_", text)).strip("._-") or fallback
    if len(part) > PART_LIMIT:
        digest = hashlib.sha1(text.encode("utf-8", "surrogateescape")).hexdigest()[:8]
        part = f"{part[:PART_LIMIT].rstrip('._-')}-{digest}"
    return part


def unique_parts(texts: Iterable[str], fallback: str = "log") -> list[str]:
    """:func:`safe_part` of each text, those that would repeat (without case) numbered."""
    used: set[str] = set()
    parts = []
    for text in texts:
        base = part = safe_part(text, fallback)
        n = 1
        while part.casefold() in used:
            n += 1
            part = f"{base}-{n}"
        used.add(part.casefold())
        parts.append(part)
    return parts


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
    """One log's rows, and the warnings no one row's (said again where the survey runs)."""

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


def _signals(task: LogTask) -> list[str | None | SurveyRow]:
    """In the order ``analyze`` gives them: the signals the task's patterns name in its log,
    and the rows of the patterns that name none."""
    if not task.signals:
        return [None]
    if not any(map(is_pattern, task.signals)):  # the listing says which are (brackets)
        return list(dict.fromkeys(task.signals))
    try:
        inv = inventory(task.path, ros_distro=task.request.ros_distro, timing=False)
    except VibtoolError as exc:
        # the names can still be read (and fail on their own); the patterns cannot be expanded
        return [
            error_rows(task.log, [s], task.configs, exc.unspelled)[0] if is_pattern(s) else s
            for s in dict.fromkeys(task.signals)
        ]
    each = [expand([p], inv, time=task.request.time) for p in task.signals]
    some = any(found for found, _ in each)  # an error only where the log gives no row at all
    have = listed(candidates(inv, time=task.request.time))
    out: list[str | None | SurveyRow] = []
    for found, unmatched in each:
        out += found
        for p in unmatched:
            why = (
                f"no signal matches {quote(p)} in {quote(task.log)}; it has {have} "
                f"(see {quote('vibtool topics ' + shlex.quote(task.log), 200)})"
            )
            config = config_json(task.configs.for_signal(p))
            if task.strict or not some:
                out.append(SurveyRow(task.log, p, error=why, config=config))
            else:
                out.append(SurveyRow(task.log, p, unmatched=why, config=config))
    return list(dict.fromkeys(out))


def _row(task: LogTask, name: str | None, part: str | None, read: SignalOutcome) -> SurveyRow:
    """The row of one signal (and its timeline), from what reading it with the others gave."""
    shown = name or ""
    config = task.configs.for_signal(shown)
    request = dataclasses.replace(task.request, signal=name)
    try:
        run = observe_signal(read.result(), request, config, task.log)
        if task.timelines is not None:
            stem = part or safe_part(run.signal.name, "signal")
            target = Path(task.timelines) / f"{task.timeline_part}__{stem}.csv"
            with atomic_output(target, overwrite=task.overwrite) as tmp:
                write_columns(tmp, "csv", run.result.columns())
    except VibtoolError as exc:
        return SurveyRow(task.log, shown, error=exc.unspelled, config=config_json(config))
    return SurveyRow.of_run(task.log, shown or run.signal.name, run, config_json(config))


def survey_log(task: LogTask) -> LogRows:
    """One log's rows, a row per signal its patterns name, in the order ``analyze`` gives them
    (a VibtoolError is the rows' ``error``; any other exception is not caught)."""
    # no progress bar per log (the survey's is over logs); the log is opened once, for
    # its listing (patterns) and its reading alike
    with _ONE_AT_A_TIME, silenced(), keep_open(), warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", VibtoolWarning)
        rows = _survey_log(task)
    return LogRows(rows, tuple(dict.fromkeys(texts(seen))))


def _survey_log(task: LogTask) -> tuple[SurveyRow, ...]:
    if task.before_read is not None:
        try:
            task.before_read(task.path)
        except VibtoolError as exc:  # e.g. a log that could not be fetched: its rows say so
            return tuple(error_rows(task.log, task.signals, task.configs, exc.unspelled))
    items = _signals(task)
    names = [s for s in items if not isinstance(s, SurveyRow)]
    parts = [None] if names == [None] else unique_parts((n or "" for n in names), "signal")
    requests = [dataclasses.replace(task.request, signal=n) for n in names]
    try:
        read = read_signal_outcomes(task.path, requests)
    except VibtoolError as exc:  # the whole log's error is every signal's
        read = [SignalOutcome(error=exc) for _ in requests]
    read.reverse()  # popped in order: each signal let go once observed
    part = dict(zip(names, parts))
    return tuple(
        s if isinstance(s, SurveyRow) else _row(task, s, part[s], read.pop()) for s in items
    )
