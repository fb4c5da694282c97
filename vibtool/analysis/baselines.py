"""The baselines of ``analyze --observer passivity|spectral``: read, observe, write the timeline."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from ..errors import InputError, arg
from ..outputs.writers import write_columns
from ..series.request import SignalRequest
from .inputs import given_period, read_columns
from .plan import OutputPlan
from .reports import BaselineReport

if TYPE_CHECKING:
    from ..baselines.spectral import SpectralConfig

__all__ = ["analyze_passivity", "analyze_spectral"]


def _write_timeline(
    columns: dict[str, np.ndarray], plan: OutputPlan, stdout: BinaryIO | None
) -> None:
    fmt = plan.timeline_format
    plan.write({"timeline": lambda path: write_columns(path, fmt, columns)})
    if "timeline" not in plan.files() and fmt != "table":
        write_columns(stdout or sys.stdout.buffer, fmt, columns)


def analyze_passivity(
    source: str | Path,
    request: SignalRequest,
    force_column: str | None,
    velocity_column: str | None,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
    *,
    velocity_floor: float | None = None,
) -> BaselineReport:
    """Read a force and a velocity column, run the passivity observer, write its timeline.

    ``force_column`` (N, on the robot) and ``velocity_column`` (m/s, at the same port)
    may be two topics of one message log: the force is then interpolated onto the
    velocity's times where both have data. ``velocity_floor`` is ``v_ε`` (m/s). The
    timeline (:data:`vibtool.baselines.passivity.PASSIVITY_COLUMNS`) goes to its file
    or to ``stdout``. InputError if a column is not given or not in the log, DataError
    if the two cannot be put on one time base.
    """
    from ..baselines.passivity import DEFAULT_VELOCITY_FLOOR, passivity_observer

    if not force_column or not velocity_column:
        raise InputError(
            f"{arg('observer', 'passivity')} needs {arg('force_column', 'COL')} and "
            f"{arg('velocity_column', 'COL')} (the force on the robot and the velocity at "
            "the same port); 'vibtool topics LOG' lists the columns"
        )
    signals = read_columns(
        source,
        request,
        {"force_column": force_column, "velocity_column": velocity_column},
        base="velocity_column",
    )
    f, v = signals["force_column"], signals["velocity_column"]
    result = passivity_observer(
        f.time,
        f.value,
        v.value,
        sample_period=given_period(request, f.time_name),
        velocity_floor=DEFAULT_VELOCITY_FLOOR if velocity_floor is None else velocity_floor,
    )
    _write_timeline(result.columns(), plan, stdout)
    notes = tuple(dict.fromkeys(f.notes + v.notes))  # once each, in order
    return BaselineReport(result.to_text(f.name, v.name), notes, result)


def analyze_spectral(
    source: str | Path,
    request: SignalRequest,
    config: SpectralConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
) -> BaselineReport:
    """Read one signal, run the frequency-domain observer, write its timeline
    (:data:`vibtool.baselines.spectral.SPECTRAL_COLUMNS`); parameters as for
    :func:`analyze_passivity`, and its ``config``.

    Raises
    ------
    InputError, DataError, ConfigError
        From reading the log, the samples, or a cut-off above the highest bin.
    """
    from ..baselines.spectral import spectral_observer
    from ..readers import read_signal

    signal = read_signal(source, request)
    result = spectral_observer(
        signal.time, signal.value, config, sample_period=given_period(request, signal.time_name)
    )
    notes = signal.notes
    if len(result) < config.window_samples:
        notes += (
            f"the log has {len(result)} samples, fewer than the FFT window of "
            f"{config.window_samples}: the index is 0 throughout",
        )
    _write_timeline(result.columns(), plan, stdout)
    return BaselineReport(result.to_text(signal.name), notes, result, float(np.max(result.index)))
