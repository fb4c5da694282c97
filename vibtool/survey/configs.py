"""The observer's parameters by signal: one config, or one per pattern (docs/tuning.md,
"A tuning per signal")."""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError, VibtoolWarning
from ..observer.config import (
    FIELD_NAMES,
    SIGNAL_TABLES,
    ObserverConfig,
    config_from_mapping,
    read_config_file,
    resolve_config,
)
from ..readers.patterns import listed, matches

__all__ = ["SignalConfigs", "config_json", "load_signal_configs"]


def config_json(config: ObserverConfig) -> str:
    """``config`` as a survey row records it: compact JSON."""
    return json.dumps(config.to_dict(), separators=(",", ":"))


@dataclass(frozen=True)
class SignalConfigs:
    """The observer's parameters by signal: the first of ``patterns`` (in table or message
    syntax) that names a signal gives its config, else ``default``."""

    default: ObserverConfig
    patterns: tuple[tuple[str, ObserverConfig], ...] = ()

    @classmethod
    def of(cls, config: ObserverConfig | SignalConfigs | str | Path | None) -> SignalConfigs:
        """As they are, one config for every signal, a file's, or the default preset's."""
        if isinstance(config, SignalConfigs):
            return config
        if isinstance(config, ObserverConfig):
            return cls(config)
        return load_signal_configs(config)

    def for_signal(self, signal: str) -> ObserverConfig:
        """The config of ``signal`` (a column's name or ``/topic.field.path``)."""
        for pattern, config in self.patterns:
            if _names(pattern, signal):
                return config
        return self.default

    def unmatched(self, signals: Iterable[str], *, warn: bool = False) -> tuple[str, ...]:
        """The patterns that name none of the observed ``signals``, in file order (and
        a warning for them, with ``warn``)."""
        seen = list(dict.fromkeys(signals))
        unused = tuple(p for p, _ in self.patterns if not any(_names(p, s) for s in seen))
        if warn and unused:
            warnings.warn(
                f"the config's table(s) {', '.join(_table(p) for p in unused)} named none of "
                f"the {len(seen)} signal(s) observed ({listed(seen, 8)}), so their parameters "
                "were not used; check the patterns' spelling against these names",
                VibtoolWarning,
                stacklevel=2,
            )
        return unused


def _names(pattern: str, signal: str) -> bool:
    return matches(pattern, signal, table=True) or matches(pattern, signal, table=False)


def _table(pattern: str) -> str:
    return f"[{SIGNAL_TABLES}.{json.dumps(pattern)}]"


def load_signal_configs(
    config: str | Path | None = None, preset: str | None = None, **overrides: float | None
) -> SignalConfigs:
    """The configs a run uses by signal: a file's default and tables, or a preset; then overrides.

    Parameters
    ----------
    config : str or Path, optional
        A TOML or JSON config file, with ``[signal."PATTERN"]`` tables or without.
    preset : str, optional
        A preset's name, for every signal; not with ``config``. Neither: ``slider``.
    **overrides : float or None
        :class:`~vibtool.observer.config.ObserverConfig` fields set in every config
        (None: unset, changes nothing).

    Returns
    -------
    SignalConfigs

    Raises
    ------
    ConfigError
        As :func:`~vibtool.observer.config.resolve_config`, and for a ``signal`` entry
        that is no table of tables, an empty pattern, or unknown or invalid fields.
    """
    if config is None or preset is not None:
        return SignalConfigs(resolve_config(config, preset, **overrides))
    data, shown = read_config_file(config)
    source = f"config file {shown}"
    tables = data.pop(SIGNAL_TABLES, {})
    if not isinstance(tables, Mapping):
        raise ConfigError(
            f"{source}: {SIGNAL_TABLES} must be tables of parameters by signal pattern "
            f'([{SIGNAL_TABLES}."PATTERN"]), was {tables!r}'
        )
    unknown = sorted(set(overrides) - set(FIELD_NAMES))
    if unknown:
        raise ConfigError(f"unknown parameter(s) {', '.join(unknown)}")
    base = config_from_mapping(data, source=source)
    default = base.replace(**overrides)
    patterns = []
    for pattern, table in tables.items():
        where = f"{source}, {_table(pattern)}"
        if not pattern:
            raise ConfigError(f"{source}: {_table(pattern)} has an empty pattern")
        if not isinstance(table, Mapping):
            raise ConfigError(f"{where} must be a table of parameters, was {table!r}")
        merged: dict[str, Any] = {k: v for k, v in base.to_dict().items() if v is not None}
        patterns.append((pattern, config_from_mapping(merged | dict(table), source=where)))
    return SignalConfigs(default, tuple((p, c.replace(**overrides)) for p, c in patterns))
