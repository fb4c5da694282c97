"""How a line of ``ros2 topic echo --csv`` output splits into the fields of a message type.

ros2cli writes each message as its fields in declaration order, nested
messages flattened, each array or sequence inline with its elements
comma-separated, strings unquoted, numbers as Python's ``str()``. Nothing is
quoted or named, so the fields come from the type definition
(:mod:`vibtool.readers.messages.rosmsg`, flattened by :func:`message_tree`), and where a
message has sequences the number of fields varies from line to line.

How a line is split into fields (:func:`layout`):

* every token (text between commas) is classed (:func:`token_kind`): integer,
  float (``1.0``, ``nan``, ``1e-05``), ``True``/``False``, empty, or other text;
  integer fields take only integers, float fields integers or floats, bools
  ``True``/``False``, strings anything;
* an empty sequence is an empty field, except that ros2cli adds no comma
  before a message's first non-empty field, so empty fields at the start of a
  message (e.g. ``layout.dim`` of ``std_msgs/Float64MultiArray``) leave no trace;
* every way of giving the sequences lengths that fits the tokens is found; if
  there are several, those where the non-empty sequences of one message have
  the same length win (``sensor_msgs/JointState``: ``name``, ``position``,
  ``velocity``, ``effort``, so a line has ``3 + 4 n`` fields, or ``3 + 2 n + 2``
  without velocities and efforts). If that leaves none or several, the line is
  an error naming the type and its number of fields.

A string with a comma in it, or a sequence of strings starting with empty
ones, cannot be told apart from other fields; such lines are errors or, if they
happen to fit, misread.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...errors import InputError, arg
from ..messages.rosmsg import NUMERIC_TYPES, LeafField, leaf_fields

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

__all__ = ["Layout", "Message", "layout", "message_tree", "token_kind", "token_value"]

# Ways of splitting one line, and steps of the search, before it counts as ambiguous.
_MAX_SPLITS = 4096
_MAX_TRIES = 200_000
_INT = re.compile(r"[+-]?\d+")
_FLOATS = frozenset({"float32", "float64", "float128"})
_BYTES = re.compile(r"b'(?:[^'\\]|\\.)*'|b\"(?:[^\"\\]|\\.)*\"")


# --------------------------------------------------------------------------- type tree


@dataclass(frozen=True)
class _Field:
    """A field of primitives: a scalar (``count`` None), an array (n) or a sequence (-1)."""

    path: str
    type: str
    count: int | None


@dataclass(frozen=True)
class Message:
    """A nested message type: its fields, written one after the other.

    Attributes
    ----------
    path : str
        Its dotted path in the whole type (empty for the whole type).
    fields : tuple
        Its fields: primitives (scalars, arrays, sequences), nested messages,
        and arrays or sequences of messages.
    """

    path: str
    fields: tuple[_Field | Message | _Messages, ...]


@dataclass(frozen=True)
class _Messages:
    """An array (``count`` n) or sequence (-1) of messages."""

    path: str
    element: Message
    count: int


def message_tree(leaves: list[LeafField], typestore: Typestore, prefix: str = "") -> Message:
    """The nesting that :func:`~vibtool.readers.messages.rosmsg.leaf_fields` flattened into dotted paths.

    Parameters
    ----------
    leaves : list of LeafField
        The leaf fields of a message type (or of one nested message).
    typestore : Typestore
        Where the types of arrays and sequences of messages are defined.
    prefix : str
        The dotted path of the nested message ``leaves`` belong to, with a
        trailing dot; empty for the whole type.

    Returns
    -------
    Message
    """
    fields: list[_Field | Message | _Messages] = []
    k = 0
    while k < len(leaves):
        leaf = leaves[k]
        rest = leaf.path[len(prefix) :]
        if "." in rest:
            head = prefix + rest.split(".", 1)[0] + "."
            end = k
            while end < len(leaves) and leaves[end].path.startswith(head):
                end += 1
            fields.append(message_tree(leaves[k:end], typestore, head))
            k = end
            continue
        if leaf.count is not None and leaf.type not in NUMERIC_TYPES | {"string", "wstring"}:
            element = message_tree(leaf_fields(leaf.type, typestore), typestore)
            fields.append(_Messages(leaf.path, element, leaf.count))
        else:
            fields.append(_Field(leaf.path, leaf.type, leaf.count))
        k += 1
    return Message(prefix.rstrip("."), tuple(fields))


# --------------------------------------------------------------------------- tokens


def token_kind(token: str) -> str:
    """The class of a token: ``e`` empty, ``i`` integer, ``f`` float, ``b`` bool, ``s`` text.

    Parameters
    ----------
    token : str
        Text between two commas.

    Returns
    -------
    str
        One letter.
    """
    if not token:
        return "e"
    if _INT.fullmatch(token):
        return "i"
    if token in ("True", "False"):
        return "b"
    try:
        float(token)
    except ValueError:
        return "s"
    return "f"


def _fits(kind: str, type_: str, *, first: bool) -> bool:
    """Whether a token of class ``kind`` (see :func:`token_kind`) can be a value of type ``type_``.

    Strings take anything, empty included except as the ``first`` element
    (ros2cli drops an array's leading empty strings with their commas).
    """
    if type_ in _FLOATS:
        return kind in ("i", "f")
    if type_ == "bool":
        return kind == "b"
    if type_ == "byte":
        return kind in ("i", "s")  # rclpy gives bytes objects: b'\x01'
    if type_ in NUMERIC_TYPES:
        return kind == "i"
    return kind != "e" or not first


def _least(msg: Message) -> int:
    """The fewest tokens a message can be written in (its numbers are never empty)."""
    total = 0
    for field in msg.fields:
        if isinstance(field, Message):
            total += _least(field)
        elif isinstance(field, _Messages):
            total += max(field.count, 0) * _least(field.element)
        elif field.type in NUMERIC_TYPES:
            total += 1 if field.count is None else max(field.count, 0)
    return total


@dataclass(frozen=True)
class _Split:
    """One way of reading some tokens: where each primitive element is, sequence lengths."""

    end: int
    started: bool
    slots: tuple[tuple[str, int], ...] = ()
    lengths: tuple[tuple[str, int], ...] = ()


class _Ambiguous(Exception):
    """Too many ways to read one line (more than :data:`_MAX_SPLITS`, or a long search)."""


class _Solver:
    """All ways of reading the token classes of one line as a message type.

    With ``parallel``, only ways in which the non-empty sequences of each
    message have one length are tried (a much smaller search).
    """

    def __init__(self, kinds: str, *, parallel: bool) -> None:
        self.kinds = kinds
        self.parallel = parallel
        self.tried = 0

    def message(
        self, msg: Message, pos: int, started: bool, seen: tuple = (), k: int = 0
    ) -> Iterator[_Split]:
        """Read fields ``k:`` of ``msg`` from token ``pos``.

        ``started``: a field of ``msg`` was written (so the next has a comma
        before it); ``seen``: sequence lengths chosen so far.
        """
        if k == len(msg.fields):
            yield _Split(pos, started)
            return
        self.tried += 1
        if self.tried > _MAX_TRIES:
            raise _Ambiguous
        for piece in self.field(msg.fields[k], pos, seen):
            if piece.started:
                nxt, now = piece.end, True
            elif started:
                # An empty field after the first written one still has its comma.
                if self.kinds[pos : pos + 1] != "e":
                    continue
                nxt, now = pos + 1, True
            else:
                nxt, now = pos, False
            for rest in self.message(msg, nxt, now, seen + piece.lengths, k + 1):
                yield _Split(
                    rest.end, rest.started, piece.slots + rest.slots, piece.lengths + rest.lengths
                )

    def field(self, field: _Field | Message | _Messages, pos: int, seen: tuple) -> Iterator[_Split]:
        """Ways of reading one field from ``pos``; ``started`` false: it wrote nothing."""
        if isinstance(field, Message):
            yield from self.message(field, pos, False, seen)
        elif isinstance(field, _Messages):
            yield from self._messages(field, pos, seen)
        elif field.count is None:
            yield from self._scalar(field, pos)
        else:
            yield from self._array(field, pos, seen)

    def _scalar(self, field: _Field, pos: int) -> Iterator[_Split]:
        kind = self.kinds[pos : pos + 1]
        if field.type in ("string", "wstring"):
            # An empty string: an empty token, or none at the start of a message.
            yield _Split(pos, False)
        if kind and _fits(kind, field.type, first=True):
            yield _Split(pos + 1, True, ((field.path, pos),))

    def _lengths(self, path: str, count: int, seen: tuple, most: int) -> range | tuple:
        """The lengths to try for an array (its size) or a sequence."""
        if count >= 0:
            return (count,)
        if self.parallel:
            same = {n for parent, n in seen if parent == _parent(path) and n}
            if same:
                return (0, *same)
        return range(most + 1)

    def _array(self, field: _Field, pos: int, seen: tuple) -> Iterator[_Split]:
        count = field.count
        assert count is not None  # a scalar is read by _scalar
        fit = 0  # tokens from pos that can be elements, one after the other
        while pos + fit < len(self.kinds) and _fits(
            self.kinds[pos + fit], field.type, first=fit == 0
        ):
            fit += 1
        for n in self._lengths(field.path, count, seen, fit):
            length = ((_parent(field.path), n),) if count < 0 else ()
            if n == 0:
                yield _Split(pos, False, (), length)
            elif n <= fit:
                slots = tuple((f"{field.path}[{i}]", pos + i) for i in range(n))
                yield _Split(pos + n, True, slots, length)

    def _messages(self, field: _Messages, pos: int, seen: tuple) -> Iterator[_Split]:
        left = len(self.kinds) - pos
        least = _least(field.element)
        most = left // least if least else left + 1
        for n in self._lengths(field.path, field.count, seen, most):
            length = ((_parent(field.path), n),) if field.count < 0 else ()
            # Elements are joined as a message's fields are: leading empty ones vanish.
            array = Message(field.path, (field.element,) * n)
            for split in self.message(array, pos, False, seen + length):
                yield _Split(split.end, split.started, (), length)  # no paths into them


def _parent(path: str) -> str:
    return path.rsplit(".", 1)[0] if "." in path else ""


def _parallel(split: _Split) -> bool:
    """Whether the non-empty sequences of each message all have the same length."""
    seen: dict[str, int] = {}
    for parent, n in split.lengths:
        if n and seen.setdefault(parent, n) != n:
            return False
    return True


@dataclass(frozen=True)
class Layout:
    """Where each primitive element of a message type is in a line of tokens.

    Attributes
    ----------
    slots : dict of str to int
        ``"wrench.force.x"``, ``"position[2]"``, ... to the 0-based token index.
    """

    slots: dict[str, int]


def _splits(msg: Message, kinds: str, *, parallel: bool) -> list[_Split]:
    """Every way of reading the whole line; two (ambiguous) if the search is too long."""
    solver = _Solver(kinds, parallel=parallel)
    found: list[_Split] = []
    try:
        for split in solver.message(msg, 0, False):
            if split.end == len(kinds):
                found.append(split)
                if len(found) > _MAX_SPLITS:
                    raise _Ambiguous
    except _Ambiguous:
        return [_Split(0, False), _Split(0, False)]
    return found


def layout(msg: Message, kinds: str, *, msgtype: str, source: str, row: int) -> Layout:
    """Split a line whose tokens have classes ``kinds`` (see :func:`token_kind`) into fields.

    Parameters
    ----------
    msg : Message
        The message type (see :func:`message_tree`).
    kinds : str
        The class of each token of the line, one letter each.
    msgtype : str
        The type's name, for the message.
    source : str
        File name, for the message.
    row : int
        The line's 1-based row, for the message.

    Returns
    -------
    Layout

    Raises
    ------
    InputError
        If no way or several ways fit (see the module); the message names the
        type and the number of fields.
    """
    found = _splits(msg, kinds, parallel=True)
    if len(found) != 1:
        found = _splits(msg, kinds, parallel=False)
        if len(found) > 1:
            found = [s for s in found if _parallel(s)] or found
    if len(found) == 1:
        return Layout(dict(found[0].slots))
    count = len(kinds) if kinds else 0
    one = count == 1
    what = (
        f"{'does' if one else 'do'} not fit {msgtype}"
        if not found
        else f"{'fits' if one else 'fit'} {msgtype} in more than one way"
    )
    raise InputError(
        f"{source}: row {row} has {count} comma-separated {'field' if one else 'fields'}, "
        f"which {what} (its fields: "
        f"{_shape(msg)}); check the type passed to {arg('ros2_csv')}"
    )


def _shape(msg: Message) -> str:
    """The fields of a type as a line of them looks: ``a, b[3], c[]``."""
    out = []
    for field in msg.fields:
        if isinstance(field, Message):
            out.append(_shape(field))
        else:
            n = field.count
            out.append(field.path + ("" if n is None else f"[{'' if n < 0 else n}]"))
    return ", ".join(out)


# --------------------------------------------------------------------------- values


def token_value(token: str, type_: str) -> float:
    """The value of a token of a numeric field, as float64.

    Parameters
    ----------
    token : str
        The token, which fits the field's type (see :func:`layout`).
    type_ : str
        The field's primitive type, e.g. ``float32``, ``int64``, ``bool``, ``byte``.

    Returns
    -------
    float
        NaN for a ``byte`` that is not one byte.
    """
    if type_ == "bool":
        return 1.0 if token == "True" else 0.0
    if type_ == "float32":
        # rclpy prints float32 arrays as numpy float32 ("0.1"): the nearest float32.
        return float(np.float32(token))
    if type_ == "byte" and not _INT.fullmatch(token):
        raw = ast.literal_eval(token) if _BYTES.fullmatch(token) else b""
        return float(raw[0]) if len(raw) == 1 else float("nan")
    # Integers too: float() of the text rounds as float(int()) does, without int()'s
    # limit of 4300 digits or its overflow past 1e308.
    return float(token)
