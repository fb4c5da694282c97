"""The option groups commands share, each handed to the command as one typed value.

A group decorator adds its click options, whose destinations are the library's
own argument names, and takes their values back out of the command's keyword
arguments: the command receives one object (:class:`LogOptions`,
:class:`ObserverOptions`, :class:`BaselineOptions`) that builds the library's
request or config when the command asks for it. The command chooses that
moment, so which of several bad options is reported first does not depend on
the order of the decorators.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

import click

from ..observer.config import LIMIT_UNITS, PRESETS
from ..series.request import NAN_POLICIES, TIME_SOURCES, TIME_UNITS
from .values import FINITE, SEED, WHOLE, Number

if TYPE_CHECKING:
    from ..baselines.spectral import SpectralConfig
    from ..observer.config import ObserverConfig
    from ..series.request import SignalRequest

__all__ = [
    "FINITE",
    "SEED",
    "WHOLE",
    "BaselineOptions",
    "Number",
    "LogOptions",
    "ObserverOptions",
    "baseline_options",
    "labels_option",
    "log_options",
    "observer_options",
    "option_group",
    "output_options",
    "ros_distro_option",
]

F = TypeVar("F", bound=Callable[..., Any])

# baselines.spectral.WINDOWS lives in a module that loads numpy, and `vibtool --help`
# must start fast: the same list, which a test holds equal.
#: Windows of the spectral observer's FFT.
FFT_TAPERS = ("hann", "rectangular")
#: One option: its destination (the name the library gives the value) and its decorator.
Option = tuple[str, Callable[[Any], Any]]


def option_group(
    into: str, make: Callable[[dict[str, Any]], object], options: Sequence[Option]
) -> Callable[[F], F]:
    """Add ``options`` to a command, which receives ``make(their values)`` as ``into``.

    Parameters
    ----------
    into : str
        The command's parameter that receives the built value.
    make : callable
        Builds that value from the options' values, keyed by destination.
    options : sequence of (str, decorator)
        Each option's destination and its ``click.option`` decorator, in the
        order ``--help`` lists them.

    Returns
    -------
    decorator
        Applies to the command function, below ``@click.command``.
    """

    def decorate(func: F) -> F:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            values = {name: kwargs.pop(name) for name, _ in options}
            return func(*args, **{into: make(values)}, **kwargs)

        decorated: Any = wrapper
        for _, option in reversed(options):
            decorated = option(decorated)
        return decorated

    return decorate


@dataclass(frozen=True)
class LogOptions:
    """How to read the signal from a log, as the options gave it.

    Attributes
    ----------
    fields : mapping
        :class:`~vibtool.series.request.SignalRequest` fields by name.
    signals : tuple of str
        Every ``--signal`` given, names and patterns, where it repeats
        (``log_options(repeat_signal=True)``); empty otherwise or when none was given.
    unit : str or None
        ``--unit``: the signal's unit where its column names none.
    """

    fields: Mapping[str, Any]
    signals: tuple[str, ...] = ()
    unit: str | None = None

    def request(self, **extra: Any) -> SignalRequest:
        """The :class:`~vibtool.series.request.SignalRequest`, with ``extra`` fields added."""
        from ..series.request import SignalRequest

        return SignalRequest(**{**self.fields, **extra})


def log_options(
    signal_help: str,
    *,
    rate: bool = True,
    resample: bool = True,
    ros2_csv: bool = False,
    repeat_signal: bool = False,
    unit: bool = False,
) -> Callable[[F], F]:
    """The options that say how to read a signal from a log, passed as ``log_opts``.

    Parameters
    ----------
    signal_help : str
        Help of ``--signal``, which differs between commands.
    rate, resample, ros2_csv : bool
        Whether the command has ``--rate``, ``--resample`` and ``--ros2-csv``.
    repeat_signal : bool
        ``--signal`` may repeat and take patterns: :attr:`LogOptions.signals`
        holds them all (``fields["signal"]`` is then None).
    unit : bool
        Whether the command has ``--unit`` (:attr:`LogOptions.unit`).

    Returns
    -------
    decorator
        Gives the command ``log_opts: LogOptions``.
    """
    signal = (
        click.option("--signal", "signal", multiple=True, metavar="PATTERN", help=signal_help)
        if repeat_signal
        else click.option("--signal", "signal", help=signal_help)
    )

    def make(values: dict[str, Any]) -> LogOptions:
        given = values.pop("unit", None)
        if not repeat_signal:
            return LogOptions(values, unit=given)
        signals = tuple(values.pop("signal") or ())
        return LogOptions({**values, "signal": None}, signals, given)

    options: list[Option | None] = [
        ("signal", signal),
        ("time", click.option("--time", "time", help="Time column (name or 1-based position).")),
        (
            "time_unit",
            click.option(
                "--time-unit",
                type=click.Choice(TIME_UNITS),
                default="auto",
                show_default=True,
                help="Unit of the time column.",
            ),
        ),
        (
            "rate",
            click.option(
                "--rate", type=FINITE, help="Sample rate (Hz) when there is no time column."
            ),
        )
        if rate
        else None,
        (
            "nan",
            click.option(
                "--nan",
                "nan",
                type=click.Choice(NAN_POLICIES),
                default="error",
                show_default=True,
                help="What to do with NaN or missing values.",
            ),
        ),
        (
            "resample",
            click.option(
                "--resample", is_flag=True, help="Put irregular samples on a uniform grid."
            ),
        )
        if resample
        else None,
        (
            "dedupe",
            click.option(
                "--dedupe",
                is_flag=True,
                help="Drop samples that repeat the previous time and value (logged twice).",
            ),
        ),
        (
            "time_source",
            click.option(
                "--time-source",
                type=click.Choice(TIME_SOURCES),
                default="auto",
                show_default=True,
                help="Bags, MCAP and rostopic CSV: time from header.stamp, or from when "
                "the message was logged (auto: the header where there is one).",
            ),
        ),
        ("ros_distro", ros_distro_option()),
        (
            "ros2_csv",
            click.option(
                "--ros2-csv",
                "ros2_csv",
                metavar="TYPE",
                help="The input is 'ros2 topic echo --csv' of this message type (e.g. "
                "geometry_msgs/msg/WrenchStamped); --signal names a field.",
            ),
        )
        if ros2_csv
        else None,
        ("unit", UNIT_OPTION) if unit else None,
    ]
    return option_group("log_opts", make, [o for o in options if o is not None])


UNIT_OPTION = click.option(
    "--unit",
    metavar="UNIT",
    help="The signal's unit where its column names none (e.g. N): figures and the summary "
    "give it, and the index unit/s.",
)


def labels_option(what: str) -> Callable[[F], F]:
    """``--labels TABLE``: calm and vibrating segments of one or several logs (``what`` they do).

    Returns
    -------
    decorator
        A ``click.option`` with destination ``labels``.
    """
    return click.option(
        "--labels",
        type=click.Path(dir_okay=False),
        metavar="TABLE",
        help=f"{what}: a CSV, Parquet or JSON table with columns log, start_s, end_s, label "
        "(calm or vibrating; log relative to the table's folder; s, the log's times).",
    )


def ros_distro_option() -> Callable[[F], F]:
    """``--ros-distro``: the message types to assume for bags without definitions.

    Returns
    -------
    decorator
        A ``click.option`` with destination ``ros_distro``.
    """
    return click.option(
        "--ros-distro",
        help="Bags without type definitions: the ROS distribution "
        "whose message types to assume [default: humble].",
    )


@dataclass(frozen=True)
class ObserverOptions:
    """The observer's parameters as the options gave them.

    Attributes
    ----------
    config : str or None
        ``--config`` file.
    preset : str or None
        ``--preset`` name.
    overrides : mapping
        :class:`~vibtool.observer.config.ObserverConfig` fields by name; None where unset.
    """

    config: str | None
    preset: str | None
    overrides: Mapping[str, Any]

    def resolve(self, default_preset: str | None = None) -> ObserverConfig:
        """The config to run with (:func:`~vibtool.observer.config.resolve_config`).

        ``default_preset`` applies when neither ``--config`` nor ``--preset`` was given.
        """
        from ..observer.config import resolve_config

        preset = self.preset
        if self.config is None and preset is None:
            preset = default_preset
        return resolve_config(self.config, preset, **self.overrides)


#: The single-value overrides of the observer: (flag, ObserverConfig field, help).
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


def _observer(values: dict[str, Any]) -> ObserverOptions:
    return ObserverOptions(values.pop("config"), values.pop("preset"), values)


def observer_options(func: F) -> F:
    """Add ``--config``, ``--preset`` and :data:`OBSERVER_FLAGS`, passed as ``observer_opts``.

    Parameters
    ----------
    func : callable
        The command function; it takes ``observer_opts: ObserverOptions``.

    Returns
    -------
    callable
        The command function with the options.
    """
    options: list[Option] = [
        (
            "config",
            click.option(
                "--config",
                "config",
                type=click.Path(dir_okay=False),
                default=None,
                help="TOML (or JSON) parameter file, as written by 'vibtool tune'.",
            ),
        ),
        (
            "preset",
            click.option(
                "--preset",
                "preset",
                type=click.Choice(list(PRESETS)),
                default=None,
                help="Paper parameter set: slider (section 7.1, default) or iad (7.2).",
            ),
        ),
    ]
    options += [
        (dest, click.option(flag, dest, type=FINITE, default=None, help=text))
        for flag, dest, text in OBSERVER_FLAGS
    ]
    unit = click.option(
        "--limit-unit",
        "limit_unit",
        type=click.Choice(LIMIT_UNITS),
        default=None,
        help="How --rise-limit/--fall-limit are read: index units per second (default), per "
        "sample, lambda index units per second (scaled), or a fraction per second of the larger "
        "of the index and its target (relative); see docs/rate-limits.md.",
    )
    options.append(("limit_unit", unit))
    return option_group("observer_opts", _observer, options)(func)


@dataclass(frozen=True)
class BaselineOptions:
    """The options of the two baselines the paper's observer is judged against.

    Attributes
    ----------
    force_column, velocity_column : str or None
        Passivity: the port's force (N) and velocity (m/s) columns.
    velocity_floor : float
        Passivity: no damping below this speed (m/s).
    spectral_fields : mapping
        :class:`~vibtool.baselines.spectral.SpectralConfig` fields by name.
    """

    force_column: str | None
    velocity_column: str | None
    velocity_floor: float
    spectral_fields: Mapping[str, Any]

    def spectral(self) -> SpectralConfig:
        """The spectral observer's :class:`~vibtool.baselines.spectral.SpectralConfig`."""
        from ..baselines.spectral import SpectralConfig

        return SpectralConfig(**self.spectral_fields)


