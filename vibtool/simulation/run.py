"""Closed-loop simulation: does a tuning suppress stiff-grip vibration and leave free motion alone?

A run puts the :class:`~vibtool.streaming.StreamingObserver` in the loop of a
plant from :mod:`vibtool.plants`: every 2 ms it sees the **measured velocity**
(the signal the paper's section 7 observes, and the one its presets are scaled
for), and its control ratio ``eta`` drives a strategy:

* ``gain`` (eq. 14, default): proportional gain and friction compensation times
  ``eta``; on the section-5 plant the PD controller blended from the first
  controller of section 5.3 (``eta = 1``) to the second (``eta = 0``);
* ``admittance`` (section 5.1.1): ``m`` and ``c`` from their low values
  (``eta = 1``) to ``ratio`` times them (``eta = 0``), as 18 to 180;
* ``damping`` (section 5.2): a damping force ``D (1 - eta) v`` added.

Each scenario runs twice on the same seeded noise, with the controller and with
``eta`` held at 1, so the two runs differ only by what the controller did.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError, DataError, InputError
from ..observer.config import ObserverConfig
from .plants import (
    CONTROLLER_1,
    CONTROLLER_2,
    PLANTS,
    TIME_STEP,
    AxisPlant,
    Gains,
    HumanArm,
    PDController,
    Section5Plant,
    Section5State,
    axis_plant,
    handle_force,
    initial_loop_state,
    loop_step,
    section5_step,
    sense,
    sensor_noise,
)

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = [
    "PLANT_NAMES",
    "SCENARIOS",
    "STRATEGIES",
    "TIMELINE_COLUMNS",
    "Comparison",
    "Criterion",
    "RunMetrics",
    "SimulationReport",
    "SimulationRequest",
    "SimulationRun",
    "Verdict",
    "axis_strategy",
    "check_outputs",
    "check_tuning",
    "default_arm",
    "force_profile",
    "high_pass",
    "intention",
    "run_metrics",
    "simulate",
    "simulate_run",
    "timeline_format",
    "write_outputs",
]

SCENARIOS = ("free-move", "stiff-hold", "stiff-move", "profile")
STRATEGIES = ("gain", "admittance", "damping")
PLANT_NAMES = (*PLANTS, "section5")
CLOSED_LOOP = ("free-move", "stiff-hold", "stiff-move")
#: Timeline columns: s, N, N, m/s, m/s, m/s, m, N, index units, index units, -.
TIMELINE_COLUMNS = (
    "time",
    "force",
    "measured_force",
    "desired_velocity",
    "velocity",
    "measured_velocity",
    "position",
    "actuator_force",
    "index_raw",
    "index",
    "eta",
)
DEFAULT_DURATION = {"free-move": 10.0, "stiff-hold": 10.0, "stiff-move": 6.0, "profile": 40.0}

#: Intended motion of free-move: back and forth at 0.4 Hz, 0.3 m/s peak (as Fig. 13).
FREE_FREQUENCY, FREE_SPEED = 0.4, 0.3
#: stiff-hold: the hand holds 1 mm from where the robot starts (a minimal perturbation).
HOLD_OFFSET = 0.001
#: stiff-move: the intended speed of Fig. 16, reached smoothly over 0.5 s.
MOVE_SPEED, MOVE_RAMP = 0.5, 0.5
#: Velocity content above this frequency is vibration, below it is the human's motion.
HUMAN_BAND_HZ = 1.0
#: A vibration whose 0.25 s running RMS exceeds this (m/s) has started / not stopped.
VIBRATION_THRESHOLD = 0.01
ENVELOPE_WINDOW = 0.25
#: Beyond this speed (m/s) the simulation has gone unstable, whatever the plant.
VELOCITY_BOUND = 100.0
#: --check limits: stiff-hold amplitude ratio, free-move tracking change.
MAX_AMPLITUDE_RATIO = 0.2
MAX_TRACKING_CHANGE = 0.01


def default_arm(plant: str, scenario: str) -> HumanArm:
    """The operator's arm for a scenario: relaxed for free motion, stiff otherwise.

    Values and sources are in docs/simulate.md: hand mass 0.8 kg; relaxed arm
    300 N/m, 15 N s/m, 0.1 N tremor; stiff arm 5000 N/m with damping 150 N s/m
    on the slider and 100 N s/m on the IAD, 0.5 N tremor.
    """
    if scenario == "free-move":
        return HumanArm(mass=0.8, stiffness=300.0, damping=15.0, tremor=0.1)
    damping = 100.0 if plant == "iad" else 150.0
    return HumanArm(mass=0.8, stiffness=5000.0, damping=damping, tremor=0.5)


def _smoothstep(t: np.ndarray, t1: float) -> np.ndarray:
    s = np.clip(t / t1, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def intention(scenario: str, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(position, velocity)`` the arm pulls toward in a closed-loop scenario, m and m/s."""
    if scenario == "stiff-hold":
        return np.full_like(time, HOLD_OFFSET), np.zeros_like(time)
    if scenario == "free-move":
        # faded in over 2 s: a person starts a motion smoothly
        w = 2.0 * math.pi * FREE_FREQUENCY
        velocity = FREE_SPEED * np.sin(w * time) * _smoothstep(time, 2.0)
    else:
        velocity = MOVE_SPEED * _smoothstep(time, MOVE_RAMP)
    position = np.concatenate(([0.0], np.cumsum(velocity[:-1]) * TIME_STEP))
    return position, velocity


