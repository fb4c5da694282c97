"""The reader protocol: what a log format declares, and the defaults a reader starts from."""

from __future__ import annotations

import dataclasses
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, ClassVar, Protocol, runtime_checkable

from ..errors import InputError, VibtoolError, VibtoolWarning, arg, quote
from ..series.request import Signal, SignalRequest
from ..series.whole import signal_from_frame
from .contents import LogInventory
from .tabular.dialects import LOG_NAMING

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd

__all__ = [
    "BaseReader",
    "DamagedLogError",
    "Reader",
    "STDIN_NAME",
    "SignalOutcome",
    "SignalStream",
    "TableReader",
    "attempt",
    "read_as",
    "read_bytes",
    "recorded",
    "reissue",
    "say",
    "shared",
    "signals_of",
    "source_name",
    "stream_from",
    "texts",
]


@dataclass(frozen=True)
class SignalOutcome:
    """What reading one signal gave, as reading it alone would give it.

    Attributes
    ----------
    signal : Signal or None
        The signal, None when it could not be read.
    error : VibtoolError or None
        Why it could not be read (None: it was).
    warnings : tuple of warnings.WarningMessage or str
        The warnings reading it alone issues, in order: those of the whole log
        first (shared with the other signals), then its own.
    """

    signal: Signal | None = None
    error: VibtoolError | None = None
    warnings: tuple[warnings.WarningMessage | str, ...] = ()

    def result(self) -> Signal:
        """The signal, vibtool's warnings in its ``warnings`` (others issued again); or raise the error."""
        said = texts(self.warnings)
        if self.error is not None:
            for text in said:
                warnings.warn(text, VibtoolWarning, stacklevel=2)
            raise self.error
        assert self.signal is not None
        signal = self.signal
        return dataclasses.replace(signal, warnings=tuple(dict.fromkeys((*signal.warnings, *said))))


def texts(said: Iterable[warnings.WarningMessage | str]) -> tuple[str, ...]:
    """The texts of vibtool's warnings in ``said``; the others are issued again."""
    out = []
    for w in said:
        if isinstance(w, str):
            out.append(w)
        elif issubclass(w.category, VibtoolWarning):
            message = w.message
            out.append(str(message.args[0]) if isinstance(message, Warning) else str(message))
        else:
            reissue([w])
    return tuple(out)


