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
3. runs the observer over the whole log and compares the calm segments' high
   index with the vibrating segments' typical one; when Table 1's narrow
   window does not separate them, lengthens ``T_n`` or adds an amplitude
   deadband, whichever separates better (:mod:`vibtool.tuning.search`);
4. keeps Table 1's ``V_min`` and ``V_max`` where they respect the margins and
   moves them to the margin otherwise; the rise limit follows ``V_max``, and a
   saturation ``V_sat`` with a fall limit bring the index back from ``V_sat``
   to ``V_min`` within ``recovery`` seconds (:mod:`vibtool.tuning.search`);
5. judges the result as it will run: one pass of the full observer over the
   whole log, read on the segments (:mod:`vibtool.tuning.verify`). A tuning that
   would alarm on a calm segment or miss most of a vibrating one is refused.

When the segments cannot be separated, the result says why and holds no tuning.
:func:`tune_from_log` reads the signal from a log first, and surveys it
(:func:`survey_signal`) when no segments are given: the suggested band is the
half-power width of the strongest peak above
:data:`~vibtool.tuning.spectra.HUMAN_MAX_HZ`; the suggested segments are the
longest stretches, in :data:`SURVEY_FRAME_S` frames, whose power in that band is
near the quietest frames' (calm) or :data:`VIBRATING_FRAME_RATIO` times above it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from ..errors import ConfigError, DataError, InputError, arg, number
from ..observer.windows import sample_period as median_period
from ..observer.windows import window_sizes
from ..series.request import SignalRequest
from ..series.segments import Labelled, Segment, on_log, parse_segment
from . import report
from .result import LogSurvey, LogTuning
from .search import (
    SegmentSamples,
    best_separation,
    check_sizes,
    choose,
    fitted_config,
    labelled_log,
    search,
    segment_samples,
)
from .spectra import (
    HUMAN_MAX_HZ,
    MIN_NPERSEG,
    Spectrum,
    half_power_band,
    segment_spectrum,
    spectrum_peaks,
    vibration_bands,
)
from .table1 import Tuning, tune_bands
from .verify import Verification, verify

__all__ = ["tune_from_labels", "tune_from_log", "tune_from_logs"]

#: Seconds the index may take from V_sat back to V_min, unless told: a quarter of a
#: second, so that a calm stretch is back to eta = 1 within T_w + 0.25 s of a burst.
DEFAULT_RECOVERY = 0.25


def tune_from_signal(
    time: np.ndarray,
    value: np.ndarray,
    calm: Sequence[Segment],
    vibrating: Sequence[Segment],
    *,
    scale: float = 20.0,
    sample_period: float | None = None,
    recovery: float = DEFAULT_RECOVERY,
) -> LogTuning:
    """Tune the observer from calm and vibrating segments of one signal, as :func:`tune_from_log`.

    ``time`` and ``value`` are the log's samples (times strictly increasing);
    ``sample_period`` defaults to the median step of ``time``.
    """
    one = ("", time, value, (*calm, *vibrating), sample_period)
    return tune_from_logs([one], scale=scale, recovery=recovery)


#: One recording to tune from: its name in a labels table ('' for one log), its times
#: and values, its segments (the log's times) and ``T_s`` (None: the median step).
LogSamples = tuple[str, np.ndarray, np.ndarray, Sequence[Segment], float | None]
Placed = tuple[str, np.ndarray, np.ndarray, tuple[Segment, ...], float]


def _placed(logs: Sequence[LogSamples]) -> list[Placed]:
    """Each log's samples as floats, its segments from its first sample, its ``T_s``."""
    placed: list[Placed] = []
    for name, time, value, segments, ts in logs:
        time = np.asarray(time, dtype=np.float64)
        value = np.asarray(value, dtype=np.float64)
        ts = median_period(time) if ts is None else float(ts)
        placed.append((name, time, value, on_log(segments, time, ts), ts))
    first = placed[0][4]
    for name, *_, ts in placed[1:]:
        if not math.isclose(ts, first, rel_tol=0.01):
            raise DataError(
                f"{name} is sampled every {number(ts)} s and {placed[0][0]} every "
                f"{number(first)} s: a tuning is for one sample rate"
            )
    return placed


