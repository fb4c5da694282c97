"""The one table of flags: a library message's :func:`vibtool.errors.arg` (``dedupe=True``)
is shown on the command line as the flag that sets it (``--dedupe``)."""

from __future__ import annotations

from ..errors import spell

#: Library names whose flag is not ``--`` + the name with ``-`` for ``_``.
FLAG_EXCEPTIONS: dict[str, str] = {
    "overwrite": "--force",
    "fmt": "--format",
    "source": "--from",
    "f_low": "--fl",
    "f_high": "--fh",
    "scenarios": "--scenario",
    # compare_log(force=..., velocity=...): the port's columns
    "force": "--force-column",
    "velocity": "--velocity-column",
    # SpectralConfig's fields
    "window_samples": "--fft-window",
    "window": "--fft-taper",
    "threshold": "--spectral-threshold",
    # SimulationRequest(control=False) is --no-control
    "control": "--no-control",
    # simulate's plant and arm fields (plant.inertia: --inertia)
    "plant.mass": "--virtual-mass",
    "plant.damping": "--virtual-damping",
    "arm.mass": "--hand-mass",
    "arm.stiffness": "--arm-stiffness",
    "arm.damping": "--arm-damping",
}


def flag_of(name: str) -> str:
    """The flag that sets the library argument or field ``name`` (``time_unit``: ``--time-unit``)."""
    plain = name.removeprefix("plant.").removeprefix("arm.")
    return FLAG_EXCEPTIONS.get(name, "--" + plain.replace("_", "-"))


def spelled(message: str) -> str:
    """A library message with its :func:`~vibtool.errors.arg` references spelled as flags."""
    return spell(message, flag_of)
