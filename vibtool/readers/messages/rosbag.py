"""Opening and decoding logs through ``rosbags``: ROS 1 bags, ROS 2 bags and ROS 2 MCAP files."""

from __future__ import annotations

import re
import warnings
from array import array
from collections.abc import Callable, Collection, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ...errors import DataError, InputError, VibtoolWarning, arg, quote
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo, element_names
from ._fastcdr import SQLITE_MAGIC, fast_fields
from .files import HeldPath
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageReader,
    Samples,
    TopicSamples,
    cdr_errors,
    damaged,
    guarded,
    header_stamp_ns,
    library_text,
    rosbags_errors,
    single_numeric_field,
)
from .rosmsg import (
    DEFAULT_DISTRO,
    FieldPath,
    NameKey,
    field_value,
    format_field_path,
    has_header,
    leaf_fields,
    parse_field_path,
    resolve_path,
    typestore_for,
)

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import Connection

__all__ = ["Rosbag1Reader", "Rosbag2Reader", "open_rosbags"]


@contextmanager
def open_rosbags(paths: list[Path], source: str, ros_distro: str | None) -> Iterator[AnyReader]:
    """Open ``paths`` with rosbags' ``AnyReader``; errors name the file and say what is wrong."""
    from rosbags.highlevel import AnyReaderError

    held: list[Path] = [HeldPath(p) for p in paths]
    try:
        try:
            reader = _opened(held, ros_distro)
        except AnyReaderError as exc:
            missing = "files are missing" in str(exc) and held[0].is_dir()
            listed = re.findall(r"'([^']+)'", str(exc)) if missing else []
            there = (
                []
                if not listed
                else [p for p in sorted(held[0].iterdir()) if p.suffix in (".db3", ".mcap")]
            )
            if not (listed and there):
                raise
            warnings.warn(
                f"{source}: metadata.yaml lists {', '.join(Path(n).name for n in listed)}, "
                f"which the folder does not hold; reading the storage files that are there "
                f"directly: {', '.join(p.name for p in there)}",
                VibtoolWarning,
                stacklevel=3,
            )
            reader = _opened(there, ros_distro)
    except rosbags_errors() as exc:  # what rosbags and its storage back ends raise on bad bytes
        raise damaged(source, exc) from exc
    try:
        _check_connections(reader.connections, source)
        _check_types(reader, source)
        yield reader
    finally:
        reader.close()


def _opened(paths: list[Path], ros_distro: str | None) -> AnyReader:
    from rosbags.highlevel import AnyReader, AnyReaderError

    try:
        # Most bags carry their definitions; building a distribution's type store
        # (humble imports every older one) costs a third of a second, so only
        # bags without definitions pay for it.
        reader = AnyReader(paths)
        reader.open()
    except AnyReaderError as exc:
        if "no type definitions" not in str(exc):
            raise
        reader = AnyReader(paths, default_typestore=typestore_for(ros_distro))
        reader.open()
    return reader


def storages(reader: AnyReader) -> list[Any]:
    """The storage readers of an open ROS 2 log (none for ROS 1 bags), in the order read."""
    out: list[Any] = []
    for part in reader.readers:
        storage = getattr(part, "storage", None)
        if storage is not None:
            out.extend(getattr(storage, "storages", [storage]))
    return out


def _check_types(reader: AnyReader, source: str) -> None:
    """Refuse a type that holds itself: no ROS message can, and rosbags would recurse
    without end building its (de)serializer. Only definitions a log carries can."""
    from rosbags.interfaces import Nodetype

    fielddefs = reader.typestore.fielddefs
    done: set[str] = set()

    def visit(msgtype: str, trail: list[tuple[str, str]]) -> None:
        if msgtype in done or msgtype not in fielddefs:
            return  # an unknown type: the readers say so when they meet it
        for name, field in fielddefs[msgtype][1]:
            kind, detail = cast("tuple[Any, Any]", field)
            if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
                kind, detail = detail[0]  # the element's kind and type
            if kind != Nodetype.NAME:
                continue
            inner = str(detail)
            here = [*trail, (msgtype, name)]
            held = [k for k, (outer, _) in enumerate(here) if outer == inner]
            if held:
                path = " > ".join(f"{outer}.{field}" for outer, field in here[held[0] :])
                raise DamagedLogError(
                    f"cannot read {source}: its message type {inner} holds itself "
                    f"({quote(path, 200)}), which no message can; its type definitions "
                    f"are damaged"
                )
            visit(inner, here)
        done.add(msgtype)

    for connection in reader.connections:
        visit(connection.msgtype, [])


