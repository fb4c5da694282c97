"""ROS message types and field paths, shared by the bag, MCAP and ``ros2 topic echo`` readers."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ...errors import InputError, arg, quote

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore


#: Characters of a listing (topics, fields) in one message: with the rest, it fits a terminal.
LISTING_CHARS = 150
#: Characters of one listed item (a name from a damaged log can be any length).
_ITEM_CHARS = 80


def cut_list(items: list[str], budget: int = LISTING_CHARS) -> str:
    """``items`` joined with commas, as many as fit ``budget`` characters, then how many more."""
    shown: list[str] = []
    used = 0
    for item in items:
        text = listed_item(item)
        if shown and used + len(text) + 2 > budget:
            break
        shown.append(text)
        used += len(text) + 2
    more = len(items) - len(shown)
    return ", ".join(shown) + (f", … ({more} more)" if more else "")


def listed_item(text: str, limit: int = _ITEM_CHARS) -> str:
    """``text`` as it is, or quoted (and cut) when long or unprintable (a damaged log's name)."""
    return text if len(text) <= limit and text.isprintable() else quote(text, limit)


#: The distribution whose types are assumed for logs without type definitions.
DEFAULT_DISTRO = "humble"

#: ROS primitive types whose values are numbers (bool as 0/1).
NUMERIC_TYPES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64".split()
)

# Primitive names that are not numbers, to tell them from message type names.
_PRIMITIVES = NUMERIC_TYPES | {"string", "bounded_string", "wstring", "float128"}


@dataclass(frozen=True)
class NameKey:
    """A path part that selects an array element by name, ``velocity[elbow_joint]``."""

    name: str

    def __str__(self) -> str:
        return f"[{self.name}]"


#: A parsed field path: field names, 0-based indices and name lookups.
FieldPath = tuple[str | int | NameKey, ...]


@dataclass(frozen=True)
class LeafField:
    """One field of a message type after nested messages are flattened."""

    path: str
    type: str
    count: int | None

    @property
    def numeric(self) -> bool:
        """True if the values are numbers (a scalar or an array of them)."""
        return self.type in NUMERIC_TYPES


def typestore_for(distro: str | None) -> Typestore:
    """The built-in rosbags type store of a ROS distribution."""
    from rosbags.typesys import Stores, get_typestore

    # short names: humble, noetic, latest
    stores = {s.value.split("_", 1)[-1]: s for s in Stores if s is not Stores.EMPTY}
    key = (distro or DEFAULT_DISTRO).strip().lower()
    store = stores.get(key) or stores.get(key.split("_", 1)[-1])
    if store is None:
        raise InputError(
            f"unknown ROS distribution {quote(distro)} for {arg('ros_distro')}; use one of "
            f"{', '.join(stores)}"
        )
    return get_typestore(store)


def _fields(msgtype: str, typestore: Typestore) -> list[tuple[str, tuple[Any, Any]]]:
    try:
        return list(typestore.fielddefs[msgtype][1])
    except KeyError:
        pass
    # A bare "WrenchStamped" or ROS 1 style "geometry_msgs/WrenchStamped" is a common
    # slip: match on the last part as well as on the whole name (difflib is quadratic in
    # the name's length: no type is named in hundreds of characters).
    tails: dict[str, list[str]] = {}
    for known in typestore.fielddefs:
        tails.setdefault(known.rsplit("/", 1)[-1], []).append(known)
    close = difflib.get_close_matches(msgtype[:200], list(typestore.fielddefs), n=3)
    for tail in difflib.get_close_matches(msgtype.rsplit("/", 1)[-1][:200], tails, n=3):
        close += [k for k in tails[tail] if k not in close]
    hint = f"; did you mean {' or '.join(close[:3])}?" if close else ""
    raise InputError(f"unknown message type {quote(msgtype)}{hint}") from None


def _leaves(msgtype: str, typestore: Typestore, prefix: str) -> Iterator[LeafField]:
    from rosbags.interfaces import Nodetype

    if prefix.count(".") > _MAX_NESTING:  # a damaged definition: rosbags' own code recurses
        raise InputError(
            f"message type {msgtype} holds itself, which no message can: its definition is damaged"
        )
    for name, (kind, detail) in _fields(msgtype, typestore):
        path = f"{prefix}{name}"
        if kind == Nodetype.BASE:
            yield LeafField(path, detail[0], None)
        elif kind == Nodetype.NAME:
            yield from _leaves(detail, typestore, f"{path}.")
        else:
            (elem_kind, elem), size = detail
            count = size if kind == Nodetype.ARRAY else -1
            yield LeafField(path, elem[0] if elem_kind == Nodetype.BASE else elem, count)


#: Messages nest fewer levels than this; a type that holds itself, without end.
_MAX_NESTING = 64


def leaf_fields(msgtype: str, typestore: Typestore) -> list[LeafField]:
    """Every field of ``msgtype`` in declaration order, nested messages flattened."""
    return list(_leaves(msgtype, typestore, ""))


