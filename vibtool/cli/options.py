"""The option groups commands share, each handed to the command as one typed value that
builds the library's request or config when the command asks (destinations are the library's
argument names), so which bad option is reported first does not follow the decorators."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

import click
from click.core import ParameterSource

from ..errors import number, quote
from ..observer.config import LIMIT_UNITS, PRESETS
from ..series.request import NAN_POLICIES, TIME_SOURCES, TIME_UNITS
from .flags import flag_of

if TYPE_CHECKING:
    from ..baselines.spectral import SpectralConfig
    from ..observer.config import ObserverConfig
    from ..outputs.plotting import FigureOptions
    from ..series.request import SignalRequest
    from ..survey.configs import SignalConfigs

F = TypeVar("F", bound=Callable[..., Any])
Decorator = Callable[[Any], Any]


class Number(click.ParamType):
    """A number option (``float`` or ``int``) refusing NaN and the infinities (unless
    ``infinity``: ``--force-limit inf``), optionally bounded (inclusive): click's ``float``
    takes ``nan`` (``FloatRange`` too), so ``--fail-above nan`` could never trip."""

    def __init__(
        self,
        kind: type[float] | type[int] = float,
        low: float | None = None,
        high: float | None = None,
        *,
        infinity: bool = False,
    ) -> None:
        self.kind = kind
        self.low, self.high = low, high
        self.infinity = infinity
        # the metavar click shows in --help, as for its own float and int
        self.name = "float" if kind is float else "integer"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        """The value as ``kind``; a usage error naming the option and the text otherwise."""
        result: float | int
        if isinstance(value, int | float) and not isinstance(value, bool):
            result, shown = value, repr(value)  # a default, or a value given in Python
        else:
            text = str(value).strip()
            shown = quote(text)
            try:
                result = self.kind(text)
            except (ValueError, OverflowError):  # not a number, or over 4300 digits
                if text.lstrip("+-").isdigit():
                    self.fail(f"{shown} has more digits than a number can be read with", param, ctx)
                noun = "number" if self.kind is float else "whole number"
                self.fail(f"{shown} is not a {noun}", param, ctx)
        if isinstance(result, float) and not math.isfinite(result):
            if not (self.infinity and result == math.inf):
                hint = " (or inf)" if self.infinity else ""
                self.fail(f"{shown} is not a finite number{hint}", param, ctx)
        elif (self.low is not None and result < self.low) or (
            self.high is not None and result > self.high
        ):
            low, high = (b if b is None else number(b) for b in (self.low, self.high))
            bound = (
                f"from {low} to {high}" if low and high else f">= {low}" if low else f"<= {high}"
            )
            self.fail(f"{shown} is not {bound}", param, ctx)
        return result


#: Any finite number: what every float option takes unless it says otherwise.
FINITE = Number()
#: Any whole number.
WHOLE = Number(int)
#: A noise seed: numpy takes whole numbers from 0.
SEED = Number(int, 0)
# baselines.spectral.WINDOWS without numpy (`vibtool --help` is fast; a test holds it equal).
FFT_TAPERS = ("hann", "rectangular")
#: What a repeatable ``--signal`` takes.
SIGNALS = (
    "a column (name or 1-based position; /topic.field in a bag); repeat for several, or a "
    "pattern: a column glob (F?, F[xyz]), /topic.field.*, /topic.array[*] (every element)"
)
#: Help of the options that take a time of the log.
LOG_TIMES = "s, the log's times as the summary gives them"


def typed(names: Iterable[str]) -> list[str]:
    """Those of ``names`` (the running command's parameters) given on the command line."""
    ctx = click.get_current_context()
    return [n for n in names if ctx.get_parameter_source(n) is ParameterSource.COMMANDLINE]


def option_group(
    into: str, make: Callable[[dict[str, Any]], object], *options: Decorator
) -> Callable[[F], F]:
    """Add ``options`` (``click.option`` decorators, in ``--help`` order) to a command,
    which receives ``make({destination: value})`` as its parameter ``into``."""

    def decorate(func: F) -> F:
        names: list[str] = []

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            values = {name: kwargs.pop(name) for name in names}
            return func(*args, **{into: make(values)}, **kwargs)

        decorated: Any = wrapper
        for option in reversed(options):
            decorated = option(decorated)
        # click appends each option it makes to the function's __click_params__
        made = decorated.__click_params__
        names.extend(p.name for p in made[len(made) - len(options) :])
        return decorated

    return decorate


@dataclass(frozen=True)
class LogOptions:
    """How to read the signal: the request's ``fields``, a repeated ``--signal``, ``--unit``."""

    fields: Mapping[str, Any]
    signals: tuple[str, ...] = ()
    unit: str | None = None

    def request(self, **extra: Any) -> SignalRequest:
        """The :class:`~vibtool.series.request.SignalRequest`, with ``extra`` fields added."""
        from ..series.request import SignalRequest

        return SignalRequest(**{**self.fields, **extra})


def ros_distro_option() -> Decorator:
    """``--ros-distro``: the message types to assume for bags without definitions."""
    return click.option(
        "--ros-distro",
        help="Bags without type definitions: whose message types to assume [default: humble].",
    )


def log_options(
    signal_help: str,
    *,
    rate: bool = True,
    ros2_csv: bool = False,
    repeat_signal: bool = False,
    unit: bool = False,
) -> Callable[[F], F]:
    """The options that say how to read a signal from a log, passed as ``log_opts``; the flags
    say which optional ones the command has, and whether ``--signal`` repeats."""

    def make(values: dict[str, Any]) -> LogOptions:
        given = values.pop("unit", None)
        if not repeat_signal:
            return LogOptions(values, unit=given)
        return LogOptions({**values, "signal": None}, tuple(values["signal"]), given)

    metavar: dict[str, Any] = {"multiple": True, "metavar": "PATTERN"} if repeat_signal else {}
    options = [
        click.option("--signal", "signal", help=signal_help, **metavar),
        click.option("--time", "time", help="Time column (name or 1-based position)."),
        click.option(
            "--time-unit",
            type=click.Choice(TIME_UNITS),
            default="auto",
            help="Unit of the time column.",
        ),
        click.option("--rate", type=FINITE, help="Sample rate (Hz) when there is no time column.")
        if rate
        else None,
        click.option(
            "--nan",
            type=click.Choice(NAN_POLICIES),
            default="error",
            help="What to do with NaN or missing values.",
        ),
        click.option("--resample", is_flag=True, help="Put irregular samples on a uniform grid."),
        click.option(
            "--dedupe",
            is_flag=True,
            help="Drop samples that repeat the previous time and value (logged twice).",
        ),
        click.option(
            "--time-source",
            type=click.Choice(TIME_SOURCES),
            default="auto",
            help="Messages: time from header.stamp or when logged (auto: the header if any).",
        ),
        ros_distro_option(),
        click.option(
            "--ros2-csv",
            metavar="TYPE",
            help="The input is 'ros2 topic echo --csv' of this message type (e.g. "
            "geometry_msgs/msg/WrenchStamped); --signal names a field.",
        )
        if ros2_csv
        else None,
        click.option(
            "--unit",
            metavar="UNIT",
            help="The signal's unit where its column names none (e.g. N; the index's is N/s).",
        )
        if unit
        else None,
    ]
    return option_group("log_opts", make, *(o for o in options if o is not None))


def segment_options(calm: str, vibrating: str, labels: str) -> Callable[[F], F]:
    """``--calm`` and ``--vibrating`` (repeatable ``T0:T1``), and ``--labels TABLE`` (``labels``:
    what it does instead)."""

    def decorate(func: F) -> F:
        func = click.option(
            "--labels",
            type=click.Path(dir_okay=False),
            metavar="TABLE",
            help=f"{labels}: a table with columns log, start_s, end_s, label (docs/tuning.md).",
        )(func)
        func = click.option("--vibrating", multiple=True, metavar="T2:T3", help=vibrating)(func)
        return click.option("--calm", multiple=True, metavar="T0:T1", help=calm)(func)

    return decorate


def format_option(choices: Sequence[str], help: str) -> Decorator:
    """``--format`` (destination ``fmt``), one of ``choices``."""
    return click.option("--format", "fmt", type=click.Choice(choices), help=help)


def file_option(*decls: str, help: str) -> Decorator:
    """An option that names a file to write."""
    return click.option(*decls, type=click.Path(dir_okay=False), help=help)


@dataclass(frozen=True)
class ObserverOptions:
    """The observer's ``--config``, ``--preset`` and field ``overrides`` (None where unset)."""

    config: str | None
    preset: str | None
    overrides: Mapping[str, Any]

    def resolve(self, default_preset: str | None = None) -> ObserverConfig:
        """The config to run with; ``default_preset`` without ``--config`` and ``--preset``."""
        from ..observer.config import resolve_config

        preset = self.preset
        if self.config is None and preset is None:
            preset = default_preset
        return resolve_config(self.config, preset, **self.overrides)

    def configs(self) -> SignalConfigs:
        """The configs by signal: a --config file may hold tables per signal pattern."""
        from ..survey.configs import load_signal_configs

        return load_signal_configs(self.config, self.preset, **self.overrides)


#: The single-value overrides of the observer: (ObserverConfig field, help).
OBSERVER_FLAGS = (
    ("wide_window", "T_w, wide time window (s)."),
    ("narrow_window", "T_n, narrow time window (s)."),
    ("scale", "lambda, index scaling factor."),
    ("rise_limit", "L_r, largest index rise (index units per s)."),
    ("fall_limit", "L_f, largest index fall (index units per s)."),
    ("saturation", "V_sat, clip the raw index to this (index units)."),
    ("v_min", "V_min: eta = 1 at or below (index units)."),
    ("v_max", "V_max: eta = eta_min at or above (index units)."),
    ("eta_min", "eta_min, smallest control ratio (0..1)."),
    (
        "min_amplitude",
        "Deadband (signal units): a pair of extrema closer than this adds nothing [0].",
    ),
)

observer_options = option_group(
    "observer_opts",
    lambda values: ObserverOptions(values.pop("config"), values.pop("preset"), values),
    click.option(
        "--config",
        type=click.Path(dir_okay=False),
        help="TOML (or JSON) parameter file, as written by 'vibtool tune'.",
    ),
    click.option(
        "--preset",
        type=click.Choice(list(PRESETS)),
        help="Paper parameter set: slider (section 7.1, default) or iad (7.2).",
    ),
    *(click.option(flag_of(dest), dest, type=FINITE, help=text) for dest, text in OBSERVER_FLAGS),
    click.option(
        "--limit-unit",
        type=click.Choice(LIMIT_UNITS),
        help="How --rise-limit/--fall-limit are read (default: index units per second; "
        "docs/rate-limits.md).",
    ),
)


@dataclass(frozen=True)
class BaselineOptions:
    """The baselines' options: the passivity port's, and the spectral config's fields."""

    force_column: str | None
    velocity_column: str | None
    velocity_floor: float
    spectral_fields: Mapping[str, Any]

    def spectral(self) -> SpectralConfig:
        """The spectral observer's :class:`~vibtool.baselines.spectral.SpectralConfig`."""
        from ..baselines.spectral import SpectralConfig

        return SpectralConfig(**self.spectral_fields)


#: Options of the spectral baseline: (SpectralConfig field, type, default, help).
SPECTRAL_FLAGS: tuple[tuple[str, Any, object, str], ...] = (
    ("window_samples", WHOLE, 256, "spectral: N, samples in the sliding FFT."),
    ("cutoff", FINITE, 4.0, "spectral: f_c (Hz), watch the FFT bins at or above it."),
    ("smoothing", FINITE, 0.1, "spectral: beta in (0, 1], exponential smoothing (1: none)."),
    ("window", click.Choice(FFT_TAPERS), "hann", "spectral: window applied before the FFT."),
    ("threshold", FINITE, 0.01, "spectral: alarm above this index (signal units)."),
)

baseline_options = option_group(
    "baseline_opts",
    lambda values: BaselineOptions(
        values.pop("force_column"),
        values.pop("velocity_column"),
        values.pop("velocity_floor"),
        values,
    ),
    click.option(
        "--force-column",
        metavar="COL",
        help="passivity: force on the robot at the port (N); name or 1-based position.",
    ),
    click.option(
        "--velocity-column",
        metavar="COL",
        help="passivity: velocity at the port (m/s); name or 1-based position.",
    ),
    *(
        click.option(flag_of(dest), dest, type=kind, default=default, help=text)
        for dest, kind, default, text in SPECTRAL_FLAGS
    ),
    click.option(
        "--velocity-floor",
        type=FINITE,
        default=1e-6,
        help="passivity: alpha = 0 below this speed (m/s), where no damping can dissipate.",
    ),
)


@dataclass(frozen=True)
class PlotOptions:
    """``no_extrema``, ``start`` and ``end`` as given (None: not given)."""

    no_extrema: bool
    start: float | None
    end: float | None

    def figure(self, plot: str | None) -> FigureOptions | None:
        """The library's figure options for the ``--plot`` file, None without one; asked for
        before any work, so that figure options without ``--plot`` fail first."""
        if plot is None:
            given = [flag_of(k) for k, v in vars(self).items() if v not in (None, False)]
            if given:
                verb = "changes" if len(given) == 1 else "change"
                raise click.UsageError(
                    f"{' and '.join(given)} {verb} the figure; add --plot FILE.png to draw one"
                )
            return None
        from ..outputs.plotting import FigureOptions

        return FigureOptions(extrema=not self.no_extrema, start=self.start, end=self.end)


plot_options = option_group(
    "plot_opts",
    lambda values: PlotOptions(**values),
    click.option(
        "--no-extrema",
        is_flag=True,
        help="With --plot: do not mark maxima and minima.",
    ),
    click.option(
        "--start",
        type=FINITE,
        metavar="SECONDS",
        help=f"With --plot: show the log from this time ({LOG_TIMES}).",
    ),
    click.option(
        "--end",
        type=FINITE,
        metavar="SECONDS",
        help=f"With --plot: show the log up to this time ({LOG_TIMES}).",
    ),
)

#: ``--force``: overwrite existing output files.
output_options = click.option("--force", is_flag=True, help="Overwrite existing output files.")
