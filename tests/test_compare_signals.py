"""``vibtool compare`` with several ``--signal``: a case per signal, each that signal's own.

The reference for every case is ``compare`` on that signal alone, run by the
installed ``vibtool``: every field of its case but the measured costs must be
equal. Logs: the stiff-interaction CSV, and a ROS 2 bag whose port (force on
``/wrench`` at 1 kHz, velocity of one joint on ``/joint_states`` at 500 Hz) is
interpolated onto the watched signal's times.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import EPOCH_NS, humble, wrench_message, write_ros2_bag
from cli_helpers import STIFF_CSV, assert_clean_error, run

SEGMENTS = ("--calm", "0:0.6", "--vibrating", "3.9:4.6", "--format", "json")
PORT = ("--force-column", "force", "--velocity-column", "velocity")


def _cases(*args: object) -> list[dict]:
    proc = run("compare", *args)
    assert proc.returncode == 0, proc.stderr.decode()
    return json.loads(proc.stdout)["cases"]


def test_a_case_per_column_each_its_own_compare() -> None:
    cases = _cases(STIFF_CSV, "--signal", "force", "--signal", "velocity", *PORT, *SEGMENTS)
    assert [c["signal"] for c in cases] == ["force", "velocity"]
    for case in cases:
        (alone,) = _cases(STIFF_CSV, "--signal", case["signal"], *PORT, *SEGMENTS)
        assert case == alone
    # the watched signal matters: the time observer's verdicts differ between them
    times = [next(o for o in c["observers"] if o["observer"] == "time") for c in cases]
    assert times[0] != times[1]


def test_a_pattern_gives_a_case_per_column(tmp_path: Path) -> None:
    import pandas as pd

    frame = pd.read_csv(STIFF_CSV)
    frame["v2"] = 2.0 * frame["velocity"]
    path = tmp_path / "two.csv"
    frame[["time", "force", "velocity", "v2"]].to_csv(path, index=False)
    cases = _cases(path, "--signal", "v*", *SEGMENTS)
    assert [c["signal"] for c in cases] == ["v2", "velocity"]  # natural order
    for case in cases:
        passivity = next(o for o in case["observers"] if o["observer"] == "passivity")
        assert not passivity["ran"]  # no port given


def test_text_report_has_a_section_per_signal() -> None:
    proc = run(
        "compare", STIFF_CSV, "--signal", "force", "--signal", "velocity", *PORT,
        *SEGMENTS[:-2], "--format", "table",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr.decode()
    text = proc.stdout.decode()
    assert text.count("observer  alarm rule") == 2
    assert ", signal force;" in text and ", signal velocity;" in text


JOINTS = ("b_joint", "a_joint")  # message order, not sorted


def _port_bag(path: Path) -> Path:
    store = humble()
    t = store.types
    messages = []
    for k in range(4000):  # /wrench at 1 kHz, 4 s
        ns = EPOCH_NS + k * 1_000_000
        fx = 5.0 * np.sin(2 * np.pi * 1.0 * k / 1000) + (k > 2000) * np.sin(
            2 * np.pi * 12 * k / 1000
        )
        messages.append(
            (
                "/wrench",
                "geometry_msgs/msg/WrenchStamped",
                ns + 40_000,
                wrench_message(store, ns, fx),
            )
        )
    for k in range(2000):  # /joint_states at 500 Hz
        ns = EPOCH_NS + k * 2_000_000 + 500_000
        s = k / 500
        v = 0.1 * np.cos(2 * np.pi * s) + (s > 2) * 0.05 * np.sin(2 * np.pi * 12 * s)
        stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        message = t["sensor_msgs/msg/JointState"](
            header=t["std_msgs/msg/Header"](stamp=stamp, frame_id=""),
            name=list(JOINTS),
            position=np.zeros(2),
            velocity=np.array([v, 0.5 * v + 0.01 * np.sin(7 * s)]),
            effort=np.zeros(2),
        )
        messages.append(("/joint_states", "sensor_msgs/msg/JointState", ns + 90_000, message))
    messages.sort(key=lambda m: m[2])
    return write_ros2_bag(path, messages)


@pytest.fixture(scope="module")
def port_bag(tmp_path_factory) -> Path:
    return _port_bag(tmp_path_factory.mktemp("port") / "bag")


BAG_PORT = (
    "--force-column", "/wrench.wrench.force.x",
    "--velocity-column", "/joint_states.velocity[a_joint]",
)  # fmt: skip
BAG_SEGMENTS = ("--calm", "0:1.5", "--vibrating", "2.2:3.5", "--format", "json")


def test_message_log_joints_by_name_with_an_aligned_port(port_bag: Path) -> None:
    star = "/joint_states.velocity[*]"
    cases = _cases(port_bag, "--signal", star, *BAG_PORT, *BAG_SEGMENTS)
    assert [c["signal"] for c in cases] == [f"/joint_states.velocity[{j}]" for j in JOINTS]
    for case in cases:
        passivity = next(o for o in case["observers"] if o["observer"] == "passivity")
        assert passivity["ran"]
        (alone,) = _cases(port_bag, "--signal", case["signal"], *BAG_PORT, *BAG_SEGMENTS)
        assert case == alone


def test_errors_are_those_of_one_signal(port_bag: Path) -> None:
    missing = ("--force-column", "/wrench.wrench.force.q", *BAG_PORT[2:])
    several = assert_clean_error(
        run("compare", port_bag, "--signal", "/joint_states.velocity[*]", *missing, *BAG_SEGMENTS)
    )
    one = assert_clean_error(
        run(
            "compare", port_bag, "--signal", "/joint_states.velocity[a_joint]", *missing,
            *BAG_SEGMENTS,
        )
    )  # fmt: skip
    assert several == one and "force" in several
    line = assert_clean_error(run("compare", port_bag, "--signal", "/nope.*", *BAG_SEGMENTS))
    assert "no signal matches" in line and "/joint_states.position[a_joint]" in line
    assert "more (see 'vibtool topics" in line  # the rest, cut to fit a terminal
