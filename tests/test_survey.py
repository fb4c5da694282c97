"""``vibtool survey`` and :func:`vibtool.survey.survey`: many logs, many signals, one row each.

The rows are held to what ``analyze`` gives for each log alone (its library
summary and its printed table); the executors (this process, local worker
processes, a two-worker Dask ``LocalCluster``) to each other, row for row; a
worker that dies is retried once, by a log that really kills its process.
Logs are made in ``tmp_path`` from the sample data with the real writers,
beside real logs of ``../shared/realdata``.
"""

from __future__ import annotations

import fnmatch
import functools
import json
import os
import re
import shutil
import signal
import subprocess
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata, stiff_ros2_bag
from cli_helpers import SMOOTH_CSV, STIFF_CSV, run, run_on_a_terminal, vibtool_command
from hypothesis import assume, given
from hypothesis import strategies as st

from vibtool.analysis.offline import analyze_signals
from vibtool.analysis.plan import plan_outputs
from vibtool.errors import ConfigError, InputError, VibtoolWarning
from vibtool.observer.config import preset
from vibtool.readers import inventory, read_signal
from vibtool.readers.patterns import expand, matches
from vibtool.series.clock import iso_utc
from vibtool.series.request import SignalRequest
from vibtool.series.units import without_unit
from vibtool.survey import SignalConfigs, SurveyRow, survey
from vibtool.survey.discover import find_logs
from vibtool.survey.run import safe_part, unique_parts

SAFE_NAME = re.compile(
    r"[A-Za-z0-9](?:[A-Za-z0-9.-]|_(?!_))*__[A-Za-z0-9](?:[A-Za-z0-9.-]|_(?!_))*\.csv"
)


def _library_summary(log, signal, config=None):
    """What ``vibtool analyze LOG --signal S`` computes: analyze_signals' summary."""
    plan = plan_outputs(str(log), format="table")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", VibtoolWarning)  # the survey's rows hold them
        report = analyze_signals(
            log, SignalRequest(signal=signal), (), config or preset("slider"), plan
        ).reports[0]
    return report.summary


def _assert_row_is(row: SurveyRow, summary) -> None:
    assert row.error is None, row.error
    assert row.samples == summary.samples
    assert row.duration_s == summary.duration_s
    assert row.rate_hz == summary.rate_hz
    assert row.peak_index == summary.peak_index
    assert row.peak_time_s == summary.peak_index_time_s
    assert row.eta_min == summary.min_eta
    assert row.eta_below_1_s == summary.time_below_one_s
    assert row.spans == len(summary.eta_spans)
    finite = [r for r in summary.eta_recovery_s if np.isfinite(r)]
    assert row.worst_recovery_s == (max(finite) if finite else None)
    assert len([w for w in row.warnings if w in " ".join(row.warnings)]) >= len(summary.caveats)


@pytest.fixture
def tree(tmp_path):
    """A folder of logs: CSV and Parquet samples, a ROS 2 bag folder, a README, a hidden file."""
    root = tmp_path / "logs"
    (root / "robot 1" / "shift-2").mkdir(parents=True)
    shutil.copy(STIFF_CSV, root / "robot 1" / "stiff.csv")
    shutil.copy(SMOOTH_CSV, root / "robot 1" / "shift-2" / "smooth.csv")
    pd.read_csv(SMOOTH_CSV).to_parquet(root / "smooth10.parquet")
    pd.read_csv(STIFF_CSV).to_parquet(root / "smooth9.parquet")
    stiff_ros2_bag(root / "bag")
    (root / "README.md").write_text("not a log\n")
    (root / ".stiff.csv.part").write_bytes(STIFF_CSV.read_bytes())
    return root


