"""Which signals of a log the patterns of ``--signal`` name (``analyze``, ``survey``, ``compare``).

A pattern without ``*`` or ``?`` (in a table: nor ``[``) is a signal as
``analyze --signal`` takes it (a column's name or 1-based position,
``/topic.field.path``, ``/joint_states.velocity[elbow_joint]``) and goes to the
reader as it is. Any other pattern is matched against what the log holds
(:func:`vibtool.readers.inventory.inventory`), case-sensitively, as
:func:`fnmatch.fnmatchcase` matches:

* in a table (CSV, Parquet), against the numeric columns but the time column:
  ``F?`` is ``Fx``, ``Fy``, ``Fz``; ``F[xy]`` is ``Fx`` and ``Fy``; a pattern
  equal to a column's name is that column;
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

from ..errors import cut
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


def _class_end(pattern: str, start: int) -> int:
    """Where the class opened by the ``[`` at ``start`` closes, or -1: as fnmatch, a ``]``
    first in it (after a ``!``) is one of its characters, not its end."""
    j = start + 1
    j += pattern.startswith("!", j)
    j += pattern.startswith("]", j)
    return pattern.find("]", j)


def _class(body: str) -> str:
    """A character class of fnmatch's (``body`` between the brackets) as a regex.

    Each character is escaped; ``a-z`` stays a range and a reversed one (``z-a``)
    matches nothing, as in fnmatch. A class left empty matches no character (or,
    negated, any).
    """
    negate = body.startswith("!")
    chars = body[1:] if negate else body
    parts, k = [], 0
    while k < len(chars):
        if k + 2 < len(chars) and chars[k + 1] == "-":
            low, high = chars[k], chars[k + 2]
            if low <= high:
                parts.append(f"{re.escape(low)}-{re.escape(high)}")
            k += 3
        else:
            parts.append(re.escape(chars[k]))
            k += 1
    if not parts:
        return "." if negate else "(?!)"
    return f"[{'^' if negate else ''}{''.join(parts)}]"


def _regex(pattern: str, *, table: bool) -> re.Pattern[str]:
    """``pattern`` as a regular expression (fnmatch's syntax, and ``[*]`` in messages)."""
    out, i = [], 0
    while i < len(pattern):
        c = pattern[i]
        if not table and pattern.startswith(ELEMENT, i):
            out.append(r"\[[^\]]*\]")
            i += len(ELEMENT)
        elif c == "*":
            out.append(".*")
            i += 1
        elif c == "?":
            out.append(".")
            i += 1
        elif c == "[" and table and (end := _class_end(pattern, i)) > 0:
            out.append(_class(pattern[i + 1 : end]))
            i = end + 1
        else:
            out.append(re.escape(c))
            i += 1
    return re.compile("".join(out), re.DOTALL)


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

    Returns
    -------
    bool
    """
    return pattern == name or _regex(pattern, table=table).fullmatch(name) is not None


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
