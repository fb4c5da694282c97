"""What the message-log readers (ROS 1 bags, ROS 2 bags, MCAP) share.

* choosing the topic and field from ``--signal /topic.field.path``, with errors
  that list what exists;
* collecting one field of every message into arrays (8 bytes per number, not
  message objects, so memory stays bounded);
* choosing the time source and building the :class:`~vibtool.timeseries.Signal`
  through :func:`~vibtool.timeseries.signal_from_frame`, so every check and
  message is the one CSV input gets;
* reading bags through ``rosbags`` (``AnyReader``) with clear errors for damaged
  files, the metadata/storage mismatch fallback and the truncated-definition
  fallback.
"""

from __future__ import annotations

import dataclasses
import difflib
import warnings
from array import array
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DataError, InputError, VibtoolError, VibtoolWarning
from ..outputs.progress import Progress
from ..series.timeseries import Signal, SignalRequest, signal_from_frame, signal_from_numbers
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

__all__ = [
    "Samples",
    "build_signal",
    "check_request",
    "choose_topic",
    "damaged",
    "folder_or_storage",
    "format_topics",
    "Decoder",
    "header_stamp_ns",
    "iso_utc",
    "open_rosbags",
    "read_rosbags_signal",
    "refuse_table",
    "single_numeric_field",
    "storage_files",
    "types_note",
    "warn_partial",
]

_MAX_TOPICS = 40


# --------------------------------------------------------------------------- selection


def format_topics(topics: dict[str, str]) -> str:
    """``/a (type), /b (type)``: the topics of a log for error messages."""
    items = [f"{name} ({msgtype})" for name, msgtype in sorted(topics.items())]
    more = len(items) - _MAX_TOPICS
    return ", ".join(items[:_MAX_TOPICS]) + (f", ... ({more} more)" if more > 0 else "")


def choose_topic(signal: str | None, topics: dict[str, str], source: str) -> tuple[str, str]:
    """Split ``--signal /topic.field.path`` into a topic of the log and the field path text.

    The longest topic that ``signal`` starts with (followed by ``.`` or the end)
    wins, since MCAP topics may themselves hold dots. A missing leading ``/`` is
    forgiven. The field text is ``""`` when only a topic is given.

    Raises
    ------
    InputError
        If no signal is given, or it names no topic; the message lists the
        topics with their types.
    """
    if not topics:
        raise InputError(f"{source} holds no topics (no messages), so there is no signal to read")
    if not signal:
        example = next(iter(sorted(topics)))
        raise InputError(
            f"{source} is a message log; choose the signal with --signal /topic.field.path "
            f"(e.g. --signal {example}.<field>; `vibtool topics {source}` lists the fields). "
            f"Its topics are: {format_topics(topics)}"
        )
    text = signal.strip()
    for candidate in (text, "/" + text):
        for topic in sorted(topics, key=len, reverse=True):
            if candidate == topic or candidate.startswith(topic + "."):
                return topic, candidate[len(topic) + 1 :]
    wanted = text.split(".", 1)[0]
    close = difflib.get_close_matches(wanted, list(topics), n=2)
    hint = f" (did you mean {' or '.join(close)}?)" if close else ""
    raise InputError(
        f"{source} has no topic {wanted!r}{hint}; its topics are: {format_topics(topics)}. "
        f"Pass --signal /topic.field.path"
    )


def single_numeric_field(names: list[str], topic: str, msgtype: str) -> str:
    """The one numeric scalar field of a message (``std_msgs/Float64.data``) for ``--signal /topic``.

    Raises
    ------
    InputError
        If there is not exactly one; the message lists the numeric fields.
    """
    if len(names) == 1:
        return names[0]
    raise InputError(
        f"topic {topic} ({msgtype}) has {len(names) or 'no'} numeric fields, so --signal must "
        f"name one after the topic, e.g. {topic}.{names[0] if names else 'field'}; its numeric "
        f"fields are: {', '.join(names) if names else '(none)'}"
    )


def refuse_table(source: Path | Any, kind: str) -> InputError:
    """The error for ``read_table`` on a message log: it is no table."""
    from .base import STDIN_NAME

    if str(source) == STDIN_NAME:
        return InputError(f"a {kind} cannot be read from standard input; pass the file name")
    return InputError(
        f"{source} is a {kind}, which holds messages on topics, not one table; choose a signal "
        f"with --signal /topic.field.path (`vibtool topics {source}` lists them)"
    )


