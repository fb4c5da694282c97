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

__all__ = [
    "BAG_MARKER",
    "atomic_output",
    "atomic_outputs",
    "check_output_folder",
    "check_output_path",
    "format_by_suffix",
]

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
    """The format that ``path``'s suffix names in ``formats`` (suffix → format).

    ``what`` names the file in the message (``"plot"``) and ``kind`` its formats
    (``"figure"``; ``what`` by default).

    Parameters
    ----------
    path : str or Path
        The file.
    formats : mapping of str to str
        Format by lower-case suffix with the dot.
    what : str
        The file's role, for the message.
    kind : str, optional
        What its formats are called, for the message.
    also : str
        What else may be given, after the suffixes in the message (``", or a folder"``).

    Returns
    -------
    str
        The format.

    Raises
    ------
    InputError
        For any other suffix; the message names the ``what`` file and the suffixes.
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
    """Return ``path`` after checking it can be written without clobbering anything.

    Parameters
    ----------
    path : str or Path
        The output file.
    overwrite : bool
        Whether an existing file may be replaced.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        If the file exists and ``overwrite`` is false, it is not a regular file (a
        device such as ``/dev/null``, a FIFO: moving a file there would replace it),
        its folder does not exist, or the file system refuses its name (too long).
    """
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
    """Refuse a device (/dev/null), a FIFO or a socket as an output path.

    The output is written beside it and moved onto it, which would replace it
    (as root, /dev/null itself) rather than write into it.
    """
    if path.exists() and not (path.is_file() or path.is_dir()):
        raise InputError(
            f"output path {quote(str(path), PATH_LIMIT)} is not a regular file but a {_kind(path)}; vibtool "
            f"writes a new file and moves it there: name a regular file, or leave the option "
            f"out and redirect standard output"
        )


def _kind(path: Path) -> str:
    """What a path that is neither a file nor a folder is, for a message."""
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
    """Refuse a path the file system will not look up (a name too long, a loop of links).

    ``Path.exists`` and ``is_dir`` raise for these (``ENAMETOOLONG``) rather than
    answering; a path that is merely missing is for the caller to judge.
    """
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
    """Return ``path`` after checking a folder output (a ROS 2 bag) may be made there.

    Parameters
    ----------
    path : str or Path
        The folder to create.
    overwrite : bool
        Whether an existing ROS 2 bag folder may be replaced.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        If something exists there (unless ``overwrite`` and it is a bag's
        folder), the folder that would hold it does not exist, or the file
        system refuses its name (too long).
    """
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

    On any exception every temporary file is removed and no target is touched,
    so a run that fails half-way leaves none of its outputs behind.

    Parameters
    ----------
    paths : mapping of str to path
        The outputs by key, each checked with :func:`check_output_path` (or
        :func:`check_output_folder`).
    overwrite : bool
        Whether existing files (and bag folders) may be replaced.
    folders : collection of str
        The keys whose outputs are folders: their temporary path does not exist
        yet (the writer creates the folder there, e.g. rosbags' writer).

    Returns
    -------
    context manager of dict of str to Path
        Temporary paths by the same keys, to write while the block runs.

    Raises
    ------
    InputError
        If an output may not be written (see :func:`check_output_path`) or no
        temporary file can be made beside it.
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
    """Yield a temporary path beside ``path``; move it into place only on success.

    On any exception the temporary file is removed and ``path`` is untouched.

    Parameters
    ----------
    path : str or Path
        The output file.
    overwrite : bool
        Whether an existing file may be replaced.

    Returns
    -------
    context manager of Path
        The temporary file to write while the block runs.

    Raises
    ------
    InputError
        As :func:`atomic_outputs`.
    """
    with atomic_outputs({"out": path}, overwrite=overwrite) as temps:
        yield temps["out"]
