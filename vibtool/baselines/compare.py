"""``vibtool compare``: the paper's observer beside the two baselines, on the same data.

For each labelled case (a log with ``--calm``/``--vibrating`` segments, or a
closed-loop simulation) the three observers run on the same samples, and each
is judged by its own alarm rule:

* ``time`` (the paper's observer, :func:`vibtool.observe`): alarm while
  ``eta < 1``, i.e. the rate-limited index is above ``V_min``;
* ``passivity`` (:func:`vibtool.passivity.passivity_observer`): alarm while
  ``E < 0`` (the passivity controller would then apply ``alpha > 0``);
* ``spectral`` (:func:`vibtool.spectral.spectral_observer`): alarm while the
  smoothed index is above :attr:`SpectralConfig.threshold` (default 0.01
  signal units, i.e. m/s for a velocity).

On a vibrating segment an observer *detects* if its alarm is on at any sample
of it, and its *delay* is the time from the segment's start to the first such
sample (0 if the alarm was already on); ``vibrating_on_fraction`` is the share
of the vibrating time with the alarm on (an alarm that flickers on once would
not stop a vibration). On a calm segment every sample with
the alarm on is a *false alarm*: the report gives their share of the calm time
and the number of times the alarm came on. The cost per sample of each
observer is measured in the same run, offline (whole arrays) and streaming
(one sample per call), best of a few repeats, with ratios to the time-domain
observer.

Simulated cases (``--scenario``) are runs without the controller (``eta`` held
at 1, so a vibration persists), labelled from the true velocity: vibrating
from the simulation's vibration onset (running RMS above 1 Hz beyond 0.01 m/s,
:func:`vibtool.simulation.run_metrics`) to the end, calm throughout if it never
starts. The time-domain and spectral observers watch the measured velocity;
the passivity observer the measured force and measured velocity at the handle.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..observer.config import ObserverConfig
from ..series.timeseries import SignalRequest
from .spectral import SpectralConfig

__all__ = [
    "CaseResult",
    "CompareReport",
    "LabelledCase",
    "Outcome",
    "compare_case",
    "compare_log",
    "compare_scenarios",
    "parse_segment",
    "scenario_case",
]

COMPARE_SCENARIOS = ("free-move", "stiff-hold", "stiff-move")
#: Samples timed one call at a time (a pure-Python loop per observer; enough for a stable figure).
STREAM_TIMING_SAMPLES = 5000
REPEATS = 3

Segment = tuple[float, float]


def parse_segment(text: str, option: str = "--calm") -> Segment:
    """``"T0:T1"`` (seconds from the start of the log) as ``(T0, T1)``.

    Raises
    ------
    InputError
        If it is not two numbers with ``T0 < T1``.
    """
    try:
        a, b = (float(x) for x in str(text).split(":"))
    except ValueError:
        raise InputError(
            f"{option} {text!r}: give the segment as T0:T1, seconds from the "
            f"start of the log, e.g. 2.5:4"
        ) from None
    if not (math.isfinite(a) and math.isfinite(b) and 0.0 <= a < b):
        raise InputError(f"{option} {text!r}: need 0 <= T0 < T1")
    return a, b


@dataclass(frozen=True)
class LabelledCase:
    """Samples with segments of known behaviour.

    Attributes
    ----------
    name : str
    time : ndarray
        Sample times (s).
    signal : ndarray
        What the time-domain and spectral observers watch.
    force, velocity : ndarray or None
        The port's force and velocity for the passivity observer.
    calm, vibrating : tuple of (float, float)
        Segments in seconds from the first sample.
    sample_period : float or None
        ``T_s`` when known (a rate); None: the median step.
    signal_name : str
    notes : tuple of str
    """

    name: str
    time: np.ndarray
    signal: np.ndarray
    force: np.ndarray | None
    velocity: np.ndarray | None
    calm: tuple[Segment, ...]
    vibrating: tuple[Segment, ...]
    sample_period: float | None = None
    signal_name: str = "value"
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Outcome:
    """How one observer did on one case (times in s; costs in ns and us per sample).

    ``detected``, ``delay_s`` and ``vibrating_on_fraction`` are None without a
    vibrating segment; ``false_alarm_fraction`` and ``false_alarms`` without a
    calm one. ``offline_ratio`` and ``stream_ratio`` divide by the time-domain
    observer's cost in the same run. ``details`` (passivity only):
    ``final_energy_j``, ``min_energy_j``, ``min_energy_time_s``,
    ``first_negative_s`` (s from the start, None if ``E`` never went below 0)
    and ``max_alpha_n_s_per_m``.
    """

    observer: str
    rule: str
    ran: bool = True
    reason: str | None = None
    detected: bool | None = None
    delay_s: float | None = None
    vibrating_on_fraction: float | None = None
    segment_delays_s: tuple[float | None, ...] = ()
    false_alarm_fraction: float | None = None
    false_alarms: int | None = None
    offline_ns: float | None = None
    stream_us: float | None = None
    offline_ratio: float | None = None
    stream_ratio: float | None = None
    details: dict[str, float | None] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        data = dict(self.__dict__)
        data["segment_delays_s"] = list(self.segment_delays_s)
        return data


@dataclass(frozen=True)
class CaseResult:
    """The three outcomes on one case."""

    case: LabelledCase
    outcomes: tuple[Outcome, ...]
    rate_hz: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        c = self.case
        return {
            "case": c.name,
            "samples": int(c.time.size),
            "rate_hz": self.rate_hz,
            "signal": c.signal_name,
            "calm": [list(s) for s in c.calm],
            "vibrating": [list(s) for s in c.vibrating],
            "notes": list(c.notes),
            "observers": [o.to_dict() for o in self.outcomes],
        }


def _fmt(value: float | None, spec: str, missing: str = "-") -> str:
    return missing if value is None else format(value, spec)


_HEADER = (
    f"{'observer':<10}{'alarm rule':<18}{'detects':<9}{'delay s':>9}"
    f"{'vib. on':>9}{'calm on':>9}{'alarms':>8}{'offline ns':>12}{'x time':>8}"
    f"{'stream us':>11}{'x time':>8}"
)


def _row(o: Outcome) -> str:
    if not o.ran:
        return f"{o.observer:<10}{o.rule:<18}not run: {o.reason}"
    detects = "-" if o.detected is None else ("yes" if o.detected else "no")
    return (
        f"{o.observer:<10}{o.rule:<18}{detects:<9}{_fmt(o.delay_s, '.3f'):>9}"
        f"{_percent(o.vibrating_on_fraction):>9}{_percent(o.false_alarm_fraction):>9}"
        f"{_fmt(o.false_alarms, 'd'):>8}{_fmt(o.offline_ns, '.0f'):>12}"
        f"{_fmt(o.offline_ratio, '.2f'):>8}{_fmt(o.stream_us, '.2f'):>11}"
        f"{_fmt(o.stream_ratio, '.2f'):>8}"
    )


def _percent(fraction: float | None) -> str:
    return "-" if fraction is None else f"{100.0 * fraction:.1f}%"


def _segments(label: str, segments: tuple[Segment, ...]) -> str:
    return f"{label} " + ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in segments)


@dataclass(frozen=True)
class CompareReport:
    """All cases of a ``compare`` run."""

    cases: tuple[CaseResult, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"cases": [c.to_dict() for c in self.cases]}

    def to_text(self) -> str:
        """A table per case, for a terminal."""
        lines: list[str] = []
        for res in self.cases:
            c = res.case
            labels = [
                _segments(n, s) for n, s in (("calm", c.calm), ("vibrating", c.vibrating)) if s
            ]
            lines += [
                f"case {c.name}: {c.time.size} samples at {res.rate_hz:.6g} Hz, signal "
                f"{c.signal_name}; {'; '.join(labels)}",
                _HEADER,
            ]
            lines += [_row(o) for o in res.outcomes]
            po = next(o for o in res.outcomes if o.observer == "passivity")
            if po.ran:
                d = po.details
                lines.append(
                    f"passivity at the port: final energy {d['final_energy_j']:.4g} J, "
                    f"lowest {d['min_energy_j']:.4g} J at t = {d['min_energy_time_s']:.3f}"
                    f" s (into the robot positive)"
                )
            lines += [f"note: {n}" for n in c.notes]
            lines.append("")
        return "\n".join(lines)


# --------------------------------------------------------------------------- judging


def _masks(rel: np.ndarray, segments: tuple[Segment, ...]) -> list[np.ndarray]:
    return [(rel >= a) & (rel <= b) for a, b in segments]


def _judge(rel: np.ndarray, alarm: np.ndarray, case: LabelledCase) -> dict[str, Any]:
    """Detection and delay on vibrating segments; false-alarm share and count on calm ones."""
    delays: list[float | None] = []
    for (a, _), mask in zip(case.vibrating, _masks(rel, case.vibrating), strict=True):
        hits = np.flatnonzero(alarm & mask)
        delays.append(float(rel[hits[0]] - a) if hits.size else None)
    out: dict[str, Any] = {"segment_delays_s": tuple(delays)}
    if delays:
        out["detected"] = any(d is not None for d in delays)
        out["delay_s"] = delays[0]
        # an alarm that flickers on once is not one that would stop a vibration: say how long
        vib = np.any(_masks(rel, case.vibrating), axis=0)
        out["vibrating_on_fraction"] = float(
            np.count_nonzero(alarm & vib) / max(np.count_nonzero(vib), 1)
        )
    if case.calm:
        calm = np.any(_masks(rel, case.calm), axis=0)
        on = alarm & calm
        starts = on & ~np.concatenate(([False], on[:-1]))  # alarm comes on (or is on at start)
        out["false_alarm_fraction"] = float(np.count_nonzero(on) / max(np.count_nonzero(calm), 1))
        out["false_alarms"] = int(np.count_nonzero(starts))
    return out


def _best(func, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        start = _time.perf_counter()
        func()
        best = min(best, _time.perf_counter() - start)
    return best


def _stream_loop(update, *columns: list[float]) -> None:
    for args in zip(*columns, strict=True):
        update(*args)


def _costs(case: LabelledCase, runners: dict, streamers: dict, repeats: int, n_stream: int):
    """Offline ns/sample and streaming us/sample of each observer, measured now, back to back."""
    n = case.time.size
    offline = {name: _best(run, repeats) / n * 1e9 for name, run in runners.items()}
    stream = {}
    for name, (make, columns) in streamers.items():
        cols = [c[:n_stream].tolist() for c in columns]
        m = len(cols[0])
        stream[name] = (
            _best(lambda make=make, cols=cols: _stream_loop(make(), *cols), repeats) / m * 1e6
        )
    return offline, stream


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
    """
    from ..observer.offline import check_samples, observe
    from ..observer.streaming import StreamingObserver
    from ..observer.windows import sample_period
    from .passivity import (
        DEFAULT_VELOCITY_FLOOR,
        StreamingPassivity,
        passivity_observer,
    )
    from .spectral import StreamingSpectral, spectral_observer

    t, y = check_samples(case.time, case.signal)
    ts = case.sample_period or sample_period(t)
    floor = DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor
    rel = t - t[0]
    observe(t[:1000], y[:1000], config, sample_period=ts)  # load the compiled kernel first
    results = {
        "time": observe(t, y, config, sample_period=ts),
        "spectral": spectral_observer(t, y, spectral, sample_period=ts),
    }
    runners = {
        "time": lambda: observe(t, y, config, sample_period=ts),
        "spectral": lambda: spectral_observer(t, y, spectral, sample_period=ts),
    }
    streamers: dict[str, tuple] = {
        "time": (lambda: StreamingObserver(config, ts).update, (t, y)),
        "spectral": (lambda: StreamingSpectral(spectral, ts).update, (y,)),
    }
    alarms = {"time": results["time"].eta < 1.0, "spectral": results["spectral"].detected}
    have_port = case.force is not None and case.velocity is not None
    if have_port:
        f, v = np.asarray(case.force, float), np.asarray(case.velocity, float)
        po = passivity_observer(t, f, v, sample_period=ts, velocity_floor=floor)
        results["passivity"] = po
        alarms["passivity"] = po.active
        runners["passivity"] = lambda: passivity_observer(
            t, f, v, sample_period=ts, velocity_floor=floor
        )
        streamers["passivity"] = (lambda: StreamingPassivity(ts, floor).update, (f, v))
    offline, stream = _costs(case, runners, streamers, repeats, stream_samples)
    rules = {
        "time": "eta < 1",
        "passivity": "E < 0",
        "spectral": f"index > {spectral.threshold:.4g}",
    }
    outcomes = []
    for name in ("time", "passivity", "spectral"):
        if name not in alarms:
            outcomes.append(
                Outcome(
                    name,
                    rules[name],
                    ran=False,
                    reason="needs --force-column and --velocity-column",
                )
            )
            continue
        details = _passivity_details(results[name]) if name == "passivity" else {}
        outcomes.append(
            Outcome(
                name,
                rules[name],
                **_judge(rel, alarms[name], case),
                offline_ns=offline[name],
                stream_us=stream[name],
                offline_ratio=offline[name] / offline["time"],
                stream_ratio=stream[name] / stream["time"],
                details=details,
            )
        )
    return CaseResult(case, tuple(outcomes), 1.0 / ts)


