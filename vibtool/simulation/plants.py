"""Plant models for ``vibtool simulate``: frozen parameters and pure step functions.

Two models, both discrete at the paper's control period ``T_s = 2 ms``:

* :class:`Section5Plant`, the one-DOF system of Fig. 7 (section 5): admittance
  ``m, c`` (eq. 7/8), a PD velocity controller ``K, T_d`` and a robot of inertia
  ``M_r`` with damping ``C_r``, whose closed loop is eq. (9). ``M_r`` and ``C_r``
  are not given by the paper; :func:`section5_robot` derives them from the two
  controllers of section 5.3 through eqs. (10)-(11).
* :class:`AxisPlant` with a :class:`HumanArm`, one axis of the prototypes of
  section 7 held by a person: admittance, a proportional velocity controller with
  friction compensation (eq. 14), an actuator with delay and force limit, the
  robot's inertia with viscous and Coulomb friction, the hand gripping the
  handle and the arm pulling it toward an intended motion, noisy delayed sensors.

Parameter objects hold no simulation state; state moves through the step
functions (``state -> new state``), as in python-control's ``dynamics(t, x, u)``.
SI units throughout: kg, N, m, s.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np

from ..errors import ConfigError

__all__ = [
    "CONTROLLER_1",
    "CONTROLLER_2",
    "PLANTS",
    "TIME_STEP",
    "AxisPlant",
    "AxisState",
    "HumanArm",
    "PDController",
    "Section5Plant",
    "Section5State",
    "admittance_step",
    "axis_plant",
    "axis_step",
    "controller_force",
    "delay_steps",
    "Gains",
    "LoopState",
    "handle_force",
    "initial_loop_state",
    "linear_modes",
    "loop_step",
    "sense",
    "section5_robot",
    "section5_step",
    "sensor_noise",
    "steady_state_ratio",
    "time_constant",
    "tremor_force",
]

#: The control period of both prototypes (section 6), seconds.
TIME_STEP = 0.002


def _check_fields(
    obj: Any, what: str, positive: tuple[str, ...], non_negative: tuple[str, ...]
) -> None:
    """Turn every number field into a finite float and check its sign; name the bad value.

    ``what`` (``"plant slider"``, ``"arm"``) starts the message, so that ``mass``
    says whose mass it is.
    """
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.type in ("str", str) or value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{what}: {f.name} must be a number, was {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{what}: {f.name} must be finite, was {value!r}")
        object.__setattr__(obj, f.name, float(value))
    for names, ok, valid in (
        (positive, lambda x: x > 0, "> 0"),
        (non_negative, lambda x: x >= 0, ">= 0"),
    ):
        for name in names:
            if not ok(getattr(obj, name)):
                raise ConfigError(f"{what}: {name} must be {valid}, was {getattr(obj, name)!r}")


def delay_steps(delay: float, time_step: float = TIME_STEP, name: str = "delay") -> int:
    """A delay in seconds as a whole number of control periods.

    Raises
    ------
    ConfigError
        If ``delay`` is negative or not a whole multiple of ``time_step``
        (within 1e-9 relative), e.g. 0.003 s at 2 ms.
    """
    steps = delay / time_step
    whole = round(steps)
    if delay < 0 or abs(steps - whole) > 1e-9 * max(1.0, abs(steps)):
        raise ConfigError(
            f"{name} must be a whole number of {time_step * 1000:g} ms steps (>= 0), "
            f"was {delay!r} s ({steps:.4g} steps)"
        )
    return int(whole)


# -- section 5 (Fig. 7) --------------------------------------------------------------


def steady_state_ratio(gain: float, robot_damping: float) -> float:
    """``S_r = K / (K + C)``, eq. (10)."""
    return gain / (gain + robot_damping)


def time_constant(
    gain: float, derivative_time: float, robot_inertia: float, robot_damping: float
) -> float:
    """``tau = (M + K T_d) / (K + C)``, eq. (11), seconds."""
    return (robot_inertia + gain * derivative_time) / (gain + robot_damping)


def section5_robot(
    gain: float, derivative_time: float, steady_ratio: float, tau: float
) -> tuple[float, float]:
    """``(M_r, C_r)`` for which a PD controller gives ``S_r`` and ``tau`` (eqs. 10-11 inverted).

    ``C = K (1 - S_r) / S_r`` from eq. (10), then ``M = tau (K + C) - K T_d`` from
    eq. (11).

    Examples
    --------
    >>> m_r, c_r = section5_robot(500.0, 0.484, 0.55, 0.82)
    >>> round(m_r, 2), round(c_r, 2)
    (503.45, 409.09)
    """
    damping = gain * (1.0 - steady_ratio) / steady_ratio
    inertia = tau * (gain + damping) - gain * derivative_time
    return inertia, damping


@dataclass(frozen=True)
class PDController:
    """A PD velocity controller of section 5.3: ``u = K (e + T_d de/dt)``, ``e = v_d - v``.

    Attributes
    ----------
    gain : float
        ``K``, N per (m/s).
    derivative_time : float
        ``T_d``, s.
    """

    gain: float
    derivative_time: float

    def __post_init__(self) -> None:
        _check_fields(self, "PD controller", ("gain",), ("derivative_time",))

    def blend(self, other: PDController, weight: float) -> PDController:
        """``weight * self + (1 - weight) * other``, parameter by parameter."""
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
class Section5Plant:
    """The one-DOF system of Fig. 7: admittance, PD velocity controller, robot.

    Attributes
    ----------
    mass, damping : float
        Admittance virtual mass ``m`` (kg) and damping ``c`` (N s/m), the low
        values of section 5.1.1 (18, 18).
    robot_inertia, robot_damping : float
        ``M_r`` (kg) and ``C_r`` (N s/m), derived from eqs. (10)-(11).
    added_damping : float
        ``D``, N s/m, of the damping strategy, added to ``C_r`` as ``D (1 - eta)``;
        40000 makes ``S_r`` at ``eta = 0`` equal controller 2's 0.55.
    time_step : float
        Control period, s.
    """

    mass: float = 18.0
    damping: float = 18.0
    robot_inertia: float = _M_R
    robot_damping: float = _C_R
    added_damping: float = 40000.0
    time_step: float = TIME_STEP

    def __post_init__(self) -> None:
        _check_fields(
            self,
            "plant section5",
            ("mass", "damping", "robot_inertia", "robot_damping", "time_step"),
            ("added_damping",),
        )

    def replace(self, **changes: Any) -> Section5Plant:
        """A validated copy with some fields changed; None values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})


