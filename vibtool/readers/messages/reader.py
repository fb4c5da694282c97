"""The base of the message-log readers (ROS 1 bags, ROS 2 bags, MCAP): the skeleton they share."""

from __future__ import annotations

import dataclasses
import difflib
import struct
import traceback
import warnings
from array import array
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, ClassVar, TypeVar

import numpy as np

from ...errors import DataError, InputError, VibtoolError, VibtoolWarning, arg, quote
from ...outputs.progress import Progress
from ...series.request import Signal, SignalRequest
from ...series.units import unit_of_field
from ...series.whole import signal_from_frame, signal_from_plain
from ..base import (
    STDIN_NAME,
    BaseReader,
    DamagedLogError,
    SignalOutcome,
    attempt,
    read_as,
    recorded,
    shared,
    source_name,
    texts,
)
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo, element_names
from . import Declared
from .files import keep_open
from .rosmsg import (
    LISTING_CHARS,
    FieldPath,
    child,
    cut_list,
    field_value,
    format_field_path,
    listed_item,
    parse_field_path,
)

if TYPE_CHECKING:
    import pandas as pd


_T = TypeVar("_T")

#: Characters of a library's own message that an error quotes.
LIBRARY_TEXT_LIMIT = 80
#: Longer topic names and message types are no ROS names (ROS 2 allows 255 characters):
#: a damaged log's, which messages would otherwise quote whole.
MAX_NAME_CHARS = 1024

#: The libraries under the readers (storage, decoders, decompressors, YAML): what they
#: raise while reading a log means its bytes are damaged.
_LIBRARIES = frozenset(
    "rosbags mcap mcap_ros1 mcap_ros2 mcap_protobuf google apsw zstandard backports ruamel".split()
)
#: What pure-Python parsers (and bz2, lz4) raise when bytes do not hold what they expect.
_PARSE_ERRORS: tuple[type[Exception], ...] = (struct.error, EOFError, AssertionError, LookupError)
_PARSE_ERRORS += (ValueError, TypeError, ArithmeticError, OSError, RuntimeError)

_NOT_YAML = (
    "its metadata.yaml is not valid YAML: rewrite it, or read the storage file in its folder "
    "directly"
)
_METADATA = "its metadata.yaml is damaged: fix it, or read the storage file in its folder directly"
# What the storage libraries' messages about damaged files mean, in the user's words.
_DAMAGE_HINTS = {
    "end magic is invalid": "the file ends early (no MCAP footer): it is truncated, or was "
    "still being written",
    "exceeds limit": "a record is longer than the file: it is truncated or damaged (`mcap "
    "recover` rescues the complete chunks)",
    "index looks damaged": "the bag index is damaged or missing: the file is truncated, or was "
    "still being recorded (`rosbag reindex` can repair a ROS 1 bag)",
    "malformed": "the SQLite database is damaged or truncated",
    "bag version": "vibtool (through rosbags) reads ROS 1 bags of format 2.0 only (`rosbag fix` "
    "converts older ones)",
    "could not load yaml": _NOT_YAML,
    "storage plugin": _METADATA,  # rosbags reads sqlite3 and mcap storage
    "bag metadata": _METADATA,
    "metadata key is missing": _METADATA,
    "files are missing": _METADATA,  # its relative_file_paths
    "not a database": "the file is not an SQLite database (truncated, damaged, or another format)",
    "magic": "the file does not start like this format: it is truncated, damaged or another format",
}


def is_damage(exc: BaseException) -> bool:
    """``exc`` is what a library (or a parser) raises on bytes that are not as it expects."""
    if isinstance(exc, VibtoolError):
        return False
    return isinstance(exc, _PARSE_ERRORS) or type(exc).__module__.split(".")[0] in _LIBRARIES


