"""The files ``simulate`` writes, the run's timeline and its figure: checked first, all or nothing."""

from __future__ import annotations

from collections.abc import Iterator

from ..errors import arg
from ..outputs.plan import FIGURE, Output, OutputKind, Plan, output_for, plan_files
from .report import SimulationReport
from .run import TIMELINE_COLUMNS

#: The timeline file: its format by suffix, no other suffix.
TIMELINE = OutputKind(
    "timeline", {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}, binary=("parquet",)
)


def check_outputs(output: str | None, plot: str | None, overwrite: bool = False) -> Plan:
    """Fail before simulating if the timeline (``output``) or figure (``plot``) could not be written.

    The :class:`~vibtool.outputs.plan.Plan` has the roles ``timeline`` and ``plot``.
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
    """Write the requested scenario's timeline and figure, all or nothing; the paths written."""
    from ..outputs.writers import write_columns

    plan = check_outputs(output, plot, overwrite)
    run = report.main.timeline_run
    columns = {name: run[name] for name in TIMELINE_COLUMNS}
    plan.write(
        {
            "timeline": lambda path: write_columns(path, plan["timeline"].format, columns),
            "plot": lambda path: report.main.plot().savefig(path, format=plan["plot"].format),
        }
    )
    return [out.name for out in plan.outputs]
