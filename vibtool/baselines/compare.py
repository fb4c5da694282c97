"""``vibtool compare``: the paper's observer beside the two baselines, on the same data.

For each labelled case (a log with ``calm``/``vibrating`` segments, or a
closed-loop simulation) the three observers run on the same samples, and each
is judged by its own alarm rule:

* ``time`` (the paper's observer, :func:`vibtool.observe`): alarm while
  ``eta < 1``, i.e. the rate-limited index is above ``V_min``;
* ``passivity`` (:func:`vibtool.baselines.passivity.passivity_observer`): alarm
  while ``E < 0`` (the passivity controller would then apply ``alpha > 0``);
* ``spectral`` (:func:`vibtool.baselines.spectral.spectral_observer`): alarm
  while the smoothed index is above :attr:`SpectralConfig.threshold` (default
  0.01 signal units, i.e. m/s for a velocity).

On a vibrating segment an observer *detects* if its alarm is on at any sample
of it, and its *delay* is the time from the segment's start to the first such
sample (0 if the alarm was already on); ``vibrating_on_fraction`` is the share
of the vibrating time with the alarm on (an alarm that flickers on once would
not stop a vibration). On a calm segment every sample with
the alarm on is a *false alarm*: the report gives their share of the calm time
and the number of times the alarm came on (:mod:`vibtool.baselines.judge`). The
cost per sample of each observer is measured in the same run, offline (whole
arrays) and streaming (one sample per call), best of a few repeats, with ratios
to the time-domain observer (:mod:`vibtool.baselines.costs`).

Simulated cases (``--scenario``) are runs without the controller (``eta`` held
at 1, so a vibration persists), labelled from the true velocity: vibrating
from the simulation's vibration onset (running RMS above 1 Hz beyond 0.01 m/s,
:func:`vibtool.simulation.metrics.run_metrics`) to the end, calm throughout if it
never starts (:mod:`vibtool.baselines.cases`). The time-domain and spectral
observers watch the measured velocity; the passivity observer the measured
force and measured velocity at the handle.

This module runs the cases; the cases, the judging, the timing and the report
are in the modules named above, and its names are importable from here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, arg
from ..observer.config import ObserverConfig
from ..series import segments
from ..series.request import SignalRequest
from ..series.segments import Segment, on_log
from .cases import COMPARE_SCENARIOS, LabelledCase, scenario_case
from .costs import REPEATS, STREAM_TIMING_SAMPLES, Streamer, observer_costs
from .judge import OBSERVER_NAMES, alarm_rules, judge, passivity_details
from .report import CaseResult, CompareReport, Outcome
from .spectral import SpectralConfig

__all__ = [
    "COMPARE_SCENARIOS",
    "CaseResult",
    "CompareReport",
    "LabelledCase",
    "Outcome",
    "compare_case",
    "compare_log",
    "compare_scenarios",
    "scenario_case",
]

#: Why the passivity observer did not run, as the report says it.
NO_PORT_REASON = "needs --force-column and --velocity-column"


def _segments(given: Sequence[Segment | str], kind: str) -> tuple[Segment, ...]:
    return tuple(s if isinstance(s, Segment) else segments.parse_segment(s, kind) for s in given)


def compare_case(
    case: LabelledCase,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    velocity_floor: float | None = None,
    repeats: int = REPEATS,
    stream_samples: int = STREAM_TIMING_SAMPLES,
) -> CaseResult:
    """Run the three observers on ``case``, judge them, and time them.

    The passivity observer runs only when the case has a force and a velocity.

    Parameters
    ----------
    case : LabelledCase
    config : ObserverConfig
        The time-domain observer's parameters.
    spectral : SpectralConfig
        The frequency-domain observer's parameters and threshold.
    velocity_floor : float, optional
        The passivity controller's ``v_ε`` (m/s).
    repeats : int
        Timings are the best of this many runs.
    stream_samples : int
        How many samples (from the start) the per-sample timings use.

    Returns
    -------
    CaseResult

    Raises
    ------
    DataError
        If the samples are unusable (non-finite, times not increasing).
    """
    from ..observer.offline import check_samples, observe
    from ..observer.streaming import StreamingObserver
    from ..observer.windows import sample_period
    from .passivity import DEFAULT_VELOCITY_FLOOR, StreamingPassivity, passivity_observer
    from .spectral import StreamingSpectral, spectral_observer

    t, y = check_samples(case.time, case.signal)
    ts = case.sample_period or sample_period(t)
    floor = DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor
    rel = t  # the log's times, as the segments are (vibtool.series.clock)
    observe(t[:1000], y[:1000], config, sample_period=ts)  # load the compiled kernel first
    timed = observe(t, y, config, sample_period=ts)
    details: dict[str, dict[str, float | None]] = {}
    alarms = {
        "time": timed.eta < 1.0,
        "spectral": spectral_observer(t, y, spectral, sample_period=ts).detected,
    }
    runners: dict[str, Callable[[], object]] = {
        "time": lambda: observe(t, y, config, sample_period=ts),
        "spectral": lambda: spectral_observer(t, y, spectral, sample_period=ts),
    }
    streamers: dict[str, Streamer] = {
        "time": (lambda: StreamingObserver(config, ts).update, (t, y)),
        "spectral": (lambda: StreamingSpectral(spectral, ts).update, (y,)),
    }
    if case.force is not None and case.velocity is not None:
        f, v = np.asarray(case.force, float), np.asarray(case.velocity, float)
        po = passivity_observer(t, f, v, sample_period=ts, velocity_floor=floor)
        alarms["passivity"] = po.active
        details["passivity"] = passivity_details(po)
        runners["passivity"] = lambda: passivity_observer(
            t, f, v, sample_period=ts, velocity_floor=floor
        )
        streamers["passivity"] = (lambda: StreamingPassivity(ts, floor).update, (f, v))
    offline, stream = observer_costs(t.size, runners, streamers, repeats, stream_samples)
    rules = alarm_rules(spectral)
    outcomes = []
    for name in OBSERVER_NAMES:
        if name not in alarms:
            outcomes.append(Outcome(name, rules[name], ran=False, reason=NO_PORT_REASON))
            continue
        outcomes.append(
            Outcome(
                name,
                rules[name],
                **judge(rel, alarms[name], case),
                offline_ns=offline[name],
                stream_us=stream[name],
                offline_ratio=offline[name] / offline["time"],
                stream_ratio=stream[name] / stream["time"],
                details=details.get(name, {}),
            )
        )
    return CaseResult(case, tuple(outcomes), 1.0 / ts)


def compare_log(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    signals: Sequence[str] = (),
    force: str | None = None,
    velocity: str | None = None,
    calm: Sequence[Segment | str] = (),
    vibrating: Sequence[Segment | str] = (),
    **options: Any,
) -> CompareReport:
    """Compare the three observers on a log with labelled segments, a case per watched signal.

    The time-domain and spectral observers watch ``request.signal``, or each
    of ``signals`` (by default the ``velocity`` column when one is given); the
    passivity observer needs ``force`` and ``velocity`` and is reported as not
    run without them. They may be other topics of a message log than a watched
    signal's: they are then interpolated onto its times where all have data,
    and the segments count from the first such sample
    (:mod:`vibtool.analysis.align`). With several signals the log is read once
    (:func:`vibtool.readers.read_signals`) and each case is the one a compare
    of that signal alone gives (the port's force and velocity are the same for
    every case; the segments are checked against each signal's span).

    Parameters
    ----------
    source : str or Path
        The log, or ``"-"`` for standard input.
    request : SignalRequest
        The signal to watch (when ``signals`` is empty) and how to read it.
    config : ObserverConfig
        The time-domain observer's parameters.
    spectral : SpectralConfig
        The frequency-domain observer's parameters and threshold.
    signals : sequence of str
        Names and patterns to watch, as ``analyze --signal`` takes them
        (:func:`vibtool.analysis.several.expand_signals`).
    force, velocity : str, optional
        The port's force and velocity columns (names or 1-based positions).
    calm, vibrating : sequence of Segment or str
        Segments, or ``T0:T1`` texts (seconds, the log's times).
    **options
        ``velocity_floor``, ``repeats``, ``stream_samples``: see :func:`compare_case`.

    Returns
    -------
    CompareReport
        With one case per watched signal, in the order of ``signals``.

    Raises
    ------
    InputError
        On missing columns, a pattern that names nothing, unparseable
        segments, no segments, segments outside a signal's span or overlapping.
    DataError
        If the columns cannot be put on one time base (see above).
    """
    from ..analysis.inputs import read_columns
    from ..analysis.several import expand_signals

    calm_segments = _segments(calm, "calm")
    vibrating_segments = _segments(vibrating, "vibrating")
    if request.signal is None and velocity and not signals:
        request = dataclasses.replace(request, signal=velocity)
    names = expand_signals(source, request, signals)
    # keyed by this function's argument names, which read_columns' messages name
    # (no signal named: the reader chooses one or explains, as analyze does)
    port = {"force": force, "velocity": velocity} if force and velocity else {}
    if len(names) == 1:
        request = dataclasses.replace(request, signal=names[0])
        read = [read_columns(source, request, {"signal": request.signal, **port}, base="signal")]
    else:
        read = _read_several(source, request, names, port)
    cases = [_labelled(got, request, calm_segments, vibrating_segments) for got in read]
    return CompareReport(tuple(compare_case(case, config, spectral, **options) for case in cases))


def _read_several(
    source: str | Path, request: SignalRequest, names: Sequence[str | None], port: dict[str, Any]
) -> list[dict[str, Any]]:
    """Each watched signal with the port's force and velocity on its times; the log read once."""
    from ..analysis.align import align_signals
    from ..analysis.inputs import read_columns
    from ..readers import read_signals

    requests = [dataclasses.replace(request, signal=n) for n in (*names, *port.values())]
    try:
        read = read_signals(source, requests)
    except InputError:
        if str(source) != "-":  # the error as one signal's compare names it (its option)
            for name in names:
                read_columns(source, request, {"signal": name, **port}, base="signal")
        raise
    theirs = dict(zip(port, read[len(names) :]))
    return [
        align_signals({"signal": s, **theirs}, "signal") if theirs else {"signal": s}
        for s in read[: len(names)]
    ]


def _labelled(
    signals: dict[str, Any],
    request: SignalRequest,
    calm: tuple[Segment, ...],
    vibrating: tuple[Segment, ...],
) -> LabelledCase:
    """The case of one watched signal (with the port, if read), its segments checked."""
    from ..analysis.inputs import given_period

    s = signals["signal"]
    have_port = "force" in signals
    case = LabelledCase(
        name=s.source,
        time=s.time,
        signal=s.value,
        force=signals["force"].value if have_port else None,
        velocity=signals["velocity"].value if have_port else None,
        calm=calm,
        vibrating=vibrating,
        sample_period=given_period(request, s.time_name),
        signal_name=s.name,
        notes=tuple(dict.fromkeys(n for sig in signals.values() for n in sig.notes)),
    )
    if not case.segments:
        raise InputError(
            f"compare needs labelled segments: {arg('calm', 'T0:T1')} and/or "
            f"{arg('vibrating', 'T2:T3')} (seconds, the log's times), "
            f"or {arg('scenario')}"
        )
    on_log(case.segments, case.time)  # checked; judged and reported in the log's times
    return case


def compare_scenarios(
    scenarios: Sequence[str],
    plant: str,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    **options: Any,
) -> CompareReport:
    """Compare the three observers on simulated, labelled runs (see the module text).

    Parameters
    ----------
    scenarios : sequence of str
        Each one of :data:`~vibtool.baselines.cases.COMPARE_SCENARIOS`.
    plant : str
        The simulated plant.
    config : ObserverConfig
        The time-domain observer's parameters.
    spectral : SpectralConfig
        The frequency-domain observer's parameters and threshold.
    seed : int
        Noise seed of every run.
    duration : float, optional
        Seconds per run; by default each scenario's own length.
    **options
        ``velocity_floor``, ``repeats``, ``stream_samples``: see :func:`compare_case`.

    Returns
    -------
    CompareReport
        One case per scenario, in order.

    Raises
    ------
    InputError
        For an unknown scenario.
    ConfigError
        For an unknown plant.
    """
    cases = [scenario_case(s, plant, config, seed=seed, duration=duration) for s in scenarios]
    return CompareReport(tuple(compare_case(c, config, spectral, **options) for c in cases))
