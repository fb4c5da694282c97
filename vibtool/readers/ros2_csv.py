"""``ros2 topic echo --csv`` output: one message a line, no header (``--ros2-csv TYPE``).

ros2cli writes each message as its fields in declaration order, nested
messages flattened, each array or sequence inline with its elements
comma-separated, strings unquoted, numbers as Python's ``str()``. Nothing is
quoted or named, so the columns come from the type definition
(:mod:`vibtool.rosmsg`), and where a message has sequences the number of
fields varies from line to line.

How a line is split into fields (:func:`layout`):

* every token (text between commas) is classed: integer, float (``1.0``,
  ``nan``, ``1e-05``), ``True``/``False``, empty, or other text; integer fields
  take only integers, float fields integers or floats, bools ``True``/``False``,
  strings anything;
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

Times are ``header.stamp`` (``sec`` and ``nanosec``, exact integer nanoseconds)
in seconds since the first message, whose absolute time a note gives in UTC;
a type without a header needs ``--rate``. The offline reader and the stream
(:class:`Ros2CsvStream`) parse lines with the same :class:`Ros2CsvParser` and
check samples with the same :class:`~vibtool.timeseries.SampleBuilder`, so they
give the same samples, notes and errors (rows count non-blank lines from 1).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ..errors import DataError, InputError
from ..series.timeseries import SampleBuilder, Signal, SignalRequest, signal_from_frame
from .csv import decode
from .csv_stream import LineInput
from .rosmsg import (
    NUMERIC_TYPES,
    LeafField,
    NameKey,
    format_field_path,
    has_header,
    leaf_fields,
    numeric_paths,
    parse_field_path,
    resolve_path,
    typestore_for,
)

if TYPE_CHECKING:
    import pandas as pd
    from rosbags.typesys.store import Typestore

__all__ = ["TIME_NAME", "Layout", "Ros2CsvParser", "Ros2CsvStream", "layout", "read_ros2_csv"]

#: The name of the time column: seconds since the first message's header stamp.
TIME_NAME = "header.stamp"
_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
# Ways of splitting one line, and steps of the search, before it counts as ambiguous.
_MAX_SPLITS = 4096
_MAX_TRIES = 200_000
_CACHE_SIZE = 4096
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
class _Message:
    """A nested message: its fields, written one after the other."""

    path: str
    fields: tuple[_Field | _Message | _Messages, ...]


@dataclass(frozen=True)
class _Messages:
    """An array (``count`` n) or sequence (-1) of messages."""

    path: str
    element: _Message
    count: int


def _tree(leaves: list[LeafField], typestore: Typestore, prefix: str = "") -> _Message:
    """The nesting that :func:`~vibtool.rosmsg.leaf_fields` flattened into dotted paths."""
    fields: list[_Field | _Message | _Messages] = []
    k = 0
    while k < len(leaves):
        leaf = leaves[k]
        rest = leaf.path[len(prefix) :]
        if "." in rest:
            head = prefix + rest.split(".", 1)[0] + "."
            end = k
            while end < len(leaves) and leaves[end].path.startswith(head):
                end += 1
            fields.append(_tree(leaves[k:end], typestore, head))
            k = end
            continue
        if leaf.count is not None and leaf.type not in NUMERIC_TYPES | {"string", "wstring"}:
            element = _tree(leaf_fields(leaf.type, typestore), typestore)
            fields.append(_Messages(leaf.path, element, leaf.count))
        else:
            fields.append(_Field(leaf.path, leaf.type, leaf.count))
        k += 1
    return _Message(prefix.rstrip("."), tuple(fields))


# --------------------------------------------------------------------------- tokens


def _kind(token: str) -> str:
    """``e`` empty, ``i`` integer, ``f`` float, ``b`` bool, ``s`` other text."""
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
    """Whether a token of class ``kind`` (see :func:`_kind`) can be a value of type ``type_``.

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


