"""What ``simulate`` hands back: what each run did (vibration above the human band, its onset
and suppression, eta, work), each scenario with and without the controller, the check.

The high-pass is a zero-phase 4th-order Butterworth in numpy (scipy's import costs a second).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import number
from .names import SAMPLE_PERIOD
from .request import SimulationRequest
from .run import SimulationRun

if TYPE_CHECKING:
    from matplotlib.figure import Figure


#: Velocity content above this frequency is vibration, below it is the human's motion.
HUMAN_BAND_HZ = 1.0
#: A vibration whose running RMS over :data:`ENVELOPE_WINDOW` s exceeds this (m/s)
#: has started / not stopped.
VIBRATION_THRESHOLD = 0.01
ENVELOPE_WINDOW = 0.25


@dataclass(frozen=True)
class RunMetrics:
    """What a run did in SI units (m/s, s, J), None where a figure does not exist, docs/simulate.md."""

    vibration_rms: float
    vibration_rms_last_s: float
    vibration_p2p_last_s: float
    onset_s: float | None
    suppressed_s: float | None
    time_to_suppression_s: float | None
    min_eta: float
    time_eta_below_1_s: float
    peak_index: float
    tracking_rms: float
    human_work_j: float
    human_positive_work_j: float

    def to_dict(self) -> dict[str, float | None]:
        """The metrics as a plain mapping, in field order."""
        return dict(self.__dict__)


def _highpass_sections(cutoff: float, dt: float) -> list[tuple[float, ...]]:
    """Biquads ``(b0, b1, b2, a1, a2)`` of a 4th-order Butterworth high-pass (bilinear, prewarped)."""
    w0 = 2.0 * math.pi * cutoff * dt
    cos_w, sin_w = math.cos(w0), math.sin(w0)
    sections: list[tuple[float, ...]] = []
    for q in (1.0 / (2.0 * math.cos(math.pi / 8.0)), 1.0 / (2.0 * math.cos(3.0 * math.pi / 8.0))):
        alpha = sin_w / (2.0 * q)
        a0 = 1.0 + alpha
        b0 = (1.0 + cos_w) / 2.0 / a0
        sections.append((b0, -2.0 * b0, b0, -2.0 * cos_w / a0, (1.0 - alpha) / a0))
    return sections


def _biquads(x: list[float], sections: list[tuple[float, ...]]) -> list[float]:
    """Run ``x`` through the cascade (transposed direct form II), from rest."""
    for b0, b1, b2, a1, a2 in sections:
        z1 = z2 = 0.0
        out = []
        for xi in x:
            y = b0 * xi + z1
            z1 = b1 * xi - a1 * y + z2
            z2 = b2 * xi - a2 * y
            out.append(y)
        x = out
    return x


def high_pass(
    velocity: np.ndarray, sample_period: float, cutoff: float = HUMAN_BAND_HZ
) -> np.ndarray:
    """Velocity above ``cutoff`` Hz, zero phase as ``scipy.signal.sosfiltfilt`` (odd-reflected ends)."""
    v = np.asarray(velocity, dtype=np.float64)
    n = v.size
    # short, as sosfiltfilt for two sections: a long mirror image would add the
    # intended motion's curvature, flipped, to the band above the cutoff
    pad = min(n - 1, 27)
    if n < 2:
        return np.zeros_like(v)
    ext = np.concatenate((2.0 * v[0] - v[pad:0:-1], v, 2.0 * v[-1] - v[-2 : -pad - 2 : -1]))
    sections = _highpass_sections(cutoff, sample_period)
    forward = np.array(_biquads((ext - ext[0]).tolist(), sections))[::-1]
    backward = np.array(_biquads((forward - forward[0]).tolist(), sections))[::-1]
    return backward[pad : pad + n]


def vibration_times(hp: np.ndarray, sample_period: float) -> tuple[float | None, float | None]:
    """Onset and suppression (s) of a vibration in ``hp`` (its running RMS); None: never."""
    dt = sample_period
    width = max(1, int(round(ENVELOPE_WINDOW / dt)))
    power = np.concatenate(([0.0], np.cumsum(hp * hp)))
    lo = np.maximum(np.arange(1, hp.size + 1) - width, 0)
    envelope = np.sqrt((power[1:] - power[lo]) / (np.arange(1, hp.size + 1) - lo))
    above = envelope > VIBRATION_THRESHOLD
    if not above.any():
        return None, None
    onset = float(np.argmax(above)) * dt
    if above[-1]:
        return onset, None
    last = hp.size - 1 - int(np.argmax(above[::-1]))
    return onset, (last + 1) * dt


def run_metrics(run: SimulationRun) -> RunMetrics:
    """The :class:`RunMetrics` of a run at least one second long."""
    dt = SAMPLE_PERIOD
    v, vd, f, eta = run["velocity"], run["desired_velocity"], run["force"], run["eta"]
    hp = high_pass(v, dt)
    last = hp[-int(round(1.0 / dt)) :]
    onset, suppressed = vibration_times(hp, dt)
    power = f * v
    return RunMetrics(
        vibration_rms=float(np.sqrt(np.mean(hp * hp))),
        vibration_rms_last_s=float(np.sqrt(np.mean(last * last))),
        vibration_p2p_last_s=float(np.ptp(last)),
        onset_s=onset,
        suppressed_s=suppressed,
        time_to_suppression_s=None if onset is None or suppressed is None else suppressed - onset,
        min_eta=float(eta.min()),
        time_eta_below_1_s=float(np.count_nonzero(eta < 1.0)) * dt,
        peak_index=float(run["index"].max()),
        tracking_rms=float(np.sqrt(np.mean((v - vd) ** 2))),
        human_work_j=float(np.sum(power) * dt),
        human_positive_work_j=float(np.sum(np.maximum(power, 0.0)) * dt),
    )


@dataclass(frozen=True)
class Comparison:
    """A scenario with the controller (None: not run) and without, the same noise; and metrics."""

    scenario: str
    uncontrolled: SimulationRun
    controlled: SimulationRun | None
    reference: SimulationRun | None = None
    uncontrolled_metrics: RunMetrics = field(init=False)
    controlled_metrics: RunMetrics | None = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "uncontrolled_metrics", run_metrics(self.uncontrolled))
        metrics = None if self.controlled is None else run_metrics(self.controlled)
        object.__setattr__(self, "controlled_metrics", metrics)

    def to_dict(self) -> dict[str, Any]:
        """Both runs' metrics, JSON-ready."""
        with_ = None if self.controlled_metrics is None else self.controlled_metrics.to_dict()
        data = {
            "scenario": self.scenario,
            "without_controller": self.uncontrolled_metrics.to_dict(),
            "with_controller": with_,
        }
        if self.reference is not None:
            data["eta_held_at_0"] = run_metrics(self.reference).to_dict()
        return data

    def plot(self) -> Figure:
        """Draw both runs side by side, as ``simulate --plot`` does."""
        from .plot import plot_comparison

        return plot_comparison(self)


