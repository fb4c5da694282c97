"""A log file read only where it holds the bytes: the base of the framing checks.

:mod:`~vibtool.readers.messages.bag1frame` and
:mod:`~vibtool.readers.messages.mcapframe` walk a file's records by the
lengths and positions it declares; :class:`BoundedFile` reads each piece only
after checking the file holds it, so a damaged length is an error saying what
the file says and how large it is, never a read of gigabytes.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, ClassVar, TypeVar

from ..base import DamagedLogError

__all__ = ["BoundedFile", "bounded"]

_F = TypeVar("_F", bound="BoundedFile")


class BoundedFile:
    """An open log whose reads are checked against its size; errors name it.

    Attributes
    ----------
    advice : str
        What an error about the format's framing ends with (how to repair it).
    """

    advice: ClassVar[str] = "the file is damaged"

    def __init__(self, handle: BinaryIO, name: str, size: int) -> None:
        self.handle, self.name, self.size = handle, name, size

    def fail(self, what: str) -> DamagedLogError:
        """The error for the damage ``what``, naming the file and the repair."""
        return DamagedLogError(f"cannot read {self.name}: {what}; {self.advice}")

    def read(self, pos: int, size: int, what: str, end: int | None = None) -> bytes:
        """``size`` bytes at ``pos``, after checking they lie before ``end`` (the file's end)."""
        end = self.size if end is None else end
        if pos < 0 or pos + size > end:
            raise self.fail(
                f"the file says {what} at byte {pos} is {size} bytes, more than the "
                f"{max(end - pos, 0)} left of its {self.size}"
            )
        self.handle.seek(pos)
        return self.handle.read(size)


@contextmanager
def bounded(path: Path, kind: type[_F]) -> Iterator[_F]:
    """``path`` open as a ``kind`` of :class:`BoundedFile`.

    Parameters
    ----------
    path : Path
        The log.
    kind : type
        The :class:`BoundedFile` subclass of its format.

    Yields
    ------
    BoundedFile

    Raises
    ------
    DamagedLogError
        If the file cannot be read (the message says why).
    """
    try:
        with path.open("rb") as handle:
            size = handle.seek(0, os.SEEK_END)
            handle.seek(0)
            yield kind(handle, str(path), size)
    except OSError as exc:
        raise DamagedLogError(f"cannot read {path}: {exc.strerror or exc}") from exc
