"""The exception and warning types vibtool raises.

Every error vibtool raises on purpose derives from :class:`VibtoolError`; the
command-line layer turns these (and only these) into one ``Error:`` line and
exit status 2. Library code never prints.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "DataError",
    "InputError",
    "VibtoolError",
    "VibtoolWarning",
]


class VibtoolError(Exception):
    """Base class of every error vibtool raises on purpose."""


class ConfigError(VibtoolError, ValueError):
    """Observer, controller or tuning parameters are invalid or inconsistent."""


class InputError(VibtoolError):
    """A log cannot be read: missing file, unknown format, unknown column."""


class DataError(VibtoolError, ValueError):
    """The samples themselves are unusable: NaN, non-increasing times, too short."""


class VibtoolWarning(UserWarning):
    """Something the user should know that does not stop the run (e.g. jitter)."""
