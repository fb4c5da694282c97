"""What an analysis may write, and which observer may write it: checked before any work.

:func:`plan_outputs` decides and checks the outputs of ``vibtool analyze``
(timeline, extrema, figure) with the general planner of
:mod:`vibtool.outputs.plan`; :func:`check_baseline_plan` refuses what a
baseline observer does not produce.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg
from ..outputs.plan import COLUMNS, FIGURE, STDOUT, Plan, output_for, plan_files

__all__ = ["OBSERVERS", "OutputPlan", "check_baseline_plan", "plan_outputs"]

#: ``analyze --observer``: the paper's time-domain observer, and the two baselines.
OBSERVERS = ("time", "passivity", "spectral")


@dataclass(frozen=True)
class OutputPlan(Plan):
    """Where an analysis's results go: a :class:`~vibtool.outputs.plan.Plan` with the
    roles ``timeline`` (always; to a file or standard output), ``extrema`` and ``plot``.

    The properties name them as ``analyze`` does.
    """

    @property
    def timeline_format(self) -> str:
        """``csv``, ``json``, ``parquet`` or ``table`` (on a terminal: the summary;
        with ``--stream``, the rows as they come, then the summary)."""
        return self["timeline"].format

    @property
    def timeline(self) -> Path | None:
        """File for the timeline; None writes it to stdout."""
        return self["timeline"].path

    @property
    def extrema(self) -> Path | None:
        """File for the extrema (``time,value,kind``), if asked for."""
        out = self.get("extrema")
        return None if out is None else out.path

    @property
    def plot(self) -> Path | None:
        """File for the figure, if asked for."""
        out = self.get("plot")
        return None if out is None else out.path


def plan_outputs(
    source: str,
    *,
    format: str | None = None,
    output: str | None = None,
    extrema: str | None = None,
    plot: str | None = None,
    overwrite: bool = False,
    stream: bool = False,
    terminal: bool = False,
    fmt: str | None = None,
) -> OutputPlan:
    """Decide and check every output of an analysis before any work is done.

    Parameters
    ----------
    source : str
        The log (``"-"``: standard input); no output may be it.
    format : str, optional
        Timeline format (``csv``, ``json``, ``parquet``, ``table``); by default
        from the suffix of ``output`` (``csv`` for others), and for standard
        output ``table`` (a summary) on a terminal, else ``csv``.
    output : str, optional
        Timeline file; None or ``"-"`` (then always ``csv`` by default) is stdout.
    extrema, plot : str, optional
        Files for the extrema (format by suffix) and the figure (png, pdf, svg).
    overwrite : bool
        Replace existing files.
    stream : bool
        The run is streamed (then there is no figure).
    terminal : bool
        Whether stdout is a terminal.
    fmt : str, optional
        Former name of ``format``.

    Returns
    -------
    OutputPlan
        The checked outputs.

    Raises
    ------
    InputError
        On an existing file (unless ``overwrite``), a missing folder, an output
        that is the input or another output, or a format that cannot go there.
    """
    format = format or fmt
    stdout_format = "table" if terminal and output is None else "csv"
    timeline = output_for(
        "timeline",
        STDOUT if output is None else output,
        COLUMNS,
        argument="output",
        format=format,
        stdout_format=stdout_format,
        terminal=terminal,
    )
    if plot is not None and stream:
        raise InputError(
            f"{arg('plot')} needs the whole log; run without {arg('stream', True)} to plot"
        )
    plan = plan_files(
        [
            timeline,
            output_for("extrema", extrema, COLUMNS) if extrema else None,
            output_for("plot", plot, FIGURE) if plot is not None else None,
        ],
        inputs=(source,),
        overwrite=overwrite,
    )
    return OutputPlan(plan.outputs, plan.overwrite)


def check_baseline_plan(
    observer: str,
    plan: OutputPlan,
    *,
    stream: bool = False,
    fail_above: float | None = None,
    port_columns: bool = False,
) -> None:
    """Refuse what an observer does not produce or use, before any work.

    Parameters
    ----------
    observer : str
        One of :data:`OBSERVERS`.
    plan : OutputPlan
        The outputs asked for.
    stream : bool
        The run is to be streamed.
    fail_above : float, optional
        A limit for the index.
    port_columns : bool
        Whether a force or a velocity column (of the passivity observer) was given.

    Raises
    ------
    InputError
        For an unknown observer; port columns without the passivity observer;
        a stream, extrema or a figure with a baseline; ``fail_above`` with the
        passivity observer (it has no index).
    """
    if observer not in OBSERVERS:
        raise InputError(f"unknown observer {observer!r}; valid: {', '.join(OBSERVERS)}")
    if port_columns and observer != "passivity":
        raise InputError(
            f"{arg('force_column')} and {arg('velocity_column')} are for "
            f"{arg('observer', 'passivity')}; the other observers watch {arg('signal')}"
        )
    if observer == "time":
        return
    if observer == "passivity" and fail_above is not None:
        raise InputError(
            f"{arg('fail_above')} compares an index; the passivity observer has none "
            "(it reports energy and damping)"
        )
    for name, given in (
        ("stream", stream),
        ("extrema", plan.extrema is not None),
        ("plot", plan.plot is not None),
    ):
        if given:
            raise InputError(
                f"{arg(name)} is for the time-domain observer; {arg('observer', observer)} "
                f"writes its timeline only (run without {arg(name)})"
            )
