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

# The closed-loop scenarios in --help's order (simulation.names holds another order).
COMPARED_SCENARIOS = ("stiff-hold", "stiff-move", "free-move")
#: What the report can be written as.
REPORT_FORMATS = ("table", "json")


@click.command()
@click.argument("log", metavar="[FILE|-]", required=False)
@log_options(
    "Signal for the time and spectral observers [default: --velocity-column]; repeat for "
    "several, or a pattern (as analyze): a case per signal.",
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
    help="Judge the time-domain observer on the segments: exit 0 pass, 1 fail.",
)
@click.option(
    "--scenario",
    "scenarios",
    multiple=True,
    type=click.Choice(COMPARED_SCENARIOS),
    help="Instead of a log: a simulated run without the controller; repeatable.",
)
@click.option("--plant", default="slider", type=click.Choice(PROTOTYPES), help="--scenario: plant.")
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
    --vibrating segments (time: eta < 1; passivity: energy E < 0; spectral:
    index above --spectral-threshold), false alarms on the --calm segments
    (what each costs per sample is in docs/baselines.md). Passivity needs
    --force-column and --velocity-column. --scenario makes the cases in the
    closed-loop simulation, --labels TABLE from several logs (docs/baselines.md).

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

    shown = "table" if stdout_is_terminal() else "json"
    report_out = output_for("report", output, REPORT, format=fmt, stdout_format=shown, dash=False)
    plan = plan_files([report_out], overwrite=force)
    common: dict[str, Any] = {"velocity_floor": floor}
    options: dict[str, Any] = {
        "signals": log_opts.signals,
        "force": baseline_opts.force_column,
        "velocity": baseline_opts.velocity_column,
        "unit": log_opts.unit,
        **common,
    }
    if scenarios:
        report = compare_scenarios(
            scenarios, plant, config, spectral, seed=seed, duration=duration, **common
        )
    elif labels is not None:
        from ..series.segments import read_labels

        table = read_labels(labels)
        report = compare_labels(table, log_opts.request(), config, spectral, **options)
    else:
        assert log is not None  # checked above: a log, labels or scenarios
        report = compare_log(
            log, log_opts.request(), config, spectral, calm=calm, vibrating=vibrating, **options
        )
    as_table = plan["report"].format == "table"
    session.put(report.to_text() if as_table else as_json(report.to_dict()), plan, "report")
    problems = report.problems() if check else []
    if problems:
        session.tell(f"vibtool: check failed: {'; '.join(problems)}")
        return EXIT_FAILED
    return 0
