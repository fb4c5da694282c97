"""What both plant models share: parameter checks, delays in steps, the admittance (eq. 8).

The plant models are frozen descriptions with pure step functions (as
python-control's ``dynamics(t, x, u, params)``); these helpers validate their
fields and make changed copies. SI units throughout: kg, N, m, s.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import fields
from typing import TYPE_CHECKING, Any, TypeVar

from ..errors import ConfigError, number, quote
from .names import SAMPLE_PERIOD

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = ["MAX_DELAY", "admittance_step", "check_fields", "delay_steps", "replace_given"]

T = TypeVar("T", bound="DataclassInstance")

#: Below this ``c T_s / m`` the admittance step is computed without ``f / c`` (the
#: prototypes' are 1e-3 to 0.1, so their runs are computed as they always were).
SMALL_DECAY = 1e-6
#: Longest sensor or actuator delay, s: each step copies the delay lines, so their length
#: bounds the cost of every step.
MAX_DELAY = 1.0


def check_fields(
    obj: Any, what: str, positive: tuple[str, ...], non_negative: tuple[str, ...]
) -> None:
    """Turn every number field of a frozen dataclass into a finite float; check signs.

    Parameters
    ----------
    obj : dataclass instance
        Its fields are replaced in place (``object.__setattr__``), so this is for
        ``__post_init__``. Fields annotated ``str`` and fields that are None are
        skipped.
    what : str
        Starts each message (``"plant slider"``, ``"arm"``), so that ``mass``
        says whose mass it is.
    positive, non_negative : tuple of str
        Fields that must be > 0 and >= 0.

    Returns
    -------
    None

    Raises
    ------
    ConfigError
        Naming the field and its value: not a number, not finite, wrong sign.
    """
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.type in ("str", str) or value is None:
            continue
        # the plain field name, not arg(): its flag is not always --name (--virtual-mass)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ConfigError(f"{what}: {f.name} must be a number, was {quote(value)}")
        try:
            as_float = float(value)
        except OverflowError:  # an integer of more than 308 digits
            as_float = math.inf
        if not math.isfinite(as_float):
            raise ConfigError(f"{what}: {f.name} must be finite, was {quote(value, 30)}")
        object.__setattr__(obj, f.name, as_float)
    for names, ok, valid in (
        (positive, lambda x: x > 0, "> 0"),
        (non_negative, lambda x: x >= 0, ">= 0"),
    ):
        for name in names:
            if not ok(getattr(obj, name)):
                raise ConfigError(f"{what}: {name} must be {valid}, was {getattr(obj, name)!r}")


def replace_given(obj: T, changes: dict[str, Any]) -> T:
    """A copy of the frozen dataclass ``obj`` with the changes that are not None.

    Parameters
    ----------
    obj : dataclass instance
        The original; validated again in the copy's ``__post_init__``.
    changes : dict
        Field names and new values; None values are ignored.

    Returns
    -------
    Same type as ``obj``
    """
    given = {k: v for k, v in changes.items() if v is not None}
    return dataclasses.replace(obj, **given)


def delay_steps(delay: float, sample_period: float = SAMPLE_PERIOD, name: str = "delay") -> int:
    """A delay in seconds as a whole number of control periods.

    Parameters
    ----------
    delay : float
        Seconds, >= 0.
    sample_period : float
        The control period ``T_s``, seconds.
    name : str
        The parameter's name, for the message.

    Returns
    -------
    int
        ``delay / sample_period``.

    Raises
    ------
    ConfigError
        If ``delay`` is negative or not a whole multiple of ``sample_period``
        (within 1e-9 relative), e.g. 0.003 s at 2 ms.
    """
    if not delay <= MAX_DELAY:  # NaN too
        raise ConfigError(
            f"{name} must be at most {number(MAX_DELAY)} s (the loop carries its delay line "
            f"from step to step; the prototypes' delays are a few ms), was {number(delay)} s"
        )
    steps = delay / sample_period
    whole = round(steps)
    if delay < 0 or abs(steps - whole) > 1e-9 * max(1.0, abs(steps)):
        raise ConfigError(
            f"{name} must be a whole number of {sample_period * 1000:g} ms steps (>= 0), "
            f"was {delay!r} s ({steps:.4g} steps)"
        )
    return int(whole)


def admittance_step(
    desired_velocity: float, force: float, mass: float, damping: float, sample_period: float
) -> float:
    """One step of eq. (8), ``m dv_d/dt + c v_d = f``, exact for a force held over the step.

    Parameters
    ----------
    desired_velocity : float
        ``v_d`` before the step, m/s.
    force : float
        ``f``, N, held over the step.
    mass, damping : float
        ``m`` (kg) and ``c`` (N s/m).
    sample_period : float
        The step, seconds.

    Returns
    -------
    float
        ``v_d`` after the step, m/s.
    """
    decay = damping * sample_period / mass
    if decay < SMALL_DECAY:
        # f/c would be huge and (v_d - f/c) lose v_d to rounding (f/c overflows at c =
        # 5e-324): the same solution written without it, (1 - e^-a)/c = (T_s/m)(1 - e^-a)/a
        gain = 1.0 if decay == 0.0 else -math.expm1(-decay) / decay
        return desired_velocity * math.exp(-decay) + force * sample_period / mass * gain
    target = force / damping
    return target + (desired_velocity - target) * math.exp(-damping * sample_period / mass)
