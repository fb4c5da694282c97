"""The files of ``tune --from``: checked before any work, written all or nothing."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg
from ..outputs.files import atomic_outputs, check_output_path
from ..outputs.plotting import plot_format
from .result import LogSurvey, LogTuning
from .table1 import tuning_format

__all__ = ["TuneOutputs", "plan_tune_outputs", "tuning_text", "write_tune_outputs"]


@dataclass(frozen=True)
class TuneOutputs:
    """Where ``tune --from`` writes: the tuning (and its format) and the figure.

    Attributes
    ----------
    fmt : str
        ``toml`` or ``json``: the tuning file's format.
    output, plot : Path or None
        The tuning file and the figure (None: not written).
    overwrite : bool
        Whether existing files may be replaced.
    """

    fmt: str
    output: Path | None = None
    plot: Path | None = None
    overwrite: bool = False

    def files(self) -> dict[str, Path]:
        """Output files by role."""
        roles = {"output": self.output, "plot": self.plot}
        return {role: path for role, path in roles.items() if path is not None}


def plan_tune_outputs(
    source: str,
    *,
    output: str | None,
    plot: str | None,
    fmt: str | None,
    overwrite: bool,
    segments: bool,
) -> TuneOutputs:
    """Check every output of ``tune --from`` before any work.

    Parameters
    ----------
    source : str
        The log read (``-``: standard input), which no output may be.
    output : str or None
        The tuning file.
    plot : str or None
        The figure; its suffix says its format.
    fmt : str or None
        ``toml`` or ``json``; by default from the suffix of ``output``.
    overwrite : bool
        Whether existing files may be replaced.
    segments : bool
        Whether calm and vibrating segments were given (without them there is no tuning).

    Returns
    -------
    TuneOutputs

    Raises
    ------
    InputError
        On an existing file (without ``overwrite``), a missing folder, a figure
        suffix that is no format, an output that is the input or the other
        output, or ``output`` without segments (there is nothing to write).
    ConfigError
        When ``fmt`` contradicts the output's suffix.
    """
    if output is not None and not segments:
        raise InputError(
            f"{arg('output')} needs {arg('calm')} and {arg('vibrating')} segments: without "
            f"them there is no tuning to write"
        )
    if plot is not None:
        plot_format(plot)
    plan = TuneOutputs(
        tuning_format(output, fmt),
        Path(output) if output else None,
        Path(plot) if plot else None,
        overwrite,
    )
    inp = None if source == "-" else Path(source).resolve()
    for role, path in plan.files().items():
        check_output_path(path, overwrite=overwrite)
        if path.resolve() == inp:
            raise InputError(f"the {role} file {str(path)!r} is the input; choose another path")
    if plan.output and plan.plot and plan.output.resolve() == plan.plot.resolve():
        raise InputError(f"{arg('output')} and {arg('plot')} are both {str(plan.output)!r}")
    return plan


def tuning_text(result: LogTuning, fmt: str) -> str:
    """The tuning file's text: as ``tune --fl --fh`` writes, plus the report.

    Parameters
    ----------
    result : LogTuning
        A tuning that succeeded.
    fmt : str
        ``toml`` or ``json``.

    Returns
    -------
    str
    """
    assert result.tuning is not None
    return result.tuning.to_toml() if fmt == "toml" else result.tuning.to_json()


def write_tune_outputs(result: LogTuning | LogSurvey, plan: TuneOutputs) -> list[Path]:
    """Write the tuning and the figure, all or nothing.

    Nothing is written for a failed tuning (no tuning that would not work, and
    no figure: its run did not succeed). A survey writes only its figure.

    Parameters
    ----------
    result : LogTuning or LogSurvey
    plan : TuneOutputs
        From :func:`plan_tune_outputs`.

    Returns
    -------
    list of Path
        The files written.
    """
    if isinstance(result, LogTuning) and not result.ok:
        return []
    files = plan.files()
    if isinstance(result, LogSurvey):
        files.pop("output", None)
    with atomic_outputs(files, overwrite=plan.overwrite) as temps:
        if "output" in temps:
            assert isinstance(result, LogTuning)
            temps["output"].write_text(tuning_text(result, plan.fmt), encoding="utf-8")
        if "plot" in temps:
            result.plot().savefig(temps["plot"], format=plot_format(files["plot"]))
    return list(files.values())
