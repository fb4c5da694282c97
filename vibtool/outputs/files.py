"""Atomic output files: a file appears whole or not at all, and nothing is overwritten unasked.

A folder output (a ROS 2 bag) is atomic the same way: it is written inside a
temporary folder beside its place and renamed into place when whole. An
existing folder is replaced (with ``overwrite``) only if it is a ROS 2 bag
(it holds ``metadata.yaml``): no other folder is ever deleted.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from collections.abc import Collection, Iterator, Mapping
from pathlib import Path

from ..errors import InputError, arg, quote

#: Characters of a path a message quotes before cutting it (a path of 300 characters
#: would not fit a terminal line; its start says which it is).
PATH_LIMIT = 120

#: The file that makes a folder a ROS 2 bag (and so replaceable with ``overwrite``).
BAG_MARKER = "metadata.yaml"


def format_by_suffix(
    path: str | Path,
    formats: Mapping[str, str],
    what: str,
    kind: str | None = None,
    *,
    also: str = "",
) -> str:
    """The format that ``path``'s suffix names in ``formats`` (suffix → format), else InputError.

    ``what`` names the file in the message (``"plot"``), ``kind`` its formats
    (``"figure"``; ``what`` by default), ``also`` what else may be given.
    """
    suffix = Path(path).suffix.lower()
    try:
        return formats[suffix]
    except KeyError:
        raise InputError(
            f"{what} file {quote(str(path), PATH_LIMIT)}: the suffix {suffix or '(none)'!r} is not a {kind or what} "
            f"format; use {', '.join(formats)}{also}"
        ) from None


def check_output_path(path: str | Path, *, overwrite: bool = False) -> Path:
    """``path``, checked: it does not exist (unless ``overwrite``), it is no device or FIFO
    (moving a file there would replace it), its folder exists, and its name is allowed."""
    path = Path(path)
    _name_allowed(path, "output file")
    _not_special(path)
    if path.exists() and not overwrite:
        raise InputError(
            f"output file {quote(str(path), PATH_LIMIT)} already exists; pass {arg('overwrite', True)} to "
            f"overwrite it"
        )
    if path.is_dir():
        raise InputError(f"output path {quote(str(path), PATH_LIMIT)} is a directory")
    return _in_a_folder(path, "output file")


def _not_special(path: Path) -> None:
    """Refuse a device (/dev/null), a FIFO or a socket: the output, written beside it and
    moved onto it, would replace it (as root, /dev/null itself)."""
    if path.exists() and not (path.is_file() or path.is_dir()):
        raise InputError(
            f"output path {quote(str(path), PATH_LIMIT)} is not a regular file but a {_kind(path)}; vibtool "
            f"writes a new file and moves it there: name a regular file, or leave the option "
            f"out and redirect standard output"
        )


def _kind(path: Path) -> str:
    mode = path.stat().st_mode
    for test, kind in (
        (stat.S_ISCHR, "character device"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISFIFO, "named pipe (FIFO)"),
        (stat.S_ISSOCK, "socket"),
    ):
        if test(mode):
            return kind
    return "special file"


def _name_allowed(path: Path, what: str) -> None:
    """Refuse a path the file system will not look up (a name too long, a loop of links),
    for which ``Path.exists`` raises rather than answers."""
    try:
        os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as exc:
        raise InputError(f"{what} {quote(str(path))}: {exc.strerror or exc}") from None


def _in_a_folder(path: Path, what: str) -> Path:
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(
            f"folder {quote(str(parent), PATH_LIMIT)} of {what} {quote(str(path), PATH_LIMIT)} does not exist"
        )
    return path


def check_output_folder(path: str | Path, *, overwrite: bool = False) -> Path:
    """``path``, checked for a folder output (a ROS 2 bag): nothing is there (unless
    ``overwrite`` and it is a bag's folder), its folder exists, its name is allowed."""
    path = Path(path)
    _name_allowed(path, "output folder")
    _not_special(path)
    if path.exists() or path.is_symlink():
        if not path.is_dir() or path.is_symlink():
            raise InputError(
                f"output path {quote(str(path), PATH_LIMIT)} would be a ROS 2 bag, which is a folder (the path "
                "has no suffix, or ends in /), but it is a file: choose a new path, or name "
                "the format with a suffix (result.csv) or --format"
            )
        if not overwrite:
            raise InputError(
                f"output folder {quote(str(path), PATH_LIMIT)} already exists; pass {arg('overwrite', True)} to "
                f"replace it"
            )
        if not (path / BAG_MARKER).is_file():
            raise InputError(
                f"output folder {quote(str(path), PATH_LIMIT)} exists and is not a ROS 2 bag (it has no "
                f"{BAG_MARKER}); vibtool replaces only a bag's folder: choose a new path"
            )
    return _in_a_folder(path, "output")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _temporary_beside(path: Path) -> Path:
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write in {str(path.parent)!r}: {exc.strerror}") from None
    # mkstemp makes the file owner-only; give it the permissions open() would have
    os.fchmod(fd, 0o666 & ~_umask())
    os.close(fd)
    return Path(tmp)


def _folder_beside(path: Path) -> Path:
    """A new temporary folder beside ``path``; the output is made inside it, named as ``path``."""
    try:
        holder = tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:
        raise InputError(f"cannot write in {str(path.parent)!r}: {exc.strerror}") from None
    os.chmod(holder, 0o777 & ~_umask())
    # named as the target, so what is inside it (a bag's own file) is named right too
    return Path(holder) / path.name


def _move_folder(temp: Path, target: Path) -> None:
    """Rename the finished folder ``temp`` to ``target``; a bag already there goes into
    ``temp``'s holder, which the caller removes."""
    if target.exists():
        os.rename(target, temp.parent / f"{target.name}.old")  # same file system
    os.rename(temp, target)


def _remove_temporary(temp: Path, folder: bool) -> None:
    if folder:
        shutil.rmtree(temp.parent, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            temp.unlink()


@contextlib.contextmanager
def atomic_outputs(
    paths: Mapping[str, str | Path],
    *,
    overwrite: bool = False,
    folders: Collection[str] = (),
) -> Iterator[dict[str, Path]]:
    """Yield temporary paths beside ``paths`` (same keys); move them all into place on success.

    On any exception every temporary file is removed and no target is touched.
    The temporary path of a key in ``folders`` does not exist yet: the writer
    creates the folder there (rosbags' writer does).
    """
    targets = {
        key: (check_output_folder if key in folders else check_output_path)(
            path, overwrite=overwrite
        )
        for key, path in paths.items()
    }
    temps: dict[str, Path] = {}
    try:
        for key, target in targets.items():
            temps[key] = (_folder_beside if key in folders else _temporary_beside)(target)
        yield temps
        for key, target in targets.items():
            if key in folders:
                _move_folder(temps[key], target)
                shutil.rmtree(temps[key].parent, ignore_errors=True)
            else:
                os.replace(temps[key], target)
    except BaseException:
        for key, tmp in temps.items():
            _remove_temporary(tmp, key in folders)
        raise


@contextlib.contextmanager
def atomic_output(path: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """:func:`atomic_outputs` of one file."""
    with atomic_outputs({"out": path}, overwrite=overwrite) as temps:
        yield temps["out"]