def test_rows_equal_analyze_for_each_log_alone(tree, tmp_path):
    slow = preset("slider").replace(wide_window=2.0, narrow_window=0.2)  # fits 25 Hz
    (tmp_path / "slow.toml").write_text("wide_window = 2.0\nnarrow_window = 0.2\n")
    logs = [
        (tree / "robot 1" / "stiff.csv", "velocity", None),
        (tree / "robot 1" / "shift-2" / "smooth.csv", "force", None),
        (tree / "smooth10.parquet", "force", None),
        (tree / "bag", "/wrench.wrench.force.x", None),
        (realdata("plotjuggler/motor_data.csv"), "force", None),
        (realdata("panda-comanip/symbol17_rec5.parquet"), "Fz", None),
        (realdata("plotjuggler/fake_joint_state.bag"), "/fake_joints_state.position[1]", None),
        (realdata("plotjuggler/rosbag2_test"), "/battery.voltage", slow),
    ]
    for log, name, config in logs:
        (row,) = survey(log, [name], config, jobs=1).rows
        assert (row.log, row.signal) == (str(log), name)
        summary = _library_summary(log, name, config)
        _assert_row_is(row, summary)
        given = ["--config", tmp_path / "slow.toml"] if config else []
        printed = run("analyze", log, "--signal", name, "--format", "table", *given)
        assert printed.returncode == 0, printed.stderr
        assert printed.stdout.decode() == summary.to_text()
        assert f"peak index    {row.peak_index:.4g} at t = {row.peak_time_s:.3f} s" in (
            printed.stdout.decode()
        )
        if "fake_joint" in str(log):  # a warning of the reader is the row's
            assert "sample times are irregular" in row.warnings[0]
    (bag,) = survey(tree / "bag", ["/wrench.wrench.force.x"], jobs=1).rows
    start = read_signal(tree / "bag", SignalRequest(signal="/wrench.wrench.force.x")).start_utc_ns
    assert bag.start_utc == (None if start is None else iso_utc(start))


def test_a_folder_is_searched_and_a_bag_folder_is_one_log(tree):
    found = [f.path for f in find_logs([tree])]
    assert found == [
        str(tree / "bag"),
        str(tree / "robot 1" / "shift-2" / "smooth.csv"),
        str(tree / "robot 1" / "stiff.csv"),
        str(tree / "smooth9.parquet"),  # natural order: 9 before 10
        str(tree / "smooth10.parquet"),
    ]
    real = [Path(f.path) for f in find_logs([realdata("rosbag2")])]
    assert real == sorted(p.parent for p in realdata("rosbag2").rglob("metadata.yaml"))
    (empty := tree / "empty").mkdir()
    (gone,) = find_logs([empty])
    assert gone.error is not None and "no log in folder" in gone.error


def test_globs_quoted_or_not(tree):
    by_glob = [f.path for f in find_logs([f"{tree}/**/*.csv"])]
    assert by_glob == [
        str(tree / "robot 1" / "shift-2" / "smooth.csv"),
        str(tree / "robot 1" / "stiff.csv"),
    ]
    # a file matched inside a bag folder stands for the bag
    assert [f.path for f in find_logs([f"{tree}/*/*.db3"])] == [str(tree / "bag")]
    result = survey([f"{tree}/*.parquet", f"{tree}/nothing*.csv"], ["velocity"], jobs=1)
    assert [(r.log, r.error is None) for r in result] == [
        (f"{tree}/nothing*.csv", False),
        (str(tree / "smooth9.parquet"), True),
        (str(tree / "smooth10.parquet"), True),
    ]
    assert "no file or folder matches" in result.rows[0].error


def test_patterns_expand_against_the_log(tmp_path):
    frame = pd.read_csv(STIFF_CSV)
    table = pd.DataFrame(
        {"time": frame["time"], "Fx": frame["force"], "Fy": frame["velocity"], "Fz": frame["force"]}
    )
    table["Tx"] = frame["velocity"]
    table.to_csv(tmp_path / "ft.csv", index=False)
    inv = inventory(tmp_path / "ft.csv")
    assert expand(["F?"], inv) == (["Fx", "Fy", "Fz"], [])
    assert expand(["F[xy]", "T*", "nope*"], inv) == (["Fx", "Fy", "Tx"], ["nope*"])
    assert expand(["*"], inv)[0] == ["Fx", "Fy", "Fz", "Tx"]  # never the time column
    joints = inventory(realdata("plotjuggler/fake_joint_state.bag"))
    names, _ = expand(["/fake_joints_state.position[*]"], joints)
    assert names == [f"/fake_joints_state.position[joint_{k}]" for k in range(6)]  # by name
    wrench = inventory(stiff_ros2_bag(tmp_path / "bag"))
    assert expand(["/wrench.*.force.*"], wrench)[0] == [
        f"/wrench.wrench.force.{a}" for a in "xyz"
    ]  # and no header.stamp fields
    # each expanded row is the row of that signal alone
    result = survey(tmp_path / "ft.csv", ["F?", "missing*", "Tx"], jobs=1)
    assert [r.signal for r in result] == ["Fx", "Fy", "Fz", "missing*", "Tx"]  # as given
    for row in result:
        if row.signal == "missing*":  # not an error: the other patterns name signals
            assert row.error is None and row.peak_index is None
            assert "no signal matches 'missing*'" in row.unmatched
            assert "Fx, Fy, Fz, Tx" in row.unmatched
        else:
            _assert_row_is(row, _library_summary(tmp_path / "ft.csv", row.signal))


