"""What ``simulate`` hands back: the comparisons and the verdict, as JSON or as a table."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .comparison import Comparison
from .metrics import HUMAN_BAND_HZ
from .names import SAMPLE_PERIOD
from .request import SimulationRequest
from .verdict import Verdict

__all__ = ["SimulationReport"]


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
    """

    request: SimulationRequest
    comparisons: tuple[Comparison, ...]
    verdict: Verdict | None

    @property
    def main(self) -> Comparison:
        """The comparison of the requested scenario."""
        return self.comparisons[0]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of every scenario and the verdict."""
        r = self.request
        return {
            "plant": r.plant,
            "axis": r.axis if r.plant == "iad" else None,
            "strategy": r.strategy,
            "seed": r.seed,
            "time_step_s": SAMPLE_PERIOD,
            "config": r.config.to_dict(),
            "scenarios": [c.to_dict() for c in self.comparisons],
            "check": None if self.verdict is None else self.verdict.to_dict(),
        }

    def to_text(self) -> str:
        """Side-by-side tables and the verdict, for a terminal."""
        r = self.request
        axis = f" ({r.axis} axis)" if r.plant == "iad" else ""
        lines = [
            f"vibtool simulate: plant {r.plant}{axis}, strategy {r.strategy}, seed {r.seed}, "
            f"T_s = {SAMPLE_PERIOD * 1000:g} ms"
        ]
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
    ("vibration_rms", f"vibration RMS (> {HUMAN_BAND_HZ:g} Hz)", "m/s", ".4g"),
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


def _cell(value: float | None, fmt: str, missing: str) -> str:
    return missing if value is None else format(value, fmt)


def _comparison_lines(comp: Comparison) -> list[str]:
    n = len(comp.uncontrolled)
    head = f"scenario {comp.scenario}: {(n - 1) * SAMPLE_PERIOD:g} s, {n} steps"
    lines = [head, f"{'':34}{'unit':>5}  {'without controller':>19}  {'with controller':>16}"]
    without = comp.uncontrolled_metrics.to_dict()
    with_ = comp.controlled_metrics.to_dict() if comp.controlled_metrics else None
    for key, label, unit, fmt in _ROWS:
        missing = "never" if key == "onset_s" else "-"
        if key == "time_to_suppression_s":
            missing = "not suppressed"
        a = _cell(without[key], fmt, missing if without["onset_s"] is not None else "-")
        b = (
            "(not run)"
            if with_ is None
            else _cell(with_[key], fmt, missing if with_["onset_s"] is not None else "-")
        )
        lines.append(f"{label:<34}{unit:>5}  {a:>19}  {b:>16}")
    return lines
