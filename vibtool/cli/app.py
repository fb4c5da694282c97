"""The ``vibtool`` command: parse options, call the library, format its results.

No algorithm lives here. Library errors (:class:`~vibtool.errors.VibtoolError`)
and usage errors become one ``Error:`` line on stderr and exit status 2.
"""

from __future__ import annotations

import functools
import os
import sys
import warnings

import click

from .._version import __version__
from ..errors import VibtoolError, VibtoolWarning, spell

EXIT_FAIL_ABOVE = 1
EXIT_ERROR = 2
EXIT_BROKEN_PIPE = 128 + 13  # as if killed by SIGPIPE

OBSERVER_FLAGS = (
    ("--wide-window", "wide_window", "T_w, wide time window (s)."),
    ("--narrow-window", "narrow_window", "T_n, narrow time window (s)."),
    ("--scale", "scale", "lambda, index scaling factor."),
    ("--rise-limit", "rise_limit", "L_r, largest index rise (index units per s)."),
    ("--fall-limit", "fall_limit", "L_f, largest index fall (index units per s)."),
    ("--saturation", "saturation", "V_sat, clip the raw index to this (index units)."),
    ("--v-min", "v_min", "V_min: eta = 1 at or below (index units)."),
    ("--v-max", "v_max", "V_max: eta = eta_min at or above (index units)."),
    ("--eta-min", "eta_min", "eta_min, smallest control ratio (0..1)."),
    (
        "--min-amplitude",
        "min_amplitude",
        "Deadband (signal units): a pair of consecutive extrema closer than this in value adds nothing to the index; 0 (default) is the paper's observer.",
    ),
)


def observer_options(func):
    """Add ``--config``, ``--preset`` and the single-value override flags."""
    for flag, dest, text in reversed(OBSERVER_FLAGS):
        func = click.option(flag, dest, type=float, default=None, help=text)(func)
    func = click.option(
        "--preset",
        "preset_name",
        type=click.Choice(["slider", "iad"]),
        default=None,
        help="Paper parameter set: slider (section 7.1, default) or iad (7.2).",
    )(func)
    func = click.option(
        "--config",
        "config_file",
        type=click.Path(dir_okay=False),
        default=None,
        help="TOML (or JSON) parameter file, as written by 'vibtool tune'.",
    )(func)
    return func


def config_from_options(options: dict):
    """Pop the observer options out of a command's keyword arguments; return the config."""
    from ..observer.config import resolve_config

    overrides = {dest: options.pop(dest) for _, dest, _ in OBSERVER_FLAGS}
    return resolve_config(options.pop("config_file"), options.pop("preset_name"), **overrides)


#: Library names whose flag is not ``--`` + the name with ``-`` for ``_``.
FLAG_EXCEPTIONS: dict[str, str] = {"overwrite": "--force"}


def flag_of(name: str) -> str:
    """The command-line flag that sets the library argument or field ``name``."""
    return FLAG_EXCEPTIONS.get(name, "--" + name.replace("_", "-"))


def _stdout_is_terminal() -> bool:
    return sys.stdout.isatty()


# Warnings and notes wait until the command has succeeded, so that bad input gives
# exactly one line on stderr (the Error: line); --stream says them as they come.
_HELD: list[str] = []
_LIVE_WARNINGS = [False]


def _tell(text: str) -> None:
    if _LIVE_WARNINGS[0]:
        click.echo(text, err=True)
    else:
        _HELD.append(text)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    if issubclass(category, VibtoolWarning):
        _tell(
            f"Warning: {spell(str(message.args[0]) if isinstance(message, Warning) else str(message), flag_of)}"
        )
    else:
        _tell(warnings.formatwarning(message, category, filename, lineno, line).rstrip())


def _say_held() -> None:
    for text in _HELD:
        click.echo(text, err=True)
    _HELD.clear()


# click 8.2 names it NoArgsIsHelpError; older releases have no such exception
_NO_ARGS_IS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())


class _ReaderGone(Exception):
    """The reader of our stdout went away (``| head``): not an error of ours."""


