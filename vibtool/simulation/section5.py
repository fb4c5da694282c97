"""The one-DOF system of Fig. 7 (section 5): admittance, PD velocity controller, robot.

``M_r`` and ``C_r`` are not given by the paper; :func:`section5_robot` derives them from the
two controllers of section 5.3 through eqs. (10)-(11).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from .names import SAMPLE_PERIOD
from .plants import Parameters, admittance_step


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
    """A PD velocity controller of section 5.3: ``u = K (e + T_d de/dt)``, ``e = v_d - v``.

    ``gain`` is ``K`` (N per m/s), ``derivative_time`` is ``T_d`` (s).
    """

    gain: float
    derivative_time: float

    positive = ("gain",)
    non_negative = ("derivative_time",)

    def label(self) -> str:
        return "PD controller"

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
class Section5Plant(Parameters):
    """The one-DOF system of Fig. 7: admittance ``m, c``, robot ``M_r, C_r`` (eqs. 10-11).

    ``added_damping`` is the damping strategy's ``D``, added to ``C_r`` as
    ``D (1 - eta)``; 40000 makes ``S_r`` at ``eta = 0`` equal controller 2's 0.55.
    """

    mass: float = 18.0
    damping: float = 18.0
    robot_inertia: float = _M_R
    robot_damping: float = _C_R
    added_damping: float = 40000.0
    sample_period: float = SAMPLE_PERIOD

    positive = ("mass", "damping", "robot_inertia", "robot_damping", "sample_period")
    non_negative = ("added_damping",)

    def label(self) -> str:
        return "plant section5"


class Section5State(NamedTuple):
    """State of the Fig. 7 loop after a step: ``v_d`` and ``v`` (m/s)."""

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
    """Advance the Fig. 7 loop by one period with ``f_H`` held, exactly (pure; docs/simulate.md)."""
    vd = admittance_step(state.desired_velocity, force, mass, damping, plant.sample_period)
    k, kt = controller.gain, controller.gain * controller.derivative_time
    inertia = plant.robot_inertia + kt
    c = plant.robot_damping + added_damping
    v = state.velocity + kt * (vd - state.desired_velocity) / inertia
    final = k * vd / (k + c)
    v = final + (v - final) * math.exp(-plant.sample_period * (k + c) / inertia)
    return Section5State(vd, v)