#: Limits of the check: stiff-hold amplitude ratio, free-move tracking change.
MAX_AMPLITUDE_RATIO = 0.2
MAX_TRACKING_CHANGE = 0.01


@dataclass(frozen=True)
class Criterion:
    """One test of the check: its value (None: nothing to measure) against its limit, and why."""

    name: str
    passed: bool
    value: float | None
    limit: float
    reason: str


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`check_tuning`: passed when every criterion passed."""

    criteria: tuple[Criterion, ...]

    @property
    def passed(self) -> bool:
        """True when every criterion passed."""
        return all(c.passed for c in self.criteria)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"passed": self.passed, "criteria": [dict(c.__dict__) for c in self.criteria]}


def check_tuning(stiff_hold: Comparison, free_move: Comparison) -> Verdict:
    """Pass when stiff-hold vibration is cut to 1/5 and free motion is untouched (docs/simulate.md)."""
    hold, free = stiff_hold.controlled_metrics, free_move.controlled_metrics
    assert hold is not None and free is not None  # simulate refuses the check without them
    before, after = stiff_hold.uncontrolled_metrics.vibration_rms_last_s, hold.vibration_rms_last_s
    if before <= VIBRATION_THRESHOLD:
        ratio, ok = None, True
        why = (
            f"no vibration to suppress: without the controller the last second's "
            f"RMS is {number(before, 3)} m/s (<= {VIBRATION_THRESHOLD} m/s)"
        )
    else:
        ratio = after / before
        ok = ratio <= MAX_AMPLITUDE_RATIO
        why = (
            f"vibration RMS in the last second {number(after, 3)} m/s with the controller vs "
            f"{number(before, 3)} m/s without: ratio {number(ratio, 3)} "
            f"{'<=' if ok else '>'} {MAX_AMPLITUDE_RATIO}"
        )
    suppression = Criterion("stiff-hold suppression", ok, ratio, MAX_AMPLITUDE_RATIO, why)
    ok = free.min_eta >= 1.0
    why = "eta never dropped below 1"
    if not ok:
        why = (
            f"eta dropped to {number(free.min_eta, 3)} (below 1 for "
            f"{free.time_eta_below_1_s:.3f} s, peak index {number(free.peak_index, 3)})"
        )
    eta = Criterion("free-move eta stays 1", ok, free.min_eta, 1.0, why)
    base = free_move.uncontrolled_metrics.tracking_rms
    change = abs(free.tracking_rms - base) / base if base > 0 else abs(free.tracking_rms)
    ok = change <= MAX_TRACKING_CHANGE
    why = (
        f"tracking RMS {number(free.tracking_rms, 4)} m/s with vs {number(base, 4)} m/s without: "
        f"change {change:.3%} {'<=' if ok else '>'} {MAX_TRACKING_CHANGE:.0%}"
    )
    tracking = Criterion("free-move tracking unchanged", ok, change, MAX_TRACKING_CHANGE, why)
    return Verdict((suppression, eta, tracking))


@dataclass(frozen=True)
class SimulationReport:
    """The comparisons a request produced (the requested scenario first) and the verdict.

    Attributes
    ----------
    request : SimulationRequest
        What was asked, its scenario filled in.
    comparisons : tuple of Comparison
        The requested scenario, then the check's other scenarios.
    verdict : Verdict or None
        The check's outcome; None without the check.
    deadlines : dict or None
        Of a run paced in real time over DDS: ``missed`` (samples whose eta came
        after the next sample was due), ``samples`` and ``worst_late_s``.
    """

    request: SimulationRequest
    comparisons: tuple[Comparison, ...]
    verdict: Verdict | None
    deadlines: dict[str, Any] | None = None

    @property
    def main(self) -> Comparison:
        """The comparison of the requested scenario."""
        return self.comparisons[0]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of every scenario and the verdict."""
        r = self.request
        data = {
            "plant": r.plant,
            "axis": r.axis if r.plant == "iad" else None,
            "strategy": r.strategy,
            "seed": r.seed,
            "time_step_s": SAMPLE_PERIOD,
            "config": r.config.to_dict(),
            "scenarios": [c.to_dict() for c in self.comparisons],
            "check": None if self.verdict is None else self.verdict.to_dict(),
        }
        if r.eta_delay:  # absent at 0, as the summaries were before the option
            data["eta_delay_steps"] = r.eta_delay
        if self.deadlines is not None:
            data["deadlines"] = self.deadlines
        return data

    def to_text(self) -> str:
        """Side-by-side tables and the verdict, for a terminal."""
        r = self.request
        axis = f" ({r.axis} axis)" if r.plant == "iad" else ""
        lines = [
            f"vibtool simulate: plant {r.plant}{axis}, strategy {r.strategy}, seed {r.seed}, "
            f"T_s = {number(SAMPLE_PERIOD * 1000)} ms"
            + (f", eta applied {r.eta_delay} T_s late" if r.eta_delay else "")
        ]
        if self.deadlines is not None:
            d = self.deadlines
            lines.append(
                f"real time over DDS: {d['missed']} of {d['samples']} eta late for the next "
                f"sample, worst by {number(d['worst_late_s'], 3)} s"
            )
        for comp in self.comparisons:
            lines += ["", *_comparison_lines(comp)]
        if self.verdict is not None:
            lines += ["", f"check: {'PASS' if self.verdict.passed else 'FAIL'}"]
            lines += [
                f"  [{'ok' if c.passed else 'FAIL'}] {c.name}: {c.reason}"
                for c in self.verdict.criteria
            ]
        return "\n".join(lines) + "\n"


