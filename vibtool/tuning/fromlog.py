"""``tune --from``: Table 1 for the band a log's segments show, fitted to them and judged on
them (docs/tuning.md)."""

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
from .result import (
    LogSurvey,
    LogTuning,
    changes,
    inseparable_problem,
    no_band_problem,
    refused_problem,
)
from .search import LabelledLog, choose, fitted_config, search, separations
from .spectra import segment_spectra, vibration_bands
from .suggest import survey_signal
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
        return dataclasses.replace(result, problem=no_band_problem(calm_spec))
    table = tune_bands(bands.f_low_hz, bands.f_high_hz, scale=scale, rate=1.0 / ts)
    assert table.windows is not None
    found = search(
        labelled, table.config.wide_window, table.windows.half_narrow, bands.f_high_hz, scale
    )
    chosen, remedy = choose(found)
    result = dataclasses.replace(
        result,
        table1=table,
        chosen=chosen,
        remedy=remedy,
        separations=separations(found),
    )
    if chosen is None:
        return dataclasses.replace(result, problem=inseparable_problem(found))
    keep = remedy in ("table1", "deadband")
    config = fitted_config(chosen, table.config, ts, keep_narrow=keep, recovery=recovery)
    windows = window_sizes(config.wide_window, config.narrow_window, ts)
    checked = Verification.of_logs([verify(config, log, name) for name, log in placed])
    result = dataclasses.replace(
        result,
        verification=checked,
        recovery_s=recovery,
        changes=changes(table.config, config, recovery),
    )
    if not checked.passed:
        return dataclasses.replace(result, problem=refused_problem(checked))
    plain = Tuning(config, bands.f_low_hz, bands.f_high_hz, 1.0 / ts, windows)
    items = dataclasses.replace(result, tuning=plain).report_items()
    tuning = dataclasses.replace(plain, report=tuple(items.items()))
    return dataclasses.replace(result, tuning=tuning)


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
    return dataclasses.replace(survey, signal_name=signal.name, signal_unit=signal.unit)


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
    return dataclasses.replace(tuned, signal_name=signal.name, signal_unit=signal.unit)