def _check_connections(connections: Collection[Connection], source: str) -> None:
    """The topics a storage declares are what rosbags' users assume: text, and integer counts."""
    folder = Path(source).is_dir()
    damaged = "its metadata.yaml is damaged" if folder else "the log is damaged"
    for connection in connections:
        for label, value, kind in (
            ("name", connection.topic, str),
            ("message type", connection.msgtype, str),
            ("message count", connection.msgcount, int),
        ):
            if not isinstance(value, kind) or isinstance(value, bool):
                what = "text" if kind is str else "an integer"
            elif isinstance(value, str) and len(value) > MAX_NAME_CHARS:
                what = f"a name of at most {MAX_NAME_CHARS} characters"
            else:
                continue
            raise DamagedLogError(
                f"cannot read {source}: the {label} of topic {quote(connection.topic)} "
                f"(connection {connection.id}) is {quote(value)}, not {what}; {damaged}"
            )


def raw_messages(
    reader: AnyReader, source: str, connections: Collection[Connection] = ()
) -> Iterator[tuple[Connection, int, bytes]]:
    """The raw messages of an open log (``connections``: only these), each checked."""
    done = 0
    for connection, log_ns, raw in guarded(reader.messages(connections), source, rosbags_errors()):
        done += 1
        if (
            not isinstance(log_ns, int)
            or isinstance(log_ns, bool)
            or not -(2**63) <= log_ns < 2**63
        ):
            raise DamagedLogError(
                f"cannot read {source}: message {done} (on {connection.topic}) has the time "
                f"{quote(log_ns)}, not an integer of nanoseconds; the log is damaged"
            )
        if not isinstance(raw, bytes | memoryview):
            raise DamagedLogError(
                f"cannot read {source}: message {done} (on {connection.topic}) holds "
                f"{quote(raw)}, not bytes; the log is damaged"
            )
        yield connection, log_ns, raw


def topics_of(reader: AnyReader) -> tuple[dict[str, str], dict[str, int]]:
    """The topics of an open log with their types, and the message counts it declares."""
    infos = reader.topics
    types = {name: info.msgtype or "(several types)" for name, info in infos.items()}
    return types, {name: info.msgcount for name, info in infos.items()}


class Decoder:
    """Deserialise raw messages of one type, falling back to a distribution's definition."""

    def __init__(
        self,
        reader: AnyReader,
        msgtype: str,
        ros_distro: str | None,
        source: str,
        *,
        distro_first: bool = False,
    ) -> None:
        self.reader, self.msgtype, self.source = reader, msgtype, source
        self.ros_distro = ros_distro
        self._decode: Callable[[bytes], Any] = lambda raw: reader.deserialize(raw, msgtype)
        self._fell_back = not reader.is2  # ROS 1 bags always carry full definitions
        #: The type store whose definition decodes the messages.
        self.typestore = reader.typestore
        if distro_first:
            # The stored definition lacks the field asked for: use the distribution's.
            self._use(typestore_for(ros_distro))

    def _use(self, store: Any) -> None:
        self.typestore = store
        self._decode = lambda raw: store.deserialize_cdr(raw, self.msgtype)
        self._fell_back = True

    def __call__(self, raw: bytes, number: int) -> Any:
        try:
            return self._decode(raw)
        except cdr_errors() as exc:  # the bytes do not fit the definition
            if not self._fell_back:
                self._fell_back = True
                fallback = self._fallback(raw)
                if fallback is not None:
                    return fallback
            raise DamagedLogError(
                f"cannot decode message {number} of type {self.msgtype} in {self.source}: "
                f"{library_text(exc)}; the message is damaged, or the type definition the log "
                f"stores does not fit it"
            ) from exc

    def _fallback(self, raw: bytes) -> Any:
        store = typestore_for(self.ros_distro)
        if self.msgtype not in store.fielddefs:
            return None
        try:
            message = store.deserialize_cdr(raw, self.msgtype)
        except cdr_errors():  # the distribution's definition does not fit either
            return None
        warnings.warn(
            f"{self.source}: the type definition of {self.msgtype} stored in the log does not "
            f"match its messages (it is probably truncated); decoded them with the "
            f"{self.ros_distro or DEFAULT_DISTRO} definition instead ({arg('ros_distro')})",
            VibtoolWarning,
            stacklevel=4,
        )
        self._use(store)
        return message