class VibtoolGroup(click.Group):
    """A group whose usage errors are one ``Error:`` line, like library errors."""

    def invoke(self, ctx):  # noqa: D102
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            # click would turn EPIPE into exit status 1, which --fail-above uses
            raise _ReaderGone() from None

    def main(self, *args, **kwargs):  # noqa: D102
        kwargs["standalone_mode"] = False
        warnings.showwarning = _show_warning
        try:
            rv = super().main(*args, **kwargs)
        except _NO_ARGS_IS_HELP as exc:
            click.echo(exc.ctx.get_help() if exc.ctx else str(exc))
            sys.exit(0)
        except click.UsageError as exc:
            hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx else ""
            _fail(f"{exc.format_message()}{hint}")
        except click.exceptions.Abort:
            sys.exit(130)
        except click.ClickException as exc:
            _fail(exc.format_message())
        except VibtoolError as exc:
            _fail(exc.spelled(flag_of))
        except _ReaderGone:
            # point stdout at /dev/null so the interpreter's final flush does not fail
            # too, and exit as a process killed by SIGPIPE would (not 1: --fail-above)
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            sys.exit(EXIT_BROKEN_PIPE)
        except KeyboardInterrupt:
            sys.exit(130)
        _say_held()
        sys.exit(rv if isinstance(rv, int) else 0)


def _fail(message: str) -> None:
    message = " ".join(str(message).split())  # one line, whatever the library said
    click.echo(f"Error: {message}", err=True)
    sys.exit(EXIT_ERROR)


@click.group(cls=VibtoolGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="vibtool")
def cli() -> None:
    """Find and suppress vibrations in physical human-robot interaction.

    The time-domain vibration observer and controller of Lecours, Otis, Belzile
    and Gosselin (Mechatronics, 2016). Units are SI: seconds, hertz, index units.

    \b
    Examples:
      vibtool analyze sample_data/stiff_interaction.csv --signal velocity
      vibtool topics run.bag
      vibtool tune --fl 2 --fh 15 --rate 500 --output tuning.toml
      vibtool simulate --plant slider --scenario stiff-hold --config tuning.toml --check
      vibtool compare --scenario stiff-hold --scenario free-move
    """


def output_options(func):
    """Options shared by commands that write files: ``--force``."""
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)


def log_options(
    signal_help: str, *, rate: bool = True, resample: bool = True, ros2_csv: bool = False
):
    """Add the options that say how to read a signal from a log (see :class:`SignalRequest`)."""
    options = [
        click.option("--signal", help=signal_help),
        click.option("--time", "time_column", help="Time column (name or 1-based position)."),
        click.option(
            "--time-unit",
            type=click.Choice(["auto", "s", "ms", "us", "ns", "datetime"]),
            default="auto",
            show_default=True,
            help="Unit of the time column.",
        ),
        click.option("--rate", type=float, help="Sample rate (Hz) when there is no time column.")
        if rate
        else None,
        click.option(
            "--nan",
            "nan_policy",
            type=click.Choice(["error", "drop", "interpolate"]),
            default="error",
            show_default=True,
            help="What to do with NaN or missing values.",
        ),
        click.option("--resample", is_flag=True, help="Put irregular samples on a uniform grid.")
        if resample
        else None,
        click.option(
            "--dedupe",
            is_flag=True,
            help="Drop samples that repeat the previous time and value (logged twice).",
        ),
        click.option(
            "--time-source",
            type=click.Choice(["auto", "header", "log"]),
            default="auto",
            show_default=True,
            help="Bags, MCAP and rostopic CSV: time from header.stamp, or from when "
            "the message was logged (auto: the header where there is one).",
        ),
        click.option(
            "--ros-distro",
            help="Bags without type definitions: the ROS distribution "
            "whose message types to assume [default: humble].",
        ),
        click.option(
            "--ros2-csv",
            "ros2_csv",
            metavar="TYPE",
            help="The input is 'ros2 topic echo --csv' of this message type (e.g. "
            "geometry_msgs/msg/WrenchStamped); --signal names a field.",
        )
        if ros2_csv
        else None,
    ]

    def decorate(func):
        for option in reversed([o for o in options if o is not None]):
            func = option(func)
        return func

    return decorate


#: SignalRequest fields by the keyword argument of the option that sets them.
_REQUEST_FIELDS = {
    "signal": "signal",
    "time_column": "time",
    "time_unit": "time_unit",
    "rate": "rate",
    "nan_policy": "nan",
    "resample": "resample",
    "dedupe": "dedupe",
    "time_source": "time_source",
    "ros_distro": "ros_distro",
    "ros2_csv": "ros2_csv",
}


