"""What a user asks of a log (:class:`SignalRequest`) and what reading it gives (:class:`Signal`);
light to import, as the command line builds its options from the choices here."""

from __future__ import annotations

import math
import shlex
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

from ..errors import InputError, arg, quote

if TYPE_CHECKING:
    import numpy as np

#: Units of a time column: ``auto`` guesses (see :func:`~vibtool.series.clock.read_time_column`).
TIME_UNITS = ("auto", "s", "ms", "us", "ns", "datetime")
#: What to do with missing or non-numeric values.
NAN_POLICIES = ("error", "drop", "interpolate")
#: Where message logs take a sample's time: ``header`` (``header.stamp``), ``log``
#: (when the recorder logged it), or ``auto`` (the header where there is one).
TIME_SOURCES = ("auto", "header", "log")


@dataclass(frozen=True)
class SignalRequest:
    """What the user asked for, usually built from command-line flags.

    Attributes
    ----------
    signal : str or None
        Signal column name, or its 1-based position as a string such as ``"3"``;
        None picks the only numeric column that is not the time.
    time : str or None
        Time column name or 1-based position; None finds it by name (see
        :class:`~vibtool.series.columns.ColumnNaming`) unless ``rate`` is given.
    time_unit : str
        One of :data:`TIME_UNITS`.
    rate : float or None
        Sample rate in Hz for logs without a time column: ``t = k / rate``.
    nan : str
        What to do with missing or non-numeric values: ``error``, ``drop`` or
        ``interpolate`` (signal values only; bad times can only be dropped).
    resample : bool
        Put the samples on a uniform grid by linear interpolation.
    dedupe : bool
        Drop a sample whose time and value repeat the previous one (a message
        logged twice).
    time_source : str
        For message logs (bags, MCAP): one of :data:`TIME_SOURCES`.
    ros_distro : str or None
        For message logs without type definitions: the ROS distribution to assume.
    ros2_csv : str or None
        A ROS 2 message type (``geometry_msgs/msg/WrenchStamped``): the input is
        ``ros2 topic echo --csv`` output of that type.

    Raises
    ------
    InputError
        On an unknown unit or NaN policy, a non-positive rate, or both
        ``time`` and ``rate``.
    """

    signal: str | None = None
    time: str | None = None
    time_unit: str = "auto"
    rate: float | None = None
    nan: str = "error"
    resample: bool = False
    dedupe: bool = False
    time_source: str = "auto"
    ros_distro: str | None = None
    ros2_csv: str | None = None

    def __post_init__(self) -> None:
        for value, choices, what in (
            (self.time_source, TIME_SOURCES, "time source"),
            (self.time_unit, TIME_UNITS, "time unit"),
            (self.nan, NAN_POLICIES, "NaN policy"),
        ):
            if value not in choices:
                raise InputError(f"unknown {what} {quote(value)}; use one of {', '.join(choices)}")
        if self.rate is not None and not (math.isfinite(self.rate) and self.rate > 0):
            raise InputError(f"{arg('rate')} must be a positive number of Hz, got {self.rate!r}")
        if self.rate is not None and self.time is not None:
            raise InputError(
                f"pass either {arg('time')} (use a time column) or {arg('rate')} (the log has "
                f"no time column and was sampled at a fixed rate), not both"
            )

    def command(self, source: str) -> str:
        """The log at ``source`` and how it was read, as the arguments of a command a message
        suggests: the path quoted for a shell, then each option not at its default
        (``signal`` left out) as a parameter reference (:func:`~vibtool.errors.arg`)."""
        words = [shlex.quote(source)]
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name != "signal" and value != f.default:
                words.append(arg(f.name, True if value is True else shlex.quote(str(value))))
        return " ".join(words)


@dataclass(frozen=True)
class Signal:
    """One signal, ready for the observer.

    Attributes
    ----------
    time : ndarray
        float64 seconds, strictly increasing.
    value : ndarray
        float64 signal values.
    name : str
        Signal column name.
    time_name : str or None
        Time column used; None when times were made from ``rate``.
    source : str
        File name, or ``"<stdin>"``.
    notes : tuple of str
        How the data were interpreted or changed, for the user to read.
    unit : str or None
        Unit of ``value`` where the log says it (a ROS message type, ``Fx (N)``).
    start_utc_ns : int or None
        Absolute time of the first sample (ns since the Unix epoch), where known.
    origin_ns : int or None
        For message logs: the instant ``time = 0`` stands for (ns since the epoch),
        to put signals of two topics on one time base.
    log_clock : tuple of ndarray, or None
        For message logs timed by ``header.stamp``: each message's time (s) and
        log time (int64 ns), so outputs stamp a sample when it was logged.
    warnings : tuple of str
        What reading it warned of, for the caller to say once.
    """

    time: np.ndarray
    value: np.ndarray
    name: str
    time_name: str | None
    source: str
    notes: tuple[str, ...] = ()
    unit: str | None = None
    start_utc_ns: int | None = None
    origin_ns: int | None = None
    log_clock: tuple[np.ndarray, np.ndarray] | None = None
    warnings: tuple[str, ...] = ()
