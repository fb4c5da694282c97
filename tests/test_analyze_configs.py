"""``analyze --config`` with a table per signal pattern: each signal's run is its table's.

The reference for every signal is a single-signal run of the installed
``vibtool`` given the file's top-level parameters alone (``--config``) and the
table's values as flags: its timeline rows must be, as text, that signal's rows
of the several-signal run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import EPOCH_NS, humble, stiff_frame, write_ros2_bag
from cli_helpers import assert_clean_error, run

BASE = """\
wide_window = 0.5
narrow_window = 0.02
scale = 20.0
v_min = 10.0
v_max = 30.0
"""

TABLES = {
    "Fz": {"scale": 2.0, "v_min": 1.0},
    "F[xy]": {"scale": 5.0, "rise_limit": 100.0},
}

FLAGS = {"scale": "--scale", "v_min": "--v-min", "rise_limit": "--rise-limit"}


def _toml(tables: dict[str, dict[str, float]]) -> str:
    text = BASE
    for pattern, table in tables.items():
        text += f"\n[signal.{json.dumps(pattern)}]\n"
        text += "".join(f"{k} = {v!r}\n" for k, v in table.items())
    return text


def _ok(*args: object):
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc


def _rows(text: str) -> dict[str, list[str]]:
    """A long-form CSV's rows by signal, without the first field (names without commas)."""
    out: dict[str, list[str]] = {}
    for line in text.splitlines()[1:]:
        name, rest = line.split(",", 1)
        out.setdefault(name, []).append(rest)
    return out


def _flags(table: dict[str, float]) -> list[str]:
    return [a for k, v in table.items() for a in (FLAGS[k], repr(v))]


@pytest.fixture(scope="module")
def axes_csv(tmp_path_factory) -> Path:
    frame = stiff_frame()
    path = tmp_path_factory.mktemp("axes") / "ft.csv"
    table = pd.DataFrame(
        {
            "time": frame["time"],
            "Fx": frame["force"],
            "Fy": 0.5 * frame["force"],
            "Fz": frame["velocity"] * 30.0,
        }
    )
    table.to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("configs")
    (folder / "axes.toml").write_text(_toml(TABLES))
    (folder / "base.toml").write_text(BASE)
    return {"axes": folder / "axes.toml", "base": folder / "base.toml"}


def test_each_axis_runs_with_its_table(axes_csv: Path, files: dict[str, Path]) -> None:
    proc = _ok("analyze", axes_csv, "--signal", "F?", "--config", files["axes"], "--format", "csv")
    rows = _rows(proc.stdout.decode())
    assert list(rows) == ["Fx", "Fy", "Fz"]
    expected = {"Fx": TABLES["F[xy]"], "Fy": TABLES["F[xy]"], "Fz": TABLES["Fz"]}
    for signal, table in expected.items():
        alone = _ok(
            "analyze", axes_csv, "--signal", signal, "--config", files["base"], *_flags(table),
            "--format", "csv",
        )  # fmt: skip
        assert rows[signal] == alone.stdout.decode().splitlines()[1:], signal
    # and the tables did change something: Fx with the base alone differs
    base = _ok("analyze", axes_csv, "--signal", "Fx", "--config", files["base"], "--format", "csv")
    assert rows["Fx"] != base.stdout.decode().splitlines()[1:]


def test_the_summary_records_each_signals_config(axes_csv: Path, files: dict[str, Path]) -> None:
    proc = _ok(
        "analyze", axes_csv, "--signal", "Fx", "--signal", "Fz", "--config", files["axes"],
        "--summary", "--format", "json",
    )  # fmt: skip
    signals = {s["signal"]: s for s in json.loads(proc.stdout)["signals"]}
    assert signals["Fx"]["config"]["scale"] == 5.0
    assert signals["Fx"]["config"]["rise_limit"] == 100.0
    assert signals["Fz"]["config"]["scale"] == 2.0 and signals["Fz"]["config"]["v_min"] == 1.0


def test_flags_override_every_table(axes_csv: Path, files: dict[str, Path]) -> None:
    proc = _ok(
        "analyze", axes_csv, "--signal", "F?", "--config", files["axes"], "--scale", "7",
        "--summary", "--format", "json",
    )  # fmt: skip
    assert {s["config"]["scale"] for s in json.loads(proc.stdout)["signals"]} == {7.0}


