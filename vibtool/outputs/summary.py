"""The summary of an observer run, for the terminal (temporary re-export).

:class:`Summary` and :class:`SummaryBuilder` moved to
:mod:`vibtool.observer.summary`, beside the result that computes its summary
(:meth:`vibtool.ObserverResult.summary`, ``.to_text()``); they are re-exported
here for code that imports them from this module.
"""

from __future__ import annotations

from ..observer.summary import Summary, SummaryBuilder
from ..observer.timeline import ObserverResult

__all__ = ["Summary", "SummaryBuilder", "summarize"]


def summarize(result: ObserverResult) -> Summary:
    """Summarise an observer run (the same as ``result.summary()``).

    Parameters
    ----------
    result : ObserverResult
        A whole run.

    Returns
    -------
    Summary
        Its key figures.
    """
    return result.summary()