# --------------------------------------------------------------------------- samples


class Samples:
    """One field of consecutive messages: log time, header stamp and value.

    Stored in typed arrays (24 bytes a message), so reading a long log does not
    hold message objects.
    """

    def __init__(self) -> None:
        self.log_ns = array("q")
        self.header_ns = array("q")
        self.values = array("d")

    def __len__(self) -> int:
        return len(self.values)

    def add(self, log_ns: int, value: float, header_ns: int = 0) -> None:
        """Append one message's log time, field value and (0 if none) header stamp."""
        self.log_ns.append(log_ns)
        self.values.append(value)
        self.header_ns.append(header_ns)

    def extend(self, log_ns: np.ndarray, header_ns: np.ndarray | None, values: np.ndarray) -> None:
        """Append many messages at once (``header_ns`` None: no header, stored as 0)."""
        log_ns = np.ascontiguousarray(log_ns, dtype=np.int64)
        header = np.zeros_like(log_ns) if header_ns is None else header_ns
        self.log_ns.frombytes(log_ns.tobytes())
        self.header_ns.frombytes(np.ascontiguousarray(header, dtype=np.int64).tobytes())
        self.values.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())

    def sorted_by_log_time(self) -> Samples:
        """A copy in log-time order (stable: equal times keep their order)."""
        log_ns, header_ns, values = self.arrays()
        order = np.argsort(log_ns, kind="stable")
        out = Samples()
        out.extend(log_ns[order], header_ns[order], values[order])
        return out

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(log_ns, header_ns, values)`` as numpy arrays (views, no copy)."""
        return (
            np.frombuffer(self.log_ns, dtype=np.int64),
            np.frombuffer(self.header_ns, dtype=np.int64),
            np.frombuffer(self.values, dtype=np.float64),
        )


def header_stamp_ns(message: Any) -> int | None:
    """``header.stamp`` of a decoded message in ns, or None if it has none.

    Works for rosbags and mcap-ros2 objects (``sec``/``nanosec``), genpy-style
    ROS 1 objects (``secs``/``nsecs``) and JSON dicts.
    """
    header = _child(message, "header")
    stamp = _child(header, "stamp") if header is not None else None
    if stamp is None:
        return None
    for sec, nsec in (("sec", "nanosec"), ("secs", "nsecs"), ("sec", "nsec")):
        s, n = _child(stamp, sec), _child(stamp, nsec)
        if s is not None and n is not None:
            return int(s) * 1_000_000_000 + int(n)
    return None


def _child(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj.get(name)
    return getattr(obj, name, None)


# --------------------------------------------------------------------------- signal


def iso_utc(ns: int) -> str:
    """ISO 8601 UTC with nanoseconds, from integer ns (no float rounding)."""
    sec, frac = divmod(int(ns), 1_000_000_000)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


def _time_source(
    request: SignalRequest, header_ns: np.ndarray | None, topic: str, msgtype: str
) -> tuple[str, str]:
    """``("header" | "log", why)`` for the time source ``request`` asks for."""
    if request.time_source == "log":
        return "log", "the log time of each message (--time-source log)"
    if header_ns is None:
        if request.time_source == "header":
            raise InputError(
                f"topic {topic} ({msgtype}) has no header.stamp, so --time-source header cannot "
                f"be used; pass --time-source log (or auto) to use the log time"
            )
        return "log", f"the log time of each message ({msgtype} has no header)"
    if request.time_source == "auto" and not header_ns.any():
        return "log", "the log time of each message (every header.stamp is zero)"
    return "header", "header.stamp of each message"


def check_request(request: SignalRequest, source: str) -> None:
    """Refuse the CSV time options, which message logs have no use for."""
    if request.time is not None or request.rate is not None or request.time_unit != "auto":
        raise InputError(
            f"{source} is a message log: its times come from header.stamp or the log time "
            f"(choose with --time-source), so --time, --rate and --time-unit do not apply"
        )


def _checked_signal(
    seconds: np.ndarray, values: np.ndarray, request: SignalRequest, source: str, name: str
) -> Signal:
    """The samples through the checks every reader shares; without pandas when all are finite."""
    if np.isfinite(values).all():
        return signal_from_numbers(seconds, values, request, source=source, name=name)
    import pandas as pd

    derived = dataclasses.replace(request, signal=name, time="time", time_unit="s", rate=None)
    return signal_from_frame(pd.DataFrame({"time": seconds, name: values}), derived, source=source)


def build_signal(
    samples: Samples,
    request: SignalRequest,
    *,
    source: str,
    name: str,
    topic: str,
    msgtype: str,
    has_stamp: bool,
    notes: Iterable[str] = (),
) -> Signal:
    """The checked :class:`Signal` of collected samples.

    Times are seconds since the first sample, computed from integer ns (exact
    subtraction, then one division), because float epoch seconds would lose
    sub-microsecond precision; a note gives the absolute start and the time
    source. All checks (NaN policy, increasing times, dedupe, jitter,
    resampling) are those of :func:`~vibtool.timeseries.signal_from_frame`.
    """
    log_ns, header_ns, values = samples.arrays()
    which, why = _time_source(request, header_ns if has_stamp else None, topic, msgtype)
    t_ns = header_ns if which == "header" else log_ns
    if not len(t_ns):
        raise DataError(f"{source}: topic {topic} has no messages")
    seconds = (t_ns - t_ns[0]) / 1e9
    try:
        signal = _checked_signal(seconds, values, request, source, name)
    except DataError as exc:
        if which != "header":
            raise
        # Publishers that stamp badly are common; the log time is the usual way out.
        raise DataError(
            f"{exc} (times are header.stamp; --time-source log uses when each message "
            f"was logged instead)"
        ) from exc
    time_note = (
        f"times are {why}, in seconds since the first sample at {iso_utc(int(t_ns[0]))} "
        f"(row numbers count messages of {topic})"
    )
    time_name = f"{topic}.header.stamp" if which == "header" else "log_time"
    return dataclasses.replace(
        signal, time_name=time_name, notes=(*notes, time_note, *signal.notes)
    )


# --------------------------------------------------------------------------- rosbags

# What rosbags' messages about damaged files mean, in the user's words.
_DAMAGE_HINTS = (
    (
        "end magic is invalid",
        "the file ends early (no MCAP footer): it is truncated, or was still being written",
    ),
    (
        "index looks damaged",
        "the bag index is damaged or missing: the file is truncated, or was "
        "still being recorded (`rosbag reindex` can repair a ROS 1 bag)",
    ),
    ("malformed", "the SQLite database is damaged or truncated"),
    ("not a database", "the file is not an SQLite database (damaged, or another format)"),
    ("magic", "the file does not start like this format: it is damaged or another format"),
)


def damaged(source: str, exc: BaseException, done: int | None = None) -> InputError:
    """An :class:`InputError` naming ``source`` and what is wrong with it."""
    text = str(exc) or type(exc).__name__
    hint = next((h for key, h in _DAMAGE_HINTS if key in text.lower()), None)
    where = f" after {done} messages" if done else ""
    what = f"{hint} ({text})" if hint else text
    return InputError(f"cannot read {source}{where}: {what}")


@contextmanager
def open_rosbags(paths: list[Path], source: str, ros_distro: str | None) -> Iterator[AnyReader]:
    """Open ``paths`` with rosbags' ``AnyReader``; errors name the file and say what is wrong.

    ``ros_distro`` gives the type store for bags without type definitions.
    """
    from rosbags.highlevel import AnyReader, AnyReaderError

    try:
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
    except VibtoolError:
        raise
    except Exception as exc:  # rosbags' storage back ends raise many types (apsw, struct, ...)
        raise damaged(source, exc) from exc
    try:
        yield reader
    finally:
        reader.close()


class Decoder:
    """Deserialise raw messages of one type, falling back to a distribution's definition.

    Bags can store truncated type definitions (rosbag2's ``talker.db3`` stores
    ``rcl_interfaces/Log`` as just ``uint8 level``): when the stored definition
    fails on a message and the distribution's type store knows the type and
    decodes it, that definition is used from then on, with a warning.
    """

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
        except Exception as exc:  # rosbags wraps struct/Unicode errors in several types
            if not self._fell_back:
                self._fell_back = True
                fallback = self._fallback(raw)
                if fallback is not None:
                    return fallback
            raise InputError(
                f"cannot decode message {number} of type {self.msgtype} in {self.source}: {exc}; "
                f"the type definition stored in the log may be truncated or not match the data"
            ) from exc

    def _fallback(self, raw: bytes) -> Any:
        store = typestore_for(self.ros_distro)
        if self.msgtype not in store.fielddefs:
            return None
        try:
            message = store.deserialize_cdr(raw, self.msgtype)
        except Exception:  # the distribution's definition does not fit either
            return None
        warnings.warn(
            f"{self.source}: the type definition of {self.msgtype} stored in the log does not "
            f"match its messages (it is probably truncated); decoded them with the "
            f"{self.ros_distro or DEFAULT_DISTRO} definition instead (--ros-distro)",
            VibtoolWarning,
            stacklevel=4,
        )
        self._use(store)
        return message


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
            f"definition instead (--ros-distro)",
            VibtoolWarning,
            stacklevel=4,
        )
        return path, fallback, True
    return path, store, False


def _read_topic(
    reader: AnyReader,
    connections: list[Connection],
    path: FieldPath,
    decode: Decoder,
    *,
    stamps: bool,
    label: str,
    total: int,
    source: str,
) -> Samples:
    """One pass over the chosen topic's messages: deserialise each and keep the field."""
    samples = Samples()
    done = 0
    with Progress(label, total) as progress:
        try:
            for _conn, log_ns, raw in reader.messages(connections=connections):
                done += 1
                message = decode(raw, done)
                value = _number(message, path, done, source)
                stamp = header_stamp_ns(message) if stamps else 0
                samples.add(log_ns, value, stamp or 0)
                progress.update()
        except VibtoolError:
            raise
        except Exception as exc:  # a chunk that fails to decompress or parse mid-file
            raise damaged(source, exc, done) from exc
    return samples


