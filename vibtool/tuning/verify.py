"""The fitted observer, rate limiter included, checked on each segment: alarms and delays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..observer.config import ObserverConfig
from ..observer.offline import observe
from .samples import SegmentSamples

__all__ = ["Verification", "verify"]


@dataclass(frozen=True)
class Verification:
    """The tuned observer, rate limiter included, run on each segment from its start.

    Attributes
    ----------
    calm_peak_index : float
        Largest index on the calm segments.
    calm_alarm_s : float
        Seconds of calm segments with ``eta < 1`` (false alarms).
    delays_s : tuple of (float or None)
        Per vibrating segment, seconds from its start until ``eta < 1``; None: never.
    vibrating_peak_index : float
        Largest index on the vibrating segments.
    full_suppression_s : tuple of (float or None)
        Per vibrating segment, seconds from its start until the index reaches V_max.
    calm_index, vibrating_index : ndarray
        The raw index (eq. 6, with the tuned scale and deadband) after the first
        wide window of each segment: the distributions V_min and V_max are set against.
    """

    calm_peak_index: float
    calm_alarm_s: float
    delays_s: tuple[float | None, ...]
    vibrating_peak_index: float
    full_suppression_s: tuple[float | None, ...]
    calm_index: np.ndarray
    vibrating_index: np.ndarray


def _first_time(t: np.ndarray, hit: np.ndarray) -> float | None:
    k = np.flatnonzero(hit)
    return float(t[k[0]] - t[0]) if k.size else None


def verify(config: ObserverConfig, samples: SegmentSamples) -> Verification:
    """Run ``config`` on each segment on its own and measure alarms and delays.

    Parameters
    ----------
    config : ObserverConfig
        The fitted parameters.
    samples : SegmentSamples
        The segments, at least one of each kind.

    Returns
    -------
    Verification
    """
    ts = samples.sample_period
    skip = int(round(config.wide_window / ts))
    calm_peak, alarm, calm_raw = 0.0, 0.0, []
    for _, t, y in samples.calm:
        r = observe(t, y, config, sample_period=ts)
        calm_peak = max(calm_peak, float(r.index.max()))
        alarm += float(np.count_nonzero(r.eta < 1.0)) * ts
        calm_raw.append(r.index_raw[skip:])
    delays, full, vib_peak, vib_raw = [], [], 0.0, []
    for _, t, y in samples.vibrating:
        r = observe(t, y, config, sample_period=ts)
        vib_peak = max(vib_peak, float(r.index.max()))
        delays.append(_first_time(t, r.eta < 1.0))
        full.append(_first_time(t, r.index >= config.v_max))
        vib_raw.append(r.index_raw[skip:])
    return Verification(
        calm_peak,
        alarm,
        tuple(delays),
        vib_peak,
        tuple(full),
        np.concatenate(calm_raw),
        np.concatenate(vib_raw),
    )
