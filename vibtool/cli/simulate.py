"""``vibtool simulate``: a plant held by a person, with and without the vibration controller."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import click

from ..simulation.names import AXES, PLANTS, SCENARIOS, STRATEGIES
from .flags import flag_of
from .options import (
    FINITE,
    SEED,
    Decorator,
    Number,
    ObserverOptions,
    file_option,
    format_option,
    observer_options,
    option_group,
    output_options,
)
from .session import EXIT_FAILED, Session, as_json, pass_session, stdout_is_terminal

#: What the summary can be written as.
SUMMARY_FORMATS = ("json", "table")

#: Plant overrides: (parameter, help); each flag is flag_of's (plant.mass: --virtual-mass).
PLANT_FLAGS = (
    ("mass", "m, admittance mass (kg) [slider 2, iad 9, section5 18]."),
    ("damping", "c, admittance damping (N s/m) [slider 60, iad 30, section5 18]."),
    ("gain", "K*, proportional gain (command per m/s) [slider 0.01, iad 0.06]."),
    ("actuator_gain", "G_a, N per unit of command [slider 4e5, iad 1e5]."),
    ("actuator_delay", "s, whole 2 ms steps [slider 0.006, iad 0.004]."),
    ("force_limit", "Largest actuator force (N), inf for none [slider 400, iad 1000]."),
    ("inertia", "M_r, moving inertia (kg) [slider 40, iad 325/500, section5 503.45]."),
    ("viscous_friction", "N s/m [slider 100, iad 2000; section5: C_r 409.09]."),
    ("coulomb_friction", "N [slider 10, iad 20]."),
    ("friction_compensation", "Fraction of the friction fed forward [1]."),
    ("force_noise", "Force sensor noise, N RMS [slider 0.02, iad 0.1]."),
    ("velocity_noise", "Velocity noise, m/s RMS [1e-4]."),
    ("force_delay", "Force sensor delay, s [0.004 slider, 0.002 iad]."),
    ("velocity_delay", "Velocity delay, s [0.002 slider, 0.004 iad]."),
    ("added_damping", "D of the damping strategy, N s/m [slider 4000, iad 6000, section5 40000]."),
)
#: Plant overrides whose flag takes inf (the plant reads it as "none").
UNBOUNDED = {"force_limit": Number(infinity=True)}
#: Arm overrides: (parameter, help).
ARM_FLAGS = (
    ("mass", "Hand mass, kg [0.8]."),
    ("stiffness", "Arm stiffness, N/m [free-move 300, stiff 5000]."),
    ("damping", "Arm damping, N s/m [free-move 15; stiff: slider 150, iad 100]."),
    ("tremor", "Tremor force, N RMS [free-move 0.1, stiff 0.5]."),
)


def overrides_options(into: str, scope: str, table: Sequence[tuple[str, str]]) -> Decorator:
    """Float options of ``table`` (parameter, help) of the ``scope`` (plant, arm), passed to
    the command as ``into``: ``{parameter: value}`` of the options set."""
    flags = {name: flag_of(f"{scope}.{name}") for name, _ in table}
    parameter = {flag[2:].replace("-", "_"): name for name, flag in flags.items()}
    return option_group(
        into,
        lambda values: {parameter[k]: v for k, v in values.items() if v is not None},
        *(
            click.option(flags[name], type=UNBOUNDED.get(name, FINITE), help=text)
            for name, text in table
        ),
    )


plant_options = overrides_options("plant_overrides", "plant", PLANT_FLAGS)
arm_options = overrides_options("arm_overrides", "arm", ARM_FLAGS)


@click.command()
# the fields of the SimulationRequest, by the same names (--no-control: not control)
@option_group(
    "run",
    dict,
    click.option(
        "--plant",
        default="slider",
        type=click.Choice(PLANTS),
        help="slider (section 7.1), iad (7.2) or section5 (Fig. 7, scenario profile).",
    ),
    click.option(
        "--axis",
        default="y",
        type=click.Choice(AXES),
        help="IAD axis: moving inertia 500 kg (x) or 325 kg (y), Table 2.",
    ),
    click.option(
        "--scenario",
        type=click.Choice(SCENARIOS),
        help="What the person does [default: stiff-hold; profile for section5].",
    ),
    click.option(
        "--strategy",
        default="gain",
        type=click.Choice(STRATEGIES),
        help="What eta adapts: gains (eq. 14), admittance m and c (5.1.1), or added damping (5.2).",
    ),
    click.option(
        "--no-control", is_flag=True, help="Only the run without the controller (eta held at 1)."
    ),
    click.option(
        "--check",
        is_flag=True,
        help="Judge the tuning on stiff-hold and free-move: exit 0 pass, 1 fail.",
    ),
    click.option(
        "--duration", type=FINITE, help="Seconds per run [default: 10; stiff-move 6; profile 40]."
    ),
    click.option("--seed", type=SEED, default=0, help="Seed of sensor noise and tremor."),
    click.option(
        "--admittance-ratio",
        type=FINITE,
        default=10.0,
        help="admittance strategy: m and c at eta = 0 over their values at eta = 1.",
    ),
)
@click.option(
    "--eta-delay",
    type=Number(int, 0),
    help="Control periods before a sample's eta is applied [0; 1 with --ros2, where "
    "lock-step applies it from the next sample].",
)
@click.option(
    "--ros2",
    is_flag=True,
    help="The plant as an rclpy node and the observer as a vibtool node process, over "
    "DDS (lock-step: each sample waits for its eta).",
)
@click.option(
    "--realtime",
    is_flag=True,
    help="With --ros2: pace the plant at its rate, take the newest eta at each sample, "
    "report the eta that came after the next sample was due.",
)
@plant_options
@arm_options
@observer_options
@format_option(SUMMARY_FORMATS, "Summary format [default: table on a terminal, else json].")
@file_option("--output", "-o", help="Timeline of the run with the controller (.csv or .parquet).")
@file_option("--plot", help="Figure without and with the controller (.png, .pdf or .svg).")
@output_options
@pass_session
def simulate(
    session: Session,
    run: dict[str, Any],
    eta_delay: int | None,
    ros2: bool,
    realtime: bool,
    plant_overrides: dict[str, float],
    arm_overrides: dict[str, float],
    observer_opts: ObserverOptions,
    fmt: str | None,
    output: str | None,
    plot: str | None,
    force: bool,
) -> int:
    """Simulate a plant held by a person, with and without the vibration controller.

    The observer is in the loop on the measured velocity, every 2 ms. The
    summary puts the run with the controller beside the same run (same noise)
    with eta held at 1: vibration RMS and peak-to-peak (m/s), onset to
    suppression, lowest eta, time with eta < 1, tracking and the human's work.
    The timeline (--output) has one row per 2 ms step: time (s), force,
    measured_force (N), desired_velocity, velocity, measured_velocity (m/s),
    position (m), actuator_force (N), index_raw, index and eta. Plant and arm
    flags override the defaults in brackets (docs/simulate.md).

    \b
    Examples:
      vibtool simulate --plant slider --scenario stiff-hold --plot stiff.png
      vibtool simulate --plant iad --check
      vibtool simulate --plant slider --check --v-min 1000 --v-max 2000
      vibtool simulate --scenario free-move --format json -o free.csv
      vibtool simulate --plant section5 --strategy admittance --v-min 15 --v-max 25 \\
          --eta-min 0 --plot fig9.png
      vibtool simulate --plant slider --check --duration 2 --ros2
    """
    import dataclasses

    from ..errors import ConfigError, arg
    from ..simulation.engine import check_outputs, write_outputs
    from ..simulation.engine import simulate as run_simulation
    from ..simulation.request import SimulationRequest

    if realtime and not ros2:
        raise ConfigError(
            f"{arg('realtime', True)} paces the plant over DDS: add {arg('ros2', True)}"
        )
    if eta_delay is None:
        eta_delay = 1 if ros2 else 0
    if ros2 and eta_delay < 1:
        raise ConfigError(
            f"over DDS a sample's eta comes after it: {arg('eta_delay')} must be at least 1 "
            f"with {arg('ros2', True)}"
        )
    control = not run.pop("no_control")
    config = observer_opts.resolve("iad" if run["plant"] == "iad" else "slider")
    check_outputs(output, plot, force)
    request = SimulationRequest(
        **run,
        config=config,
        control=control,
        plant_overrides=plant_overrides,
        arm_overrides=arm_overrides,
        eta_delay=eta_delay,
    )
    if ros2 and control:  # the runs with eta held need no observer over DDS
        from ..node.plant import DdsLoop

        loop = DdsLoop(realtime)
        try:
            report = run_simulation(request, loop)
        finally:
            loop.close()
        if realtime:
            report = dataclasses.replace(report, deadlines=loop.deadlines())
    else:
        report = run_simulation(request)
    for path in write_outputs(report, output, plot, force):
        session.tell(f"wrote {path}")
    fmt = fmt or ("table" if stdout_is_terminal() else "json")
    click.echo(report.to_text() if fmt == "table" else as_json(report.to_dict()), nl=False)
    if report.verdict is not None and not report.verdict.passed:
        failed = [c.reason for c in report.verdict.criteria if not c.passed]
        session.tell(f"vibtool: check failed: {'; '.join(failed)}")
        return EXIT_FAILED
    return 0
