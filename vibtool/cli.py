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

from ._version import __version__
from .errors import VibtoolError, VibtoolWarning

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
)


def observer_options(func):
    """Add ``--config``, ``--preset`` and the single-value override flags."""
    for flag, dest, text in reversed(OBSERVER_FLAGS):
        func = click.option(flag, dest, type=float, default=None, help=text)(func)
    func = click.option(
        "--preset", "preset_name", type=click.Choice(["slider", "iad"]), default=None,
        help="Paper parameter set: slider (section 7.1, default) or iad (7.2).",
    )(func)
    func = click.option(
        "--config", "config_file", type=click.Path(dir_okay=False), default=None,
        help="TOML (or JSON) parameter file, as written by 'vibtool tune'.",
    )(func)
    return func


def config_from_options(options: dict):
    """Pop the observer options out of a command's keyword arguments; return the config."""
    from .config import resolve_config

    overrides = {dest: options.pop(dest) for _, dest, _ in OBSERVER_FLAGS}
    return resolve_config(options.pop("config_file"), options.pop("preset_name"), **overrides)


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
        _tell(f"Warning: {message}")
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
            _fail(str(exc))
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
      vibtool tune --fl 2 --fh 15 --rate 500 --output tuning.toml
    """


def output_options(func):
    """Options shared by commands that write files: ``--force``."""
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)


@cli.command(context_settings={"max_content_width": 100})
@click.argument("log", metavar="FILE|-")
@click.option("--signal", help="Column to analyse (name or 1-based position).")
@click.option("--time", "time_column", help="Time column (name or 1-based position).")
@click.option(
    "--time-unit", type=click.Choice(["auto", "s", "ms", "us", "ns", "datetime"]),
    default="auto", show_default=True, help="Unit of the time column.",
)
@click.option("--rate", type=float, help="Sample rate (Hz) when there is no time column.")
@click.option(
    "--nan", "nan_policy", type=click.Choice(["error", "drop", "interpolate"]),
    default="error", show_default=True, help="What to do with NaN or missing values.",
)
@click.option("--resample", is_flag=True, help="Put irregular samples on a uniform grid.")
@click.option("--dedupe", is_flag=True,
              help="Drop samples that repeat the previous time and value (logged twice).")
@click.option(
    "--time-source", type=click.Choice(["auto", "header", "log"]), default="auto",
    show_default=True,
    help="Bags and MCAP: time from header.stamp, or from when the message was logged "
         "(auto: the header where the message has one).",
)
@click.option("--ros-distro", help="Bags without type definitions: the ROS distribution "
              "whose message types to assume [default: humble].")
@click.option("--ros2-csv", "ros2_csv", metavar="TYPE",
              help="The input is 'ros2 topic echo --csv' of this message type "
                   "(e.g. geometry_msgs/msg/WrenchStamped); --signal names a field.")
@observer_options
@click.option(
    "--format", "fmt", type=click.Choice(["csv", "json", "parquet", "table"]),
    help="Output format [default: table on a terminal, else csv].",
)
@click.option("--output", "-o", type=click.Path(dir_okay=False),
              help="Write the timeline here (format by suffix; - is stdout).")
@click.option("--extrema", type=click.Path(dir_okay=False), help="Write extrema (time,value,kind).")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="Draw signal, index and eta (.png, .pdf or .svg).")
@click.option("--stream", is_flag=True,
              help="Rows out as input comes in, constant memory (CSV input). Without "
                   "--rate the first 256 samples are held back to measure T_s.")
@click.option("--fail-above", type=float, help="Exit 1 if the index ever exceeds this value.")
@output_options
def analyze(log: str, **options) -> int:
    """Compute the vibration index and control ratio of a log.

    FILE is CSV, Parquet, MCAP, a ROS 1 bag or a ROS 2 bag (its folder or
    its .db3/.mcap file); - reads CSV from stdin. In a bag or MCAP, --signal is
    /topic.field.path, e.g. /wrench.wrench.force.x, /joint_states.velocity[2]
    or /joint_states.velocity[elbow_joint]. Output is one row per
    sample with columns time,value,index_raw,index,eta (s, signal units,
    index units, -): CSV when stdout is not a terminal, a summary when it is.

    \b
    Examples:
      vibtool analyze sample_data/stiff_interaction.csv --signal velocity
      vibtool analyze log.parquet --signal force --preset iad -o timeline.csv
      vibtool analyze log.csv --signal velocity --plot fig.png --fail-above 34
      tail -f log.csv | vibtool analyze - --signal velocity --stream
      vibtool analyze run.bag --signal /wrench.wrench.force.x
      ros2 topic echo --csv /wrench | vibtool analyze - --stream \\
          --ros2-csv geometry_msgs/msg/WrenchStamped --signal wrench.force.x
    """
    from .analysis import analyze_log, analyze_stream, plan_outputs
    from .timeseries import SignalRequest

    config = config_from_options(options)
    request = SignalRequest(
        signal=options["signal"], time=options["time_column"], time_unit=options["time_unit"],
        rate=options["rate"], nan=options["nan_policy"], resample=options["resample"],
        dedupe=options["dedupe"], time_source=options["time_source"],
        ros_distro=options["ros_distro"], ros2_csv=options["ros2_csv"],
    )
    terminal = _stdout_is_terminal()
    plan = plan_outputs(
        log, fmt=options["fmt"], output=options["output"], extrema=options["extrema"],
        plot=options["plot"], overwrite=options["force"], stream=options["stream"],
        terminal=terminal,
    )
    if options["stream"]:
        _LIVE_WARNINGS[0] = True  # a stream may never end: say things as they happen
        report = analyze_stream(log, request, config, plan, sys.stdout.buffer)
    else:
        report = analyze_log(log, request, config, plan, sys.stdout.buffer)
    for note in report.notes:
        _tell(f"Note: {note}")
    if plan.timeline_format == "table" or (plan.timeline is not None and terminal):
        click.echo(report.summary.to_text(), nl=False)
    if report.exceeds(options["fail_above"]):
        s = report.summary
        _tell(f"vibtool: index {s.peak_index!r} at t = {s.peak_index_time_s!r} s exceeds "
              f"--fail-above {options['fail_above']!r}")
        return EXIT_FAIL_ABOVE
    return 0


@cli.command()
@click.option("--fl", "f_low", type=float, required=True, help="f_l, lowest frequency (Hz).")
@click.option("--fh", "f_high", type=float, required=True, help="f_h, highest frequency (Hz).")
@click.option("--scale", type=float, default=20.0, show_default=True, help="lambda.")
@click.option("--rate", type=float, help="Sample rate (Hz): windows in samples, and checks.")
@click.option("--format", "fmt", type=click.Choice(["toml", "json"]),
              help="Output format [default: by --output suffix, else toml].")
@click.option("--output", "-o", type=click.Path(dir_okay=False), help="Write the tuning here.")
@output_options
def tune(f_low, f_high, scale, rate, fmt, output, force) -> int:
    """Turn the frequency band to watch into observer parameters (Table 1).

    T_w = 3/f_l, T_n = 1/(2 f_h), lambda = 20, L_r = T_w lambda,
    L_f = T_w lambda/20, V_min = lambda/2, V_max = V_min + lambda, eta_min = 0.02.
    With --rate it also gives the windows in samples and checks them.

    \b
    Examples:
      vibtool tune --fl 2 --fh 15
      vibtool tune --fl 2 --fh 15 --rate 500 -o tuning.toml
      vibtool analyze log.csv --signal velocity --config tuning.toml
    """
    from .tuning import tune_bands, tuning_format

    fmt = tuning_format(output, fmt)
    tuning = tune_bands(f_low, f_high, scale=scale, rate=rate)
    text = tuning.to_toml() if fmt == "toml" else tuning.to_json()
    if output is None:
        click.echo(text, nl=False)
        return 0
    from .fileio import atomic_output

    with atomic_output(output, overwrite=force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    _tell(f"wrote {output}")
    return 0


@cli.command(context_settings={"max_content_width": 100})
@click.argument("log", metavar="FILE")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]),
              help="Output format [default: text on a terminal, else json].")
@click.option("--ros-distro", help="Bags without type definitions: the ROS distribution "
              "whose message types to assume [default: humble].")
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
    from .inventory import format_inventory, inventory

    inv = inventory(log, ros_distro=ros_distro)
    fmt = fmt or ("text" if _stdout_is_terminal() else "json")
    if fmt == "json":
        import json

        click.echo(json.dumps(inv.to_dict(), indent=2, allow_nan=False))
    else:
        click.echo(format_inventory(inv), nl=False)
    return 0


@functools.wraps(cli.main)
def main(*args, **kwargs):
    """Entry point of the ``vibtool`` console script."""
    return cli.main(*args, prog_name="vibtool", **kwargs)
