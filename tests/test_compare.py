"""``vibtool compare``: judging rules, labelled simulated cases, logs, and bad segments."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_helpers import SMOOTH_CSV, STIFF_CSV, assert_clean_error, run

from vibtool import SignalRequest, preset
from vibtool.baselines.compare import (
    LabelledCase,
    compare_case,
    compare_log,
    scenario_case,
)
from vibtool.baselines.spectral import SpectralConfig
from vibtool.errors import InputError
from vibtool.series.segments import Segment, parse_segment


def test_a_log_without_port_columns_reports_passivity_as_not_run():
    t = np.arange(1000) / 500.0
    y = np.where(t > 1.0, 0.05 * np.sin(2 * np.pi * 21.5 * t), 0.0)
    calm, vibrating = (Segment(0.0, 0.9, "calm"),), (Segment(1.0, 1.998, "vibrating"),)
    case = LabelledCase("sine", t, y, None, None, calm, vibrating, 0.002)
    res = compare_case(case, preset("slider"), SpectralConfig())
    by = {o.observer: o for o in res.outcomes}
    assert not by["passivity"].ran and "--force-column" in by["passivity"].reason
    assert by["spectral"].detected and by["spectral"].false_alarm_fraction == 0.0


def test_simulated_cases_are_labelled_from_the_true_velocity():
    stiff = scenario_case("stiff-hold", "slider", preset("slider"), duration=3.0)
    assert stiff.vibrating and not stiff.calm and stiff.vibrating[0].start < 0.1
    assert stiff.vibrating[0].kind == "vibrating"
    free = scenario_case("free-move", "slider", preset("slider"), duration=3.0)
    assert free.calm == (Segment(0.0, pytest.approx(3.0), "calm"),) and not free.vibrating


def test_segments_parse_as_tune_parses_them():
    assert parse_segment("2.5:4", "calm") == Segment(2.5, 4.0, "calm")
    assert parse_segment("2.5:4", "vibrating") == Segment(2.5, 4.0, "vibrating")
    assert parse_segment("-1:2", "calm") == Segment(-1.0, 2.0, "calm")  # a log's times may be
    for bad in ("4:2", "1", "a:b", "1:inf"):
        with pytest.raises(InputError, match="^calm '"):
            parse_segment(bad, "calm")


def test_compare_log_takes_segments_or_their_text():
    request = SignalRequest(signal="velocity")
    cfg, spec = preset("slider"), SpectralConfig()
    texts = compare_log(STIFF_CSV, request, cfg, spec, calm=["0:2.5"], vibrating=["3:8"])
    segs = compare_log(
        STIFF_CSV,
        request,
        cfg,
        spec,
        calm=[Segment(0.0, 2.5, "calm")],
        vibrating=[Segment(3.0, 8.0, "vibrating")],
    )
    (a,), (b,) = texts.to_dict()["cases"], segs.to_dict()["cases"]
    assert a["calm"] == b["calm"] == [[0.0, 2.5]] and a["vibrating"] == [[3.0, 8.0]]
    assert a == b


@pytest.mark.parametrize(
    "segments, words",
    [
        ({}, "calm='T0:T1' and/or vibrating='T2:T3'"),
        ({"calm": ["0:2.5"], "vibrating": ["2:8"]}, "calm 0:2.5 and vibrating 2:8 overlap"),
        ({"vibrating": ["3:18"]}, "vibrating 3:18 ends after the log"),
        ({"calm": ["0-2"]}, "calm '0-2' is not T0:T1"),
    ],
)
def test_compare_log_errors_name_the_library_arguments(segments, words):
    request = SignalRequest(signal="velocity")
    with pytest.raises(InputError) as info:
        compare_log(STIFF_CSV, request, preset("slider"), SpectralConfig(), **segments)
    assert words in str(info.value) and "--" not in str(info.value)


# --------------------------------------------------------------------------- command


def _observers(case: dict) -> dict:
    return {o["observer"]: o for o in case["observers"]}


def test_compare_scenarios_stiff_hold_and_free_move():
    proc = run(
        "compare",
        "--scenario",
        "stiff-hold",
        "--scenario",
        "free-move",
        "--duration",
        "5",
        "--format",
        "json",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    stiff, free = json.loads(proc.stdout)["cases"]
    s, f = _observers(stiff), _observers(free)
    for name in ("time", "passivity", "spectral"):
        assert s[name]["detected"] is True, name
    # the simulated stiff-hold vibration is sustained by the robot: energy flows out of it
    assert s["passivity"]["details"]["final_energy_j"] < 0
    assert f["passivity"]["details"]["final_energy_j"] > 0
    assert f["time"]["false_alarm_fraction"] == 0.0
    assert f["spectral"]["false_alarm_fraction"] == 0.0


def test_compare_sample_log_passivity_misses_the_passive_stiff_buzz():
    proc = run(
        "compare",
        STIFF_CSV,
        "--force-column",
        "force",
        "--velocity-column",
        "velocity",
        "--calm",
        "0:2.5",
        "--vibrating",
        "3:8",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    (case,) = json.loads(proc.stdout)["cases"]
    o = _observers(case)
    assert case["signal"] == "velocity"  # defaults to the velocity column
    assert o["time"]["detected"] and o["spectral"]["detected"]
    assert o["passivity"]["detected"] is False  # as the paper's Fig. 17
    assert o["time"]["false_alarm_fraction"] == 0.0


def test_compare_table_on_request_and_report_file(tmp_path):
    out = tmp_path / "report.txt"
    args = (
        "compare",
        SMOOTH_CSV,
        "--signal",
        "velocity",
        "--calm",
        "0:10",
        "--format",
        "table",
        "-o",
        out,
    )
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr.decode()
    text = out.read_text()
    assert "observer" in text and "passivity" in text and "not run" in text
    assert_clean_error(run(*args))  # exists: not overwritten without --force
    assert out.read_text() == text


@pytest.mark.parametrize(
    "args, words",
    [
        (["--calm", "0:2.5", "--vibrating", "2:8"], "overlap"),
        (["--vibrating", "3:18"], "ends after the log"),
        (["--calm", "0-2"], "T0:T1"),
        ([], "--calm"),
        (["--calm", "0:1", "--scenario", "stiff-hold"], "--scenario"),
        (
            ["--calm", "0:1", "--force-column", "forse", "--velocity-column", "velocity"],
            "'time', 'force'",
        ),
    ],
)
def test_bad_compare_input_is_one_error_line(args, words):
    line = assert_clean_error(run("compare", STIFF_CSV, "--signal", "velocity", *args))
    assert words in line


def test_compare_needs_a_log_or_a_scenario():
    assert "--scenario" in assert_clean_error(run("compare"))
