"""The check of a tuning: stiff-hold vibration cut to 1/5, free motion left alone.

Each criterion records its value against its limit and says why it passed or
failed, so that ``simulate --check`` can explain a failure in one line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import ConfigError, arg
from .comparison import Comparison
from .metrics import VIBRATION_THRESHOLD, RunMetrics

__all__ = [
    "MAX_AMPLITUDE_RATIO",
    "MAX_TRACKING_CHANGE",
    "Criterion",
    "Verdict",
    "check_tuning",
]

#: Limits of the check: stiff-hold amplitude ratio, free-move tracking change.
MAX_AMPLITUDE_RATIO = 0.2
MAX_TRACKING_CHANGE = 0.01


@dataclass(frozen=True)
class Criterion:
    """One test of the check: its value against its limit, and why it passed or failed.

    Attributes
    ----------
    name : str
        What is tested.
    passed : bool
        Whether it passed.
    value : float or None
        The figure tested (None when there was nothing to measure).
    limit : float
        Its limit.
    reason : str
        One sentence with the figures.
    """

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


def _with_controller(comp: Comparison) -> RunMetrics:
    if comp.controlled_metrics is None:
        raise ConfigError(
            "the check compares runs with and without the controller; "
            f"it cannot run with the controller off ({arg('control')})"
        )
    return comp.controlled_metrics


def _suppression(stiff: Comparison) -> Criterion:
    before = stiff.uncontrolled_metrics.vibration_rms_last_s
    after = _with_controller(stiff).vibration_rms_last_s
    name = "stiff-hold suppression"
    if before <= VIBRATION_THRESHOLD:
        return Criterion(
            name,
            True,
            None,
            MAX_AMPLITUDE_RATIO,
            f"no vibration to suppress: without the controller the last second's "
            f"RMS is {before:.3g} m/s (<= {VIBRATION_THRESHOLD} m/s)",
        )
    ratio = after / before
    ok = ratio <= MAX_AMPLITUDE_RATIO
    return Criterion(
        name,
        ok,
        ratio,
        MAX_AMPLITUDE_RATIO,
        f"vibration RMS in the last second {after:.3g} m/s with the controller vs "
        f"{before:.3g} m/s without: ratio {ratio:.3g} "
        f"{'<=' if ok else '>'} {MAX_AMPLITUDE_RATIO}",
    )


def _free_motion(free: Comparison) -> tuple[Criterion, Criterion]:
    m = _with_controller(free)
    eta_ok = m.min_eta >= 1.0
    eta = Criterion(
        "free-move eta stays 1",
        eta_ok,
        m.min_eta,
        1.0,
        "eta never dropped below 1"
        if eta_ok
        else f"eta dropped to {m.min_eta:.3g} (below 1 for {m.time_eta_below_1_s:.3f} s, "
        f"peak index {m.peak_index:.3g})",
    )
    base = free.uncontrolled_metrics.tracking_rms
    change = abs(m.tracking_rms - base) / base if base > 0 else abs(m.tracking_rms)
    ok = change <= MAX_TRACKING_CHANGE
    tracking = Criterion(
        "free-move tracking unchanged",
        ok,
        change,
        MAX_TRACKING_CHANGE,
        f"tracking RMS {m.tracking_rms:.4g} m/s with vs {base:.4g} m/s without: "
        f"change {change:.3%} {'<=' if ok else '>'} {MAX_TRACKING_CHANGE:.0%}",
    )
    return eta, tracking


def check_tuning(stiff_hold: Comparison, free_move: Comparison) -> Verdict:
    """The tuning passes when stiff-hold vibration is cut to 1/5 and free motion is untouched.

    Stiff-hold: the vibration RMS of the last second with the controller is at
    most :data:`MAX_AMPLITUDE_RATIO` times the one without (the suppression the
    paper reports, measured once the index has had time to act). Free-move:
    ``eta`` never below 1 and tracking RMS changed by at most 1 %.

    Parameters
    ----------
    stiff_hold, free_move : Comparison
        The two scenarios, each with and without the controller.

    Returns
    -------
    Verdict
        Three criteria: suppression, eta in free motion, tracking.

    Raises
    ------
    ConfigError
        If a comparison has no run with the controller.
    """
    return Verdict((_suppression(stiff_hold), *_free_motion(free_move)))