def library_text(exc: BaseException) -> str:
    """What a library said about ``exc``, cut to fit a message."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= LIBRARY_TEXT_LIMIT else quote(text, LIBRARY_TEXT_LIMIT)


def damaged(source: str, exc: BaseException, done: int | None = None) -> DamagedLogError:
    """The one error of a library's complaint about ``source`` (``done``: messages read)."""
    text = library_text(exc)
    raw = " ".join(str(exc).split()).lower()
    hint = next((h for key, h in _DAMAGE_HINTS.items() if key in raw), None)
    # what ruamel's constructors raise (rosbags catches only YAMLError)
    if any("ruamel" in frame.filename for frame in traceback.extract_tb(exc.__traceback__)):
        why = str(exc).split(";")[0]
        if "integer string conversion" in why:
            why = "an integer of more than 4300 digits"
        text, hint = quote(why), _NOT_YAML
    where = f" after {done} messages" if done else ""
    what = (
        f"{hint} ({text})" if hint else f"it is damaged or truncated: {type(exc).__name__}: {text}"
    )
    return DamagedLogError(f"cannot read {source}{where}: {what}")


@contextmanager
def mapped(source: str) -> Iterator[None]:
    """A library's complaint inside the block becomes :func:`damaged`'s error."""
    try:
        yield
    except Exception as exc:
        if not is_damage(exc):
            raise
        raise damaged(source, exc) from exc


def guarded(items: Iterable[_T], source: str) -> Iterator[_T]:
    """``items``, a library's complaint while producing one made :func:`damaged`'s error."""
    done = 0
    try:
        for item in items:
            yield item
            done += 1
    except Exception as exc:
        if not is_damage(exc):
            raise
        raise damaged(source, exc, done) from exc


_SIGNAL_FORM = "/topic.field.path"
#: Characters of a whole message that lists topics (the CLI adds ``Error: ``).
_MESSAGE_CHARS = 360


def format_topics(topics: dict[str, str], budget: int = LISTING_CHARS) -> str:
    """The topics of a log for error messages."""
    return cut_list([f"{name} ({msgtype})" for name, msgtype in sorted(topics.items())], budget)


def choose_topic(signal: str | None, topics: dict[str, str], source: str) -> tuple[str, str]:
    """Split ``/topic.field.path`` into a topic of the log and the field path text."""
    if not topics:
        raise InputError(f"{source} holds no topics (no messages), so there is no signal to read")
    if not signal:
        example = next(iter(sorted(topics)))
        budget = max(60, LISTING_CHARS + 100 - 2 * len(source))
        raise InputError(
            f"{source} is a message log; choose the signal with {arg('signal', _SIGNAL_FORM)} "
            f"(e.g. {arg('signal', f'{example}.<field>')}; `vibtool topics {source}` lists the "
            f"fields). Its topics are: {format_topics(topics, budget)}"
        )
    text = signal.strip()
    for candidate in (text, "/" + text):
        for topic in sorted(topics, key=len, reverse=True):
            if candidate == topic or candidate.startswith(topic + "."):
                return topic, candidate[len(topic) + 1 :]
    wanted = text.split(".", 1)[0]
    close = difflib.get_close_matches(wanted, list(topics), n=2)
    hint = f" (did you mean {' or '.join(listed_item(c, 40) for c in close)}?)" if close else ""
    head = f"{source} has no topic {quote(wanted, 40)}{hint}"
    every = f"`vibtool topics {source}` lists them all"
    tail = f". Pass {arg('signal', _SIGNAL_FORM)}"
    # what is left of a terminal-wide line for the listing
    budget = _MESSAGE_CHARS - len(head) - len(tail) - len(every) - 25
    if budget < 40:
        raise InputError(f"{head}; it has {len(topics)} topics ({every}){tail}")
    listed = format_topics(topics, budget)
    every = f" ({every})" if "more)" in listed else ""
    raise InputError(f"{head}; its topics are: {listed}{every}{tail}")


def single_numeric_field(scalars: list[str], topic: str, msgtype: str) -> str:
    """The one numeric scalar field, the header's aside (``std_msgs/Float64.data``), of a bare topic."""
    names = [p for p in scalars if not p.startswith("header.")]
    if len(names) == 1:
        return names[0]
    raise InputError(
        f"topic {topic} ({msgtype}) has {len(names) or 'no'} numeric fields, so {arg('signal')} "
        f"must name one after the topic, e.g. {topic}.{names[0] if names else 'field'}; its "
        f"numeric fields are: {cut_list(names) or '(none)'}"
    )


