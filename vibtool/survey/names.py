"""File names for a survey's timelines, made from a log's path and a signal's name.

The rule (``--timelines DIR``): a timeline is ``DIR/<log>__<signal>.csv``, where
each part is its text with every run of characters other than ASCII letters,
digits, ``.``, ``-`` and ``_`` replaced by one ``_``, runs of ``_`` made one, and
``.``, ``-`` and ``_`` stripped from both ends (so no part is empty, starts with
a dot, is ``..`` or holds a separator). A part longer than :data:`PART_LIMIT`
characters is cut and given 8 hex digits of the SHA-1 of its whole text. Since no
part holds ``__``, the one ``__`` between them tells them apart. Parts that would
repeat (compared without case, for file systems that ignore it) get ``-2``,
``-3``, ... in survey order: the log part across logs, the signal part within a
log. Nothing in a log's content goes into a name, only its path and the signal
names it holds.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable

__all__ = ["PART_LIMIT", "SEPARATOR", "safe_part", "timeline_name", "unique_parts"]

#: Longest part of a name, in characters (a file name is 255 bytes on most systems).
PART_LIMIT = 100
#: Between the log part and the signal part of a timeline's name.
SEPARATOR = "__"

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
_UNDERSCORES = re.compile(r"_{2,}")


def safe_part(text: str, fallback: str = "log") -> str:
    """``text`` (a log's path, a signal's name) as one part of a file name, by the module's
    rule; ``fallback`` when nothing of it is left (``"/"``, ``"..."``).

    >>> safe_part("../logs/robot 1/run.bag"), safe_part("/joint_states.velocity[2]")
    ('logs_robot_1_run.bag', 'joint_states.velocity_2')
    """
    part = _UNDERSCORES.sub("_", _UNSAFE.sub("_", text)).strip("._-") or fallback
    if len(part) > PART_LIMIT:
        digest = hashlib.sha1(text.encode("utf-8", "surrogateescape")).hexdigest()[:8]
        part = f"{part[:PART_LIMIT].rstrip('._-')}-{digest}"
    return part


def unique_parts(texts: Iterable[str], fallback: str = "log") -> list[str]:
    """:func:`safe_part` of each text, those that would repeat (without case) numbered
    after the first."""
    used: set[str] = set()
    parts = []
    for text in texts:
        base = part = safe_part(text, fallback)
        n = 1
        while part.casefold() in used:
            n += 1
            part = f"{base}-{n}"
        used.add(part.casefold())
        parts.append(part)
    return parts


def timeline_name(log_part: str, signal_part: str) -> str:
    """The file name of one timeline, of parts from :func:`unique_parts`."""
    return f"{log_part}{SEPARATOR}{signal_part}.csv"
