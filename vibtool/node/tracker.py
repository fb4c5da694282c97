"""One signal of the node: samples in as messages arrive, one output per message, bad data counted.

No ROS in it. It runs :class:`~vibtool.observer.streaming.StreamingObserver` as ``analyze
--stream`` does, so the numbers are analyze's; the rules for bad data are in docs/robot.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.pipeline import DEFAULT_WARMUP
from ..errors import InputError, arg
from ..observer.config import ObserverConfig
from ..observer.offline import control_ratio
from ..observer.streaming import StreamingObserver
from ..observer.windows import sample_period as median_period
from ..series.sampling import GAP_FACTOR

__all__ = ["SKIP_REASONS", "Output", "SignalTracker", "Tally"]

#: Why a sample is skipped, as :attr:`Tally.skipped` counts them.
SKIP_REASONS = ("not_finite", "missing", "time_not_increasing")


@dataclass(frozen=True)
class Output:
    """What one input message gives: the values the node publishes for it.

    Attributes
    ----------
    stamp_ns : int
        The input's time (ns): its ``header.stamp`` or when it was received.
    value : float
        The signal's value (NaN where the field was missing).
    index_raw, index, eta : float
        The observer's outputs; for a skipped sample, the previous ones.
    kept : bool
        False for a skipped sample.
    """

    stamp_ns: int
    value: float
    index_raw: float
    index: float
    eta: float
    kept: bool = True


#: The output before any sample: no index, η 1.
_NOTHING = Output(0, math.nan, 0.0, 0.0, 1.0)


@dataclass
class Tally:
    """Inputs seen, skipped samples by reason (:data:`SKIP_REASONS`), gaps: since the start."""

    messages: int = 0
    skipped: dict[str, int] = field(default_factory=lambda: dict.fromkeys(SKIP_REASONS, 0))
    gaps: int = 0

    @property
    def bad(self) -> int:
        """Skipped samples and gaps together."""
        return sum(self.skipped.values()) + self.gaps


class SignalTracker:
    """The observer of one signal, fed one message at a time.

    Parameters
    ----------
    config : ObserverConfig
        The observer's parameters at the start.
    rate : float, optional
        The input's rate (Hz): ``T_s = 1 / rate`` from the first sample. Without it the first
        ``warmup`` samples are held back to measure ``T_s``.
    warmup : int
        Samples held back without a rate.
    """

    def __init__(
        self, config: ObserverConfig, rate: float | None = None, warmup: int = DEFAULT_WARMUP
    ) -> None:
        self.config = config
        self.warmup = warmup
        self.observer: StreamingObserver | None = None
        self.sample_period: float | None = None
        self.tally = Tally()
        self._origin_ns: int | None = None  # the first kept sample's time: t = 0
        self._last_ns: int | None = None  # the last kept sample's time
        self._last_t: float | None = None  # the same, in s from the origin
        self._last = _NOTHING
        # held back until T_s is known: (time in s, or None for a skipped sample; output)
        self._held: list[tuple[float | None, Output]] = []
        if rate is not None:
            if not rate > 0:
                raise InputError(f"{arg('rate')} must be > 0 Hz, was {rate!r}")
            self._start(1.0 / rate)

    @property
    def first_stamp_ns(self) -> int | None:
        """The first kept sample's time (ns), from which the observer's times count."""
        return self._origin_ns

    def set_ratio(self, **fields: float) -> ObserverConfig:
        """Change ``v_min``, ``v_max`` or ``eta_min`` from the next sample on.

        Returns
        -------
        ObserverConfig
            The new config (validated: ``ConfigError`` leaves the old one in force).
        """
        self.config = self.config.replace(**fields)
        return self.config

    def push(self, stamp_ns: int, value: float | None) -> list[Output]:
        """One input message: its time (ns) and value (None: the field was missing).

        Returns
        -------
        list of Output
            Its output, or none while ``T_s`` is being measured, or the held-back outputs
            and its own once it is; always in input order.
        """
        self.tally.messages += 1
        y = math.nan if value is None else float(value)
        reason = self._reason(stamp_ns, value)
        if reason is not None:
            self.tally.skipped[reason] += 1
            if self.observer is None:
                self._held.append((None, Output(stamp_ns, y, 0.0, 0.0, 1.0, kept=False)))
                return []
            self._last = self._repeat(stamp_ns, y)
            return [self._last]
        if self._origin_ns is None:
            self._origin_ns = stamp_ns
        t = (stamp_ns - self._origin_ns) / 10**9  # exact integers, one rounding (as ros2 CSV)
        self._last_ns = stamp_ns
        if self.observer is None:
            self._held.append((t, Output(stamp_ns, y, 0.0, 0.0, 1.0)))
            kept = [t for t, _ in self._held if t is not None]
            if len(kept) < self.warmup:
                return []
            self._start(median_period(np.array(kept)))
            return self._release()
        self._count_gap(t)
        raw, index, _ = self.observer.update(t, y)
        self._last = Output(stamp_ns, y, raw, index, self._eta(index))
        return [self._last]

    def _reason(self, stamp_ns: int, value: float | None) -> str | None:  # why it is skipped
        if value is None:
            return "missing"
        if not math.isfinite(value):
            return "not_finite"
        if self._last_ns is not None and not stamp_ns > self._last_ns:
            return "time_not_increasing"
        return None

    def _eta(self, index: float) -> float:
        c = self.config
        return float(control_ratio(index, c.v_min, c.v_max, c.eta_min))

    def _count_gap(self, t: float) -> None:
        assert self.sample_period is not None
        if self._last_t is not None and t - self._last_t > GAP_FACTOR * self.sample_period:
            self.tally.gaps += 1
        self._last_t = t

    def _repeat(self, stamp_ns: int, value: float) -> Output:
        last = self._last
        return Output(stamp_ns, value, last.index_raw, last.index, last.eta, kept=False)

    def _start(self, ts: float) -> None:
        self.sample_period = ts
        self.observer = StreamingObserver(self.config, ts)

    def _release(self) -> list[Output]:
        """The held-back samples through the observer in one chunk; the skipped ones repeat."""
        assert self.observer is not None
        held, self._held = self._held, []
        t = np.array([ti for ti, _ in held if ti is not None])
        y = np.array([out.value for ti, out in held if ti is not None])
        chunk = self.observer.process(t, y)
        for ti in t:
            self._count_gap(float(ti))
        done = iter(zip(chunk.index_raw, chunk.index))
        outs = []
        for ti, out in held:
            if ti is None:
                self._last = self._repeat(out.stamp_ns, out.value)
            else:
                raw, index = (float(v) for v in next(done))
                self._last = Output(out.stamp_ns, out.value, raw, index, self._eta(index))
            outs.append(self._last)
        return outs
