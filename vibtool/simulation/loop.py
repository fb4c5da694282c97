"""The closed loop with the observer in it, step by step, for each kind of plant.

Every control period the :class:`~vibtool.observer.streaming.StreamingObserver`
sees the **measured velocity** (the signal the paper's section 7 observes, and
the one its presets are scaled for), and its control ratio ``eta`` drives a
strategy (:mod:`.strategies`). A run returns its timeline's columns
(:data:`~vibtool.simulation.timeline.TIMELINE_COLUMNS`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from ..errors import DataError, number
from ..observer.config import ObserverConfig
from .axis import AxisPlant, Gains, HumanArm, handle_force, initial_loop_state, loop_step, sense
from .noise import sensor_noise
from .scenarios import force_profile, intention
from .section5 import Section5Plant, Section5State, section5_step
from .strategies import Section5Gains
from .timeline import TIMELINE_COLUMNS

__all__ = ["VELOCITY_BOUND", "run_axis", "run_section5"]

#: Beyond this speed (m/s), of the robot or of what the admittance commands, the
#: simulation has gone unstable, whatever the plant.
VELOCITY_BOUND = 100.0


def _unstable(k: int, dt: float, state: Mapping[str, float]) -> DataError:
    shown = ", ".join(f"{name} = {number(value)}" for name, value in state.items())
    return DataError(
        f"the simulation went unstable at step {k} (t = {k * dt:.3f} s): {shown}; "
        f"check the plant, noise and tremor parameters (a force limit bounds a vibration, "
        f"none lets it grow)"
    )


def run_axis(
    plant: AxisPlant,
    arm: HumanArm,
    scenario: str,
    gains_of: Callable[[float], Gains],
    config: ObserverConfig,
    held_eta: float | None,
    steps: int,
    seed: int | None,
) -> dict[str, np.ndarray]:
    """The closed loop of one axis held by a person, with the observer in it.

    Parameters
    ----------
    plant : AxisPlant
        The axis.
    arm : HumanArm
        The arm; for ``profile`` an arm of zeros (the force profile is applied).
    scenario : str
        One of :data:`~vibtool.simulation.names.SCENARIOS`.
    gains_of : callable
        The strategy, ``eta -> Gains`` (:func:`~.strategies.axis_strategy`).
    config : ObserverConfig
        The observer's parameters.
    held_eta : float or None
        None applies the observer's ``eta``; a number is applied instead (the
        observer still runs, so ``index`` shows what it saw).
    steps : int
        Control periods.
    seed : int or None
        Seed of sensor noise and tremor.

    Returns
    -------
    dict of str to numpy.ndarray
        The timeline's columns.

    Raises
    ------
    DataError
        If the velocity or the desired velocity leaves :data:`VELOCITY_BOUND` (names
        the step and state).
    """
    from ..observer.streaming import StreamingObserver

    dt = plant.sample_period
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
        if not (
            abs(new.axis.velocity) < VELOCITY_BOUND and abs(new.desired_velocity) < VELOCITY_BOUND
        ):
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


def run_section5(
    plant: Section5Plant,
    gains_of: Callable[[float], Section5Gains],
    config: ObserverConfig,
    held_eta: float | None,
    steps: int,
) -> dict[str, np.ndarray]:
    """Fig. 7 driven by the force profile of Fig. 8 (noise-free, as the paper's section 5).

    Parameters
    ----------
    plant : Section5Plant
        The robot and admittance.
    gains_of : callable
        The strategy, ``eta -> Section5Gains`` (:func:`~.strategies.section5_strategy`).
    config : ObserverConfig
        The observer's parameters.
    held_eta : float or None
        None applies the observer's ``eta``; a number is applied instead.
    steps : int
        Control periods.

    Returns
    -------
    dict of str to numpy.ndarray
        The timeline's columns (the measured values are the true ones).

    Raises
    ------
    DataError
        If the velocity or the desired velocity leaves :data:`VELOCITY_BOUND`.
    """
    from ..observer.streaming import StreamingObserver

    dt = plant.sample_period
    time = np.arange(steps) * dt
    forces = force_profile(time)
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
        if not (abs(new.velocity) < VELOCITY_BOUND and abs(new.desired_velocity) < VELOCITY_BOUND):
            raise _unstable(
                k, dt, {"velocity": new.velocity, "desired_velocity": new.desired_velocity}
            )
        state = new
    return dict(zip(TIMELINE_COLUMNS, np.array(rows).T, strict=True))
