"""The base of the message-log readers (ROS 1 bags, ROS 2 bags, MCAP): the skeleton they share."""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, ClassVar, Protocol

from ...errors import InputError, VibtoolError, arg, quote
from ...series.request import Signal, SignalRequest
from ..base import BaseReader, SignalStream, read_as, source_name
from ..contents import LogInventory
from ..outcome import SignalOutcome, attempt, recorded, shared, texts
from .choice import check_request, choose_topic, refuse_table
from .damage import DamagedLogError
from .files import keep_open, log_file
from .samples import SharedTimes, TopicSamples, build_signal, warn_partial

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["MessageReader"]


class OpenLog(Protocol):
    """A message log, open: its topics, and one topic's field on request."""

    @property
    def topics(self) -> dict[str, str]:
        """Topic name to message type (or schema name)."""
        ...

    def collect_many(
        self, fields: Sequence[tuple[str, str]], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """Several ``(topic, field text)`` (``""``: the message's one numeric field): each
        field of every message, or the error reading it alone raises."""
        ...


class MessageLog(Protocol):
    """A message log a :class:`MessageReader` has recognised, ready to open or list."""

    def open(self, ros_distro: str | None) -> AbstractContextManager[OpenLog]:
        """Open the log (types without definitions from ``ros_distro``)."""
        ...

    def inventory(self, fmt: str, ros_distro: str | None, *, timing: bool = True) -> LogInventory:
        """Every topic with its timing and numeric fields (``fmt``: the reader's name)."""
        ...


class MessageReader(BaseReader):
    """A message-log format; subclasses say how to recognise it and what :meth:`log` it is."""

    stdin_refusal: ClassVar[str] = "a message log cannot be read from standard input"

    def log(self, path: Path) -> MessageLog:  # pragma: no cover - every subclass says
        """What ``path`` is, ready to open; raises :class:`InputError` if it is damaged."""
        raise NotImplementedError

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read ``request.signal`` (``/topic.field.path``)."""
        return self.read_signals(source, [request])[0]

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Read several signals, the log opened once and each topic's fields collected together."""
        if not requests:
            return []
        if not isinstance(source, Path):
            raise InputError(self.stdin_refusal)
        name = str(source)
        request = requests[0]
        check_request(request, name)  # the requests differ only in the signal
        opening: list[warnings.WarningMessage] = []
        with keep_open(), self._explained(source), shared(opening):
            log = self._log(source)
            with log.open(request.ros_distro) as opened:
                chosen = [_choose(r, opened.topics, name) for r in requests]
                fields = [c for c, _ in chosen if not isinstance(c, Exception)]
                collected = iter(_collect(opened, fields, request) if fields else [])
        outcomes = []
        # fields of one topic read together share their times, and so the checks of them
        times = SharedTimes() if len(requests) > 1 else None
        for r, (choice, said) in zip(requests, chosen):
            before = (*opening, *said)
            if isinstance(choice, Exception):
                outcomes.append(SignalOutcome(error=self._explain(choice, source), warnings=before))
                continue
            got, collecting = next(collected)
            if isinstance(got, Exception):
                error = self._explain(got, source)
                outcomes.append(SignalOutcome(error=error, warnings=(*before, *collecting)))
                continue
            build = partial(_build, got, r, name, choice[0], times)
            outcomes.append(attempt(build, (*before, *collecting)))
        return outcomes

    def inventory(
        self,
        source: Path | BinaryIO,
        *,
        label: str,
        ros_distro: str | None = None,
        timing: bool = True,
    ) -> LogInventory:
        """Every topic with its type, timing and numeric fields."""
        if not isinstance(source, Path):
            raise refuse_table(source_name(source), self.kind)
        said: list[warnings.WarningMessage] = []
        with keep_open(), self._explained(source), shared(said):
            inv = self._log(source).inventory(self.name, ros_distro, timing=timing)
        return dataclasses.replace(inv, warnings=texts(said))

    def _log(self, path: Path) -> MessageLog:
        """:meth:`log`, after refusing a file cut off inside the magic (the libraries
        would say only that the magic is wrong)."""
        if self.magic and not path.is_dir():
            head = log_file(path).head(len(self.magic))
            if head != self.magic and self.magic.startswith(head):
                raise DamagedLogError(
                    f"cannot read {path}: it is {len(head)} bytes, the start of the {self.kind} "
                    f"magic {quote(self.magic.decode('latin-1'))} and nothing else: the file "
                    f"is truncated"
                )
        return self.log(path)

    def _explain(self, exc: Exception, source: Path) -> VibtoolError:
        """``exc`` (a :class:`VibtoolError`; any other is raised), with the format read as if it is about damage."""
        if not isinstance(exc, VibtoolError):
            raise exc
        if isinstance(exc, DamagedLogError):
            explained = DamagedLogError(f"{exc.args[0]} ({read_as(self, source)})")
            explained.__cause__ = exc
            return explained
        return exc

    @contextmanager
    def _explained(self, source: Path) -> Iterator[None]:
        """Add to an error about damaged content which format it was read as, and why."""
        try:
            yield
        except DamagedLogError as exc:
            raise DamagedLogError(f"{exc.args[0]} ({read_as(self, source)})") from exc

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """A message log holds messages, not a table: always raises :class:`InputError`."""
        raise refuse_table(source_name(source), self.kind)

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Message logs cannot be streamed: always raises :class:`InputError`."""
        raise InputError(
            f"{label!r} is a bag or MCAP file; {arg('stream', True)} reads CSV only. Run without "
            f"{arg('stream', True)}: bags and MCAP are read one topic at a time with bounded memory"
        )


_Said = tuple[warnings.WarningMessage, ...]


def _choose(
    request: SignalRequest, topics: dict[str, str], name: str
) -> tuple[tuple[str, str] | Exception, _Said]:
    """The topic and field text ``request`` names, or why none; and the warnings of choosing."""
    said: list[warnings.WarningMessage] = []
    try:
        with recorded(said):
            return choose_topic(request.signal, topics, name), tuple(said)
    except InputError as exc:
        return exc, tuple(said)


def _collect(
    opened: OpenLog, fields: list[tuple[str, str]], request: SignalRequest
) -> list[tuple[TopicSamples | Exception, _Said]]:
    """Each field's samples (or error), with the warnings of collecting its topic."""
    if getattr(opened, "one_pass", False):
        said: list[warnings.WarningMessage] = []
        with shared(said):
            got = opened.collect_many(fields, request)
        return [(g, tuple(said)) for g in got]
    by_topic: dict[str, list[int]] = {}
    for k, (topic, _text) in enumerate(fields):
        by_topic.setdefault(topic, []).append(k)
    out: list[tuple[TopicSamples | Exception, _Said] | None] = [None] * len(fields)
    for ks in by_topic.values():
        items = _collect_topic(opened, [fields[k] for k in ks], request)
        if len(ks) > 1 and items[0][1]:
            # The topic's warnings may be of one field (a definition that lacks it): each
            # field is collected alone, so that it has the warnings reading it alone gives.
            items = [_collect_topic(opened, [fields[k]], request)[0] for k in ks]
        for k, item in zip(ks, items, strict=True):
            out[k] = item
    return [item for item in out if item is not None]


def _collect_topic(
    opened: OpenLog, fields: list[tuple[str, str]], request: SignalRequest
) -> list[tuple[TopicSamples | Exception, _Said]]:
    """The fields of one topic collected together (or their error), with the warnings of collecting."""
    said: list[warnings.WarningMessage] = []
    items: list[TopicSamples | Exception]
    try:
        with recorded(said):
            items = opened.collect_many(fields, request)
    except VibtoolError as exc:
        items = [exc] * len(fields)
    return [(item, tuple(said)) for item in items]


def _build(
    got: TopicSamples, request: SignalRequest, name: str, topic: str, times: SharedTimes | None
) -> Signal:
    """The checked signal of a topic's collected field, with the warning of a partial count."""
    if got.declared is not None:
        warn_partial(len(got.samples), got.declared, topic, name)
    return build_signal(
        got.samples,
        request,
        source=name,
        name=request.signal or topic,
        topic=topic,
        msgtype=got.msgtype,
        has_stamp=got.has_stamp,
        notes=got.notes,
        shared=times,
    )
