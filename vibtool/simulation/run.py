"""What a run is: the person's scenario, the strategy ``eta`` drives, the loop, its timeline."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..errors import DataError, number
from ..observer.config import ObserverConfig
from .names import SAMPLE_PERIOD
from .plants import (
    CONTROLLER_1,
    CONTROLLER_2,
    AxisPlant,
    Gains,
    HumanArm,
    PDController,
    Section5Plant,
    Section5State,
    handle_force,
    initial_loop_state,
    loop_step,
    section5_step,
    sense,
    sensor_noise,
)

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

#: Seconds per run of each scenario when none is asked for.
DEFAULT_DURATION = {"free-move": 10.0, "stiff-hold": 10.0, "stiff-move": 6.0, "profile": 40.0}
#: Intended motion of free-move: back and forth at 0.4 Hz, 0.3 m/s peak (as Fig. 13).
FREE_FREQUENCY, FREE_SPEED = 0.4, 0.3
#: stiff-hold: the hand holds 1 mm from where the robot starts (a minimal perturbation).
HOLD_OFFSET = 0.001
#: stiff-move: the intended speed of Fig. 16, reached smoothly over 0.5 s.
MOVE_SPEED, MOVE_RAMP = 0.5, 0.5
#: Beyond this speed (m/s), of the robot or of what the admittance commands, the
#: simulation has gone unstable, whatever the plant.
VELOCITY_BOUND = 100.0


class Observer(Protocol):
    """A ``StreamingObserver``, or a ``vibtool node`` over DDS (``node.plant``)."""

    def update(self, t: float, y: float) -> tuple[float, float, float]: ...


#: Makes a run's observer from its config and ``T_s``.
ObserverFactory = Callable[[ObserverConfig, float], Observer]
#: ``(t, y) -> (index_raw, index, eta)``: a run's observer, its eta as applied.
Observe = Callable[[float, float], tuple[float, float, float]]


def delayed_observer(
    factory: ObserverFactory | None,
    config: ObserverConfig,
    dt: float,
    delay: int,
    held_eta: float | None = None,
) -> Observe:
    """``(t, y) -> (index_raw, index, eta)``, the eta of ``delay`` samples before (1 before any),
    or ``held_eta`` where given (the run without the controller)."""
    if factory is None:
        from ..observer.streaming import StreamingObserver

        factory = StreamingObserver
    obs = factory(config, dt)
    pending = deque([1.0] * delay)

    def step(t: float, y: float) -> tuple[float, float, float]:
        raw, index, eta = obs.update(t, y)
        pending.append(eta)
        eta = pending.popleft()
        return raw, index, eta if held_eta is None else held_eta

    return step


@dataclass(frozen=True)
class SimulationRun:
    """One run: its :data:`TIMELINE_COLUMNS`, a row per control period (``eta`` as applied,
    ``held_eta`` without the controller), and what produced it."""

    plant: str
    scenario: str
    strategy: str
    config: ObserverConfig
    columns: Mapping[str, np.ndarray]
    held_eta: float | None = 1.0

    @property
    def controlled(self) -> bool:
        """Whether the observer's eta was applied."""
        return self.held_eta is None

    def __len__(self) -> int:
        return int(self.columns["time"].shape[0])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]


def default_arm(plant: str, scenario: str) -> HumanArm:
    """Relaxed for free motion, stiff otherwise (docs/simulate.md)."""
    if scenario == "free-move":
        return HumanArm(mass=0.8, stiffness=300.0, damping=15.0, tremor=0.1)
    damping = 100.0 if plant == "iad" else 150.0
    return HumanArm(mass=0.8, stiffness=5000.0, damping=damping, tremor=0.5)


