"""Observer parameters: one frozen, validated dataclass, read from and written to files."""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from ..errors import ConfigError, arg, quote

#: Tables a config file may hold besides the parameters; they are information
#: for people (window sizes in samples, tuning report) and are not read back.
INFORMATIONAL_TABLES = ("samples", "report")
#: The table of parameters per signal pattern (``[signal."/wrench.*"]``), see
#: :func:`vibtool.survey.configs.load_signal_configs`.
SIGNAL_TABLES = "signal"
#: Readings of the rate limits (docs/rate-limits.md); the first is the default, the paper's units.
LIMIT_UNITS = ("per-second", "per-sample", "scaled", "relative")
#: Each number's valid values, as a test and as messages say it; every field but
#: ``limit_unit`` is a finite number, and those here with "omitted" may be None.
_VALID: dict[str, tuple[Callable[[float], bool], str]] = {
    "wide_window": (lambda v: v > 0, "> 0 s"),
    "narrow_window": (lambda v: v > 0, "> 0 s"),
    "scale": (lambda v: v > 0, "> 0"),
    "rise_limit": (lambda v: v >= 0, ">= 0 index units per second (or omitted)"),
    "fall_limit": (lambda v: v >= 0, ">= 0 index units per second (or omitted)"),
    "saturation": (lambda v: v > 0, "> 0 (or omitted)"),
    "eta_min": (lambda v: 0 <= v <= 1, "between 0 and 1"),
    "min_amplitude": (lambda v: v >= 0, ">= 0 signal units (0 turns the deadband off)"),
}


@dataclass(frozen=True)
class ObserverConfig:
    """Parameters of the vibration observer (section 3) and control ratio (eqs. 12-13).

    Attributes
    ----------
    wide_window : float
        ``T_w``, seconds of past signal over which extrema are considered.
    narrow_window : float
        ``T_n``, seconds; a sample is an extremum of the centred window of this length.
    scale : float
        ``lambda``, the index's scaling factor: index units per (signal unit per second).
    rise_limit : float or None
        ``L_r``, largest rise of the index per second (index units/s); None: no limit.
    fall_limit : float or None
        ``L_f``, largest fall of the index per second (index units/s); None: no limit.
    saturation : float or None
        ``V_sat``, the raw index is clipped to this before rate limiting; None: off.
    v_min : float
        ``V_min``: at or below it the control ratio is 1 (index units).
    v_max : float
        ``V_max``: at or above it the control ratio is ``eta_min`` (index units).
    eta_min : float
        ``eta_min``, the smallest control ratio, in [0, 1].
    min_amplitude : float
        Amplitude deadband, in signal units, >= 0: a pair of consecutive extrema
        whose values differ by strictly less than this adds nothing to the index.
        0 (the default) turns it off, which is the paper's observer exactly.
        Not in the paper; an extension (issue 5) against small noise extrema.
    limit_unit : str
        How ``rise_limit`` and ``fall_limit`` are read (one of :data:`LIMIT_UNITS`;
        docs/rate-limits.md): ``per-second`` (the default) index units per second;
        ``per-sample`` index units per sample; ``scaled`` ``lambda`` index units per
        second; ``relative`` a fraction per second of the larger of the index and its
        target (saturated raw index).
    """

    wide_window: float
    narrow_window: float
    scale: float = 20.0
    rise_limit: float | None = None
    fall_limit: float | None = None
    saturation: float | None = None
    v_min: float = 10.0
    v_max: float = 30.0
    eta_min: float = 0.02
    # Last, so positional construction and field order of older configs are unchanged.
    min_amplitude: float = 0.0
    limit_unit: str = "per-second"

    def __post_init__(self) -> None:
        if self.limit_unit not in LIMIT_UNITS:
            raise ConfigError(
                f"{arg('limit_unit')} must be one of {', '.join(LIMIT_UNITS)}, was "
                f"{described(self.limit_unit)}"
            )
        for name in FIELD_NAMES[:-1]:
            value = getattr(self, name)
            valid = _VALID.get(name)
            if value is None and valid is not None and valid[1].endswith("(or omitted)"):
                continue
            # + 0.0: -0.0 would pass and then print as "-0.0"
            value = finite_number(name, value) + 0.0
            object.__setattr__(self, name, value)
            if valid is not None and not valid[0](value):
                raise ConfigError(f"{name} must be {valid[1]}, was {value!r}")
        if self.wide_window <= self.narrow_window:
            raise ConfigError(
                f"{arg('wide_window')} ({self.wide_window!r} s) must be longer than "
                f"{arg('narrow_window')} ({self.narrow_window!r} s)"
            )
        if self.v_min >= self.v_max:
            raise ConfigError(
                f"{arg('v_min')} ({self.v_min!r}) must be smaller than {arg('v_max')} "
                f"({self.v_max!r})"
            )

    def replace(self, **changes: Any) -> ObserverConfig:
        """Return a validated copy with some fields changed; None values are ignored."""
        changes = {k: v for k, v in changes.items() if v is not None}
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a plain mapping, in field order; ``limit_unit`` only when not the default."""
        items = {name: getattr(self, name) for name in FIELD_NAMES}
        if items["limit_unit"] == LIMIT_UNITS[0]:
            del items["limit_unit"]
        return items


FIELD_NAMES = tuple(f.name for f in fields(ObserverConfig))


def _file_items(config: ObserverConfig) -> dict[str, Any]:
    # min_amplitude 0 is left out (as limit_unit's default is): an older vibtool rejects it
    items = config.to_dict()
    if items["min_amplitude"] == 0.0:
        del items["min_amplitude"]
    return items


def finite_number(name: str, value: object) -> float:
    """``value`` (an int or float, not a bool) as a finite float, or a ConfigError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{arg(name)} must be a number, was {described(value)}")
    try:
        result = float(value)
    except OverflowError:  # an integer of more than 308 digits
        raise ConfigError(
            f"{arg(name)} must be a finite number, was an integer of more than 308 digits"
        ) from None
    if not math.isfinite(result):
        raise ConfigError(f"{arg(name)} must be finite, was {result!r}")
    return result


