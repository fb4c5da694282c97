"""The one protocol of results with a timeline: the observer's and the baselines'.

Structural (nothing to inherit), checkable at run time::

    >>> import numpy as np, vibtool
    >>> from vibtool.outputs.result import Result
    >>> t = np.arange(500) / 500.0
    >>> isinstance(vibtool.observe(t, np.sin(40 * t), vibtool.preset("slider")), Result)
    True
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:
    import numpy as np
    import pandas as pd


@runtime_checkable
class Result(Protocol):
    """A result with a timeline (:class:`vibtool.ObserverResult`,
    :class:`vibtool.PassivityResult`, :class:`vibtool.SpectralResult`)."""

    def columns(self) -> dict[str, np.ndarray]:
        """The timeline's columns by name, in output order (SI units)."""
        ...

    def to_frame(self) -> pd.DataFrame:
        """The same columns as a DataFrame."""
        ...

    def to_text(self) -> str:
        """A short human summary, as the terminal shows it (ends with a newline)."""
        ...