def _smoothstep(t: np.ndarray, t1: float) -> np.ndarray:
    s = np.clip(t / t1, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def intention(scenario: str, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ``(position, velocity)`` the arm pulls toward in a closed-loop scenario."""
    if scenario == "stiff-hold":
        return np.full_like(time, HOLD_OFFSET), np.zeros_like(time)
    if scenario == "free-move":
        # faded in over 2 s: a person starts a motion smoothly
        w = 2.0 * math.pi * FREE_FREQUENCY
        velocity = FREE_SPEED * np.sin(w * time) * _smoothstep(time, 2.0)
    else:
        velocity = MOVE_SPEED * _smoothstep(time, MOVE_RAMP)
    position = np.concatenate(([0.0], np.cumsum(velocity[:-1]) * SAMPLE_PERIOD))
    return position, velocity


def force_profile(time: np.ndarray) -> np.ndarray:
    """The open-loop force input of Fig. 8, N: 20 N at 0.25 Hz to 13 s, 10 N to 20 s, 20 N at
    8 Hz about 10 N to 30 s, then 10 N (docs/simulate.md)."""
    low = 20.0 * np.sin(2.0 * math.pi * 0.25 * time)
    high = 10.0 + 20.0 * np.sin(2.0 * math.pi * 8.0 * (time - 20.0))
    return np.select([time < 13.0, time < 20.0, time < 30.0], [low, 10.0, high], 10.0)


#: What a strategy sets for one step of the Fig. 7 loop: the controller, ``m``, ``c``, ``D``.
Section5Gains = tuple[PDController, float, float, float]


def _blend(eta: float, at_one: float, at_zero: float) -> float:
    return at_zero + eta * (at_one - at_zero)


def axis_strategy(strategy: str, plant: AxisPlant, ratio: float) -> Callable[[float], Gains]:
    """``eta -> Gains`` for an axis plant (the strategies: docs/simulate.md)."""
    m, c = plant.mass, plant.damping
    return {  # the request has checked the strategy
        "gain": lambda eta: Gains(m, c, eta, 0.0),
        "admittance": lambda eta: Gains(_blend(eta, m, ratio * m), _blend(eta, c, ratio * c)),
        "damping": lambda eta: Gains(m, c, 1.0, 1.0 - eta),
    }[strategy]


def section5_strategy(
    strategy: str, plant: Section5Plant, ratio: float
) -> Callable[[float], Section5Gains]:
    """``eta -> Section5Gains`` for the Fig. 7 plant."""
    m, c = plant.mass, plant.damping
    if strategy == "gain":
        return lambda eta: (CONTROLLER_1.blend(CONTROLLER_2, eta), m, c, 0.0)
    if strategy == "admittance":
        return lambda eta: (CONTROLLER_1, _blend(eta, m, ratio * m), _blend(eta, c, ratio * c), 0.0)
    # the request has checked the strategy: the last is damping
    return lambda eta: (CONTROLLER_1, m, c, plant.added_damping * (1.0 - eta))


def time_grid(steps: int, dt: float) -> np.ndarray:
    return np.arange(steps) * round(dt * 1e9) / 1e9  # on whole ns, as a ROS stamp


def _check_bounded(k: int, dt: float, **state: float) -> None:
    if abs(state["velocity"]) < VELOCITY_BOUND and abs(state["desired_velocity"]) < VELOCITY_BOUND:
        return
    shown = ", ".join(f"{name} = {number(value)}" for name, value in state.items())
    raise DataError(
        f"the simulation went unstable at step {k} (t = {k * dt:.3f} s): {shown}; "
        f"check the plant, noise and tremor parameters (a force limit bounds a vibration, "
        f"none lets it grow)"
    )


def run_axis(
    plant: AxisPlant,
    arm: HumanArm,
    scenario: str,
    gains_of: Callable[[float], Gains],
    observe: Observe,
    steps: int,
    seed: int | None,
) -> dict[str, np.ndarray]:
    """The columns of one axis held by a person (for ``profile``: pushed by the force profile),
    the observer in the loop."""
    dt = plant.sample_period
    time = time_grid(steps, dt)
    f_noise, v_noise, tremor = sensor_noise(plant, arm, steps, seed)
    if scenario == "profile":
        targets = (np.zeros(steps), np.zeros(steps))
        tremor = force_profile(time)  # the whole applied force; the arm is absent
    else:
        targets = intention(scenario, time)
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
        raw, index, eta = observe(t, measured[1])
        new, applied = loop_step(plant, arm, state, f, measured, gains_of(eta), (xr, vr), mus)
        axis = state.axis
        m0, m1, vd, pos = measured[0], measured[1], new.desired_velocity, axis.position
        append((t, f, m0, vd, axis.velocity, m1, pos, applied, raw, index, eta))
        v, x = new.axis.velocity, new.axis.position
        _check_bounded(k, dt, velocity=v, position=x, desired_velocity=vd, actuator_force=applied)
        state = new
    return dict(zip(TIMELINE_COLUMNS, np.array(rows).T, strict=True))


def run_section5(
    plant: Section5Plant,
    gains_of: Callable[[float], Section5Gains],
    observe: Observe,
    steps: int,
) -> dict[str, np.ndarray]:
    """Fig. 7 driven by the force profile of Fig. 8, noise-free as section 5."""
    dt = plant.sample_period
    time = time_grid(steps, dt)
    forces = force_profile(time)
    state, x = Section5State(), 0.0
    rows: list[tuple[float, ...]] = []
    for k, (t, f) in enumerate(zip(time.tolist(), forces.tolist(), strict=True)):
        raw, index, eta = observe(t, state.velocity)
        controller, m, c, added = gains_of(eta)
        new = section5_step(plant, state, f, controller, m, c, added)
        # force on the robot over the step: inertia times acceleration plus its damping
        robot = plant.inertia * (new.velocity - state.velocity) / dt
        robot += plant.viscous_friction * new.velocity
        v = state.velocity
        rows.append((t, f, f, new.desired_velocity, v, v, x, robot, raw, index, eta))
        x += dt * new.velocity
        _check_bounded(k, dt, velocity=new.velocity, desired_velocity=new.desired_velocity)
        state = new
    return dict(zip(TIMELINE_COLUMNS, np.array(rows).T, strict=True))
