"""The entry points of a simulation: one run of a request, a request to its report, its files."""

from __future__ import annotations

import math
from collections.abc import Iterator

from ..errors import ConfigError, arg, number
from ..observer.budget import check_budget
from ..observer.windows import count_text
from ..outputs.plan import FIGURE, Output, OutputKind, Plan, output_for, plan_files
from .names import SAMPLE_PERIOD
from .plants import HumanArm, axis_plant
from .report import Comparison, SimulationReport, check_tuning
from .request import SimulationRequest, section5_plant
from .run import (
    DEFAULT_DURATION,
    ObserverFactory,
    SimulationRun,
    axis_strategy,
    default_arm,
    delayed_observer,
    run_axis,
    run_section5,
    section5_strategy,
)

#: Bytes a run holds per step (its rows, then their columns; measured with tracemalloc).
STEP_BYTES = 600


def _steps(duration: float) -> int:
    if not (math.isfinite(duration) and duration >= 1.0):
        raise ConfigError(
            f"{arg('duration')} must be at least 1 s (the metrics use the last second), "
            f"was {number(duration)} s"
        )
    steps = int(round(duration / SAMPLE_PERIOD)) + 1
    check_budget(
        steps * STEP_BYTES,
        f"a run of {arg('duration')} {number(duration)} s ({count_text(steps)} steps of "
        f"{number(SAMPLE_PERIOD * 1000)} ms)",
        f"give a shorter {arg('duration')}",
    )
    return steps


def simulate_run(
    request: SimulationRequest,
    scenario: str,
    controlled: bool,
    held_eta: float = 1.0,
    observer: ObserverFactory | None = None,
) -> SimulationRun:
    """One run of ``scenario``, with the controller or with ``eta`` held at ``held_eta`` (1: the
    controller off; 0: the strategy's far end); ``observer`` as for :func:`simulate`."""
    duration = request.duration if request.duration is not None else DEFAULT_DURATION[scenario]
    steps = _steps(duration)
    held = None if controlled else held_eta
    delay = request.eta_delay
    if request.plant == "section5":
        plant5 = section5_plant(request.plant_overrides)
        gains5 = section5_strategy(request.strategy, plant5, request.admittance_ratio)
        observe = delayed_observer(observer, request.config, plant5.sample_period, delay, held)
        columns = run_section5(plant5, gains5, observe, steps)
        name = "section5"
    else:
        plant = axis_plant(request.plant, request.axis, **request.plant_overrides)
        if scenario == "profile":
            arm = HumanArm(0.0, 0.0, 0.0, 0.0)
        else:
            arm = default_arm(request.plant, scenario).replace(**request.arm_overrides)
        gains_of = axis_strategy(request.strategy, plant, request.admittance_ratio)
        observe = delayed_observer(observer, request.config, plant.sample_period, delay, held)
        columns = run_axis(plant, arm, scenario, gains_of, observe, steps, request.seed)
        name = plant.name
    return SimulationRun(name, scenario, request.strategy, request.config, columns, held)


def _compare(
    request: SimulationRequest, scenario: str, control: bool, observer: ObserverFactory | None
) -> Comparison:
    # eta held is not applied: only the run with the controller needs the given observer
    without = simulate_run(request, scenario, controlled=False)
    with_ = simulate_run(request, scenario, True, observer=observer) if control else None
    reference = None
    if scenario == "profile" and control:
        reference = simulate_run(request, scenario, controlled=False, held_eta=0.0)
    return Comparison(scenario, without, with_, reference)


def simulate(
    request: SimulationRequest, observer: ObserverFactory | None = None
) -> SimulationReport:
    """Run the requested scenario with and without the controller (and the check's scenarios).

    Parameters
    ----------
    request : SimulationRequest
        What to run.
    observer : callable, optional
        ``(config, sample_period) ->`` an object with ``StreamingObserver``'s ``update``,
        one for each run with the controller (:class:`~vibtool.node.plant.DdsLoop`).
        None: a ``StreamingObserver``, as the runs with ``eta`` held always use.

    Returns
    -------
    SimulationReport
        The requested scenario's comparison first; with ``check``, stiff-hold
        and free-move too, and the verdict.

    Raises
    ------
    ConfigError
        For a plant or arm parameter that the plant does not take, or a run too long.
    DataError
        If a simulation goes unstable.
    """
    scenario = request.scenario
    assert scenario is not None  # filled in by the request
    comparisons = [_compare(request, scenario, request.control, observer)]
    verdict = None
    if request.check:
        done = {scenario: comparisons[0]}
        for scenario in ("stiff-hold", "free-move"):
            if scenario not in done:
                done[scenario] = _compare(request, scenario, True, observer)
                comparisons.append(done[scenario])
        verdict = check_tuning(done["stiff-hold"], done["free-move"])
    return SimulationReport(request, tuple(comparisons), verdict)


#: The timeline file: its format by suffix, no other suffix.
TIMELINE = OutputKind(
    "timeline", {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}, binary=("parquet",)
)


def check_outputs(output: str | None, plot: str | None, overwrite: bool = False) -> Plan:
    """The plan of the timeline and figure files: checked before simulating."""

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
    main = report.main  # its timeline: with the controller, if that was run
    run = main.uncontrolled if main.controlled is None else main.controlled
    plan.write(
        {
            "timeline": lambda path: write_columns(path, plan["timeline"].format, run.columns),
            "plot": lambda path: report.main.plot().savefig(path, format=plan["plot"].format),
        }
    )
    return [out.name for out in plan.outputs]
