"""The passivity observer (PO) and its controller's (PC) damping (Hannaford & Ryu 2002; docs/baselines.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ConfigError, DataError, arg, number
from ..observer.config import finite_number

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["PASSIVITY_COLUMNS", "PassivityResult", "passivity_observer"]

#: Timeline columns: s, N, m/s, W, J, N s/m.
PASSIVITY_COLUMNS = ("time", "force", "velocity", "power", "energy", "alpha")

#: Below this speed (signal units, m/s) the PC's damping is 0 rather than unbounded.
DEFAULT_VELOCITY_FLOOR = 1e-6


def check_period(sample_period: float) -> float:
    """``T_s`` as a float; ConfigError unless it is a positive number of seconds."""
    if not (math.isfinite(sample_period) and sample_period > 0.0):
        raise ConfigError(f"sample period must be a positive number of s, got {sample_period!r}")
    return float(sample_period)


class Timeline:
    """A baseline's result: its timeline is the arrays named in ``COLUMNS``, one entry per sample."""

    COLUMNS: ClassVar[tuple[str, ...]] = ()
    time: np.ndarray

    def __len__(self) -> int:
        return int(self.time.shape[0])

    def columns(self) -> dict[str, np.ndarray]:
        """The timeline as ``COLUMNS``, in that order."""
        return {name: getattr(self, name) for name in self.COLUMNS}

    def to_frame(self) -> pd.DataFrame:
        """The timeline as a DataFrame with the columns of :meth:`columns`."""
        import pandas as pd

        return pd.DataFrame(self.columns())


@dataclass(frozen=True)
class PassivityResult(Timeline):
    """The passivity observer's timeline, one entry per sample.

    Attributes
    ----------
    time, force, velocity : ndarray
        The input samples (s, N, m/s).
    power : ndarray
        ``f_n v_n`` (W), into the robot positive.
    energy : ndarray
        ``E_n = T_s Σ_{k<=n} f_k v_k`` (J).
    alpha : ndarray
        The PC's damping (N s/m), 0 while ``E >= 0``.
    sample_period : float
        ``T_s`` used (s).
    """

    time: np.ndarray
    force: np.ndarray
    velocity: np.ndarray
    power: np.ndarray
    energy: np.ndarray
    alpha: np.ndarray
    sample_period: float
    COLUMNS: ClassVar[tuple[str, ...]] = PASSIVITY_COLUMNS

    @property
    def active(self) -> np.ndarray:
        """Where the PO detects: ``E_n < 0``."""
        return self.energy < 0.0

    def to_text(self, force_name: str = "force", velocity_name: str = "velocity") -> str:
        """A few lines for a terminal: final and lowest energy, when ``E < 0``, largest ``α``."""
        t, e = self.time, self.energy
        low = int(np.argmin(e))
        top = int(np.argmax(self.alpha))
        active = self.active
        lines = [
            f"observer      passivity (Hannaford & Ryu 2002), force {force_name!r}, "
            f"velocity {velocity_name!r}",
            f"samples       {len(self)} over {float(t[-1] - t[0]):.3f} s, "
            f"T_s = {self.sample_period:.6g} s",
            f"final energy  {float(e[-1]):.4g} J (into the robot positive)",
            f"lowest energy {float(e[low]):.4g} J at t = {float(t[low]):.3f} s",
        ]
        if active.any():
            first = int(np.argmax(active))
            lines.append(
                f"E < 0         first at t = {float(t[first]):.3f} s, "
                f"{np.count_nonzero(active) * self.sample_period:.3f} s in all; "
                f"largest alpha {float(self.alpha[top]):.4g} N s/m at "
                f"t = {float(t[top]):.3f} s"
            )
        else:
            lines.append("E < 0         never (passive at the port: the PC would not act)")
        return "\n".join(lines) + "\n"


def passivity_observer(
    t: np.ndarray,
    force: np.ndarray,
    velocity: np.ndarray,
    *,
    sample_period: float | None = None,
    velocity_floor: float = DEFAULT_VELOCITY_FLOOR,
) -> PassivityResult:
    """Run the passivity observer and the PC's damping over whole arrays.

    Parameters
    ----------
    t : array_like
        Sample times (s), strictly increasing.
    force, velocity : array_like
        Force on the robot at the port (N) and port velocity (m/s), same length.
    sample_period : float, optional
        ``T_s`` (s); by default the median step of ``t``.
    velocity_floor : float
        ``v_ε`` (m/s): the PC's damping ``α = -E / (T_s v²)`` (N s/m) where ``E < 0`` and
        ``|v| >= v_ε``, else 0.

    Returns
    -------
    PassivityResult

    Raises
    ------
    DataError
        On unequal lengths, non-finite values or non-increasing times.

    Examples
    --------
    >>> r = passivity_observer([0.0, 0.5, 1.0], [1.0, -4.0, 2.0], [1.0, 1.0, -1.0])
    >>> r.energy.tolist(), r.alpha.tolist()
    ([0.5, -1.5, -2.5], [0.0, 3.0, 5.0])
    """
    from ..observer.offline import check_samples
    from ..observer.windows import sample_period as median_period

    t, f = check_samples(t, force)
    t, v = check_samples(t, velocity)
    if t.size == 0:
        raise DataError("the passivity observer needs at least one sample")
    ts = check_period(median_period(t) if sample_period is None else sample_period)
    floor = finite_number("velocity_floor", velocity_floor)
    if not floor >= 0.0:
        raise ConfigError(f"{arg('velocity_floor')} must be >= 0 m/s, got {number(floor)}")
    power = f * v
    energy = np.cumsum(power) * ts
    active = (energy < 0.0) & (np.abs(v) >= floor) & (v != 0.0)
    # divide only where active: elsewhere v may be 0
    alpha = np.divide(-energy, ts * (v * v), out=np.zeros(energy.shape), where=active)
    return PassivityResult(t, f, v, power, energy, alpha, ts)