def has_header(msgtype: str, typestore: Typestore) -> bool:
    """Whether messages of ``msgtype`` have a top-level ``header`` of type ``std_msgs/Header``."""
    return any(
        name == "header" and detail == "std_msgs/msg/Header"
        for name, (_, detail) in _fields(msgtype, typestore)
    )


def numeric_paths(
    msgtype: str, typestore: Typestore, sizes: dict[str, int] | None = None
) -> list[str]:
    """The numeric field paths users can pass after the topic, for listings."""
    shown = []
    for leaf in leaf_fields(msgtype, typestore):
        if not leaf.numeric:
            continue
        if leaf.count is None:
            shown.append(leaf.path)
        else:
            n = leaf.count if leaf.count >= 0 else (sizes or {}).get(leaf.path)
            shown.append(f"{leaf.path}[{'' if n is None else n}]")
    return shown


_PART = re.compile(r"([^.\[\]]+)((?:\[[^\[\]]*\])*)")


def parse_field_path(text: str) -> FieldPath:
    """Split ``"wrench.force.x"``, ``"velocity[2]"`` or ``"velocity[elbow_joint]"`` into parts."""
    parts: list[str | int | NameKey] = []
    for piece in text.strip().split("."):
        match = _PART.fullmatch(piece)
        if match is None:
            raise InputError(
                f"cannot read the field path {text!r}: {piece!r} is not a field name "
                f"(write fields as a.b.c, elements as a[2] or a[joint_name])"
            )
        parts.append(match.group(1))
        for key in re.findall(r"\[([^\[\]]*)\]", match.group(2)):
            key = key.strip()
            if not key:
                raise InputError(f"cannot read the field path {text!r}: empty brackets []")
            parts.append(int(key) if key.isdigit() else NameKey(key))
    return tuple(parts)


def format_field_path(path: Sequence[str | int | NameKey]) -> str:
    """The text of a parsed path, the inverse of :func:`parse_field_path`."""
    out = ""
    for part in path:
        if isinstance(part, str):
            out += f".{part}" if out else part
        else:
            out += f"[{part}]" if isinstance(part, int) else str(part)
    return out


def resolve_path(msgtype: str, path: FieldPath, typestore: Typestore, *, topic: str) -> LeafField:
    """Check that ``path`` names one number in messages of ``msgtype``."""
    fields_text = [p for p in path if isinstance(p, str)]
    wanted = ".".join(fields_text)
    shown = repr(format_field_path(path))
    leaves = {leaf.path: leaf for leaf in leaf_fields(msgtype, typestore)}
    leaf = leaves.get(wanted)
    index = path[len(fields_text) :]
    problem = None
    inner = [p for p in leaves if p.startswith(wanted + ".")]
    if leaf is None and inner:
        problem = (
            f"field {shown} is a message, not a number; choose one of its fields, e.g. {inner[0]}"
        )
    elif leaf is None:
        problem = f"has no field {shown}"
    elif any(isinstance(p, str) for p in index) or (
        not leaf.numeric and leaf.count is not None and leaf.type not in _PRIMITIVES
    ):
        problem = f"cannot select {shown}: paths into arrays of messages are not supported"
    elif not leaf.numeric:
        problem = f"field {shown} is a {leaf.type}, not a number"
    elif leaf.count is None and index:
        problem = f"field {wanted!r} is not an array, so {shown} selects nothing"
    elif leaf.count is not None and len(index) != 1:
        problem = f"field {wanted!r} is an array; choose one element, e.g. {wanted}[0] or {wanted}[joint_name]"
    if problem is None:
        assert leaf is not None
        return leaf
    close = difflib.get_close_matches(wanted, list(leaves), n=1) if not (leaf or inner) else []
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise InputError(
        f"topic {topic} ({msgtype}) {problem}{hint}; its numeric fields are: "
        f"{cut_list(numeric_paths(msgtype, typestore)) or '(none)'}"
    )


def field_value(message: Any, path: FieldPath) -> Any:
    """The value at ``path`` in a decoded message (rosbags', or mcap's decoders': attributes,
    dict keys or protobuf fields); a :class:`LookupError` says what the message lacks."""
    value, holder = message, message
    for part in path:
        if isinstance(part, str):
            inner = child(value, part, _NONE)
            if inner is _NONE:
                raise LookupError(f"it has no field {part!r}")
            holder, value = value, inner
            continue
        if isinstance(part, NameKey):
            names = list(child(holder, "name") or [])
            if part.name not in names:
                raise LookupError(
                    f"{part.name!r} is not in the message's name array "
                    f"{names if names else '(empty or missing)'}"
                )
            part = names.index(part.name)
        size = len(value) if hasattr(value, "__len__") and not isinstance(value, str) else 0
        if part >= size:
            raise LookupError(f"index {part} is out of range: the array has {size} elements")
        value = value[part]
    return value


_NONE = object()


def child(obj: Any, name: str, default: Any = None) -> Any:
    """Field ``name`` of a decoded message (an attribute, dict key or protobuf field)."""
    return obj.get(name, default) if isinstance(obj, dict) else getattr(obj, name, default)
