"""One field of a message log's messages, and the checked signal made of it."""

from __future__ import annotations

import dataclasses
import warnings
from array import array
from collections.abc import Iterable
from contextlib import nullcontext
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import DataError, InputError, VibtoolWarning, arg
from ...series.request import Signal, SignalRequest
from ...series.units import unit_of_field
from ...series.whole import signal_from_frame, signal_from_numbers
from ..outcome import recorded, reissue
from ..tabular.dialects import LOG_NAMING

__all__ = ["SharedTimes"]


class Samples:
    """One field of consecutive messages: log time, header stamp and value."""

    def __init__(self) -> None:
        self.log_ns = array("q")
        self.header_ns = array("q")
        self.values = array("d")

    @classmethod
    def of_arrays(
        cls, log_ns: np.ndarray, header_ns: np.ndarray | None, values: np.ndarray
    ) -> Samples:
        """Samples holding these arrays as they are (no copy; several fields may share the times)."""
        out = cls()
        header = np.zeros_like(log_ns) if header_ns is None else header_ns
        out._fixed = (log_ns, header, values)
        return out

    _fixed: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def _unfix(self) -> None:
        if self._fixed is not None:
            log_ns, header_ns, values = self._fixed
            self._fixed = None
            self.extend(log_ns, header_ns, values)

    def __len__(self) -> int:
        return len(self._fixed[2]) if self._fixed is not None else len(self.values)

    def add(self, log_ns: int, value: float, header_ns: int = 0) -> None:
        """Append one message's log time, field value and (0 if none) header stamp."""
        self._unfix()
        self.log_ns.append(log_ns)
        self.values.append(value)
        self.header_ns.append(header_ns)

    def extend(self, log_ns: np.ndarray, header_ns: np.ndarray | None, values: np.ndarray) -> None:
        """Append many messages at once (``header_ns`` None: no header, stored as 0)."""
        self._unfix()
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
        if self._fixed is not None:
            return self._fixed
        return (
            np.frombuffer(self.log_ns, dtype=np.int64),
            np.frombuffer(self.header_ns, dtype=np.int64),
            np.frombuffer(self.values, dtype=np.float64),
        )


@dataclass(frozen=True)
class TopicSamples:
    """What reading one field of one topic gave."""

    samples: Samples
    msgtype: str
    has_stamp: bool
    declared: int | None
    notes: tuple[str, ...] = ()


def header_stamp_ns(message: Any) -> int | None:
    """``header.stamp`` of a decoded message in ns."""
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


def _time_source(
    request: SignalRequest, header_ns: np.ndarray | None, topic: str, msgtype: str
) -> tuple[str, str]:
    """``("header" | "log", why)`` for the time source ``request`` asks for."""
    if request.time_source == "log":
        # Part of a note, which compare prints as is (unspelled): so the flag, literally.
        return "log", "the log time of each message (--time-source log)"
    if header_ns is None:
        if request.time_source == "header":
            raise InputError(
                f"topic {topic} ({msgtype}) has no header.stamp, so "
                f"{arg('time_source', 'header')} cannot be used; pass "
                f"{arg('time_source', 'log')} (or auto) to use the log time"
            )
        return "log", f"the log time of each message ({msgtype} has no header)"
    if request.time_source == "auto" and not header_ns.any():
        return "log", "the log time of each message (every header.stamp is zero)"
    return "header", "header.stamp of each message"


def _checked_signal(
    seconds: np.ndarray, values: np.ndarray, request: SignalRequest, source: str, name: str
) -> Signal:
    """The samples through the checks every reader shares; without pandas when all are finite."""
    if np.isfinite(values).all():
        return signal_from_numbers(seconds, values, request, source=source, name=name)
    import pandas as pd

    derived = dataclasses.replace(request, signal=name, time="time", time_unit="s", rate=None)
    frame = pd.DataFrame({"time": seconds, name: values})
    return signal_from_frame(frame, derived, source=source, naming=LOG_NAMING)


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
    shared: SharedTimes | None = None,
) -> Signal:
    """The checked :class:`~vibtool.series.request.Signal` of collected samples."""
    log_ns, header_ns, values = samples.arrays()
    which, why = _time_source(request, header_ns if has_stamp else None, topic, msgtype)
    t_ns = header_ns if which == "header" else log_ns
    if not len(t_ns):
        raise DataError(f"{source}: topic {topic} has no messages")
    key = _Key(t_ns, log_ns, which, dataclasses.replace(request, signal=None))
    done = shared.find(key) if shared is not None else None
    if done is not None and np.isfinite(values).all():
        signal, t_ns, log_ns, burst_note = done.like(values, name)
        reissue(done.said)
    else:
        signal, t_ns, log_ns, burst_note = _checked(
            t_ns, log_ns, values, request, source, name, topic, which, key, shared
        )
    time_note = (
        # the zero itself is said once, as start_utc (vibtool.series.clock)
        f"times are {why}, in seconds since the first sample "
        f"(row numbers count messages of {topic})"
    )
    time_name = f"{topic}.header.stamp" if which == "header" else "log_time"
    # where the first kept sample lies on the log's own clock, what viewers line up by
    first_ns = int(log_ns[0]) + round(float(signal.time[0]) * 1e9)
    return dataclasses.replace(
        signal,
        time_name=time_name,
        notes=(*notes, time_note, *burst_note, *signal.notes),
        unit=unit_of_field(msgtype, name.split(".", 1)[1]) if "." in name else None,
        start_utc_ns=first_ns,
        origin_ns=int(t_ns[0]),
        log_clock=_log_clock(t_ns, log_ns) if which == "header" else None,
    )


