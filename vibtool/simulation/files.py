"""The files ``simulate`` writes: the timeline of the requested run and its figure.

Planned with :mod:`vibtool.outputs.plan`: checked before anything is simulated,
written all or nothing.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from ..errors import arg
from ..outputs.plan import FIGURE, Output, OutputKind, Plan, output_for, plan_files
from .report import SimulationReport
from .timeline import TIMELINE_COLUMNS

__all__ = ["TIMELINE", "TIMELINE_SUFFIXES", "check_outputs", "timeline_format", "write_outputs"]

#: Timeline file suffixes and the format each means.
TIMELINE_SUFFIXES = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}
#: The timeline file: its format by suffix, no other suffix.
TIMELINE = OutputKind("timeline", TIMELINE_SUFFIXES, binary=("parquet",))


def timeline_format(path: str | Path) -> str:
    """The timeline file's format, from its suffix.

    Parameters
    ----------
    path : str or Path
        The timeline file.

    Returns
    -------
    str
        ``csv`` or ``parquet``.

    Raises
    ------
    InputError
        For any other suffix.
    """
    return output_for("timeline", path, TIMELINE, dash=False).format


def check_outputs(output: str | None, plot: str | None, overwrite: bool = False) -> Plan:
    """Fail before simulating if an output could not be written.

    Parameters
    ----------
    output : str or None
        Timeline file (``.csv``, ``.parquet``).
    plot : str or None
        Figure file (``.png``, ``.pdf``, ``.svg``).
    overwrite : bool
        Existing files may be replaced.

    Returns
    -------
    Plan
        The checked outputs, with the roles ``timeline`` and ``plot``.

    Raises
    ------
    InputError
        For an unknown suffix, a missing folder, an existing file (without
        ``overwrite``), or both outputs being the same file.
    """

    def outputs() -> Iterator[Output]:
        # each file is checked right after its format, the timeline first
        if output is not None:
            yield output_for("timeline", output, TIMELINE, dash=False)
        if plot is not None:
            yield output_for("plot", plot, FIGURE, dash=False)

    return plan_files(
        outputs(),
        overwrite=overwrite,
        clash=lambda *_: f"{arg('output')} and {arg('plot')} are the same file {output!r}",
    )


def write_outputs(
    report: SimulationReport, output: str | None, plot: str | None, overwrite: bool = False
) -> list[str]:
    """Write the requested scenario's timeline and figure, all or nothing.

    Parameters
    ----------
    report : SimulationReport
        Its main comparison's :attr:`~.comparison.Comparison.timeline_run` is
        written, and the comparison drawn.
    output, plot : str or None
        As for :func:`check_outputs`.
    overwrite : bool
        Existing files may be replaced.

    Returns
    -------
    list of str
        The paths written, timeline first.

    Raises
    ------
    InputError
        As :func:`check_outputs`, or if a file cannot be written.
    """
    from ..outputs.writers import open_writer

    plan = check_outputs(output, plot, overwrite)

    def write_timeline(path: Path) -> None:
        run = report.main.timeline_run
        with open(path, "wb") as fh:
            writer = open_writer(plan["timeline"].format, fh, TIMELINE_COLUMNS)
            writer.write({name: run[name] for name in TIMELINE_COLUMNS})
            writer.close()

    plan.write(
        {
            "timeline": write_timeline,
            "plot": lambda path: report.main.plot().savefig(path, format=plan["plot"].format),
        }
    )
    return [out.name for out in plan.outputs]
