"""Opening and decoding logs through ``rosbags``: ROS 1 bags, ROS 2 bags and ROS 2 MCAP files."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import InputError, VibtoolWarning, arg, quote
from ...series.request import SignalRequest
from ..contents import FieldInfo
from . import ROSBAG1, ROSBAG2
from ._fastcdr import fast_fields
from .files import HeldPath, read_head
from .reader import (
    MAX_NAME_CHARS,
    DamagedLogError,
    MessageLog,
    MessageReader,
    described,
    guarded,
    is_damage,
    library_text,
    mapped,
    single_numeric_field,
)
from .rosmsg import (
    DEFAULT_DISTRO,
    FieldPath,
    NameKey,
    has_header,
    leaf_fields,
    parse_field_path,
    resolve_path,
    typestore_for,
)

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import Connection


@contextmanager
def open_rosbags(
    path: Path | Sequence[Path], source: str, ros_distro: str | None
) -> Iterator[AnyReader]:
    """``path`` (a bag, or a bag's storage files) open in rosbags' ``AnyReader``, checked."""
    from rosbags.highlevel import AnyReader, AnyReaderError

    paths = [HeldPath(p) for p in ([path] if isinstance(path, Path) else path)]

    with mapped(source):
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
    try:
        _check_connections(reader, source)
        yield reader
    finally:
        reader.close()


def _check_connections(reader: AnyReader, source: str) -> None:
    """The topics a storage declares are what rosbags' users assume: text, and integer counts."""
    damaged = "its metadata.yaml is damaged" if Path(source).is_dir() else "the log is damaged"
    for connection in reader.connections:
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
    reader: AnyReader, source: str, connections: Sequence[Connection] = ()
) -> Iterator[tuple[Connection, int, bytes]]:
    """The raw messages of an open log (``connections``: only these), each checked."""
    messages = guarded(reader.messages(connections), source)
    for done, (connection, log_ns, raw) in enumerate(messages, 1):
        # a damaged SQLite row can hold any value: a traceback further on
        if type(log_ns) is not int or not -(2**63) <= log_ns < 2**63:
            what = f"has the time {quote(log_ns)}, not an integer of nanoseconds"
        elif not isinstance(raw, bytes | memoryview):
            what = f"holds {quote(raw)}, not bytes"
        else:
            yield connection, log_ns, raw
            continue
        raise DamagedLogError(
            f"cannot read {source}: message {done} (on {connection.topic}) {what}; the log is "
            f"damaged"
        )


def typestore_of(reader: AnyReader, msgtype: str, raw: bytes | None, distro: str | None) -> Any:
    """The type store that decodes ``msgtype``: the log's, or the distribution's where the
    log's definition does not fit the first message ``raw`` (truncated, say)."""
    store = reader.typestore
    if raw is None or not reader.is2:  # ROS 1 bags always carry full definitions
        return store
    for candidate in (store, typestore_for(distro)):
        try:
            candidate.deserialize_cdr(raw, msgtype)
        except Exception as exc:
            if not is_damage(exc):
                raise
            continue
        if candidate is not store:
            warnings.warn(
                f"{reader.paths[0]}: the type definition of {msgtype} stored in the log does "
                f"not match its messages (it is probably truncated); decoded them with the "
                f"{distro or DEFAULT_DISTRO} definition instead ({arg('ros_distro')})",
                VibtoolWarning,
                stacklevel=4,
            )
        return candidate
    return store  # neither fits: decoding says what is wrong


def decoder(
    reader: AnyReader, store: Any, msgtype: str, source: str
) -> Callable[[bytes, int], Any]:
    """Deserialise a raw message (its number, for errors) with ``store``'s definition."""
    deserialize = reader.deserialize if store is reader.typestore else store.deserialize_cdr

    def decode(raw: bytes, number: int) -> Any:
        try:
            return deserialize(raw, msgtype)
        except Exception as exc:
            if not is_damage(exc):
                raise
            raise DamagedLogError(
                f"cannot decode message {number} of type {msgtype} in {source}: "
                f"{library_text(exc)}; the message is damaged, or the type definition the log "
                f"stores does not fit it"
            ) from exc

    return decode


