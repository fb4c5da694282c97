"""The exceptions and warning vibtool raises, and how their messages name parameters and values
(the CLI spells each :func:`arg` reference as its flag and prints one ``Error:`` line)."""

from __future__ import annotations

import re
from collections.abc import Callable

#: Characters of a value a message quotes (:func:`quote`), a text :func:`arg` shows.
QUOTE_LIMIT, ARG_LIMIT = 60, 80

# A reference inside a message: RS name [US python-text US cli-text] RS, control
# characters no log, path or number contains, so no text around them reads as one.
_RS, _US = "\x1e", "\x1f"
_REFERENCE = re.compile(f"{_RS}([A-Za-z_][A-Za-z0-9_.]*)(?:{_US}([^{_RS}]*){_US}([^{_RS}]*))?{_RS}")


def arg(name: str, value: object = None) -> str:
    """Refer to parameter ``name`` (with a ``value`` to suggest; ``True`` for a flag) in a message.

    >>> str(InputError(f"repeated samples; pass {arg('dedupe', True)} to drop them"))
    'repeated samples; pass dedupe=True to drop them'
    >>> spell(f"choose one with {arg('signal', 'NAME')}", lambda n: "--" + n)
    'choose one with --signal NAME'
    """
    if value is None:
        return f"{_RS}{name}{_RS}"
    cli = "" if value is True else str(value)
    if isinstance(value, str) and len(value) > ARG_LIMIT:  # typed or read, not suggested
        cut = f"{value[: ARG_LIMIT - 1]}… ({len(value)} characters)"
        return f"{_RS}{name}{_US}{quote(value, ARG_LIMIT)}{_US}{cut}{_RS}"
    return f"{_RS}{name}{_US}{value!r}{_US}{cli}{_RS}"


def cut(text: str, width: int, *, keep_end: bool = False) -> str:
    """``text`` cut to ``width`` characters with ``…``, keeping the end (of a path) with ``keep_end``."""
    if len(text) <= width:
        return text
    return "…" + text[-(width - 1) :] if keep_end else text[: width - 1] + "…"


def quote(value: object, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)`` cut to ``limit`` characters with ``…`` and its length."""
    text = repr(value)
    if len(text) <= limit:
        return text
    size = len(value) if isinstance(value, str | bytes) else len(str(value))
    unit = "bytes" if isinstance(value, bytes) else "characters"
    closing = text[-1] if text[-1] in "'\"" else ""
    return f"{text[: max(limit - 7, 1)]}…{closing} ({size} {unit})"


def number(value: float, digits: int = 6) -> str:
    """``value`` with at most ``digits`` significant digits."""
    return f"{value:.{digits}g}"


def number_over(value: float, limit: float) -> str:
    """``value`` in the fewest digits (six at least) that still read above ``limit``."""
    for digits in range(6, 17):
        text = number(value, digits)
        if text != number(limit, digits) and float(text) > limit:
            return text
    return repr(value)


def exact(value: float) -> str:
    """The shortest text that reads back as ``value``, ``34`` for ``34.0``."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def spell(message: str, flag: Callable[[str], str] | None = None) -> str:
    """The :func:`arg` references of ``message`` as flags by ``flag``, else as ``name=value``."""

    def one(match: re.Match[str]) -> str:
        name, python, cli = match.groups()
        if flag is None:
            return name if python is None else f"{name}={python}"
        spelled = flag(name)
        return spelled if python is None or cli == "" else f"{spelled} {cli}"

    return _REFERENCE.sub(one, message)


class _Spelled:
    """A message whose references read as Python, or as flags by :meth:`spelled`."""

    def __str__(self) -> str:
        return spell(super().__str__())

    def spelled(self, flag: Callable[[str], str]) -> str:
        return spell(super().__str__(), flag)


class VibtoolError(_Spelled, Exception):
    """Base class of every error vibtool raises on purpose."""

    @property
    def unspelled(self) -> str:
        """The message with its references kept (for an error that wraps this one)."""
        return Exception.__str__(self)


class ConfigError(VibtoolError, ValueError):
    """Observer, controller or tuning parameters are invalid or inconsistent."""


class InputError(VibtoolError):
    """A log cannot be read: missing file, unknown format, unknown column."""


class DataError(VibtoolError, ValueError):
    """The samples themselves are unusable: NaN, non-increasing times, too short."""


class VibtoolWarning(_Spelled, UserWarning):
    """Something the user should know that does not stop the run (e.g. jitter)."""
