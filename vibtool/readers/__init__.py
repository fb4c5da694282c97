"""Log readers: the registry that picks a reader for a log, and reads, lists or streams it.

A new format is one :class:`~vibtool.readers.base.BaseReader` and one :func:`register` call.
A log's content picks its reader (CSV, which takes any text, last), then a file cut off in a
reader's magic, then the suffix or folder marker; ``--ros2-csv`` reads CSV content as
``ros2 topic echo --csv`` output."""

from __future__ import annotations

import importlib
import io
import sys
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, BinaryIO, cast

from ..errors import InputError, VibtoolWarning, quote
from ..series.request import Signal, SignalRequest
from .base import STDIN_NAME, BaseReader, SignalOutcome, SignalStream, say, signals_of
from .contents import LogInventory
from .messages import DECLARED, Declared
from .messages.files import keep_open, read_head
from .tabular.csv import CsvReader
from .tabular.parquet import ParquetReader
from .tabular.ros2_csv import Ros2CsvReader

__all__ = ["SignalOutcome", "inventory", "read_signal", "read_signal_outcomes", "read_signals"]

#: How many leading bytes readers get to sniff.
HEAD_BYTES = 4096
#: Bytes of a magic a file must hold to be taken for a truncated file of that format
#: without the format's suffix (fewer could be the start of anything).
_CUT_MAGIC = 4

_READERS: list[BaseReader] = []
_CSV = CsvReader()
_ROS2_CSV = Ros2CsvReader()


def register(reader: BaseReader) -> None:
    """Add ``reader``, replacing any reader of the same name; it is tried first."""
    _READERS[:] = [r for r in _READERS if r.name != reader.name]
    _READERS.insert(0, reader)


def readers() -> tuple[BaseReader, ...]:
    """The registered readers in the order they are tried."""
    return tuple(_READERS)


def reader_for(path: Path, head: bytes, default: BaseReader | None = None) -> BaseReader:
    """The reader of the file ``path`` whose first bytes are ``head``: by content, else by
    suffix, else ``default``; InputError listing the known formats if none."""
    suffix = path.suffix.lower()
    found = _by_content(head, suffix)
    found = found or next((r for r in _READERS if suffix in r.suffixes), default)
    if found is None:
        known = "; ".join(f"{r.name} ({', '.join(r.suffixes)})" for r in _READERS)
        raise InputError(
            f"cannot tell the format of {str(path)!r} from its content or its suffix "
            f"{suffix or '(none)'!r}; known formats: {known}"
        )
    return found


def _by_content(head: bytes, suffix: str = "") -> BaseReader | None:
    """The reader ``head`` belongs to by its content, or None."""
    found = next((r for r in _READERS if r is not _CSV and r.sniff(head)), None)
    for reader in _READERS if found is None else ():
        magic = reader.magic
        if 0 < len(head) < len(magic) and magic.startswith(head):  # a file cut off in its magic
            if len(head) >= _CUT_MAGIC or suffix in reader.suffixes:
                return reader
    return found or (_CSV if _CSV.sniff(head) else None)


def _path_reader(path: Path, default: BaseReader | None = None) -> BaseReader:
    """The reader of the file or folder ``path``, checked to exist and hold bytes."""
    marked = [r for r in _READERS if r.folder_marker]
    try:
        folder, missing = path.is_dir(), not path.exists()
        found = next((r for r in marked if folder and (path / r.folder_marker).is_file()), None)
    except OSError as exc:  # a name the file system refuses (too long, a loop of links)
        raise InputError(f"cannot open {quote(str(path))}: {exc.strerror or exc}") from exc
    if found is not None:
        return found
    if missing:
        raise InputError(f"file {str(path)!r} does not exist; check the path")
    if folder:
        markers = " or ".join(r.folder_marker for r in marked)
        kinds = " or ".join(r.kind or r.name for r in marked)
        raise InputError(
            f"{str(path)!r} is a directory without {markers}, so not a {kinds}; "
            f"pass a log file or a {kinds} folder"
        )
    try:
        head = read_head(path, HEAD_BYTES)
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    if not head:
        raise InputError(f"{str(path)!r} is empty")
    return reader_for(path, head, default)


def _variant(reader: BaseReader, request: SignalRequest | None) -> BaseReader:
    """``reader``, or the ``ros2 topic echo --csv`` reader for CSV content that asks for it."""
    wanted = reader is _CSV and request is not None and request.ros2_csv is not None
    return _ROS2_CSV if wanted else reader


def open_source(
    source: str | Path, request: SignalRequest | None = None
) -> tuple[Path | BinaryIO, BaseReader]:
    """A log ready for a reader (``"-"``: standard input, read into memory, so that
    ``seek(0)`` rereads it), and the reader that fits it, the ``ros2 topic echo --csv``
    reader if ``request`` asks; InputError if none can."""
    if str(source) != "-":
        return Path(source), _variant(_path_reader(Path(source)), request)
    data = sys.stdin.buffer.read()
    if not data:
        raise InputError(f"{STDIN_NAME} is empty; pipe a CSV log in or pass a file name")
    # Piped data has no suffix: its content decides, else the CSV reader says what is wrong.
    return io.BytesIO(data), _variant(_by_content(data[:HEAD_BYTES]) or _CSV, request)