def _number(message: Any, path: FieldPath, number: int, source: str) -> float:
    try:
        return float(field_value(message, path))
    except LookupError as exc:
        raise InputError(
            f"{source}: message {number} has no {format_field_path(path)}: {exc}"
        ) from exc


def _listed_names(directory: Path) -> list[str]:
    """The storage file names metadata.yaml lists (by name, as rosbags looks them up)."""
    from ruamel.yaml import YAML

    try:
        meta = YAML(typ="safe").load((directory / "metadata.yaml").read_text())
        listed = meta["rosbag2_bagfile_information"]["relative_file_paths"]
        return [Path(str(name)).name for name in listed]
    except Exception:  # unreadable metadata: rosbags says what is wrong when it opens it
        return []


def _listed_missing(directory: Path) -> list[str]:
    return [n for n in _listed_names(directory) if not (directory / n).is_file()]


def folder_or_storage(paths: list[Path], storage: list[Path] | None, source: str) -> list[Path]:
    """``paths``, or the storage files when a folder's metadata.yaml lists files it lacks.

    rosbags refuses such a folder outright; the storage files that are there
    still hold the messages. (Without any, rosbags' error names the missing files.)
    """
    if not (storage and len(paths) == 1 and paths[0].is_dir()):
        return paths
    missing = _listed_missing(paths[0])
    if not missing:
        return paths
    warnings.warn(
        f"{source}: metadata.yaml lists {', '.join(missing)}, which the folder does not hold; "
        f"reading the storage files that are there directly: "
        f"{', '.join(p.name for p in storage)}",
        VibtoolWarning,
        stacklevel=3,
    )
    return storage


