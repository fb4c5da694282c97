"""``vibtool analyze``: the vibration index of a log, or one of the two baselines on it."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import click

from .flags import flag_of, spelled
from .options import (
    FINITE,
    LOG_TIMES,
    SIGNALS,
    BaselineOptions,
    LogOptions,
    ObserverOptions,
    PlotOptions,
    baseline_options,
    file_option,
    format_option,
    log_options,
    observer_options,
    output_options,
    plot_options,
    segment_options,
    typed,
)
from .session import EXIT_FAILED, Session, exceeded, pass_session, stdout_is_terminal

if TYPE_CHECKING:
    from ..analysis.plan import OutputPlan
    from ..analysis.reports import AnalysisReport
    from ..observer.config import ObserverConfig
    from ..outputs.plotting import FigureOptions
    from ..series.request import SignalRequest
    from ..survey.configs import SignalConfigs
    from ..tuning.verify import Verification

# TIMELINE_FORMATS as the library's outputs.writers.FORMATS, which loads
# numpy: `vibtool --help` must start fast (a test holds them equal).
#: The observers ``--observer`` chooses from.
OBSERVERS = ("time", "passivity", "spectral")
#: What the timeline can be written as.
TIMELINE_FORMATS = ("csv", "json", "parquet", "table")


@click.command()
@click.argument("log", metavar="FILE|-", required=False)
@log_options(f"Signal to analyse: {SIGNALS}.", ros2_csv=True, repeat_signal=True, unit=True)
@observer_options
@format_option(
    TIMELINE_FORMATS,
    "Output format [default: table on a terminal, else csv; with --summary: "
    "table on a terminal, else json].",
)
@click.option(
    "--output",
    "-o",
    type=click.Path(),
    help="Write the timeline here: .csv, .json, .parquet or .mcap by suffix, a "
    "ROS 2 bag for FOLDER/ (or a name without suffix); - is stdout.",
)
@click.option(
    "--summary",
    is_flag=True,
    help="Print the summary instead of the timeline: a table on a terminal, else JSON "
    "(--format table|json); -o still writes the timeline.",
)
@file_option("--summary-output", help="Write the summary here too: .json, or .txt for the table.")
@file_option("--extrema", help="Write extrema (time,value,kind).")
@file_option("--plot", help="Draw signal, index and eta (.png, .pdf or .svg).")
@plot_options
@click.option(
    "--stream",
    is_flag=True,
    help="Rows out as input comes in, constant memory (CSV input; docs/live.md).",
)
@click.option(
    "--fail-above",
    type=FINITE,
    help="Exit 1 if the index ever exceeds this value (with --stream: at that sample).",
)
@file_option(
    "--merge-into",
    help="With an MCAP log: write a copy of it with the vibtool channels added (.mcap); "
    "piped, stdout then gets nothing without -o - or --summary.",
)
@click.option(
    "--foxglove",
    metavar="[HOST:]PORT",
    help="With --stream: serve the timeline live to Foxglove on PORT (of 127.0.0.1 "
    "unless HOST is given; 0: a free one).",
)
@segment_options(
    f"Judge the run on a segment of normal use ({LOG_TIMES}; repeat for several): "
    "eta must stay 1. Exit 1 if it does not.",
    "Judge the run on a segment with vibration: eta < 1 for most of it.",
    "Instead of FILE: judge the run on the segments of several logs (exit 1 as with --calm)",
)
@click.option(
    "--observer",
    type=click.Choice(OBSERVERS),
    default="time",
    help="time: the paper's observer; passivity: Hannaford & Ryu's PO/PC on "
    "--force-column and --velocity-column; spectral: sliding-FFT observer.",
)
@baseline_options
@output_options
@pass_session
def analyze(
    session: Session,
    log: str | None,
    log_opts: LogOptions,
    observer_opts: ObserverOptions,
    fmt: str | None,
    output: str | None,
    summary: bool,
    summary_output: str | None,
    extrema: str | None,
    plot: str | None,
    plot_opts: PlotOptions,
    stream: bool,
    fail_above: float | None,
    merge_into: str | None,
    foxglove: str | None,
    calm: tuple[str, ...],
    vibrating: tuple[str, ...],
    labels: str | None,
    observer: str,
    baseline_opts: BaselineOptions,
    force: bool,
) -> int:
    """Compute the vibration index and control ratio of a log.

    FILE is CSV, Parquet, MCAP, a ROS 1 bag or a ROS 2 bag (folder or file); -
    reads CSV from stdin. In a bag or MCAP, --signal is /topic.field.path, e.g.
    /wrench.wrench.force.x or /joint_states.velocity[2]. Output is a row per
    sample, time,value,index_raw,index,eta (s, signal units, index units, -): CSV
    when piped, a summary on a terminal; -o FILE.mcap or FOLDER/ (a ROS 2 bag)
    writes messages on /vibtool/<signal> at the log's times (docs/outputs.md).
    Several signals are read in one pass, written in long form (a first column
    signal); a --config file may hold a table per signal pattern (docs/tuning.md).
    --observer passivity writes time,force,velocity,power,energy,alpha (s, N,
    m/s, W, J, N s/m), spectral time,value,index_raw,frequency,index.

    \b
    Examples:
      vibtool analyze sample_data/stiff_interaction.csv --signal velocity
      vibtool analyze log.parquet --signal force --preset iad -o timeline.csv
      vibtool analyze log.csv --signal velocity --plot fig.png --fail-above 34
      tail -f log.csv | vibtool analyze - --stream --fail-above 34 --foxglove 8765
      vibtool analyze run.bag --signal /wrench.wrench.force.x
      vibtool analyze run.mcap --signal /odom.twist.twist.linear.x -o result.mcap
      vibtool analyze run.mcap --signal '/wrench.wrench.force.*' --plot forces.png
      vibtool analyze log.csv --signal 'F?' --summary --format json
      vibtool analyze log.csv --observer spectral --signal velocity --cutoff 4
      vibtool analyze other_run.csv --signal Fz --config tuned.toml \\
          --calm 0:0.6 --vibrating 3.9:4.6
      vibtool analyze --labels held_out.csv --signal Fz --config tuned.toml
    """
    from ..analysis.plan import check_baseline_plan, check_signals, plan_outputs
    from ..readers import keep_open

    click.get_current_context().with_resource(keep_open())  # each log is opened once a run
    if labels is not None:
        return _labels(session, labels, log_opts, observer_opts)
    if log is None:
        raise click.UsageError("give a log (FILE or -), or --labels TABLE")
    signals = log_opts.signals
    if foxglove is not None and not stream:
        raise click.UsageError("--foxglove serves a stream live; add --stream")
    if (calm or vibrating) and (stream or observer != "time"):
        raise click.UsageError(
            "--calm/--vibrating judge the time observer on a whole log; drop --stream "
            "(for the baselines on segments: vibtool compare LOG --calm ... --vibrating ...)"
        )
    check_signals(signals, observer=observer, stream=stream)
    spectral = baseline_opts.spectral()
    configs = observer_opts.configs()
    figure = plot_opts.figure(plot)
    # one signal (or none: the reader chooses) for a stream and the baselines
    one = signals[0] if signals and (stream or observer != "time") else None
    request = log_opts.request(signal=one)
    terminal = stdout_is_terminal()
    plan = plan_outputs(
        log, format=fmt, output=output, extrema=extrema, plot=plot, overwrite=force, stream=stream,
        terminal=terminal, merge_into=merge_into, summary=summary, summary_output=summary_output,
    )  # fmt: skip
    port = bool(baseline_opts.force_column or baseline_opts.velocity_column)
    check_baseline_plan(observer, plan, stream=stream, fail_above=fail_above, port_columns=port)
    shows_summary = plan.timeline_format == "table" or ("timeline" in plan.files() and terminal)
    if observer != "time":
        from ..analysis.baselines import analyze_passivity, analyze_spectral

        if observer == "passivity":
            baseline = analyze_passivity(
                log, request, baseline_opts.force_column, baseline_opts.velocity_column, plan,
                sys.stdout.buffer, velocity_floor=baseline_opts.velocity_floor,
            )  # fmt: skip
        else:
            baseline = analyze_spectral(log, request, spectral, plan, sys.stdout.buffer)
        _notes(session, baseline.notes)
        if shows_summary:
            click.echo(baseline.text, nl=False)
        if fail_above is not None and baseline.peak is not None and baseline.exceeds(fail_above):
            session.tell(exceeded("spectral index", baseline.peak, fail_above))
            return EXIT_FAILED
        return 0
    if stream:
        config = configs.for_signal(one or "")  # a stream's one signal: its table's config
        report = _stream(
            session, log, request, config, plan, shows_summary, fail_above, foxglove, log_opts.unit
        )
        reports, notes = [report], report.notes
    else:
        reports, notes = _offline(
            session, log, request, log_opts, configs, plan, terminal, calm, vibrating, figure
        )
    _notes(session, notes)
    printed = "summary" in plan and plan["summary"].path is None  # --summary: it was the output
    if shows_summary and not printed:
        click.echo("\n".join(r.summary.to_text(flag_of) for r in reports), nl=False)
    return _status(session, reports, fail_above)


def _notes(session: Session, notes: Sequence[str]) -> None:
    for note in notes:
        session.tell(f"Note: {spelled(note)}")


#: What ``analyze --labels`` leaves out: it writes no timeline, only its judgement.
NOT_WITH_LABELS = (
    "log", "fmt", "output", "summary", "summary_output", "extrema", "plot", "stream",
    "fail_above", "merge_into", "foxglove", "calm", "vibrating", "observer",
)  # fmt: skip


def _labels(
    session: Session, labels: str, log_opts: LogOptions, observer_opts: ObserverOptions
) -> int:
    """``analyze --labels``: judge the run on every log of a labels table; the exit status."""
    from ..analysis.offline import judge_labels
    from ..series.segments import read_labels

    given = typed(NOT_WITH_LABELS)
    if given:
        flag = "FILE" if given[0] == "log" else flag_of(given[0])
        raise click.UsageError(f"--labels judges the logs it names; drop {flag}")
    configs = observer_opts.configs()
    config = configs.default if not configs.patterns else configs
    judged = judge_labels(read_labels(labels), log_opts.request(), log_opts.signals, config)
    return EXIT_FAILED if _said_judged(session, judged, click.echo) else 0


def _stream(
    session: Session,
    log: str,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    shows_summary: bool,
    fail_above: float | None,
    foxglove: str | None,
    unit: str | None,
) -> AnalysisReport:
    """Analyse a stream as it comes in, served live to Foxglove if asked; its report."""
    from ..analysis.stream import StreamInterrupted, analyze_stream

    session.go_live()  # a stream may never end: say things as they happen
    with contextlib.ExitStack() as stack:
        live = None
        if foxglove is not None:  # before any input: a port in use is an Error at once
            from ..outputs.live import LiveView, parse_address

            host, port = parse_address(foxglove)
            live = stack.enter_context(LiveView(host, port))
            if port == 0:  # any free port: say which
                session.tell(f"vibtool: live view on {live.url}")
        try:
            return analyze_stream(
                log, request, config, plan, sys.stdout.buffer, fail_above=fail_above, live=live,
                unit=unit,
            )  # fmt: skip
        except StreamInterrupted as stop:  # Ctrl-C ends a live stream: its summary still
            if shows_summary:
                click.echo(stop.report.summary.to_text(flag_of), nl=False)
            raise


def _offline(
    session: Session,
    log: str,
    request: SignalRequest,
    log_opts: LogOptions,
    configs: SignalConfigs,
    plan: OutputPlan,
    terminal: bool,
    calm: tuple[str, ...],
    vibrating: tuple[str, ...],
    figure: FigureOptions | None,
) -> tuple[list[AnalysisReport], tuple[str, ...]]:
    """Analyse a whole log, one signal or several read at once; the reports and notes."""
    from ..analysis.offline import analyze_signals

    config = configs.default if not configs.patterns else configs
    several = analyze_signals(
        log, request, log_opts.signals, config, plan, sys.stdout.buffer, calm=calm,
        vibrating=vibrating, figure=figure, flag=flag_of, unit=log_opts.unit,
    )  # fmt: skip
    reports = list(several.reports)
    # a table of --config that named none of the signals: probably misspelt
    configs.unmatched((r.summary.signal for r in reports), warn=True)
    summary_out = plan.get("summary")
    if summary_out is not None and summary_out.path is None and summary_out.format == "table":
        if terminal and sys.stderr.isatty():  # one screen: the table's warnings are said
            doc = several.document
            session.shown([*doc["warnings"], *(w for s in doc["signals"] for w in s["warnings"])])
    return reports, several.notes


def _said_judged(
    session: Session, judged: dict[str, Verification], say: Callable[[str], object]
) -> bool:
    """Say each signal's judgement on its segments (``say``), why it fails (stderr); any failed."""
    from ..tuning.verify import verification_lines

    several = len(judged) > 1
    failed = False
    for name, verification in judged.items():
        for line in verification_lines(verification):
            say(f"{name}: {line}" if several else line)
        problem = verification.problem()
        if problem is not None:
            where = f" of {name}" if several else ""
            session.tell(f"vibtool: the tuning fails on the segments{where}: {problem}")
            failed = True
    return failed


def _status(session: Session, reports: list[AnalysisReport], fail_above: float | None) -> int:
    """Say how the segments went and what crossed ``--fail-above`` on stderr; the exit status."""
    several = len(reports) > 1
    judged = {r.summary.signal: r.verification for r in reports if r.verification is not None}
    if _said_judged(session, judged, session.tell):
        return EXIT_FAILED
    over = sorted(
        (r for r in reports if r.exceeds(fail_above)), key=lambda r: -r.summary.peak_index
    )
    if over and fail_above is not None:
        s = over[0].summary
        of = f" of {s.signal}" if several else ""
        more = f" ({len(over)} of {len(reports)} signals exceed it)" if several else ""
        session.tell(exceeded(f"index{of}", s.peak_index, fail_above, s.peak_index_time_s, more))
        return EXIT_FAILED
    return 0
