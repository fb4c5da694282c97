"""The plants: one axis of the prototypes of section 7 held by a person, and the one-DOF
system of Fig. 7 (section 5). Frozen parameters with pure step functions, SI units; values
the paper does not give are sourced in docs/simulate.md.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from ..errors import ConfigError, arg, number
from ..observer.config import finite_number
from .names import PROTOTYPES, SAMPLE_PERIOD, unknown_choice

T = TypeVar("T", bound="Parameters")

#: Below this ``c T_s / m`` the admittance step is computed without ``f / c`` (the
#: prototypes' are 1e-3 to 0.1, so their runs are computed as they always were).
SMALL_DECAY = 1e-6
#: Longest sensor or actuator delay, s: each step copies the delay lines, so their length
#: bounds the cost of every step.
MAX_DELAY = 1.0


class Parameters:
    """A frozen dataclass of SI numbers, made finite floats and checked on construction."""

    positive: ClassVar[tuple[str, ...]] = ()
    non_negative: ClassVar[tuple[str, ...]] = ()
    #: What a field is referred to under (``plant.mass``), the CLI spelling it as its flag
    #: (``--virtual-mass``); empty for a field of the command's own name.
    scope: ClassVar[str] = ""
    #: What messages call it.
    label: ClassVar[str] = ""

    def scoped(self, name: str) -> str:
        return f"{self.scope}.{name}" if self.scope else name

    def ref(self, name: str) -> str:
        return arg(self.scoped(name))

    def __post_init__(self) -> None:
        what = self.label
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if f.type in ("str", str) or value is None:
                continue
            try:
                as_float = finite_number(self.scoped(f.name), value)
            except ConfigError as exc:
                raise ConfigError(f"{what}: {exc.unspelled}") from None
            object.__setattr__(self, f.name, as_float)
        for names, ok, valid in (
            (self.positive, lambda x: x > 0, "> 0"),
            (self.non_negative, lambda x: x >= 0, ">= 0"),
        ):
            for name in names:
                if not ok(getattr(self, name)):
                    raise ConfigError(
                        f"{what}: {self.ref(name)} must be {valid}, "
                        f"was {number(getattr(self, name))}"
                    )

    def replace(self: T, **changes: Any) -> T:
        """A validated copy with some fields changed; None values are ignored."""
        given = {k: v for k, v in changes.items() if v is not None}
        return dataclasses.replace(self, **given)  # type: ignore[type-var]


def delay_steps(delay: float, sample_period: float = SAMPLE_PERIOD, name: str = "delay") -> int:
    """``delay`` (s) as a whole number of control periods; ConfigError otherwise."""
    if not delay <= MAX_DELAY:  # NaN too
        raise ConfigError(
            f"{name} must be at most {number(MAX_DELAY)} s (the loop carries its delay line "
            f"from step to step; the prototypes' delays are a few ms), was {number(delay)} s"
        )
    steps = delay / sample_period
    whole = round(steps)
    if delay < 0 or abs(steps - whole) > 1e-9 * max(1.0, abs(steps)):
        raise ConfigError(
            f"{name} must be a whole number of {number(sample_period * 1000)} ms steps (>= 0), "
            f"was {delay!r} s ({number(steps, 4)} steps)"
        )
    return int(whole)


def admittance_step(
    desired_velocity: float, force: float, mass: float, damping: float, sample_period: float
) -> float:
    """One step of eq. (8), ``m dv_d/dt + c v_d = f``, exact for a force held over the step."""
    decay = damping * sample_period / mass
    if decay < SMALL_DECAY:
        # f/c would be huge and (v_d - f/c) lose v_d to rounding (f/c overflows at c =
        # 5e-324): the same solution written without it, (1 - e^-a)/c = (T_s/m)(1 - e^-a)/a
        gain = 1.0 if decay == 0.0 else -math.expm1(-decay) / decay
        return desired_velocity * math.exp(-decay) + force * sample_period / mass * gain
    target = force / damping
    return target + (desired_velocity - target) * math.exp(-damping * sample_period / mass)


@dataclass(frozen=True)
class AxisPlant(Parameters):
    """One robot axis under admittance control (section 7); the fields: docs/simulate.md."""

    name: str
    mass: float
    damping: float
    gain: float
    actuator_gain: float
    actuator_delay: float
    force_limit: float | None
    inertia: float
    viscous_friction: float
    coulomb_friction: float
    friction_compensation: float
    force_noise: float
    velocity_noise: float
    force_delay: float
    velocity_delay: float
    added_damping: float
    sample_period: float = SAMPLE_PERIOD

    positive = ("mass", "damping", "gain", "actuator_gain", "inertia", "sample_period")
    non_negative = (
        "viscous_friction",
        "coulomb_friction",
        "friction_compensation",
        "force_noise",
        "velocity_noise",
        "added_damping",
    )

    scope = "plant"

    @property
    def label(self) -> str:  # type: ignore[override]  # named by its instance
        return f"plant {self.name}"

    def __post_init__(self) -> None:
        if self.force_limit == math.inf:  # "no limit", as on the command line
            object.__setattr__(self, "force_limit", None)
        super().__post_init__()
        if self.force_limit is not None and not self.force_limit > 0:
            raise ConfigError(
                f"plant {self.name}: {self.ref('force_limit')} must be > 0 N (or inf for none), "
                f"was {number(self.force_limit)}"
            )
        for name in ("actuator_delay", "force_delay", "velocity_delay"):
            delay_steps(getattr(self, name), self.sample_period, self.ref(name))

    @property
    def loop_gain(self) -> float:
        """``K* G_a``, N s/m."""
        return self.gain * self.actuator_gain

    def steps(self, name: str) -> int:
        return delay_steps(getattr(self, name), self.sample_period, name)


@dataclass(frozen=True)
class HumanArm(Parameters):
    """The operator's arm: hand mass (kg), stiffness (N/m) and damping (N s/m) toward the
    intended motion, the RMS of its 8-12 Hz tremor (N)."""

    mass: float
    stiffness: float
    damping: float
    tremor: float = 0.0

    non_negative = ("mass", "stiffness", "damping", "tremor")

    scope = "arm"
    label = "arm"


class AxisState(NamedTuple):
    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


class Gains(NamedTuple):
    """What a strategy sets for one step: ``m, c``, a scale of ``K*`` (eq. 14), one of ``D``."""

    mass: float
    damping: float
    gain_scale: float = 1.0
    damping_scale: float = 0.0


class LoopState(NamedTuple):
    """The loop between two steps; delay lines of the sensors newest first, the actuator's oldest first."""

    axis: AxisState
    desired_velocity: float
    forces: tuple[float, ...]
    velocities: tuple[float, ...]
    commands: tuple[float, ...]