_TOKENS = st.sampled_from(["a", "b", ".", "/", "_", "*", "?", "[ab]", "[!a]", "[a-c]"])


@given(st.lists(_TOKENS, max_size=6).map("".join), st.text("ab./_c", max_size=8))
def test_table_patterns_match_as_fnmatch(pattern, name):
    assert matches(pattern, name, table=True) == fnmatch.fnmatchcase(name, pattern)


@given(st.text("ab]![-*?", min_size=1, max_size=8), st.text("ab]![-", max_size=6))
def test_any_bracket_text_matches_as_fnmatch(pattern, name):
    """Brackets as typed, not only well-formed classes: ``F[!]`` once made an invalid regex
    (a traceback in analyze and survey). fnmatch's one quirk is left out: a reversed range
    it drops can leave a ``!`` first in the class, which it then reads as any character
    (and a name equal to the pattern is that signal, whatever fnmatch says)."""
    assume(pattern != name)
    assume("!" not in pattern[pattern.find("-") :] if "-" in pattern else True)
    either = fnmatch.fnmatchcase(name, pattern) or fnmatch.fnmatchcase(without_unit(name), pattern)
    assert matches(pattern, name, table=True) == either


@given(st.lists(st.sampled_from(["v", "[*]", "[2]", "*", "."]), max_size=5).map("".join))
def test_message_patterns_take_brackets_as_elements(pattern):
    name = "v[2].v[10]"
    reference = re.escape(pattern).replace(r"\[\*\]", r"\[[^\]]*\]").replace(r"\*", ".*")
    assert matches(pattern, name, table=False) == bool(re.fullmatch(reference, name))


def test_a_config_per_signal_pattern_is_a_lookup(tmp_path):
    shutil.copy(STIFF_CSV, tmp_path / "stiff.csv")
    iad = preset("iad").replace(wide_window=0.5, narrow_window=0.05)
    configs = SignalConfigs(preset("slider"), (("vel*", iad),))
    rows = {r.signal: r for r in survey(tmp_path, ["force", "velocity"], configs, jobs=1)}
    assert json.loads(rows["velocity"].config)["wide_window"] == 0.5
    assert json.loads(rows["force"].config) == preset("slider").to_dict()
    _assert_row_is(rows["velocity"], _library_summary(tmp_path / "stiff.csv", "velocity", iad))


def _bad_logs(root: Path) -> dict[str, Path]:
    logs = {
        "good": root / "good.csv",
        "empty": root / "empty.csv",
        "garbage": root / "garbage.bag",
        "cut": root / "cut.parquet",
    }
    shutil.copy(STIFF_CSV, logs["good"])
    logs["empty"].write_bytes(b"")
    logs["garbage"].write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 8)
    pd.read_csv(STIFF_CSV).to_parquet(root / "whole.parquet")
    logs["cut"].write_bytes((root / "whole.parquet").read_bytes()[:3000])
    (root / "whole.parquet").unlink()
    return logs


def test_a_corrupt_log_gets_its_error_and_the_survey_goes_on(tmp_path):
    logs = _bad_logs(tmp_path)
    out = tmp_path / "out" / "survey.json"
    out.parent.mkdir()
    proc = run("survey", tmp_path, "--signal", "velocity", "-o", out, "--jobs", "2")
    assert proc.returncode == 2, proc.stderr
    assert b"3 of 4 rows have an error" in proc.stderr
    assert b"Traceback" not in proc.stderr
    rows = {Path(r["log"]).stem: r for r in json.loads(out.read_text())}
    assert rows["good"]["error"] is None and rows["good"]["peak_index"] > 40
    for name in ("empty", "garbage", "cut"):
        alone = run("analyze", logs[name], "--signal", "velocity")
        assert alone.returncode == 2
        # the error as the command line says it, for that log alone
        assert rows[name]["error"] == alone.stderr.decode().strip().removeprefix("Error: ")
        assert rows[name]["peak_index"] is None


