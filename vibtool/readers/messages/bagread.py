"""One field of one topic, from a log that ``rosbags`` reads (ROS 1 bag, ROS 2 bag, ROS 2 MCAP)."""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import DataError, InputError, VibtoolWarning, arg
from ...outputs.progress import Progress
from ...series.request import SignalRequest
from ..contents import LogInventory
from ._fastcdr import fast_fields
from .bagio import Decoder, open_rosbags, raw_messages, storages, topics_of, types_note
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

__all__ = []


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
        """Several ``(topic, field text)``: the fields of each topic in one pass (see :meth:`collect_fields`)."""
        topics: dict[str, list[int]] = {}
        for k, (topic, _text) in enumerate(fields):
            topics.setdefault(topic, []).append(k)
        out: list[TopicSamples | Exception | None] = [None] * len(fields)
        for topic, ks in topics.items():
            for k, got in zip(ks, self.collect_fields(topic, [fields[k][1] for k in ks], request)):
                out[k] = got
        return [item for item in out if item is not None]

    def collect_fields(
        self, topic: str, texts: Sequence[str], request: SignalRequest
    ) -> list[TopicSamples | Exception]:
        """The fields ``texts`` of every message on ``topic``, in one pass over its messages."""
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
