"""The files of ``tune --from``, the tuning (role ``output``) and the figure (``plot``):
checked before any work, written all or nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, arg
from ..outputs.plan import FIGURE, TUNING, Plan, output_for, plan_files
from .result import LogSurvey, LogTuning


@dataclass(frozen=True)
class TuneOutputs(Plan):
    """Where ``tune --from`` writes: a :class:`~vibtool.outputs.plan.Plan` with the roles ``output`` (the tuning) and ``plot``."""

    @property
    def fmt(self) -> str:
        """``toml`` or ``json``: the tuning's format."""
        return self["output"].format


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

    InputError on an existing file (without ``overwrite``), a missing folder, a
    figure suffix that is no format, an output that is the input or the other
    output, ``output`` without segments, or ``fmt`` contradicting the suffix.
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
    """The tuning file's text, as ``tune --fl --fh`` writes it, plus the report."""
    assert result.tuning is not None
    return result.tuning.to_toml() if fmt == "toml" else result.tuning.to_json()


def write_tune_outputs(result: LogTuning | LogSurvey, plan: TuneOutputs) -> list[Path]:
    """Write the tuning and the figure, all or nothing; the files written.

    A failed tuning writes no tuning but still its figure: the spectra and whatever
    index distributions it got to are what show why. A survey writes only its figure.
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
