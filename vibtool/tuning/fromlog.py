"""``tune --from``: Table 1 for the band a log's segments show, fitted to them and judged on
them; without segments, a survey of the band whose power comes and goes (docs/tuning.md)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..errors import ConfigError, DataError, InputError, arg, number
from ..observer.budget import check_budget
from ..observer.config import significant
from ..observer.windows import sample_period as median_period
from ..observer.windows import window_sizes
from ..series.request import SignalRequest
from ..series.segments import Labelled, Segment, on_log, parse_segment
from .result import (
    LogSurvey,
    LogTuning,
    changes,
    inseparable_problem,
    no_band_problem,
    refused_problem,
)
from .search import LabelledLog, choose, fitted_config, least_length, search, separations
from .spectra import (
    FRAME_S,
    HUMAN_MAX_HZ,
    LOUD_PERCENTILE,
    MIN_NPERSEG,
    QUIET_PERCENTILE,
    RISE_RATIO,
    band_edges,
    segment_spectra,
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


#: One recording to tune from: its name in a labels table ('' for one log), its times
#: and values, its segments (the log's times) and ``T_s`` (None: the median step).
LogSamples = tuple[str, np.ndarray, np.ndarray, Sequence[Segment], float | None]


def _placed(logs: Sequence[LogSamples]) -> list[tuple[str, LabelledLog]]:
    """Each log by name with its segments, all at the first log's ``T_s``."""
    placed: list[tuple[str, LabelledLog]] = []
    for name, time, value, segments, ts in logs:
        time = np.asarray(time, dtype=np.float64)
        value = np.asarray(value, dtype=np.float64)
        ts = median_period(time) if ts is None else float(ts)
        first = placed[0][1].sample_period if placed else ts
        if not math.isclose(ts, first, rel_tol=0.01):
            raise DataError(
                f"{name} is sampled every {number(ts)} s and {placed[0][0]} every "
                f"{number(first)} s: a tuning is for one sample rate"
            )
        placed.append((name, LabelledLog(time, value, on_log(segments, time, ts), first)))
    return placed


def tune_from_logs(
    logs: Sequence[LogSamples], *, scale: float = 20.0, recovery: float = DEFAULT_RECOVERY
) -> LogTuning:
    """Tune from the pooled segments of one or several logs, judged on one pass over each log."""
    if not (math.isfinite(recovery) and recovery > 0):
        raise ConfigError(f"{arg('recovery', recovery)} s must be a positive time in seconds")
    placed = _placed(logs)
    if {seg.kind for _, log in placed for seg in log.segments} != {"calm", "vibrating"}:
        raise InputError(
            f"give at least one {arg('calm')} and one {arg('vibrating')} segment (or rows "
            f"of each label in {arg('labels')})"
        )
    labelled = [log for _, log in placed]
    for log in labelled:
        log.check_sizes()
    ts = labelled[0].sample_period
    segments = tuple(seg for log in labelled for seg in log.segments)
    calm_spec, vib_spec = segment_spectra(
        [p for log in labelled for p in log.pieces("calm")],
        [p for log in labelled for p in log.pieces("vibrating")],
        1.0 / ts,
    )
    bands = vibration_bands(calm_spec, vib_spec)
    names = tuple(name for name, log in placed for _ in log.segments) if len(placed) > 1 else ()
    result = LogTuning(segments, calm_spec, vib_spec, bands, names)
    if bands is None:
        return replace(result, problem=no_band_problem(calm_spec))
    table = tune_bands(bands.f_low_hz, bands.f_high_hz, scale=scale, rate=1.0 / ts)
    assert table.windows is not None
    found = search(
        labelled, table.config.wide_window, table.windows.half_narrow, bands.f_high_hz, scale
    )
    chosen, remedy = choose(found)
    result = replace(
        result, table1=table, chosen=chosen, remedy=remedy, separations=separations(found)
    )
    if chosen is None:
        return replace(result, problem=inseparable_problem(found))
    keep = remedy in ("table1", "deadband")
    config = fitted_config(chosen, table.config, ts, keep_narrow=keep, recovery=recovery)
    windows = window_sizes(config.wide_window, config.narrow_window, ts)
    checked = Verification.of_logs([verify(config, log, name) for name, log in placed])
    result = replace(
        result,
        verification=checked,
        recovery_s=recovery,
        changes=changes(table.config, config, recovery),
    )
    if not checked.passed:
        return replace(result, problem=refused_problem(checked))
    plain = Tuning(config, bands.f_low_hz, bands.f_high_hz, 1.0 / ts, windows)
    items = replace(result, tuning=plain).report_items()
    tuning = replace(plain, report=tuple(items.items()))
    return replace(result, tuning=tuning)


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
        ``T0:T1`` texts (seconds, the log's times); with neither, the log is surveyed.
    scale : float
        ``lambda`` (Table 1: 20).
    recovery : float
        Seconds the index may take from ``V_sat`` back to ``V_min``.

    Returns
    -------
    LogTuning or LogSurvey
        A survey when no segments are given. A tuning's ``tuning`` is None (and
        ``problem`` says why) when the segments cannot be separated or the fitted
        tuning fails on them.

    Raises
    ------
    InputError
        On an unparseable segment, only one kind of segment, a segment outside the
        log, overlapping segments, or an unreadable log.
    DataError
        On unusable samples, or a segment too short.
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
    return replace(survey, signal_name=signal.name, signal_unit=signal.unit)


