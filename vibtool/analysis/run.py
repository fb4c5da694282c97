"""An analysis end to end (temporary re-export of the modules it was split into).

What ``vibtool analyze`` does, as library calls, now lives in one module per
concern: :mod:`.plan` (:func:`plan_outputs`, :func:`check_baseline_plan`:
every output checked before any work), :mod:`.offline` (:func:`analyze_log`,
the whole log in memory), :mod:`.stream` (:func:`analyze_stream`, constant
memory), :mod:`.baselines` (:func:`analyze_passivity`,
:func:`analyze_spectral`), :mod:`.inputs` (:func:`read_columns`,
:func:`given_period`) and :mod:`.reports`. Import from those; this module
re-exports every name that was imported from it.
"""

from __future__ import annotations

from .baselines import analyze_passivity, analyze_spectral
from .inputs import given_period, read_columns
from .offline import analyze_log
from .plan import OBSERVERS, OutputPlan, check_baseline_plan, plan_outputs
from .reports import AnalysisReport, BaselineReport
from .stream import analyze_stream

__all__ = [
    "OBSERVERS",
    "AnalysisReport",
    "BaselineReport",
    "OutputPlan",
    "analyze_log",
    "analyze_passivity",
    "analyze_spectral",
    "analyze_stream",
    "check_baseline_plan",
    "given_period",
    "plan_outputs",
    "read_columns",
]

#: The former private name of :func:`given_period` (``baselines.compare`` imports it).
_rate_period = given_period
