"""Atomic output files: a file (or a ROS 2 bag's folder) appears whole or not at all, and
nothing is overwritten unasked; an existing folder is replaced only if it is a bag's."""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from collections.abc import Collection, Iterator, Mapping
from pathlib import Path

from ..errors import InputError, arg, quote

#: Characters of a path a message quotes before cutting it (its start says which it is).
PATH_LIMIT = 120
#: The file that makes a folder a ROS 2 bag (and so replaceable with ``overwrite``).
BAG_MARKER = "metadata.yaml"
_SPECIAL = (
    (stat.S_ISCHR, "character device"),
    (stat.S_ISBLK, "block device"),
    (stat.S_ISFIFO, "named pipe (FIFO)"),
    (stat.S_ISSOCK, "socket"),
)


def _quoted(path: Path | str) -> str:
    return quote(str(path), PATH_LIMIT)


def format_by_suffix(
    path: str | Path,
    formats: Mapping[str, str],
    what: str,
    kind: str | None = None,
    *,
    also: str = "",
) -> str:
    """The format that ``path``'s suffix names in ``formats``, else InputError naming the file
    as ``what`` (``"plot"``), its formats as ``kind`` and ``also`` what else may be given."""
    suffix = Path(path).suffix.lower()
    try:
        return formats[suffix]
    except KeyError:
        raise InputError(
            f"{what} file {_quoted(path)}: the suffix {suffix or '(none)'!r} is not a "
            f"{kind or what} format; use {', '.join(formats)}{also}"
        ) from None


def check_output(path: str | Path, *, overwrite: bool = False, folder: bool = False) -> Path:
    """``path``, checked for a file (or a ROS 2 bag's ``folder``): nothing is there (unless
    ``overwrite``, and for a folder a bag's), it is no device, FIFO or socket (moved onto, the
    output would replace it: as root, /dev/null itself), its folder exists and the file
    system takes its name (``Path.exists`` raises for one too long); else InputError."""
    path = Path(path)
    what = "output folder" if folder else "output file"
    try:
        os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:
        raise InputError(f"{what} {quote(str(path))}: {exc.strerror or exc}") from None
    if path.exists() and not (path.is_file() or path.is_dir()):
        mode = path.stat().st_mode
        kind = next((name for test, name in _SPECIAL if test(mode)), "special file")
        raise InputError(
            f"output path {_quoted(path)} is not a regular file but a {kind}; vibtool writes a "
            "new file and moves it there: name a regular file, or leave the option out and "
            "redirect standard output"
        )
    if folder and (path.is_symlink() or (path.exists() and not path.is_dir())):
        raise InputError(
            f"output path {_quoted(path)} would be a ROS 2 bag, which is a folder (the path "
            "has no suffix, or ends in /), but it is a file: choose a new path, or name "
            "the format with a suffix (result.csv) or --format"
        )
    if path.exists() and not overwrite:
        raise InputError(
            f"{what} {_quoted(path)} already exists; pass {arg('overwrite', True)} to "
            f"{'replace' if folder else 'overwrite'} it"
        )
    if folder and path.exists() and not (path / BAG_MARKER).is_file():
        raise InputError(
            f"output folder {_quoted(path)} exists and is not a ROS 2 bag (it has no "
            f"{BAG_MARKER}); vibtool replaces only a bag's folder: choose a new path"
        )
    if not folder and path.is_dir():
        raise InputError(f"output path {_quoted(path)} is a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        where = "output" if folder else "output file"
        raise InputError(f"folder {_quoted(parent)} of {where} {_quoted(path)} does not exist")
    return path


def _temporary_beside(path: Path, folder: bool) -> Path:
    """A new temporary file beside ``path``, or for a folder output the path ``path``'s name
    in a new temporary folder (so what the writer makes inside it is named right too)."""
    make = tempfile.mkdtemp if folder else tempfile.mkstemp
    try:
        made = make(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write in {str(path.parent)!r}: {exc.strerror}") from None
    umask = os.umask(0)
    os.umask(umask)
    # mkstemp and mkdtemp are owner-only; give the permissions open() and mkdir() would
    if isinstance(made, str):
        os.chmod(made, 0o777 & ~umask)
        return Path(made) / path.name
    fd, name = made
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    return Path(name)


@contextlib.contextmanager
def atomic_outputs(
    paths: Mapping[str, str | Path], *, overwrite: bool = False, folders: Collection[str] = ()
) -> Iterator[dict[str, Path]]:
    """Yield temporary paths beside ``paths`` (same keys), moved into place on success, all
    removed on any exception; a key in ``folders`` gets a path its writer makes the folder at."""
    targets = {
        key: check_output(p, overwrite=overwrite, folder=key in folders) for key, p in paths.items()
    }
    temps: dict[str, Path] = {}
    try:
        for key, target in targets.items():
            temps[key] = _temporary_beside(target, key in folders)
        yield temps
        for key, target in targets.items():
            if key not in folders:
                os.replace(temps[key], target)
                continue
            if target.exists():  # the old bag goes into the holder, removed with it
                os.rename(target, temps[key].parent / f"{target.name}.old")
            os.rename(temps[key], target)
            shutil.rmtree(temps[key].parent, ignore_errors=True)
    except BaseException:
        for key, temp in temps.items():
            if key in folders:
                shutil.rmtree(temp.parent, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    temp.unlink()
        raise


@contextlib.contextmanager
def atomic_output(path: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """:func:`atomic_outputs` of one file."""
    with atomic_outputs({"out": path}, overwrite=overwrite) as temps:
        yield temps["out"]
