"""Judging an observer's alarm against a case's labels: detection, delay, false alarms.

Each observer has its own alarm rule (:func:`alarm_rules`); given the alarm at
every sample, :func:`judge` says how it did on the vibrating segments (detects
if the alarm is on at any sample of one; the delay from the segment's start to
the first such sample; the share of vibrating time with the alarm on) and on
the calm ones (every sample with the alarm on is a false alarm: their share of
the calm time and how often the alarm came on).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..series.segments import Segment
from .cases import LabelledCase

if TYPE_CHECKING:
    from .passivity import PassivityResult
    from .spectral import SpectralConfig

__all__ = ["OBSERVER_NAMES", "alarm_rules", "judge", "passivity_details", "segment_masks"]

#: The observers ``compare`` runs, in report order.
OBSERVER_NAMES = ("time", "passivity", "spectral")


def alarm_rules(spectral: SpectralConfig) -> dict[str, str]:
    """Each observer's alarm rule as the report states it.

    Parameters
    ----------
    spectral : SpectralConfig
        Gives the spectral observer's threshold.

    Returns
    -------
    dict
        Observer name (:data:`OBSERVER_NAMES`) to its rule.
    """
    return {
        "time": "eta < 1",
        "passivity": "E < 0",
        "spectral": f"index > {spectral.threshold:.4g}",
    }


def segment_masks(rel: np.ndarray, segments: Sequence[Segment]) -> list[np.ndarray]:
    """Which samples lie in each segment (both ends included).

    Parameters
    ----------
    rel : ndarray
        Sample times in seconds from the first sample.
    segments : sequence of Segment

    Returns
    -------
    list of ndarray of bool
        One mask per segment, in order.
    """
    return [(rel >= s.start) & (rel <= s.end) for s in segments]


def _share(part: np.ndarray, whole: np.ndarray) -> float:
    """The share of ``whole``'s true samples that ``part`` holds (0 for an empty ``whole``)."""
    return int(np.count_nonzero(part)) / max(int(np.count_nonzero(whole)), 1)


def judge(rel: np.ndarray, alarm: np.ndarray, case: LabelledCase) -> dict[str, Any]:
    """Detection and delay on vibrating segments; false-alarm share and count on calm ones.

    Parameters
    ----------
    rel : ndarray
        Sample times in seconds from the first sample.
    alarm : ndarray of bool
        The observer's alarm at each sample.
    case : LabelledCase
        Gives the calm and vibrating segments.

    Returns
    -------
    dict
        Fields of :class:`vibtool.baselines.report.Outcome`: always
        ``segment_delays_s`` (per vibrating segment, None where the alarm never
        came on); with vibrating segments ``detected``, ``delay_s`` (of the
        first segment) and ``vibrating_on_fraction``; with calm segments
        ``false_alarm_fraction`` and ``false_alarms`` (times the alarm came on,
        or was on at the start of a calm stretch).
    """
    delays: list[float | None] = []
    for seg, mask in zip(case.vibrating, segment_masks(rel, case.vibrating), strict=True):
        hits = np.flatnonzero(alarm & mask)
        delays.append(float(rel[hits[0]] - seg.start) if hits.size else None)
    out: dict[str, Any] = {"segment_delays_s": tuple(delays)}
    if delays:
        out["detected"] = any(d is not None for d in delays)
        out["delay_s"] = delays[0]
        # an alarm that flickers on once is not one that would stop a vibration: say how long
        vib = np.any(segment_masks(rel, case.vibrating), axis=0)
        out["vibrating_on_fraction"] = _share(alarm & vib, vib)
    if case.calm:
        calm = np.any(segment_masks(rel, case.calm), axis=0)
        on = alarm & calm
        starts = on & ~np.concatenate(([False], on[:-1]))  # alarm comes on (or is on at start)
        out["false_alarm_fraction"] = _share(on, calm)
        out["false_alarms"] = int(np.count_nonzero(starts))
    return out


def passivity_details(result: PassivityResult) -> dict[str, float | None]:
    """What the report says about the energy at the port, beyond the alarm.

    Parameters
    ----------
    result : PassivityResult

    Returns
    -------
    dict
        ``final_energy_j``, ``min_energy_j``, ``min_energy_time_s`` (s from the
        start), ``first_negative_s`` (s from the start, None if ``E`` never went
        below 0) and ``max_alpha_n_s_per_m``.
    """
    low = int(np.argmin(result.energy))
    active = result.active
    t0 = result.time[0]
    return {
        "final_energy_j": float(result.energy[-1]),
        "min_energy_j": float(result.energy[low]),
        "min_energy_time_s": float(result.time[low] - t0),
        "first_negative_s": float(result.time[int(np.argmax(active))] - t0)
        if active.any()
        else None,
        "max_alpha_n_s_per_m": float(result.alpha.max()),
    }
