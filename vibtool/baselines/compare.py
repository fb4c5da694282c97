"""``vibtool compare``: the paper's observer beside the two baselines (docs/baselines.md)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, arg
from ..observer.config import ObserverConfig
from ..series import segments
from ..series.request import SignalRequest
from ..series.segments import Labelled, Segment, on_log
from .spectral import SpectralConfig

if TYPE_CHECKING:
    from .passivity import PassivityResult

__all__ = ["CompareReport", "compare_labels", "compare_log", "compare_scenarios"]


@dataclass(frozen=True)
class LabelledCase:
    """Samples with segments of known behaviour; the port (force, velocity) may be None."""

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
    signal_unit: str | None = None

    @property
    def segments(self) -> tuple[Segment, ...]:
        """The calm segments, then the vibrating ones."""
        return (*self.calm, *self.vibrating)


@dataclass(frozen=True)
class Outcome:
    """How one observer did on one case (s); figures of a kind of segment not given are None."""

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
    details: dict[str, float | None] = field(default_factory=dict)


@dataclass(frozen=True)
class CaseResult:
    """The three outcomes on one case (time, passivity, spectral) and the rate all three used."""

    case: LabelledCase
    outcomes: tuple[Outcome, ...]
    rate_hz: float

    def to_dict(self) -> dict[str, Any]:
        c = self.case
        return {
            "case": c.name,
            "samples": int(c.time.size),
            "rate_hz": self.rate_hz,
            "signal": c.signal_name,
            "unit": c.signal_unit,
            "calm": [[s.start, s.end] for s in c.calm],
            "vibrating": [[s.start, s.end] for s in c.vibrating],
            "notes": list(c.notes),
            "observers": [dataclasses.asdict(o) for o in self.outcomes],
        }


def _fmt(value: float | None, spec: str, missing: str = "-") -> str:
    return missing if value is None else format(value, spec)


_HEADER = (
    f"{'observer':<10}{'alarm rule':<18}{'detects':<9}{'delay s':>9}"
    f"{'vib. on':>9}{'calm on':>9}{'alarms':>8}"
)


def _row(o: Outcome) -> str:
    if not o.ran:
        return f"{o.observer:<10}{o.rule:<18}not run: {o.reason}"
    detects = "-" if o.detected is None else ("yes" if o.detected else "no")
    return (
        f"{o.observer:<10}{o.rule:<18}{detects:<9}{_fmt(o.delay_s, '.3f'):>9}"
        f"{_percent(o.vibrating_on_fraction):>9}{_percent(o.false_alarm_fraction):>9}"
        f"{_fmt(o.false_alarms, 'd'):>8}"
    )


def _percent(fraction: float | None) -> str:
    return "-" if fraction is None else f"{100.0 * fraction:.1f}%"


def _spans(label: str, segments: tuple[Segment, ...]) -> str:
    return f"{label} " + ", ".join(f"{s.start:.3f}-{s.end:.3f} s" for s in segments)


@dataclass(frozen=True)
class CompareReport:
    """All cases of a ``compare`` run."""

    cases: tuple[CaseResult, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {"cases": [c.to_dict() for c in self.cases]}

    def problems(self) -> list[str]:
        """Where the time-domain observer false-alarms on calm or misses a vibrating segment."""
        said = []
        for res in self.cases:
            o = next(o for o in res.outcomes if o.observer == "time")
            if o.false_alarms:
                said.append(f"{res.case.name}: {o.false_alarms} false alarms on calm segments")
            if o.detected is False:
                said.append(f"{res.case.name}: a vibrating segment not detected")
        return said

    def to_text(self) -> str:
        """A table per case, for a terminal."""
        lines: list[str] = []
        for res in self.cases:
            c = res.case
            labels = [_spans(n, s) for n, s in (("calm", c.calm), ("vibrating", c.vibrating)) if s]
            lines += [
                f"case {c.name}: {c.time.size} samples at {res.rate_hz:.6g} Hz, signal "
                f"{c.signal_name}{f' ({c.signal_unit})' if c.signal_unit else ''}; "
                f"{'; '.join(labels)}",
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


def scenario_case(
    scenario: str,
    plant: str,
    config: ObserverConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
) -> LabelledCase:
    """A closed-loop run without the controller: vibrating from its onset, else calm throughout."""
    from ..simulation.engine import simulate_run
    from ..simulation.names import CLOSED_LOOP_SCENARIOS, SAMPLE_PERIOD
    from ..simulation.report import run_metrics
    from ..simulation.request import SimulationRequest

    if scenario not in CLOSED_LOOP_SCENARIOS:
        valid = ", ".join(CLOSED_LOOP_SCENARIOS)
        raise InputError(f"unknown scenario {scenario!r}; valid: {valid}")
    request = SimulationRequest(
        plant, scenario, "gain", config, duration=duration, seed=seed, control=False
    )
    run = simulate_run(request, scenario, controlled=False)
    t, v = run["time"], run["measured_velocity"]
    end = float(t[-1] - t[0])
    metrics = run_metrics(run)
    # the true port (force and velocity without sensor delay or noise), as simulate reports it
    notes: tuple[str, ...] = (
        f"work by the human at the true handle port: {metrics.human_work_j:.4g} J",
    )
    calm: tuple[Segment, ...] = ()
    vibrating: tuple[Segment, ...] = ()
    if metrics.onset_s is None:
        calm = (Segment(0.0, end, "calm"),)
        notes += ("no vibration in this run: labelled calm throughout",)
    else:
        vibrating = (Segment(metrics.onset_s, end, "vibrating"),)
    name = f"{scenario} ({plant}, without controller, seed {seed})"
    f = run["measured_force"]
    return LabelledCase(
        name, t, v, f, v, calm, vibrating, SAMPLE_PERIOD, "measured_velocity", notes
    )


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


def _segments(given: Sequence[Segment | str], kind: str) -> tuple[Segment, ...]:
    return tuple(s if isinstance(s, Segment) else segments.parse_segment(s, kind) for s in given)


def compare_case(
    case: LabelledCase,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    velocity_floor: float | None = None,
) -> CaseResult:
    """Run the three observers on ``case`` (passivity only with a port) and judge them."""
    from ..observer.offline import check_samples, observe
    from ..observer.windows import sample_period
    from ..tuning.verify import grace_period, judge
    from .passivity import DEFAULT_VELOCITY_FLOOR, passivity_observer
    from .spectral import spectral_observer

    t, y = check_samples(case.time, case.signal)
    ts = case.sample_period or sample_period(t)
    segments = on_log(case.segments, t, ts)

    def judged(name: str, rule: str, alarm: np.ndarray, grace: float, **details: Any) -> Outcome:
        # grace: how long the observer's memory of what came before may keep its alarm on
        j = judge(t, alarm, segments, ts, grace=grace)
        (on, false), (found, of) = j.fractions(), j.detected
        out: dict[str, Any] = {"segment_delays_s": j.delays_s}
        if case.vibrating:
            out.update(detected=found == of, delay_s=j.delays_s[0], vibrating_on_fraction=on)
        if case.calm:
            out.update(false_alarm_fraction=false, false_alarms=j.false_alarms)
        return Outcome(name, rule, **out, details=details)

    run = observe(t, y, config, sample_period=ts)
    spec = spectral_observer(t, y, spectral, sample_period=ts)
    outcomes = [judged("time", "eta < 1", run.eta < 1.0, grace_period(config))]
    if case.force is None or case.velocity is None:
        reason = "needs --force-column and --velocity-column"
        outcomes.append(Outcome("passivity", "E < 0", ran=False, reason=reason))
    else:
        f, v = np.asarray(case.force, float), np.asarray(case.velocity, float)
        floor = DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor
        po = passivity_observer(t, f, v, sample_period=ts, velocity_floor=floor)
        outcomes.append(judged("passivity", "E < 0", po.active, 0.0, **passivity_details(po)))
    rule = f"index > {spectral.threshold:.4g}"
    outcomes.append(judged("spectral", rule, spec.detected, spectral.window_samples * ts))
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
    velocity_floor: float | None = None,
) -> CompareReport:
    """Compare the three observers on a log with labelled segments, a case per watched signal.

    The log is read once; the passivity observer's force and velocity are
    interpolated onto a watched signal's times when they are other topics.

    Parameters
    ----------
    source : str or Path
        The log, or ``"-"`` for standard input.
    request : SignalRequest
        The signal to watch (when ``signals`` is empty) and how to read it.
    config, spectral : ObserverConfig, SpectralConfig
        The time-domain and the frequency-domain observers' parameters.
    signals : sequence of str
        Names and patterns to watch, as ``analyze --signal`` takes them (by default
        the ``velocity`` column).
    force, velocity : str, optional
        The port's force and velocity columns (the passivity observer runs only with both).
    calm, vibrating : sequence of Segment or str
        Segments, or ``T0:T1`` texts (seconds, the log's times).
    unit : str, optional
        The watched signal's unit where its column names none.
    velocity_floor : float, optional
        The passivity controller's ``v_ε`` (m/s).

    Returns
    -------
    CompareReport
        One case per watched signal, in the order of ``signals``.

    Raises
    ------
    InputError
        On missing columns, a pattern that names nothing, or segments that are
        missing, unparseable, outside a signal's span or overlapping.
    DataError
        If the columns cannot be put on one time base.
    """
    from ..analysis.inputs import read_columns
    from ..analysis.offline import expand_signals

    calm_segments = _segments(calm, "calm")
    vibrating_segments = _segments(vibrating, "vibrating")
    if not calm_segments and not vibrating_segments:
        raise InputError(
            f"compare needs labelled segments: {arg('calm', 'T0:T1')} and/or "
            f"{arg('vibrating', 'T2:T3')} (seconds, the log's times), or {arg('scenario')}"
        )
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
    return CompareReport(
        tuple(compare_case(c, config, spectral, velocity_floor=velocity_floor) for c in cases)
    )


def compare_labels(
    labels: Sequence[Labelled],
    request: SignalRequest,
    config: ObserverConfig,
    spectral: SpectralConfig,
    **options: Any,
) -> CompareReport:
    """:func:`compare_log` on every log of a labels table, each read once: their cases in order."""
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
    """The case of one watched signal (with the port, if read)."""
    from ..analysis.inputs import given_period

    s = signals["signal"]
    have_port = "force" in signals
    return LabelledCase(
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


def compare_scenarios(
    scenarios: Sequence[str],
    plant: str,
    config: ObserverConfig,
    spectral: SpectralConfig,
    *,
    seed: int = 0,
    duration: float | None = None,
    velocity_floor: float | None = None,
) -> CompareReport:
    """Compare the three observers on simulated runs without the controller, one case each.

    Each is labelled vibrating from its vibration onset to the end, else calm throughout.

    Parameters
    ----------
    scenarios : sequence of str
        Each one of :data:`vibtool.simulation.names.CLOSED_LOOP_SCENARIOS`.
    plant : str
        The simulated plant.
    config, spectral : ObserverConfig, SpectralConfig
        The time-domain and the frequency-domain observers' parameters.
    seed : int
        Noise seed of every run.
    duration : float, optional
        Seconds per run; by default each scenario's own length.
    velocity_floor : float, optional
        The passivity controller's ``v_ε`` (m/s).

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
    return CompareReport(
        tuple(compare_case(c, config, spectral, velocity_floor=velocity_floor) for c in cases)
    )
