"""``vibtool compare``: the paper's observer beside the two baselines, on the same data.

Each observer is judged by its own alarm (``time``: ``eta < 1``; ``passivity``:
``E < 0``; ``spectral``: smoothed index above the threshold) with the one judgement
of :func:`vibtool.tuning.verify.judge` (docs/tuning.md, "How a tuning is judged"), and
timed in the same run, back to back: offline (whole arrays, ns) and streaming (one
call per sample over the first :data:`STREAM_TIMING_SAMPLES`, us), best of a few.
Simulated cases (``--scenario``) run without the controller, vibrating from the
vibration onset of :func:`~vibtool.simulation.metrics.run_metrics` to the end.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, arg
from ..observer.config import ObserverConfig
from ..series import segments
from ..series.request import SignalRequest
from ..series.segments import Labelled, Segment, on_log
from .report import COMPARE_SCENARIOS, CaseResult, CompareReport, LabelledCase, Outcome
from .spectral import SpectralConfig

if TYPE_CHECKING:
    from .passivity import PassivityResult

__all__ = ["compare_labels", "compare_log", "compare_scenarios"]


def scenario_case(
    scenario: str,
    plant: str,
    config: ObserverConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    axis: str = "y",
) -> LabelledCase:
    """A closed-loop run without the controller: vibrating from its onset, else calm throughout."""
    from ..simulation.engine import simulate_run
    from ..simulation.metrics import run_metrics
    from ..simulation.names import SAMPLE_PERIOD
    from ..simulation.request import SimulationRequest

    if scenario not in COMPARE_SCENARIOS:
        raise InputError(f"unknown scenario {scenario!r}; valid: {', '.join(COMPARE_SCENARIOS)}")
    request = SimulationRequest(
        plant, scenario, "gain", config, axis=axis, duration=duration, seed=seed, control=False
    )
    run = simulate_run(request, scenario, controlled=False)
    t = run["time"]
    end = float(t[-1] - t[0])
    metrics = run_metrics(run)
    onset = metrics.onset_s
    # the true port (force and velocity without sensor delay or noise), as simulate reports it
    notes: tuple[str, ...] = (
        f"work by the human at the true handle port: {metrics.human_work_j:.4g} J",
    )
    calm: tuple[Segment, ...] = ()
    vibrating: tuple[Segment, ...] = ()
    if onset is None:
        calm = (Segment(0.0, end, "calm"),)
        notes += ("no vibration in this run: labelled calm throughout",)
    else:
        vibrating = (Segment(onset, end, "vibrating"),)
    v = run["measured_velocity"]
    name = f"{scenario} ({plant}, without controller, seed {seed})"
    return LabelledCase(
        name,
        t,
        v,
        run["measured_force"],
        v,
        calm,
        vibrating,
        SAMPLE_PERIOD,
        "measured_velocity",
        notes,
    )


def judged(
    t: np.ndarray, case: LabelledCase, alarm: np.ndarray, sample_period: float, grace: float
) -> dict[str, Any]:
    """:class:`~vibtool.baselines.report.Outcome`'s figures: ``alarm`` judged on the segments."""
    from ..tuning.verify import judge

    j = judge(t, alarm, on_log(case.segments, t, sample_period), sample_period, grace=grace)
    out: dict[str, Any] = {"segment_delays_s": j.delays_s}
    on, false = j.fractions()
    if case.vibrating:
        found, of = j.detected
        out.update(detected=found == of, delay_s=j.delays_s[0], vibrating_on_fraction=on)
    if case.calm:
        out.update(false_alarm_fraction=false, false_alarms=j.false_alarms)
    return out


def passivity_details(result: PassivityResult) -> dict[str, float | None]:
    """What the report says about the energy at the port, beyond the alarm (times s from the start)."""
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


#: Samples timed one call at a time (a pure-Python loop per observer; enough for a stable figure).
STREAM_TIMING_SAMPLES = 5000
#: Timings are the best of this many runs.
REPEATS = 3

#: How to time an observer one sample at a time: a factory of its ``update``, and its inputs.
Streamer = tuple[Callable[[], Callable[..., object]], Sequence[np.ndarray]]


def best_time(func: Callable[[], object], repeats: int) -> float:
    """The shortest wall time (s) of ``repeats`` calls of ``func``."""
    best = math.inf
    for _ in range(repeats):
        start = _time.perf_counter()
        func()
        best = min(best, _time.perf_counter() - start)
    return best


def _stream_loop(make: Callable[[], Callable[..., object]], columns: list[list[float]]) -> None:
    # a fresh observer fed one sample per call, from Python floats as a caller would
    update = make()
    for args in zip(*columns, strict=True):
        update(*args)