def _passivity_details(po) -> dict[str, float | None]:
    low = int(np.argmin(po.energy))
    active = po.active
    return {
        "final_energy_j": float(po.energy[-1]),
        "min_energy_j": float(po.energy[low]),
        "min_energy_time_s": float(po.time[low] - po.time[0]),
        "first_negative_s": float(po.time[int(np.argmax(active))] - po.time[0])
        if active.any()
        else None,
        "max_alpha_n_s_per_m": float(po.alpha.max()),
    }


# --------------------------------------------------------------------------- cases


def _check_segments(case: LabelledCase) -> None:
    end = float(case.time[-1] - case.time[0])
    labelled = [("--calm", s) for s in case.calm] + [("--vibrating", s) for s in case.vibrating]
    if not labelled:
        raise InputError(
            "compare needs labelled segments: --calm T0:T1 and/or --vibrating "
            "T2:T3 (seconds from the start of the log), or --scenario"
        )
    for option, (a, b) in labelled:
        if b > end:
            raise InputError(f"{option} {a:g}:{b:g} ends after the log, which lasts {end:.6g} s")
    ordered = sorted(labelled, key=lambda item: item[1])
    for (o1, (a1, b1)), (o2, (a2, b2)) in zip(ordered, ordered[1:]):
        if a2 < b1:
            raise InputError(f"{o1} {a1:g}:{b1:g} and {o2} {a2:g}:{b2:g} overlap")