def types_note(reader: AnyReader, ros_distro: str | None) -> str | None:
    """Say so when the log has no type definitions and the distribution's were assumed."""
    from rosbags.interfaces import MessageDefinitionFormat

    if not reader.connections or any(
        c.msgdef.format != MessageDefinitionFormat.NONE for c in reader.connections
    ):
        return None
    # A note, which compare and topics print as is (unspelled): so the flag, literally.
    return (
        f"the log holds no message definitions; assumed the ROS {ros_distro or DEFAULT_DISTRO} "
        f"types (choose others with --ros-distro)"
    )


def rosbags_inventory(
    path: Path, fmt: str, ros_distro: str | None, *, timing: bool = True
) -> LogInventory:
    """What a log that rosbags reads holds: every topic with its timing and numeric fields."""
    source = str(path)
    with open_rosbags([path], source, ros_distro) as reader:
        # a folder whose metadata.yaml disagrees with its storage (QoS, file list) is read
        # from the storage files themselves
        folder = Path(str(reader.paths[0])).is_dir()
        storage = [Path(str(s.path)) for s in storages(reader)] if folder else []
        if not timing:
            quick, unread = _first_fields(reader, source, ros_distro)
            if unread and storage:  # as below: the storage holds them
                with open_rosbags(storage, source, ros_distro) as files:
                    again = {t.name: t for t in _first_fields(files, source, ros_distro)[0]}
                quick = [again.get(t.name, t) if t.name in unread else t for t in quick]
            return LogInventory(source, fmt, tuple(quick))
        topics = _rosbags_topics(reader, source, ros_distro)
        notes = [n for n in [types_note(reader, ros_distro)] if n]
    short = [t for t in topics if t.declared_count and t.timing.count < t.declared_count]
    if short and storage:
        # metadata.yaml disagrees with the storage (QoS, file list): read the storage itself.
        with open_rosbags(storage, source, ros_distro) as reader:
            direct = {t.name: t for t in _rosbags_topics(reader, source, ros_distro)}
        names = ", ".join(p.name for p in storage)
        notes.append(
            f"reading the folder gave fewer messages than metadata.yaml declares on "
            f"{', '.join(t.name for t in short)} (its QoS or file list disagrees with the "
            f"storage); counted {names} directly instead"
        )
        topics = [_keep_declared(direct.get(t.name, t), t) if t in short else t for t in topics]
    for topic in topics:
        if topic.declared_count is not None and topic.timing.count != topic.declared_count:
            notes.append(
                f"{topic.name}: {topic.declared_count} messages declared, {topic.timing.count} read"
            )
    return LogInventory(source, fmt, tuple(topics), notes=tuple(notes))


def _keep_declared(direct: TopicInfo, declared: TopicInfo) -> TopicInfo:
    return TopicInfo(
        direct.name, direct.type, direct.timing, direct.fields, declared.declared_count
    )


def _rosbags_topics(reader: AnyReader, source: str, ros_distro: str | None) -> list[TopicInfo]:
    """One pass over every message: log times per topic, the first message of each decoded."""
    infos = reader.topics
    times: dict[str, array] = {name: array("q") for name in infos}
    first: dict[str, bytes] = {}
    # the connections' counts are checked; metadata.yaml's total is not
    total = sum(c.msgcount for c in reader.connections)
    with Progress(f"listing {source}", total) as progress:
        # a damaged chunk mid-file is an error, never a silent partial count
        for conn, log_ns, raw in raw_messages(reader, source):
            times[conn.topic].append(log_ns)
            first.setdefault(conn.topic, raw)
            progress.update()
    topics = []
    for name, info in sorted(infos.items()):
        msgtype = info.msgtype or "(several types)"
        fields = _rosbags_fields(reader, msgtype, first.get(name), source, ros_distro)
        timing = Timing.of_ns(np.frombuffer(times[name], dtype=np.int64))
        topics.append(TopicInfo(name, msgtype, timing, fields, info.msgcount))
    return topics


