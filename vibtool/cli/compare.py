"""``vibtool compare``: the paper's observer beside the two baselines, on a log or in simulation."""

from __future__ import annotations

from typing import Any

import click

from ..simulation.names import PROTOTYPES
from .options import (
    FINITE,
    LOG_TIMES,
    SEED,
    BaselineOptions,
    LogOptions,
    ObserverOptions,
    baseline_options,
    file_option,
    format_option,
    log_options,
    observer_options,
    output_options,
    segment_options,
)
from .session import EXIT_FAILED, Session, as_json, pass_session, stdout_is_terminal

# The closed-loop scenarios, in the order --help has always listed them
# (simulation.names.CLOSED_LOOP_SCENARIOS holds them in another order).
COMPARED_SCENARIOS = ("stiff-hold", "stiff-move", "free-move")
#: What the report can be written as.
REPORT_FORMATS = ("table", "json")


@click.command()
@click.argument("log", metavar="[FILE|-]", required=False)
@log_options(
    "Signal for the time-domain and spectral observers [default: --velocity-column]; repeat "
    "for several, or a pattern (as analyze): a case per signal, the log read once.",
    repeat_signal=True,
    unit=True,
)
@segment_options(
    f"A segment without vibration ({LOG_TIMES}); repeatable.",
    f"A segment with vibration ({LOG_TIMES}); repeatable.",
    "Instead of a LOG and its segments: the cases of several logs",
)
@click.option(
    "--check",
    is_flag=True,
    help="Judge the time-domain observer on the segments: exit 0 pass, 1 fail (a false "
    "alarm on a calm segment, or a vibrating one not detected).",
)
@click.option(
    "--scenario",
    "scenarios",
    multiple=True,
    type=click.Choice(COMPARED_SCENARIOS),
    help="Instead of a log: a simulated run without the controller, labelled from "
    "its true velocity; repeatable.",
)
@click.option(
    "--plant",
    default="slider",
    type=click.Choice(PROTOTYPES),
    help="--scenario: the simulated plant.",
)
@click.option("--seed", type=SEED, default=0, help="--scenario: noise seed.")
@click.option("--duration", type=FINITE, help="--scenario: seconds per run [10; stiff-move 6].")
@observer_options
@baseline_options
@format_option(REPORT_FORMATS, "Report format [default: table on a terminal, else json].")
@file_option("--output", "-o", help="Write the report here.")
@output_options
@pass_session
def compare(
    session: Session,
    log: str | None,
    log_opts: LogOptions,
    calm: tuple[str, ...],
    vibrating: tuple[str, ...],
    labels: str | None,
    check: bool,
    scenarios: tuple[str, ...],
    plant: str,
    seed: int,
    duration: float | None,
    observer_opts: ObserverOptions,
    baseline_opts: BaselineOptions,
    fmt: str | None,
    output: str | None,
    force: bool,
) -> int:
    """Compare the paper's observer with the two baselines on the same data.

    For each observer: whether and when it detects the vibration on the
    --vibrating segments (time: eta < 1; passivity: energy E < 0, when its
    controller would add damping; spectral: index above --spectral-threshold),
    the share of vibrating time with the alarm on, false alarms on the --calm
    segments (share of calm time, and how often the alarm came on); what each
    costs per sample is in docs/baselines.md. Passivity needs --force-column and --velocity-column; when
    they are two topics of a message log, they are interpolated onto the
    times of the watched signal where all have data (a note says so). With
    --scenario the closed-loop simulation makes the labelled cases (measured
    velocity and force at the handle); units as in 'vibtool simulate'.

    Several --signal (or a pattern: F?, /joint_states.velocity[*]) give a
    case per signal, each as a compare of that signal alone: the same
    segments, the same port for the passivity observer (interpolated onto
    each signal's times when they differ); the log is read once.

    --labels TABLE gives the cases of several logs, each with its segments;
    --check judges as tune and analyze do (detected: eta < 1 for half of it).

    \b
    Examples:
      vibtool compare --scenario stiff-hold --scenario free-move --scenario stiff-move
      vibtool compare --scenario stiff-hold --plant iad --format json
      vibtool compare log.csv --force-column force --velocity-column velocity \\
          --calm 0:4 --vibrating 5:10
      vibtool compare run.bag --signal '/joint_states.velocity[*]' --vibrating 2:5
      vibtool compare --labels held_out.csv --signal Fz --config tuned.toml --check
    """
    from ..baselines.compare import compare_labels, compare_log, compare_scenarios

    floor = baseline_opts.velocity_floor
    spectral = baseline_opts.spectral()
    # as simulate: each plant's paper preset
    config = observer_opts.resolve(plant if scenarios else None)
    if [log is not None, bool(scenarios), labels is not None].count(True) != 1:
        raise click.UsageError(
            "give a LOG with --calm/--vibrating segments, --labels TABLE, or --scenario"
        )
    if labels is not None and (calm or vibrating):
        raise click.UsageError("--labels gives the segments; drop --calm/--vibrating")
    from ..outputs.plan import REPORT, output_for, plan_files

    plan = plan_files(
        [
            output_for(
                "report",
                output,
                REPORT,
                format=fmt,
                stdout_format="table" if stdout_is_terminal() else "json",
                dash=False,
            )
        ],
        overwrite=force,
    )
    if scenarios:
        report = compare_scenarios(
            scenarios,
            plant,
            config,
            spectral,
            seed=seed,
            duration=duration,
            velocity_floor=floor,
        )
    else:
        options: dict[str, Any] = {
            "signals": log_opts.signals,
            "force": baseline_opts.force_column,
            "velocity": baseline_opts.velocity_column,
            "velocity_floor": floor,
            "unit": log_opts.unit,
        }
        if labels is not None:
            from ..series.segments import read_labels

            table = read_labels(labels)
            report = compare_labels(table, log_opts.request(), config, spectral, **options)
        else:
            assert log is not None  # checked above: a log, labels or scenarios
            report = compare_log(
                log, log_opts.request(), config, spectral, calm=calm, vibrating=vibrating,
                **options,
            )  # fmt: skip
    as_table = plan["report"].format == "table"
    session.put(report.to_text() if as_table else as_json(report.to_dict()), plan, "report")
    problems = report.problems() if check else []
    if problems:
        session.tell(f"vibtool: check failed: {'; '.join(problems)}")
        return EXIT_FAILED
    return 0
