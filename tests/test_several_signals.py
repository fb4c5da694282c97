"""``vibtool analyze`` with several signals: each signal's rows and summary are its own run's.

Every check compares the several-signal run with single-signal runs of the same
installed ``vibtool``: the long-form timeline's rows of a signal (first column
``signal``) are, as text, the rows of that signal's own timeline; its summary is
that run's summary; the figure has a row per signal.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import (
    EPOCH_NS,
    humble,
    joint_state_message,
    realdata,
    stiff_frame,
    wrench_message,
    write_ros2_bag,
)
from cli_helpers import STIFF_CSV, assert_clean_error, run, run_process

STIFF_SIGNALS = ("force", "velocity", "desired_velocity")


def _ok(*args: object):
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc


def _single_csv(log: Path, signal: str, *extra: object) -> list[str]:
    """The timeline rows (no header) of ``signal`` alone."""
    return _ok("analyze", log, "--signal", signal, *extra).stdout.decode().splitlines()[1:]


def _long_csv(text: str) -> dict[str, list[str]]:
    """A long-form CSV's rows by signal, each row without its first field."""
    lines = text.splitlines()
    assert lines[0].startswith("signal,")
    rows: dict[str, list[str]] = {}
    for line in lines[1:]:
        name, rest = next(csv.reader([line]))[0], line.split(",", 1)[1]
        if line.startswith('"'):  # a quoted name: the rest follows its closing quote
            rest = line[len(_csv_field(name)) + 1 :]
        rows.setdefault(name, []).append(rest)
    return rows


def _csv_field(name: str) -> str:
    out = io.StringIO()
    csv.writer(out, lineterminator="").writerow([name])
    return out.getvalue()


