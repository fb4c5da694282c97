"""Opening and decoding logs through ``rosbags``: ROS 1 bags, ROS 2 bags and ROS 2 MCAP files."""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Collection, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from ...errors import VibtoolWarning, arg, quote
from .damage import (
    MAX_NAME_CHARS,
    DamagedLogError,
    cdr_errors,
    damaged,
    guarded,
    library_text,
    rosbags_errors,
)
from .files import HeldPath
from .rosmsg import DEFAULT_DISTRO, typestore_for

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import Connection

__all__ = ["open_rosbags"]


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
