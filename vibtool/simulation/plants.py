"""Compatibility shim: the names ``vibtool.simulation.plants`` had before it was split.

Import from the modules that define them instead (:mod:`.section5`, :mod:`.axis`,
:mod:`.prototypes`, :mod:`.noise`, :mod:`.modes`, :mod:`.common`,
:mod:`.names`); this module goes once no importer is left. ``TIME_STEP`` is
now :data:`~vibtool.simulation.names.SAMPLE_PERIOD`, and the parameter table
``PLANTS`` is :data:`~vibtool.simulation.prototypes.PROTOTYPE_PARAMETERS`
(:data:`vibtool.simulation.names.PLANTS` is the tuple of plant names).
"""

from __future__ import annotations

from .axis import (
    AxisPlant,
    AxisState,
    Gains,
    HumanArm,
    LoopState,
    axis_step,
    controller_force,
    handle_force,
    initial_loop_state,
    loop_step,
    sense,
)
from .common import admittance_step, delay_steps
from .modes import linear_modes
from .names import SAMPLE_PERIOD as TIME_STEP
from .noise import sensor_noise, tremor_force
from .prototypes import PROTOTYPE_PARAMETERS as PLANTS
from .prototypes import axis_plant
from .section5 import (
    CONTROLLER_1,
    CONTROLLER_2,
    PDController,
    Section5Plant,
    Section5State,
    section5_robot,
    section5_step,
    steady_state_ratio,
    time_constant,
)

__all__ = [
    "CONTROLLER_1",
    "CONTROLLER_2",
    "PLANTS",
    "TIME_STEP",
    "AxisPlant",
    "AxisState",
    "Gains",
    "HumanArm",
    "LoopState",
    "PDController",
    "Section5Plant",
    "Section5State",
    "admittance_step",
    "axis_plant",
    "axis_step",
    "controller_force",
    "delay_steps",
    "handle_force",
    "initial_loop_state",
    "linear_modes",
    "loop_step",
    "section5_robot",
    "section5_step",
    "sense",
    "sensor_noise",
    "steady_state_ratio",
    "time_constant",
    "tremor_force",
]