def read_signal(source: str | Path, request: SignalRequest) -> Signal:
    """Read the signal ``request`` asks for from a log (``"-"``: standard input).

    Parameters
    ----------
    source : str or Path
        Log file or folder, or ``"-"`` for standard input.
    request : SignalRequest
        Columns and cleaning options.

    Returns
    -------
    Signal
        Its ``warnings`` are also issued, once each (a :class:`~vibtool.errors.VibtoolWarning`).

    Raises
    ------
    InputError
        If the file is missing, a directory, empty, of unknown format, or the
        columns asked for do not exist.
    DataError
        If the samples are unusable (see :func:`vibtool.series.whole.signal_from_frame`).
    """
    return say(signals_of(read_signal_outcomes(source, [request])), 2)[0]


def read_signals(source: str | Path, requests: Sequence[SignalRequest]) -> list[Signal]:
    """Several signals of one log, read once, each as :func:`read_signal` gives it alone
    (or its error, for the first that cannot be read).

    Parameters
    ----------
    source : str or Path
        Log file or folder, or ``"-"`` for standard input.
    requests : sequence of SignalRequest
        One per signal; they differ only in the signal they name.

    Returns
    -------
    list of Signal
    """
    return say(signals_of(read_signal_outcomes(source, requests)))


def read_signal_outcomes(
    source: str | Path, requests: Sequence[SignalRequest]
) -> list[SignalOutcome]:
    """Read several signals of one log once, each with its own error and warnings; an
    error of the whole log (missing, unknown, damaged) is raised.

    Parameters
    ----------
    source : str or Path
        Log file or folder, or ``"-"`` for standard input.
    requests : sequence of SignalRequest
        One per signal; they differ only in the signal they name.

    Returns
    -------
    list of SignalOutcome
        Each what :func:`read_signal` gives for its request alone, the warnings recorded.
    """
    if not requests:
        return []
    with keep_open():
        handle, reader = open_source(source, requests[0])
        return reader.read_signal_outcomes(handle, requests)


def inventory(
    source: str | Path, *, ros_distro: str | None = None, timing: bool = True
) -> LogInventory:
    """List what the log ``source`` holds (``"-"``: standard input); InputError if it is
    missing, damaged or of unknown format.

    Parameters
    ----------
    source : str or Path
        A bag (ROS 1 file, ROS 2 folder or ``.db3``), an MCAP, CSV or Parquet file.
    ros_distro : str, optional
        For bags without type definitions: the distribution whose types to assume.
    timing : bool
        False for names alone (patterns): a message log's first message per topic, no timing.

    Returns
    -------
    LogInventory
    """
    with keep_open():
        handle, reader = open_source(source)
        inv = reader.inventory(handle, label=str(source), ros_distro=ros_distro, timing=timing)
    for text in dict.fromkeys(inv.warnings):  # data, and said once
        warnings.warn(text, VibtoolWarning, stacklevel=2)
    return inv


@contextmanager
def open_stream(source: str | Path, request: SignalRequest) -> Iterator[SignalStream]:
    """The signal ``request`` asks for as a stream (``analyze --stream``), a file closed with
    the context. Standard input is not read ahead: it is CSV (or ``--ros2-csv``), as is a
    file of unknown format, whose error the CSV reader then gives."""
    stdin = str(source) == "-"
    reader = _variant(_CSV if stdin else _path_reader(Path(source), _CSV), request)
    raw: Path | BinaryIO = sys.stdin.buffer if stdin else Path(source)
    with reader.open_stream(raw, request, label=STDIN_NAME if stdin else str(source)) as stream:
        yield stream


class _Deferred:
    """A message reader as the registry sees it, its module imported at its first other use:
    a CSV or Parquet run never loads the message readers (a tenth of a small run's time)."""

    def __init__(self, declared: Declared) -> None:
        self._declared = declared
        self.name, self.kind, self.suffixes = declared.name, declared.kind, declared.suffixes
        self.magic, self.folder_marker = declared.magic, declared.folder_marker

    def sniff(self, head: bytes) -> bool:
        return head.startswith(self._declared.sniffed or self.magic)

    def __getattr__(self, attr: str) -> Any:  # what __init__ does not declare
        if "_reader" not in self.__dict__:
            module, cls = self._declared.where.split(":")
            loaded = importlib.import_module(f".messages.{module}", __name__)
            self.__dict__["_reader"] = getattr(loaded, cls)()
        return getattr(self.__dict__["_reader"], attr)


register(_CSV)
register(ParquetReader())
for _declared in DECLARED:
    register(cast(BaseReader, _Deferred(_declared)))