def test_fail_above_exits_1_and_the_table_is_worst_first(tmp_path):
    shutil.copy(STIFF_CSV, tmp_path / "stiff.csv")
    shutil.copy(SMOOTH_CSV, tmp_path / "smooth.csv")
    over = run("survey", tmp_path, "--signal", "velocity", "--fail-above", "40", "--jobs", "1")
    assert over.returncode == 1
    assert b"1 of 2 rows exceed --fail-above 40;" in over.stderr
    under = run("survey", tmp_path, "--signal", "velocity", "--fail-above", "50", "--jobs", "1")
    assert under.returncode == 0
    assert [r["log"] for r in json.loads(under.stdout)] == [
        str(tmp_path / "smooth.csv"),
        str(tmp_path / "stiff.csv"),
    ]
    table = run("survey", tmp_path, "--signal", "velocity", "--format", "table", "--jobs", "1")
    lines = table.stdout.decode().splitlines()
    assert lines[0].startswith("log") and "stiff" in lines[1] and "smooth" in lines[2]


def test_files_hold_the_rows_in_every_format(tmp_path):
    logs = _bad_logs(tmp_path)
    result = survey(logs.values(), ["velocity", "force"], jobs=1)
    outputs = {}
    for suffix in ("csv", "json", "parquet"):
        outputs[suffix] = tmp_path / f"s.{suffix}"
        given = ["--signal", "velocity", "--signal", "force", "-o", outputs[suffix]]
        proc = run("survey", *logs.values(), *given, "--jobs", "1")
        assert proc.returncode == 2
    expected = result.columns()
    back = {
        "json": pd.DataFrame(json.loads(outputs["json"].read_text())),
        "parquet": pd.read_parquet(outputs["parquet"]),
        "csv": pd.read_csv(outputs["csv"], keep_default_na=False, na_values=[""]),
    }
    for fmt, frame in back.items():
        assert list(frame.columns) == list(expected), fmt
        for name in ("peak_index", "eta_below_1_s", "duration_s"):
            got = [None if pd.isna(v) else float(v) for v in frame[name]]
            assert got == expected[name], (fmt, name)
        assert [None if pd.isna(v) else v for v in frame["error"]] == expected["error"], fmt
    assert list(back["parquet"]["warnings"].map(list)) == [list(w) for w in expected["warnings"]]


def test_output_is_atomic_and_never_overwritten_unasked(tmp_path):
    shutil.copy(STIFF_CSV, tmp_path / "stiff.csv")
    out = tmp_path / "survey.csv"
    out.write_text("keep me\n")
    proc = run("survey", tmp_path / "stiff.csv", "--signal", "velocity", "-o", out)
    assert proc.returncode == 2 and proc.stderr.startswith(b"Error: output file")
    assert out.read_text() == "keep me\n"
    proc = run("survey", tmp_path / "stiff.csv", "--signal", "velocity", "-o", out, "--force")
    assert proc.returncode == 0 and out.read_text().startswith("log,signal,")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stiff.csv", "survey.csv"]


