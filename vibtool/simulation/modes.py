"""Why an axis vibrates: the poles of its closed loop linearised at rest.

A pole with positive real part is a vibration that grows until a nonlinearity
(the force limit) bounds it; docs/simulate.md tabulates them for the scenarios.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .axis import (
    AxisPlant,
    AxisState,
    Gains,
    HumanArm,
    LoopState,
    handle_force,
    initial_loop_state,
    loop_step,
    sense,
)

__all__ = ["linear_modes"]


def linear_modes(plant: AxisPlant, arm: HumanArm, gains: Gains) -> np.ndarray:
    """Continuous-time poles ``s = ln(z) / T_s`` of the loop linearised at rest, 1/s.

    Coulomb friction, the force limit and noise are left out (they are the
    nonlinear or random parts); the arm holds still at position 0. The step map
    is linear then, so its matrix is found exactly column by column.

    Parameters
    ----------
    plant : AxisPlant
        The axis.
    arm : HumanArm
        The arm holding the handle.
    gains : Gains
        The strategy's setting (e.g. ``eta = 1``: full gains).

    Returns
    -------
    numpy.ndarray
        Complex poles, 1/s; pure delays (``z = 0``) are not modes and left out.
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
    z = z[np.abs(z) > 1e-12]
    return np.log(z.astype(complex)) / plant.sample_period
