"""Log readers: pick a reader for a file and read one signal from it.

Readers are tried newest-registered first, so a later :func:`register` can
replace a built-in. A file's content decides first (each reader's ``sniff`` of
its first bytes), then its suffix. ``"-"`` reads CSV (or Parquet, by content)
from standard input. A folder is a ROS 2 bag when it holds ``metadata.yaml``
(read by the ``rosbag2`` reader); other folders are refused.
"""

from __future__ import annotations

import io
import sys
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from ..errors import InputError
from ..series.timeseries import Signal, SignalRequest
from .base import STDIN_NAME, Reader, TableReader
from .csv import CsvReader
from .mcap import McapReader
from .parquet import ParquetReader
from .rosbag1 import Rosbag1Reader
from .rosbag2 import Rosbag2Reader, is_bag_folder

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "HEAD_BYTES",
    "MESSAGE_FORMATS",
    "format_of",
    "is_message_log",
    "open_input",
    "Reader",
    "TableReader",
    "read_signal",
    "read_table",
    "reader_for",
    "readers",
    "register",
]

#: How many leading bytes readers get to sniff.
HEAD_BYTES = 4096

_READERS: list[Reader] = []

#: Readers of message logs (bags, MCAP): no ``read_table``, no ``--stream``.
MESSAGE_FORMATS = ("rosbag1", "rosbag2", "mcap")


def register(reader: Reader) -> None:
    """Add ``reader``, replacing any reader of the same name; it is tried first."""
    _READERS[:] = [r for r in _READERS if r.name != reader.name]
    _READERS.insert(0, reader)


def readers() -> tuple[Reader, ...]:
    """The registered readers in the order they are tried."""
    return tuple(_READERS)


def _known_formats() -> str:
    return "; ".join(f"{r.name} ({', '.join(r.suffixes)})" for r in _READERS)


def reader_for(path: Path, head: bytes) -> Reader:
    """Choose the reader for ``path`` whose first bytes are ``head``.

    Content wins over the name: the first reader whose ``sniff(head)`` is true,
    else the first that lists ``path``'s suffix.

    Raises
    ------
    InputError
        If no reader fits; the message lists the known formats.
    """
    for reader in _READERS:
        if reader.sniff(head):
            return reader
    suffix = Path(path).suffix.lower()
    for reader in _READERS:
        if suffix in reader.suffixes:
            return reader
    raise InputError(
        f"cannot tell the format of {str(path)!r} from its content or its suffix "
        f"{suffix or '(none)'!r}; known formats: {_known_formats()}"
    )


def _check_file(path: Path) -> bytes:
    """Return the head of ``path`` after checking it is a readable, non-empty file."""
    if not path.exists():
        raise InputError(f"file {str(path)!r} does not exist; check the path")
    if path.is_dir():
        raise InputError(
            f"{str(path)!r} is a directory without metadata.yaml, so not a ROS 2 bag; "
            f"pass a log file or a ROS 2 bag folder"
        )
    try:
        with path.open("rb") as handle:
            head = handle.read(HEAD_BYTES)
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    if not head:
        raise InputError(f"{str(path)!r} is empty")
    return head


def open_input(source: str | Path) -> BinaryIO:
    """Open a log for reading as bytes, with the same checks and messages as :func:`read_signal`.

    ``"-"`` is standard input (not checked: it may not have arrived yet).
    """
    if str(source) == "-":
        return sys.stdin.buffer
    path = Path(source)
    if is_message_log(path):
        raise InputError(
            f"{str(path)!r} is a bag or MCAP file; --stream reads CSV only. Run without "
            f"--stream: bags and MCAP are read one topic at a time with bounded memory"
        )
    return path.open("rb")


def is_message_log(path: Path) -> bool:
    """True if ``path`` is a bag folder, or a file that a message-log reader claims.

    Raises
    ------
    InputError
        If ``path`` is missing, empty, unreadable or a folder that is no bag.
    """
    if is_bag_folder(path):
        return True
    head = _check_file(path)
    try:
        return reader_for(path, head).name in MESSAGE_FORMATS
    except InputError:
        return False  # of no known format: the CSV reader says what is wrong with it


def format_of(source: str | Path) -> str:
    """The name of the reader for ``source`` (``"-"``: ``"csv"``, as piped data is CSV).

    Raises
    ------
    InputError
        If ``source`` is missing, empty, unreadable, of unknown format, or a
        folder that is no ROS 2 bag.
    """
    if str(source) == "-":
        return "csv"
    path = Path(source)
    if is_bag_folder(path):
        return "rosbag2"
    return reader_for(path, _check_file(path)).name


def _stdin() -> tuple[BinaryIO, Reader]:
    data = sys.stdin.buffer.read()
    if not data:
        raise InputError(f"{STDIN_NAME} is empty; pipe a CSV log in or pass a file name")
    head = data[:HEAD_BYTES]
    # Piped data has no suffix, so content decides and text means CSV.
    reader = next((r for r in _READERS if r.sniff(head)), None) or _by_name("csv")
    return io.BytesIO(data), reader


def _by_name(name: str) -> Reader:
    return next(r for r in _READERS if r.name == name)


def _open(source: str | Path) -> tuple[Path | BinaryIO, Reader]:
    if str(source) == "-":
        return _stdin()
    path = Path(source)
    if is_bag_folder(path):
        return path, _by_name("rosbag2")
    return path, reader_for(path, _check_file(path))


def read_signal(source: str | Path, request: SignalRequest) -> Signal:
    """Read the signal ``request`` asks for from a log file (``"-"``: standard input).

    Parameters
    ----------
    source : str or Path
        Log file, or ``"-"`` for CSV on standard input.
    request : SignalRequest
        Columns and cleaning options.

    Returns
    -------
    Signal

    Raises
    ------
    InputError
        If the file is missing, a directory, empty, of unknown format, or the
        columns asked for do not exist.
    DataError
        If the samples are unusable (see :func:`vibtool.timeseries.signal_from_frame`).
    """
    handle, reader = _open(source)
    return reader.read_signal(handle, request)


def read_table(source: str | Path) -> pd.DataFrame:
    """Read a tabular log (``"-"``: standard input) into a DataFrame.

    Raises
    ------
    InputError
        As :func:`read_signal`; a header-only file gives a table with no rows.
    """
    handle, reader = _open(source)
    return reader.read_table(handle)


register(CsvReader())
register(ParquetReader())
register(Rosbag1Reader())
register(Rosbag2Reader())
register(McapReader())