def initial_loop_state(plant: AxisPlant) -> LoopState:
    return LoopState(
        AxisState(),
        0.0,
        (0.0,) * plant.steps("force_delay"),
        (0.0,) * plant.steps("velocity_delay"),
        (0.0,) * plant.steps("actuator_delay"),
    )


def controller_force(
    plant: AxisPlant,
    desired_velocity: float,
    measured_velocity: float,
    gain_scale: float,
    damping_scale: float,
) -> float:
    """The force command before the limit, N (eq. 14)."""
    # compensation on v_d, not the noisy measured velocity, which would make it chatter
    vd = desired_velocity
    sign = max(-1.0, min(1.0, vd / 0.005))
    comp = plant.friction_compensation * (
        plant.coulomb_friction * sign + plant.viscous_friction * vd
    )
    force = gain_scale * (plant.loop_gain * (vd - measured_velocity) + comp)
    return force - plant.added_damping * damping_scale * measured_velocity


def handle_force(
    arm: HumanArm,
    state: AxisState,
    target_position: float,
    target_velocity: float,
    muscle: float = 0.0,
) -> float:
    """The hand's force on the handle, N."""
    return (
        arm.stiffness * (target_position - state.position)
        + arm.damping * (target_velocity - state.velocity)
        + muscle
        - arm.mass * state.acceleration
    )


def axis_step(
    plant: AxisPlant,
    arm: HumanArm,
    state: AxisState,
    actuator_force: float,
    target_position: float,
    target_velocity: float,
    muscle: float = 0.0,
) -> AxisState:
    """Robot and hand one period on, the force held (semi-implicit Euler)."""
    # damping at the new velocity cannot destabilise the step; Coulomb friction stops a
    # velocity it can (an impulse of at most F_c T_s), so it never chatters through zero
    dt = plant.sample_period
    total = plant.inertia + arm.mass
    push = actuator_force + muscle + arm.stiffness * (target_position - state.position)
    push += arm.damping * target_velocity
    denom = total + dt * (plant.viscous_friction + arm.damping)
    v_free = (total * state.velocity + dt * push) / denom
    stop = dt * plant.coulomb_friction / denom
    if abs(v_free) <= stop:
        v = 0.0
    else:
        v = v_free - math.copysign(stop, v_free)
    return AxisState(state.position + dt * v, v, (v - state.velocity) / dt)


