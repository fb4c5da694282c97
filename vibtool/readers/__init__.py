"""Log readers: the registry that picks a reader for a log, and reads, streams or lists it."""

from __future__ import annotations

import importlib
import io
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, cast

from ..errors import InputError, quote
from ..series.request import Signal, SignalRequest
from .base import (
    STDIN_NAME,
    BaseReader,
    Reader,
    SignalOutcome,
    SignalStream,
    TableReader,
    say,
    signals_of,
)
from .messages import DECLARED, Declared
from .messages.files import keep_open, read_head
from .tabular.csv import CsvReader
from .tabular.parquet import ParquetReader
from .tabular.ros2_csv import Ros2CsvReader

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "STDIN_NAME",
    "BaseReader",
    "Reader",
    "SignalOutcome",
    "SignalStream",
    "TableReader",
    "keep_open",
    "open_source",
    "open_stream",
    "read_signal",
    "read_signal_outcomes",
    "read_signals",
    "read_table",
    "reader_for",
    "readers",
    "register",
]

#: How many leading bytes readers get to sniff.
HEAD_BYTES = 4096

_READERS: list[Reader] = []


def register(reader: Reader) -> None:
    """Add ``reader``, replacing any reader of the same name; it is tried first.

    Parameters
    ----------
    reader : Reader
        An instance of a reader class.
    """
    _READERS[:] = [r for r in _READERS if r.name != reader.name]
    _READERS.insert(0, reader)


def readers() -> tuple[Reader, ...]:
    """The registered readers in the order they are tried.

    Returns
    -------
    tuple of Reader
    """
    return tuple(_READERS)


def _recognisable() -> list[Reader]:
    """The readers a log's content, suffix or folder can select (not the variants)."""
    return [r for r in _READERS if not r.variant_of]


def _known_formats() -> str:
    return "; ".join(f"{r.name} ({', '.join(r.suffixes)})" for r in _recognisable())


def reader_for(path: Path, head: bytes) -> Reader:
    """Choose the reader for the file ``path`` whose first bytes are ``head``.

    Content wins over the name: the first reader whose ``sniff(head)`` is true
    (the ``fallback`` reader last, since it takes any text); else, for a file
    shorter than a reader's ``magic`` and equal to its start (four bytes or
    more, or any with that reader's suffix), that reader, whose error then says
    the file is truncated; else the first that lists ``path``'s suffix.

    Parameters
    ----------
    path : Path
        The file (only its suffix is used).
    head : bytes
        Its first bytes.

    Returns
    -------
    Reader

    Raises
    ------
    InputError
        If no reader fits; the message lists the known formats.
    """
    suffix = Path(path).suffix.lower()
    found = _by_content(head, suffix)
    if found is not None:
        return found
    for reader in _recognisable():
        if suffix in reader.suffixes:
            return reader
    raise InputError(
        f"cannot tell the format of {str(path)!r} from its content or its suffix "
        f"{suffix or '(none)'!r}; known formats: {_known_formats()}"
    )


#: Bytes of a magic a file must hold to be taken for a truncated file of that format
#: without the format's suffix (fewer could be the start of anything).
_CUT_MAGIC = 4


def _cut_magic(reader: Reader, head: bytes, suffix: str) -> bool:
    """``head`` is the whole of a file cut off inside ``reader``'s magic bytes."""
    magic: bytes = getattr(reader, "magic", b"")
    if not (0 < len(head) < len(magic) and magic.startswith(head)):
        return False
    return len(head) >= _CUT_MAGIC or suffix in reader.suffixes


def _by_content(head: bytes, suffix: str = "") -> Reader | None:
    """The reader ``head`` belongs to by its content, or None."""
    candidates = _recognisable()
    for reader in candidates:
        if not reader.fallback and reader.sniff(head):
            return reader
    for reader in candidates:
        if _cut_magic(reader, head, suffix):
            return reader
    return next((r for r in candidates if r.fallback and r.sniff(head)), None)


