"""Which files a test makes this process open: an audit hook, registered once per process."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

_WATCHED: list[tuple[str, list[str]]] = []


def _audit(event: str, args: tuple) -> None:
    if not _WATCHED or event not in ("open", "sqlite3.connect"):
        return
    name = str(args[0]) if args else ""
    prefix, seen = _WATCHED[-1]
    if name.startswith(prefix):
        seen.append(f"{event} {Path(name).name}")


sys.addaudithook(_audit)


@contextmanager
def opens(folder: Path) -> Iterator[list[str]]:
    """The files under ``folder`` this process opens (and the databases it connects to)."""
    seen: list[str] = []
    _WATCHED.append((str(folder), seen))
    try:
        yield seen
    finally:
        _WATCHED.pop()


def fresh_copy(log: Path, to: Path) -> Path:
    """A copy of ``log`` (file or bag folder) in the new folder ``to``: a new path, so
    nothing read before is cached for it."""
    to.mkdir(parents=True)
    target = to / log.name
    if log.is_dir():
        shutil.copytree(log, target)
    else:
        shutil.copy(log, target)
    return target
