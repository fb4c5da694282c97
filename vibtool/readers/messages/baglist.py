"""What a log that ``rosbags`` reads holds: the listing behind ``vibtool topics`` for bags."""

from __future__ import annotations

from array import array
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...errors import InputError
from ...outputs.progress import Progress
from ..contents import FieldInfo, LogInventory, Timing, TopicInfo, element_names
from .bagio import Decoder, open_rosbags, raw_messages, storages, types_note
from .rosmsg import field_value, leaf_fields

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader

__all__ = []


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