def refuse_table(source: Path | Any, kind: str) -> InputError:
    """The error for reading a message log as a table: it is no table."""
    if str(source) == STDIN_NAME:
        return InputError(f"a {kind} cannot be read from standard input; pass the file name")
    return InputError(
        f"{source} is a {kind}, which holds messages on topics, not one table; choose a signal "
        f"with {arg('signal', _SIGNAL_FORM)} (`vibtool topics {source}` lists them)"
    )


def described(message: Any, path: str, kind: str, length: int | None) -> FieldInfo:
    """A numeric field as listed: an array's length (-1: as ``message`` holds it, if any) and
    element names (the ``name`` array beside it, as reading resolves ``field[name]``)."""
    names = None
    if message is not None and length is not None:
        parsed = parse_field_path(path)
        try:
            length = len(field_value(message, parsed)) if length == -1 else length
            names = element_names(field_value(message, (*parsed[:-1], "name")), length)
        except (LookupError, TypeError):
            pass
    return FieldInfo(path, kind, length, names)


#: ``(log_ns, header_ns, values)`` of one field's messages.
Arrays = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class TopicSamples:
    """What reading one field of one topic gave."""

    samples: Arrays
    msgtype: str
    has_stamp: bool
    declared: int | None
    notes: tuple[str, ...] = ()


def header_stamp_ns(message: Any, number: int, source: str) -> int | None:
    """``header.stamp`` of a decoded message in ns, checked to be a time (JSON holds anything)."""
    stamp = child(child(message, "header"), "stamp")
    for sec, nsec in (("sec", "nanosec"), ("secs", "nsecs"), ("sec", "nsec")):
        s, n = child(stamp, sec), child(stamp, nsec)
        if s is None or n is None:
            continue
        try:
            ns = int(s) * 1_000_000_000 + int(n)
            if not -(2**63) <= ns < 2**63:
                raise OverflowError(f"{ns} ns is beyond any time")
        except (TypeError, ValueError, OverflowError) as exc:
            raise DamagedLogError(
                f"{source}: message {number} has a header.stamp that is not a time ({exc})"
            ) from exc
        return ns
    return None


def gather(
    messages: Iterable[tuple[int, Any]],
    paths: dict[int, FieldPath],
    stamps: bool,
    source: str,
    progress: Progress,
) -> dict[int, Arrays | Exception]:
    """The field at each of ``paths`` in decoded ``(log_ns, message)`` pairs (or why not)."""
    rows: dict[int, list[tuple[int, int, float]]] = {k: [] for k in paths}
    out: dict[int, Arrays | Exception] = {}
    try:
        with progress:
            for done, (log_ns, message) in enumerate(messages, 1):
                stamp = (header_stamp_ns(message, done, source) or 0) if stamps else 0
                for k, path in paths.items():
                    if k in out:
                        continue
                    try:
                        value = float(field_value(message, path))
                    except (LookupError, TypeError, ValueError) as exc:
                        why = exc if isinstance(exc, LookupError) else "it is not a number"
                        shown = format_field_path(path)
                        out[k] = InputError(
                            f"{source}: message {done} has no usable {shown}: {why}"
                        )
                        continue
                    rows[k].append((log_ns, stamp, value))
                if len(out) == len(paths):
                    break
                progress.update()
    except (InputError, DataError) as exc:  # a damaged message: every field still read
        out.update({k: exc for k in paths if k not in out})
    for k in paths.keys() - out.keys():
        got = np.array(rows[k], dtype=[("log", "i8"), ("header", "i8"), ("value", "f8")])
        columns = (np.ascontiguousarray(got[f]) for f in ("log", "header", "value"))
        out[k] = tuple(columns)  # type: ignore[assignment]
    return out


