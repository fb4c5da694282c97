"""``ros2 topic echo --csv`` output: one message a line, no header (``--ros2-csv TYPE``)."""

from __future__ import annotations

import ast
import re
import warnings
from collections.abc import Iterator, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ...errors import DataError, InputError, VibtoolError, arg, quote
from ...series.request import Signal, SignalRequest
from ...series.whole import SampleBuilder, signal_from_frame
from ..base import (
    BaseReader,
    SignalOutcome,
    SignalStream,
    attempt,
    read_bytes,
    recorded,
    source_name,
    stream_from,
)
from ..messages.rosmsg import (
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
from .text import MAX_CELL_BYTES, LineInput, cell_error, decode, decode_log, no_interpolation

if TYPE_CHECKING:
    import pandas as pd
    from rosbags.typesys.store import Typestore

__all__ = ["Ros2CsvParser", "Ros2CsvReader", "Ros2CsvStream"]

#: The name of the time column: seconds since the first message's header stamp.
TIME_NAME = "header.stamp"
_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
# Layouts kept per line shape (the token classes of a line), of shapes up to this long.
_CACHE_SIZE = 4096
_CACHE_SHAPE = 4096
# builtin_interfaces/msg/Time: sec is an int32, nanosec a uint32.
_SEC_RANGE = (-(2**31), 2**31)
_NANOSEC_RANGE = (0, 2**32)
# Ways of splitting one line, and steps of the search, before it counts as ambiguous.
_MAX_SPLITS = 4096
_MAX_TRIES = 200_000
_INT = re.compile(r"[+-]?\d+")
_FLOATS = frozenset({"float32", "float64", "float128"})
_BYTES = re.compile(r"b'(?:[^'\\]|\\.)*'|b\"(?:[^\"\\]|\\.)*\"")
_NO_LINES = "has no lines: pipe 'ros2 topic echo --csv TOPIC' in"


@dataclass(frozen=True)
class _Field:
    """A field of primitives: a scalar (``count`` None), an array (n) or a sequence (-1)."""

    path: str
    type: str
    count: int | None


@dataclass(frozen=True)
class _Message:
    """A nested message type (``path`` empty for the whole type): its fields in order."""

    path: str
    fields: tuple[_Field | _Message | _Messages, ...]


@dataclass(frozen=True)
class _Messages:
    """An array (``count`` n) or sequence (-1) of messages."""

    path: str
    element: _Message
    count: int


def _tree(leaves: list[LeafField], typestore: Typestore, prefix: str = "") -> _Message:
    """The nesting that :func:`~vibtool.readers.messages.rosmsg.leaf_fields` flattened."""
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
    """Whether a token of class ``kind`` can be a value of ``type_`` (strings take anything,
    empty too except as an array's ``first`` element: ros2cli drops those with their commas)."""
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
    """Too many ways to read one line."""


def _parent(path: str) -> str:
    return path.rsplit(".", 1)[0] if "." in path else ""


class _Solver:
    """All ways of reading the token classes of one line as a message type; with
    ``parallel``, only those where the non-empty sequences of a message have one length."""

    def __init__(self, kinds: str, *, parallel: bool) -> None:
        self.kinds = kinds
        self.parallel = parallel
        self.tried = 0

    def message(
        self, msg: _Message, pos: int, started: bool, seen: tuple = (), k: int = 0
    ) -> Iterator[_Split]:
        """Fields ``k:`` of ``msg`` from token ``pos`` (``started``: a field was written,
        so the next has a comma before it; ``seen``: sequence lengths so far)."""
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
        if isinstance(field, _Message):
            yield from self.message(field, pos, False, seen)
        elif isinstance(field, _Messages):
            left = len(self.kinds) - pos
            least = _least(field.element)
            most = left // least if least else left + 1
            for n in self._lengths(field.path, field.count, seen, most):
                length = ((_parent(field.path), n),) if field.count < 0 else ()
                # Elements are joined as a message's fields are: leading empty ones vanish.
                array = _Message(field.path, (field.element,) * n)
                for split in self.message(array, pos, False, seen + length):
                    yield _Split(split.end, split.started, (), length)
        elif field.count is None:
            kind = self.kinds[pos : pos + 1]
            if field.type in ("string", "wstring"):
                yield _Split(pos, False)  # an empty string: no token at a message's start
            if kind and _fits(kind, field.type, first=True):
                yield _Split(pos + 1, True, ((field.path, pos),))
        else:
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

    def _lengths(self, path: str, count: int, seen: tuple, most: int) -> range | tuple:
        if count >= 0:
            return (count,)
        if self.parallel:
            same = {n for parent, n in seen if parent == _parent(path) and n}
            if same:
                return (0, *same)
        return range(most + 1)


def _parallel(split: _Split) -> bool:
    seen: dict[str, int] = {}
    return all(not n or seen.setdefault(parent, n) == n for parent, n in split.lengths)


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


def layout(msg: _Message, kinds: str, *, msgtype: str, source: str, row: int) -> dict[str, int]:
    """Where each primitive element (``wrench.force.x``, ``position[2]``) is in a line whose
    tokens have classes ``kinds``; raises :class:`InputError` if no way or several fit."""
    found = _splits(msg, kinds, parallel=True)
    if len(found) != 1:
        found = _splits(msg, kinds, parallel=False)
        if len(found) > 1:
            found = [s for s in found if _parallel(s)] or found
    if len(found) == 1:
        return dict(found[0].slots)
    one = len(kinds) == 1
    what = (
        f"{'does' if one else 'do'} not fit {msgtype}"
        if not found
        else f"{'fits' if one else 'fit'} {msgtype} in more than one way"
    )
    raise InputError(
        f"{source}: row {row} has {len(kinds)} comma-separated {'field' if one else 'fields'}, "
        f"which {what} (its fields: {_shape(msg)}); check the type passed to {arg('ros2_csv')}"
    )


def _value(token: str, type_: str) -> float:
    """A numeric field's token as float64 (NaN for a ``byte`` that is not one byte)."""
    if type_ == "bool":
        return 1.0 if token == "True" else 0.0
    if type_ == "float32":
        return float(np.float32(token))  # rclpy prints float32 as numpy does: the nearest
    if type_ == "byte" and not _INT.fullmatch(token):
        raw = ast.literal_eval(token) if _BYTES.fullmatch(token) else b""
        return float(raw[0]) if len(raw) == 1 else float("nan")
    # Integers too: float() of the text rounds as float(int()) does, without int()'s
    # limit of 4300 digits or its overflow past 1e308.
    return float(token)


def _msgtype(name: str) -> str:
    """``pkg/msg/Type``; ``pkg/Type`` (ROS 1 style) is taken as that."""
    parts = name.strip().split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name.strip()


def _iso(ns: int) -> str:
    sec, frac = divmod(ns, 10**9)
    return datetime.fromtimestamp(sec, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{frac:09d}Z"


class Ros2CsvParser:
    """Lines of ``ros2 topic echo --csv`` output into ``(time, value)`` rows."""

    def __init__(self, request: SignalRequest, *, source: str) -> None:
        assert request.ros2_csv is not None
        self.source = source
        self.msgtype = _msgtype(request.ros2_csv)
        typestore = typestore_for(request.ros_distro)
        try:
            leaves = leaf_fields(self.msgtype, typestore)
        except InputError as exc:
            raise InputError(f"{arg('ros2_csv')}: {exc.unspelled}") from None
        self._tree = _tree(leaves, typestore)
        self._types = {leaf.path: leaf.type for leaf in leaves}
        self._check_time(request, has_header(self.msgtype, typestore))
        self.time_name = None if request.rate is not None else TIME_NAME
        self._path = self._signal_path(request, typestore)
        self.signal_name = format_field_path(self._path)
        #: What the sample checks get: the two columns of the rows, times in s.
        self.request = replace(
            request, signal=self.signal_name, time=self.time_name, time_unit="s", ros2_csv=None
        )
        self.rows = 0
        self._origin: int | None = None
        self._layouts: dict[str, dict[str, int]] = {}

    def _check_time(self, request: SignalRequest, header: bool) -> None:
        kind = f"ros2 topic echo --csv of {self.msgtype}"
        if request.time is not None:
            raise InputError(
                f"{arg('time')} does not apply to {kind}: times are its header stamps (or pass "
                f"{arg('rate', 'HZ')})"
            )
        if request.time_source == "log":
            raise InputError(
                f"{kind} has no log times, only header stamps; pass "
                f"{arg('time_source', 'header')} (or auto), or {arg('rate', 'HZ')}"
            )
        if not header and request.rate is None:
            raise InputError(
                f"{self.msgtype} has no header stamp, so {kind} has no times; "
                f"pass {arg('rate', 'HZ')} (the rate it was published at)"
            )

    def _signal_path(self, request: SignalRequest, typestore: Typestore) -> tuple:
        if request.signal is not None:
            path = parse_field_path(request.signal)
            topic = f"{self.source} as {arg('ros2_csv')}"
            resolve_path(self.msgtype, path, typestore, topic=topic)
            return path
        numbers = [p for p in numeric_paths(self.msgtype, typestore) if not p.startswith("header.")]
        if len(numbers) == 1 and not numbers[0].endswith("]"):
            return parse_field_path(numbers[0])
        raise InputError(
            f"{self.source}: choose the field of {self.msgtype} to analyse with {arg('signal')}, "
            f"e.g. {arg('signal', numbers[0] if numbers else 'FIELD')}; its numeric fields are: "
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
        """Columns of the complete lines of ``text`` before the first bad one, and its error
        (a caller checks the rows before it first: an earlier bad sample is reported first)."""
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
        if len(line) > MAX_CELL_BYTES:
            longest = max(tokens, key=len)
            size = len(longest.encode("utf-8", "surrogatepass"))
            if size > MAX_CELL_BYTES:
                raise cell_error(self.source, f"row {self.rows}", longest, size)
        kinds = "".join(_kind(t) for t in tokens)
        slots = self._layouts.get(kinds)
        if slots is None:
            slots = layout(
                self._tree, kinds, msgtype=self.msgtype, source=self.source, row=self.rows
            )
            if len(self._layouts) < _CACHE_SIZE and len(kinds) <= _CACHE_SHAPE:
                self._layouts[kinds] = slots
        return self._time(tokens, slots), self._field(tokens, slots)

    def _time(self, tokens: list[str], slots: dict[str, int]) -> float:
        if self.time_name is None:
            return float("nan")
        sec_text, nanosec_text = (tokens[slots[name]] for name in _STAMP)
        # Lengths first: int() of a long run of digits is slow, and no int32 is long.
        sec = int(sec_text) if len(sec_text) <= 12 else _SEC_RANGE[1]
        nanosec = int(nanosec_text) if len(nanosec_text) <= 12 else _NANOSEC_RANGE[1]
        if not (
            _SEC_RANGE[0] <= sec < _SEC_RANGE[1]
            and _NANOSEC_RANGE[0] <= nanosec < _NANOSEC_RANGE[1]
        ):
            raise DataError(
                f"{self.source}: row {self.rows}: header.stamp is sec {quote(sec_text)}, nanosec "
                f"{quote(nanosec_text)}, not a ROS 2 time (sec is an int32, nanosec a uint32); "
                f"check the type passed to {arg('ros2_csv')}"
            )
        ns = sec * 10**9 + nanosec
        if self._origin is None:
            self._origin = ns
        return (ns - self._origin) / 10**9  # exact integers, one rounding

    def _field(self, tokens: list[str], slots: dict[str, int]) -> float:
        *fields, last = self._path
        if isinstance(last, NameKey):
            holder = ".".join([str(f) for f in fields[:-1]] + ["name"])
            names = _elements(tokens, slots, holder)
            if last.name not in names:
                listed = ", ".join(names[:20]) + (", ..." if len(names) > 20 else "")
                listed = listed if len(listed) <= 200 else listed[:199] + "…"
                raise DataError(
                    f"{self.source}: row {self.rows}: {quote(last.name)} is not in {holder} "
                    f"({listed or 'empty'}); choose a joint that is"
                )
            last = names.index(last.name)
        key = format_field_path((*fields, last))
        if key not in slots:
            array = format_field_path(tuple(fields))
            count = len(_elements(tokens, slots, array))
            raise DataError(
                f"{self.source}: row {self.rows}: {array} has {count} elements here, so "
                f"{self.signal_name} does not exist; choose an index below {count}"
            )
        base = format_field_path(tuple(f for f in self._path if isinstance(f, str)))
        return _value(tokens[slots[key]], self._types[base])


def _elements(tokens: list[str], slots: dict[str, int], path: str) -> list[str]:
    """The tokens of array ``path`` in this line."""
    out: list[str] = []
    while f"{path}[{len(out)}]" in slots:
        out.append(tokens[slots[f"{path}[{len(out)}]"]])
    return out


def _frame(columns: dict[str, np.ndarray]) -> pd.DataFrame:
    import pandas as pd

    return pd.DataFrame(columns)


def _read_text(text: str, request: SignalRequest, *, source: str) -> Signal:
    parser = Ros2CsvParser(request, source=source)
    columns, error = parser.parse(text)
    if error is not None:
        # Samples before the bad line may hold an earlier error: it wins, as in a stream.
        SampleBuilder(parser.request, source=source).add_frame(_frame(columns))
        raise error
    if not parser.rows:
        raise InputError(f"{source} {_NO_LINES}")
    signal = signal_from_frame(_frame(columns), parser.request, source=source)
    notes = parser.start_note
    return replace(signal, notes=(*notes, *signal.notes)) if notes else signal


def read_ros2_csv(data: bytes, request: SignalRequest, *, source: str) -> Signal:
    """The field ``request.signal`` of a whole ``ros2 topic echo --csv`` log; raises as
    :class:`Ros2CsvParser`, on no lines or a line that does not fit the type, and as
    :func:`~vibtool.series.whole.signal_from_frame`."""
    return _read_text(decode_log(data, source=source), request, source=source)


def ros2_csv_outcomes(
    raw: bytes, requests: Sequence[SignalRequest], name: str
) -> list[SignalOutcome]:
    """The fields ``requests`` ask for, each as read alone, the log decoded once."""
    said: list[warnings.WarningMessage] = []
    try:
        with recorded(said):
            text = decode_log(raw, source=name)
            signals = [_read_text(text, r, source=name) for r in requests]
    except VibtoolError as exc:
        if len(requests) == 1:
            return [SignalOutcome(error=exc, warnings=tuple(said))]
    else:
        if len(requests) == 1 or not said:
            return [SignalOutcome(signal=s, warnings=tuple(said)) for s in signals]
    return [attempt(partial(read_ros2_csv, raw, r, source=name)) for r in requests]


class Ros2CsvStream(LineInput):
    """``ros2 topic echo --csv`` from a byte stream, chunk by chunk (``--stream``), with the
    samples, notes and errors of :func:`read_ros2_csv`."""

    def __init__(self, raw: BinaryIO, request: SignalRequest, *, source: str = "<stdin>") -> None:
        no_interpolation(request)
        super().__init__(raw, source=source)
        self._parser = Ros2CsvParser(request, source=source)
        self._builder = SampleBuilder(self._parser.request, source=source)
        self.signal_name = self._parser.signal_name
        self.time_name = self._parser.time_name

    @property
    def notes(self) -> list[str]:
        """How the data were read, as the whole log's reading says it."""
        return [*self._parser.start_note, *self._builder.notes]

    def chunks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield ``(t, y)`` float64 arrays, one per block of complete lines."""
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
            raise InputError(f"{self.source} {_NO_LINES}")
        self._builder.check_length()


class Ros2CsvReader(BaseReader):
    """``ros2 topic echo --csv`` output ."""

    name = "ros2_csv"
    kind = "ros2 topic echo --csv output"
    variant_of = "csv"

    def wants(self, request: SignalRequest) -> bool:
        """True when the request names the message type (``ros2_csv``)."""
        return request.ros2_csv is not None

    def read_signal(self, source: Path | BinaryIO, request: SignalRequest) -> Signal:
        """Read the field ``request.signal``."""
        return read_ros2_csv(read_bytes(source), request, source=source_name(source))

    def read_signal_outcomes(
        self, source: Path | BinaryIO, requests: Sequence[SignalRequest]
    ) -> list[SignalOutcome]:
        """Several fields, the input read once."""
        return (
            ros2_csv_outcomes(read_bytes(source), requests, source_name(source)) if requests else []
        )

    def open_stream(
        self, source: Path | BinaryIO, request: SignalRequest, *, label: str
    ) -> AbstractContextManager[SignalStream]:
        """Chunks of the field as lines arrive."""
        return stream_from(Ros2CsvStream, source, request, label=label)
