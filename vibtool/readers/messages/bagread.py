"""One field of one topic, from a log that ``rosbags`` reads (ROS 1 bag, ROS 2 bag, ROS 2 MCAP).

:class:`RosbagsLog` is the message log a
:class:`~vibtool.readers.messages.reader.MessageReader` reads through rosbags. Reading
a topic's field:

1. the field path is checked against the stored type definition, or the
   distribution's when the stored one is truncated (with a warning);
2. ROS 2 storage files are tried on the fast CDR path
   (:func:`vibtool.readers.messages._fastcdr.fast_field`), which reads a whole column
   with numpy or declines;
3. otherwise every message is deserialised (:class:`~vibtool.readers.messages.bagio.Decoder`);
4. when reading a folder gave fewer messages than metadata.yaml declares (its
   QoS or file list disagrees with the storage), the storage files are read
   directly, with a warning and a note.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import InputError, VibtoolWarning, arg
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import LogInventory
from ._fastcdr import fast_field
from .bagio import Decoder, folder_or_storage, open_rosbags, raw_messages, topics_of, types_note
from .baglist import rosbags_inventory
from .choice import single_numeric_field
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
from .samples import Samples, TopicSamples, header_stamp_ns

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader

__all__ = ["RosbagsLog"]


class RosbagsLog:
    """A message log read through rosbags.

    Parameters
    ----------
    path : Path
        A ROS 1 bag, a ROS 2 bag folder, or a ``.db3`` or ``.mcap`` storage file.
    storage : list of Path, optional
        ROS 2 only: the storage files, for the fast CDR path and for reading
        them directly when a folder's metadata.yaml disagrees with them.
    """

    def __init__(self, path: Path, storage: list[Path] | None = None) -> None:
        self.path, self.storage, self.source = path, storage, str(path)

    @contextmanager
    def open(self, ros_distro: str | None) -> Iterator[_OpenBag]:
        """The open log: its topics, and one topic's field on request."""
        paths = folder_or_storage([self.path], self.storage, self.source)
        with open_rosbags(paths, self.source, ros_distro) as reader:
            yield _OpenBag(reader, paths, self.storage, self.source)

    def inventory(self, fmt: str, ros_distro: str | None) -> LogInventory:
        """Every topic with its timing and numeric fields (see :func:`rosbags_inventory`)."""
        return rosbags_inventory(self.path, fmt, self.storage, ros_distro)


class _OpenBag:
    """A log open in rosbags' ``AnyReader``."""

    def __init__(
        self, reader: AnyReader, paths: list[Path], storage: list[Path] | None, source: str
    ) -> None:
        self.reader, self.paths, self.storage, self.source = reader, paths, storage, source
        self.topics, self.declared = topics_of(reader)

    def collect(self, topic: str, text: str, request: SignalRequest) -> TopicSamples:
        """The field ``text`` of every message on ``topic``."""
        reader, storage = self.reader, self.storage
        msgtype = self.topics[topic]
        declared = self.declared[topic]
        path, store, distro = _resolve(reader, topic, msgtype, text, request.ros_distro)
        stamps = request.time_source != "log" and has_header(msgtype, store)
        samples = _fast(storage, topic, msgtype, path, store) if storage else None
        if samples is None or len(samples) != declared:
            samples = _slow(reader, topic, msgtype, path, stamps, request, self.source, distro)
        notes = [n for n in [types_note(reader, request.ros_distro)] if n]
        if len(samples) < declared and storage and self.paths[0].is_dir():
            got = len(samples)
            samples = _from_storage(storage, topic, path, stamps, request, self.source, distro)
            names = ", ".join(p.name for p in storage)
            warnings.warn(
                f"{self.source}: metadata.yaml declares {declared} messages on {topic} but "
                f"reading the folder gave {got} (its QoS or file list disagrees with the "
                f"storage); read {names} directly instead and got {len(samples)}",
                VibtoolWarning,
                stacklevel=3,
            )
            notes.append(f"read {topic} from {names} directly: metadata.yaml disagrees with it")
        return TopicSamples(samples, msgtype, stamps, declared, tuple(notes))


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
    files: list[Path], topic: str, msgtype: str, path: FieldPath, store: Any
) -> Samples | None:
    """The field through :func:`vibtool.readers.messages._fastcdr.fast_field`, or None if it declines."""
    if any(isinstance(p, NameKey) for p in path):
        return None
    plain = tuple(p for p in path if isinstance(p, str | int))
    parts = []
    for file in files:
        got = fast_field(file, topic, msgtype, plain, store)
        if got is None:
            return None
        parts.append(got)
    samples = Samples()
    for got in parts:
        samples.extend(got.log_ns, got.header_ns, got.values)
    # Split bags: files in the order listed, messages merged by log time as rosbags does.
    return samples.sorted_by_log_time() if len(files) > 1 else samples


def _slow(
    reader: AnyReader,
    topic: str,
    msgtype: str,
    path: FieldPath,
    stamps: bool,
    request: SignalRequest,
    source: str,
    distro: bool,
) -> Samples:
    """One pass over the topic's messages: deserialise each and keep the field."""
    connections = [c for c in reader.connections if c.topic == topic]
    decode = Decoder(reader, msgtype, request.ros_distro, source, distro_first=distro)
    samples = Samples()
    done = 0
    with Progress(f"reading {topic}", sum(c.msgcount for c in connections)) as progress:
        for _conn, log_ns, raw in raw_messages(reader, source, connections):
            done += 1
            message = decode(raw, done)
            value = _number(message, path, done, source)
            stamp = header_stamp_ns(message) if stamps else 0
            samples.add(log_ns, value, stamp or 0)
            progress.update()
    return samples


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
    path: FieldPath,
    stamps: bool,
    request: SignalRequest,
    source: str,
    distro: bool,
) -> Samples:
    """Read the topic from the storage files directly, ignoring metadata.yaml.

    rosbags matches metadata.yaml's topics to the storage's by type and QoS; when
    they differ it yields nothing, without an error.
    """
    with open_rosbags(storage, source, request.ros_distro) as reader:
        types, _ = topics_of(reader)
        msgtype = types.get(topic)
        if msgtype is None:
            names = ", ".join(p.name for p in storage)
            raise InputError(f"{source}: topic {topic} is in metadata.yaml but not in {names}")
        return _slow(reader, topic, msgtype, path, stamps, request, source, distro)
