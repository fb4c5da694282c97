"""The fleet survey: many logs, many signals, one row per (log, signal), on one machine or on Dask."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .configs import SignalConfigs

if TYPE_CHECKING:
    from .fleet import survey
    from .rows import SurveyResult, SurveyRow

#: Loaded when first asked for: ``analyze`` needs only the configs (issue 19, start-up).
_LAZY = {"survey": "fleet", "SurveyResult": "rows", "SurveyRow": "rows"}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)


__all__ = ["SignalConfigs", "SurveyResult", "SurveyRow", "survey"]
