"""A ROS 2 bag's ``metadata.yaml``, loaded safely and checked field by field before rosbags reads it.

rosbags takes the values of ``metadata.yaml`` as they come: a ``message_count``
that is text, or a topic name that is a mapping, surfaces later as a
``TypeError`` far from the file. :func:`bag_metadata` loads the file with
ruamel's safe loader (no tags that build objects), as rosbags does, and checks
the type of every field rosbags (and vibtool) use, so a damaged file is one
:class:`~vibtool.readers.messages.damage.DamagedLogError` naming the file, the
field (``topics_with_message_count[1].message_count``) and what it holds.
"""

from __future__ import annotations

import functools
import sys
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any

from ...errors import quote
from .damage import DamagedLogError

__all__ = ["METADATA", "BagMetadata", "bag_metadata"]

#: The file every ROS 2 bag folder holds.
METADATA = "metadata.yaml"
#: A larger metadata.yaml is no bag's: refused before it is parsed.
MAX_METADATA_BYTES = 16 * 2**20
#: Counts and times are int64 in rosbag2.
_INT64 = 2**63

_KINDS = {int: "an integer", str: "text", list: "a list", dict: "a mapping", bool: "true or false"}


@dataclass(frozen=True)
class BagMetadata:
    """What a checked ``metadata.yaml`` says.

    Attributes
    ----------
    storage : str
        ``storage_identifier``: ``sqlite3`` or ``mcap``.
    files : tuple of str
        The storage file names ``relative_file_paths`` lists (names only, as
        rosbags looks them up in the folder).
    counts : dict
        Topic name to the message count it declares.
    """

    storage: str
    files: tuple[str, ...]
    counts: dict[str, int]


def bag_metadata(folder: Path) -> BagMetadata:
    """Load and check the ``metadata.yaml`` of the ROS 2 bag ``folder``.

    Parameters
    ----------
    folder : Path
        A bag folder.

    Returns
    -------
    BagMetadata

    Raises
    ------
    DamagedLogError
        If the file cannot be read, is not UTF-8 YAML, or a field rosbags
        reads is missing or of the wrong type (the message names the field).
    """
    path = folder / METADATA
    try:
        stat = path.stat()
    except OSError as exc:
        raise DamagedLogError(f"cannot read {path}: {exc.strerror or exc}") from exc
    return _load(str(path), stat.st_size, stat.st_mtime_ns)


@functools.lru_cache(maxsize=8)
def _load(name: str, size: int, mtime_ns: int) -> BagMetadata:
    # several readers of one bag ask in turn; (size, mtime_ns) make a changed file new
    from ruamel.yaml import YAML
    from ruamel.yaml.error import YAMLError

    if size > MAX_METADATA_BYTES:
        raise DamagedLogError(
            f"{name} is {size} bytes, more than a bag's metadata ever holds "
            f"({MAX_METADATA_BYTES} bytes): it is damaged or not a bag's metadata.yaml"
        )
    try:
        data = Path(name).read_bytes()
    except OSError as exc:
        raise DamagedLogError(f"cannot read {name}: {exc.strerror or exc}") from exc
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DamagedLogError(
            f"{name} is not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x}): "
            f"it is damaged; rewrite it, or read the storage file in its folder directly"
        ) from exc
    try:
        loaded = YAML(typ="safe").load(text)
    # RecursionError: nesting deeper than any bag's; ValueError: a value its constructors
    # refuse (an integer of over 4300 digits, a date such as 2021-13-45)
    except (YAMLError, RecursionError, ValueError) as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at line {where.line + 1}, column {where.column + 1}" if where else ""
        problem = getattr(exc, "problem", None) or _reason(exc)
        raise DamagedLogError(
            f"{name} is not valid YAML{at} ({quote(str(problem))}): it is damaged; rewrite "
            f"it, or read the storage file in its folder directly"
        ) from exc
    return _checked(_Fields(name), loaded)


def _reason(exc: BaseException) -> str:
    """What a YAML constructor's ValueError says, without Python's advice; else the type."""
    if not isinstance(exc, ValueError) or isinstance(exc, UnicodeError):
        return type(exc).__name__
    if "integer string conversion" in str(exc):
        return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    return str(exc).split(";")[0]