def request_from_options(options: dict, **extra):
    """Pop the :func:`log_options` out of a command's keyword arguments; return the request."""
    from ..series.timeseries import SignalRequest

    given = {field: options.pop(key) for key, field in _REQUEST_FIELDS.items() if key in options}
    return SignalRequest(**given, **extra)


#: Options of the baselines, shared by ``analyze`` and ``compare``: (flag, dest, type, default, help).
BASELINE_FLAGS = (
    ("--fft-window", "fft_window", int, 256, "spectral: N, samples in the sliding FFT."),
    ("--cutoff", "cutoff", float, 4.0, "spectral: f_c (Hz), watch the FFT bins at or above it."),
    (
        "--smoothing",
        "smoothing",
        float,
        0.1,
        "spectral: beta in (0, 1], exponential smoothing of the index (1: none).",
    ),
    (
        "--fft-taper",
        "fft_taper",
        click.Choice(["hann", "rectangular"]),
        "hann",
        "spectral: window applied before the FFT.",
    ),
    (
        "--spectral-threshold",
        "spectral_threshold",
        float,
        0.01,
        "spectral: alarm above this index (signal units; m/s for a velocity).",
    ),
    (
        "--velocity-floor",
        "velocity_floor",
        float,
        1e-6,
        "passivity: alpha = 0 below this speed (m/s), where no damping can dissipate.",
    ),
)


def baseline_options(func):
    """Add ``--force-column``, ``--velocity-column`` and :data:`BASELINE_FLAGS`."""
    for flag, dest, kind, default, text in reversed(BASELINE_FLAGS):
        func = click.option(flag, dest, type=kind, default=default, show_default=True, help=text)(
            func
        )
    func = click.option(
        "--velocity-column",
        metavar="COL",
        help="passivity: velocity at the port (m/s); name or 1-based position.",
    )(func)
    return click.option(
        "--force-column",
        metavar="COL",
        help="passivity: force on the robot at the port (N), same time "
        "column; name or 1-based position.",
    )(func)


def spectral_from_options(options: dict):
    """Pop the spectral options out of a command's keyword arguments; return the config."""
    from ..baselines.spectral import SpectralConfig

    return SpectralConfig(
        window_samples=options.pop("fft_window"),
        cutoff=options.pop("cutoff"),
        smoothing=options.pop("smoothing"),
        window=options.pop("fft_taper"),
        threshold=options.pop("spectral_threshold"),
    )