#: Section 7.1 (one-DOF slider) and 7.2 (intelligent assist device) parameter sets.
PRESETS: dict[str, ObserverConfig] = {
    "slider": ObserverConfig(
        wide_window=0.25,
        narrow_window=0.03,
        rise_limit=12.5,
        fall_limit=0.5,
        v_min=17.0,
        v_max=34.0,
    ),
    "iad": ObserverConfig(
        wide_window=1.0,
        narrow_window=0.25,
        rise_limit=12.5,
        fall_limit=0.5,
        v_min=3.0,
        v_max=20.0,
    ),
}


def preset(name: str) -> ObserverConfig:
    """Return the paper's parameter set ``name`` (``slider`` or ``iad``).

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS`.

    Returns
    -------
    ObserverConfig
        Section 7.1 (``slider``) or 7.2 (``iad``) parameters.

    Raises
    ------
    ConfigError
        For an unknown name (the message lists the presets).
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise ConfigError(f"unknown preset {name!r}; valid presets: {', '.join(PRESETS)}") from None


_preset = preset  # for resolve_config, whose argument of that name hides it


def config_from_mapping(data: Mapping[str, Any], *, source: str = "config") -> ObserverConfig:
    """A config from a parsed file's table; ``source`` starts the messages."""
    for table in INFORMATIONAL_TABLES:
        if table in data and not isinstance(data[table], Mapping):
            raise ConfigError(
                f"{source}: {table} must be a table ([{table}]), was {described(data[table])}"
            )
    params = {k: v for k, v in data.items() if k not in INFORMATIONAL_TABLES}
    unknown = sorted(set(params) - set(FIELD_NAMES))
    if SIGNAL_TABLES in unknown:
        raise ConfigError(
            f'{source} holds parameters per signal ([{SIGNAL_TABLES}."PATTERN"]), which '
            "analyze and survey read (a config per signal); this command uses one config "
            f'for every signal: give it a file without [{SIGNAL_TABLES}."..."] tables'
        )
    if unknown:
        shown = ", ".join(quote(k, 30) for k in unknown[:MAX_LISTED])
        more = f" and {len(unknown) - MAX_LISTED} more" if len(unknown) > MAX_LISTED else ""
        raise ConfigError(
            f"{source}: unknown key(s) {shown}{more}; valid keys: {', '.join(FIELD_NAMES)}"
        )
    missing = [k for k in ("wide_window", "narrow_window") if k not in params]
    if missing:
        raise ConfigError(f"{source}: missing key(s) {', '.join(missing)}")
    try:
        return ObserverConfig(**params)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc.unspelled}") from None


#: Unknown keys a message lists before "and N more".
MAX_LISTED = 5


def described(value: object) -> str:
    """What a value that should have been a number is, as TOML or JSON calls it: ``the string '0.25'``."""
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {quote(value)}"
    if isinstance(value, Mapping):
        return f"a table ({len(value)} key(s))"
    if isinstance(value, list | tuple):
        return f"an array ({len(value)} item(s))"
    return f"{type(value).__name__} {quote(value)}"


#: Characters of a config file's path a message shows (its name is at the end: more than
#: :data:`~vibtool.errors.QUOTE_LIMIT`).
PATH_LIMIT = 160
#: Largest config file read, in bytes: a tuning is under 2 KB, so a larger file is not one.
CONFIG_FILE_LIMIT = 2**20


