"""One axis of the prototypes of section 7, held by a person: parameters and pure steps.

Admittance, a proportional velocity controller with friction compensation
(eq. 14), an actuator with delay and force limit, the robot's inertia with
viscous and Coulomb friction, the hand gripping the handle and the arm pulling
it toward an intended motion, delayed sensors. :class:`AxisPlant` and
:class:`HumanArm` hold parameters only; state moves through the step
functions (``state -> new state``), as in python-control's ``dynamics(t, x, u)``.
SI units throughout: kg, N, m, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from ..errors import ConfigError
from .common import admittance_step, check_fields, delay_steps, replace_given
from .names import SAMPLE_PERIOD

__all__ = [
    "AxisPlant",
    "AxisState",
    "Gains",
    "HumanArm",
    "LoopState",
    "axis_step",
    "controller_force",
    "handle_force",
    "initial_loop_state",
    "loop_step",
    "sense",
]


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
    sample_period : float
        Control period ``T_s``, s.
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
    sample_period: float = SAMPLE_PERIOD

    def __post_init__(self) -> None:
        if self.force_limit == math.inf:  # "no limit", as on the command line
            object.__setattr__(self, "force_limit", None)
        check_fields(
            self,
            f"plant {self.name}",
            ("mass", "damping", "gain", "actuator_gain", "inertia", "sample_period"),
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
            delay_steps(getattr(self, name), self.sample_period, name)

    @property
    def loop_gain(self) -> float:
        """``K* G_a``, the velocity loop's gain at ``eta = 1``, N s/m."""
        return self.gain * self.actuator_gain

    def steps(self, name: str) -> int:
        """A delay field (``actuator_delay``, ...) in control periods."""
        return delay_steps(getattr(self, name), self.sample_period, name)

    def replace(self, **changes: Any) -> AxisPlant:
        """A validated copy with some fields changed; None values are ignored."""
        return replace_given(self, changes)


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
        check_fields(self, "arm", (), ("mass", "stiffness", "damping", "tremor"))

    def replace(self, **changes: Any) -> HumanArm:
        """A validated copy with some fields changed; None values are ignored."""
        return replace_given(self, changes)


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
    """Everything at rest at position 0, delay lines full of zeros.

    Parameters
    ----------
    plant : AxisPlant
        Its delays set the lengths of the delay lines.

    Returns
    -------
    LoopState
    """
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

    Parameters
    ----------
    plant : AxisPlant
        Gains, friction model and ``D``.
    desired_velocity, measured_velocity : float
        ``v_d`` and the measured ``v``, m/s.
    gain_scale, damping_scale : float
        From the strategy's :class:`Gains`.

    Returns
    -------
    float
        The command, N.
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

    Parameters
    ----------
    arm : HumanArm
        The arm holding the handle.
    state : AxisState
        The handle's (and hand's) motion now.
    target_position, target_velocity : float
        The intended motion, m and m/s.
    muscle : float
        Tremor force, N.

    Returns
    -------
    float
        The handle force, N.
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

    Parameters
    ----------
    plant : AxisPlant
        Inertia, friction and the control period.
    arm : HumanArm
        The arm holding the handle.
    state : AxisState
        Motion before the step.
    actuator_force : float
        N, held over the step.
    target_position, target_velocity : float
        The intended motion, m and m/s.
    muscle : float
        Tremor (or applied) force, N.

    Returns
    -------
    AxisState
        Motion after the step.
    """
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
    """The delayed true force and velocity plus noise.

    Parameters
    ----------
    state : LoopState
        Its histories' lengths are the sensor delays (0: the present value).
    force : float
        The true handle force now, N.
    force_noise, velocity_noise : float
        This step's noise samples, N and m/s.

    Returns
    -------
    tuple of float
        ``(measured force, measured velocity)``, N and m/s.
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
    """One control period of the closed loop (pure).

    Admittance (eq. 8) on the measured force gives ``v_d``; the velocity
    controller gives a force command, limited to ``+-force_limit`` and sent down
    the actuator's delay line; the force that comes out of it moves robot and hand
    (:func:`axis_step`) toward the arm's target.

    Parameters
    ----------
    plant : AxisPlant
        The axis.
    arm : HumanArm
        The arm holding the handle.
    state : LoopState
        The loop before the step.
    force : float
        The true handle force now, N (enters the force sensor's delay line).
    measured : tuple of float
        ``(force, velocity)`` the controller sees, from :func:`sense`.
    gains : Gains
        What the strategy set for this step.
    target : tuple of float
        The arm's intended ``(position, velocity)``, m and m/s.
    muscle : float
        Tremor (or applied) force, N.

    Returns
    -------
    tuple of (LoopState, float)
        The new state and the actuator force applied over the step, N.
    """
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