def _first_fields(
    reader: AnyReader, source: str, ros_distro: str | None
) -> tuple[list[TopicInfo], set[str]]:
    """Each topic's fields from its first message alone, and the topics that gave none."""
    topics, unread = [], set()
    for name, info in sorted(reader.topics.items()):
        msgtype = info.msgtype or "(several types)"
        raw = next((m[2] for m in raw_messages(reader, source, info.connections)), None)
        if raw is None and info.msgcount:
            unread.add(name)
        fields = _rosbags_fields(reader, msgtype, raw, source, ros_distro)
        topics.append(TopicInfo(name, msgtype, Timing(0, samples=0), fields, info.msgcount))
    return topics, unread


def _rosbags_fields(
    reader: AnyReader, msgtype: str, raw: bytes | None, source: str, ros_distro: str | None
) -> tuple[FieldInfo, ...]:
    decoder = Decoder(reader, msgtype, ros_distro, source)
    message = None
    if raw is not None:
        try:
            message = decoder(raw, 1)
        except InputError:
            message = None  # listed from the type alone; reading it will say what is wrong
    try:
        # The decoder's store: the distribution's when the stored definition was truncated.
        leaves = [leaf for leaf in leaf_fields(msgtype, decoder.typestore) if leaf.numeric]
    except InputError:
        return ()
    out = []
    for leaf in leaves:
        length = leaf.count
        path = tuple(leaf.path.split("."))
        if length == -1 and message is not None:
            try:
                length = len(field_value(message, path))
            except (AttributeError, TypeError, LookupError):
                length = -1
        names = None
        if length is not None and message is not None:
            try:  # the ``name`` array beside it, as readers resolve ``field[name]``
                holder = field_value(message, path[:-1])
                names = element_names(getattr(holder, "name", None), length)
            except (AttributeError, TypeError, LookupError):
                names = None
        out.append(FieldInfo(leaf.path, leaf.type, length, names))
    return tuple(out)


class RosbagsLog:
    """A message log read through rosbags."""

    def __init__(self, path: Path) -> None:
        self.path, self.source = path, str(path)

    @contextmanager
    def open(self, ros_distro: str | None) -> Iterator[_OpenBag]:
        """The open log: its topics, and one topic's field on request."""
        with open_rosbags([self.path], self.source, ros_distro) as reader:
            yield _OpenBag(reader, self.source)

    def inventory(self, fmt: str, ros_distro: str | None, *, timing: bool = True) -> LogInventory:
        """Every topic with its timing and numeric fields (see :func:`rosbags_inventory`)."""
        return rosbags_inventory(self.path, fmt, ros_distro, timing=timing)