class RosbagsLog(MessageLog):
    """A message log read through rosbags; open, its topics and their fields on request."""

    def __init__(self, path: Path) -> None:
        self.path, self.source = path, str(path)

    @contextmanager
    def open(self, ros_distro: str | None) -> Iterator[RosbagsLog]:
        from rosbags.interfaces import MessageDefinitionFormat as DefinitionFormat

        with ExitStack() as stack:
            reader = stack.enter_context(open_rosbags(self.path, self.source, ros_distro))
            # the storage files of a ROS 2 bag folder as rosbags found them (none for a file)
            storage = getattr(reader.readers[0], "storage", None)
            files = [Path(str(part.path)) for part in getattr(storage, "storages", ())]
            self.notes: tuple[str, ...] = ()
            with mapped(self.source):
                none = (
                    c.msgcount and next(reader.messages([c]), None) is None
                    for c in reader.connections
                )
                disagrees = files and any(none)
            if disagrees:
                # rosbags matches metadata.yaml's connections to the storage's, QoS
                # included, and yields nothing where they differ (rosbag2's own test bags
                # do): the storage files themselves hold the messages
                reader = stack.enter_context(open_rosbags(files, self.source, ros_distro))
                names = ", ".join(f.name for f in files)
                self.notes = (
                    f"metadata.yaml's QoS disagrees with its storage's, so rosbags reads "
                    f"none of its messages; read {names} directly instead",
                )
            connections = reader.connections
            if connections and all(c.msgdef.format == DefinitionFormat.NONE for c in connections):
                # a note, which compare and topics print as is (unspelled): so the flag, literally
                self.notes += (
                    f"the log holds no message definitions; assumed the ROS "
                    f"{ros_distro or DEFAULT_DISTRO} types (choose others with --ros-distro)",
                )
            self.reader = reader
            infos = reader.topics
            self.topics = {name: info.msgtype or "(several types)" for name, info in infos.items()}
            self.declared = {name: info.msgcount for name, info in infos.items()}
            yield self

    def decoding(self, topic: str, request: SignalRequest) -> Any:
        """Through the type store that fits the topic's first message; fast where it can."""
        reader, msgtype, source = self.reader, self.topics[topic], self.source
        connections = [c for c in reader.connections if c.topic == topic]
        first = next(raw_messages(reader, source, connections), None)
        store = typestore_of(reader, msgtype, first and first[2], request.ros_distro)
        decode = decoder(reader, store, msgtype, source)
        raw = raw_messages(reader, source, connections)
        messages = ((log_ns, decode(data, n)) for n, (_c, log_ns, data) in enumerate(raw, 1))
        stamps = request.time_source != "log" and has_header(msgtype, store)
        resolve = partial(_resolve, store, topic, msgtype)
        return resolve, stamps, messages, partial(_fast, reader, topic, msgtype, store=store)

    def raw(self, topic: str | None) -> Iterator[tuple[str, int, bytes]]:
        """The raw messages of ``topic`` (None: all), checked."""
        wanted = [c for c in self.reader.connections if c.topic == topic] if topic else ()
        for connection, log_ns, raw in raw_messages(self.reader, self.source, wanted):
            yield connection.topic, log_ns, raw

    def fields(
        self, topic: str, data: bytes | None, ros_distro: str | None
    ) -> tuple[FieldInfo, ...]:
        """The numeric leaves of the topic's type, lengths from its first message ``data``."""
        msgtype, reader = self.topics[topic], self.reader
        store = typestore_of(reader, msgtype, data, ros_distro)
        message = None
        if data is not None:
            try:
                message = decoder(reader, store, msgtype, self.source)(data, 1)
            except InputError:
                message = None  # listed from the type alone; reading it will say what is wrong
        try:
            leaves = [leaf for leaf in leaf_fields(msgtype, store) if leaf.numeric]
        except InputError:
            return ()
        return tuple(described(message, leaf.path, leaf.type, leaf.count) for leaf in leaves)


def _resolve(store: Any, topic: str, msgtype: str, text: str) -> FieldPath:
    """The parsed path of ``text``, checked to name a number of ``msgtype``."""
    if text == "":
        leaves = leaf_fields(msgtype, store)
        numeric = [leaf.path for leaf in leaves if leaf.numeric and leaf.count is None]
        text = single_numeric_field(numeric, topic, msgtype)
    path = parse_field_path(text)
    resolve_path(msgtype, path, store, topic=topic)
    return path


def _fast(
    reader: AnyReader, topic: str, msgtype: str, paths: dict[int, FieldPath], *, store: Any
) -> dict[int, Any]:
    """The fields :func:`~vibtool.readers.messages._fastcdr.fast_fields` reads (not through a
    ``name`` key)."""
    plain = {k: p for k, p in paths.items() if not any(isinstance(s, NameKey) for s in p)}
    steps = [tuple(s for s in p if isinstance(s, str | int)) for p in plain.values()]
    got = zip(plain, fast_fields(reader, topic, msgtype, steps, store))
    return {k: g for k, g in got if g is not None}


class Rosbag1Reader(MessageReader, declared=ROSBAG1):
    """ROS 1 bags; types come from the definitions every bag embeds."""

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""
        return RosbagsLog(path)


class Rosbag2Reader(MessageReader, declared=ROSBAG2):
    """ROS 2 bags: folders holding a ``metadata.yaml`` (the registry finds it), and ``.db3`` files."""

    def log(self, path: Path) -> RosbagsLog:
        """The bag, read through rosbags."""
        if not path.is_dir() and path.suffix.lower() != ".db3":
            if read_head(path, 16) != ROSBAG2.magic:
                raise DamagedLogError(
                    f"cannot read {path}: it is truncated inside the SQLite magic"
                )
            raise InputError(
                f"{path} is a ROS 2 bag's SQLite storage file, which rosbags reads only under a "
                f"name ending .db3: copy or link it as {path.with_suffix('.db3').name}"
            )
        return RosbagsLog(path)