class Section5State(NamedTuple):
    """State of the Fig. 7 loop after a step: ``v_d`` and ``v`` (m/s)."""

    desired_velocity: float = 0.0
    velocity: float = 0.0


def admittance_step(
    desired_velocity: float, force: float, mass: float, damping: float, time_step: float
) -> float:
    """One step of eq. (8), ``m dv_d/dt + c v_d = f``, exact for a force held over the step."""
    target = force / damping
    return target + (desired_velocity - target) * math.exp(-damping * time_step / mass)


def section5_step(
    plant: Section5Plant,
    state: Section5State,
    force: float,
    controller: PDController,
    mass: float,
    damping: float,
    added_damping: float = 0.0,
) -> Section5State:
    """Advance the Fig. 7 loop by one period with the force ``f_H`` held (pure).

    The admittance gives the new ``v_d``. The PD term ``K T_d de/dt`` turns a
    jump of ``v_d`` into an impulse, which moves the inertia ``M_r`` by
    ``K T_d dv_d / (M_r + K T_d)``; between samples the loop is the first-order
    system of eq. (9), solved exactly: ``v`` relaxes to ``S_r v_d`` with the time
    constant ``tau`` of eq. (11). So eqs. (10)-(11) hold for any step size, and a
    controller blended per step (the adaptive law) stays stable. ``added_damping``
    (N s/m) adds to ``C_r`` for this step (the damping strategy).
    """
    vd = admittance_step(state.desired_velocity, force, mass, damping, plant.time_step)
    k, kt = controller.gain, controller.gain * controller.derivative_time
    inertia = plant.robot_inertia + kt
    c = plant.robot_damping + added_damping
    v = state.velocity + kt * (vd - state.desired_velocity) / inertia
    final = k * vd / (k + c)
    v = final + (v - final) * math.exp(-plant.time_step * (k + c) / inertia)
    return Section5State(vd, v)