def _folder_reader(path: Path) -> Reader | None:
    if not path.is_dir():
        return None
    return next(
        (r for r in _recognisable() if r.folder_marker and (path / r.folder_marker).is_file()),
        None,
    )


def _not_a_folder(path: Path) -> InputError:
    """The error for a folder that no reader's ``folder_marker`` is in."""
    claims = [r for r in _recognisable() if r.folder_marker]
    if not claims:
        return InputError(f"{str(path)!r} is a directory; pass a log file")
    markers = " or ".join(r.folder_marker for r in claims)
    kinds = " or ".join(r.kind or r.name for r in claims)
    return InputError(
        f"{str(path)!r} is a directory without {markers}, so not a {kinds}; "
        f"pass a log file or a {kinds} folder"
    )


def _check_file(path: Path) -> bytes:
    """Return the head of ``path`` after checking it is a readable, non-empty file."""
    if not path.exists():
        raise InputError(f"file {str(path)!r} does not exist; check the path")
    if path.is_dir():
        raise _not_a_folder(path)
    try:
        head = read_head(path, HEAD_BYTES)
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r}: {exc.strerror or exc}") from exc
    if not head:
        raise InputError(f"{str(path)!r} is empty")
    return head


def _fallback() -> Reader:
    reader = next((r for r in _recognisable() if r.fallback), None)
    if reader is None:
        raise InputError(
            f"no reader reads input of unknown format; known formats: {_known_formats()}"
        )
    return reader


def _variant(reader: Reader, request: SignalRequest | None) -> Reader:
    """The variant of ``reader``'s format that ``request`` asks for, else ``reader``."""
    if request is None:
        return reader
    return next((r for r in _READERS if r.variant_of == reader.name and r.wants(request)), reader)


def _path_reader(path: Path, *, fallback: bool = False) -> Reader:
    """The reader of the file or folder ``path`` (checked to exist and be readable)."""
    try:
        folder = _folder_reader(path)
        if folder is not None:
            return folder
        head = _check_file(path)
    except OSError as exc:  # a name the file system refuses (too long, a loop of links)
        raise InputError(f"cannot open {quote(str(path))}: {exc.strerror or exc}") from exc
    try:
        return reader_for(path, head)
    except InputError:
        if not fallback:
            raise
        return _fallback()  # of no known format: the fallback reader says what is wrong with it


