"""The reader protocol and what the table readers share.

A reader turns one log format into a :class:`~vibtool.timeseries.Signal`.
Tabular formats (CSV, Parquet) only need :meth:`Reader.read_table`; they get
``read_signal`` from :class:`TableReader`. Message-based formats (bags, MCAP)
implement ``read_signal`` themselves and may refuse ``read_table``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, Protocol, runtime_checkable

from ..errors import InputError
from ..series.timeseries import Signal, SignalRequest, signal_from_frame

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["STDIN_NAME", "Reader", "TableReader", "read_bytes", "source_name"]

#: How standard input is called in messages and in :attr:`Signal.source`.
STDIN_NAME = "<stdin>"


@runtime_checkable
class Reader(Protocol):
    """One log format.

    Attributes
    ----------
    name : str
        Short format name shown to users, e.g. ``"csv"``.
    suffixes : tuple of str
        Lower-case file suffixes with the dot, used when :meth:`sniff` says no.
    """

    name: str
    suffixes: tuple[str, ...]

    def sniff(self, head: bytes) -> bool:
        """Return True if ``head``, the first bytes of a file, look like this format."""
        ...

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Read the whole log as a table, one row per sample."""
        ...

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the one signal ``request`` asks for."""
        ...


def source_name(source: Path | BinaryIO | str) -> str:
    """The name of ``source`` for messages: the path as given, or ``"<stdin>"``."""
    if isinstance(source, str | Path):
        return str(source)
    name = getattr(source, "name", None)
    # sys.stdin.buffer is called "<stdin>"; BytesIO and pipes have no useful name.
    return name if isinstance(name, str) and name else STDIN_NAME


def read_bytes(source: Path | BinaryIO) -> bytes:
    """All bytes of ``source``.

    Raises
    ------
    InputError
        If the file cannot be read (the message names it and says why).
    """
    try:
        if isinstance(source, str | Path):
            return Path(source).read_bytes()
        return source.read()
    except OSError as exc:
        raise InputError(f"cannot read {source_name(source)}: {exc.strerror or exc}") from exc


class TableReader:
    """Base for readers of tabular formats: ``read_signal`` via ``read_table``."""

    name: str = ""
    suffixes: tuple[str, ...] = ()

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:  # pragma: no cover
        """Read the whole log as a table; subclasses implement this."""
        raise NotImplementedError

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the table, then pick and check the signal (see ``signal_from_frame``)."""
        return signal_from_frame(self.read_table(source), request, source=source_name(source))

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} {', '.join(self.suffixes)}>"
