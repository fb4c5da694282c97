"""The exception and warning types vibtool raises, and how messages name parameters.

Every error vibtool raises on purpose derives from :class:`VibtoolError`; the
command-line layer turns these (and only these) into one ``Error:`` line and
exit status 2. Library code never prints.

Messages name the library's own arguments and fields (``dedupe=True``,
``narrow_window``), as scipy does, never a command-line flag: a message refers
to a parameter with :func:`arg`, which reads ``name=value`` from Python and is
spelled as the flag (``--dedupe``) by the command line, in one place
(:func:`spell`).
"""

from __future__ import annotations

import re
from collections.abc import Callable

__all__ = [
    "ConfigError",
    "DataError",
    "InputError",
    "VibtoolError",
    "VibtoolWarning",
    "arg",
    "cut",
    "exact",
    "number",
    "number_over",
    "quote",
    "spell",
]

#: Characters of an input value a message quotes before cutting it with an ellipsis.
QUOTE_LIMIT = 60
#: Characters of a text value :func:`arg` shows (a signal, a path) before cutting it.
ARG_LIMIT = 80

# A parameter reference inside a message: RS name [US python-text US cli-text] RS.
# Control characters no log, path or number contains, so the text around them is
# never mistaken for one.
_RS, _US = "\x1e", "\x1f"
_REFERENCE = re.compile(f"{_RS}([A-Za-z_][A-Za-z0-9_.]*)(?:{_US}([^{_RS}]*){_US}([^{_RS}]*))?{_RS}")


def arg(name: str, value: object = None) -> str:
    """Refer to parameter ``name`` (optionally with ``value``) in a message.

    Parameters
    ----------
    name : str
        The argument or field name, e.g. ``"dedupe"`` or ``"narrow_window"``.
    value : object, optional
        A value to suggest; ``True`` for a flag.

    Returns
    -------
    str
        Text that reads ``name=value`` (``repr`` of the value) in ``str(error)``
        and ``--name value`` (``--name`` alone for ``True``) on the command line;
        a text value longer than :data:`ARG_LIMIT` is cut with ``…`` and its length.

    Examples
    --------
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
    """``text`` cut to ``width`` characters with ``…``, for a line that must fit a terminal.

    Parameters
    ----------
    text : str
        What to show.
    width : int
        Longest result, in characters (at least 1).
    keep_end : bool
        Keep the end (a path: its file name) instead of the start.

    Returns
    -------
    str

    Examples
    --------
    >>> cut("abcdef", 4), cut("runs/monday/run.mcap", 9, keep_end=True)
    ('abc…', '…run.mcap')
    """
    if len(text) <= width:
        return text
    return "…" + text[-(width - 1) :] if keep_end else text[: width - 1] + "…"


def quote(value: object, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)``, cut to ``limit`` characters with ``…`` so a message fits a terminal.

    Parameters
    ----------
    value : object
        What to quote: usually a cell, a field or a line of the input.
    limit : int
        Longest result, in characters.

    Returns
    -------
    str
        The representation, whole when short, else its start and ``…`` and how
        long the value was.

    Examples
    --------
    >>> quote("1.5")
    "'1.5'"
    >>> quote("9" * 100, limit=20)
    "'999999999999…' (100 characters)"
    """
    text = repr(value)
    if len(text) <= limit:
        return text
    size = len(value) if isinstance(value, str | bytes) else len(str(value))
    unit = "bytes" if isinstance(value, bytes) else "characters"
    closing = text[-1] if text[-1] in "'\"" else ""
    return f"{text[: max(limit - 7, 1)]}…{closing} ({size} {unit})"


def number(value: float, digits: int = 6) -> str:
    """``value`` with at most ``digits`` significant digits, for messages and reports.

    Parameters
    ----------
    value : float
        The figure to show.
    digits : int
        Significant digits kept; trailing zeros are dropped.

    Returns
    -------
    str
        E.g. ``0.036`` for ``0.036000000000001364``, ``1e+12`` for ``1e12``.

    Examples
    --------
    >>> number(0.036000000000001364)
    '0.036'
    >>> number(0.9099999999999999)
    '0.91'
    """
    return f"{value:.{digits}g}"


def number_over(value: float, limit: float) -> str:
    """``value`` with the fewest digits (six at least) that still read as above ``limit``.

    Parameters
    ----------
    value : float
        A figure above ``limit`` (an index over ``--fail-above``).
    limit : float
        The limit it is compared with, shown as :func:`exact` shows it.

    Returns
    -------
    str
        ``number(value, d)`` for the least ``d`` from 6 at which it differs from
        the limit's and is above it, so that a message never reads "34 exceeds 34"
        (nor "34 exceeds 33.99999996").

    Examples
    --------
    >>> number_over(46.81957855048209, 34.0)
    '46.8196'
    >>> number_over(34.000021978020655, 34.00002)
    '34.000022'
    >>> number_over(33.99999997, 33.99999996)
    '33.99999997'
    """
    for digits in range(6, 17):
        text = number(value, digits)
        if text != number(limit, digits) and float(text) > limit:
            return text
    return repr(value)


def exact(value: float) -> str:
    """A number as typed: the shortest text that reads back as ``value``, ``34`` for ``34.0``.

    Parameters
    ----------
    value : float
        A figure the user gave (a limit), shown whole.

    Returns
    -------
    str

    Examples
    --------
    >>> exact(34.0), exact(34.00002), exact(1e300)
    ('34', '34.00002', '1e+300')
    """
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def spell(message: str, flag: Callable[[str], str] | None = None) -> str:
    """Render the parameter references of ``message``.

    Parameters
    ----------
    message : str
        Text that may hold references made by :func:`arg`.
    flag : callable, optional
        Maps a parameter name to the command-line flag that sets it. Without
        it, references read as Python (``name`` or ``name=value``).

    Returns
    -------
    str
        The message as a person reads it.
    """

    def one(match: re.Match[str]) -> str:
        name, python, cli = match.groups()
        if flag is None:
            return name if python is None else f"{name}={python}"
        spelled = flag(name)
        return spelled if python is None or cli == "" else f"{spelled} {cli}"

    return _REFERENCE.sub(one, message)


class VibtoolError(Exception):
    """Base class of every error vibtool raises on purpose."""

    def __str__(self) -> str:
        return spell(super().__str__())

    def spelled(self, flag: Callable[[str], str]) -> str:
        """The message with parameters named by ``flag`` (see :func:`spell`)."""
        return spell(super().__str__(), flag)

    @property
    def unspelled(self) -> str:
        """The message with its parameter references kept: what an error that wraps this
        one quotes, so that the CLI still spells them as flags."""
        return super().__str__()


class ConfigError(VibtoolError, ValueError):
    """Observer, controller or tuning parameters are invalid or inconsistent."""


class InputError(VibtoolError):
    """A log cannot be read: missing file, unknown format, unknown column."""


class DataError(VibtoolError, ValueError):
    """The samples themselves are unusable: NaN, non-increasing times, too short."""


class VibtoolWarning(UserWarning):
    """Something the user should know that does not stop the run (e.g. jitter)."""

    def __str__(self) -> str:
        return spell(super().__str__())

    def spelled(self, flag: Callable[[str], str]) -> str:
        """The message with parameters named by ``flag`` (see :func:`spell`)."""
        return spell(super().__str__(), flag)