def sense(
    state: LoopState, force: float, force_noise: float, velocity_noise: float
) -> tuple[float, float]:
    """``(force, velocity)`` as measured: delayed, plus this step's noise."""
    forces, velocities = state.forces, state.velocities
    f = forces[-1] if forces else force
    v = velocities[-1] if velocities else state.axis.velocity
    return f + force_noise, v + velocity_noise


def loop_step(
    plant: AxisPlant,
    arm: HumanArm,
    state: LoopState,
    force: float,
    measured: tuple[float, float],
    gains: Gains,
    target: tuple[float, float],
    muscle: float = 0.0,
) -> tuple[LoopState, float]:
    """One control period: the new state and the force applied."""
    measured_force, measured_velocity = measured
    vd = admittance_step(
        state.desired_velocity, measured_force, gains.mass, gains.damping, plant.sample_period
    )
    command = controller_force(plant, vd, measured_velocity, gains.gain_scale, gains.damping_scale)
    limit = plant.force_limit
    if limit is not None:
        command = max(-limit, min(limit, command))
    pending = state.commands + (command,)
    applied = pending[0]
    axis = axis_step(plant, arm, state.axis, applied, target[0], target[1], muscle)
    forces = ((force,) + state.forces)[: len(state.forces)]
    velocities = ((state.axis.velocity,) + state.velocities)[: len(state.velocities)]
    return LoopState(axis, vd, forces, velocities, pending[1:]), applied


#: :class:`AxisPlant` fields of each prototype; the IAD's inertia is per axis (Table 2).
PROTOTYPE_PARAMETERS: dict[str, dict[str, Any]] = {
    "slider": {
        "mass": 2.0,
        "damping": 60.0,
        "gain": 0.01,
        "actuator_gain": 4.0e5,
        "actuator_delay": 0.006,
        "force_limit": 400.0,
        "inertia": 40.0,
        "viscous_friction": 100.0,
        "coulomb_friction": 10.0,
        "friction_compensation": 1.0,
        "force_noise": 0.02,
        "velocity_noise": 1.0e-4,
        "force_delay": 0.004,
        "velocity_delay": 0.002,
        "added_damping": 4000.0,
    },
    "iad": {
        "mass": 9.0,
        "damping": 30.0,
        "gain": 0.06,
        "actuator_gain": 1.0e5,
        "actuator_delay": 0.004,
        "force_limit": 1000.0,
        "inertia": {"x": 500.0, "y": 325.0},
        "viscous_friction": 2000.0,
        "coulomb_friction": 20.0,
        "friction_compensation": 1.0,
        "force_noise": 0.1,
        "velocity_noise": 1.0e-4,
        "force_delay": 0.002,
        "velocity_delay": 0.004,
        "added_damping": 6000.0,
    },
}


def axis_plant(name: str, axis: str = "y", **overrides: Any) -> AxisPlant:
    """The prototype ``name`` (the IAD's ``axis`` sets its inertia), some fields changed."""
    if name not in PROTOTYPES:
        raise unknown_choice("plant", name, PROTOTYPES)
    base = {"name": name, **PROTOTYPE_PARAMETERS[name]}
    if isinstance(base["inertia"], dict):
        if axis not in base["inertia"]:
            raise ConfigError(
                f"unknown axis {axis!r} for plant {name!r}; valid axes: "
                f"{', '.join(base['inertia'])}"
            )
        base["inertia"] = base["inertia"][axis]
        base["name"] = f"{name}-{axis}"
    base.update({k: v for k, v in overrides.items() if v is not None})
    return AxisPlant(**base)