def tune_from_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    *,
    scale: float = 20.0,
    recovery: float = DEFAULT_RECOVERY,
) -> LogTuning:
    """Read one signal of each log of a labels table once and tune from all their segments.

    As :func:`tune_from_log`; DataError too for logs of different sample rates. The
    verification gives each log's figures.
    """
    from ..readers import read_signal

    logs: list[LogSamples] = []
    for lab in labels:
        signal = read_signal(lab.path, request)
        ts = 1.0 / request.rate if signal.time_name is None and request.rate else None
        logs.append((lab.name, signal.time, signal.value, lab.segments, ts))
    tuned = tune_from_logs(logs, scale=scale, recovery=recovery)
    return replace(tuned, signal_name=signal.name, signal_unit=signal.unit)


#: Loud over quiet power beyond which the quiet level means nothing (60 dB): a noiseless
#: recording's quiet frames hold rounding errors.
DYNAMIC_RANGE = 1e6
#: Most segments of each kind suggested (the longest).
MAX_SUGGESTED = 3
#: Bytes per point of the short-time spectrum (the frames, their spectra, percentiles).
STFT_BYTES = 48


def _short_time_power(y: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Frequencies, power per frequency and frame (3-bin mean), and the frame (samples)."""
    from scipy.ndimage import uniform_filter1d
    from scipy.signal import butter, sosfiltfilt, spectrogram

    n = min(max(MIN_NPERSEG, round(FRAME_S * rate)), y.size)
    check_budget(
        STFT_BYTES * (2 * y.size // n + 1) * (n // 2 + 1),
        f"a short-time spectrum of {y.size} samples in frames of {n}",
        f"give {arg('calm')} and {arg('vibrating')} segments instead of a survey",
    )
    if HUMAN_MAX_HZ < 0.5 * rate * 0.99:
        # the human band's motion would leak into every frame's lowest bins
        y = sosfiltfilt(butter(8, HUMAN_MAX_HZ, btype="highpass", fs=rate, output="sos"), y)
    freq, _, power = spectrogram(
        y, fs=rate, window="hann", nperseg=n, noverlap=n // 2, detrend="linear"
    )
    # three neighbouring bins: one bin's power over noise scatters like chi-squared
    # with two degrees of freedom, and 95th over 25th percentile would be 10 for noise
    return freq, uniform_filter1d(power, 3, axis=0, mode="nearest"), n


def _contrast(power: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quiet and loud levels of power along its last axis, and their ratio (at most :data:`DYNAMIC_RANGE`)."""
    loud = np.percentile(power, LOUD_PERCENTILE, axis=-1)
    quiet = np.maximum(np.percentile(power, QUIET_PERCENTILE, axis=-1), loud / DYNAMIC_RANGE)
    with np.errstate(divide="ignore", invalid="ignore"):
        return quiet, loud, np.where(loud > 0, loud / quiet, 1.0)


def _runs(cells: np.ndarray, hop_s: float, t0: float, least: float) -> tuple[Segment, ...]:
    """The longest runs of True cells, at least ``least`` s, in time order, the first cell at ``t0``."""
    edges = np.diff(np.concatenate(([0], cells.astype(np.int8), [0])))
    step = 10.0 ** math.floor(math.log10(hop_s))
    step *= max(m for m in (1, 2, 5) if m * step <= hop_s)
    # inward to what a cell resolves, so that a segment holds nothing outside its cells
    runs = [
        (
            significant(math.ceil((t0 + a * hop_s) / step - 1e-9) * step),
            significant(math.floor((t0 + b * hop_s) / step + 1e-9) * step),
        )
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True)
    ]
    kept = sorted((r for r in runs if r[1] - r[0] >= least - 1e-9), key=lambda r: r[0] - r[1])
    return tuple(Segment(a, b, "") for a, b in sorted(kept[:MAX_SUGGESTED]))