def tune_from_logs(
    logs: Sequence[LogSamples], *, scale: float = 20.0, recovery: float = DEFAULT_RECOVERY
) -> LogTuning:
    """Tune the observer from the calm and vibrating segments of one or several logs.

    The spectra and the index statistics pool every log's segments; each candidate
    and the tuning are judged by one observer pass over each whole log.
    """
    if not (math.isfinite(recovery) and recovery > 0):
        raise ConfigError(f"{arg('recovery', recovery)} s must be a positive time in seconds")
    placed = _placed(logs)
    if {seg.kind for log in logs for seg in log[3]} != {"calm", "vibrating"}:
        raise InputError(
            f"give at least one {arg('calm')} and one {arg('vibrating')} segment (or rows "
            f"of each label in {arg('labels')})"
        )
    ts = placed[0][4]
    segments = tuple(seg for log in placed for seg in log[3])
    pieces = [segment_samples(t, y, segs, ts) for _, t, y, segs, _ in placed]
    samples = SegmentSamples(
        tuple(p for s in pieces for p in s.calm), tuple(p for s in pieces for p in s.vibrating), ts
    )
    check_sizes(samples)
    calm_spec, vib_spec = _spectra(samples)
    bands = vibration_bands(calm_spec, vib_spec)
    result = LogTuning(segments, calm_spec, vib_spec, bands)
    if bands is None:
        return dataclasses.replace(result, problem=report.no_band_problem(calm_spec))
    table = tune_bands(bands.f_low_hz, bands.f_high_hz, scale=scale, rate=1.0 / ts)
    assert table.windows is not None
    labelled = [labelled_log(t, y, segs, ts) for _, t, y, segs, _ in placed]
    found = search(
        labelled, table.config.wide_window, table.windows.half_narrow, bands.f_high_hz, scale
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
    config = fitted_config(chosen, table.config, ts, keep_narrow=keep_narrow, recovery=recovery)
    windows = window_sizes(config.wide_window, config.narrow_window, ts)
    checked = Verification.of_logs(
        [verify(config, log, p[0]) for p, log in zip(placed, labelled, strict=True)]
    )
    result = dataclasses.replace(
        result,
        verification=checked,
        recovery_s=recovery,
        changes=report.changes(table.config, config, chosen, result, recovery),
    )
    if not checked.passed:
        return dataclasses.replace(result, problem=report.refused_problem(checked))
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


#: Frames (s) over which the survey measures vibration-band power in time.
SURVEY_FRAME_S = 0.5
#: A frame is vibrating when its band power exceeds the quietest frames' by this factor.
VIBRATING_FRAME_RATIO = 10.0
#: A frame is calm when its band power is within this factor of the quietest frames'.
CALM_FRAME_RATIO = 3.0


def _longest_run(mask: np.ndarray) -> tuple[int, int] | None:
    """``(first, end)`` of the longest run of True in ``mask``; None if there is none."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if starts.size == 0:
        return None
    i = int(np.argmax(ends - starts))
    return int(starts[i]), int(ends[i])


def _suggest_segments(
    y: np.ndarray, rate: float, band: tuple[float, float]
) -> tuple[Segment | None, Segment | None]:
    """The longest quiet and loud stretches of power in ``band``, frame by frame."""
    from scipy.signal import butter, sosfiltfilt

    frame = max(int(SURVEY_FRAME_S * rate), 1)
    frames = y.size // frame
    if frames < 4:
        return None, None
    nyquist = rate / 2.0
    lo, hi = max(band[0] * 0.8, 1e-3 * nyquist), min(band[1] * 1.25, 0.99 * nyquist)
    sos = butter(4, [lo, hi], btype="bandpass", fs=rate, output="sos")
    power = (sosfiltfilt(sos, y)[: frames * frame].reshape(frames, frame) ** 2).mean(axis=1)
    quiet = float(np.median(np.sort(power)[: max(frames // 4, 1)]))
    segments = []
    for kind, mask in (
        ("calm", power <= CALM_FRAME_RATIO * quiet),
        ("vibrating", power >= VIBRATING_FRAME_RATIO * quiet),
    ):
        run = _longest_run(mask)
        if run is not None and run[1] - run[0] >= 4:
            run = (run[0] + 1, run[1] - 1)  # a frame off each end: edges are transitions
        ok = run is not None and run[1] - run[0] >= 2
        segments.append(
            Segment(run[0] * frame / rate, run[1] * frame / rate, kind)
            if ok and run is not None
            else None
        )
    return segments[0], segments[1]


def survey_signal(
    time: np.ndarray, value: np.ndarray, *, sample_period: float | None = None
) -> LogSurvey:
    """What a log shows without segments: its spectrum's peaks, noise floor, a band, segments."""
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    if value.size < MIN_NPERSEG:
        raise DataError(
            f"the log holds {value.size} samples; a spectrum needs at least {MIN_NPERSEG}"
        )
    ts = median_period(time) if sample_period is None else float(sample_period)
    spec = segment_spectrum([value], 1.0 / ts)
    floor = spec.noise_floor()
    peaks = spectrum_peaks(spec, floor)
    above = [p for p in peaks if p.frequency_hz > HUMAN_MAX_HZ]
    band = calm = vib = None
    if above:
        k = int(np.argmin(np.abs(spec.frequency - above[0].frequency_hz)))
        band = half_power_band(spec, k, floor)
        found = _suggest_segments(value, 1.0 / ts, band)
        # found from the first sample; suggested in the log's times, as --calm takes them
        calm, vib = (None if s is None else s.shifted(float(time[0])) for s in found)
    return LogSurvey(spec, floor, peaks, band, calm, vib, float(time[-1] - time[0]))


def tune_from_log(
    source: str,
    request: SignalRequest,
    calm: Sequence[str] = (),
    vibrating: Sequence[str] = (),
    *,
    scale: float = 20.0,
    recovery: float = DEFAULT_RECOVERY,
) -> LogTuning | LogSurvey:
    """Read one signal of a log and tune from its segments, or survey it without any.

    Parameters
    ----------
    source : str
        The log's path (``-``: standard input).
    request : SignalRequest
        Which signal to read, and how.
    calm, vibrating : sequence of str
        ``T0:T1`` texts (seconds, the log's times); with neither, the
        log is surveyed (:func:`survey_signal`).
    scale : float
        ``lambda`` (Table 1: 20).
    recovery : float
        Seconds the index may take from ``V_sat`` back to ``V_min``
        (:data:`DEFAULT_RECOVERY`).

    Returns
    -------
    LogTuning or LogSurvey
        A survey (naming the signal) when no segments are given. A tuning's
        ``tuning`` is None (and ``problem`` says why) when the segments cannot be
        separated or the fitted tuning fails on them.

    Raises
    ------
    InputError
        On an unparseable segment, only one kind of segment, a segment outside the
        log, overlapping segments, or an unreadable log.
    DataError
        On unusable samples, or a segment shorter than
        :func:`~vibtool.tuning.search.least_length`.
    ConfigError
        On a recovery time that is not positive and finite.
    """
    calm_segs = [parse_segment(text, "calm") for text in calm]
    vib_segs = [parse_segment(text, "vibrating") for text in vibrating]
    if bool(calm_segs) != bool(vib_segs):
        raise InputError(
            f"give both {arg('calm')} and {arg('vibrating')} segments (or neither, to see "
            f"what the log shows)"
        )
    if calm_segs:  # the one-log shorthand of a labels table
        labels = (Labelled(source, "", (*calm_segs, *vib_segs)),)
        return tune_from_labels(labels, request, scale=scale, recovery=recovery)
    from ..readers import read_signal

    signal = read_signal(source, request)
    ts = 1.0 / request.rate if signal.time_name is None and request.rate else None
    survey = survey_signal(signal.time, signal.value, sample_period=ts)
    return dataclasses.replace(survey, signal_name=signal.name, signal_unit=signal.unit)


def tune_from_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    *,
    scale: float = 20.0,
    recovery: float = DEFAULT_RECOVERY,
) -> LogTuning:
    """Read one signal of each log of a labels table once and tune from all their segments.

    Parameters
    ----------
    labels : sequence of Labelled
        From :func:`vibtool.series.segments.read_labels`.
    request : SignalRequest
        Which signal to read, and how (the same in every log).
    scale, recovery : float
        As :func:`tune_from_log`.

    Returns
    -------
    LogTuning
        Its verification gives each log's figures (:func:`vibtool.tuning.verify.judge`).

    Raises
    ------
    InputError, DataError, ConfigError
        As :func:`tune_from_log`; DataError too for logs of different sample rates.
    """
    from ..readers import read_signal

    logs: list[LogSamples] = []
    for lab in labels:
        signal = read_signal(lab.path, request)
        ts = 1.0 / request.rate if signal.time_name is None and request.rate else None
        logs.append((lab.name, signal.time, signal.value, lab.segments, ts))
    tuned = tune_from_logs(logs, scale=scale, recovery=recovery)
    return dataclasses.replace(tuned, signal_name=signal.name, signal_unit=signal.unit)
