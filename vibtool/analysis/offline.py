"""An analysis of a whole log in memory: read, observe, write the planned outputs."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import BinaryIO

from ..observer.config import ObserverConfig
from ..observer.offline import observe
from ..outputs.writers import write_columns
from ..series.request import SignalRequest
from .inputs import given_period
from .plan import OutputPlan
from .reports import AnalysisReport

__all__ = ["analyze_log"]


def analyze_log(
    source: str | Path,
    request: SignalRequest,
    config: ObserverConfig,
    plan: OutputPlan,
    stdout: BinaryIO | None = None,
) -> AnalysisReport:
    """Read a whole log, run the observer, and write what ``plan`` asks for.

    The files are written atomically and together (all or none); the timeline
    goes to ``stdout`` after them when the plan has no file for it (a ``table``
    timeline is the summary, which the caller shows).

    Parameters
    ----------
    source : str or Path
        A log file of any format :func:`vibtool.read_signal` reads, or ``"-"`` for stdin.
    request : SignalRequest
        Which column, time unit, rate, NaN policy.
    config : ObserverConfig
        The observer's parameters.
    plan : OutputPlan
        From :func:`~vibtool.analysis.plan.plan_outputs`.
    stdout : binary file, optional
        Where a timeline without a file goes (default ``sys.stdout.buffer``).

    Returns
    -------
    AnalysisReport
        The summary, the notes on reading, and the whole result.

    Raises
    ------
    InputError, DataError, ConfigError
        From reading the log, the observer's input contract, or the windows.
    """
    from ..readers import read_signal

    signal = read_signal(source, request)
    result = observe(
        signal.time,
        signal.value,
        config,
        sample_period=given_period(request, signal.time_name),
        signal_name=signal.name,
    )
    columns = result.columns()
    fmt = plan.timeline_format
    plan.write(
        {
            "timeline": lambda path: write_columns(path, fmt, columns),
            "extrema": lambda path: write_columns(
                path, plan["extrema"].format, result.extrema_columns()
            ),
            "plot": lambda path: result.plot().savefig(path, format=plan["plot"].format),
        }
    )
    if plan.timeline is None and fmt != "table":
        write_columns(stdout or sys.stdout.buffer, fmt, columns)
    return AnalysisReport(result.summary(), signal.notes, result)