def _least(msg: _Message) -> int:
    """The fewest tokens a message can be written in (its numbers are never empty)."""
    total = 0
    for field in msg.fields:
        if isinstance(field, _Message):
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
        self, msg: _Message, pos: int, started: bool, seen: tuple = (), k: int = 0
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

    def field(
        self, field: _Field | _Message | _Messages, pos: int, seen: tuple
    ) -> Iterator[_Split]:
        """Ways of reading one field from ``pos``; ``started`` false: it wrote nothing."""
        if isinstance(field, _Message):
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
        fit = 0  # tokens from pos that can be elements, one after the other
        while pos + fit < len(self.kinds) and _fits(
            self.kinds[pos + fit], field.type, first=fit == 0
        ):
            fit += 1
        for n in self._lengths(field.path, field.count, seen, fit):
            length = ((_parent(field.path), n),) if field.count < 0 else ()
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
            array = _Message(field.path, (field.element,) * n)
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


def _splits(msg: _Message, kinds: str, *, parallel: bool) -> list[_Split]:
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


def layout(msg: _Message, kinds: str, *, msgtype: str, source: str, row: int) -> Layout:
    """Split a line whose tokens have classes ``kinds`` (see :func:`_kind`) into fields.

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
        f"{_shape(msg)}); check the type passed to --ros2-csv"
    )


def _shape(msg: _Message) -> str:
    """The fields of a type as a line of them looks: ``a, b[3], c[]``."""
    out = []
    for field in msg.fields:
        if isinstance(field, _Message):
            out.append(_shape(field))
        else:
            n = field.count
            out.append(field.path + ("" if n is None else f"[{'' if n < 0 else n}]"))
    return ", ".join(out)


# --------------------------------------------------------------------------- values


def _number(token: str, type_: str) -> float:
    """The value of a token of a numeric field, as float64."""
    if type_ == "bool":
        return 1.0 if token == "True" else 0.0
    if type_ == "float32":
        # rclpy prints float32 arrays as numpy float32 ("0.1"): the nearest float32.
        return float(np.float32(token))
    if type_ == "byte" and not _INT.fullmatch(token):
        raw = ast.literal_eval(token) if _BYTES.fullmatch(token) else b""
        return float(raw[0]) if len(raw) == 1 else float("nan")
    if type_ in _FLOATS:
        return float(token)
    return float(int(token))


def _msgtype(name: str) -> str:
    """``pkg/msg/Type``; ``pkg/Type`` (ROS 1 style) is taken as that."""
    parts = name.strip().split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name.strip()


def _iso(ns: int) -> str:
    """Nanoseconds since the epoch as ISO 8601 UTC, to the nanosecond."""
    sec, frac = divmod(ns, 10**9)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


class Ros2CsvParser:
    """Lines of ``ros2 topic echo --csv`` output into ``(time, value)`` rows.

    Parameters
    ----------
    request : SignalRequest
        ``ros2_csv`` is the type; ``signal`` a field path such as
        ``wrench.force.x``, ``position[2]`` or ``position[elbow_joint]``; ``rate``
        for types without a header.
    source : str
        Name for messages.

    Attributes
    ----------
    signal_name : str
        The field path read.
    time_name : str or None
        :data:`TIME_NAME`, or None when times come from ``rate``.
    request : SignalRequest
        What the sample checks get: the two columns of :meth:`frame`, times in s.

    Raises
    ------
    InputError
        On an unknown type, a field that is not one number, ``--time`` or
        ``--time-source log``, or a type without a header and no ``--rate``.
    """

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        assert request.ros2_csv is not None
        self.source = source
        self.msgtype = _msgtype(request.ros2_csv)
        typestore = typestore_for(request.ros_distro)
        try:
            leaves = leaf_fields(self.msgtype, typestore)
        except InputError as exc:
            raise InputError(f"--ros2-csv: {exc}") from None
        self._tree = _tree(leaves, typestore)
        self._types = {leaf.path: leaf.type for leaf in leaves}
        self._check_time(request, has_header(self.msgtype, typestore))
        self.time_name = None if request.rate is not None else TIME_NAME
        self._path = self._signal_path(request, typestore)
        self.signal_name = format_field_path(self._path)
        self.request = replace(
            request, signal=self.signal_name, time=self.time_name, time_unit="s", ros2_csv=None
        )
        self.rows = 0
        self._origin: int | None = None
        self._layouts: dict[str, Layout] = {}

    def _check_time(self, request: SignalRequest, header: bool) -> None:
        kind = f"ros2 topic echo --csv of {self.msgtype}"
        if request.time is not None:
            raise InputError(
                f"--time does not apply to {kind}: times are its header stamps (or pass --rate HZ)"
            )
        if request.time_source == "log":
            raise InputError(
                f"{kind} has no log times, only header stamps; pass "
                f"--time-source header (or auto), or --rate HZ"
            )
        if not header and request.rate is None:
            raise InputError(
                f"{self.msgtype} has no header stamp, so {kind} has no times; "
                f"pass --rate HZ (the rate it was published at)"
            )

    def _signal_path(self, request: SignalRequest, typestore: Typestore) -> tuple:
        topic = f"{self.source} as --ros2-csv"
        if request.signal is not None:
            path = parse_field_path(request.signal)
            resolve_path(self.msgtype, path, typestore, topic=topic)
            return path
        numbers = [p for p in numeric_paths(self.msgtype, typestore) if not p.startswith("header.")]
        if len(numbers) == 1 and not numbers[0].endswith("]"):
            return parse_field_path(numbers[0])
        raise InputError(
            f"{self.source}: choose the field of {self.msgtype} to analyse with --signal, "
            f"e.g. --signal {numbers[0] if numbers else 'FIELD'}; its numeric fields are: "
            f"{', '.join(numbers) or '(none)'}"
        )

    @property
    def start_note(self) -> list[str]:
        """The note giving the absolute time of the first message (once one was read)."""
        if self._origin is None or self.time_name is None:
            return []
        return [
            f"times are header.stamp in seconds since the first message, stamped "
            f"{_iso(self._origin)} ({self._origin} ns since the epoch)"
        ]

    def parse(self, text: str) -> tuple[dict[str, np.ndarray], InputError | DataError | None]:
        """Columns for the complete lines of ``text``, and the error of the first bad one.

        The columns hold the lines before that error, so a caller can check
        them (an earlier bad sample is reported first) before raising it.
        """
        times: list[float] = []
        values: list[float] = []
        error = None
        for line in text.split("\n"):
            line = line.rstrip("\r")
            if not line.strip(" \t"):
                continue
            self.rows += 1
            try:
                t, y = self._line(line)
            except (InputError, DataError) as exc:
                error = exc
                break
            times.append(t)
            values.append(y)
        columns = {self.signal_name: np.array(values, dtype=np.float64)}
        if self.time_name is not None:
            columns = {self.time_name: np.array(times, dtype=np.float64), **columns}
        return columns, error

    def _line(self, line: str) -> tuple[float, float]:
        tokens = line.split(",")
        kinds = "".join(_kind(t) for t in tokens)
        found = self._layouts.get(kinds)
        if found is None:
            found = layout(
                self._tree, kinds, msgtype=self.msgtype, source=self.source, row=self.rows
            )
            if len(self._layouts) < _CACHE_SIZE:
                self._layouts[kinds] = found
        return self._time(tokens, found), self._value(tokens, found)

    def _time(self, tokens: list[str], found: Layout) -> float:
        if self.time_name is None:
            return float("nan")
        sec, nanosec = (int(tokens[found.slots[name]]) for name in _STAMP)
        ns = sec * 10**9 + nanosec
        if self._origin is None:
            self._origin = ns
        return (ns - self._origin) / 10**9  # exact integers, one rounding

    def _value(self, tokens: list[str], found: Layout) -> float:
        *fields, last = self._path
        if isinstance(last, NameKey):
            holder = ".".join([str(f) for f in fields[:-1]] + ["name"])
            names = _elements(tokens, found, holder)
            if last.name not in names:
                raise DataError(
                    f"{self.source}: row {self.rows}: {last.name!r} is not in {holder} "
                    f"({', '.join(names) or 'empty'}); choose a joint that is"
                )
            last = names.index(last.name)
        key = format_field_path((*fields, last))
        if key not in found.slots:
            array = format_field_path(tuple(fields))
            count = len(_elements(tokens, found, array))
            raise DataError(
                f"{self.source}: row {self.rows}: {array} has {count} elements here, so "
                f"{self.signal_name} does not exist; choose an index below {count}"
            )
        base = format_field_path(tuple(f for f in self._path if isinstance(f, str)))
        return _number(tokens[found.slots[key]], self._types[base])


def _elements(tokens: list[str], found: Layout, path: str) -> list[str]:
    """The tokens of array ``path`` in this line."""
    out = []
    while f"{path}[{len(out)}]" in found.slots:
        out.append(tokens[found.slots[f"{path}[{len(out)}]"]])
    return out


def _frame(columns: dict[str, np.ndarray]) -> pd.DataFrame:
    import pandas as pd

    return pd.DataFrame(columns)


def _with_notes(signal: Signal, notes: list[str]) -> Signal:
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


def read_ros2_csv(data: bytes, request: SignalRequest, *, source: str) -> Signal:
    """Read a whole ``ros2 topic echo --csv`` log (see the module).

    Raises
    ------
    InputError
        As :class:`Ros2CsvParser`, on no lines, or on a line that does not fit the type.
    DataError
        As :func:`~vibtool.timeseries.signal_from_frame`.
    """
    parser = Ros2CsvParser(request, source=source)
    columns, error = parser.parse(decode(data))
    if error is not None:
        # Samples before the bad line may hold an earlier error: it wins, as in a stream.
        SampleBuilder(parser.request, source=source).add_frame(_frame(columns))
        raise error
    if not parser.rows:
        raise InputError(f"{source} has no lines: pipe 'ros2 topic echo --csv TOPIC' in")
    signal = signal_from_frame(_frame(columns), parser.request, source=source)
    return _with_notes(signal, parser.start_note)


class Ros2CsvStream(LineInput):
    """``ros2 topic echo --csv`` from a byte stream, chunk by chunk (``--stream``).

    The same interface as :class:`~vibtool.readers.csv_stream.CsvStream`: the
    samples, notes and errors are those of :func:`read_ros2_csv`.

    Raises
    ------
    InputError
        As :class:`Ros2CsvParser`; ``--nan interpolate`` needs the whole log.
    """

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        if request.nan == "interpolate":
            raise InputError("--nan interpolate needs the whole log; use --nan drop with --stream")
        super().__init__(raw)
        self.source = source
        self._parser = Ros2CsvParser(request, source=source)
        self._builder = SampleBuilder(self._parser.request, source=source)
        self.signal_name = self._parser.signal_name
        self.time_name = self._parser.time_name

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the offline reader says it."""
        return [*self._parser.start_note, *self._builder.notes]

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of complete lines.

        Raises
        ------
        InputError, DataError
            As the offline reader would for the same lines, when the stream reaches them.
        """
        while True:
            block = self._take_lines()
            if block:
                columns, error = self._parser.parse(decode(block))
                if len(next(iter(columns.values()))):
                    s = self._builder.add_frame(_frame(columns))
                    yield s.t, s.y
                if error is not None:
                    raise error
            if self._eof and not self._buf:
                break
            self._fill()
        if not self._parser.rows:
            raise InputError(f"{self.source} has no lines: pipe 'ros2 topic echo --csv TOPIC' in")
        self._builder.check_length()
