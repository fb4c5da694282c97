"""The one protocol of results with a timeline: the observer's and the baselines'.

:class:`Result` is what the report layer relies on, whichever observer ran:
:class:`vibtool.ObserverResult` (the paper's observer),
:class:`vibtool.baselines.passivity.PassivityResult` and
:class:`vibtool.baselines.spectral.SpectralResult` implement it. It is a
structural protocol (nothing to inherit), checkable at run time::

    >>> import numpy as np, vibtool
    >>> from vibtool.outputs.result import Result
    >>> t = np.arange(500) / 500.0
    >>> isinstance(vibtool.observe(t, np.sin(40 * t), vibtool.preset("slider")), Result)
    True

As in python-control's time responses, a result knows its columns and how to
become a DataFrame; ``plot`` only delegates to a plotting module, and pandas
and matplotlib are imported when those methods are called, not before.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["Result"]


@runtime_checkable
class Result(Protocol):
    """A result with a timeline: columns, a DataFrame, a summary text, a figure."""

    def columns(self) -> dict[str, np.ndarray]:
        """The timeline's columns by name, in output order (SI units)."""
        ...

    def to_frame(self) -> pd.DataFrame:
        """The same columns as a DataFrame (pandas is imported here)."""
        ...

    def to_text(self) -> str:
        """A short human summary, as the terminal shows it (ends with a newline)."""
        ...

    def plot(self, path: str | Path | None = None) -> Figure:
        """Draw the result (delegating to a plotting module); save it to ``path`` if given."""
        ...