def compare_log(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    force: str | None = None,
    velocity: str | None = None,
    calm: tuple[Segment, ...] = (),
    vibrating: tuple[Segment, ...] = (),
    **options: Any,
) -> CompareReport:
    """Compare the three observers on a log with labelled segments.

    The time-domain and spectral observers watch ``request.signal`` (by default
    the ``velocity`` column when one is given); the passivity observer needs
    ``force`` and ``velocity`` and is reported as not run without them.
    ``options`` go to :func:`compare_case`.

    Raises
    ------
    InputError
        On missing columns, no segments, segments outside the log or overlapping.
    DataError
        If the columns do not share their times.
    """
    import dataclasses

    from ..analysis.run import _rate_period, read_columns

    if request.signal is None and velocity:
        request = dataclasses.replace(request, signal=velocity)
    columns = {"--signal": request.signal}
    if force and velocity:
        columns |= {"--force-column": force, "--velocity-column": velocity}
    signals = read_columns(source, request, columns)
    s = signals["--signal"]
    port = (
        (signals["--force-column"].value, signals["--velocity-column"].value)
        if "--force-column" in signals
        else (None, None)
    )
    notes = tuple(dict.fromkeys(n for sig in signals.values() for n in sig.notes))
    case = LabelledCase(
        s.source,
        s.time,
        s.value,
        *port,
        tuple(calm),
        tuple(vibrating),
        _rate_period(request, s.time_name),
        s.name,
        notes,
    )
    _check_segments(case)
    return CompareReport((compare_case(case, config, spectral, **options),))