def test_ctrl_c_leaves_no_partial_file(tmp_path):
    """A log that never ends (a FIFO nobody writes) holds the survey; SIGINT ends it whole."""
    shutil.copy(STIFF_CSV, tmp_path / "stiff.csv")
    fifo = tmp_path / "never.csv"
    os.mkfifo(fifo)
    out = tmp_path / "survey.csv"
    given = ["-o", out, "--jobs", "2", "--timelines", tmp_path / "timelines"]
    proc = subprocess.Popen(
        [*vibtool_command(), "survey", fifo, tmp_path / "stiff.csv", *given],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        # Ctrl-C reaches a foreground process, whose SIGINT is not ignored as a background job's is
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    writer = None
    try:
        deadline = time.monotonic() + 60
        while writer is None and time.monotonic() < deadline:  # until a worker opens the FIFO
            try:
                writer = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
            except OSError:
                time.sleep(0.05)
        assert writer is not None, "the survey never opened the FIFO"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
        if writer is not None:
            os.close(writer)
    assert proc.returncode == 130, err
    assert b"Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["never.csv", "stiff.csv", "timelines"]
    assert all(SAFE_NAME.fullmatch(p.name) for p in (tmp_path / "timelines").iterdir())


def test_timeline_names_are_safe_unique_and_inside_the_folder(tmp_path):
    logs = tmp_path / "logs"
    (logs / "a b").mkdir(parents=True)
    (logs / "a_b").mkdir()
    frame = pd.read_csv(STIFF_CSV)
    hostile = {"../../escape": frame["force"], "a/b": frame["velocity"], "A/B": frame["force"]}
    hostile |= {"..": frame["velocity"], "x__y": frame["force"], "é\\x": frame["velocity"]}
    table = pd.DataFrame({"time": frame["time"], **hostile})
    for folder in ("a b", "a_b"):  # the same name once made safe
        table.to_csv(logs / folder / "_..run.csv.csv", index=False)
        table.to_csv(logs / folder / "x__y.csv", index=False)
    folder = tmp_path / "timelines"
    given = ["--signal", "*", "--timelines", folder, "-o", tmp_path / "s.json"]
    proc = run("survey", logs, *given, "--jobs", "1")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((tmp_path / "s.json").read_text())
    assert len(rows) == 4 * len(hostile)
    written = sorted(p.name for p in folder.iterdir())
    assert len(written) == len(rows) and all(p.is_file() for p in folder.iterdir())
    assert len({n.casefold() for n in written}) == len(written)
    assert all(SAFE_NAME.fullmatch(n) for n in written), written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["logs", "s.json", "timelines"]
    # a timeline holds what analyze writes for that log and signal
    alone = tmp_path / "alone.csv"
    log = logs / "a b" / "x__y.csv"
    assert run("analyze", log, "--signal", "a/b", "-o", alone).returncode == 0
    (mine,) = [n for n in written if n.startswith(safe_part(str(log)) + "__a_b")]
    assert (folder / mine).read_bytes() == alone.read_bytes()
    again = run("survey", logs, "--signal", "*", "--timelines", folder, "--jobs", "1")
    assert again.returncode == 2 and b"is not empty" in again.stderr


@given(st.lists(st.text(min_size=0, max_size=150), max_size=8))
def test_name_parts_are_safe_and_unique(texts):
    parts = unique_parts(texts)
    assert len({p.casefold() for p in parts}) == len(parts)
    for part in parts:
        assert re.fullmatch(r"[A-Za-z0-9](?:[A-Za-z0-9.-]|_(?!_))*(?:-\d+)?", part), part
        assert len(part) <= 130


# ---------------------------------------------------------------- executors


def kill_some(marks: str, path: str) -> None:
    """``before_read``: end this process for logs named ``killer*``, and once for ``flaky*``."""
    name = Path(path).name
    mark = Path(marks) / name
    if name.startswith("killer") or (name.startswith("flaky") and not mark.exists()):
        mark.touch()
        os.kill(os.getpid(), signal.SIGKILL)


def _fleet(root: Path) -> list[Path]:
    root.mkdir()
    names = ["a.csv", "flaky.csv", "killer.csv", "b.parquet"]
    for k, name in enumerate(names):
        source = STIFF_CSV if k % 2 else SMOOTH_CSV
        if name.endswith(".parquet"):
            pd.read_csv(source).to_parquet(root / name)
        else:
            shutil.copy(source, root / name)
    return [root / n for n in names]


def test_a_killed_worker_is_retried_once_then_reported(tmp_path):
    logs = _fleet(tmp_path / "fleet")
    (marks := tmp_path / "marks").mkdir()
    inline = survey(logs, ["velocity"], jobs=1)
    hook = functools.partial(kill_some, str(marks))
    pooled = survey(logs, ["velocity"], jobs=2, before_read=hook)
    by_log = {Path(r.log).name: r for r in pooled}
    assert "died 2 time(s)" in by_log["killer.csv"].error
    assert by_log["flaky.csv"].error is None  # died once, then surveyed
    assert [r for r in pooled if r.error is None] == [
        r for r in inline if Path(r.log).name != "killer.csv"
    ]
    assert [r.log for r in pooled] == [r.log for r in inline]


@pytest.fixture(scope="module")
def cluster():
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    # one retry after a worker death, as the survey documents for a scheduler
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with (
            distributed.LocalCluster(
                n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
            ) as local,
            distributed.Client(local) as client,
        ):
            yield client


def test_a_dask_local_cluster_gives_the_local_rows(tmp_path, cluster):
    a, _, killer, b = _fleet(tmp_path / "fleet")  # killer: two deaths, so retried once
    logs = [a, killer, b, tmp_path / "none.csv"]
    (marks := tmp_path / "marks").mkdir()
    local = survey(logs, ["velocity", "f*"], jobs=1)
    hook = functools.partial(kill_some, str(marks))
    dask = survey(logs, ["velocity", "f*"], scheduler=cluster.scheduler.address, before_read=hook)
    killed = [r for r in dask if Path(r.log).name == "killer.csv"]
    assert killed and all("died 2 time(s)" in r.error for r in killed)
    # Dask charges a death to every task assigned to the worker that died, queued ones too:
    # a log queued twice behind the killer is reported as died, never as other rows
    for log in (a, b, tmp_path / "none.csv"):
        got = [r for r in dask if r.log == str(log)]
        died = bool(got) and all(r.error and "died 2 time(s)" in r.error for r in got)
        assert got == [r for r in local if r.log == str(log)] or died, log
    assert list(dict.fromkeys(r.log for r in dask)) == list(dict.fromkeys(r.log for r in local))
    # the command line, pointed at the cluster by the environment, prints the same rows
    address = cluster.scheduler.address
    proc = run("survey", *logs, "--signal", "velocity", env={"DASK_SCHEDULER_ADDRESS": address})
    assert proc.returncode == 2  # none.csv
    printed = [(r["log"], r["peak_index"]) for r in json.loads(proc.stdout)]
    assert printed == [(r.log, r.peak_index) for r in local if r.signal == "velocity"]


def test_bad_arguments_are_errors():
    with pytest.raises(ConfigError, match="jobs"):
        survey(STIFF_CSV, ["velocity"], jobs=0)
    with pytest.raises(InputError, match="no path"):
        survey([], ["velocity"])
    proc = run("survey", STIFF_CSV, "--jobs", "0")
    assert proc.returncode == 2 and proc.stderr.startswith(b"Error: Invalid value for '--jobs'")
    proc = run("survey", STIFF_CSV, "-o", "x.txt")
    assert proc.returncode == 2 and b"suffix '.txt'" in proc.stderr


def test_a_terminal_gets_a_progress_bar_and_the_table(tmp_path):
    shutil.copy(STIFF_CSV, tmp_path / "stiff.csv")
    shutil.copy(SMOOTH_CSV, tmp_path / "smooth.csv")
    code, text = run_on_a_terminal("survey", tmp_path, "--signal", "velocity", "--jobs", "1")
    assert code == 0
    assert "surveying [" in text and "\x1b[2K" in text  # drawn, then cleared
    assert "log" in text and "peak" in text and "stiff.csv" in text


def test_the_whole_real_tree_is_surveyed_without_surprises():
    """Every real log: figures, or an error as ``analyze`` says it; never an exception."""
    shared = realdata()
    picks = [shared / "plotjuggler", shared / "panda-comanip"]
    result = survey(picks, ["velocity", "F?", "/imu.linear_acceleration.z"], jobs=1)
    assert len({r.log for r in result}) == len(find_logs(picks))
    ok = [r for r in result if r.error is None and r.unmatched is None]
    assert {r.signal for r in ok} == {"velocity", "Fx", "Fy", "Fz"}
    imu = [r for r in result if r.signal == "/imu.linear_acceleration.z" and r.error is None]
    assert not imu  # 25 Hz: the slider preset's windows do not fit it
    for row in result:
        assert (row.error is None and row.unmatched is None) == (row.peak_index is not None)
    assert json.loads(result.rows[0].config) == preset("slider").to_dict()