@contextmanager
def recorded(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record every warning of the block into ``said`` instead of issuing it."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        try:
            yield
        finally:
            said.extend(seen)


@contextmanager
def shared(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record the warnings of a step several signals share; issue them again if it raises."""
    try:
        with recorded(said):
            yield
    except BaseException:
        reissue(said)
        raise


def attempt(
    read: Callable[[], Signal], before: Iterable[warnings.WarningMessage] = ()
) -> SignalOutcome:
    """The outcome of ``read()``: its signal or its :class:`VibtoolError`, and its warnings."""
    said = list(before)
    try:
        with recorded(said):
            signal = read()
    except VibtoolError as exc:
        return SignalOutcome(error=exc, warnings=tuple(said))
    return SignalOutcome(signal=signal, warnings=tuple(said))


def reissue(said: Iterable[warnings.WarningMessage]) -> None:
    """Issue recorded warnings again, from where they were issued, through the filters in force."""
    for w in said:
        module = next(
            (m for m in list(sys.modules.values()) if getattr(m, "__file__", None) == w.filename),
            None,
        )
        if module is None:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            continue
        space = vars(module)
        warnings.warn_explicit(
            w.message,
            w.category,
            w.filename,
            w.lineno,
            module=space["__name__"],
            registry=space.setdefault("__warningregistry__", {}),
            module_globals=space,
        )


def signals_of(outcomes: Sequence[SignalOutcome]) -> list[Signal]:
    """The signals of ``outcomes``, each with its warnings (:meth:`SignalOutcome.result`)."""
    failed = next((k for k, o in enumerate(outcomes) if o.error is not None), None)
    if failed is None:
        return [o.result() for o in outcomes]
    before = [w for o in outcomes[: failed + 1] for w in texts(o.warnings)]
    for text in dict.fromkeys(before):
        warnings.warn(text, VibtoolWarning, stacklevel=2)
    raise outcomes[failed].error  # type: ignore[misc]


def say(signals: list[Signal], stacklevel: int = 3) -> list[Signal]:
    """``signals``, after issuing each of their warnings once (a :class:`VibtoolWarning`)."""
    for text in dict.fromkeys(w for s in signals for w in s.warnings):
        warnings.warn(text, VibtoolWarning, stacklevel=stacklevel)
    return signals


#: How standard input is called in messages and in :attr:`Signal.source`.
STDIN_NAME = "<stdin>"


class DamagedLogError(InputError):
    """A log whose bytes cannot be decoded: truncated, damaged, or another format."""


@runtime_checkable
class SignalStream(Protocol):
    """A signal read chunk by chunk as the input arrives (``analyze --stream``): ``source``
    names the input; ``time_name`` is None when times come from a rate; ``notes`` are
    complete once :meth:`chunks`, which yields ``(t, y)`` float64 arrays, is exhausted."""

    @property
    def source(self) -> str: ...

    @property
    def signal_name(self) -> str | None: ...

    @property
    def time_name(self) -> str | None: ...

    @property
    def notes(self) -> list[str]: ...

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]: ...

    def pending(self) -> bool: ...


@runtime_checkable
class Reader(Protocol):
    """One log format: how it is recognised and what it can do (see :class:`BaseReader`).

    Attributes are read-only here so that a reader may declare them as class variables.
    """

    @property
    def name(self) -> str: ...

    @property
    def kind(self) -> str: ...

    @property
    def suffixes(self) -> tuple[str, ...]: ...

    @property
    def folder_marker(self) -> str: ...

    @property
    def variant_of(self) -> str: ...

    @property
    def fallback(self) -> bool: ...

    def sniff(self, head: bytes) -> bool: ...

    def wants(self, request: SignalRequest) -> bool: ...

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal: ...

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]: ...

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame: ...

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]: ...

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory: ...


def source_name(source: Path | BinaryIO | str) -> str:
    """The name of ``source`` for messages."""
    if isinstance(source, str | Path):
        return str(source)
    name = getattr(source, "name", None)
    # sys.stdin.buffer is called "<stdin>"; BytesIO and pipes have no useful name.
    return name if isinstance(name, str) and name else STDIN_NAME


def read_bytes(source: Path | BinaryIO) -> bytes:
    """All bytes of ``source``."""
    try:
        if isinstance(source, str | Path):
            return Path(source).read_bytes()
        return source.read()
    except OSError as exc:
        raise InputError(f"cannot read {source_name(source)}: {exc.strerror or exc}") from exc


@contextmanager
def stream_from(
    make: Callable[..., SignalStream],
    source: Path | BinaryIO,
    request: SignalRequest,
    *,
    label: str,
) -> Iterator[SignalStream]:
    """The stream ``make(raw, request, source=label)`` makes of ``source``, opened if a path."""
    if isinstance(source, Path):
        with source.open("rb") as handle:
            yield make(handle, request, source=label)
    else:
        yield make(source, request, source=label)


def read_as(reader: Reader, source: Path | BinaryIO) -> str:
    """Why ``source`` is read as ``reader``'s format, for errors about its content."""
    kind = reader.kind or reader.name
    if not isinstance(source, Path):
        return f"detected as {kind} by its content"
    if source.is_dir():
        return f"detected as {kind} folder: it holds {reader.folder_marker}"
    magic: bytes = getattr(reader, "magic", b"")
    try:  # an error's path: the log's open file may be gone
        with source.open("rb") as handle:
            head = handle.read(max(len(magic), 16))
    except OSError:
        head = b""
    shown = quote(magic.decode("latin-1"))
    if magic and head.startswith(magic):
        return f"detected as {kind} by its magic bytes"
    if reader.sniff(head):
        return f"detected as {kind} by its first bytes {quote(head.decode('latin-1'))}"
    if magic and head and magic.startswith(head):
        return f"detected as {kind}: its {len(head)} bytes are the start of its magic {shown}"
    lacks = f"; it does not start with {shown}" if magic else ""
    return f"detected as {kind} by its suffix {source.suffix!r}{lacks}"


class BaseReader:
    """Defaults for every member of :class:`Reader`: each capability refuses.

    A reader sets the class variables that describe its format and overrides
    the methods it supports.
    """

    #: The format's name shown to users (``csv``) and how messages call a log of it.
    name: ClassVar[str] = ""
    kind: ClassVar[str] = ""
    #: The bytes every file of this format starts with (``b""``: none); the registry
    #: also recognises a file cut off inside them (see :func:`vibtool.readers.reader_for`).
    magic: ClassVar[bytes] = b""
    #: Lower-case suffixes with the dot, used when :meth:`sniff` says no.
    suffixes: ClassVar[tuple[str, ...]] = ()
    #: A folder holding a file of this name is a log of this format.
    folder_marker: ClassVar[str] = ""
    #: The format whose content this one shares; chosen over it when :meth:`wants` the request.
    variant_of: ClassVar[str] = ""
    #: Reads input that no reader recognises: standard input, files streamed.
    fallback: ClassVar[bool] = False

    def _kind(self) -> str:
        return self.kind or self.name

    def sniff(self, head: bytes) -> bool:
        """No content sniffing: the format is known by its suffix (or folder)."""
        return False

    def wants(self, request: SignalRequest) -> bool:
        """Not a variant chosen by the request."""
        return False

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Refuse: a reader that reads signals overrides this."""
        raise InputError(
            f"{source_name(source)}: vibtool cannot read signals from a {self._kind()}"
        )

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Each signal by :meth:`read_signal`; a file object (in memory) read from its start each time."""

        def read(request: SignalRequest) -> Signal:
            if not isinstance(source, Path):
                source.seek(0)
            return self.read_signal(source, request)

        return [attempt(partial(read, r)) for r in requests]

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Refuse: a log of this format is no table."""
        raise InputError(f"{source_name(source)} is a {self._kind()}, which holds no table")

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Refuse: this format cannot be read as a stream."""
        raise InputError(
            f"{label} is a {self._kind()}, which {arg('stream', True)} cannot read; "
            f"run without {arg('stream', True)}"
        )

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory:
        """Refuse: vibtool cannot list what this format holds."""
        raise InputError(f"{label}: vibtool cannot list what a {self._kind()} holds")

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} {', '.join(self.suffixes)}>"


class TableReader(BaseReader):
    """Base for readers of tabular formats: signals and listings through ``read_table``."""

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:  # pragma: no cover
        """Read the whole log as a table; subclasses implement this."""
        raise NotImplementedError

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the table, then pick and check the signal (see ``signal_from_frame``)."""
        return signal_from_frame(
            self.read_table(source), request, source=source_name(source), naming=LOG_NAMING
        )

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Read the table once (its errors raised, its warnings every signal's), then pick and check each signal."""
        if not requests:
            return []
        said: list[warnings.WarningMessage] = []
        with shared(said):
            frame, name = self.read_table(source), source_name(source)
        return [
            attempt(partial(signal_from_frame, frame, r, source=name, naming=LOG_NAMING), said)
            for r in requests
        ]

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory:
        """The columns, rows and time column of the table (see :meth:`LogInventory.of_table`)."""
        return LogInventory.of_table(self.read_table(source), label, self.name)
