"""Atomic output files: a file appears whole or not at all, and nothing is overwritten unasked."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

from ..errors import InputError, arg

__all__ = ["atomic_output", "atomic_outputs", "check_output_path", "format_by_suffix"]


def format_by_suffix(
    path: str | Path, formats: Mapping[str, str], what: str, kind: str | None = None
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
            f"{what} file {str(path)!r}: the suffix {suffix or '(none)'!r} is not a {kind or what} "
            f"format; use {', '.join(formats)}"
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
        If the file exists and ``overwrite`` is false, or its folder does not exist.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise InputError(
            f"output file {str(path)!r} already exists; pass {arg('overwrite', True)} to "
            f"overwrite it"
        )
    if path.is_dir():
        raise InputError(f"output path {str(path)!r} is a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"folder {str(parent)!r} of output file {str(path)!r} does not exist")
    return path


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


@contextlib.contextmanager
def atomic_outputs(
    paths: Mapping[str, str | Path], *, overwrite: bool = False
) -> Iterator[dict[str, Path]]:
    """Yield temporary paths beside ``paths`` (same keys); move them all into place on success.

    On any exception every temporary file is removed and no target is touched,
    so a run that fails half-way leaves none of its outputs behind.

    Parameters
    ----------
    paths : mapping of str to path
        The output files by key, each checked with :func:`check_output_path`.
    overwrite : bool
        Whether existing files may be replaced.

    Returns
    -------
    context manager of dict of str to Path
        Temporary files by the same keys, to write while the block runs.

    Raises
    ------
    InputError
        If a file may not be written (see :func:`check_output_path`) or no
        temporary file can be made beside it.
    """
    targets = {key: check_output_path(path, overwrite=overwrite) for key, path in paths.items()}
    temps: dict[str, Path] = {}
    try:
        for key, target in targets.items():
            temps[key] = _temporary_beside(target)
        yield temps
        for key, target in targets.items():
            os.replace(temps[key], target)
    except BaseException:
        for tmp in temps.values():
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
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
