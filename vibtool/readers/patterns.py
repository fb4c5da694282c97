"""Which signals of a log the patterns of ``--signal`` name (``analyze``, ``survey``, ``compare``).

A pattern without ``*`` or ``?`` (in a table: nor ``[``) is a signal as
``analyze --signal`` takes it (a column's name or 1-based position,
``/topic.field.path``, ``/joint_states.velocity[elbow_joint]``) and goes to the
reader as it is. Any other pattern is matched against what the log holds
(:func:`vibtool.readers.inventory.inventory`), case-sensitively, as
:func:`fnmatch.fnmatchcase` matches:

* in a table (CSV, Parquet), against the numeric columns but the time column,
  each by its name and by its name without a unit in brackets
  (:func:`~vibtool.series.units.without_unit`): ``F?`` is ``Fx``, ``Fy``,
  ``Fz`` and ``Fx (N)``; ``F[xy]`` is ``Fx`` and ``Fy``; a pattern equal to a
  column's name is that column;
* in a message log (bag, MCAP), against ``/topic.field.path`` of every numeric
  field but the header's: ``*`` and ``?`` as in :mod:`fnmatch`, ``[*]`` every
  element of an array, as many as the first message holds, and any other
  bracket the element it names (``/*.velocity[2]``). An array with a ``name``
  array beside it (``sensor_msgs/JointState``) has its elements named by name,
  in the first message's order: ``/joint_states.velocity[*]`` is
  ``velocity[shoulder_joint]``, ``velocity[elbow_joint]``, ..., one signal per
  joint, which the readers find by name in every message (joint order may
  change). Where the names could not be written back in brackets (one empty,
  all digits, holding ``[ ] . * ?`` or spaces around it, two alike, or not one
  per element: :func:`~vibtool.readers.contents.element_names`), that field's
  elements are ``velocity[0]``, ``velocity[1]``, ... as in any other array.
  ``velocity[2]`` still names element 2 when given as it is.

A pattern's signals come in natural order (:func:`natural_key`), elements by
name in their message's order; :func:`expand` keeps the patterns' order and
gives each signal once.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from fnmatch import fnmatchcase, translate
from functools import lru_cache

from ..errors import cut
from ..series.units import without_unit
from .contents import LogInventory

__all__ = [
    "ELEMENT",
    "candidates",
    "expand",
    "is_pattern",
    "listed",
    "matches",
    "natural_key",
]

#: The bracket that stands for every element of an array field.
ELEMENT = "[*]"

_DIGITS = re.compile(r"(\d+)")


def natural_key(text: str) -> tuple[tuple[int, int | str], ...]:
    """A sort key that orders the digits in ``text`` as numbers (``f[2]`` before ``f[10]``).

    Parameters
    ----------
    text : str
        A log's path or a signal's name.

    Returns
    -------
    tuple
        Compares as ``text`` with each run of digits compared by value.
    """
    return tuple(
        (0, int(piece)) if i % 2 else (1, piece) for i, piece in enumerate(_DIGITS.split(text))
    )


def is_pattern(text: str, *, table: bool = True) -> bool:
    """Whether ``text`` is matched against the log's signals, not passed to the reader.

    Parameters
    ----------
    text : str
        One ``signals`` entry.
    table : bool
        The log is a table, where a bracket is a character class; in a message
        log a bracket without ``*`` names an element (``velocity[2]``,
        ``velocity[elbow_joint]``), which the reader resolves.

    Returns
    -------
    bool
        True if it holds ``*`` or ``?``, or in a table ``[``.
    """
    return any(c in text for c in ("*?[" if table else "*?"))


@lru_cache(maxsize=256)
def _message_regex(pattern: str) -> re.Pattern[str]:
    """A message log's pattern as fnmatch reads it, but for its brackets, which name
    elements: ``[*]`` is any one element, any other ``[`` is itself."""
    glob = "\0".join(piece.replace("[", "[[]") for piece in pattern.split(ELEMENT))
    return re.compile(translate(glob).replace("\0", r"\[[^\]]*\]"))


def matches(pattern: str, name: str, *, table: bool = True) -> bool:
    """Whether the signal ``name`` is one ``pattern`` names.

    Parameters
    ----------
    pattern : str
        A pattern of the module's syntax.
    name : str
        A column's name, or ``/topic.field.path``.
    table : bool
        Brackets are character classes (a table) or elements (a message log).
        A table's column matches by its name or its name without its unit
        (``objectLeftF?`` is ``objectLeftFx (N)``).

    Returns
    -------
    bool
    """
    if pattern == name:
        return True
    if not table:
        return _message_regex(pattern).match(name) is not None
    return fnmatchcase(name, pattern) or fnmatchcase(without_unit(name), pattern)


def _signals(inv: LogInventory, time: str | None) -> list[tuple[str, str]]:
    """Each signal a pattern can name, with the text it sorts by (elements by their index)."""
    if inv.is_table:
        return [
            (c.name, c.name) for c in inv.columns if c.numeric and not c.is_time and c.name != time
        ]
    out = []
    for topic in inv.topics:
        for f in topic.fields:
            if f.path == "header" or f.path.startswith("header."):
                continue
            base = f"{topic.name}.{f.path}"
            if f.length is None:
                out.append((base, base))
            else:
                out += [(f"{topic.name}.{e}", f"{base}[{k}]") for k, e in enumerate(f.elements())]
    return out


def candidates(inv: LogInventory, *, time: str | None = None) -> list[str]:
    """The signals of a log a pattern can name.

    Parameters
    ----------
    inv : LogInventory
        What the log holds.
    time : str, optional
        A time column asked for by name, left out as the one found by name is.

    Returns
    -------
    list of str
        Numeric columns but the time; or ``/topic.field`` of every numeric
        field (``[name]`` or ``[i]`` for each element of an array, see the
        module text) but ``header.*``.
    """
    return [name for name, _ in _signals(inv, time)]


def expand(
    patterns: Sequence[str], inv: LogInventory, *, time: str | None = None
) -> tuple[list[str], list[str]]:
    """The signals ``patterns`` name in a log, and the patterns that name none.

    Parameters
    ----------
    patterns : sequence of str
        Patterns (:func:`is_pattern`, in the log's syntax) and names.
    inv : LogInventory
        What the log holds.
    time : str, optional
        As :func:`candidates`.

    Returns
    -------
    (list of str, list of str)
        The signals in the order of ``patterns``, each once: a name that is no
        pattern as given, a pattern's signals in natural order (elements by name
        in their message's order); and the patterns that matched nothing. A
        pattern of brackets alone that matches nothing (``position[0]`` of a
        ROS CSV, where the reader knows the name) is kept as a name.
    """
    table = inv.is_table
    signals = _signals(inv, time)
    found: list[str] = []
    unmatched = []
    for pattern in patterns:
        if not is_pattern(pattern, table=table):
            found.append(pattern)
            continue
        hits = sorted(
            (
                (natural_key(key), name)
                for name, key in signals
                if matches(pattern, name, table=table)
            )
        )
        if not hits and not any(c in pattern for c in "*?"):
            found.append(pattern)
        elif not hits:
            unmatched.append(pattern)
        found += [name for _, name in hits]
    return list(dict.fromkeys(found)), unmatched


def listed(names: Iterable[str], limit: int = 12, width: int = 100) -> str:
    """``names`` for a message: the first ``limit`` of them that fit ``width``, and how many more.

    Parameters
    ----------
    names : iterable of str
        Signals a log holds.
    limit : int
        How many to name at most.
    width : int
        Characters the names may take (the first is named whatever its length, cut
        with ``…`` to ``width``), so a message of a log with long topic names fits a
        terminal.

    Returns
    -------
    str
        ``"a, b, c"``, ``"a, b and 3 more"``, or ``"(none)"``.
    """
    names = list(names)
    shown: list[str] = []
    used = 0
    for name in names[:limit]:
        if shown and used + len(name) > width:
            break
        shown.append(cut(name, width))
        used += len(shown[-1]) + 2
    more = len(names) - len(shown)
    return (", ".join(shown) or "(none)") + (f" and {more} more" if more else "")
