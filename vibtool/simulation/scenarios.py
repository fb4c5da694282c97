"""What the person does in each scenario: the arm, its intended motion, the force profile.

``free-move`` (a relaxed arm moving back and forth, as Fig. 13), ``stiff-hold``
(a stiff grip holding still), ``stiff-move`` (a stiff grip moving at the speed
of Fig. 16) and ``profile`` (no arm: the open-loop force input of Fig. 8).
Values and their sources are in docs/simulate.md.
"""

from __future__ import annotations

import math

import numpy as np

from .axis import HumanArm
from .names import SAMPLE_PERIOD

__all__ = [
    "DEFAULT_DURATION",
    "FREE_FREQUENCY",
    "FREE_SPEED",
    "HOLD_OFFSET",
    "MOVE_RAMP",
    "MOVE_SPEED",
    "default_arm",
    "force_profile",
    "intention",
]

#: Seconds per run of each scenario when none is asked for.
DEFAULT_DURATION = {"free-move": 10.0, "stiff-hold": 10.0, "stiff-move": 6.0, "profile": 40.0}
#: Intended motion of free-move: back and forth at 0.4 Hz, 0.3 m/s peak (as Fig. 13).
FREE_FREQUENCY, FREE_SPEED = 0.4, 0.3
#: stiff-hold: the hand holds 1 mm from where the robot starts (a minimal perturbation).
HOLD_OFFSET = 0.001
#: stiff-move: the intended speed of Fig. 16, reached smoothly over 0.5 s.
MOVE_SPEED, MOVE_RAMP = 0.5, 0.5


def default_arm(plant: str, scenario: str) -> HumanArm:
    """The operator's arm for a scenario: relaxed for free motion, stiff otherwise.

    Hand mass 0.8 kg; relaxed arm 300 N/m, 15 N s/m, 0.1 N tremor; stiff arm
    5000 N/m with damping 150 N s/m on the slider and 100 N s/m on the IAD,
    0.5 N tremor (docs/simulate.md).

    Parameters
    ----------
    plant : str
        ``slider`` or ``iad``.
    scenario : str
        A closed-loop scenario.

    Returns
    -------
    HumanArm
    """
    if scenario == "free-move":
        return HumanArm(mass=0.8, stiffness=300.0, damping=15.0, tremor=0.1)
    damping = 100.0 if plant == "iad" else 150.0
    return HumanArm(mass=0.8, stiffness=5000.0, damping=damping, tremor=0.5)


def _smoothstep(t: np.ndarray, t1: float) -> np.ndarray:
    s = np.clip(t / t1, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def intention(scenario: str, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The motion the arm pulls toward in a closed-loop scenario.

    Parameters
    ----------
    scenario : str
        ``free-move``, ``stiff-hold`` or ``stiff-move``.
    time : numpy.ndarray
        Sample times, s, one control period apart from 0.

    Returns
    -------
    tuple of numpy.ndarray
        ``(position, velocity)``, m and m/s.
    """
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
    """The open-loop force input of Fig. 8.

    Low-frequency sine 0-13 s (20 N at 0.25 Hz), constant 10 N 13-20 s,
    high-frequency sine 20-30 s (20 N at 8 Hz about 10 N), constant 10 N after.
    The paper gives the shape, not the numbers; these are chosen
    (docs/simulate.md).

    Parameters
    ----------
    time : numpy.ndarray
        Sample times, s.

    Returns
    -------
    numpy.ndarray
        Force, N.
    """
    low = 20.0 * np.sin(2.0 * math.pi * 0.25 * time)
    high = 10.0 + 20.0 * np.sin(2.0 * math.pi * 8.0 * (time - 20.0))
    return np.select([time < 13.0, time < 20.0, time < 30.0], [low, 10.0, high], 10.0)
