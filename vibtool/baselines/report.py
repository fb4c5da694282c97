"""What ``compare`` judges and reports: labelled cases, each observer's outcome, a table or JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..series.segments import Segment

__all__ = ["CompareReport"]


#: The simulated scenarios ``compare --scenario`` accepts.
COMPARE_SCENARIOS = ("free-move", "stiff-hold", "stiff-move")


@dataclass(frozen=True)
class LabelledCase:
    """Samples with segments of known behaviour (seconds from the first sample).

    ``signal`` is what the time-domain and spectral observers watch, ``force`` and
    ``velocity`` the port the passivity observer needs (None: not read);
    ``sample_period`` is None for the median step.
    """

    name: str
    time: np.ndarray
    signal: np.ndarray
    force: np.ndarray | None
    velocity: np.ndarray | None
    calm: tuple[Segment, ...]
    vibrating: tuple[Segment, ...]
    sample_period: float | None = None
    signal_name: str = "value"
    notes: tuple[str, ...] = ()
    signal_unit: str | None = None

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The calm segments, then the vibrating ones."""
        return (*self.calm, *self.vibrating)


@dataclass(frozen=True)
class Outcome:
    """How one observer did on one case (times in s; costs in ns and us per sample).

    ``detected``, ``delay_s`` and ``vibrating_on_fraction`` are None without a
    vibrating segment; ``false_alarm_fraction`` and ``false_alarms`` without a
    calm one. ``offline_ratio`` and ``stream_ratio`` divide by the time-domain
    observer's cost in the same run. ``details`` (passivity only):
    ``final_energy_j``, ``min_energy_j``, ``min_energy_time_s``,
    ``first_negative_s`` (s from the start, None if ``E`` never went below 0)
    and ``max_alpha_n_s_per_m``.
    """

    observer: str
    rule: str
    ran: bool = True
    reason: str | None = None
    detected: bool | None = None
    delay_s: float | None = None
    vibrating_on_fraction: float | None = None
    segment_delays_s: tuple[float | None, ...] = ()
    false_alarm_fraction: float | None = None
    false_alarms: int | None = None
    offline_ns: float | None = None
    stream_us: float | None = None
    offline_ratio: float | None = None
    stream_ratio: float | None = None
    details: dict[str, float | None] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        data = dict(self.__dict__)
        data["segment_delays_s"] = list(self.segment_delays_s)
        return data


@dataclass(frozen=True)
class CaseResult:
    """The three outcomes on one case (time, passivity, spectral) and the rate all three used."""

    case: LabelledCase
    outcomes: tuple[Outcome, ...]
    rate_hz: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        c = self.case
        return {
            "case": c.name,
            "samples": int(c.time.size),
            "rate_hz": self.rate_hz,
            "signal": c.signal_name,
            "unit": c.signal_unit,
            "calm": [[s.start, s.end] for s in c.calm],
            "vibrating": [[s.start, s.end] for s in c.vibrating],
            "notes": list(c.notes),
            "observers": [o.to_dict() for o in self.outcomes],
        }


def _fmt(value: float | None, spec: str, missing: str = "-") -> str:
    return missing if value is None else format(value, spec)


_HEADER = (
    f"{'observer':<10}{'alarm rule':<18}{'detects':<9}{'delay s':>9}"
    f"{'vib. on':>9}{'calm on':>9}{'alarms':>8}{'offline ns':>12}{'x time':>8}"
    f"{'stream us':>11}{'x time':>8}"
)


def _row(o: Outcome) -> str:
    if not o.ran:
        return f"{o.observer:<10}{o.rule:<18}not run: {o.reason}"
    detects = "-" if o.detected is None else ("yes" if o.detected else "no")
    return (
        f"{o.observer:<10}{o.rule:<18}{detects:<9}{_fmt(o.delay_s, '.3f'):>9}"
        f"{_percent(o.vibrating_on_fraction):>9}{_percent(o.false_alarm_fraction):>9}"
        f"{_fmt(o.false_alarms, 'd'):>8}{_fmt(o.offline_ns, '.0f'):>12}"
        f"{_fmt(o.offline_ratio, '.2f'):>8}{_fmt(o.stream_us, '.2f'):>11}"
        f"{_fmt(o.stream_ratio, '.2f'):>8}"
    )


def _percent(fraction: float | None) -> str:
    return "-" if fraction is None else f"{100.0 * fraction:.1f}%"


def _segments(label: str, segments: tuple[Segment, ...]) -> str:
    return f"{label} " + ", ".join(f"{s.start:.3f}-{s.end:.3f} s" for s in segments)


@dataclass(frozen=True)
class CompareReport:
    """All cases of a ``compare`` run.

    Attributes
    ----------
    cases : tuple of CaseResult
    """

    cases: tuple[CaseResult, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"cases": [c.to_dict() for c in self.cases]}

    def problems(self) -> list[str]:
        """Where the time-domain observer false-alarms on calm or misses a vibrating segment."""
        said = []
        for res in self.cases:
            o = next(o for o in res.outcomes if o.observer == "time")
            if o.false_alarms:
                said.append(f"{res.case.name}: {o.false_alarms} false alarms on calm segments")
            if o.detected is False:
                said.append(f"{res.case.name}: a vibrating segment not detected")
        return said

    def to_text(self) -> str:
        """A table per case, for a terminal."""
        lines: list[str] = []
        for res in self.cases:
            c = res.case
            labels = [
                _segments(n, s) for n, s in (("calm", c.calm), ("vibrating", c.vibrating)) if s
            ]
            lines += [
                f"case {c.name}: {c.time.size} samples at {res.rate_hz:.6g} Hz, signal "
                f"{c.signal_name}{f' ({c.signal_unit})' if c.signal_unit else ''}; "
                f"{'; '.join(labels)}",
                _HEADER,
            ]
            lines += [_row(o) for o in res.outcomes]
            po = next(o for o in res.outcomes if o.observer == "passivity")
            if po.ran:
                d = po.details
                lines.append(
                    f"passivity at the port: final energy {d['final_energy_j']:.4g} J, "
                    f"lowest {d['min_energy_j']:.4g} J at t = {d['min_energy_time_s']:.3f}"
                    f" s (into the robot positive)"
                )
            lines += [f"note: {n}" for n in c.notes]
            lines.append("")
        return "\n".join(lines)
