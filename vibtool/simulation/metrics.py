"""What a run did: vibration above the human band, its onset and suppression, eta, work.

The high-pass is a zero-phase 4th-order Butterworth in numpy (scipy's import costs a second).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .names import SAMPLE_PERIOD
from .run import SimulationRun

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