def force_profile(time: np.ndarray) -> np.ndarray:
    """The open-loop force input of Fig. 8, N.

    Low-frequency sine 0-13 s (20 N at 0.25 Hz), constant 10 N 13-20 s,
    high-frequency sine 20-30 s (20 N at 8 Hz about 10 N), constant 10 N after. The paper
    gives the shape, not the numbers; these are chosen (docs/simulate.md).
    """
    low = 20.0 * np.sin(2.0 * math.pi * 0.25 * time)
    high = 10.0 + 20.0 * np.sin(2.0 * math.pi * 8.0 * (time - 20.0))
    return np.select([time < 13.0, time < 20.0, time < 30.0], [low, 10.0, high], 10.0)


# -- strategies ------------------------------------------------------------------------


def _blend(eta: float, at_one: float, at_zero: float) -> float:
    return at_zero + eta * (at_one - at_zero)


def axis_strategy(strategy: str, plant: AxisPlant, ratio: float) -> Callable[[float], Gains]:
    """``eta -> Gains`` for an axis plant."""
    m, c = plant.mass, plant.damping
    if strategy == "gain":
        return lambda eta: Gains(m, c, eta, 0.0)
    if strategy == "admittance":
        return lambda eta: Gains(_blend(eta, m, ratio * m), _blend(eta, c, ratio * c), 1.0, 0.0)
    if strategy == "damping":
        return lambda eta: Gains(m, c, 1.0, 1.0 - eta)
    raise _unknown("strategy", strategy, STRATEGIES)


def _unknown(what: str, value: str, valid: tuple[str, ...]) -> ConfigError:
    return ConfigError(f"unknown {what} {value!r}; valid {what}s: {', '.join(valid)}")


# -- runs ------------------------------------------------------------------------------


