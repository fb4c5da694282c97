"""What ``eta`` adapts: the three strategies, as ``eta -> settings`` for each plant.

* ``gain`` (eq. 14, default): proportional gain and friction compensation times
  ``eta``; on the section-5 plant the PD controller blended from the first
  controller of section 5.3 (``eta = 1``) to the second (``eta = 0``);
* ``admittance`` (section 5.1.1): ``m`` and ``c`` from their low values
  (``eta = 1``) to ``ratio`` times them (``eta = 0``), as 18 to 180;
* ``damping`` (section 5.2): a damping force ``D (1 - eta) v`` added.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from .axis import AxisPlant, Gains
from .names import STRATEGIES, unknown_choice
from .section5 import CONTROLLER_1, CONTROLLER_2, PDController, Section5Plant

__all__ = ["Section5Gains", "axis_strategy", "section5_strategy"]


class Section5Gains(NamedTuple):
    """What a strategy sets for one step of the Fig. 7 loop.

    ``controller`` is the PD controller, ``mass`` and ``damping`` the
    admittance's ``m`` (kg) and ``c`` (N s/m), ``added_damping`` is added to
    ``C_r`` (N s/m).
    """

    controller: PDController
    mass: float
    damping: float
    added_damping: float


def _blend(eta: float, at_one: float, at_zero: float) -> float:
    return at_zero + eta * (at_one - at_zero)


def axis_strategy(strategy: str, plant: AxisPlant, ratio: float) -> Callable[[float], Gains]:
    """The strategy ``strategy`` for an axis plant.

    Parameters
    ----------
    strategy : str
        One of :data:`~vibtool.simulation.names.STRATEGIES`.
    plant : AxisPlant
        Its ``m`` and ``c`` are the values at ``eta = 1``.
    ratio : float
        ``admittance``: ``m`` and ``c`` at ``eta = 0`` over their values at 1.

    Returns
    -------
    callable
        ``eta -> Gains``.

    Raises
    ------
    ConfigError
        For an unknown strategy.
    """
    m, c = plant.mass, plant.damping
    if strategy == "gain":
        return lambda eta: Gains(m, c, eta, 0.0)
    if strategy == "admittance":
        return lambda eta: Gains(_blend(eta, m, ratio * m), _blend(eta, c, ratio * c), 1.0, 0.0)
    if strategy == "damping":
        return lambda eta: Gains(m, c, 1.0, 1.0 - eta)
    raise unknown_choice("strategy", strategy, STRATEGIES)


def section5_strategy(
    strategy: str, plant: Section5Plant, ratio: float
) -> Callable[[float], Section5Gains]:
    """The strategy ``strategy`` for the Fig. 7 plant.

    Parameters
    ----------
    strategy : str
        One of :data:`~vibtool.simulation.names.STRATEGIES`.
    plant : Section5Plant
        Its ``m``, ``c`` (at ``eta = 1``) and ``D``.
    ratio : float
        ``admittance``: ``m`` and ``c`` at ``eta = 0`` over their values at 1.

    Returns
    -------
    callable
        ``eta -> Section5Gains``.

    Raises
    ------
    ConfigError
        For an unknown strategy.
    """
    m, c = plant.mass, plant.damping
    if strategy == "gain":
        return lambda eta: Section5Gains(CONTROLLER_1.blend(CONTROLLER_2, eta), m, c, 0.0)
    if strategy == "admittance":
        return lambda eta: Section5Gains(
            CONTROLLER_1, _blend(eta, m, ratio * m), _blend(eta, c, ratio * c), 0.0
        )
    if strategy == "damping":
        return lambda eta: Section5Gains(CONTROLLER_1, m, c, plant.added_damping * (1.0 - eta))
    raise unknown_choice("strategy", strategy, STRATEGIES)