#: Rows of the terminal table: field, label, unit, format.
_ROWS = (
    ("vibration_rms", f"vibration RMS (> {number(HUMAN_BAND_HZ)} Hz)", "m/s", ".4g"),
    ("vibration_rms_last_s", "  in the last second", "m/s", ".4g"),
    ("vibration_p2p_last_s", "  peak-to-peak, last second", "m/s", ".4g"),
    ("onset_s", "vibration onset", "s", ".3f"),
    ("time_to_suppression_s", "onset to suppression", "s", ".3f"),
    ("min_eta", "lowest eta", "-", ".4g"),
    ("time_eta_below_1_s", "time with eta < 1", "s", ".3f"),
    ("peak_index", "peak index", "-", ".4g"),
    ("tracking_rms", "tracking RMS (v - v_d)", "m/s", ".4g"),
    ("human_work_j", "work by the human (net)", "J", ".4g"),
    ("human_positive_work_j", "  positive part", "J", ".4g"),
)


def _comparison_lines(comp: Comparison) -> list[str]:
    n = len(comp.uncontrolled)
    head = f"scenario {comp.scenario}: {number((n - 1) * SAMPLE_PERIOD)} s, {n} steps"
    lines = [head, f"{'':34}{'unit':>5}  {'without controller':>19}  {'with controller':>16}"]

    def cell(metrics: RunMetrics | None, key: str, fmt: str) -> str:
        if metrics is None:
            return "(not run)"
        value = metrics.to_dict()[key]
        if value is not None:
            return format(value, fmt)
        # a figure of a vibration that never started is '-'; else why it is missing
        missing = {"onset_s": "never", "time_to_suppression_s": "not suppressed"}
        return missing.get(key, "-") if metrics.onset_s is not None else "-"

    for key, label, unit, fmt in _ROWS:
        a, b = cell(comp.uncontrolled_metrics, key, fmt), cell(comp.controlled_metrics, key, fmt)
        lines.append(f"{label:<34}{unit:>5}  {a:>19}  {b:>16}")
    return lines
