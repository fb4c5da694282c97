"""Which observer parameters a survey uses for each signal: one config, or one per pattern.

A survey looks its config up per signal (:meth:`SignalConfigs.for_signal`), so a
tuning per axis is a table of patterns (``/wrench.wrench.force.*`` one tuning,
``/joint_states.velocity[*]`` another) with a default for the rest. Files that
hold such a table are for later; today a file or a preset gives the default.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError
from ..observer.config import ObserverConfig, resolve_config
from ..readers.patterns import matches

__all__ = ["SignalConfigs", "config_json"]


def config_json(config: ObserverConfig) -> str:
    """``config`` as the compact JSON a survey row records.

    Parameters
    ----------
    config : ObserverConfig
        The parameters.

    Returns
    -------
    str
        An object of every field in field order (``null`` for a limit that is off).
    """
    return json.dumps(config.to_dict(), separators=(",", ":"))


@dataclass(frozen=True)
class SignalConfigs:
    """The observer's parameters by signal.

    Attributes
    ----------
    default : ObserverConfig
        For a signal no pattern names.
    patterns : tuple of (str, ObserverConfig)
        The first pattern (:func:`~vibtool.readers.patterns.matches`, in table or
        message syntax) that names a signal gives its config.
    """

    default: ObserverConfig
    patterns: tuple[tuple[str, ObserverConfig], ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.default, ObserverConfig):
            raise ConfigError(
                f"a survey's default config is an ObserverConfig, not {self.default!r}"
            )

    @classmethod
    def of(cls, config: ObserverConfig | SignalConfigs | str | Path | None) -> SignalConfigs:
        """The configs ``config`` gives: as they are, one for every signal, a file, or the default preset.

        Raises
        ------
        ConfigError
            If a file cannot be read or holds invalid parameters.
        """
        if isinstance(config, SignalConfigs):
            return config
        if isinstance(config, ObserverConfig):
            return cls(config)
        return cls(resolve_config(config))

    def for_signal(self, signal: str) -> ObserverConfig:
        """The config of ``signal`` (a column's name or ``/topic.field.path``)."""
        for pattern, config in self.patterns:
            if matches(pattern, signal, table=True) or matches(pattern, signal, table=False):
                return config
        return self.default
