"""``vibtool simulate --ros2``: the closed loop over a real DDS graph, through the installed command.

The plant is an rclpy node in the ``vibtool simulate`` process, the observer a ``vibtool
node`` process it starts; both wait for discovery by matched counts. Loopback only and a
ROS domain per test (:func:`test_node.ros_env`).
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import vibtool_command
from test_node import DEADLINE, needs_rclpy, ros_env  # noqa: F401  (a fixture, used by name)

#: A short stiff-hold whose eta falls within its 1.5 s: the comparison means something.
SHORT = ("--plant", "slider", "--duration", "1.5", "--v-min", "4", "--v-max", "8")


def simulate(*args: object) -> subprocess.CompletedProcess[str]:
    """``vibtool simulate --format json ARGS`` in this test's ROS environment (``ros_env``)."""
    command = [*vibtool_command(), "simulate", "--format", "json", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=3 * DEADLINE)


def timeline(path: Path) -> dict[str, np.ndarray]:
    table = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.asarray(table[name]) for name in table.dtype.names or ()}


@needs_rclpy
@pytest.mark.usefixtures("ros_env")
def test_lock_step_over_dds_equals_the_run_with_one_sample_delay(tmp_path: Path) -> None:
    """Every column bit for bit: the run's times are whole nanoseconds over 1e9, as the node
    times the plant's stamps."""
    dds, here, now = (tmp_path / f"{name}.csv" for name in ("dds", "here", "now"))
    over = simulate(*SHORT, "--ros2", "-o", dds)
    assert over.returncode == 0, over.stderr
    local = simulate(*SHORT, "--eta-delay", "1", "-o", here)
    simulate(*SHORT, "-o", now)
    a, b, c = timeline(dds), timeline(here), timeline(now)
    assert b["eta"].min() < 0.5 and b["eta"][0] == 1.0  # eta falls: the loop does close
    for name, column in b.items():
        np.testing.assert_array_equal(a[name], column, err_msg=name)
    assert not np.array_equal(c["velocity"], b["velocity"])  # the delay is what they share
    assert json.loads(over.stdout) == json.loads(local.stdout)
    assert json.loads(over.stdout)["eta_delay_steps"] == 1


@needs_rclpy
@pytest.mark.usefixtures("ros_env")
def test_check_over_dds_exits_as_in_process() -> None:
    """--check: the same verdict, exit status and summary as the in-process run with the delay."""
    args = ("--plant", "iad", "--check", "--duration", "1")
    over = simulate(*args, "--ros2")
    local = simulate(*args, "--eta-delay", "1")
    assert over.returncode in (0, 1), over.stderr
    assert over.returncode == local.returncode
    summary = json.loads(over.stdout)
    assert summary == json.loads(local.stdout)
    assert summary["check"]["passed"] == (over.returncode == 0)
    assert [s["scenario"] for s in summary["scenarios"]] == ["stiff-hold", "free-move"]


@needs_rclpy
@pytest.mark.usefixtures("ros_env")
def test_realtime_reports_its_deadlines() -> None:
    done = simulate("--plant", "slider", "--duration", "1", "--ros2", "--realtime")
    assert done.returncode == 0, done.stderr
    deadlines = json.loads(done.stdout)["deadlines"]
    assert deadlines["samples"] == 501  # the run with the controller; eta held needs no node
    assert 0 <= deadlines["missed"] <= deadlines["samples"]
    assert (deadlines["worst_late_s"] > 0) == (deadlines["missed"] > 0)


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (("--realtime",), "Error: --realtime paces the plant over DDS: add --ros2"),
        (
            ("--ros2", "--eta-delay", "0"),
            "Error: over DDS a sample's eta comes after it: --eta-delay must be at least 1 "
            "with --ros2",
        ),
    ],
)
def test_options_that_need_dds(args: tuple[str, ...], said: str) -> None:
    done = simulate(*args)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [said]


@pytest.mark.parametrize(
    "args", [("--no-control",), ("--inertia", "-1"), ("--plant", "section5", "--gain", "1")]
)
def test_rclpy_starts_only_for_a_run_with_the_observer(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: tuple[str, ...]
) -> None:
    """Without the controller no run needs the node, and a plant refused is refused before
    DDS: neither imports rclpy (here one that cannot be imported)."""
    (tmp_path / "rclpy").mkdir()
    (tmp_path / "rclpy" / "__init__.py").write_text("raise ImportError('no rclpy here')\n")
    path = [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(path))
    done = simulate("--duration", "1", "--ros2", *args)
    local = simulate("--duration", "1", "--eta-delay", "1", *args)
    assert "rclpy" not in done.stderr
    assert (done.returncode, done.stdout, done.stderr) == (
        local.returncode,
        local.stdout,
        local.stderr,
    )