def _log_clock(t_ns: np.ndarray, log_ns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each message's time (s from the first stamp, increasing) and its log time (ns):
    where outputs stamp the samples of header-timed messages (the first message of
    a stamp that repeats)."""
    seconds = (t_ns - t_ns[0]) / 1e9
    order = np.argsort(seconds, kind="stable")
    times, first = np.unique(seconds[order], return_index=True)
    return times, np.asarray(log_ns, dtype=np.int64)[order][first]


def _checked(
    t_ns: np.ndarray,
    log_ns: np.ndarray,
    values: np.ndarray,
    request: SignalRequest,
    source: str,
    name: str,
    topic: str,
    which: str,
    key: _Key,
    shared: SharedTimes | None,
) -> tuple[Signal, np.ndarray, np.ndarray, tuple[str, ...]]:
    """The checked signal (and the times kept) of one field, its checks kept in ``shared``."""
    kept, burst_note = _last_of_bursts(t_ns, topic) if which == "log" else (None, ())
    if kept is not None:
        t_ns, log_ns, values = t_ns[kept], log_ns[kept], values[kept]
    seconds = (t_ns - t_ns[0]) / 1e9
    finite = shared is not None and bool(np.isfinite(values).all())
    said: list[warnings.WarningMessage] = []
    try:
        with recorded(said) if finite else nullcontext():
            signal = _checked_signal(seconds, values, request, source, name)
    except DataError as exc:
        if which != "header":
            raise
        # Publishers that stamp badly are common; the log time is the usual way out.
        raise DataError(
            f"{exc.unspelled} (times are header.stamp; {arg('time_source', 'log')} uses when each "
            f"message was logged instead)"
        ) from exc
    finally:
        reissue(said)
    # Shared only when the checks cannot have depended on the values: all finite
    # (so no NaN policy applied), none dropped (so no dedupe), none resampled.
    if finite and signal.time.size == seconds.size and not request.resample:
        assert shared is not None
        shared.keep(key, _Checked(signal, t_ns, log_ns, burst_note, kept, tuple(said)))
    return signal, t_ns, log_ns, burst_note


@dataclass(frozen=True)
class _Key:
    """What a field's time checks depend on: its times (the arrays themselves), their source, the options."""

    t_ns: np.ndarray
    log_ns: np.ndarray
    which: str
    request: SignalRequest

    def same(self, other: _Key) -> bool:
        return (
            self.t_ns is other.t_ns
            and self.log_ns is other.log_ns
            and self.which == other.which
            and self.request == other.request
        )


@dataclass(frozen=True)
class _Checked:
    """One field's checked signal, which the other fields of its times can be made like."""

    signal: Signal
    t_ns: np.ndarray
    log_ns: np.ndarray
    burst_note: tuple[str, ...]
    kept: np.ndarray | None  # the messages kept of bursts, None: all
    said: tuple[warnings.WarningMessage, ...]

    def like(
        self, values: np.ndarray, name: str
    ) -> tuple[Signal, np.ndarray, np.ndarray, tuple[str, ...]]:
        """The signal of finite ``values`` on the same times, as the checks would make it."""
        if self.kept is not None:
            values = values[self.kept]
        # as SampleBuilder makes the values: float64, -0.0 made 0.0, a new contiguous array
        value = np.asarray(values, dtype=np.float64) + 0.0
        signal = dataclasses.replace(self.signal, value=value, name=name)
        return signal, self.t_ns, self.log_ns, self.burst_note


class SharedTimes:
    """The time checks of the signals read in one go, made once for fields that share their times."""

    def __init__(self) -> None:
        self._done: list[tuple[_Key, _Checked]] = []

    def find(self, key: _Key) -> _Checked | None:
        """The checks made on these very times, source and options, if any were kept."""
        for known, done in self._done:
            if known.same(key):
                return done
        return None

    def keep(self, key: _Key, done: _Checked) -> None:
        """Keep the checks of ``key`` for the next field on the same times."""
        self._done.append((key, done))


def _last_of_bursts(t_ns: np.ndarray, topic: str) -> tuple[np.ndarray | None, tuple[str, ...]]:
    """Keep the last message of each burst that shares one log time."""
    last = np.ones(t_ns.size, dtype=bool)
    last[:-1] = t_ns[1:] != t_ns[:-1]
    dropped = int(t_ns.size - np.count_nonzero(last))
    if not dropped:
        return None, ()
    bursts = int(np.count_nonzero(~last[:-1] & last[1:])) if t_ns.size > 1 else 0
    note = (
        f"{dropped} messages of {topic} share their log time with the next one (batched "
        f"delivery, {bursts} burst{'s' if bursts != 1 else ''}); the last of each burst is kept (use "
        f"{arg('time_source', 'header')} for the publisher's stamps)"
    )
    return last, (note,)


def warn_partial(read: int, declared: int, topic: str, source: str) -> None:
    """Warn when fewer (or more) messages were read than the log declares."""
    if read != declared:
        warnings.warn(
            f"{source}: the log declares {declared} messages on {topic} but {read} were read; "
            f"the file may be truncated or its index out of date",
            VibtoolWarning,
            stacklevel=3,
        )