class _OpenBag:
    """A log open in rosbags' ``AnyReader``."""

    def __init__(self, reader: AnyReader, source: str) -> None:
        self.reader, self.source = reader, source
        self.storage = storages(reader)
        self.topics, self.declared = topics_of(reader)

    def collect_many(
        self, fields: Sequence[tuple[str, str]], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """Fields of one topic (``(topic, field text)``), in one pass over its messages."""
        topic = fields[0][0]
        texts = [text for _topic, text in fields]
        reader, storage, source = self.reader, self.storage, self.source
        msgtype = self.topics[topic]
        declared = self.declared[topic]
        out: list[TopicSamples | Exception | None] = [None] * len(texts)
        plans: list[_Plan] = []
        for k, text in enumerate(texts):
            try:
                path, store, distro = _resolve(reader, topic, msgtype, text, request.ros_distro)
            except InputError as exc:
                out[k] = exc
                continue
            stamps = request.time_source != "log" and has_header(msgtype, store)
            plans.append(_Plan(k, path, store, distro, stamps))
        got: dict[int, Samples | Exception] = {}
        if storage:
            got = {k: v for k, v in _fast(storage, topic, msgtype, plans).items() if v is not None}
        slow = [p for p in plans if p.k not in got or len(_samples(got[p.k])) != declared]
        for group in _by_decoder(slow):
            got.update(_slow(reader, topic, msgtype, group, request, source))
        notes = [n for n in [types_note(reader, request.ros_distro)] if n]
        again = [
            p
            for p in plans
            if not isinstance(got[p.k], Exception) and len(_samples(got[p.k])) < declared
        ]
        direct: dict[int, Samples | Exception] = {}
        files = [Path(str(s.path)) for s in storage]
        if again and files and Path(str(reader.paths[0])).is_dir():
            for group in _by_decoder(again):
                direct.update(_from_storage(files, topic, group, request, source))
        names = ", ".join(p.name for p in files)
        for plan in plans:
            samples = got[plan.k]
            more = list(notes)
            if plan.k in direct:
                read = len(_samples(samples))
                samples = direct[plan.k]
                if not isinstance(samples, Exception):
                    warnings.warn(
                        f"{source}: metadata.yaml declares {declared} messages on {topic} but "
                        f"reading the folder gave {read} (its QoS or file list disagrees with "
                        f"the storage); read {names} directly instead and got {len(samples)}",
                        VibtoolWarning,
                        stacklevel=4,
                    )
                    more.append(
                        f"read {topic} from {names} directly: metadata.yaml disagrees with it"
                    )
            out[plan.k] = (
                samples
                if isinstance(samples, Exception)
                else TopicSamples(samples, msgtype, plan.stamps, declared, tuple(more))
            )
        return [item for item in out if item is not None]


@dataclass(frozen=True)
class _Plan:
    """One field to collect: its place among the fields asked for, and how to read it."""

    k: int
    path: FieldPath
    store: Any
    distro: bool  # the field is in the distribution's definition, not the stored one
    stamps: bool


def _samples(got: Samples | Exception) -> Samples:
    if isinstance(got, Exception):
        raise got
    return got


def _by_decoder(plans: list[_Plan]) -> list[list[_Plan]]:
    """The plans one decoding pass serves: those of one type store (stored or the distribution's)."""
    groups: dict[bool, list[_Plan]] = {}
    for plan in plans:
        groups.setdefault(plan.distro, []).append(plan)
    return list(groups.values())


def _resolve(
    reader: AnyReader, topic: str, msgtype: str, text: str, ros_distro: str | None
) -> tuple[FieldPath, Any, bool]:
    """The parsed path, the type store that has it, and whether that is the distribution's."""
    store = reader.typestore
    leaves = leaf_fields(msgtype, store)
    if text == "":
        numeric = [leaf.path for leaf in leaves if leaf.numeric and leaf.count is None]
        numeric = [p for p in numeric if not p.startswith("header.")]
        text = single_numeric_field(numeric, topic, msgtype)
    path = parse_field_path(text)
    try:
        resolve_path(msgtype, path, store, topic=topic)
    except InputError:
        # A truncated stored definition lacks fields the distribution's has.
        fallback = typestore_for(ros_distro)
        if msgtype not in fallback.fielddefs or leaf_fields(msgtype, fallback) == leaves:
            raise
        resolve_path(msgtype, path, fallback, topic=topic)
        warnings.warn(
            f"{reader.paths[0]}: the type definition of {msgtype} stored in the log has no "
            f"{text!r} (it is probably truncated); using the {ros_distro or DEFAULT_DISTRO} "
            f"definition instead ({arg('ros_distro')})",
            VibtoolWarning,
            stacklevel=4,
        )
        return path, fallback, True
    return path, store, False


def _fast(
    files: list[Any], topic: str, msgtype: str, plans: list[_Plan]
) -> dict[int, Samples | None]:
    """The fields through :func:`vibtool.readers.messages._fastcdr.fast_fields` (None: it declines)."""
    out: dict[int, Samples | None] = {p.k: None for p in plans}
    plain = [p for p in plans if not any(isinstance(step, NameKey) for step in p.path)]
    stores: dict[int, list[_Plan]] = {}
    for plan in plain:
        stores.setdefault(id(plan.store), []).append(plan)
    for group in stores.values():
        paths = [tuple(step for step in p.path if isinstance(step, str | int)) for p in group]
        parts = [fast_fields(file, topic, msgtype, paths, group[0].store) for file in files]
        for j, plan in enumerate(group):
            if any(part[j] is None for part in parts):
                continue
            if len(parts) == 1:
                got = parts[0][j]
                assert got is not None
                out[plan.k] = Samples.of_arrays(got.log_ns, got.header_ns, got.values)
                continue
            samples = Samples()
            for part in parts:
                got = part[j]
                assert got is not None
                samples.extend(got.log_ns, got.header_ns, got.values)
            # Split bags: files in the order listed, messages merged by log time as rosbags does.
            out[plan.k] = samples.sorted_by_log_time()
    return out


def _slow(
    reader: AnyReader,
    topic: str,
    msgtype: str,
    plans: list[_Plan],
    request: SignalRequest,
    source: str,
) -> dict[int, Samples | Exception]:
    """One pass over the topic's messages: deserialise each and keep the fields."""
    connections = [c for c in reader.connections if c.topic == topic]
    decode = Decoder(reader, msgtype, request.ros_distro, source, distro_first=plans[0].distro)
    stamps = plans[0].stamps
    out: dict[int, Samples | Exception] = {p.k: Samples() for p in plans}
    live = list(plans)
    done = 0
    try:
        with Progress(f"reading {topic}", sum(c.msgcount for c in connections)) as progress:
            for _conn, log_ns, raw in raw_messages(reader, source, connections):
                done += 1
                message = decode(raw, done)
                stamp = (header_stamp_ns(message) or 0) if stamps else 0
                for plan in list(live):
                    try:
                        value = _number(message, plan.path, done, source)
                    except InputError as exc:
                        out[plan.k] = exc
                        live.remove(plan)
                        continue
                    samples = out[plan.k]
                    assert isinstance(samples, Samples)
                    samples.add(log_ns, value, stamp)
                if not live:
                    break
                progress.update()
    except (InputError, DataError) as exc:
        for plan in live:
            out[plan.k] = exc
    return out


def _number(message: Any, path: FieldPath, number: int, source: str) -> float:
    try:
        return float(field_value(message, path))
    except LookupError as exc:
        raise InputError(
            f"{source}: message {number} has no {format_field_path(path)}: {exc}"
        ) from exc


def _from_storage(
    storage: list[Path],
    topic: str,
    plans: list[_Plan],
    request: SignalRequest,
    source: str,
) -> dict[int, Samples | Exception]:
    """Read the topic from the storage files directly, ignoring metadata.yaml."""
    try:
        with open_rosbags(storage, source, request.ros_distro) as reader:
            types, _ = topics_of(reader)
            msgtype = types.get(topic)
            if msgtype is None:
                names = ", ".join(p.name for p in storage)
                raise InputError(f"{source}: topic {topic} is in metadata.yaml but not in {names}")
            return _slow(reader, topic, msgtype, plans, request, source)
    except (InputError, DataError) as exc:
        return {p.k: exc for p in plans}


#: The first line of every ROS 1 bag of format 2.0 (the only one rosbags reads).
MAGIC = b"#ROSBAG V2.0\n"


class Rosbag1Reader(MessageReader):
    """ROS 1 bags; types come from the definitions every bag embeds."""

    name = "rosbag1"
    kind = "ROS 1 bag"
    magic = MAGIC
    suffixes = (".bag",)
    stdin_refusal = "a ROS 1 bag cannot be read from standard input; pass the file name"

    def sniff(self, head: bytes) -> bool:
        """ROS 1 bags start with ``#ROSBAG V`` (format 2.0 is the one read; others are refused)."""
        return head.startswith(b"#ROSBAG V")

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""

        return RosbagsLog(path)


#: The file every ROS 2 bag folder holds.
METADATA = "metadata.yaml"
#: Every SQLite database starts with a header of this many bytes.
_SQLITE_HEADER = 100


def is_bag_folder(path: Path) -> bool:
    """True if ``path`` is a folder holding a ROS 2 bag's ``metadata.yaml``."""
    return path.is_dir() and (path / METADATA).is_file()


class Rosbag2Reader(MessageReader):
    """ROS 2 bags: folders (see :func:`is_bag_folder`) and ``.db3`` files."""

    name = "rosbag2"
    kind = "ROS 2 bag"
    magic = SQLITE_MAGIC
    suffixes = (".db3",)
    folder_marker = METADATA
    stdin_refusal = "a ROS 2 bag cannot be read from standard input; pass its path"

    def sniff(self, head: bytes) -> bool:
        """sqlite3 storage files start with the SQLite header."""
        return head.startswith(SQLITE_MAGIC)

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""

        if path.is_dir():
            if not is_bag_folder(path):
                raise InputError(
                    f"{path} is a folder without metadata.yaml, so it is not a ROS 2 bag"
                )
            return RosbagsLog(path)
        size = path.stat().st_size
        if size < _SQLITE_HEADER:
            raise DamagedLogError(
                f"cannot read {path}: it is {size} bytes, shorter than the {_SQLITE_HEADER}-byte "
                f"header every SQLite database starts with: the file is truncated"
            )
        if path.suffix.lower() != ".db3":
            raise InputError(
                f"{path} is a ROS 2 bag's SQLite storage file, which rosbags reads only under a "
                f"name ending .db3: copy or link it as {path.with_suffix('.db3').name}"
            )
        return RosbagsLog(path)