def storage_files(directory: Path) -> list[Path]:
    """The storage files of a ROS 2 bag folder: those metadata.yaml lists, if all are there,
    else the ``.db3`` and ``.mcap`` files the folder holds."""
    files = [directory / name for name in _listed_names(directory)]
    if not files or not all(f.is_file() for f in files):
        files = sorted(p for p in directory.iterdir() if p.suffix in (".db3", ".mcap"))
    return files


def _fast(
    files: list[Path], topic: str, msgtype: str, path: FieldPath, store: Any
) -> Samples | None:
    """The field through :func:`vibtool.readers._fastcdr.fast_field`, or None if it declines."""
    from ._fastcdr import fast_field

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


def _topics(reader: AnyReader) -> tuple[dict[str, str], dict[str, int]]:
    infos = reader.topics
    types = {name: info.msgtype or "(several types)" for name, info in infos.items()}
    return types, {name: info.msgcount for name, info in infos.items()}


def read_rosbags_signal(
    paths: list[Path],
    request: SignalRequest,
    *,
    source: str,
    storage: list[Path] | None = None,
) -> Signal:
    """Read ``request.signal`` (``/topic.field.path``) from bags rosbags can open.

    Parameters
    ----------
    paths : list of Path
        What to give ``AnyReader``: one ROS 1 bag, one ROS 2 bag folder, or one
        ``.db3``/``.mcap`` storage file.
    request : SignalRequest
        The signal and the cleaning options.
    source : str
        Name for messages.
    storage : list of Path, optional
        ROS 2 only: the storage files, for the fast CDR path and for the
        fallback when a folder's metadata.yaml disagrees with them.

    Raises
    ------
    InputError
        Unknown topic or field (the message lists what exists), damaged file,
        undecodable message.
    DataError
        As :func:`~vibtool.timeseries.signal_from_frame`.
    """
    check_request(request, source)
    paths = folder_or_storage(paths, storage, source)
    with open_rosbags(paths, source, request.ros_distro) as reader:
        types, declared = _topics(reader)
        topic, text = choose_topic(request.signal, types, source)
        msgtype = types[topic]
        path, store, distro = _resolve(reader, topic, msgtype, text, request.ros_distro)
        stamps = request.time_source != "log" and has_header(msgtype, store)
        samples = _fast(storage, topic, msgtype, path, store) if storage else None
        if samples is None or len(samples) != declared[topic]:
            samples = _slow(reader, topic, msgtype, path, stamps, request, source, distro)
        notes = [n for n in [types_note(reader, request.ros_distro)] if n]
    if len(samples) < declared[topic] and storage and paths[0].is_dir():
        samples, more = _from_storage(
            storage, topic, path, stamps, request, source, declared, distro, len(samples)
        )
        notes += more
    warn_partial(len(samples), declared[topic], topic, source)
    return build_signal(
        samples,
        request,
        source=source,
        name=request.signal or topic,
        topic=topic,
        msgtype=msgtype,
        has_stamp=stamps,
        notes=notes,
    )