def open_source(
    source: str | Path, request: SignalRequest | None = None
) -> tuple[Path | BinaryIO, Reader]:
    """A log ready for a reader, and the reader that fits it.

    Parameters
    ----------
    source : str or Path
        A log file, a log folder, or ``"-"`` for standard input (read into
        memory at once, so that it can be read again after ``seek(0)``).
    request : SignalRequest, optional
        Picks a variant of the format the content has (``ros2_csv``).

    Returns
    -------
    tuple
        The path (or an in-memory copy of standard input) and its reader.

    Raises
    ------
    InputError
        If the file is missing, a folder of no known format, empty, unreadable
        or of unknown format.
    """
    if str(source) == "-":
        data = sys.stdin.buffer.read()
        if not data:
            raise InputError(f"{STDIN_NAME} is empty; pipe a CSV log in or pass a file name")
        head = data[:HEAD_BYTES]
        # Piped data has no suffix, so content decides, else the fallback reader.
        reader = _by_content(head) or _fallback()
        return io.BytesIO(data), _variant(reader, request)
    path = Path(source)
    return path, _variant(_path_reader(path), request)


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

    Raises
    ------
    InputError
        If the file is missing, a directory, empty, of unknown format, or the
        columns asked for do not exist.
    DataError
        If the samples are unusable (see
        :func:`vibtool.series.whole.signal_from_frame`).
    """
    return say(signals_of(read_signal_outcomes(source, [request])), 2)[0]


def read_signals(source: str | Path, requests: Sequence[SignalRequest]) -> list[Signal]:
    """Read several signals of one log, in the order of ``requests``: the log is read once.

    The signals of :func:`read_signal_outcomes`: each signal, its notes and its
    warnings (``Signal.warnings``) are those :func:`read_signal` gives for it
    alone; each warning is also issued once (a :class:`~vibtool.errors.VibtoolWarning`),
    also one several signals share, such as one about the whole file.

    Parameters
    ----------
    source : str or Path
        Log file or folder, or ``"-"`` for standard input.
    requests : sequence of SignalRequest
        One per signal; they differ only in the signal they name.

    Returns
    -------
    list of Signal

    Raises
    ------
    InputError, DataError
        As :func:`read_signal`, for the first signal (in the order of
        ``requests``) that cannot be read.
    """
    return say(signals_of(read_signal_outcomes(source, requests)))


def read_signal_outcomes(
    source: str | Path, requests: Sequence[SignalRequest]
) -> list[SignalOutcome]:
    """Read several signals of one log once, each with its own error and warnings.

    A table is parsed once and each signal taken from it; standard input is
    read once; a message log is opened once, the fields of one topic are
    collected in one pass over its messages. Each outcome is what
    :func:`read_signal` gives for its request alone: the signal, or the
    error it raises, and the warnings it issues (recorded, not issued: those
    about the whole file, or one topic's collection, are in the outcome of
    every signal they concern). :meth:`SignalOutcome.result` issues them and
    gives the signal or raises the error.

    Parameters
    ----------
    source : str or Path
        Log file or folder, or ``"-"`` for standard input.
    requests : sequence of SignalRequest
        One per signal; they differ only in the signal they name.

    Returns
    -------
    list of SignalOutcome
        In the order of ``requests``.

    Raises
    ------
    InputError
        For errors of the whole log: the file is missing, a directory, empty,
        of unknown format, damaged (a message log's header, a table's text),
        or read from standard input when its format cannot be.
    """
    if not requests:
        return []
    with keep_open():
        # the requests differ only in the signal, so one of them picks the variant (ros2_csv)
        handle, reader = open_source(source, requests[0])
        return reader.read_signal_outcomes(handle, requests)


def read_table(source: str | Path) -> pd.DataFrame:
    """Read a tabular log (``"-"``: standard input) into a DataFrame.

    Parameters
    ----------
    source : str or Path
        Log file, or ``"-"`` for standard input.

    Returns
    -------
    pandas.DataFrame
        One row per sample; a header-only file gives a table with no rows.

    Raises
    ------
    InputError
        As :func:`read_signal`, and for message logs, which are no tables.
    """
    handle, reader = open_source(source)
    return reader.read_table(handle)


@contextmanager
def open_stream(source: str | Path, request: SignalRequest) -> Iterator[SignalStream]:
    """Open the signal ``request`` asks for as a stream, for ``analyze --stream``.

    Standard input is not read ahead: it goes to the ``fallback`` reader (CSV),
    or to its variant the request asks for (``ros2_csv``). A file goes to its
    reader, or to the fallback reader when its format is unknown (which then
    says what is wrong with it); readers that cannot stream refuse.

    Parameters
    ----------
    source : str or Path
        A log file, or ``"-"`` for standard input.
    request : SignalRequest
        Columns and cleaning options.

    Yields
    ------
    SignalStream
        Its ``chunks()`` give the samples as the input arrives; a file is
        closed when the context ends (standard input is not).

    Raises
    ------
    InputError
        If the file is missing, empty or unreadable, its format cannot be
        streamed (message logs, Parquet), or the request does not fit it.
    """
    if str(source) == "-":
        reader = _variant(_fallback(), request)
        with reader.open_stream(sys.stdin.buffer, request, label=STDIN_NAME) as stream:
            yield stream
        return
    path = Path(source)
    reader = _variant(_path_reader(path, fallback=True), request)
    with reader.open_stream(path, request, label=str(path)) as stream:
        yield stream


class _Deferred:
    """A message reader as the registry sees it, its module imported at its first other use:
    a CSV or Parquet run never loads the message readers (a tenth of a small run's time)."""

    fallback = False
    variant_of = ""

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


register(CsvReader())
register(ParquetReader())
register(Ros2CsvReader())
for _declared in DECLARED:
    register(cast(Reader, _Deferred(_declared)))
