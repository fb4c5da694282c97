"""Tuning the observer from a log: Table 1 from the measured bands, then fitted to the data.

The paper's Table 1 turns a frequency band ``[f_l, f_h]`` into parameters but
leaves two things to the engineer: knowing the band, and the narrow window,
which "is largely dependent on the signal noise". Given segments of a log
marked *calm* (normal use) and *vibrating*, :func:`tune_from_signal`

1. estimates both Welch spectra; the **vibration band** is where the vibrating
   spectrum rises at least ``RISE_RATIO`` above the calm one, around the
   largest excess above the **human band** (:mod:`vibtool.tuning.spectra`);
   its half-power edges are ``f_l, f_h``;
2. applies Table 1 (:func:`vibtool.tuning.table1.tune_bands`);
3. runs the observer on every segment and compares the calm segment's high
   index with the vibrating segment's typical one; when Table 1's narrow
   window does not separate them, lengthens ``T_n`` or adds an amplitude
   deadband, whichever separates better (:mod:`vibtool.tuning.search`);
4. keeps Table 1's ``V_min`` and ``V_max`` where they respect the margins and
   moves them to the margin otherwise; the rate limits follow ``V_max``
   (:mod:`vibtool.tuning.thresholds`);
5. verifies the result with the full observer (rate limiter included) on each
   segment: the calm index's peak and the detection delay on the vibrating one
   (:mod:`vibtool.tuning.verify`).

When the segments cannot be separated, the result says why and holds no tuning.
:func:`tune_from_log` reads the signal from a log first, and surveys it
(:mod:`vibtool.tuning.survey`) when no segments are given.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from ..errors import InputError, arg
from ..observer.windows import sample_period as median_period
from ..observer.windows import window_sizes
from ..series.request import SignalRequest
from ..series.segments import Segment, check_segments, parse_segment
from . import report
from .result import LogSurvey, LogTuning
from .samples import SegmentSamples, check_lengths, check_sizes, segment_samples
from .search import best_separation, choose, search
from .spectra import Spectrum, segment_spectrum, vibration_bands
from .survey import survey_signal
from .table1 import Tuning, tune_bands
from .thresholds import fitted_config
from .verify import verify

__all__ = ["tune_from_log", "tune_from_signal"]


def tune_from_signal(
    time: np.ndarray,
    value: np.ndarray,
    calm: Sequence[Segment],
    vibrating: Sequence[Segment],
    *,
    scale: float = 20.0,
    sample_period: float | None = None,
) -> LogTuning:
    """Tune the observer from calm and vibrating segments of one signal.

    Parameters
    ----------
    time, value : ndarray
        The log's samples (s, signal units), times strictly increasing.
    calm, vibrating : sequence of Segment
        At least one of each, seconds from the first sample, not overlapping.
    scale : float
        ``lambda`` (Table 1: 20).
    sample_period : float, optional
        ``T_s`` (s); by default the median step of ``time``.

    Returns
    -------
    LogTuning
        With ``tuning`` None (and ``problem`` saying why) when the segments
        cannot be separated.

    Raises
    ------
    InputError
        On a missing kind of segment, a segment outside the log, or overlapping segments.
    DataError
        On a segment too short for its spectrum or for two wide windows.
    """
    if not calm or not vibrating:
        raise InputError(f"give at least one {arg('calm')} and one {arg('vibrating')} segment")
    segments = (*calm, *vibrating)
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    ts = median_period(time) if sample_period is None else float(sample_period)
    check_segments(segments, float(time[-1] - time[0]), ts)
    samples = segment_samples(time, value, segments, ts)
    check_sizes(samples)
    calm_spec, vib_spec = _spectra(samples)
    bands = vibration_bands(calm_spec, vib_spec)
    result = LogTuning(segments, calm_spec, vib_spec, bands)
    if bands is None:
        return dataclasses.replace(result, problem=report.no_band_problem(calm_spec))
    table = tune_bands(bands.f_low_hz, bands.f_high_hz, scale=scale, rate=1.0 / ts)
    assert table.windows is not None
    check_lengths(segments, table.config.wide_window)
    found = search(
        samples, table.config.wide_window, table.windows.half_narrow, bands.f_high_hz, scale
    )
    chosen, remedy = choose(found)
    result = dataclasses.replace(
        result,
        table1=table,
        chosen=chosen,
        remedy=remedy,
        best_longer=best_separation(found.longer),
        best_deadband=best_separation(found.deadband),
        table1_separation=found.table1.separation,
    )
    if chosen is None:
        return dataclasses.replace(result, problem=report.inseparable_problem(found.best()))
    keep_narrow = remedy in ("table1", "deadband")
    config = fitted_config(chosen, table.config, ts, keep_narrow=keep_narrow)
    windows = window_sizes(config.wide_window, config.narrow_window, ts)
    checked = verify(config, samples)
    result = dataclasses.replace(
        result,
        verification=checked,
        changes=report.changes(table.config, config, chosen, result),
    )
    missed = [seg.label for (seg, _, _), d in zip(samples.vibrating, checked.delays_s) if d is None]
    if missed:
        return dataclasses.replace(result, problem=report.undetected_problem(missed))
    plain = Tuning(config, bands.f_low_hz, bands.f_high_hz, 1.0 / ts, windows)
    items = dataclasses.replace(result, tuning=plain).report_items()
    tuning = dataclasses.replace(plain, report=tuple(items.items()))
    return dataclasses.replace(result, tuning=tuning)


def _spectra(samples: SegmentSamples) -> tuple[Spectrum, Spectrum]:
    rate = 1.0 / samples.sample_period
    return (
        segment_spectrum([y for _, _, y in samples.calm], rate),
        segment_spectrum([y for _, _, y in samples.vibrating], rate),
    )


def tune_from_log(
    source: str,
    request: SignalRequest,
    calm: Sequence[str] = (),
    vibrating: Sequence[str] = (),
    *,
    scale: float = 20.0,
) -> LogTuning | LogSurvey:
    """Read one signal of a log and tune from its segments, or survey it without any.

    Parameters
    ----------
    source : str
        The log's path (``-``: standard input).
    request : SignalRequest
        Which signal to read, and how.
    calm, vibrating : sequence of str
        ``T0:T1`` texts (seconds from the start of the log); with neither, the
        log is surveyed (:func:`~vibtool.tuning.survey.survey_signal`).
    scale : float
        ``lambda`` (Table 1: 20).

    Returns
    -------
    LogTuning or LogSurvey
        A survey (naming the signal) when no segments are given.

    Raises
    ------
    InputError
        On an unparseable segment, only one kind of segment, or an unreadable log.
    DataError
        On unusable samples or segments (see :func:`tune_from_signal`).
    """
    from ..readers import read_signal

    calm_segs = [parse_segment(text, "calm") for text in calm]
    vib_segs = [parse_segment(text, "vibrating") for text in vibrating]
    if bool(calm_segs) != bool(vib_segs):
        raise InputError(
            f"give both {arg('calm')} and {arg('vibrating')} segments (or neither, to see "
            f"what the log shows)"
        )
    signal = read_signal(source, request)
    ts = 1.0 / request.rate if signal.time_name is None and request.rate else None
    if not calm_segs:
        survey = survey_signal(signal.time, signal.value, sample_period=ts)
        return dataclasses.replace(survey, signal_name=signal.name)
    return tune_from_signal(
        signal.time, signal.value, calm_segs, vib_segs, scale=scale, sample_period=ts
    )