def types_note(reader: AnyReader, ros_distro: str | None) -> str | None:
    """Say so when the log has no type definitions and the distribution's were assumed."""
    from rosbags.interfaces import MessageDefinitionFormat

    if not reader.connections or any(
        c.msgdef.format != MessageDefinitionFormat.NONE for c in reader.connections
    ):
        return None
    return (
        f"the log holds no message definitions; assumed the ROS {ros_distro or DEFAULT_DISTRO} "
        f"types (choose others with --ros-distro)"
    )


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
    connections = [c for c in reader.connections if c.topic == topic]
    decode = Decoder(reader, msgtype, request.ros_distro, source, distro_first=distro)
    total = sum(c.msgcount for c in connections)
    return _read_topic(
        reader,
        connections,
        path,
        decode,
        stamps=stamps,
        label=f"reading {topic}",
        total=total,
        source=source,
    )


def _from_storage(
    storage: list[Path],
    topic: str,
    path: FieldPath,
    stamps: bool,
    request: SignalRequest,
    source: str,
    declared: dict[str, int],
    distro: bool,
    got: int,
) -> tuple[Samples, list[str]]:
    """Read the topic from the storage files directly, ignoring metadata.yaml.

    rosbags matches metadata.yaml's topics to the storage's by type and QoS; when
    they differ it yields nothing, without an error.
    """
    names = ", ".join(p.name for p in storage)
    with open_rosbags(storage, source, request.ros_distro) as reader:
        types, _ = _topics(reader)
        msgtype = types.get(topic)
        if msgtype is None:
            raise InputError(f"{source}: topic {topic} is in metadata.yaml but not in {names}")
        samples = _slow(reader, topic, msgtype, path, stamps, request, source, distro)
    warnings.warn(
        f"{source}: metadata.yaml declares {declared[topic]} messages on {topic} but reading the "
        f"folder gave {got} (its QoS or file list disagrees with the storage); read {names} "
        f"directly instead and got {len(samples)}",
        VibtoolWarning,
        stacklevel=3,
    )
    return samples, [f"read {topic} from {names} directly: metadata.yaml disagrees with it"]


def warn_partial(read: int, declared: int, topic: str, source: str) -> None:
    """Warn when fewer (or more) messages were read than the log declares."""
    if read != declared:
        warnings.warn(
            f"{source}: the log declares {declared} messages on {topic} but {read} were read; "
            f"the file may be truncated or its index out of date",
            VibtoolWarning,
            stacklevel=3,
        )