#: Options of the spectral baseline: (flag, SpectralConfig field, type, default, help).
SPECTRAL_FLAGS: tuple[tuple[str, str, Any, object, str], ...] = (
    ("--fft-window", "window_samples", WHOLE, 256, "spectral: N, samples in the sliding FFT."),
    ("--cutoff", "cutoff", FINITE, 4.0, "spectral: f_c (Hz), watch the FFT bins at or above it."),
    (
        "--smoothing",
        "smoothing",
        FINITE,
        0.1,
        "spectral: beta in (0, 1], exponential smoothing of the index (1: none).",
    ),
    (
        "--fft-taper",
        "window",
        click.Choice(FFT_TAPERS),
        "hann",
        "spectral: window applied before the FFT.",
    ),
    (
        "--spectral-threshold",
        "threshold",
        FINITE,
        0.01,
        "spectral: alarm above this index (signal units; m/s for a velocity).",
    ),
)


def _baselines(values: dict[str, Any]) -> BaselineOptions:
    return BaselineOptions(
        force_column=values.pop("force_column"),
        velocity_column=values.pop("velocity_column"),
        velocity_floor=values.pop("velocity_floor"),
        spectral_fields=values,
    )


def baseline_options(func: F) -> F:
    """Add the passivity and spectral baselines' options, passed as ``baseline_opts``.

    Parameters
    ----------
    func : callable
        The command function; it takes ``baseline_opts: BaselineOptions``.

    Returns
    -------
    callable
        The command function with the options.
    """
    options: list[Option] = [
        (
            "force_column",
            click.option(
                "--force-column",
                metavar="COL",
                help="passivity: force on the robot at the port (N), same time "
                "column; name or 1-based position.",
            ),
        ),
        (
            "velocity_column",
            click.option(
                "--velocity-column",
                metavar="COL",
                help="passivity: velocity at the port (m/s); name or 1-based position.",
            ),
        ),
    ]
    options += [
        (dest, click.option(flag, dest, type=kind, default=default, show_default=True, help=text))
        for flag, dest, kind, default, text in SPECTRAL_FLAGS
    ]
    options.append(
        (
            "velocity_floor",
            click.option(
                "--velocity-floor",
                "velocity_floor",
                type=FINITE,
                default=1e-6,
                show_default=True,
                help="passivity: alpha = 0 below this speed (m/s), where no damping can dissipate.",
            ),
        )
    )
    return option_group("baseline_opts", _baselines, options)(func)


def output_options(func: F) -> F:
    """Add ``--force`` (overwrite existing output files), passed as ``force: bool``.

    Parameters
    ----------
    func : callable
        The command function.

    Returns
    -------
    callable
        The command function with the option.
    """
    return click.option("--force", is_flag=True, help="Overwrite existing output files.")(func)