def read_config_file(path: str | Path) -> tuple[dict[str, Any], str]:
    """The top-level table of a TOML (JSON by suffix) file of at most
    :data:`CONFIG_FILE_LIMIT` bytes of UTF-8 (a BOM is dropped), unchecked; the path quoted."""
    path = Path(path)
    shown = quote(str(path), PATH_LIMIT)
    try:
        with path.open("rb") as file:
            raw = file.read(CONFIG_FILE_LIMIT + 1)
    except FileNotFoundError:
        raise ConfigError(f"config file {shown} does not exist") from None
    except OSError as exc:
        raise ConfigError(f"cannot read config file {shown}: {exc.strerror or exc}") from exc
    if len(raw) > CONFIG_FILE_LIMIT:
        raise ConfigError(
            f"config file {shown} is larger than {CONFIG_FILE_LIMIT // 1024} KiB, so it is not "
            "a parameter file (a tuning 'vibtool tune' writes is under 2 KB)"
        )
    kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
    try:
        text = raw.decode("utf-8-sig")
        data = json.loads(text) if kind == "JSON" else tomllib.loads(text)
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"config file {shown} is not UTF-8 text (byte {exc.start} is "
            f"{raw[exc.start : exc.start + 1]!r}): a parameter file is TOML, or JSON by "
            "its .json suffix, as 'vibtool tune' writes"
        ) from exc
    except RecursionError as exc:
        raise ConfigError(f"config file {shown} nests too deeply to be a parameter file") from exc
    except ValueError as exc:  # the decode errors, and integers of over 4300 digits
        reason = str(exc).split(";")[0]
        if len(reason) > 160:
            reason = reason[:159] + "…"
        raise ConfigError(f"config file {shown} is not valid {kind}: {reason}") from exc
    if not isinstance(data, dict):
        raise ConfigError(
            f"config file {shown} must hold a table of parameters (key = value), not "
            f"{described(data)}"
        )
    return data, shown


def load_config(path: str | Path) -> ObserverConfig:
    """Read a config from a TOML file (or JSON, by suffix) written by ``vibtool tune``.

    The file is untrusted: read with a size limit and parsed with :mod:`tomllib` or
    :mod:`json`. Tables per signal are refused (one config is read here).

    Parameters
    ----------
    path : str or Path
        The file; ``.json`` is read as JSON, anything else as TOML.

    Returns
    -------
    ObserverConfig
        The validated config.

    Raises
    ------
    ConfigError
        If the file is missing, unreadable, larger than :data:`CONFIG_FILE_LIMIT`,
        not UTF-8, not valid TOML/JSON, holds tables per signal, or its keys and
        values are not a valid config (the message names the key).
    """
    data, shown = read_config_file(path)
    return config_from_mapping(data, source=f"config file {shown}")


def _toml_value(value: Any) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)  # inf, -inf, nan: as TOML spells them, where JSON has none
    return json.dumps(value if isinstance(value, bool | int | float) else str(value))


def config_to_toml(
    config: ObserverConfig, tables: Mapping[str, Mapping[str, Any]] | None = None
) -> str:
    """``config`` as TOML (floats in repr precision, an off value omitted), ``tables`` as
    informational sections (``[samples]``, ``[report]``, not read back)."""
    lines = ["# vibtool observer parameters: seconds, index units, index units per second"]
    for name, value in _file_items(config).items():
        if value is not None:  # TOML has no null: an omitted key means "off"
            lines.append(f"{name} = {_toml_value(value)}")
    for table, items in (tables or {}).items():
        lines += ["", f"[{table}]"]
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in items.items())
    return "\n".join(lines) + "\n"


def config_to_json(
    config: ObserverConfig, tables: Mapping[str, Mapping[str, Any]] | None = None
) -> str:
    """``config`` as indented JSON (``null`` for off), ``tables`` as objects beside it."""
    data: dict[str, Any] = dict(_file_items(config))
    data.update({k: dict(v) for k, v in (tables or {}).items()})
    return json.dumps(data, indent=2) + "\n"


def resolve_config(
    config: str | Path | None = None,
    preset: str | None = None,
    **overrides: Any,
) -> ObserverConfig:
    """The config a command runs with: a file or a preset (default ``slider``), then
    ``overrides`` (field names; None values are ignored, so unset flags change nothing)."""
    if config is not None and preset is not None:
        raise ConfigError(f"give {arg('config', 'FILE')} or {arg('preset', 'NAME')}, not both")
    base = load_config(config) if config is not None else _preset(preset or "slider")
    return base.replace(**overrides)


#: Significant digits of the values a tuning file carries: ``tune`` rounds a tuning when
#: it makes it, so its file, its verdict and ``analyze --config`` use the same numbers.
SIGNIFICANT_DIGITS = 6


def significant(value: float, digits: int = SIGNIFICANT_DIGITS) -> float:
    """``value`` to ``digits`` significant digits (``0.9099999999999999`` is ``0.91``); not finite: as is."""
    return float(f"{value:.{digits}g}") if math.isfinite(value) else value


def rounded(config: ObserverConfig, digits: int = SIGNIFICANT_DIGITS) -> ObserverConfig:
    """``config`` with every number to ``digits`` significant digits."""
    changes = {
        name: significant(v, digits)
        for name in FIELD_NAMES
        if isinstance(v := getattr(config, name), float)
    }
    return config.replace(**changes)