@cli.command(context_settings={"max_content_width": 100})
@click.argument("log", metavar="FILE|-")
@log_options("Column to analyse (name or 1-based position; /topic.field in a bag).", ros2_csv=True)
@observer_options
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["csv", "json", "parquet", "table"]),
    help="Output format [default: table on a terminal, else csv].",
)
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False),
    help="Write the timeline here (format by suffix; - is stdout).",
)
@click.option("--extrema", type=click.Path(dir_okay=False), help="Write extrema (time,value,kind).")
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    help="Draw signal, index and eta (.png, .pdf or .svg).",
)
@click.option(
    "--stream",
    is_flag=True,
    help="Rows out as input comes in, constant memory (CSV input). Without "
    "--rate the first 256 samples are held back to measure T_s.",
)
@click.option("--fail-above", type=float, help="Exit 1 if the index ever exceeds this value.")
@click.option(
    "--observer",
    type=click.Choice(["time", "passivity", "spectral"]),
    default="time",
    show_default=True,
    help="time: the paper's observer; passivity: Hannaford & Ryu's PO/PC on "
    "--force-column and --velocity-column; spectral: sliding-FFT observer.",
)
@baseline_options
@output_options
def analyze(log: str, **options) -> int:
    """Compute the vibration index and control ratio of a log.

    FILE is CSV, Parquet, MCAP, a ROS 1 bag or a ROS 2 bag (its folder or
    its .db3/.mcap file); - reads CSV from stdin. In a bag or MCAP, --signal is
    /topic.field.path, e.g. /wrench.wrench.force.x, /joint_states.velocity[2]
    or /joint_states.velocity[elbow_joint]. Output is one row per
    sample with columns time,value,index_raw,index,eta (s, signal units,
    index units, -): CSV when stdout is not a terminal, a summary when it is.

    The baselines the paper is judged against: --observer passivity writes
    time,force,velocity,power,energy,alpha (s, N, m/s, W, J, N s/m), with
    power f v into the robot positive, energy E = T_s sum(f v) and the
    passivity controller's damping alpha = -E/(T_s v^2) while E < 0.
    --observer spectral writes time,value,index_raw,frequency,index (s, signal
    units, signal units, Hz, signal units): the largest single-sided amplitude
    2|X_k|/sum(w) of the last --fft-window samples at or above --cutoff, and
    its exponential smoothing. Neither supports --stream, --extrema or --plot.

    \b
    Examples:
      vibtool analyze sample_data/stiff_interaction.csv --signal velocity
      vibtool analyze log.parquet --signal force --preset iad -o timeline.csv
      vibtool analyze log.csv --signal velocity --plot fig.png --fail-above 34
      tail -f log.csv | vibtool analyze - --signal velocity --stream
      vibtool analyze run.bag --signal /wrench.wrench.force.x
      ros2 topic echo --csv /wrench | vibtool analyze - --stream \\
          --ros2-csv geometry_msgs/msg/WrenchStamped --signal wrench.force.x
      vibtool analyze log.csv --observer passivity --force-column force \\
          --velocity-column velocity
      vibtool analyze log.csv --observer spectral --signal velocity --cutoff 4
    """
    from ..analysis.run import analyze_log, analyze_stream, check_baseline_plan, plan_outputs

    observer = options.pop("observer")
    force_column, velocity_column = options.pop("force_column"), options.pop("velocity_column")
    velocity_floor = options.pop("velocity_floor")
    spectral = spectral_from_options(options)
    config = config_from_options(options)
    request = request_from_options(options)
    terminal = _stdout_is_terminal()
    plan = plan_outputs(
        log,
        fmt=options["fmt"],
        output=options["output"],
        extrema=options["extrema"],
        plot=options["plot"],
        overwrite=options["force"],
        stream=options["stream"],
        terminal=terminal,
    )
    check_baseline_plan(
        observer,
        plan,
        stream=options["stream"],
        fail_above=options["fail_above"],
        port_columns=bool(force_column or velocity_column),
    )
    if observer != "time":
        from ..analysis.run import analyze_passivity, analyze_spectral

        if observer == "passivity":
            baseline = analyze_passivity(
                log,
                request,
                force_column,
                velocity_column,
                plan,
                sys.stdout.buffer,
                velocity_floor=velocity_floor,
            )
        else:
            baseline = analyze_spectral(log, request, spectral, plan, sys.stdout.buffer)
        for note in baseline.notes:
            _tell(f"Note: {spell(note, flag_of)}")
        if plan.timeline_format == "table" or (plan.timeline is not None and terminal):
            click.echo(baseline.text, nl=False)
        if baseline.exceeds(options["fail_above"]):
            _tell(
                f"vibtool: spectral index {baseline.peak!r} exceeds --fail-above "
                f"{options['fail_above']!r}"
            )
            return EXIT_FAIL_ABOVE
        return 0
    if options["stream"]:
        _LIVE_WARNINGS[0] = True  # a stream may never end: say things as they happen
        report = analyze_stream(log, request, config, plan, sys.stdout.buffer)
    else:
        report = analyze_log(log, request, config, plan, sys.stdout.buffer)
    for note in report.notes:
        _tell(f"Note: {spell(note, flag_of)}")
    if plan.timeline_format == "table" or (plan.timeline is not None and terminal):
        click.echo(report.summary.to_text(), nl=False)
    if report.exceeds(options["fail_above"]):
        s = report.summary
        _tell(
            f"vibtool: index {s.peak_index!r} at t = {s.peak_index_time_s!r} s exceeds "
            f"--fail-above {options['fail_above']!r}"
        )
        return EXIT_FAIL_ABOVE
    return 0


