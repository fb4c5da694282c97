"""``vibtool simulate`` end to end, as a real process."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from cli_helpers import assert_clean_error, run

from vibtool.observer.config import preset
from vibtool.simulation.engine import simulate_run
from vibtool.simulation.request import SimulationRequest
from vibtool.simulation.run import TIMELINE_COLUMNS

SHORT = ("--duration", "3")


def summary(*args: str) -> tuple[int, dict]:
    proc = run("simulate", *args, "--format", "json")
    assert proc.returncode in (0, 1), proc.stderr.decode()
    return proc.returncode, json.loads(proc.stdout)


def test_json_summary_puts_both_runs_side_by_side():
    code, data = summary("--plant", "slider", "--scenario", "stiff-hold", *SHORT)
    assert code == 0
    assert data["plant"] == "slider" and data["check"] is None
    (scenario,) = data["scenarios"]
    assert scenario["scenario"] == "stiff-hold"
    for key in (
        "vibration_rms",
        "vibration_p2p_last_s",
        "time_to_suppression_s",
        "min_eta",
        "time_eta_below_1_s",
        "tracking_rms",
        "human_work_j",
    ):
        assert key in scenario["without_controller"] and key in scenario["with_controller"]
    assert scenario["with_controller"]["min_eta"] < 1.0 == scenario["without_controller"]["min_eta"]


def test_summary_is_json_when_piped_and_a_table_when_asked():
    proc = run("simulate", *SHORT)
    json.loads(proc.stdout)
    table = run("simulate", *SHORT, "--format", "table").stdout.decode()
    assert "without controller" in table and "with controller" in table
    assert "onset to suppression" in table


def test_check_passes_a_sensible_tuning():
    code, data = summary("--plant", "slider", "--check", "--duration", "5")
    assert code == 0 and data["check"]["passed"] is True
    assert [s["scenario"] for s in data["scenarios"]] == ["stiff-hold", "free-move"]


def test_check_fails_a_broken_tuning_with_the_reason():
    proc = run(
        "simulate",
        "--check",
        "--duration",
        "3",
        "--v-min",
        "1000",
        "--v-max",
        "2000",
        "--format",
        "json",
    )
    assert proc.returncode == 1
    data = json.loads(proc.stdout)
    assert data["check"]["passed"] is False
    assert "check failed" in proc.stderr.decode() and "ratio 1 > 0.2" in proc.stderr.decode()


def test_iad_check_passes_on_the_y_axis():
    code, data = summary("--plant", "iad", "--check", "--duration", "5")
    assert code == 0, data["check"]


@pytest.mark.parametrize("suffix", ["csv", "parquet"])
def test_timeline_file_holds_the_library_run_exactly(tmp_path, suffix):
    out = tmp_path / f"run.{suffix}"
    proc = run("simulate", *SHORT, "--seed", "5", "-o", out, "--format", "json")
    assert proc.returncode == 0, proc.stderr.decode()
    frame = pd.read_csv(out) if suffix == "csv" else pd.read_parquet(out)
    assert list(frame.columns) == list(TIMELINE_COLUMNS)
    assert len(frame) == 1501  # 3 s at 2 ms, both ends included
    expected = simulate_run(
        SimulationRequest("slider", "stiff-hold", "gain", preset("slider"), duration=3.0, seed=5),
        "stiff-hold",
        True,
    )
    for name in TIMELINE_COLUMNS:  # repr floats: the CSV reads back bit for bit
        np.testing.assert_array_equal(frame[name].to_numpy(), expected[name])


def test_no_control_timeline_has_eta_1(tmp_path):
    out = tmp_path / "off.csv"
    assert run("simulate", *SHORT, "--no-control", "-o", out).returncode == 0
    assert (pd.read_csv(out)["eta"] == 1.0).all()


def test_ros2_without_the_controller_starts_no_dds_node(tmp_path):
    """--no-control runs only with eta held, which needs no observer over DDS: the run is
    the in-process one, and rclpy is never loaded (nor needed: it may be absent)."""
    dds, local = tmp_path / "dds.csv", tmp_path / "local.csv"
    code = (
        "import sys\nfrom vibtool.cli import main\ntry:\n    main(sys.argv[1:])\n"
        "except SystemExit as end:\n    assert end.code == 0, end.code\n"
        "sys.exit('rclpy' in sys.modules)"
    )
    args = ["simulate", *SHORT, "--no-control", "--ros2", "-o", str(dds)]
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, check=False)
    assert proc.returncode == 0, proc.stderr.decode()
    assert run("simulate", *SHORT, "--no-control", "--eta-delay", "1", "-o", local).returncode == 0
    assert dds.read_bytes() == local.read_bytes()


def test_same_seed_gives_the_same_bytes(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    for path in (a, b):
        assert run("simulate", "--scenario", "free-move", *SHORT, "-o", path).returncode == 0
    assert a.read_bytes() == b.read_bytes()


def test_plot_writes_a_png(tmp_path):
    png = tmp_path / "fig.png"
    proc = run(
        "simulate",
        "--plant",
        "section5",
        "--strategy",
        "admittance",
        "--v-min",
        "15",
        "--v-max",
        "25",
        "--duration",
        "5",
        "--plot",
        png,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_help_shows_examples_and_units():
    text = run("simulate", "--help").stdout.decode()
    assert "Examples:" in text and "vibtool simulate --plant iad --check" in text
    assert "(m/s)" in text and "2 ms step" in text


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--plant", "crane"), "'slider', 'iad', 'section5'"),
        (("--scenario", "dance"), "'free-move', 'stiff-hold', 'stiff-move', 'profile'"),
        (("--strategy", "luck"), "'gain', 'admittance', 'damping'"),
        (("--inertia", "-3"), "slider: --inertia must be > 0, was -3"),
        (("--virtual-mass", "-2"), "--virtual-mass must be > 0"),
        (("--hand-mass", "-1"), "arm: --hand-mass must be >= 0"),
        (("--force-limit", "-1"), "--force-limit must be > 0 N"),
        (("--force-delay", "0.003"), "--force-delay must be a whole number"),
        (("--actuator-delay", "0.003"), "whole number of 2 ms steps"),
        (("--plant", "section5", "--scenario", "stiff-hold"), "no person in the loop"),
        (("--check", "--no-control"), "drop --no-control"),
        (("--duration", "0.2"), "--duration must be at least 1 s"),
        (("--force-limit", "inf", "--actuator-gain", "4e7"), "unstable at step"),
        (("--v-min", "40", "--v-max", "30"), "--v-min (40.0) must be smaller than --v-max"),
        (("-o", "timeline.txt"), "not a timeline format"),
    ],
)
def test_bad_input_is_one_error_line(tmp_path, args, needle):
    short = () if "--duration" in args else SHORT  # an option given twice is its own error
    proc = run("simulate", *short, *args, cwd=tmp_path)
    line = assert_clean_error(proc)
    assert needle in line, line
    assert list(tmp_path.iterdir()) == []  # no output, no temporary file


def test_existing_output_is_not_overwritten_unasked(tmp_path):
    out = tmp_path / "run.csv"
    out.write_text("keep me")
    line = assert_clean_error(run("simulate", *SHORT, "-o", out))
    assert "already exists" in line and out.read_text() == "keep me"
    assert run("simulate", *SHORT, "-o", out, "--force").returncode == 0
    assert out.read_text().startswith("time,force,")


def test_a_failed_run_leaves_no_files(tmp_path):
    out, png = tmp_path / "run.csv", tmp_path / "fig.png"
    proc = run(
        "simulate",
        *SHORT,
        "--force-limit",
        "inf",
        "--actuator-gain",
        "4e7",
        "-o",
        out,
        "--plot",
        png,
    )
    assert_clean_error(proc)
    assert list(tmp_path.iterdir()) == []


def test_noise_that_drives_the_admittance_beyond_any_speed_is_unstable():
    # found by fuzzing options with another seed: --force-noise 1e300 made a desired
    # velocity of 1e296 m/s, whose RMS overflowed to inf and broke the JSON (a traceback)
    line = assert_clean_error(
        run("simulate", "--duration", "1", "--format", "json", "--force-noise", "1e300")
    )
    assert "went unstable at step 0" in line
    assert re.search(r"desired_velocity = \d\.\d{1,5}e\+29\d,", line), line  # six digits
    assert len(line) < 300
