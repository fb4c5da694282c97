"""``vibtool tune --from LOG`` end to end, through the installed command."""

from __future__ import annotations

import io
import json
import tomllib

import pandas as pd
import pytest
from cli_helpers import SMOOTH_CSV, STIFF_CSV, assert_clean_error, run

import vibtool
from vibtool import observe

# Read off the stiff sample log (velocity high-passed above 5 Hz, RMS per 0.5 s):
# about 1e-3 m/s until 2.5 s, 6e-3 to 4e-2 m/s from 3 s to 8.3 s, quiet again after 8.5 s.
STIFF_SEGMENTS = ("--calm", "0:2.5", "--vibrating", "3:8")


def tune_stiff(*extra, segments=STIFF_SEGMENTS):
    return run("tune", "--from", STIFF_CSV, "--signal", "velocity", *segments, *extra)


def test_stiff_sample_tunes_and_analyze_reads_the_file(tmp_path):
    out = tmp_path / "tuned.toml"
    proc = tune_stiff("-o", out)
    assert proc.returncode == 0, proc.stderr.decode()
    report = proc.stdout.decode()
    assert "vibration band: 7.27 to 8.14 Hz" in report
    assert "vibrating 3:8: eta < 1 for" in report
    assert f"wrote {out}" in proc.stderr.decode()
    data = tomllib.loads(out.read_text())
    assert data["report"]["vibrating_segments"] == "3:8"
    assert 7.0 < data["report"]["f_high_hz"] < 8.5
    loaded = vibtool.load_config(out)
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "--config", out)
    assert proc.returncode == 0, proc.stderr.decode()
    timeline = pd.read_csv(io.BytesIO(proc.stdout))
    calm = timeline[timeline["time"] <= 2.5]
    vibrating = timeline[(timeline["time"] >= 3) & (timeline["time"] <= 8)]
    assert calm["index"].max() < loaded.v_min
    assert (calm["eta"] == 1.0).all()
    assert vibrating["index"].max() > loaded.v_max


def test_without_output_the_tuning_goes_to_stdout_and_the_report_to_stderr():
    proc = tune_stiff("--format", "json")
    assert proc.returncode == 0, proc.stderr.decode()
    data = json.loads(proc.stdout)
    assert data["report"]["remedy"] == "table1"
    assert "changed from Table 1" in proc.stderr.decode()
    toml = tune_stiff()
    assert tomllib.loads(toml.stdout.decode())["wide_window"] == data["wide_window"]


def test_json_file_reads_back(tmp_path):
    out = tmp_path / "tuned.json"
    assert tune_stiff("-o", out).returncode == 0
    loaded = vibtool.load_config(out)
    assert loaded == vibtool.observer.config.config_from_mapping(json.loads(out.read_text()))
    assert run("analyze", STIFF_CSV, "--signal", "velocity", "--config", out).returncode == 0


def test_plot_is_written(tmp_path):
    out, fig = tmp_path / "t.toml", tmp_path / "t.png"
    proc = tune_stiff("-o", out, "--plot", fig)
    assert proc.returncode == 0, proc.stderr.decode()
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_without_segments_it_surveys_and_asks_for_them(tmp_path):
    fig = tmp_path / "survey.png"
    proc = run("tune", "--from", STIFF_CSV, "--signal", "velocity", "--plot", fig)
    assert proc.returncode == 0, proc.stderr.decode()
    text = proc.stdout.decode()
    assert "7.81 Hz" in text and "noise floor" in text and "suggested band: --fl" in text
    assert "--signal velocity --calm" in text and "--vibrating" in text
    assert fig.exists()


def test_smooth_sample_surveys_and_its_halves_cannot_be_separated(tmp_path):
    proc = run("tune", "--from", SMOOTH_CSV, "--signal", "velocity")
    assert proc.returncode == 0, proc.stderr.decode()
    assert "noise floor" in proc.stdout.decode()
    out, fig = tmp_path / "t.toml", tmp_path / "t.png"
    proc = run(
        "tune",
        "--from",
        SMOOTH_CSV,
        "--signal",
        "velocity",
        "--calm",
        "0:5",
        "--vibrating",
        "5:10",
        "-o",
        out,
        "--plot",
        fig,
    )
    assert proc.returncode == 1
    assert "no tuning written" in proc.stderr.decode()
    assert "Traceback" not in proc.stderr.decode()
    # no tuning that would not work, but the figure that shows why
    assert not out.exists()
    assert fig.stat().st_size > 0 and f"wrote {fig}" in proc.stderr.decode()
    assert list(tmp_path.iterdir()) == [fig]


def _sim_log(tmp_path):
    """10 s of simulated free motion, then 10 s of a stiff hold, as one CSV log."""
    parts = []
    for scenario in ("free-move", "stiff-hold"):
        path = tmp_path / f"{scenario}.csv"
        proc = run(
            "simulate",
            "--plant",
            "slider",
            "--scenario",
            scenario,
            "--no-control",
            "-o",
            path,
            "--format",
            "json",
        )
        assert proc.returncode == 0, proc.stderr.decode()
        parts.append(pd.read_csv(path)[["time", "measured_velocity"]])
    parts[1]["time"] += parts[0]["time"].iloc[-1] + 0.002
    log = tmp_path / "sim.csv"
    pd.concat(parts).to_csv(log, index=False)
    return log


