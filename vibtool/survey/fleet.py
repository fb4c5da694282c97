"""A fleet survey: every log under some paths, every signal a pattern names, one row each."""

from __future__ import annotations

import dataclasses
import itertools
import os
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from ..errors import ConfigError, InputError, VibtoolWarning, arg, quote
from ..observer.config import ObserverConfig
from ..readers.patterns import natural_key
from ..series.request import SignalRequest
from .configs import SignalConfigs
from .discover import find_logs
from .executors import run_dask, run_inline, run_local
from .rows import SurveyResult
from .run import LogRows, LogTask, error_rows, unique_parts

__all__ = ["check_timelines", "default_jobs", "survey"]


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # no affinity on this system (macOS, Windows)
        return os.cpu_count() or 1


def check_timelines(folder: str | Path, *, overwrite: bool = False) -> Path:
    """The timelines folder, absolute, made if need be; InputError if it cannot be used."""
    path = Path(folder)
    shown = f"timelines folder {quote(str(path))}"
    try:
        path.mkdir(exist_ok=True)
        used = not overwrite and any(path.iterdir())
    except FileExistsError:
        raise InputError(f"{shown} is a file; choose a folder") from None
    except OSError as exc:  # no parent folder, or a name the file system refuses
        raise InputError(f"{shown}: {exc.strerror or exc}; choose another name") from None
    if used:
        raise InputError(
            f"{shown} is not empty; choose a new folder, or pass {arg('overwrite', True)} to "
            "replace its timelines of the same names"
        )
    return path.absolute()


def survey(
    paths: str | Path | Iterable[str | Path],
    signals: str | Sequence[str] = (),
    config: ObserverConfig | SignalConfigs | str | Path | None = None,
    request: SignalRequest | None = None,
    *,
    jobs: int | None = None,
    scheduler: str | None = None,
    timelines: str | Path | None = None,
    overwrite: bool = False,
    exclude: Iterable[str | Path] = (),
    progress: Callable[[int, int], None] | None = None,
    before_read: Callable[[str], None] | None = None,
    flag: Callable[[str], str] | None = None,
    strict: bool = False,
) -> SurveyResult:
    """Survey every log under ``paths``: one row per (log, signal), by log, then signal.

    Parameters
    ----------
    paths : str, Path or iterable of them
        Log files, log folders (a ROS 2 bag), folders to search recursively, and
        globs (:func:`~vibtool.survey.discover.find_logs`).
    signals : str or sequence of str
        Signal names and patterns (``"/wrench.wrench.force.*"``, ``"F?"``); empty:
        each log's one signal, as ``analyze`` without ``--signal``.
    config : ObserverConfig, SignalConfigs, str or Path, optional
        For every signal, by signal pattern, or a TOML or JSON file; default ``slider``.
    request : SignalRequest, optional
        How to read the logs, as for ``analyze`` (its ``signal`` is not used).
    jobs : int, optional
        Local worker processes (default: the cores this process may use); 1: this process.
        Above 1, a script needs the ``if __name__ == "__main__":`` guard of multiprocessing.
    scheduler : str, optional
        Run on the Dask cluster at this address instead (``tcp://HOST:8786``); every
        worker must be able to read the paths (and write ``timelines``).
    timelines : str or Path, optional
        A new or empty folder (or ``overwrite``) for each row's timeline CSV.
    overwrite : bool
    exclude : iterable of str or Path
        Files and folders under ``paths`` not to survey.
    progress : callable, optional
        Called as ``progress(done, total)`` each time a log is finished.
    before_read : callable, optional
        Called with each log's path, in the process that surveys it, before it is
        read (to fetch it, say); picklable for workers.
    flag : callable, optional
        Spells the parameters that messages name; default as Python (``dedupe=True``).
    strict : bool
        A pattern that names no signal in a log is an error row, not an ``unmatched`` one.

    Returns
    -------
    SurveyResult
        By log (natural order), then signal in the order ``analyze`` gives them. A
        log that cannot be read is no error: its rows say why.

    Raises
    ------
    ConfigError
        If ``jobs`` is below 1, or the config is invalid.
    InputError
        If no path is given, the timelines folder cannot be used, or no Dask
        scheduler answers at ``scheduler``.
    """
    paths = [paths] if isinstance(paths, str | Path) else list(paths)
    if not paths:
        raise InputError("no path to survey; give log files, folders or globs")
    if jobs is not None and jobs < 1:
        raise ConfigError(f"{arg('jobs')} must be 1 or more, got {jobs!r}")
    request = dataclasses.replace(request or SignalRequest(), signal=None)
    patterns = tuple(dict.fromkeys([signals] if isinstance(signals, str) else signals))
    configs = SignalConfigs.of(config)
    folder = None if timelines is None else check_timelines(timelines, overwrite=overwrite)
    found = find_logs(paths, exclude=[*exclude, *([folder] if folder else [])])
    logs = [f.path for f in found if f.error is None]
    tasks = [
        LogTask(
            log,
            os.path.abspath(log),  # any worker finds it
            patterns,
            request,
            configs,
            timelines=None if folder is None else str(folder),
            timeline_part=part,
            overwrite=overwrite,
            before_read=before_read,
            strict=strict,
        )
        for log, part in zip(logs, unique_parts(logs, "log"))
    ]
    per_task = _run(tasks, jobs, scheduler, progress)
    for text in dict.fromkeys(w for one in per_task for w in one.warnings):
        warnings.warn(text, VibtoolWarning, stacklevel=2)  # a worker's, said as if here
    rows = [r for one in per_task for r in one.rows]
    for f in found:
        if f.error is not None:
            rows += error_rows(f.path, patterns, configs, f.error)
    rows.sort(key=lambda r: natural_key(r.log))  # stable: each log's rows stay in its order
    configs.unmatched(
        (r.signal for r in rows if r.error is None and r.unmatched is None), warn=True
    )
    return SurveyResult(tuple(r.spelled(flag) for r in rows))


def _run(
    tasks: list[LogTask],
    jobs: int | None,
    scheduler: str | None,
    progress: Callable[[int, int], None] | None,
) -> list[LogRows]:
    finished = itertools.count(1)

    def done() -> None:
        if progress is not None:
            progress(next(finished), len(tasks))

    workers = min(jobs or default_jobs(), len(tasks))
    if scheduler is not None:
        return run_dask(tasks, scheduler, done)
    if workers <= 1:
        return run_inline(tasks, done)
    return run_local(tasks, workers, done)
