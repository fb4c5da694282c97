"""Which logs a survey reads: every log under the paths it is given (docs/survey.md, "Which
logs"); a glob that matches nothing, or a folder without logs, is a :class:`FoundLog` error."""

from __future__ import annotations

import glob
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..errors import quote
from ..readers import readers
from ..readers.patterns import natural_key

__all__ = ["FoundLog", "find_logs"]


@dataclass(frozen=True)
class FoundLog:
    """A log's path as found (relative stays relative), or a path and why it gave no log."""

    path: str
    error: str | None = None


def _a_folder(path: Path) -> bool:
    # a name the file system will not look up (too long) is read as a file: its reader says why
    try:
        return path.is_dir()
    except OSError:
        return False


def _is_log_folder(path: Path, markers: tuple[str, ...]) -> bool:
    return path.is_dir() and any((path / m).is_file() for m in markers)


def _walk(root: Path, suffixes: tuple[str, ...], markers: tuple[str, ...]) -> Iterator[Path]:
    for folder, dirs, files in os.walk(root):
        here = Path(folder)
        dirs[:] = sorted((d for d in dirs if not d.startswith(".")), key=natural_key)
        for d in list(dirs):
            if _is_log_folder(here / d, markers):
                dirs.remove(d)  # a bag's files are the bag: not logs of their own
                yield here / d
        for name in files:
            path = here / name
            if not name.startswith(".") and path.suffix.lower() in suffixes and path.is_file():
                yield path


def _none_under(path: str, suffixes: tuple[str, ...], markers: tuple[str, ...]) -> str:
    return (
        f"no log in folder {quote(path)}: logs are files named *{', *'.join(suffixes)} "
        f"or folders holding {' or '.join(markers) or 'a log'}"
    )


def _matched(pattern: str, markers: tuple[str, ...]) -> list[Path]:
    """What a glob matches, a file in a bag folder standing for the folder."""
    out = []
    for match in sorted(glob.glob(pattern, recursive=True), key=natural_key):
        path = Path(match)
        if path.name.startswith("."):
            continue
        if not path.is_dir() and _is_log_folder(path.parent, markers):
            path = path.parent
        out.append(path)
    return out


def find_logs(paths: Iterable[str | Path], *, exclude: Iterable[str | Path] = ()) -> list[FoundLog]:
    """Every log under ``paths`` (files, log folders, folders to search, globs) but those
    ``exclude`` names, each once (by its real path), in natural order."""
    own = readers()
    suffixes = tuple(dict.fromkeys(s for r in own for s in r.suffixes))
    markers = tuple(r.folder_marker for r in own if r.folder_marker)
    skip = {os.path.realpath(p) for p in exclude}
    seen: set[str] = set()
    found: list[FoundLog] = []

    def add(path: Path) -> None:
        real = os.path.realpath(path)
        if real not in seen and real not in skip:
            seen.add(real)
            found.append(FoundLog(str(path)))

    for given in map(str, paths):
        path = Path(given)
        targets = [path]
        if not os.path.lexists(given) and any(c in given for c in "*?["):
            targets = _matched(given, markers)
            if not targets:
                found.append(FoundLog(given, f"no file or folder matches {quote(given)}"))
        for target in targets:
            if not _a_folder(target) or _is_log_folder(target, markers):
                add(target)  # a file, a log folder, or a path the reader will say is missing
                continue
            if os.path.realpath(target) in skip:
                continue
            logs = [p for p in _walk(target, suffixes, markers) if os.path.realpath(p) not in skip]
            if not logs and target == path:
                found.append(FoundLog(given, _none_under(given, suffixes, markers)))
            for log in logs:
                add(log)
    return sorted(found, key=lambda f: natural_key(f.path))