def test_simulated_log_tunes(tmp_path):
    log = _sim_log(tmp_path)
    out = tmp_path / "sim.toml"
    proc = run(
        "tune",
        "--from",
        log,
        "--signal",
        "measured_velocity",
        "--calm",
        "0:10",
        "--vibrating",
        "11:20",
        "-o",
        out,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    data = tomllib.loads(out.read_text())
    assert 20.0 < data["report"]["f_high_hz"] < 23.0
    cfg = vibtool.load_config(out)
    frame = pd.read_csv(log)
    t, y = frame["time"].to_numpy(), frame["measured_velocity"].to_numpy()
    calm = observe(t[t <= 10], y[t <= 10], cfg)
    vib = observe(t[t >= 11], y[t >= 11], cfg)
    assert calm.index.max() < cfg.v_min < cfg.v_max < vib.index.max()


@pytest.mark.parametrize(
    ("segments", "needle"),
    [
        (("--calm", "0:2.5", "--vibrating", "3:11"), "ends after the log"),
        (("--calm", "0:4", "--vibrating", "3:8"), "overlap"),
        (("--calm", "0:2.5", "--calm", "2:3", "--vibrating", "3:8"), "overlap"),
        (("--calm", "0:0.2", "--vibrating", "3:8"), "at least 0.25 s"),
        (("--calm", "2.5:0", "--vibrating", "3:8"), "T0 must be before T1"),
        (("--calm", "1:1", "--vibrating", "3:8"), "T0 must be before T1"),
        (("--calm", "zero:2", "--vibrating", "3:8"), "is not T0:T1"),
        (("--calm", "0-2", "--vibrating", "3:8"), "is not T0:T1"),
        (("--calm", "0:2.5"), "both --calm and --vibrating"),
    ],
)
def test_bad_segments_are_one_error_line(tmp_path, segments, needle):
    out = tmp_path / "t.toml"
    line = assert_clean_error(tune_stiff("-o", out, segments=segments))
    assert needle in line
    assert not out.exists()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--fl", "2"), "drop --fl/--fh"),
        (("-o", "{tmp}/x.toml"), "--output needs --calm"),
        (("--plot", "{tmp}/x.jpg"), "not a figure format"),
        (("--signal", "nope"), "no signal column"),
        (("--format", "json", "-o", "{tmp}/x.toml"), "does not match the suffix"),
    ],
)
def test_bad_options_are_one_error_line(tmp_path, args, needle):
    args = tuple(a.format(tmp=tmp_path) for a in args)
    segments = () if "-o" in args and "--format" not in args else STIFF_SEGMENTS
    signal = () if "--signal" in args else ("--signal", "velocity")  # an option given once
    proc = run("tune", "--from", STIFF_CSV, *signal, *segments, *args)
    assert needle in assert_clean_error(proc)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args", [("--calm", "0:1"), ("--signal", "velocity"), ("--plot", "x.png"), ("--dedupe",)]
)
def test_log_options_need_from(args):
    line = assert_clean_error(run("tune", "--fl", "2", "--fh", "15", *args))
    assert "needs --from LOG" in line


def test_band_options_are_still_needed_without_from():
    assert "--fl and --fh" in assert_clean_error(run("tune", "--fl", "2"))


def test_existing_output_is_kept_without_force(tmp_path):
    out = tmp_path / "t.toml"
    out.write_text("precious\n")
    assert "--force" in assert_clean_error(tune_stiff("-o", out))
    assert out.read_text() == "precious\n"
    assert tune_stiff("-o", out, "--force").returncode == 0
    assert "wide_window" in out.read_text()


def test_rate_option_reads_a_log_without_time(tmp_path):
    log = tmp_path / "no_time.csv"
    pd.read_csv(STIFF_CSV)[["velocity"]].to_csv(log, index=False)
    with_rate = run("tune", "--from", log, "--rate", "500", *STIFF_SEGMENTS)
    assert with_rate.returncode == 0, with_rate.stderr.decode()
    assert with_rate.stdout == tune_stiff().stdout  # the same samples give the same tuning


@pytest.mark.parametrize("scale", ["5e-324", "1e-300", "1e300"])
def test_a_scale_that_puts_the_index_beyond_a_double_is_refused(tmp_path, scale):
    # found by fuzzing options with another seed: --scale 5e-324 divided by zero rounding
    # the thresholds, 1e300 overflowed them (tracebacks)
    out = tmp_path / "t.toml"
    args = ("tune", "--from", STIFF_CSV, "--signal", "velocity", *STIFF_SEGMENTS, "--scale", scale)
    line = assert_clean_error(run(*args, "-o", out))
    assert f"with --scale {float(scale)!r} this log's index is" in line, line
    assert "leave out --scale" in line and not out.exists()
    assert run(*args[:-2], "-o", out).returncode in (0, 1)  # and without it, a tuning is made