def sensor_noise(
    plant: AxisPlant, arm: HumanArm, steps: int, seed: int | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded force noise (N), velocity noise (m/s) and tremor (N)."""
    rng = np.random.default_rng(seed)
    force = plant.force_noise * rng.standard_normal(steps)
    velocity = plant.velocity_noise * rng.standard_normal(steps)
    return force, velocity, tremor_force(arm.tremor, steps, plant.sample_period, rng)


def tremor_force(
    rms: float, steps: int, sample_period: float, rng: np.random.Generator
) -> np.ndarray:
    """White noise shaped to the 8-12 Hz band (a Butterworth's magnitude, by FFT), at ``rms``."""
    # numpy's FFT: scipy.signal would cost a second of import time per run
    white = rng.standard_normal(steps)
    if rms == 0.0 or steps < 2:
        return np.zeros(steps)
    f = np.fft.rfftfreq(steps, sample_period)
    centre, width = math.sqrt(8.0 * 12.0), 12.0 - 8.0
    with np.errstate(divide="ignore"):
        detune = (f * f - centre * centre) / (f * width)
    gain = 1.0 / np.sqrt(1.0 + detune * detune)
    shaped = np.fft.irfft(np.fft.rfft(white) * gain, n=steps)
    return shaped * (rms / math.sqrt(float(np.mean(shaped * shaped))))


def section5_robot(
    gain: float, derivative_time: float, steady_ratio: float, tau: float
) -> tuple[float, float]:
    """``(M_r, C_r)`` for which a PD controller gives ``S_r`` and ``tau`` (eqs. 10-11 inverted).

    >>> m_r, c_r = section5_robot(500.0, 0.484, 0.55, 0.82)
    >>> round(m_r, 2), round(c_r, 2)
    (503.45, 409.09)
    """
    damping = gain * (1.0 - steady_ratio) / steady_ratio
    inertia = tau * (gain + damping) - gain * derivative_time
    return inertia, damping


@dataclass(frozen=True)
class PDController(Parameters):
    """A PD velocity controller of section 5.3: ``u = K (e + T_d de/dt)``, ``e = v_d - v``."""

    gain: float
    derivative_time: float

    positive = ("gain",)
    non_negative = ("derivative_time",)
    label = "PD controller"

    def blend(self, other: PDController, weight: float) -> PDController:
        w = weight
        return PDController(
            w * self.gain + (1.0 - w) * other.gain,
            w * self.derivative_time + (1.0 - w) * other.derivative_time,
        )


#: The two controllers of section 5.3 with the figures the paper gives for them.
CONTROLLER_1 = PDController(gain=50000.0, derivative_time=0.14)  # S_r = 0.99, tau = 0.15 s
CONTROLLER_2 = PDController(gain=500.0, derivative_time=0.484)  # S_r = 0.55, tau = 0.82 s

# Controller 1 is nearly insensitive to the robot (K = 50000 dwarfs C and M), so
# controller 2's figures fix M_r and C_r; controller 1 is then checked (docs/simulate.md).
_M_R, _C_R = section5_robot(CONTROLLER_2.gain, CONTROLLER_2.derivative_time, 0.55, 0.82)


@dataclass(frozen=True)
class Section5Plant(Parameters):
    """The one-DOF system of Fig. 7: admittance ``m, c``, robot ``M_r, C_r`` (eqs. 10-11, named
    as the axis plants' ``inertia`` and ``viscous_friction``), the damping strategy's ``D``
    (40000: ``S_r`` at ``eta = 0`` is controller 2's 0.55)."""

    mass: float = 18.0
    damping: float = 18.0
    inertia: float = _M_R
    viscous_friction: float = _C_R
    added_damping: float = 40000.0
    sample_period: float = SAMPLE_PERIOD

    positive = ("mass", "damping", "inertia", "viscous_friction", "sample_period")
    non_negative = ("added_damping",)

    scope = "plant"
    label = "plant section5"


class Section5State(NamedTuple):
    desired_velocity: float = 0.0
    velocity: float = 0.0


def section5_step(
    plant: Section5Plant,
    state: Section5State,
    force: float,
    controller: PDController,
    mass: float,
    damping: float,
    added_damping: float = 0.0,
) -> Section5State:
    """The Fig. 7 loop one period on with ``f_H`` held, exactly (docs/simulate.md)."""
    vd = admittance_step(state.desired_velocity, force, mass, damping, plant.sample_period)
    k, kt = controller.gain, controller.gain * controller.derivative_time
    inertia = plant.inertia + kt
    c = plant.viscous_friction + added_damping
    v = state.velocity + kt * (vd - state.desired_velocity) / inertia
    final = k * vd / (k + c)
    v = final + (v - final) * math.exp(-plant.sample_period * (k + c) / inertia)
    return Section5State(vd, v)