def observer_costs(
    samples: int,
    runners: Mapping[str, Callable[[], object]],
    streamers: Mapping[str, Streamer],
    repeats: int = REPEATS,
    stream_samples: int = STREAM_TIMING_SAMPLES,
) -> tuple[dict[str, float], dict[str, float]]:
    """Offline ns/sample and streaming us/sample of each observer, measured now, back to back."""
    offline = {name: best_time(run, repeats) / samples * 1e9 for name, run in runners.items()}
    stream = {}
    for name, (make, columns) in streamers.items():
        cols = [c[:stream_samples].tolist() for c in columns]
        m = len(cols[0])
        stream[name] = best_time(partial(_stream_loop, make, cols), repeats) / m * 1e6
    return offline, stream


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
    """Run the three observers on ``case`` (passivity only with a port), judge and time them."""
    from ..observer.offline import check_samples, observe
    from ..observer.streaming import StreamingObserver
    from ..observer.windows import sample_period
    from ..tuning.verify import grace_period
    from .passivity import DEFAULT_VELOCITY_FLOOR, StreamingPassivity, passivity_observer
    from .spectral import StreamingSpectral, spectral_observer

    t, y = check_samples(case.time, case.signal)
    ts = case.sample_period or sample_period(t)
    floor = DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor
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
    # how long each observer's memory of what came before may keep its alarm on
    graces = {"time": grace_period(config), "spectral": spectral.window_samples * ts}
    offline, stream = observer_costs(t.size, runners, streamers, repeats, stream_samples)
    rules = {
        "time": "eta < 1",
        "passivity": "E < 0",
        "spectral": f"index > {spectral.threshold:.4g}",
    }
    outcomes = []
    for name in rules:  # the report's order
        if name not in alarms:
            reason = "needs --force-column and --velocity-column"
            outcomes.append(Outcome(name, rules[name], ran=False, reason=reason))
            continue
        outcomes.append(
            Outcome(
                name,
                rules[name],
                **judged(t, case, alarms[name], ts, graces.get(name, 0.0)),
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
    unit: str | None = None,
    **options: Any,
) -> CompareReport:
    """Compare the three observers on a log with labelled segments, a case per watched signal.

    The time-domain and spectral observers watch ``request.signal``, or each of
    ``signals`` (by default the ``velocity`` column); the passivity observer needs
    ``force`` and ``velocity`` (not run without them), interpolated onto a watched
    signal's times when they are other topics (:func:`vibtool.analysis.inputs.align_signals`). The
    log is read once; each case is the one a compare of that signal alone gives.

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
        (:func:`vibtool.analysis.offline.expand_signals`).
    force, velocity : str, optional
        The port's force and velocity columns (names or 1-based positions).
    calm, vibrating : sequence of Segment or str
        Segments, or ``T0:T1`` texts (seconds, the log's times).
    unit : str, optional
        The watched signal's unit where its column names none.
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
    from ..analysis.offline import expand_signals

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
    cases = [_labelled(got, request, calm_segments, vibrating_segments, unit) for got in read]
    return CompareReport(tuple(compare_case(case, config, spectral, **options) for case in cases))


def compare_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    config: ObserverConfig,
    spectral: SpectralConfig,
    **options: Any,
) -> CompareReport:
    """:func:`compare_log` on every log of a labels table, each read once: their cases in order.

    ``options`` are those of :func:`compare_log` but the segments (``signals``,
    ``force``, ``velocity``, ``velocity_floor``, ``repeats``, ``stream_samples``).
    """
    cases: list[CaseResult] = []
    for lab in labels:
        calm = [s for s in lab.segments if s.kind == "calm"]
        vibrating = [s for s in lab.segments if s.kind == "vibrating"]
        done = compare_log(
            lab.path, request, config, spectral, calm=calm, vibrating=vibrating, **options
        )
        cases += done.cases
    return CompareReport(tuple(cases))


def _read_several(
    source: str | Path, request: SignalRequest, names: Sequence[str | None], port: dict[str, Any]
) -> list[dict[str, Any]]:
    """Each watched signal with the port's force and velocity on its times; the log read once."""
    from ..analysis.inputs import align_signals, read_columns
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
    unit: str | None,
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
        signal_unit=s.unit or unit,
        notes=tuple(dict.fromkeys(n for sig in signals.values() for n in sig.notes)),
    )
    if not case.segments:
        raise InputError(
            f"compare needs labelled segments: {arg('calm', 'T0:T1')} and/or "
            f"{arg('vibrating', 'T2:T3')} (seconds, the log's times), "
            f"or {arg('scenario')}"
        )
    from ..observer.windows import sample_period

    # checked as analyze and tune check them; judged and reported in the log's times
    on_log(case.segments, case.time, case.sample_period or sample_period(case.time))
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
        Each one of :data:`COMPARE_SCENARIOS`.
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