def _time_source(
    request: SignalRequest, header_ns: np.ndarray | None, topic: str, msgtype: str
) -> tuple[str, str]:
    """``("header" | "log", why)`` for the time source ``request`` asks for."""
    if request.time_source == "log":
        # Part of a note, which compare prints as is (unspelled): so the flag, literally.
        return "log", "the log time of each message (--time-source log)"
    if header_ns is None:
        if request.time_source == "header":
            raise InputError(
                f"topic {topic} ({msgtype}) has no header.stamp, so "
                f"{arg('time_source', 'header')} cannot be used; pass "
                f"{arg('time_source', 'log')} (or auto) to use the log time"
            )
        return "log", f"the log time of each message ({msgtype} has no header)"
    if request.time_source == "auto" and not header_ns.any():
        return "log", "the log time of each message (every header.stamp is zero)"
    return "header", "header.stamp of each message"


def _checked_signal(
    seconds: np.ndarray, values: np.ndarray, request: SignalRequest, source: str, name: str
) -> Signal:
    """The samples through the checks every reader shares; without pandas when all are finite."""
    derived = dataclasses.replace(request, signal=name, time="time", time_unit="s", rate=None)
    if np.isfinite(values).all():
        return signal_from_plain(["time", name], seconds, values, derived, source=source)
    import pandas as pd

    frame = pd.DataFrame({"time": seconds, name: values})
    return signal_from_frame(frame, derived, source=source)


def build_signal(got: TopicSamples, request: SignalRequest, source: str, topic: str) -> Signal:
    """The checked :class:`~vibtool.series.request.Signal` of a topic's collected field."""
    log_ns, header_ns, values = got.samples
    if got.declared is not None and len(log_ns) != got.declared:
        warnings.warn(
            f"{source}: the log declares {got.declared} messages on {topic} but {len(log_ns)} "
            f"were read; the file may be truncated or its index out of date",
            VibtoolWarning,
            stacklevel=2,
        )
    which, why = _time_source(request, header_ns if got.has_stamp else None, topic, got.msgtype)
    t_ns = header_ns if which == "header" else log_ns
    if not len(t_ns):
        raise DataError(f"{source}: topic {topic} has no messages")
    kept, burst_note = _last_of_bursts(t_ns, topic) if which == "log" else (None, ())
    if kept is not None:
        t_ns, log_ns, values = t_ns[kept], log_ns[kept], values[kept]
    name = request.signal or topic
    try:
        signal = _checked_signal((t_ns - t_ns[0]) / 1e9, values, request, source, name)
    except DataError as exc:
        if which != "header":
            raise
        # Publishers that stamp badly are common; the log time is the usual way out.
        raise DataError(
            f"{exc.unspelled} (times are header.stamp; {arg('time_source', 'log')} uses when each "
            f"message was logged instead)"
        ) from exc
    time_note = (
        # the zero itself is said once, as start_utc (vibtool.series.clock)
        f"times are {why}, in seconds since the first sample "
        f"(row numbers count messages of {topic})"
    )
    # where the first kept sample lies on the log's own clock, what viewers line up by
    first_ns = int(log_ns[0]) + round(float(signal.time[0]) * 1e9)
    return dataclasses.replace(
        signal,
        time_name=f"{topic}.header.stamp" if which == "header" else "log_time",
        notes=(*got.notes, time_note, *burst_note, *signal.notes),
        unit=unit_of_field(got.msgtype, name.split(".", 1)[1]) if "." in name else None,
        start_utc_ns=first_ns,
        origin_ns=int(t_ns[0]),
        log_clock=_log_clock(t_ns, log_ns) if which == "header" else None,
    )


