"""The files of ``tune --from``: checked before any work, written all or nothing.

Planned with :mod:`vibtool.outputs.plan`: the tuning (role ``output``, a
:data:`~vibtool.outputs.plan.TUNING`) and the figure (role ``plot``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg
from ..outputs.plan import FIGURE, TUNING, Plan, output_for, plan_files
from .result import LogSurvey, LogTuning

__all__ = ["TuneOutputs", "plan_tune_outputs", "tuning_text", "write_tune_outputs"]


@dataclass(frozen=True)
class TuneOutputs(Plan):
    """Where ``tune --from`` writes: a :class:`~vibtool.outputs.plan.Plan` with the
    roles ``output`` (the tuning: a file, or standard output) and ``plot``.

    The properties name them as ``tune`` does.
    """

    @property
    def fmt(self) -> str:
        """``toml`` or ``json``: the tuning's format."""
        return self["output"].format

    @property
    def output(self) -> Path | None:
        """The tuning file (None: not written)."""
        return self["output"].path

    @property
    def plot(self) -> Path | None:
        """The figure (None: not written)."""
        out = self.get("plot")
        return None if out is None else out.path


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
        output, ``output`` without segments (there is nothing to write), or
        ``fmt`` contradicting the output's suffix.
    """
    if output is not None and not segments:
        raise InputError(
            f"{arg('output')} needs {arg('calm')} and {arg('vibrating')} segments: without "
            f"them there is no tuning to write"
        )
    # the figure's suffix is checked first, then the tuning's format, then the files
    figure = output_for("plot", plot, FIGURE, dash=False) if plot is not None else None
    tuning = output_for("output", output, TUNING, format=fmt, dash=False, format_argument="fmt")
    plan = plan_files(
        [tuning, figure],
        inputs=(source,),
        overwrite=overwrite,
        clash=lambda first, _: f"{arg('output')} and {arg('plot')} are both {str(first.path)!r}",
    )
    return TuneOutputs(plan.outputs, plan.overwrite)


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

    A failed tuning writes no tuning (none that would not work) but still its
    figure: the spectra and whatever index distributions it got to are what
    show why. A survey writes only its figure.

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
    if isinstance(result, LogSurvey) or not result.ok:
        plan = TuneOutputs(tuple(o for o in plan.outputs if o.role != "output"), plan.overwrite)

    def write_tuning(path: Path) -> None:
        assert isinstance(result, LogTuning)
        path.write_text(tuning_text(result, plan.fmt), encoding="utf-8")

    return plan.write(
        {
            "output": write_tuning,
            "plot": lambda path: result.plot().savefig(path, format=plan["plot"].format),
        }
    )
