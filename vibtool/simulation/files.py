"""The files ``simulate`` writes: the timeline of the requested run and its figure.

Checked before anything is simulated, written all or nothing.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, arg
from .report import SimulationReport
from .timeline import TIMELINE_COLUMNS

__all__ = ["TIMELINE_SUFFIXES", "check_outputs", "timeline_format", "write_outputs"]

#: Timeline file suffixes and the format each means.
TIMELINE_SUFFIXES = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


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
    from ..outputs.files import format_by_suffix

    return format_by_suffix(path, TIMELINE_SUFFIXES, "timeline")


def check_outputs(output: str | None, plot: str | None, overwrite: bool = False) -> None:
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
    None

    Raises
    ------
    InputError
        For an unknown suffix, a missing folder, an existing file (without
        ``overwrite``), or both outputs being the same file.
    """
    from ..outputs.files import check_output_path
    from ..outputs.plotting import plot_format

    if output is not None:
        timeline_format(output)
        check_output_path(output, overwrite=overwrite)
    if plot is not None:
        plot_format(plot)
        check_output_path(plot, overwrite=overwrite)
    if output is not None and plot is not None and Path(output).resolve() == Path(plot).resolve():
        raise InputError(f"{arg('output')} and {arg('plot')} are the same file {output!r}")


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
    from ..outputs.files import atomic_outputs
    from ..outputs.plotting import plot_format
    from ..outputs.writers import open_writer

    check_outputs(output, plot, overwrite)
    targets = {k: v for k, v in (("output", output), ("plot", plot)) if v is not None}
    with atomic_outputs(targets, overwrite=overwrite) as temps:
        if output is not None:
            run = report.main.timeline_run
            with open(temps["output"], "wb") as fh:
                writer = open_writer(timeline_format(output), fh, TIMELINE_COLUMNS)
                writer.write({name: run[name] for name in TIMELINE_COLUMNS})
                writer.close()
        if plot is not None:
            fig = report.main.plot()
            fig.savefig(temps["plot"], format=plot_format(plot))
    return list(targets.values())
