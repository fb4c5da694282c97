"""``vibtool node``: the observer as a ROS 2 node that publishes η (:mod:`vibtool.node`)."""

from __future__ import annotations

from typing import Any

import click

from ..series.request import TIME_SOURCES
from .options import (
    FINITE,
    Number,
    ObserverOptions,
    file_option,
    observer_options,
    option_group,
    output_options,
)
from .session import EXIT_FAILED, Session, exceeded, pass_session


@click.command()
@click.option(
    "--signal",
    "signals",
    multiple=True,
    required=True,
    metavar="/TOPIC.FIELD",
    help="Signal to watch, as analyze reads it from a bag (/wrench.wrench.force.z); repeat "
    "for several, or a pattern (/joint_states.velocity[*]) the first message expands.",
)
@observer_options
# the fields of NodeOptions, by the same names (--force: overwrite)
@option_group(
    "fields",
    dict,
    click.option(
        "--rate",
        type=FINITE,
        help="Input rate (Hz): eta from the first message (without it, after 256 samples).",
    ),
    click.option(
        "--time-source",
        type=click.Choice(TIME_SOURCES),
        default="auto",
        help="A sample's time: its header.stamp, or when the node received the message "
        "(auto: the header where the type has one).",
    ),
    click.option(
        "--qos",
        type=click.Choice(("reliable", "sensor-data")),
        default="reliable",
        help="QoS of the subscriptions: reliable (keep last 1000) or sensor-data (best effort).",
    ),
    click.option(
        "--fail-above",
        type=FINITE,
        help="Exit 1 at the first sample whose index exceeds this, once its eta is published.",
    ),
    click.option(
        "--stale-after",
        type=Number(float, 0.0),
        default=0.1,
        help="Seconds without a message after which /diagnostics reports the input stale (ERROR).",
    ),
    file_option(
        "--record",
        help="Write the inputs and outputs to this .mcap file as they come (docs/robot.md).",
    ),
    output_options,
    click.option("--name", default="vibtool", help="The node's name."),
    click.option(
        "--namespace",
        default="",
        show_default=False,
        help="The node's namespace; the output topics are relative to it (/NS/vibtool/...).",
    ),
)
@pass_session
def node(
    session: Session,
    signals: tuple[str, ...],
    observer_opts: ObserverOptions,
    fields: dict[str, Any],
) -> int:
    """Watch ROS 2 topics and publish the vibration index and eta, live.

    Each --signal's topic is subscribed once it appears in the graph. Per
    signal, with <name> as analyze's outputs name it (/wrench.wrench.force.z is
    wrench/wrench/force/z), relative to --namespace:

    \b
      vibtool/<name>/eta    std_msgs/msg/Float64, one per input message, in order
      vibtool/<name>/index  std_msgs/msg/Float64, likewise
      vibtool/<name>        sensor_msgs/msg/JointState: the input's header, name
                            [value, index_raw, index, eta], position those values
      /diagnostics          diagnostic_msgs/msg/DiagnosticArray, each second

    A sample that is not finite, lacks its field or is not after the previous
    one is skipped and counted (/diagnostics: ERROR). `ros2 param set` changes
    v_min, v_max and eta_min while it runs. SIGINT or SIGTERM stop it (exit 0);
    docs/robot.md.

    \b
    Examples:
      vibtool node --signal /wrench.wrench.force.z --preset slider --rate 500
      vibtool node --signal '/joint_states.velocity[*]' --config tuned.toml \\
          --qos sensor-data --namespace /arm
      vibtool node --signal /wrench.wrench.force.z --rate 500 --record run.mcap
      ros2 param set /vibtool v_min 20
    """
    from ..node.ros import NodeOptions, run_node

    configs = observer_opts.configs()
    session.go_live()  # a node runs until stopped: say things as they happen
    overwrite = fields.pop("force")
    result = run_node(NodeOptions(signals, configs, overwrite=overwrite, **fields), session.tell)
    if result.reason == "fail_above":
        fail_above = fields["fail_above"]
        assert result.index is not None and result.time is not None and fail_above is not None
        session.tell(exceeded(f"index of {result.signal}", result.index, fail_above, result.time))
        return EXIT_FAILED
    session.tell(f"vibtool node: stopped by {result.reason} after {result.messages} messages")
    return 0
