"""``vibtool survey``: every log under some paths, every signal a pattern names, one row each."""

from __future__ import annotations

import sys
from typing import Any

import click

from ..errors import cut, exact, number, number_over
from .flags import flag_of
from .options import (
    FINITE,
    SIGNALS,
    LogOptions,
    Number,
    ObserverOptions,
    file_option,
    format_option,
    log_options,
    observer_options,
    output_options,
)
from .session import EXIT_ERROR, EXIT_FAILED, Session, pass_session, stdout_is_terminal

# survey.rows.FORMATS less parquet, without loading the survey (`vibtool --help` is fast).
#: What the survey can be printed as.
PRINT_FORMATS = ("table", "csv", "json")


@click.command()
@click.argument("paths", nargs=-1, required=True, metavar="PATH...")
@log_options(f"Signal to survey: {SIGNALS}. Default: each log's one signal.", repeat_signal=True)
@observer_options
@click.option(
    "--jobs",
    type=Number(int, 1),
    help="Worker processes on this machine [default: the number of cores]; 1: in this process.",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    envvar="DASK_SCHEDULER_ADDRESS",
    show_envvar=True,
    help="Run on a Dask cluster: its scheduler, e.g. tcp://HOST:8786 (docs/survey.md).",
)
@file_option("--output", "-o", help="Write the rows here: .csv, .json or .parquet (- is stdout).")
@click.option(
    "--timelines",
    type=click.Path(file_okay=False),
    help="Also write each row's timeline CSV in this new or empty folder (LOG__SIGNAL.csv).",
)
@click.option(
    "--fail-above",
    type=FINITE,
    help="Exit 1 if the index of any row exceeds this value.",
)
@click.option(
    "--strict",
    is_flag=True,
    help="A pattern that names no signal in a log is an error (exit 2), not unmatched.",
)
@format_option(
    PRINT_FORMATS,
    "What stdout gets [default: a table on a terminal, else json (nothing with --output)].",
)
@output_options
@pass_session
def survey(
    session: Session,
    paths: tuple[str, ...],
    log_opts: LogOptions,
    observer_opts: ObserverOptions,
    jobs: int | None,
    scheduler: str | None,
    output: str | None,
    timelines: str | None,
    fail_above: float | None,
    fmt: str | None,
    strict: bool,
    force: bool,
) -> int:
    """Survey many logs: one row per (log, signal) with the figures analyze gives.

    PATH is a log, a folder searched recursively (a bag folder counts as one
    log) or a glob (** for any depth). A row gives the log, signal, peak index,
    the time and spans of eta < 1 and more (docs/survey.md). A log that cannot
    be read gets a row with its error and the survey goes on. A
    name without * or ? is read as analyze --signal reads it (a log without it
    is an error); a pattern that names no signal of a log says so in unmatched
    (none naming any: an error). Files list the rows by log, the table the
    worst first.

    Exit status: 2 if any row has an error, else 1 if any row's index exceeds
    --fail-above, else 0.

    \b
    Examples:
      vibtool survey logs/ --signal velocity -o survey.csv
      vibtool survey 'runs/**/*.mcap' --signal '/wrench.wrench.force.*' --jobs 4
      vibtool survey bags/ --signal '/joint_states.velocity[*]' --fail-above 34
      vibtool survey logs/ --signal 'F?' --config tuning.toml --timelines timelines/
      vibtool survey /shared/logs --signal force --scheduler tcp://HOST:8786 -o s.parquet
    """
    from ..outputs.files import atomic_output, check_output
    from ..outputs.progress import Progress
    from ..survey import survey as run_survey
    from ..survey.rows import survey_format, write_rows

    request = log_opts.request()
    config = observer_opts.configs()
    if output == "-":
        output, fmt = None, fmt or "json"
    file_format = None if output is None else survey_format(output)
    if output is not None:
        check_output(output, overwrite=force)  # before the work, not after it
    terminal = stdout_is_terminal()
    shown = fmt or ("table" if terminal else None if output else "json")
    with Progress("surveying", None) as bar:
        result = run_survey(
            paths,
            log_opts.signals,
            config,
            request,
            jobs=jobs,
            scheduler=scheduler,
            timelines=timelines,
            overwrite=force,
            exclude=[output] if output else [],
            progress=bar.at,
            flag=flag_of,
            strict=strict,
        )
    if output is not None and file_format is not None:
        with atomic_output(output, overwrite=force) as tmp, open(tmp, "wb") as handle:
            write_rows(handle, file_format, result.rows)
        session.tell(f"wrote {output}")
    if shown is not None:
        rows = result.worst_first() if shown == "table" else result.rows
        write_rows(sys.stdout.buffer, shown, rows)
    return _status(session, result, fail_above)


#: Characters of the first failed row's log and signal, and of its error, the line shows.
WHERE_SHOWN = 60
ERROR_SHOWN = 180


def _status(session: Session, result: Any, fail_above: float | None) -> int:
    """Say what failed or crossed ``--fail-above`` on stderr; the exit status."""
    unmatched = result.unmatched
    if unmatched:
        session.tell(
            f"Note: {len(unmatched)} of {len(result)} rows are patterns that name no signal in "
            f"their log (the unmatched column says why; --strict makes them errors)"
        )
    failed = result.failed
    if failed:
        first = failed[0]
        where = " ".join(filter(None, (first.log, first.signal)))
        session.tell(
            f"Error: {len(failed)} of {len(result)} rows have an error (exit status 2); "
            f"the first: {cut(where, WHERE_SHOWN, keep_end=True)}: "
            f"{cut(first.error or '', ERROR_SHOWN)}"
        )
        return EXIT_ERROR
    over = result.exceeding(fail_above)
    if over and fail_above is not None:
        worst = over[0]
        session.tell(
            f"vibtool: {len(over)} of {len(result)} rows exceed --fail-above {exact(fail_above)}; "
            f"the worst: index {number_over(worst.peak_index, fail_above)} at "
            f"t = {number(worst.peak_time_s, 12)} s in "
            f"{worst.log} {worst.signal}"
        )
        return EXIT_FAILED
    return 0