def scenario_case(
    scenario: str,
    plant: str,
    config: ObserverConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    axis: str = "y",
) -> LabelledCase:
    """A closed-loop simulation without the controller, labelled from its true velocity.

    Raises
    ------
    ConfigError
        For an unknown plant or scenario.
    """
    from ..simulation.plants import TIME_STEP
    from ..simulation.run import SimulationRequest, run_metrics, simulate_run

    if scenario not in COMPARE_SCENARIOS:
        raise InputError(f"unknown scenario {scenario!r}; valid: {', '.join(COMPARE_SCENARIOS)}")
    request = SimulationRequest(
        plant=plant,
        scenario=scenario,
        strategy="gain",
        config=config,
        axis=axis,
        duration=duration,
        seed=seed,
        control=False,
    )
    run = simulate_run(request, scenario, controlled=False)
    t = run["time"]
    end = float(t[-1] - t[0])
    metrics = run_metrics(run)
    onset = metrics.onset_s
    # the true port (force and velocity without sensor delay or noise), as simulate reports it
    notes = (f"work by the human at the true handle port: {metrics.human_work_j:.4g} J",)
    if onset is None:
        calm, vib = ((0.0, end),), ()
        notes += ("no vibration in this run: labelled calm throughout",)
    else:
        calm, vib = (), ((onset, end),)
    return LabelledCase(
        f"{scenario} ({plant}, without controller, seed {seed})",
        t,
        run["measured_velocity"],
        run["measured_force"],
        run["measured_velocity"],
        calm,
        vib,
        TIME_STEP,
        "measured_velocity",
        notes,
    )


def compare_scenarios(
    scenarios: tuple[str, ...],
    plant: str,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    **options: Any,
) -> CompareReport:
    """Compare the three observers on simulated, labelled runs (see the module text)."""
    cases = [scenario_case(s, plant, config, seed=seed, duration=duration) for s in scenarios]
    return CompareReport(tuple(compare_case(c, config, spectral, **options) for c in cases))