# -- section 7: one axis held by a person -----------------------------------------------


@dataclass(frozen=True)
class AxisPlant:
    """One robot axis under admittance control (section 7), all values SI.

    Attributes
    ----------
    name : str
        ``slider`` or ``iad-x`` / ``iad-y``.
    mass, damping : float
        Admittance ``m`` (kg) and ``c`` (N s/m), the paper's values.
    gain : float
        ``K*``, the default proportional gain in the controller's own units
        (command per m/s), the paper's value.
    actuator_gain : float
        ``G_a``, newtons per unit of controller command (drive, motor and
        transmission), so the velocity loop's gain is ``K* G_a`` in N s/m.
    actuator_delay : float
        Delay from command to force, s (a whole number of periods).
    force_limit : float or None
        Largest actuator force, N; None: unlimited.
    inertia : float
        ``M_r``, moving inertia of the axis, kg.
    viscous_friction, coulomb_friction : float
        N s/m and N.
    friction_compensation : float
        Fraction of the friction model fed forward on ``v_d`` (1: exact).
    force_noise, velocity_noise : float
        Standard deviation of the sensors' white noise, N and m/s.
    force_delay, velocity_delay : float
        Sensor delays, s (whole numbers of periods).
    added_damping : float
        ``D``, N s/m, of the damping strategy (section 5.2): ``-D (1 - eta) v``.
    time_step : float
        Control period, s.
    """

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
    time_step: float = TIME_STEP

    def __post_init__(self) -> None:
        if self.force_limit == math.inf:  # "no limit", as on the command line
            object.__setattr__(self, "force_limit", None)
        _check_fields(
            self,
            f"plant {self.name}",
            ("mass", "damping", "gain", "actuator_gain", "inertia", "time_step"),
            (
                "viscous_friction",
                "coulomb_friction",
                "friction_compensation",
                "force_noise",
                "velocity_noise",
                "added_damping",
            ),
        )
        if self.force_limit is not None and not self.force_limit > 0:
            raise ConfigError(
                f"plant {self.name}: force_limit must be > 0 N (or inf for none), "
                f"was {self.force_limit!r}"
            )
        for name in ("actuator_delay", "force_delay", "velocity_delay"):
            delay_steps(getattr(self, name), self.time_step, name)

    @property
    def loop_gain(self) -> float:
        """``K* G_a``, the velocity loop's gain at ``eta = 1``, N s/m."""
        return self.gain * self.actuator_gain

    def steps(self, name: str) -> int:
        """A delay field (``actuator_delay``, ...) in control periods."""
        return delay_steps(getattr(self, name), self.time_step, name)

    def replace(self, **changes: Any) -> AxisPlant:
        """A validated copy with some fields changed; None values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})


@dataclass(frozen=True)
class HumanArm:
    """The operator's arm at the handle: hand mass, arm stiffness and damping, tremor.

    The hand grips the handle rigidly (it moves with it); the arm pulls it toward
    the intended position and velocity through a spring and a damper, and the
    muscles add physiological tremor (band-limited noise, 8-12 Hz).

    Attributes
    ----------
    mass : float
        Effective hand mass, kg.
    stiffness : float
        Arm stiffness toward the intended position, N/m (high for a stiff grip).
    damping : float
        Arm damping toward the intended velocity, N s/m.
    tremor : float
        RMS tremor force, N.
    """

    mass: float
    stiffness: float
    damping: float
    tremor: float = 0.0

    def __post_init__(self) -> None:
        _check_fields(self, "arm", (), ("mass", "stiffness", "damping", "tremor"))

    def replace(self, **changes: Any) -> HumanArm:
        """A validated copy with some fields changed; None values are ignored."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})


