"""What ``--signal /topic.field.path`` names on a live graph: the topic, the field, the class.

The installed class's fields become a rosbags type store, so that a path is checked, and its
error worded, exactly as for a bag (:func:`~vibtool.readers.messages.rosmsg.resolve_path`).
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import InputError, arg, quote
from ..readers.messages.rosmsg import FieldPath, field_value, parse_field_path

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore


_EXAMPLE = "/wrench.wrench.force.z"
# rosidl's spelling of a primitive, where the .msg one differs
_PRIMITIVES = {"double": "float64", "float": "float32", "boolean": "bool", "octet": "byte"}
_SEQUENCE = re.compile(r"sequence<(.+?)(?:, ?(\d+))?>")
_ARRAY = re.compile(r"(.+)\[(\d+)\]")
_BOUNDED_STRING = re.compile(r"(w?string)<(\d+)>")


@dataclass(frozen=True)
class SignalSpec:
    """One ``--signal``: its name as given, its topic (before the first dot) and field path."""

    name: str
    topic: str
    path: FieldPath


def split_signal(text: str) -> SignalSpec:
    """``/topic.field.path`` into its topic and field path; InputError without a field."""
    topic, _, fieldtext = text.strip().partition(".")
    if not topic.strip("/") or not fieldtext:
        raise InputError(
            f"{arg('signal')} {quote(text)} names no field: write /topic.field.path, "
            f"e.g. {arg('signal', _EXAMPLE)}"
        )
    return SignalSpec(text.strip(), topic, parse_field_path(fieldtext))


def message_class(msgtype: str, user: str) -> Any:
    """The installed class of ``pkg/msg/Type``, or an InputError naming ``user`` (what needs it)."""
    pkg, _, name = msgtype.rpartition("/")
    pkg = pkg.split("/")[0]
    try:
        return getattr(importlib.import_module(f"{pkg}.msg"), name)
    except (ImportError, AttributeError):
        raise InputError(
            f"{user} needs {msgtype}, which is not installed here: install "
            f"ros-{pkg.replace('_', '-')} (pip) or source the workspace that builds it"
        ) from None


def _msg_type(kind: str) -> str:
    """A field type as rosidl's Python classes spell it, in ``.msg`` syntax."""
    if m := _SEQUENCE.fullmatch(kind):
        return f"{_msg_type(m[1])}[{'<=' + m[2] if m[2] else ''}]"
    if m := _ARRAY.fullmatch(kind):
        return f"{_msg_type(m[1])}[{m[2]}]"
    if m := _BOUNDED_STRING.fullmatch(kind):
        return f"{m[1]}<={m[2]}"
    return _PRIMITIVES.get(kind, kind)


def typestore_of(cls: Any, msgtype: str) -> Typestore:
    """A rosbags type store of ``msgtype`` (installed as ``cls``) and every type it nests."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.EMPTY)
    todo, seen = [(msgtype, cls)], set()
    while todo:
        name, klass = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        fields = klass.get_fields_and_field_types()
        text = "\n".join(f"{_msg_type(kind)} {field}" for field, kind in fields.items())
        store.register(get_types_from_msg(text, name))
        for kind in fields.values():
            inner = _msg_type(kind).split("[")[0]  # a nested message type is pkg/Name
            if "/" in inner:
                pkg, type_name = inner.split("/")
                full = f"{pkg}/msg/{type_name}"
                todo.append((full, message_class(full, name)))
    return store


def value_of(message: Any, spec: SignalSpec) -> float | None:
    """The signal's value in ``message``, or None where the message lacks it (a short array)."""
    try:
        return float(field_value(message, spec.path))
    except LookupError:
        return None


def expand_patterns(patterns: list[str], topic: str, msgtype: str, message: Any) -> list[str]:
    """The signals ``patterns`` name in a topic's first message, as for a log (InputError:
    one names nothing)."""
    from ..readers.contents import FieldInfo, LogInventory, Timing, TopicInfo, element_names
    from ..readers.messages.rosmsg import leaf_fields
    from ..readers.patterns import candidates, expand, listed

    store = typestore_of(type(message), msgtype)
    fields = []
    for leaf in leaf_fields(msgtype, store):
        if not leaf.numeric:
            continue
        path = tuple(leaf.path.split("."))
        length, names = leaf.count, None
        if length is not None:
            length = len(field_value(message, path))
            names = element_names(getattr(field_value(message, path[:-1]), "name", None), length)
        fields.append(FieldInfo(leaf.path, leaf.type, length, names))
    inv = LogInventory(topic, "ros2", topics=(TopicInfo(topic, msgtype, Timing(1), tuple(fields)),))
    found, unmatched = expand(patterns, inv)
    if unmatched:
        raise InputError(
            f"{arg('signal')} {quote(unmatched[0])} names no field of {topic} ({msgtype}) in "
            f"its first message; it has: {listed(candidates(inv))}"
        )
    return found