@dataclass(frozen=True)
class SimulationRun:
    """One simulated run: a timeline and what produced it.

    ``columns`` holds :data:`TIMELINE_COLUMNS`, one value per 2 ms step (SI:
    s, N, m/s, m; index units; ``eta`` dimensionless, the ratio applied, 1
    throughout when ``controlled`` is false while ``index`` still shows what the
    observer saw). ``held_eta`` is the ratio applied without the controller
    (None with it).
    """

    plant: str
    scenario: str
    strategy: str
    controlled: bool
    config: ObserverConfig
    columns: Mapping[str, np.ndarray]
    held_eta: float | None = 1.0

    def __len__(self) -> int:
        return int(self.columns["time"].shape[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def to_frame(self) -> pd.DataFrame:
        """The timeline as a DataFrame with :data:`TIMELINE_COLUMNS`."""
        import pandas as pd

        return pd.DataFrame({name: self.columns[name] for name in TIMELINE_COLUMNS})


def _unstable(k: int, dt: float, state: Mapping[str, float]) -> DataError:
    shown = ", ".join(f"{name} = {value!r}" for name, value in state.items())
    return DataError(
        f"the simulation went unstable at step {k} (t = {k * dt:.3f} s): {shown}; "
        f"check the plant parameters (a force limit bounds a vibration, none lets it grow)"
    )


def _run_axis(
    plant: AxisPlant,
    arm: HumanArm,
    scenario: str,
    gains_of: Callable[[float], Gains],
    config: ObserverConfig,
    held_eta: float | None,
    steps: int,
    seed: int | None,
) -> dict[str, np.ndarray]:
    """The closed loop of one axis with the observer in it, step by step.

    ``held_eta`` None applies the observer's ``eta``; a number is applied instead
    (the observer still runs, so ``index`` shows what it saw).
    """
    from ..observer.streaming import StreamingObserver

    dt = plant.time_step
    time = np.arange(steps) * dt
    f_noise, v_noise, tremor = sensor_noise(plant, arm, steps, seed)
    if scenario == "profile":
        targets = (np.zeros(steps), np.zeros(steps))
        tremor = force_profile(time)  # the whole applied force; the arm is absent
    else:
        targets = intention(scenario, time)
    obs = StreamingObserver(config, dt)
    state = initial_loop_state(plant)
    rows: list[tuple[float, ...]] = []
    append = rows.append
    for k, t, xr, vr, mus, fn, vn in zip(
        range(steps),
        time.tolist(),
        *map(np.ndarray.tolist, (targets[0], targets[1], tremor, f_noise, v_noise)),
        strict=True,
    ):
        f = handle_force(arm, state.axis, xr, vr, mus)
        measured = sense(state, f, fn, vn)
        raw, index, eta = obs.update(t, measured[1])
        if held_eta is not None:
            eta = held_eta
        new, applied = loop_step(plant, arm, state, f, measured, gains_of(eta), (xr, vr), mus)
        axis = state.axis
        append(
            (
                t,
                f,
                measured[0],
                new.desired_velocity,
                axis.velocity,
                measured[1],
                axis.position,
                applied,
                raw,
                index,
                eta,
            )
        )
        if not abs(new.axis.velocity) < VELOCITY_BOUND:
            raise _unstable(
                k,
                dt,
                {
                    "velocity": new.axis.velocity,
                    "position": new.axis.position,
                    "desired_velocity": new.desired_velocity,
                    "actuator_force": applied,
                },
            )
        state = new
    return dict(zip(TIMELINE_COLUMNS, np.array(rows).T, strict=True))


def _section5_gains(
    strategy: str, plant: Section5Plant, ratio: float
) -> Callable[[float], tuple[PDController, float, float, float]]:
    """``eta -> (controller, m, c, added damping)`` for the Fig. 7 plant."""
    m, c = plant.mass, plant.damping
    if strategy == "gain":
        return lambda eta: (CONTROLLER_1.blend(CONTROLLER_2, eta), m, c, 0.0)
    if strategy == "admittance":
        return lambda eta: (CONTROLLER_1, _blend(eta, m, ratio * m), _blend(eta, c, ratio * c), 0.0)
    if strategy == "damping":
        return lambda eta: (CONTROLLER_1, m, c, plant.added_damping * (1.0 - eta))
    raise _unknown("strategy", strategy, STRATEGIES)


def _run_section5(
    plant: Section5Plant,
    strategy: str,
    ratio: float,
    config: ObserverConfig,
    held_eta: float | None,
    steps: int,
) -> dict[str, np.ndarray]:
    """Fig. 7 driven by the force profile of Fig. 8 (noise-free, as the paper's section 5)."""
    from ..observer.streaming import StreamingObserver

    dt = plant.time_step
    time = np.arange(steps) * dt
    forces = force_profile(time)
    gains_of = _section5_gains(strategy, plant, ratio)
    obs = StreamingObserver(config, dt)
    state, x = Section5State(), 0.0
    rows: list[tuple[float, ...]] = []
    for k, (t, f) in enumerate(zip(time.tolist(), forces.tolist(), strict=True)):
        raw, index, eta = obs.update(t, state.velocity)
        if held_eta is not None:
            eta = held_eta
        controller, m, c, added = gains_of(eta)
        new = section5_step(plant, state, f, controller, m, c, added)
        # force on the robot over the step: inertia times acceleration plus its damping
        robot = plant.robot_inertia * (new.velocity - state.velocity) / dt
        robot += plant.robot_damping * new.velocity
        rows.append(
            (
                t,
                f,
                f,
                new.desired_velocity,
                state.velocity,
                state.velocity,
                x,
                robot,
                raw,
                index,
                eta,
            )
        )
        x += dt * new.velocity
        if not abs(new.velocity) < VELOCITY_BOUND:
            raise _unstable(
                k, dt, {"velocity": new.velocity, "desired_velocity": new.desired_velocity}
            )
        state = new
    return dict(zip(TIMELINE_COLUMNS, np.array(rows).T, strict=True))


def _steps(duration: float) -> int:
    if not (math.isfinite(duration) and duration >= 1.0):
        raise ConfigError(
            f"duration must be at least 1 s (the metrics use the last second), was {duration!r} s"
        )
    return int(round(duration / TIME_STEP)) + 1


# -- metrics ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RunMetrics:
    """What a run did, in SI units (m/s, s, J); None where a figure does not exist.

    Attributes
    ----------
    vibration_rms : float
        RMS of the velocity above the human band (:data:`HUMAN_BAND_HZ`), whole run.
    vibration_rms_last_s : float
        The same over the last second: the vibration that is left.
    vibration_p2p_last_s : float
        Peak-to-peak of that high-passed velocity in the last second.
    onset_s, suppressed_s : float or None
        When the vibration's 0.25 s running RMS first exceeded
        :data:`VIBRATION_THRESHOLD`, and when it last fell below it for good
        (None: never started, or never stopped).
    time_to_suppression_s : float or None
        ``suppressed_s - onset_s``.
    min_eta, time_eta_below_1_s : float
        Lowest control ratio applied, and how long it was below 1.
    peak_index : float
        Largest (rate-limited) index.
    tracking_rms : float
        RMS of velocity minus desired velocity.
    human_work_j, human_positive_work_j : float
        Work of the handle force on the handle (net, and its positive part only).
    """

    vibration_rms: float
    vibration_rms_last_s: float
    vibration_p2p_last_s: float
    onset_s: float | None
    suppressed_s: float | None
    time_to_suppression_s: float | None
    min_eta: float
    time_eta_below_1_s: float
    peak_index: float
    tracking_rms: float
    human_work_j: float
    human_positive_work_j: float

    def to_dict(self) -> dict[str, float | None]:
        """The metrics as a plain mapping, in field order."""
        return dict(self.__dict__)


def _highpass_sections(cutoff: float, dt: float) -> list[tuple[float, ...]]:
    """Biquads ``(b0, b1, b2, a1, a2)`` of a 4th-order Butterworth high-pass (bilinear, prewarped)."""
    w0 = 2.0 * math.pi * cutoff * dt
    cos_w, sin_w = math.cos(w0), math.sin(w0)
    sections: list[tuple[float, ...]] = []
    for q in (1.0 / (2.0 * math.cos(math.pi / 8.0)), 1.0 / (2.0 * math.cos(3.0 * math.pi / 8.0))):
        alpha = sin_w / (2.0 * q)
        a0 = 1.0 + alpha
        b0 = (1.0 + cos_w) / 2.0 / a0
        sections.append((b0, -2.0 * b0, b0, -2.0 * cos_w / a0, (1.0 - alpha) / a0))
    return sections


def _biquads(x: list[float], sections: list[tuple[float, ...]]) -> list[float]:
    """Run ``x`` through the cascade (transposed direct form II), from rest."""
    for b0, b1, b2, a1, a2 in sections:
        z1 = z2 = 0.0
        out = []
        for xi in x:
            y = b0 * xi + z1
            z1 = b1 * xi - a1 * y + z2
            z2 = b2 * xi - a2 * y
            out.append(y)
        x = out
    return x


def high_pass(velocity: np.ndarray, dt: float, cutoff: float = HUMAN_BAND_HZ) -> np.ndarray:
    """Velocity content above ``cutoff`` Hz: 4th-order Butterworth, forward and backward.

    Zero phase, as ``scipy.signal.sosfiltfilt`` (whose import would cost a second
    per run): the signal is extended by odd reflection at both ends, and each
    pass starts in the steady state of its first value (a high-pass from rest
    fed ``x - x[0]``), so the ends do not ring.
    """
    v = np.asarray(velocity, dtype=np.float64)
    n = v.size
    # short, as sosfiltfilt for two sections: a long mirror image would add the
    # intended motion's curvature, flipped, to the band above the cutoff
    pad = min(n - 1, 27)
    if n < 2:
        return np.zeros_like(v)
    ext = np.concatenate((2.0 * v[0] - v[pad:0:-1], v, 2.0 * v[-1] - v[-2 : -pad - 2 : -1]))
    sections = _highpass_sections(cutoff, dt)
    forward = np.array(_biquads((ext - ext[0]).tolist(), sections))[::-1]
    backward = np.array(_biquads((forward - forward[0]).tolist(), sections))[::-1]
    return backward[pad : pad + n]


def _vibration_times(hp: np.ndarray, dt: float) -> tuple[float | None, float | None]:
    """Onset and suppression times from a trailing running RMS of ``hp``."""
    width = max(1, int(round(ENVELOPE_WINDOW / dt)))
    power = np.concatenate(([0.0], np.cumsum(hp * hp)))
    lo = np.maximum(np.arange(1, hp.size + 1) - width, 0)
    envelope = np.sqrt((power[1:] - power[lo]) / (np.arange(1, hp.size + 1) - lo))
    above = envelope > VIBRATION_THRESHOLD
    if not above.any():
        return None, None
    onset = float(np.argmax(above)) * dt
    if above[-1]:
        return onset, None
    last = hp.size - 1 - int(np.argmax(above[::-1]))
    return onset, (last + 1) * dt


def run_metrics(run: SimulationRun) -> RunMetrics:
    """The figures of :class:`RunMetrics` for a run."""
    dt = TIME_STEP
    v, vd, f, eta = run["velocity"], run["desired_velocity"], run["force"], run["eta"]
    hp = high_pass(v, dt)
    last = hp[-int(round(1.0 / dt)) :]
    onset, suppressed = _vibration_times(hp, dt)
    power = f * v
    return RunMetrics(
        vibration_rms=float(np.sqrt(np.mean(hp * hp))),
        vibration_rms_last_s=float(np.sqrt(np.mean(last * last))),
        vibration_p2p_last_s=float(np.ptp(last)),
        onset_s=onset,
        suppressed_s=suppressed,
        time_to_suppression_s=None if onset is None or suppressed is None else suppressed - onset,
        min_eta=float(eta.min()),
        time_eta_below_1_s=float(np.count_nonzero(eta < 1.0)) * dt,
        peak_index=float(run["index"].max()),
        tracking_rms=float(np.sqrt(np.mean((v - vd) ** 2))),
        human_work_j=float(np.sum(power) * dt),
        human_positive_work_j=float(np.sum(np.maximum(power, 0.0)) * dt),
    )


@dataclass(frozen=True)
class Comparison:
    """A scenario run with the controller and without it (``eta`` held at 1).

    ``controlled`` is None when only the run without the controller was asked for.
    ``reference`` is the run with ``eta`` held at 0, for ``profile`` (the third
    curve of Figs. 9 and 10: high ``m, c`` or the second controller throughout).
    """

    scenario: str
    uncontrolled: SimulationRun
    controlled: SimulationRun | None
    reference: SimulationRun | None = None
    uncontrolled_metrics: RunMetrics = field(init=False)
    controlled_metrics: RunMetrics | None = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "uncontrolled_metrics", run_metrics(self.uncontrolled))
        metrics = None if self.controlled is None else run_metrics(self.controlled)
        object.__setattr__(self, "controlled_metrics", metrics)

    @property
    def timeline_run(self) -> SimulationRun:
        """The run whose timeline is written: with the controller, if there is one."""
        return self.controlled if self.controlled is not None else self.uncontrolled

    def to_dict(self) -> dict[str, Any]:
        """Both runs' metrics, JSON-ready."""
        with_ = None if self.controlled_metrics is None else self.controlled_metrics.to_dict()
        data = {
            "scenario": self.scenario,
            "without_controller": self.uncontrolled_metrics.to_dict(),
            "with_controller": with_,
        }
        if self.reference is not None:
            data["eta_held_at_0"] = run_metrics(self.reference).to_dict()
        return data

    def plot(self, path=None, *, overwrite: bool = False) -> Figure:
        """Draw both runs side by side; see :func:`vibtool.simulation_plot.plot_comparison`."""
        from .plot import plot_comparison

        return plot_comparison(self, path, overwrite=overwrite)


# -- the verdict -----------------------------------------------------------------------


@dataclass(frozen=True)
class Criterion:
    """One test of ``--check``: its value against its limit, and why it passed or failed."""

    name: str
    passed: bool
    value: float | None
    limit: float
    reason: str


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`check_tuning`: passed when every criterion passed."""

    criteria: tuple[Criterion, ...]

    @property
    def passed(self) -> bool:
        """True when every criterion passed."""
        return all(c.passed for c in self.criteria)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"passed": self.passed, "criteria": [dict(c.__dict__) for c in self.criteria]}


def _with_controller(comp: Comparison) -> RunMetrics:
    if comp.controlled_metrics is None:
        raise ConfigError(
            "the check compares runs with and without the controller; "
            "it cannot run with the controller off (--no-control)"
        )
    return comp.controlled_metrics


def _suppression(stiff: Comparison) -> Criterion:
    before = stiff.uncontrolled_metrics.vibration_rms_last_s
    after = _with_controller(stiff).vibration_rms_last_s
    name = "stiff-hold suppression"
    if before <= VIBRATION_THRESHOLD:
        return Criterion(
            name,
            True,
            None,
            MAX_AMPLITUDE_RATIO,
            f"no vibration to suppress: without the controller the last second's "
            f"RMS is {before:.3g} m/s (<= {VIBRATION_THRESHOLD} m/s)",
        )
    ratio = after / before
    ok = ratio <= MAX_AMPLITUDE_RATIO
    return Criterion(
        name,
        ok,
        ratio,
        MAX_AMPLITUDE_RATIO,
        f"vibration RMS in the last second {after:.3g} m/s with the controller vs "
        f"{before:.3g} m/s without: ratio {ratio:.3g} "
        f"{'<=' if ok else '>'} {MAX_AMPLITUDE_RATIO}",
    )


def _free_motion(free: Comparison) -> tuple[Criterion, Criterion]:
    m = _with_controller(free)
    eta_ok = m.min_eta >= 1.0
    eta = Criterion(
        "free-move eta stays 1",
        eta_ok,
        m.min_eta,
        1.0,
        "eta never dropped below 1"
        if eta_ok
        else f"eta dropped to {m.min_eta:.3g} (below 1 for {m.time_eta_below_1_s:.3f} s, "
        f"peak index {m.peak_index:.3g})",
    )
    base = free.uncontrolled_metrics.tracking_rms
    change = abs(m.tracking_rms - base) / base if base > 0 else abs(m.tracking_rms)
    ok = change <= MAX_TRACKING_CHANGE
    tracking = Criterion(
        "free-move tracking unchanged",
        ok,
        change,
        MAX_TRACKING_CHANGE,
        f"tracking RMS {m.tracking_rms:.4g} m/s with vs {base:.4g} m/s without: "
        f"change {change:.3%} {'<=' if ok else '>'} {MAX_TRACKING_CHANGE:.0%}",
    )
    return eta, tracking


def check_tuning(stiff_hold: Comparison, free_move: Comparison) -> Verdict:
    """The tuning passes when stiff-hold vibration is cut to 1/5 and free motion is untouched.

    Stiff-hold: the vibration RMS of the last second with the controller is at
    most :data:`MAX_AMPLITUDE_RATIO` times the one without (the suppression the
    paper reports, measured once the index has had time to act). Free-move:
    ``eta`` never below 1 and tracking RMS changed by at most 1 %.
    """
    return Verdict((_suppression(stiff_hold), *_free_motion(free_move)))


# -- requests and reports --------------------------------------------------------------


@dataclass(frozen=True)
class SimulationRequest:
    """Everything a ``simulate`` run needs; validated by :func:`simulate`.

    Attributes
    ----------
    plant : str
        ``slider``, ``iad`` or ``section5`` (Fig. 7, scenario ``profile`` only).
    scenario : str or None
        One of :data:`SCENARIOS`; None: ``profile`` for ``section5``, else
        ``stiff-hold``.
    strategy : str
        One of :data:`STRATEGIES`.
    config : ObserverConfig
        The observer's parameters.
    axis : str
        IAD axis, ``x`` or ``y``.
    duration : float or None
        Seconds; None: the scenario's default.
    seed : int
        Seed of the sensor noise and tremor.
    control : bool
        False: only the run without the controller.
    check : bool
        Also run stiff-hold and free-move and judge the tuning.
    plant_overrides, arm_overrides : mapping
        Plant and arm fields to change (None values are ignored).
    admittance_ratio : float
        High/low ratio of ``m`` and ``c`` for the admittance strategy.
    """

    plant: str
    scenario: str | None
    strategy: str
    config: ObserverConfig
    axis: str = "y"
    duration: float | None = None
    seed: int = 0
    control: bool = True
    check: bool = False
    plant_overrides: Mapping[str, Any] = field(default_factory=dict)
    arm_overrides: Mapping[str, Any] = field(default_factory=dict)
    admittance_ratio: float = 10.0


@dataclass(frozen=True)
class SimulationReport:
    """The comparisons a request produced (the requested scenario first) and the verdict."""

    request: SimulationRequest
    comparisons: tuple[Comparison, ...]
    verdict: Verdict | None

    @property
    def main(self) -> Comparison:
        """The comparison of the requested scenario."""
        return self.comparisons[0]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary of every scenario and the verdict."""
        r = self.request
        return {
            "plant": r.plant,
            "axis": r.axis if r.plant == "iad" else None,
            "strategy": r.strategy,
            "seed": r.seed,
            "time_step_s": TIME_STEP,
            "config": r.config.to_dict(),
            "scenarios": [c.to_dict() for c in self.comparisons],
            "check": None if self.verdict is None else self.verdict.to_dict(),
        }

    def to_text(self) -> str:
        """Side-by-side tables and the verdict, for a terminal."""
        r = self.request
        axis = f" ({r.axis} axis)" if r.plant == "iad" else ""
        lines = [
            f"vibtool simulate: plant {r.plant}{axis}, strategy {r.strategy}, seed {r.seed}, "
            f"T_s = {TIME_STEP * 1000:g} ms"
        ]
        for comp in self.comparisons:
            lines += ["", *_comparison_lines(comp)]
        if self.verdict is not None:
            lines += ["", f"check: {'PASS' if self.verdict.passed else 'FAIL'}"]
            lines += [
                f"  [{'ok' if c.passed else 'FAIL'}] {c.name}: {c.reason}"
                for c in self.verdict.criteria
            ]
        return "\n".join(lines) + "\n"


#: Rows of the terminal table: field, label, unit, format.
_ROWS = (
    ("vibration_rms", f"vibration RMS (> {HUMAN_BAND_HZ:g} Hz)", "m/s", ".4g"),
    ("vibration_rms_last_s", "  in the last second", "m/s", ".4g"),
    ("vibration_p2p_last_s", "  peak-to-peak, last second", "m/s", ".4g"),
    ("onset_s", "vibration onset", "s", ".3f"),
    ("time_to_suppression_s", "onset to suppression", "s", ".3f"),
    ("min_eta", "lowest eta", "-", ".4g"),
    ("time_eta_below_1_s", "time with eta < 1", "s", ".3f"),
    ("peak_index", "peak index", "-", ".4g"),
    ("tracking_rms", "tracking RMS (v - v_d)", "m/s", ".4g"),
    ("human_work_j", "work by the human (net)", "J", ".4g"),
    ("human_positive_work_j", "  positive part", "J", ".4g"),
)


def _cell(value: float | None, fmt: str, missing: str) -> str:
    return missing if value is None else format(value, fmt)


def _comparison_lines(comp: Comparison) -> list[str]:
    n = len(comp.uncontrolled)
    head = f"scenario {comp.scenario}: {(n - 1) * TIME_STEP:g} s, {n} steps"
    lines = [head, f"{'':34}{'unit':>5}  {'without controller':>19}  {'with controller':>16}"]
    without = comp.uncontrolled_metrics.to_dict()
    with_ = comp.controlled_metrics.to_dict() if comp.controlled_metrics else None
    for key, label, unit, fmt in _ROWS:
        missing = "never" if key == "onset_s" else "-"
        if key == "time_to_suppression_s":
            missing = "not suppressed"
        a = _cell(without[key], fmt, missing if without["onset_s"] is not None else "-")
        b = (
            "(not run)"
            if with_ is None
            else _cell(with_[key], fmt, missing if with_["onset_s"] is not None else "-")
        )
        lines.append(f"{label:<34}{unit:>5}  {a:>19}  {b:>16}")
    return lines


def _validate(request: SimulationRequest, scenario: str) -> None:
    for what, value, valid in (
        ("plant", request.plant, PLANT_NAMES),
        ("scenario", scenario, SCENARIOS),
        ("strategy", request.strategy, STRATEGIES),
    ):
        if value not in valid:
            raise _unknown(what, value, valid)
    if request.plant == "section5" and scenario != "profile":
        raise ConfigError(
            f"plant 'section5' (Fig. 7) has no person in the loop; scenario "
            f"{scenario!r} needs plant slider or iad "
            f"(section5 runs scenario 'profile')"
        )
    if request.check and request.plant == "section5":
        raise ConfigError(
            "the check runs stiff-hold and free-move, which need plant slider or iad, not section5"
        )
    if (
        request.arm_overrides
        and any(v is not None for v in request.arm_overrides.values())
        and scenario == "profile"
        and not request.check
    ):
        raise ConfigError(
            "arm parameters do not apply to scenario 'profile': its force is "
            "the open-loop profile of Fig. 8, no arm holds the handle"
        )
    if not (math.isfinite(request.admittance_ratio) and request.admittance_ratio > 0):
        raise ConfigError(
            f"admittance_ratio must be a finite number > 0, was {request.admittance_ratio!r}"
        )


_SECTION5_FIELDS = {
    "mass": "mass",
    "damping": "damping",
    "inertia": "robot_inertia",
    "viscous_friction": "robot_damping",
    "added_damping": "added_damping",
}


def _section5_plant(overrides: Mapping[str, Any]) -> Section5Plant:
    given = {k: v for k, v in overrides.items() if v is not None}
    foreign = sorted(set(given) - set(_SECTION5_FIELDS))
    if foreign:
        raise ConfigError(
            f"plant 'section5' has no parameter(s) {', '.join(foreign)}; its "
            f"parameters: {', '.join(_SECTION5_FIELDS)}"
        )
    return Section5Plant().replace(**{_SECTION5_FIELDS[k]: v for k, v in given.items()})


def simulate_run(
    request: SimulationRequest, scenario: str, controlled: bool, held_eta: float = 1.0
) -> SimulationRun:
    """One run of ``scenario`` for ``request``, with the controller or with ``eta`` held.

    Without the controller ``eta`` is held at ``held_eta``: 1 (the default, the
    controller off) or 0 (the other end of the strategy: high ``m, c``, section
    5.3's second controller, or all of ``D``).

    Raises
    ------
    ConfigError
        For an unknown name or an invalid parameter.
    DataError
        If the simulation goes unstable (the message names the step and state).
    """
    duration = request.duration if request.duration is not None else DEFAULT_DURATION[scenario]
    steps = _steps(duration)
    held = None if controlled else held_eta
    if request.plant == "section5":
        plant5 = _section5_plant(request.plant_overrides)
        columns = _run_section5(
            plant5, request.strategy, request.admittance_ratio, request.config, held, steps
        )
        name = "section5"
    else:
        plant = axis_plant(request.plant, request.axis, **request.plant_overrides)
        if scenario == "profile":
            arm = HumanArm(0.0, 0.0, 0.0, 0.0)
        else:
            arm = default_arm(request.plant, scenario).replace(**request.arm_overrides)
        gains_of = axis_strategy(request.strategy, plant, request.admittance_ratio)
        columns = _run_axis(
            plant, arm, scenario, gains_of, request.config, held, steps, request.seed
        )
        name = plant.name
    return SimulationRun(
        name,
        scenario,
        request.strategy,
        controlled,
        request.config,
        columns,
        None if controlled else held_eta,
    )


def _compare(request: SimulationRequest, scenario: str, control: bool) -> Comparison:
    without = simulate_run(request, scenario, controlled=False)
    with_ = simulate_run(request, scenario, controlled=True) if control else None
    reference = None
    if scenario == "profile" and control:
        reference = simulate_run(request, scenario, controlled=False, held_eta=0.0)
    return Comparison(scenario, without, with_, reference)


def simulate(request: SimulationRequest) -> SimulationReport:
    """Run the requested scenario with and without the controller (and the check's scenarios).

    Raises
    ------
    ConfigError
        For an unknown plant, scenario or strategy, an invalid parameter, or a
        combination that does not exist (``section5`` in a closed-loop scenario).
    DataError
        If a simulation goes unstable.
    """
    scenario = request.scenario
    if scenario is None:
        scenario = "profile" if request.plant == "section5" else "stiff-hold"
        request = dataclasses.replace(request, scenario=scenario)
    _validate(request, scenario)
    if request.check and not request.control:
        raise ConfigError(
            "the check compares runs with and without the controller; drop --no-control"
        )
    comparisons = [_compare(request, scenario, request.control)]
    verdict = None
    if request.check:
        done = {scenario: comparisons[0]}
        for scenario in ("stiff-hold", "free-move"):
            if scenario not in done:
                done[scenario] = _compare(request, scenario, True)
                comparisons.append(done[scenario])
        verdict = check_tuning(done["stiff-hold"], done["free-move"])
    return SimulationReport(request, tuple(comparisons), verdict)


# -- files -----------------------------------------------------------------------------

_TIMELINE_SUFFIXES = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def timeline_format(path: str | Path) -> str:
    """``csv`` or ``parquet`` from the timeline file's suffix.

    Raises
    ------
    InputError
        For any other suffix.
    """
    from ..outputs.files import format_by_suffix

    return format_by_suffix(path, _TIMELINE_SUFFIXES, "timeline")


def check_outputs(output: str | None, plot: str | None, overwrite: bool = False) -> None:
    """Fail before simulating if an output could not be written (suffix, folder, existing file)."""
    from ..outputs.files import check_output_path
    from ..outputs.plotting import plot_format

    if output is not None:
        timeline_format(output)
        check_output_path(output, overwrite=overwrite)
    if plot is not None:
        plot_format(plot)
        check_output_path(plot, overwrite=overwrite)
    if output is not None and plot is not None and Path(output).resolve() == Path(plot).resolve():
        raise InputError(f"--output and --plot are the same file {output!r}")


def write_outputs(
    report: SimulationReport, output: str | None, plot: str | None, overwrite: bool = False
) -> list[str]:
    """Write the requested scenario's timeline and figure, all or nothing; return the paths."""
    from ..outputs.files import atomic_outputs
    from ..outputs.writers import open_writer

    check_outputs(output, plot, overwrite)
    targets = {k: v for k, v in (("output", output), ("plot", plot)) if v is not None}
    with atomic_outputs(targets, overwrite=overwrite) as temps:
        if output is not None:
            run = report.main.timeline_run
            with open(temps["output"], "wb") as fh:
                writer = open_writer(timeline_format(output), fh, TIMELINE_COLUMNS)
                writer.write({name: run[name] for name in TIMELINE_COLUMNS})
                writer.close()
        if plot is not None:
            from ..outputs.plotting import plot_format

            fig = report.main.plot()
            fig.savefig(temps["plot"], format=plot_format(plot))
    return list(targets.values())
