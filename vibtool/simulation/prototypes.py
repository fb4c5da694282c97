"""The paper's two prototypes of section 7, the slider and the IAD, as :class:`AxisPlant`.

The values the paper gives, and the ones it does not, chosen and sourced in
docs/simulate.md.
"""

from __future__ import annotations

from typing import Any

from ..errors import ConfigError
from .axis import AxisPlant
from .names import PROTOTYPES, unknown_choice

__all__ = ["PROTOTYPE_PARAMETERS", "axis_plant"]

#: :class:`AxisPlant` fields of each prototype; the IAD's inertia is per axis (Table 2).
PROTOTYPE_PARAMETERS: dict[str, dict[str, Any]] = {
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
    """The paper's prototype ``name``, with some parameters changed.

    Parameters
    ----------
    name : str
        ``slider`` or ``iad`` (see :data:`~vibtool.simulation.names.PROTOTYPES`).
    axis : str
        The IAD's axis, ``x`` or ``y``: its moving inertia (Table 2: 500 kg in
        X, 325 kg in Y). The slider has one axis; ignored there.
    **overrides
        :class:`AxisPlant` fields to change; None values are ignored.

    Returns
    -------
    AxisPlant
        Named ``slider``, ``iad-x`` or ``iad-y``.

    Raises
    ------
    ConfigError
        For an unknown plant or axis, or an invalid parameter.
    """
    if name not in PROTOTYPES:
        raise unknown_choice("plant", name, PROTOTYPES)
    base = dict(PROTOTYPE_PARAMETERS[name])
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