@pytest.fixture(scope="module")
def joint_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A ROS 2 bag (mcap storage) with /joint_states (3 joints) and /wrench, 2 s at 500 Hz."""
    store, frame = humble(), stiff_frame()[:1000]

    def messages():
        for t, force, velocity in zip(frame["time"], frame["force"], frame["velocity"]):
            ns = EPOCH_NS + round(t * 1e9)
            joints = [float(velocity), 2.0 * float(velocity), float(force)]
            yield (
                "/joint_states",
                "sensor_msgs/msg/JointState",
                ns,
                joint_state_message(store, ns, ["a", "b", "c"], joints),
            )
            yield (
                "/wrench",
                "geometry_msgs/msg/WrenchStamped",
                ns,
                wrench_message(store, ns, float(force)),
            )

    return write_ros2_bag(tmp_path_factory.mktemp("bags") / "joints", messages(), storage="mcap")


def test_stiff_csv_long_form_rows_are_each_signals_own_run(tmp_path: Path) -> None:
    args = [a for s in STIFF_SIGNALS for a in ("--signal", s)]
    proc = run_process("analyze", STIFF_CSV, *args, "-o", tmp_path / "long.csv")
    assert proc.returncode == 0, proc.stderr.decode()
    text = (tmp_path / "long.csv").read_text()
    assert text.splitlines()[0] == "signal,time,value,index_raw,index,eta"
    rows = _long_csv(text)
    assert list(rows) == list(STIFF_SIGNALS)  # in the order given
    for signal in STIFF_SIGNALS:
        assert rows[signal] == _single_csv(STIFF_CSV, signal)


def test_one_signal_keeps_todays_columns() -> None:
    for given in ("force", "forc?"):  # a pattern naming one signal is one signal
        out = _ok("analyze", STIFF_CSV, "--signal", given).stdout.decode()
        assert out.splitlines()[0] == "time,value,index_raw,index,eta"
        assert out.splitlines()[1:] == _single_csv(STIFF_CSV, "force")


@pytest.mark.parametrize("suffix", [".json", ".parquet"])
def test_json_and_parquet_long_form(tmp_path: Path, suffix: str) -> None:
    import pandas as pd

    out = tmp_path / f"long{suffix}"
    _ok("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity", "-o", out)
    for signal in ("force", "velocity"):
        alone = tmp_path / f"{signal}{suffix}"
        _ok("analyze", STIFF_CSV, "--signal", signal, "-o", alone)
        if suffix == ".json":
            rows = [r for r in json.loads(out.read_text()) if r.pop("signal") == signal]
            assert rows == json.loads(alone.read_text())
        else:
            long = pd.read_parquet(out)
            assert list(long.columns)[0] == "signal"
            mine = long[long["signal"] == signal].drop(columns="signal").reset_index(drop=True)
            pd.testing.assert_frame_equal(mine, pd.read_parquet(alone), check_exact=True)


def test_extrema_long_form(tmp_path: Path) -> None:
    _ok("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity", "-o", tmp_path / "t.csv",
        "--extrema", tmp_path / "x.csv")  # fmt: skip
    rows = _long_csv((tmp_path / "x.csv").read_text())
    for signal in ("force", "velocity"):
        _ok("analyze", STIFF_CSV, "--signal", signal, "-o", tmp_path / f"{signal}.csv",
            "--extrema", tmp_path / f"{signal}_x.csv")  # fmt: skip
        assert rows[signal] == (tmp_path / f"{signal}_x.csv").read_text().splitlines()[1:]
        assert rows[signal]  # the stiff log has extrema in both


def _summaries(*args: object) -> dict[str, dict]:
    doc = json.loads(_ok("analyze", *args, "--summary", "--format", "json").stdout)
    return {s["signal"]: s for s in doc["signals"]}


def test_summary_per_signal_equals_single_runs() -> None:
    several = _summaries(STIFF_CSV, *[a for s in STIFF_SIGNALS for a in ("--signal", s)])
    assert list(several) == list(STIFF_SIGNALS)
    for signal in STIFF_SIGNALS:
        assert several[signal] == _summaries(STIFF_CSV, "--signal", signal)[signal]


def test_panda_column_glob() -> None:
    log = realdata("panda-comanip/symbol17_rec2.csv")
    proc = run_process("analyze", log, "--signal", "F?")
    assert proc.returncode == 0, proc.stderr.decode()
    rows = _long_csv(proc.stdout.decode())
    assert list(rows) == ["Fx", "Fy", "Fz"]
    for signal in rows:
        assert rows[signal] == _single_csv(log, signal)
    several = _summaries(log, "--signal", "F?")
    assert several["Fz"] == _summaries(log, "--signal", "Fz")["Fz"]


def test_bag_patterns_field_star_and_every_element(joint_bag: Path, tmp_path: Path) -> None:
    proc = _ok(
        "analyze", joint_bag, "--signal", "/joint_states.velocity[*]",
        "--signal", "/wrench.wrench.force.*",
    )  # fmt: skip
    rows = _long_csv(proc.stdout.decode())
    # one signal per joint name, in the message's order (not velocity[0], [1], [2])
    joints = [f"/joint_states.velocity[{k}]" for k in "abc"]
    forces = [f"/wrench.wrench.force.{a}" for a in "xyz"]
    assert list(rows) == joints + forces
    for signal in (*joints, forces[0], forces[1]):
        assert rows[signal] == _single_csv(joint_bag, signal), signal
    # y and z are constant: said of them by name, and the summary is unjudged
    err = proc.stderr.decode()
    assert "Warning: /wrench.wrench.force.y: the signal is constant" in err
    summaries = _summaries(joint_bag, "--signal", "/wrench.wrench.force.*")
    assert not summaries[forces[1]]["judged"] and summaries[forces[1]]["warnings"]
    assert summaries[forces[0]] == _summaries(joint_bag, "--signal", forces[0])[forces[0]]


def test_message_outputs_hold_a_channel_per_signal(joint_bag: Path, tmp_path: Path) -> None:
    from mcap.reader import make_reader

    log = joint_bag / "joints.mcap"  # the bag's own MCAP file, which a copy can be made of
    out, merged = tmp_path / "o.mcap", tmp_path / "m.mcap"
    _ok("analyze", log, "--signal", "/joint_states.velocity[*]", "-o", out, "--merge-into", merged)
    for path, theirs in ((out, set()), (merged, {"/joint_states", "/wrench"})):
        with path.open("rb") as handle:
            summary = make_reader(handle).get_summary()
        assert summary is not None
        topics = {c.topic for c in summary.channels.values()}
        ours = topics - theirs
        assert theirs <= topics
        assert len([t for t in ours if not t.endswith("/spans")]) == 3, topics
        assert len([t for t in ours if t.endswith("/spans")]) == 3, topics


def test_bag_output_of_several_signals(joint_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / "result_bag"
    _ok("analyze", joint_bag, "--signal", "/joint_states.velocity[*]", "-o", f"{out}/")
    inv = json.loads(_ok("topics", out, "--format", "json").stdout)
    names = {t["name"] for t in inv["topics"]}
    for k in "abc":  # velocity[a]: a channel per joint name
        assert any(f"/velocity/{k}/" in n for n in names), names


def test_figure_has_a_row_per_signal(tmp_path: Path) -> None:
    from PIL import Image

    sizes = {}
    for n in (2, 3):
        fig = tmp_path / f"fig{n}.png"
        args = [a for s in STIFF_SIGNALS[:n] for a in ("--signal", s)]
        _ok("analyze", STIFF_CSV, *args, "--plot", fig, "-o", tmp_path / f"t{n}.csv")
        sizes[n] = Image.open(fig).size
    from vibtool.outputs.plotting import DPI, ROW_HEIGHT

    assert sizes[2][0] == sizes[3][0]
    assert sizes[3][1] - sizes[2][1] == pytest.approx(ROW_HEIGHT * DPI, abs=2)


def test_figure_rows_on_the_library_side() -> None:
    from vibtool.analysis.offline import observe_signals
    from vibtool.observer.config import resolve_config
    from vibtool.outputs.plotting import plot_result
    from vibtool.series.request import SignalRequest

    config = resolve_config(None)
    runs, _ = observe_signals(STIFF_CSV, SignalRequest(), list(STIFF_SIGNALS), config)
    fig = plot_result([r.result for r in runs])
    assert len(fig.axes) == 3 * len(STIFF_SIGNALS)


def test_config_per_signal_on_the_library_side() -> None:
    import dataclasses

    from vibtool.analysis.offline import expand_signals, observe_signals
    from vibtool.observer.config import resolve_config
    from vibtool.series.request import SignalRequest
    from vibtool.survey import SignalConfigs

    default = resolve_config(None)
    other = dataclasses.replace(default, v_min=5.0, v_max=10.0)
    configs = SignalConfigs(default, (("*velocity", other),))
    names = expand_signals(STIFF_CSV, SignalRequest(), ["*"])
    assert names == ["desired_velocity", "force", "velocity"]
    runs, _ = observe_signals(STIFF_CSV, SignalRequest(), names, configs)
    assert [r.result.config for r in runs] == [other, default, other]
    alone, _ = observe_signals(STIFF_CSV, SignalRequest(), ["velocity"], other)
    np.testing.assert_array_equal(runs[2].result.eta, alone[0].result.eta)


def test_a_name_and_its_position_are_one_signal() -> None:
    out = _ok("analyze", STIFF_CSV, "--signal", "force", "--signal", "2").stdout.decode()
    assert out.splitlines()[0] == "time,value,index_raw,index,eta"


def test_names_that_need_quoting(tmp_path: Path) -> None:
    frame = stiff_frame()
    log = tmp_path / "odd.csv"
    frame.rename(columns={"force": "f,1", "velocity": 'v"2'}).to_csv(log, index=False)
    text = _ok("analyze", log, "--signal", "f,1", "--signal", 'v"2').stdout.decode()
    names = {row[0] for row in list(csv.reader(io.StringIO(text)))[1:]}
    assert names == {"f,1", 'v"2'}
    rows = _long_csv(text)
    assert rows["f,1"] == _single_csv(log, "f,1")
    doc = json.loads(_ok("analyze", log, "--signal", "f,1", "--signal", 'v"2', "--format",
                         "json").stdout)  # fmt: skip
    assert {r["signal"] for r in doc} == {"f,1", 'v"2'}


def test_fail_above_names_the_worst_signal() -> None:
    proc = run("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity",
               "--fail-above", "40")  # fmt: skip
    assert proc.returncode == 1
    err = proc.stderr.decode()
    assert "index of force" in err and "2 of 2 signals exceed it" in err


def test_segments_judge_each_signal() -> None:
    proc = run("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity",
               "--calm", "0:2", "--vibrating", "6:9", "-o", "-")  # fmt: skip
    err = proc.stderr.decode()
    assert "force: one pass over the whole log" in err
    assert "velocity: one pass over the whole log" in err


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--signal", "G?"], ["no signal matches --signal G?", "force", "vibtool topics"]),
        (["--signal", "force", "--signal", "velocity", "--stream"], ["drop --stream"]),
        (["--signal", "F*", "--stream"], ["drop --stream", "pattern"]),
        (["--signal", "force", "--signal", "velocity", "--observer", "spectral"], ["one signal"]),
    ],
)
def test_clear_errors(args: list[str], words: list[str]) -> None:
    line = assert_clean_error(run("analyze", STIFF_CSV, *args))
    for word in words:
        assert word in line, line


def test_a_pattern_on_stdin_is_an_error() -> None:
    proc = run("analyze", "-", "--signal", "f*", input=STIFF_CSV.read_bytes())
    assert "name each signal" in assert_clean_error(proc)


def test_names_on_stdin() -> None:
    proc = run("analyze", "-", "--signal", "force", "--signal", "velocity",
               input=STIFF_CSV.read_bytes())  # fmt: skip
    assert proc.returncode == 0, proc.stderr.decode()
    assert list(_long_csv(proc.stdout.decode())) == ["force", "velocity"]


def test_no_file_on_error(tmp_path: Path) -> None:
    out = tmp_path / "long.csv"
    proc = run("analyze", STIFF_CSV, "--signal", "force", "--signal", "nope", "-o", out)
    assert "nope" in assert_clean_error(proc)
    assert not out.exists() and not list(tmp_path.iterdir())


def test_an_element_by_name_is_a_name_not_a_pattern(joint_bag: Path) -> None:
    # [b] looks the joint up in the message's name array: the reader's, as before
    by_name = _single_csv(joint_bag, "/joint_states.velocity[b]")
    assert by_name == _single_csv(joint_bag, "/joint_states.velocity[1]")
    proc = _ok("analyze", joint_bag, "--signal", "/joint_states.velocity[b]",
               "--signal", "/joint_states.velocity[c]")  # fmt: skip
    rows = _long_csv(proc.stdout.decode())
    assert list(rows.values()) == [by_name, _single_csv(joint_bag, "/joint_states.velocity[2]")]


def test_a_bracket_in_a_table_is_a_character_class() -> None:
    rows = _long_csv(_ok("analyze", STIFF_CSV, "--signal", "[fv]*").stdout.decode())
    assert list(rows) == ["force", "velocity"]


def test_what_is_said_of_the_log_is_said_once_for_all_its_signals() -> None:
    # every joint of this bag shares one irregular clock: one warning, not one per joint
    bag = realdata("plotjuggler/fake_joint_state.bag")
    proc = run_process("analyze", bag, "--signal", "/fake_joints_state.velocity[*]", "--summary")
    assert proc.returncode == 0, proc.stderr.decode()
    lines = proc.stderr.decode().splitlines()
    irregular = [line for line in lines if "sample times are irregular" in line]
    assert len(irregular) == 1
    per_joint = [line for line in lines if "velocity[joint_" in line]
    assert len(per_joint) == 6 and len(set(per_joint)) == 6  # each joint's own warning stays
