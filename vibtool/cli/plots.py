"""The options of a command's figure: ``--no-extrema``, ``--start`` and ``--end``, as one value."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

import click

from .options import option_group
from .values import FINITE

if TYPE_CHECKING:
    from ..outputs.plotting import FigureOptions

F = TypeVar("F", bound=Callable[..., Any])


@dataclass(frozen=True)
class PlotOptions:
    """``no_extrema``, ``start`` and ``end`` as given (None: not given)."""

    fields: Mapping[str, Any]

    @property
    def given(self) -> list[str]:
        """The flags given, as typed."""
        flags = {"no_extrema": "--no-extrema", "start": "--start", "end": "--end"}
        return [flags[name] for name, value in self.fields.items() if value not in (None, False)]

    def figure(self, plot: str | None) -> FigureOptions | None:
        """The library's figure options for the ``--plot`` file, None without one.

        Asked for before any work, so that figure options without ``--plot``
        (a usage error) or a bad stretch of time (ConfigError) fail first.
        """
        if plot is None:
            if self.given:
                verb = "changes" if len(self.given) == 1 else "change"
                raise click.UsageError(
                    f"{' and '.join(self.given)} {verb} the figure; add --plot FILE.png to draw one"
                )
            return None
        from ..outputs.plotting import FigureOptions

        f = self.fields
        return FigureOptions(extrema=not f["no_extrema"], start=f["start"], end=f["end"])


def plot_options(func: F) -> F:
    """Add ``--no-extrema``, ``--start`` and ``--end`` to a command with ``--plot``; it
    receives them as ``plot_opts`` (:class:`PlotOptions`)."""
    return option_group(
        "plot_opts",
        PlotOptions,
        [
            (
                "no_extrema",
                click.option(
                    "--no-extrema",
                    is_flag=True,
                    help="With --plot: do not mark maxima and minima (by default they are "
                    "marked, thinned where they would pile up).",
                ),
            ),
            (
                "start",
                click.option(
                    "--start",
                    type=FINITE,
                    metavar="SECONDS",
                    help="With --plot: show the log from this time (s, the log's times as the summary gives them).",
                ),
            ),
            (
                "end",
                click.option(
                    "--end",
                    type=FINITE,
                    metavar="SECONDS",
                    help="With --plot: show the log up to this time (s, the log's times as the summary gives them).",
                ),
            ),
        ],
    )(func)
