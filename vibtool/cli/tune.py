"""``vibtool tune``: observer parameters from a frequency band (Table 1) or from a log."""

from __future__ import annotations

import click

from .flags import flag_of, spelled
from .options import (
    FINITE,
    LOG_TIMES,
    LogOptions,
    file_option,
    format_option,
    log_options,
    output_options,
    segment_options,
    typed,
)
from .session import EXIT_FAILED, Session, pass_session

#: What a tuning can be written as (as vibtool.outputs.plan.TUNING knows them).
TUNING_FORMATS = ("toml", "json")
#: The parameters of ``tune`` that Table 1 uses; every other one needs ``--from``.
TABLE1_PARAMS = frozenset({"f_low", "f_high", "source", "scale", "rate", "fmt", "output", "force"})


@click.command()
@click.option("--fl", "f_low", type=FINITE, help="f_l, lowest frequency (Hz).")
@click.option("--fh", "f_high", type=FINITE, help="f_h, highest frequency (Hz).")
@click.option(
    "--from",
    "source",
    metavar="LOG",
    help="Tune from a log instead of --fl/--fh: any file 'analyze' reads.",
)
@segment_options(
    f"With --from: a segment of normal use ({LOG_TIMES}; repeat for several).",
    "With --from: a segment with vibration (repeat for several).",
    "Instead of --from/--calm/--vibrating: tune from the segments of several logs",
)
@log_options("With --from: the column to tune for.", rate=False, ros2_csv=True, unit=True)
@click.option(
    "--rate",
    type=FINITE,
    help="Sample rate (Hz): windows in samples, and checks; with --from, the rate "
    "of a log without a time column.",
)
@click.option("--scale", type=FINITE, default=20.0, help="lambda.")
@click.option(
    "--recovery",
    type=FINITE,
    default=0.25,
    metavar="SECONDS",
    help="With --from: the index falls from V_sat to V_min this soon after the vibration.",
)
@format_option(TUNING_FORMATS, "Output format [default: by --output suffix, else toml].")
@file_option(
    "--output", "-o", help="Write the tuning here (- for stdout, as without it, from --fl/--fh)."
)
@file_option("--plot", help="With --from: draw the spectra and the index (.png, .pdf or .svg).")
@output_options
@pass_session
def tune(
    session: Session,
    f_low: float | None,
    f_high: float | None,
    source: str | None,
    calm: tuple[str, ...],
    vibrating: tuple[str, ...],
    labels: str | None,
    log_opts: LogOptions,
    rate: float | None,
    scale: float,
    recovery: float,
    fmt: str | None,
    output: str | None,
    plot: str | None,
    force: bool,
) -> int:
    """Turn the frequency band to watch into observer parameters (Table 1).

    T_w = 3/f_l, T_n = 1/(2 f_h), lambda = 20, L_r = T_w lambda,
    L_f = T_w lambda/20, V_min = lambda/2, V_max = V_min + lambda, eta_min = 0.02.
    With --rate it also gives the windows in samples and checks them.

    With --from LOG --calm T0:T1 --vibrating T2:T3 the band comes from the
    log's spectra and the thresholds are fitted to the segments (the report on
    stdout with --output, else stderr); exit 1, writing no tuning, when they
    cannot be separated. Without segments it shows the log's spectrum, a band
    and segments to try. --labels TABLE: several logs (docs/tuning.md).

    \b
    Examples:
      vibtool tune --fl 2 --fh 15
      vibtool tune --fl 2 --fh 15 --rate 500 -o tuning.toml
      vibtool tune --from sample_data/stiff_interaction.csv --signal velocity
      vibtool tune --from sample_data/stiff_interaction.csv --signal velocity \\
          --calm 0:2.5 --vibrating 3:8 -o tuned.toml --plot tuned.png
      vibtool tune --labels labels.csv --signal Fz -o tuning.toml
      vibtool analyze log.csv --signal velocity --config tuning.toml
    """
    if labels is not None and (source is not None or calm or vibrating):
        raise click.UsageError(
            "--labels gives the logs and segments; drop --from/--calm/--vibrating"
        )
    if source is None and labels is None:
        needs_log = typed(n for n in click.get_current_context().params if n not in TABLE1_PARAMS)
        if needs_log:
            raise click.UsageError(f"{flag_of(needs_log[0])} needs --from LOG (or --labels TABLE)")
        if f_low is None or f_high is None:
            raise click.UsageError(
                "give --fl and --fh (Table 1 for a band), or --from LOG (tune from a log)"
            )
        from ..outputs.plan import TUNING, output_for, plan_files
        from ..tuning.table1 import tune_bands

        tuned = output_for("output", output, TUNING, format=fmt, format_argument="fmt")
        tuning = tune_bands(f_low, f_high, scale=scale, rate=rate)  # its errors before the file's
        plan = plan_files([tuned], overwrite=force)
        session.put(
            tuning.to_toml() if tuned.format == "toml" else tuning.to_json(), plan, "output"
        )
        return 0
    if f_low is not None or f_high is not None:
        raise click.UsageError("--from LOG finds the band in the log; drop --fl/--fh")
    import dataclasses

    from ..series.segments import read_labels
    from ..tuning.fromlog import tune_from_labels, tune_from_log
    from ..tuning.result import (
        LogSurvey,
        LogTuning,
        plan_tune_outputs,
        tuning_text,
        write_tune_outputs,
    )

    request = log_opts.request(rate=rate)
    given = labels if source is None else source
    assert given is not None  # checked above: --from or --labels
    segments = bool(calm or vibrating or labels)
    plan = plan_tune_outputs(
        given, output=output, plot=plot, fmt=fmt, overwrite=force, segments=segments
    )
    result: LogTuning | LogSurvey
    if source is None:
        result = tune_from_labels(read_labels(given), request, scale=scale, recovery=recovery)
    else:
        result = tune_from_log(source, request, calm, vibrating, scale=scale, recovery=recovery)
    if log_opts.unit is not None and result.signal_unit is None:
        result = dataclasses.replace(result, signal_unit=log_opts.unit)
    written = write_tune_outputs(result, plan)
    status = 0
    if isinstance(result, LogSurvey):
        click.echo(spelled(result.to_text(request.command(given))), nl=False)
    elif not result.ok:
        click.echo(result.to_text(), nl=False)
        session.tell(f"vibtool: no tuning written: {result.problem}")
        status = EXIT_FAILED
    elif output is None:
        click.echo(tuning_text(result, plan), nl=False)
        session.tell(result.to_text().rstrip("\n"))
    else:
        click.echo(result.to_text(), nl=False)
    for path in written:
        session.tell(f"wrote {path}")
    return status
