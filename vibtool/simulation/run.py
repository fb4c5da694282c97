"""Compatibility shim: the names ``vibtool.simulation.run`` had before it was split.

Import from the modules that define them instead; this module goes once no
importer is left (see vibtool/simulation/__init__.py for the layout).
"""

from __future__ import annotations

from .comparison import Comparison
from .engine import simulate, simulate_run
from .files import check_outputs, timeline_format, write_outputs
from .loop import VELOCITY_BOUND
from .metrics import (
    ENVELOPE_WINDOW,
    HUMAN_BAND_HZ,
    VIBRATION_THRESHOLD,
    RunMetrics,
    high_pass,
    run_metrics,
)
from .names import CLOSED_LOOP_SCENARIOS as CLOSED_LOOP
from .names import PLANTS as PLANT_NAMES
from .names import SCENARIOS, STRATEGIES
from .report import SimulationReport
from .request import SimulationRequest
from .scenarios import (
    DEFAULT_DURATION,
    FREE_FREQUENCY,
    FREE_SPEED,
    HOLD_OFFSET,
    MOVE_RAMP,
    MOVE_SPEED,
    default_arm,
    force_profile,
    intention,
)
from .strategies import axis_strategy
from .timeline import TIMELINE_COLUMNS, SimulationRun
from .verdict import MAX_AMPLITUDE_RATIO, MAX_TRACKING_CHANGE, Criterion, Verdict, check_tuning

__all__ = [
    "CLOSED_LOOP",
    "DEFAULT_DURATION",
    "ENVELOPE_WINDOW",
    "FREE_FREQUENCY",
    "FREE_SPEED",
    "HOLD_OFFSET",
    "HUMAN_BAND_HZ",
    "MAX_AMPLITUDE_RATIO",
    "MAX_TRACKING_CHANGE",
    "MOVE_RAMP",
    "MOVE_SPEED",
    "PLANT_NAMES",
    "SCENARIOS",
    "STRATEGIES",
    "TIMELINE_COLUMNS",
    "VELOCITY_BOUND",
    "VIBRATION_THRESHOLD",
    "Comparison",
    "Criterion",
    "RunMetrics",
    "SimulationReport",
    "SimulationRequest",
    "SimulationRun",
    "Verdict",
    "axis_strategy",
    "check_outputs",
    "check_tuning",
    "default_arm",
    "force_profile",
    "high_pass",
    "intention",
    "run_metrics",
    "simulate",
    "simulate_run",
    "timeline_format",
    "write_outputs",
]