def _log_clock(t_ns: np.ndarray, log_ns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each message's time (s from the first stamp, increasing) and its log time (ns):
    where outputs stamp the samples of header-timed messages (the first message of
    a stamp that repeats)."""
    seconds = (t_ns - t_ns[0]) / 1e9
    order = np.argsort(seconds, kind="stable")
    ordered = seconds[order]
    first = np.flatnonzero(np.r_[True, ordered[1:] != ordered[:-1]])  # sorted: no np.unique
    return ordered[first], np.asarray(log_ns, dtype=np.int64)[order][first]


def _last_of_bursts(t_ns: np.ndarray, topic: str) -> tuple[np.ndarray | None, tuple[str, ...]]:
    """Keep the last message of each burst that shares one log time."""
    last = np.ones(t_ns.size, dtype=bool)
    last[:-1] = t_ns[1:] != t_ns[:-1]
    dropped = int(t_ns.size - np.count_nonzero(last))
    if not dropped:
        return None, ()
    bursts = int(np.count_nonzero(~last[:-1] & last[1:])) if t_ns.size > 1 else 0
    note = (
        f"{dropped} messages of {topic} share their log time with the next one (batched "
        f"delivery, {bursts} burst{'s' if bursts != 1 else ''}); the last of each burst is kept (use "
        f"{arg('time_source', 'header')} for the publisher's stamps)"
    )
    return last, (note,)


class MessageLog:
    """A message log, :meth:`open` for reading: its topics (name: type), their declared
    message counts (None: unknown) and the notes of opening it. Each format says how it
    opens, its messages as stored (:meth:`raw`: ``(topic, log_ns, data)`` of one topic's, or
    all), a topic's numeric :meth:`fields`, and how a topic decodes: :meth:`decoding` gives
    ``(resolve, stamps, messages, fast)``, a field text's path, whether header.stamp is read,
    the decoded ``(log_ns, message)`` pairs, and the fields read undecoded (or None)."""

    source: str
    topics: dict[str, str]
    declared: dict[str, int | None]
    notes: tuple[str, ...] = ()
    open: Callable[[str | None], AbstractContextManager[Any]]
    raw: Callable[[str | None], Iterator[tuple[str, int, Any]]]
    fields: Callable[[str, Any, str | None], tuple[FieldInfo, ...]]
    decoding: Callable[[str, SignalRequest], Any]

    def collect_many(
        self, fields: Sequence[tuple[str, str]], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """Fields of one topic (``(topic, field text)``), in one pass over its messages."""
        topic = fields[0][0]
        msgtype, declared = self.topics[topic], self.declared[topic]
        resolve, stamps, messages, fast = self.decoding(topic, request)
        out: dict[int, Any] = {}
        paths: dict[int, FieldPath] = {}
        for k, (_topic, text) in enumerate(fields):
            try:
                paths[k] = resolve(text)
            except InputError as exc:
                out[k] = exc
        got = fast(paths) if fast and paths else {}
        slow = {k: p for k, p in paths.items() if k not in got or len(got[k][0]) != declared}
        if slow:  # one pass, each message decoded
            progress = Progress(f"reading {topic}", declared)
            got |= gather(messages, slow, stamps, self.source, progress)
        out |= got
        return [
            got
            if isinstance(got := out[k], Exception)
            else TopicSamples(got, msgtype, stamps, declared, self.notes)
            for k in range(len(fields))
        ]

    def inventory(self, fmt: str, ros_distro: str | None, *, timing: bool = True) -> LogInventory:
        """Every topic with its timing (``timing``) and the numeric fields of its first message."""
        with self.open(ros_distro):
            times = {name: array("q") for name in self.topics}
            first: dict[str, Any] = {}
            if timing:
                counts = self.declared.values()
                total = None if None in counts else sum(counts)  # type: ignore[arg-type]
                with Progress(f"listing {self.source}", total) as progress:
                    # a damaged chunk mid-file is an error, never a silent partial count
                    for topic, log_ns, data in self.raw(None):
                        times[topic].append(log_ns)
                        first.setdefault(topic, data)
                        progress.update()
            else:
                for name in self.topics:
                    got = next(self.raw(name), None)
                    if got is not None:
                        first[name] = got[2]
            topics = tuple(
                TopicInfo(
                    name,
                    msgtype,
                    Timing.of_ns(np.frombuffer(times[name], dtype=np.int64)),
                    self.fields(name, first.get(name), ros_distro),
                    self.declared[name],
                )
                for name, msgtype in sorted(self.topics.items())
            )
            notes = list(self.notes)
        if None in self.declared.values():
            notes.append(f"{self.source} has no Statistics record; counts are of the messages read")
        elif timing:
            notes += [
                f"{t.name}: {t.declared_count} messages declared, {t.timing.count} read"
                for t in topics
                if t.timing.count != t.declared_count
            ]
        return LogInventory(self.source, fmt, topics, notes=tuple(notes))


class MessageReader(BaseReader):
    """A message-log format: its :class:`Declared`, and its :meth:`log`, the
    :class:`MessageLog` of a path (:class:`InputError` if it is damaged)."""

    declared: ClassVar[Declared]
    log: Callable[[Path], MessageLog]

    def __init_subclass__(cls, declared: Declared, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.declared, cls.name, cls.kind = declared, declared.name, declared.kind
        cls.suffixes, cls.magic = declared.suffixes, declared.magic
        cls.folder_marker = declared.folder_marker

    def sniff(self, head: bytes) -> bool:
        """The file starts as the format's files do."""
        return head.startswith(self.declared.sniffed or self.magic)

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Read several signals, the log opened once and each topic's fields collected together."""
        if not requests:
            return []
        if not isinstance(source, Path):
            raise refuse_table(STDIN_NAME, self.kind)
        name = str(source)
        request = requests[0]  # the requests differ only in the signal
        if request.time is not None or request.rate is not None or request.time_unit != "auto":
            raise InputError(
                f"{name} is a message log: its times come from header.stamp or the log time "
                f"(choose with {arg('time_source')}), so {arg('time')}, {arg('rate')} and "
                f"{arg('time_unit')} do not apply"
            )
        opening: list[warnings.WarningMessage] = []
        by_topic: dict[str, list[tuple[str, str]]] = {}
        with keep_open(), self._explained(source), shared(opening):
            with self.log(source).open(request.ros_distro) as opened:
                chosen = [_attempt(choose_topic, r.signal, opened.topics, name) for r in requests]
                for choice, _ in chosen:
                    if not isinstance(choice, Exception):
                        by_topic.setdefault(choice[0], []).append(choice)
                # each topic's fields in one pass, with the warnings of reading it
                got = {t: _attempt(opened.collect_many, f, request) for t, f in by_topic.items()}
        outcomes = []
        for r, (choice, said) in zip(requests, chosen):
            before: tuple[warnings.WarningMessage, ...] = (*opening, *said)
            if not isinstance(choice, Exception):
                topic, (items, collecting) = choice[0], got[choice[0]]
                before = (*before, *collecting)
                k = by_topic[topic].index(choice)
                choice = items if isinstance(items, Exception) else items[k]
            if isinstance(choice, Exception):
                outcomes.append(SignalOutcome(error=self._explain(choice, source), warnings=before))
            else:
                outcomes.append(attempt(partial(build_signal, choice, r, name, topic), before))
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
            inv = self.log(source).inventory(self.name, ros_distro, timing=timing)
        return dataclasses.replace(inv, warnings=texts(said))

    def _explain(self, exc: Any, source: Path) -> VibtoolError:
        """``exc``, a damage saying how the log was read."""
        if isinstance(exc, DamagedLogError):
            explained = DamagedLogError(f"{exc.args[0]} ({read_as(self, source)})")
            explained.__cause__ = exc
            return explained
        return exc

    @contextmanager
    def _explained(self, source: Path) -> Iterator[None]:
        try:
            yield
        except DamagedLogError as exc:
            raise self._explain(exc, source) from exc

    def read_table(self, source: Path | BinaryIO) -> pd.DataFrame:
        """A message log holds messages, not a table: always raises :class:`InputError`."""
        raise refuse_table(source_name(source), self.kind)


def _attempt(call: Any, *args: Any) -> tuple[Any, tuple[warnings.WarningMessage, ...]]:
    """What ``call(*args)`` returns, or its :class:`VibtoolError`; and its warnings."""
    said: list[warnings.WarningMessage] = []
    try:
        with recorded(said):
            result = call(*args)
    except VibtoolError as exc:
        result = exc
    return result, tuple(said)  # recorded once the block is left