class AxisState(NamedTuple):
    """Mechanical state after a step: position (m), velocity (m/s), acceleration (m/s^2)."""

    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


class Gains(NamedTuple):
    """What a control strategy sets for one step from ``eta``.

    ``mass`` and ``damping`` are the admittance's ``m`` (kg) and ``c`` (N s/m);
    ``gain_scale`` multiplies the proportional gain and the friction
    compensation (eq. 14); ``damping_scale`` multiplies the added damping ``D``.
    """

    mass: float
    damping: float
    gain_scale: float = 1.0
    damping_scale: float = 0.0


class LoopState(NamedTuple):
    """State of the closed loop between two steps.

    ``forces`` and ``velocities`` are the last true handle forces and velocities,
    newest first, as many as the sensor delays have steps; ``commands`` are the
    actuator forces on their way, oldest first, as many as the actuator delay has
    steps. The delays are the lengths of these tuples.
    """

    axis: AxisState
    desired_velocity: float
    forces: tuple[float, ...]
    velocities: tuple[float, ...]
    commands: tuple[float, ...]


def initial_loop_state(plant: AxisPlant) -> LoopState:
    """Everything at rest at position 0, delay lines full of zeros."""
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
    """Actuator force command of the velocity controller, N, before the force limit.

    ``gain_scale * (K* G_a (v_d - v) + friction compensation) - D damping_scale v``:
    eq. (14) scales the proportional gain and the friction compensation by
    ``eta`` (``gain_scale``); the damping strategy adds ``D (1 - eta)``
    (``damping_scale``). Compensation uses ``v_d``, not the noisy measured
    velocity, so sensor noise cannot make it chatter; its sign is smoothed over
    +-5 mm/s.
    """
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
    """Force the hand puts on the handle (what the force sensor measures), N.

    The arm's spring and damper pull toward the intended motion, ``muscle`` adds
    tremor (or, without an arm, is the whole applied force); part of that force
    accelerates the hand itself, so the sensor also sees ``-m_h a``.
    """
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
    """Advance robot and hand by one period with the actuator force held (pure).

    Semi-implicit Euler: the damping terms (friction, arm) are taken at the new
    velocity, so they cannot destabilise the step; the spring at the old
    position. Coulomb friction is an impulse of at most ``F_c T_s``: a velocity
    it can stop is set to zero (sticking), so it never chatters through zero.
    """
    dt = plant.time_step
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
    """``(measured force, measured velocity)``: the delayed true values plus noise.

    ``force`` is the true handle force now; the delay is the length of the
    state's history (0: the present value).
    """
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
    """One control period of the closed loop (pure); return the new state and the applied force.

    Admittance (eq. 8) on the measured force gives ``v_d``; the velocity
    controller gives a force command, limited to ``+-force_limit`` and sent down
    the actuator's delay line; the force that comes out of it moves robot and hand
    (:func:`axis_step`) toward ``target = (position, velocity)`` of the arm.
    """
    measured_force, measured_velocity = measured
    vd = admittance_step(
        state.desired_velocity, measured_force, gains.mass, gains.damping, plant.time_step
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


def linear_modes(plant: AxisPlant, arm: HumanArm, gains: Gains) -> np.ndarray:
    """Continuous-time poles ``s = ln(z) / T_s`` of the loop linearised at rest, 1/s.

    Coulomb friction, the force limit and noise are left out (they are the
    nonlinear or random parts); the arm holds still at position 0. The step map
    is linear then, so its matrix is found exactly column by column. A pole with
    positive real part is a vibration that grows until a nonlinearity (the force
    limit) bounds it.
    """
    linear = plant.replace(coulomb_friction=0.0)
    linear = dataclasses.replace(linear, force_limit=None)
    base = initial_loop_state(linear)
    sizes = (len(base.forces), len(base.velocities), len(base.commands))
    n = 4 + sum(sizes)

    def to_state(x: np.ndarray) -> LoopState:
        a, b = 4, 4 + sizes[0]
        c = b + sizes[1]
        return LoopState(
            AxisState(*map(float, x[:3])),
            float(x[3]),
            tuple(map(float, x[a:b])),
            tuple(map(float, x[b:c])),
            tuple(map(float, x[c:])),
        )

    def step(x: np.ndarray) -> np.ndarray:
        state = to_state(x)
        force = handle_force(arm, state.axis, 0.0, 0.0)
        new, _ = loop_step(
            linear, arm, state, force, sense(state, force, 0.0, 0.0), gains, (0.0, 0.0)
        )
        return np.array(
            [*new.axis, new.desired_velocity, *new.forces, *new.velocities, *new.commands]
        )

    matrix = np.column_stack([step(e) for e in np.eye(n)])
    z = np.linalg.eigvals(matrix)
    z = z[np.abs(z) > 1e-12]  # pure delays (z = 0) are not modes
    return np.log(z.astype(complex)) / plant.time_step


def sensor_noise(
    plant: AxisPlant, arm: HumanArm, steps: int, seed: int | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded noise for a run: force sensor (N), velocity sensor (m/s), tremor (N).

    The same seed gives the same three arrays, so a run with and a run without
    the controller see exactly the same noise. Tremor is white noise band-passed
    to 8-12 Hz (physiological tremor) and scaled to ``arm.tremor`` RMS.
    """
    rng = np.random.default_rng(seed)
    force = plant.force_noise * rng.standard_normal(steps)
    velocity = plant.velocity_noise * rng.standard_normal(steps)
    return force, velocity, tremor_force(arm.tremor, steps, plant.time_step, rng)


def tremor_force(rms: float, steps: int, time_step: float, rng: np.random.Generator) -> np.ndarray:
    """White noise shaped to the 8-12 Hz band of physiological tremor, RMS ``rms``, N.

    The shape is the magnitude of a 2nd-order Butterworth band-pass applied in
    the frequency domain (numpy's FFT: scipy.signal would cost a second of
    import time per run), then scaled to the requested RMS.
    """
    white = rng.standard_normal(steps)
    if rms == 0.0 or steps < 2:
        return np.zeros(steps)
    f = np.fft.rfftfreq(steps, time_step)
    centre, width = math.sqrt(8.0 * 12.0), 12.0 - 8.0
    with np.errstate(divide="ignore"):
        detune = (f * f - centre * centre) / (f * width)
    gain = 1.0 / np.sqrt(1.0 + detune * detune)
    shaped = np.fft.irfft(np.fft.rfft(white) * gain, n=steps)
    return shaped * (rms / math.sqrt(float(np.mean(shaped * shaped))))


# -- the paper's two prototypes -----------------------------------------------------------

#: Values the paper gives (section 7) and the ones it does not, chosen in docs/simulate.md.
PLANTS: dict[str, dict[str, Any]] = {
    "slider": {
        "name": "slider",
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
        "name": "iad",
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
    """The paper's prototype ``name`` (``slider`` or ``iad``), ``overrides`` applied.

    ``axis`` picks the IAD's moving inertia (Table 2: 500 kg in X, 325 kg in Y);
    the slider has one axis. ``None`` overrides are ignored.

    Raises
    ------
    ConfigError
        For an unknown plant or axis, or an invalid parameter.
    """
    try:
        base = dict(PLANTS[name])
    except KeyError:
        raise ConfigError(f"unknown plant {name!r}; valid plants: {', '.join(PLANTS)}") from None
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