class _Fields:
    """Reads typed fields out of loaded YAML; errors name the file and the field's path."""

    def __init__(self, name: str) -> None:
        self.name = name

    def fail(self, where: str, what: str) -> DamagedLogError:
        return DamagedLogError(
            f"{self.name}: {where} {what}; the file is damaged: fix that field, or read the "
            f"storage file in its folder directly"
        )

    def get(self, mapping: dict[str, Any], key: str, kind: type, where: str, **opts: Any) -> Any:
        """``mapping[key]``, which must be of ``kind`` (``optional``: may be absent or null)."""
        path = f"{where}.{key}" if where else key
        if key not in mapping or (mapping[key] is None and opts.get("optional")):
            if opts.get("optional"):
                return opts.get("default")
            raise self.fail(where or "the file", f"has no {key!r}")
        return self.typed(mapping[key], kind, path, signed=opts.get("signed", False))

    def typed(self, value: Any, kind: type, path: str, *, signed: bool = False) -> Any:
        """``value``, which must be of ``kind`` (an int: a count or time, in int64)."""
        # YAML's true/false are Python bools, which are ints: not counts
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise self.fail(path, f"is {quote(value)}, not {_KINDS[kind]}")
        low = -_INT64 if signed else 0
        if isinstance(value, int) and not low <= value < _INT64:
            raise self.fail(path, f"is {quote(value)}, outside {low} to 2**63 - 1")
        return value


def _checked(fields: _Fields, loaded: Any) -> BagMetadata:
    top = fields.typed(loaded, dict, "the file")
    info = fields.get(top, "rosbag2_bagfile_information", dict, "")
    where = "rosbag2_bagfile_information"
    fields.get(info, "version", int, where)
    storage = fields.get(info, "storage_identifier", str, where)
    if storage not in ("sqlite3", "mcap"):
        raise fields.fail(
            f"{where}.storage_identifier", f"is {quote(storage)}, not sqlite3 or mcap"
        )
    names = []
    listed = fields.get(info, "relative_file_paths", list, where)
    for i, entry in enumerate(listed):
        name = PurePath(fields.typed(entry, str, f"{where}.relative_file_paths[{i}]")).name
        if name in ("", ".", ".."):
            raise fields.fail(f"{where}.relative_file_paths[{i}]", f"is {quote(entry)}, no file")
        names.append(name)
    for key, inner in (("duration", "nanoseconds"), ("starting_time", "nanoseconds_since_epoch")):
        fields.get(fields.get(info, key, dict, where), inner, int, f"{where}.{key}")
    fields.get(info, "message_count", int, where)
    fields.get(info, "compression_format", str, where, optional=True)
    fields.get(info, "compression_mode", str, where, optional=True)
    for i, entry in enumerate(fields.get(info, "files", list, where, optional=True) or []):
        fields.typed(entry, dict, f"{where}.files[{i}]")
    fields.get(info, "custom_data", dict, where, optional=True)
    fields.get(info, "ros_distro", str, where, optional=True)
    counts: dict[str, int] = {}
    for i, entry in enumerate(fields.get(info, "topics_with_message_count", list, where)):
        at = f"{where}.topics_with_message_count[{i}]"
        entry = fields.typed(entry, dict, at)
        count = fields.get(entry, "message_count", int, at)
        topic = fields.get(entry, "topic_metadata", dict, at)
        name = fields.get(topic, "name", str, f"{at}.topic_metadata")
        for key in ("type", "serialization_format"):
            fields.get(topic, key, str, f"{at}.topic_metadata")
        fields.get(topic, "type_description_hash", str, f"{at}.topic_metadata", optional=True)
        _check_qos(fields, topic, f"{at}.topic_metadata")
        counts[name] = counts.get(name, 0) + count
    return BagMetadata(storage, tuple(names), counts)


# QoS fields rosbags reads (see rosbags.rosbag2.metadata.parse_qos): these four may be
# missing (then unknown) and are a number or a name; the rest must be there.
_QOS_POLICIES = ("history", "reliability", "durability", "liveliness")
_QOS_TIMES = ("deadline", "lifespan", "liveliness_lease_duration")


def _check_qos(fields: _Fields, topic: dict[str, Any], where: str) -> None:
    from ruamel.yaml import YAML
    from ruamel.yaml.error import YAMLError

    at = f"{where}.offered_qos_profiles"
    profiles = topic.get("offered_qos_profiles")
    if isinstance(profiles, str):
        if not profiles:
            return
        try:
            profiles = YAML(typ="safe").load(profiles)
        except (YAMLError, RecursionError, ValueError) as exc:  # as in _load
            raise fields.fail(at, f"is not valid YAML ({_reason(exc)})") from exc
    if not profiles:
        return
    for i, profile in enumerate(fields.typed(profiles, list, at)):
        here = f"{at}[{i}]"
        profile = fields.typed(profile, dict, here)
        for key in _QOS_POLICIES:
            value = profile.get(key)
            if value is not None and not isinstance(value, int | str):
                raise fields.fail(f"{here}.{key}", f"is {quote(value)}, not a number or a name")
        fields.get(profile, "depth", int, here, signed=True)
        for key in _QOS_TIMES:
            time = fields.get(profile, key, dict, here)
            for part in ("sec", "nsec"):
                fields.get(time, part, int, f"{here}.{key}", signed=True)
        fields.get(profile, "avoid_ros_namespace_conventions", bool, here)