def _segments(
    band_power: np.ndarray, hop_s: float, t0: float, least: float
) -> tuple[tuple[Segment, ...], tuple[Segment, ...]]:
    """Calm and vibrating segments: where every frame is within a quarter of the way in decibels
    from the band's quiet level to its loud one, or past halfway."""
    quiet, loud, _ = _contrast(band_power)
    db = np.log(np.maximum(band_power, quiet) / quiet) / math.log(loud / quiet)
    # cell k (hop samples from k hop) lies in frames k - 1 and k
    found = []
    for kind, frames in (("calm", db <= 0.25), ("vibrating", db >= 0.5)):
        cells = np.concatenate((frames, [True])) & np.concatenate(([True], frames))
        found.append(tuple(replace(s, kind=kind) for s in _runs(cells, hop_s, t0, least)))
    return found[0], found[1]


def survey_signal(
    time: np.ndarray, value: np.ndarray, *, sample_period: float | None = None
) -> LogSurvey:
    """What a log shows without segments: peaks, steady lines, the episode band and segments."""
    time = np.asarray(time, dtype=np.float64)
    value = np.asarray(value, dtype=np.float64)
    if value.size < MIN_NPERSEG:
        raise DataError(
            f"the log holds {value.size} samples; a spectrum needs at least {MIN_NPERSEG}"
        )
    ts = median_period(time) if sample_period is None else float(sample_period)
    rate = 1.0 / ts
    spec = segment_spectrum([value], rate)
    floor = spec.noise_floor()
    peaks = spectrum_peaks(spec, floor)
    freq, power, n = _short_time_power(value, rate)
    survey = LogSurvey(spec, floor, peaks, float(time[-1] - time[0]), frame_s=n * ts)
    if power.shape[1] < 2:
        return survey
    quiet, loud, contrast = _contrast(power)
    steady = [
        (p.frequency_hz, float(contrast[np.abs(freq - p.frequency_hz).argmin()])) for p in peaks
    ]
    lines = tuple((f, c) for f, c in steady if f > HUMAN_MAX_HZ and c < RISE_RATIO)
    survey = replace(survey, lines=lines)
    first = int(np.searchsorted(freq, HUMAN_MAX_HZ + freq[1]))
    # the Nyquist bin is real: its power scatters like chi-squared with one degree of freedom
    bins = np.arange(freq.size)
    ok = (bins >= first) & (bins < freq.size - 1) & (contrast >= RISE_RATIO)
    if not ok.any():
        return survey
    excess = loud - quiet
    k = int(np.argmax(np.where(ok, excess, -np.inf)))
    low, high = band_edges(freq, excess, k, ok, first)
    inside = (freq >= low) & (freq <= high)
    inside[k] = True
    band_power = power[inside].sum(axis=0)
    band_contrast = float(_contrast(band_power)[2])
    if band_contrast < RISE_RATIO:
        return survey
    t0 = float(time[0])
    calm, vib = _segments(band_power, (n - n // 2) * ts, t0, least_length(ts))
    band = (low, high)
    if calm and vib:
        log = LabelledLog(time, value, on_log((*calm, *vib), time, ts), ts)
        measured = vibration_bands(
            *segment_spectra(log.pieces("calm"), log.pieces("vibrating"), rate)
        )
        if measured is not None:
            band = (measured.f_low_hz, measured.f_high_hz)
    return replace(
        survey,
        episodes=(low, high),
        band=band,
        band_contrast=band_contrast,
        calm=calm,
        vibrating=vib,
    )
