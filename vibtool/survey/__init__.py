"""The fleet survey: many logs, many signals, one row per (log, signal), on one machine or on Dask.

* :mod:`~vibtool.survey.fleet`: :func:`survey`, the library call behind ``vibtool survey``;
* :mod:`~vibtool.survey.discover`: the logs under the paths;
* :mod:`vibtool.readers.patterns`: the signals a pattern names in a log (shared with ``analyze``);
* :mod:`~vibtool.survey.configs`: the observer's parameters by signal;
* :mod:`~vibtool.survey.run`: one log's rows, in whichever process runs it;
* :mod:`~vibtool.survey.executors`: this process, local processes, Dask;
* :mod:`~vibtool.survey.rows` and :mod:`~vibtool.survey.table`: the rows, and
  their CSV, JSON, Parquet and terminal forms;
* :mod:`~vibtool.survey.names`: the file names of the timelines.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .configs import SignalConfigs

if TYPE_CHECKING:
    from .discover import FoundLog, find_logs
    from .fleet import survey
    from .rows import COLUMNS, SurveyResult, SurveyRow
    from .table import format_table, write_rows

#: Loaded when first asked for: ``analyze`` needs only the configs (issue 19, start-up).
_LAZY = {
    "FoundLog": "discover",
    "find_logs": "discover",
    "survey": "fleet",
    "COLUMNS": "rows",
    "SurveyResult": "rows",
    "SurveyRow": "rows",
    "format_table": "table",
    "write_rows": "table",
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)


__all__ = [
    "COLUMNS",
    "FoundLog",
    "SignalConfigs",
    "SurveyResult",
    "SurveyRow",
    "find_logs",
    "format_table",
    "survey",
    "write_rows",
]
