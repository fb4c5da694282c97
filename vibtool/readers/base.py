"""The reader interface (:class:`BaseReader`), and warnings carried as data in each signal's outcome."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, ClassVar, Protocol

from ..errors import InputError, VibtoolError, VibtoolWarning, arg, quote
from ..series.request import Signal, SignalRequest
from ..series.whole import signal_from_frame
from .contents import LogInventory

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd


@dataclass(frozen=True)
class SignalOutcome:
    """What reading one signal gave, as reading it alone would: the signal or the error, and
    the warnings (those of the whole log first, shared with the other signals)."""

    signal: Signal | None = None
    error: VibtoolError | None = None
    warnings: tuple[warnings.WarningMessage, ...] = ()

    def result(self) -> Signal:
        """The signal with the warnings in its ``warnings``; or issue them and raise the error."""
        said = texts(self.warnings)
        if self.error is not None:
            for text in said:
                warnings.warn(text, VibtoolWarning, stacklevel=2)
            raise self.error
        assert self.signal is not None
        said = tuple(dict.fromkeys((*self.signal.warnings, *said)))
        return dataclasses.replace(self.signal, warnings=said)


def texts(said: Iterable[warnings.WarningMessage]) -> tuple[str, ...]:
    """The texts of recorded warnings, their references kept (spelled once, by the CLI)."""
    messages = [w.message for w in said]
    return tuple(str(m.args[0]) if isinstance(m, Warning) and m.args else str(m) for m in messages)


@contextmanager
def recorded(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record vibtool's warnings of the block into ``said``; the others are shown as usual."""
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always", VibtoolWarning)
            yield
    finally:
        for w in seen:
            if issubclass(w.category, VibtoolWarning):
                said.append(w)
            else:  # through the filters in force when it was issued, as if not recorded
                warnings.showwarning(w.message, w.category, w.filename, w.lineno, w.file, w.line)


@contextmanager
def shared(said: list[warnings.WarningMessage]) -> Iterator[None]:
    """Record the warnings of a step several signals share; issue them if it raises."""
    try:
        with recorded(said):
            yield
    except BaseException:
        for text in texts(said):
            warnings.warn(text, VibtoolWarning, stacklevel=3)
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


def signals_of(outcomes: Sequence[SignalOutcome]) -> list[Signal]:
    """The signals of ``outcomes``, or the first error, raised after the warnings up to it."""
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
        return source.read_bytes() if isinstance(source, Path) else source.read()
    except OSError as exc:
        raise InputError(f"cannot read {source_name(source)}: {exc.strerror or exc}") from exc


def read_as(reader: BaseReader, source: Path | BinaryIO) -> str:
    """Why ``source`` is read as ``reader``'s format, for errors about its content."""
    kind, magic = reader.kind or reader.name, reader.magic
    if not isinstance(source, Path) or source.is_dir():
        held = f" folder: it holds {reader.folder_marker}" if isinstance(source, Path) else ""
        return f"detected as {kind}{held or ' by its content'}"
    try:  # an error's path: the log's open file may be gone
        with source.open("rb") as handle:
            head = handle.read(max(len(magic), 16))
    except OSError:
        head = b""
    if (magic and head.startswith(magic)) or reader.sniff(head):
        return f"detected as {kind} by its content"
    if magic and head and magic.startswith(head):
        return f"detected as {kind}: its {len(head)} bytes are the start of its magic"
    lacks = f"; it does not start with {quote(magic.decode('latin-1'))}" if magic else ""
    return f"detected as {kind} by its suffix {source.suffix!r}{lacks}"


class BaseReader:
    """One log format: how the registry recognises it, and what it can do. A reader sets the
    class variables of its format and overrides the methods it supports; by default a
    signal and a listing come from :meth:`read_table`, and the rest refuse."""

    #: The format's name shown to users (``csv``), and how messages call a log of it.
    name: ClassVar[str] = ""
    kind: ClassVar[str] = ""
    #: The bytes its files start with (``b""``: none); a file cut off inside them is one too.
    magic: ClassVar[bytes] = b""
    #: Lower-case suffixes with the dot, used when no reader's :meth:`sniff` says yes.
    suffixes: ClassVar[tuple[str, ...]] = ()
    #: A folder holding a file of this name is a log of this format.
    folder_marker: ClassVar[str] = ""
    #: What reads it as a stream, ``stream(raw, request, source=label)``; None: nothing.
    stream: ClassVar[Callable[..., SignalStream] | None] = None

    def sniff(self, head: bytes) -> bool:
        """No content sniffing: the format is known by its suffix (or folder)."""
        return False

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """The signal ``request`` asks for, its warnings issued once."""
        return say(signals_of(self.read_signal_outcomes(source, [request])), 2)[0]

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Read the table once (its errors raised, its warnings every signal's), then each signal."""
        if not requests:
            return []
        said: list[warnings.WarningMessage] = []
        with shared(said):
            frame, name = self.read_table(source), source_name(source)
        return [attempt(partial(signal_from_frame, frame, r, source=name), said) for r in requests]

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """Refuse: a log of this format is no table."""
        raise InputError(
            f"{source_name(source)} is a {self.kind or self.name}, which holds no table"
        )

    @contextmanager
    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> Iterator[SignalStream]:
        """The :attr:`stream` of ``source``, opened if a path; InputError if there is none."""
        if self.stream is None:
            raise InputError(
                f"{label} is a {self.kind or self.name}, which {arg('stream', True)} cannot "
                f"read; run without {arg('stream', True)}"
            )
        with source.open("rb") if isinstance(source, Path) else nullcontext(source) as raw:
            yield self.stream(raw, request, source=label)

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