@cli.command(context_settings={"max_content_width": 100})
@click.option("--fl", "f_low", type=float, help="f_l, lowest frequency (Hz).")
@click.option("--fh", "f_high", type=float, help="f_h, highest frequency (Hz).")
@click.option(
    "--from",
    "source",
    metavar="LOG",
    help="Tune from a log instead of --fl/--fh: any file 'analyze' reads.",
)
@click.option(
    "--calm",
    multiple=True,
    metavar="T0:T1",
    help="With --from: a segment of normal use, seconds from the start of the log "
    "(repeat for several).",
)
@click.option(
    "--vibrating",
    multiple=True,
    metavar="T2:T3",
    help="With --from: a segment with vibration (repeat for several).",
)
@log_options(
    "With --from: column to tune for (name or 1-based position).", rate=False, resample=False
)
@click.option(
    "--rate",
    type=float,
    help="Sample rate (Hz): windows in samples, and checks; with --from, the rate "
    "of a log without a time column.",
)
@click.option("--scale", type=float, default=20.0, show_default=True, help="lambda.")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["toml", "json"]),
    help="Output format [default: by --output suffix, else toml].",
)
@click.option("--output", "-o", type=click.Path(dir_okay=False), help="Write the tuning here.")
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    help="With --from: draw the spectra with the bands and the index distributions "
    "with V_min/V_max (.png, .pdf or .svg).",
)
@output_options
def tune(f_low, f_high, source, scale, rate, fmt, output, force, **log) -> int:
    """Turn the frequency band to watch into observer parameters (Table 1).

    T_w = 3/f_l, T_n = 1/(2 f_h), lambda = 20, L_r = T_w lambda,
    L_f = T_w lambda/20, V_min = lambda/2, V_max = V_min + lambda, eta_min = 0.02.
    With --rate it also gives the windows in samples and checks them.

    With --from LOG --calm T0:T1 --vibrating T2:T3 the band comes from the
    log: Welch spectra of the segments give f_l, f_h (where the vibrating
    spectrum rises 10 dB above the calm one), Table 1 is applied, then T_n (or
    an amplitude deadband), V_min, V_max and the rate limits are fitted so the
    calm segments' index stays under V_min and the vibrating ones' goes over
    V_max. The report (margins, detection delay, what changed and why) goes to
    stdout with --output, else to stderr. Exit 1, writing nothing, when the
    segments cannot be separated. Without segments it shows the log's spectrum
    peaks, noise floor, a band and segments to try.

    \b
    Examples:
      vibtool tune --fl 2 --fh 15
      vibtool tune --fl 2 --fh 15 --rate 500 -o tuning.toml
      vibtool tune --from sample_data/stiff_interaction.csv --signal velocity
      vibtool tune --from sample_data/stiff_interaction.csv --signal velocity \\
          --calm 0:2.5 --vibrating 3:8 -o tuned.toml --plot tuned.png
      vibtool analyze log.csv --signal velocity --config tuning.toml
    """
    from click.core import ParameterSource

    from ..tuning.table1 import tune_bands, tuning_format

    ctx = click.get_current_context()
    if source is not None:
        if f_low is not None or f_high is not None:
            raise click.UsageError("--from LOG finds the band in the log; drop --fl/--fh")
        from ..tuning.fromlog import LogSurvey, plan_tune_outputs, tune_from_log, write_tune_outputs
        from ..tuning.fromlog import tuning_text as tuned_text

        request = request_from_options(log, rate=rate)
        plan = plan_tune_outputs(
            source,
            output=output,
            plot=log["plot"],
            fmt=fmt,
            overwrite=force,
            segments=bool(log["calm"] or log["vibrating"]),
        )
        result = tune_from_log(source, request, log["calm"], log["vibrating"], scale=scale)
        written = write_tune_outputs(result, plan)
        if isinstance(result, LogSurvey):
            click.echo(result.to_text(source), nl=False)
        elif not result.ok:
            click.echo(result.to_text(), nl=False)
            _tell(f"vibtool: no tuning written: {result.problem}")
            return 1
        elif output is None:
            click.echo(tuned_text(result, plan.fmt), nl=False)
            _tell(result.to_text().rstrip("\n"))
        else:
            click.echo(result.to_text(), nl=False)
        for path in written:
            _tell(f"wrote {path}")
        return 0
    flags = {p.name: p.opts[0] for p in ctx.command.params}
    given = [k for k in log if ctx.get_parameter_source(k) is ParameterSource.COMMANDLINE]
    if given:
        raise click.UsageError(f"{flags[given[0]]} needs --from LOG")
    if f_low is None or f_high is None:
        raise click.UsageError(
            "give --fl and --fh (Table 1 for a band), or --from LOG (tune from a log)"
        )
    fmt = tuning_format(output, fmt)
    tuning = tune_bands(f_low, f_high, scale=scale, rate=rate)
    text = tuning.to_toml() if fmt == "toml" else tuning.to_json()
    if output is None:
        click.echo(text, nl=False)
        return 0
    from ..outputs.files import atomic_output

    with atomic_output(output, overwrite=force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    _tell(f"wrote {output}")
    return 0


@cli.command(context_settings={"max_content_width": 100})
@click.argument("log", metavar="[FILE|-]", required=False)
@log_options("Column for the time-domain and spectral observers [default: --velocity-column].")
@click.option(
    "--calm",
    multiple=True,
    metavar="T0:T1",
    help="A segment without vibration (s from the start of the log); repeatable.",
)
@click.option(
    "--vibrating",
    multiple=True,
    metavar="T2:T3",
    help="A segment with vibration (s from the start of the log); repeatable.",
)
@click.option(
    "--scenario",
    multiple=True,
    type=click.Choice(["stiff-hold", "stiff-move", "free-move"]),
    help="Instead of a log: a simulated run without the controller, labelled from "
    "its true velocity; repeatable.",
)
@click.option(
    "--plant",
    default="slider",
    show_default=True,
    type=click.Choice(["slider", "iad"]),
    help="--scenario: the simulated plant.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="--scenario: noise seed.")
@click.option("--duration", type=float, help="--scenario: seconds per run [10; stiff-move 6].")
@observer_options
@baseline_options
@click.option(
    "--repeats",
    type=click.IntRange(1),
    default=3,
    show_default=True,
    help="Timings are the best of this many runs.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "json"]),
    help="Report format [default: table on a terminal, else json].",
)
@click.option("--output", "-o", type=click.Path(dir_okay=False), help="Write the report here.")
@output_options
def compare(log: str | None, **options) -> int:
    """Compare the paper's observer with the two baselines on the same data.

    For each observer: whether and when it detects the vibration on the
    --vibrating segments (time: eta < 1; passivity: energy E < 0, when its
    controller would add damping; spectral: index above --spectral-threshold),
    the share of vibrating time with the alarm on, false alarms on the --calm
    segments (share of calm time, and how often the alarm came on), and the
    cost per sample measured in this run: offline (whole arrays, ns) and
    streaming (one sample per call, us), with ratios to the time-domain
    observer. Passivity needs --force-column and --velocity-column. With
    --scenario the closed-loop simulation makes the labelled cases (measured
    velocity and force at the handle); units as in 'vibtool simulate'.

    \b
    Examples:
      vibtool compare --scenario stiff-hold --scenario free-move --scenario stiff-move
      vibtool compare --scenario stiff-hold --plant iad --format json
      vibtool compare log.csv --force-column force --velocity-column velocity \\
          --calm 0:4 --vibrating 5:10
    """
    from ..baselines.compare import compare_log, compare_scenarios, parse_segment

    scenarios = options.pop("scenario")
    if options["config_file"] is None and options["preset_name"] is None and scenarios:
        options["preset_name"] = options["plant"]  # as simulate: each plant's paper preset
    timing = {"repeats": options.pop("repeats"), "velocity_floor": options.pop("velocity_floor")}
    spectral = spectral_from_options(options)
    config = config_from_options(options)
    if (log is None) == (not scenarios):
        raise click.UsageError("give a LOG with --calm/--vibrating segments, or --scenario")
    if options["output"] is not None:
        from ..outputs.files import check_output_path

        check_output_path(options["output"], overwrite=options["force"])
    if scenarios:
        report = compare_scenarios(
            scenarios,
            options["plant"],
            config,
            spectral,
            seed=options["seed"],
            duration=options["duration"],
            **timing,
        )
    else:
        request = request_from_options(options)
        report = compare_log(
            log,
            request,
            config,
            spectral,
            force=options["force_column"],
            velocity=options["velocity_column"],
            calm=tuple(parse_segment(x, "--calm") for x in options["calm"]),
            vibrating=tuple(parse_segment(x, "--vibrating") for x in options["vibrating"]),
            **timing,
        )
    fmt = options["fmt"] or ("table" if _stdout_is_terminal() else "json")
    if fmt == "table":
        text = report.to_text()
    else:
        import json

        text = json.dumps(report.to_dict(), indent=2, allow_nan=False) + "\n"
    if options["output"] is None:
        click.echo(text, nl=False)
        return 0
    from ..outputs.files import atomic_output

    with atomic_output(options["output"], overwrite=options["force"]) as tmp:
        tmp.write_text(text, encoding="utf-8")
    _tell(f"wrote {options['output']}")
    return 0


@cli.command(context_settings={"max_content_width": 100})
@click.argument("log", metavar="FILE")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["text", "json"]),
    help="Output format [default: text on a terminal, else json].",
)
@click.option(
    "--ros-distro",
    help="Bags without type definitions: the ROS distribution "
    "whose message types to assume [default: humble].",
)
def topics(log: str, fmt: str | None, ros_distro: str | None) -> int:
    """List what a log holds, to choose --signal.

    For bags and MCAP: each topic with its type, message count, time span,
    mean rate (Hz) and jitter, and its numeric field paths (arrays with their
    lengths). For CSV and Parquet: columns, types, rows and rate.

    \b
    Examples:
      vibtool topics run.bag
      vibtool topics rosbag2_folder/ --format json | jq '.topics[].name'
      vibtool topics log.csv
    """
    from ..readers.inventory import format_inventory, inventory

    inv = inventory(log, ros_distro=ros_distro)
    fmt = fmt or ("text" if _stdout_is_terminal() else "json")
    if fmt == "json":
        import json

        click.echo(json.dumps(inv.to_dict(), indent=2, allow_nan=False))
    else:
        click.echo(format_inventory(inv), nl=False)
    return 0


