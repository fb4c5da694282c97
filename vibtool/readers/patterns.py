"""Which signals of a log the patterns of ``--signal`` name (``analyze``, ``survey``, ``compare``)."""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from fnmatch import fnmatchcase, translate
from functools import lru_cache

from ..errors import cut
from ..series.units import without_unit
from .contents import LogInventory

#: The bracket that stands for every element of an array field.
ELEMENT = "[*]"

_DIGITS = re.compile(r"(\d+)")


def natural_key(text: str) -> tuple[tuple[int, int | str], ...]:
    """A sort key that orders the digits in ``text`` as numbers (``f[2]`` before ``f[10]``)."""
    return tuple(
        (0, int(piece)) if i % 2 else (1, piece) for i, piece in enumerate(_DIGITS.split(text))
    )


def is_pattern(text: str, *, table: bool = True) -> bool:
    """Whether ``text`` is matched against the log's signals, not passed to the reader."""
    return any(c in text for c in ("*?[" if table else "*?"))


@lru_cache(maxsize=256)
def _message_regex(pattern: str) -> re.Pattern[str]:
    """A message log's pattern as fnmatch reads it, but for its brackets, which name
    elements: ``[*]`` is any one element, any other ``[`` is itself."""
    glob = "\0".join(piece.replace("[", "[[]") for piece in pattern.split(ELEMENT))
    return re.compile(translate(glob).replace("\0", r"\[[^\]]*\]"))


def matches(pattern: str, name: str, *, table: bool = True) -> bool:
    """Whether the signal ``name`` is one ``pattern`` names."""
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
    """The signals of a log a pattern can name."""
    return [name for name, _ in _signals(inv, time)]


def expand(
    patterns: Sequence[str], inv: LogInventory, *, time: str | None = None
) -> tuple[list[str], list[str]]:
    """The signals ``patterns`` name in a log, and the patterns that name none."""
    table = inv.is_table
    signals = _signals(inv, time)
    found: list[str] = []
    unmatched = []
    for pattern in patterns:
        named = is_pattern(pattern, table=table)
        hits = [
            (natural_key(k), n) for n, k in signals if named and matches(pattern, n, table=table)
        ]
        if hits:
            found += [name for _, name in sorted(hits)]
        elif named and any(c in pattern for c in "*?"):
            unmatched.append(pattern)
        else:  # a name, or a table's bracket naming no column: the reader says what is wrong
            found.append(pattern)
    return list(dict.fromkeys(found)), unmatched


def listed(names: Iterable[str], limit: int = 12, width: int = 100) -> str:
    """``names`` for a message: the first ``limit`` of them that fit ``width``, and how many more."""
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
