"""``analyze --summary`` and ``--summary-output``: the summary for scripts, checked against the timeline.

Each figure of the JSON summary is recomputed here from the timeline CSV the
same run writes (an independent reference: plain numpy over the rows), and
floats are compared exactly, since both are written with ``repr``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import (
    SMOOTH_CSV,
    STIFF_CSV,
    assert_clean_error,
    run,
    run_on_a_terminal,
    run_process,
)


def _ok(*args: object):
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc


def _runs(eta: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) row of each run of eta < 1."""
    below = np.concatenate(([False], eta < 1.0, [False]))
    edges = np.flatnonzero(np.diff(below.astype(int)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _check_against_timeline(entry: dict, frame: pd.DataFrame) -> None:
    t, index, eta = (frame[c].to_numpy() for c in ("time", "index", "eta"))
    assert entry["samples"] == len(frame)
    assert entry["span_s"] == float(t[-1] - t[0])
    rate = entry["rate_hz"]
    assert rate == pytest.approx(1.0 / np.median(np.diff(t)), rel=1e-9)
    k = int(np.argmax(index))
    assert entry["peak_index"] == float(index[k])
    assert entry["peak_time_s"] == float(t[k])
    assert entry["eta_min"] == float(eta.min())
    assert entry["eta_below_1_s"] == pytest.approx(np.count_nonzero(eta < 1) / rate, rel=1e-12)
    runs = _runs(eta)
    assert len(entry["spans"]) == len(runs)
    for span, (a, b) in zip(entry["spans"], runs):
        assert span["start_s"] == float(t[a])
        assert span["end_s"] == float(t[b])
        assert span["eta_min"] == float(eta[a : b + 1].min())
        open_at_end = b == len(t) - 1
        if open_at_end:
            assert span["recovery_s"] is None
        else:
            assert 0.0 <= span["recovery_s"] <= float(t[b + 1] - t[a])


def test_summary_output_beside_the_timeline(tmp_path: Path) -> None:
    timeline, summary = tmp_path / "t.csv", tmp_path / "s.json"
    proc = run_process(
        "analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity",
        "-o", timeline, "--summary-output", summary,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stdout == b""  # both went to files
    doc = json.loads(summary.read_text())
    assert doc["source"] == str(STIFF_CSV)
    long = pd.read_csv(timeline)
    for entry in doc["signals"]:
        rows = long[long["signal"] == entry["signal"]].drop(columns="signal")
        _check_against_timeline(entry, rows.reset_index(drop=True))
        assert entry["spans"], entry["signal"]  # the stiff log vibrates in both
        assert entry["judged"] and entry["warnings"] == []
        assert entry["config"]["v_max"] == 34.0


def test_summary_of_one_signal_and_the_timeline_on_the_side(tmp_path: Path) -> None:
    timeline = tmp_path / "t.csv"
    # piped: JSON; -o still writes the timeline, in its suffix's format
    proc = _ok("analyze", STIFF_CSV, "--signal", "velocity", "--summary", "-o", timeline)
    doc = json.loads(proc.stdout)
    assert [s["signal"] for s in doc["signals"]] == ["velocity"]
    frame = pd.read_csv(timeline)
    assert list(frame.columns) == ["time", "value", "index_raw", "index", "eta"]
    _check_against_timeline(doc["signals"][0], frame)


def test_summary_without_vibration_has_no_spans() -> None:
    doc = json.loads(_ok("analyze", SMOOTH_CSV, "--signal", "velocity", "--summary").stdout)
    (entry,) = doc["signals"]
    assert entry["spans"] == [] and entry["eta_below_1_s"] == 0.0 and entry["eta_min"] == 1.0


def test_summary_table(tmp_path: Path) -> None:
    text = _ok("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity",
               "--summary", "--format", "table").stdout.decode()  # fmt: skip
    lines = text.splitlines()
    assert lines[0] == f"{STIFF_CSV}: 2 signal(s)"
    assert any(line.startswith("force ") for line in lines)
    assert "spans of eta < 1:" in lines
    out = tmp_path / "s.txt"
    _ok("analyze", STIFF_CSV, "--signal", "force", "--signal", "velocity", "-o", tmp_path / "t.csv",
        "--summary-output", out)  # fmt: skip
    assert out.read_text() == text


def test_unjudged_signal_says_why(tmp_path: Path) -> None:
    log = tmp_path / "flat.csv"
    frame = pd.read_csv(STIFF_CSV)
    frame["flat"] = 3.0
    frame.to_csv(log, index=False)
    proc = _ok("analyze", log, "--signal", "flat", "--signal", "force", "--summary")
    flat, force = json.loads(proc.stdout)["signals"]
    assert not flat["judged"] and "constant" in flat["warnings"][0]
    assert force["judged"] and force["warnings"] == []
    assert "Warning: flat: the signal is constant" in proc.stderr.decode()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--summary", "--summary-output", "s.json"], ["give one of them"]),
        (["--summary", "--format", "csv"], ["--summary prints a table or JSON"]),
        (["--summary", "--stream"], ["--summary needs the whole log"]),
        (["--summary-output", "s.csv"], ["summary"]),
        (["--summary", "--observer", "spectral"], ["time-domain observer"]),
    ],
)
def test_clear_errors(tmp_path: Path, args: list[str], words: list[str]) -> None:
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", *args, cwd=tmp_path)
    line = assert_clean_error(proc)
    for word in words:
        assert word in line, line
    assert not list(tmp_path.iterdir())


def test_existing_summary_file_is_kept(tmp_path: Path) -> None:
    summary = tmp_path / "s.json"
    summary.write_text("mine")
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "-o", tmp_path / "t.csv",
               "--summary-output", summary)  # fmt: skip
    assert_clean_error(proc)
    assert summary.read_text() == "mine" and not (tmp_path / "t.csv").exists()
    _ok("analyze", STIFF_CSV, "--signal", "velocity", "-o", tmp_path / "t.csv",
        "--summary-output", summary, "--force")  # fmt: skip
    assert json.loads(summary.read_text())["signals"][0]["signal"] == "velocity"


def test_a_terminal_sees_each_warning_once(tmp_path: Path) -> None:
    # the summary table lists the warnings; on the same screen stderr does not repeat them
    panda = realdata("panda-comanip/symbol17_rec2.csv")
    status, drawn = run_on_a_terminal("analyze", panda, "--signal", "F?", "--summary")
    assert status == 0, drawn
    lines = drawn.splitlines()
    shown = [line for line in lines if line.startswith("Warning: ")]
    assert len(shown) == 3 == len(set(shown))  # the table's, not said again on stderr
    piped = run("analyze", panda, "--signal", "F?", "--summary")  # JSON; stderr says them
    said = [line for line in piped.stderr.decode().splitlines() if line.startswith("Warning: ")]
    assert [s.removeprefix("Warning: ") for s in said] == [
        s.removeprefix("Warning: ") for s in shown
    ]