@cli.command(context_settings={"max_content_width": 100})
@click.option(
    "--plant",
    default="slider",
    show_default=True,
    type=click.Choice(["slider", "iad", "section5"]),
    help="slider (section 7.1), iad (7.2) or section5 (Fig. 7, scenario profile).",
)
@click.option(
    "--axis",
    default="y",
    show_default=True,
    type=click.Choice(["x", "y"]),
    help="IAD axis: moving inertia 500 kg (x) or 325 kg (y), Table 2.",
)
@click.option(
    "--scenario",
    type=click.Choice(["free-move", "stiff-hold", "stiff-move", "profile"]),
    help="What the person does [default: stiff-hold; profile for section5].",
)
@click.option(
    "--strategy",
    default="gain",
    show_default=True,
    type=click.Choice(["gain", "admittance", "damping"]),
    help="What eta adapts: gains (eq. 14), admittance m and c (5.1.1), or added damping (5.2).",
)
@click.option(
    "--no-control", is_flag=True, help="Only the run without the controller (eta held at 1)."
)
@click.option(
    "--check",
    is_flag=True,
    help="Judge the tuning on stiff-hold and free-move: exit 0 pass, 1 fail.",
)
@click.option(
    "--duration", type=float, help="Seconds per run [default: 10; stiff-move 6; profile 40]."
)
@click.option(
    "--seed", type=int, default=0, show_default=True, help="Seed of sensor noise and tremor."
)
@click.option(
    "--admittance-ratio",
    type=float,
    default=10.0,
    show_default=True,
    help="admittance strategy: m and c at eta = 0 over their values at eta = 1.",
)
@click.option(
    "--virtual-mass",
    "mass",
    type=float,
    help="m, admittance mass (kg) [slider 2, iad 9, section5 18].",
)
@click.option(
    "--virtual-damping",
    "damping",
    type=float,
    help="c, admittance damping (N s/m) [slider 60, iad 30, section5 18].",
)
@click.option(
    "--gain", type=float, help="K*, proportional gain (command per m/s) [slider 0.01, iad 0.06]."
)
@click.option(
    "--actuator-gain", type=float, help="G_a, N per unit of command [slider 4e5, iad 1e5]."
)
@click.option("--actuator-delay", type=float, help="s, whole 2 ms steps [slider 0.006, iad 0.004].")
@click.option(
    "--force-limit",
    type=float,
    help="Largest actuator force (N), inf for none [slider 400, iad 1000].",
)
@click.option(
    "--inertia",
    type=float,
    help="M_r, moving inertia (kg) [slider 40, iad 325/500, section5 503.45].",
)
@click.option(
    "--viscous-friction", type=float, help="N s/m [slider 100, iad 2000; section5: C_r 409.09]."
)
@click.option("--coulomb-friction", type=float, help="N [slider 10, iad 20].")
@click.option(
    "--friction-compensation", type=float, help="Fraction of the friction fed forward [1]."
)
@click.option("--force-noise", type=float, help="Force sensor noise, N RMS [slider 0.02, iad 0.1].")
@click.option("--velocity-noise", type=float, help="Velocity noise, m/s RMS [1e-4].")
@click.option("--force-delay", type=float, help="Force sensor delay, s [0.004 slider, 0.002 iad].")
@click.option("--velocity-delay", type=float, help="Velocity delay, s [0.002 slider, 0.004 iad].")
@click.option(
    "--added-damping",
    type=float,
    help="D of the damping strategy, N s/m [slider 4000, iad 6000, section5 40000].",
)
@click.option("--hand-mass", type=float, help="Hand mass, kg [0.8].")
@click.option("--arm-stiffness", type=float, help="Arm stiffness, N/m [free-move 300, stiff 5000].")
@click.option(
    "--arm-damping",
    type=float,
    help="Arm damping, N s/m [free-move 15; stiff: slider 150, iad 100].",
)
@click.option("--tremor", type=float, help="Tremor force, N RMS [free-move 0.1, stiff 0.5].")
@observer_options
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["json", "table"]),
    help="Summary format [default: table on a terminal, else json].",
)
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False),
    help="Timeline of the run with the controller (.csv or .parquet).",
)
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    help="Figure without and with the controller (.png, .pdf or .svg).",
)
@output_options
def simulate(**options) -> int:
    """Simulate a plant held by a person, with and without the vibration controller.

    The observer is in the loop on the measured velocity, every 2 ms. The
    summary puts the run with the controller beside the same run (same noise)
    with eta held at 1: vibration RMS above 1 Hz and peak-to-peak in the last
    second (m/s), onset to suppression (s), lowest eta, time with eta < 1 (s),
    tracking RMS (m/s) and the human's work (J). The timeline (--output, of the
    run with the controller, or without it with --no-control) has one row per
    2 ms step: time (s), force, measured_force (N), desired_velocity, velocity,
    measured_velocity (m/s), position (m), actuator_force (N), index_raw, index
    (index units) and eta (-). Plant and arm flags override the defaults shown
    in brackets; docs/simulate.md says where each comes from.

    \b
    Examples:
      vibtool simulate --plant slider --scenario stiff-hold --plot stiff.png
      vibtool simulate --plant iad --check
      vibtool simulate --plant slider --check --v-min 1000 --v-max 2000
      vibtool simulate --scenario free-move --format json -o free.csv
      vibtool simulate --plant section5 --strategy admittance --v-min 15 --v-max 25 \\
          --eta-min 0 --plot fig9.png
    """
    from ..simulation.run import SimulationRequest, check_outputs, write_outputs
    from ..simulation.run import simulate as run_simulation

    if options["config_file"] is None and options["preset_name"] is None:
        options["preset_name"] = "iad" if options["plant"] == "iad" else "slider"
    config = config_from_options(options)
    check_outputs(options["output"], options["plot"], options["force"])
    plant_keys = (
        "mass",
        "damping",
        "gain",
        "actuator_gain",
        "actuator_delay",
        "force_limit",
        "inertia",
        "viscous_friction",
        "coulomb_friction",
        "friction_compensation",
        "force_noise",
        "velocity_noise",
        "force_delay",
        "velocity_delay",
        "added_damping",
    )
    arm_keys = {
        "hand_mass": "mass",
        "arm_stiffness": "stiffness",
        "arm_damping": "damping",
        "tremor": "tremor",
    }
    request = SimulationRequest(
        plant=options["plant"],
        scenario=options["scenario"],
        strategy=options["strategy"],
        config=config,
        axis=options["axis"],
        duration=options["duration"],
        seed=options["seed"],
        control=not options["no_control"],
        check=options["check"],
        plant_overrides={k: options[k] for k in plant_keys if options[k] is not None},
        arm_overrides={v: options[k] for k, v in arm_keys.items() if options[k] is not None},
        admittance_ratio=options["admittance_ratio"],
    )
    report = run_simulation(request)
    for path in write_outputs(report, options["output"], options["plot"], options["force"]):
        _tell(f"wrote {path}")
    fmt = options["fmt"] or ("table" if _stdout_is_terminal() else "json")
    if fmt == "table":
        click.echo(report.to_text(), nl=False)
    else:
        import json

        click.echo(json.dumps(report.to_dict(), indent=2, allow_nan=False))
    if report.verdict is not None and not report.verdict.passed:
        failed = [c.reason for c in report.verdict.criteria if not c.passed]
        _tell(f"vibtool: check failed: {'; '.join(failed)}")
        return 1
    return 0


@functools.wraps(cli.main)
def main(*args, **kwargs):
    """Entry point of the ``vibtool`` console script."""
    return cli.main(*args, prog_name="vibtool", **kwargs)