def test_a_stream_uses_its_signals_table(axes_csv: Path, files: dict[str, Path]) -> None:
    by_table = _ok(
        "analyze", axes_csv, "--signal", "Fz", "--config", files["axes"], "--stream",
        "--rate", "500", "--format", "csv",
    )  # fmt: skip
    by_flags = _ok(
        "analyze", axes_csv, "--signal", "Fz", "--config", files["base"], *_flags(TABLES["Fz"]),
        "--stream", "--rate", "500", "--format", "csv",
    )  # fmt: skip
    assert by_table.stdout == by_flags.stdout and by_table.stdout.count(b"\n") > 1000


def test_a_table_that_names_no_signal_is_warned_about(
    axes_csv: Path, files: dict[str, Path], tmp_path: Path
) -> None:
    path = tmp_path / "typo.toml"
    path.write_text(_toml({"fz": {"scale": 2.0}}))
    proc = _ok("analyze", axes_csv, "--signal", "Fz", "--config", path, "--format", "csv")
    err = proc.stderr.decode()
    assert 'Warning: the config\'s table(s) [signal."fz"] named none' in err, err


def test_one_config_commands_still_refuse_tables(files: dict[str, Path]) -> None:
    line = assert_clean_error(run("simulate", "--config", files["axes"]))
    assert "analyze and survey" in line and "[signal." in line


def _joint_bag(path: Path) -> Path:
    frame = stiff_frame()
    store = humble()
    t = store.types

    def messages():
        for time_s, force, velocity in zip(frame["time"], frame["force"], frame["velocity"]):
            ns = EPOCH_NS + round(time_s * 1e9)
            stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="")
            values = np.array([velocity, 2.0 * velocity, 0.1 * force], dtype=np.float64)
            message = t["sensor_msgs/msg/JointState"](
                header=header,
                name=["shoulder", "elbow", "wrist"],
                position=np.zeros(3),
                velocity=values,
                effort=np.zeros(3),
            )
            yield "/joint_states", "sensor_msgs/msg/JointState", ns, message

    return write_ros2_bag(path, messages())


def test_joint_tables_by_name(tmp_path: Path) -> None:
    bag = _joint_bag(tmp_path / "joints")
    elbow = {"scale": 3.0, "v_min": 2.0}
    star = {"scale": 9.0}
    config = tmp_path / "joints.toml"
    config.write_text(
        _toml({"/joint_states.velocity[elbow]": elbow, "/joint_states.velocity[*]": star})
    )
    base = tmp_path / "base.toml"
    base.write_text(BASE)
    proc = _ok("analyze", bag, "--signal", "/joint_states.velocity[*]", "--config", config)
    rows = _rows(proc.stdout.decode())
    names = [f"/joint_states.velocity[{j}]" for j in ("shoulder", "elbow", "wrist")]
    assert list(rows) == names
    for name in names:
        table = elbow if name.endswith("[elbow]") else star  # the first table that names it
        alone = _ok("analyze", bag, "--signal", name, "--config", base, *_flags(table))
        assert rows[name] == alone.stdout.decode().splitlines()[1:], name


def test_a_table_by_index_of_named_joints_is_warned_about_with_the_names(tmp_path: Path) -> None:
    # [*] names joints by name: a table for velocity[0] names none, and the warning says the names
    bag = _joint_bag(tmp_path / "joints")
    config = tmp_path / "index.toml"
    config.write_text(_toml({"/joint_states.velocity[0]": {"scale": 3.0}}))
    names = [f"/joint_states.velocity[{j}]" for j in ("shoulder", "elbow", "wrist")]
    pattern = ["--signal", "/joint_states.velocity[*]", "--config", config]
    for command in (["analyze", bag, *pattern, "--summary"], ["survey", bag, *pattern]):
        proc = _ok(*command, "--format", "json")
        warned = [
            x for x in proc.stderr.decode().splitlines() if x.startswith("Warning: the config")
        ]
        assert len(warned) == 1, proc.stderr.decode()
        assert '[signal."/joint_states.velocity[0]"] named none of the 3 signal(s)' in warned[0]
        assert f"({', '.join(names)})" in warned[0], warned[0]
