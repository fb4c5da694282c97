"""``vibtool tune --from`` reports that agree with themselves, through the installed command.

Each figure is stated once, a maximum is never below its percentile, the chosen
remedy is the one whose separation the report gives as the best, and times carry
the digits the log's clock keeps (0, not 4.44e-16).
"""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import run_process

RATE = 500.0
#: A ratio figure of the reports: ``2.34x``, ``1.9e+03x``.
RATIO = r"(\d[\d.]*(?:e[+-]\d+)?)x"


def log_file(tmp_path, noise: float, hum: float) -> str:
    """20 s of motion and noise, then 10 s of a 20 Hz vibration (and a 30 Hz hum throughout)."""
    rng = np.random.default_rng(7)
    t = np.arange(int(30 * RATE)) / RATE
    y = 0.05 * np.sin(2 * np.pi * 0.4 * t) + hum * np.sin(2 * np.pi * 30.0 * t)
    y += np.where(t >= 20, 0.01 * np.sin(2 * np.pi * 20.0 * (t - 20)), 0.0)
    y += noise * rng.standard_normal(t.size)
    path = tmp_path / "log.csv"
    pd.DataFrame({"time": t, "y": y}).to_csv(path, index=False)
    return str(path)


def check_report(text: str) -> None:
    """The invariants every report of a tuning keeps."""
    lines = text.splitlines()
    calm = next(line for line in lines if line.startswith("calm raw index:"))
    pct, top = re.search(r"percentile (\S+), max ([^\s;(]+)", calm).groups()
    assert float(pct) <= float(top), calm
    sep = next(line for line in lines if line.startswith("separation,"))
    parts = [
        re.fullmatch(r"\s*(.+?) " + RATIO + r"( at best)?( \(chosen\))?", part)
        for part in sep.split("): ", 1)[1].split("; ")
    ]
    assert all(parts), sep
    tried = {p[1]: float(p[2]) for p in parts}
    chosen = [p for p in parts if p[4]]
    assert len(chosen) == 1, sep
    if chosen[0][1] != "Table 1's narrow window":
        # nothing tried separates better than what was chosen
        assert float(chosen[0][2]) == max(tried.values()), sep
    # every separation figure is stated once, on its line
    for figure in re.findall(RATIO, sep.split("):", 1)[1]):
        assert text.count(f" {figure}x") == 1, figure
    changed = lines[lines.index("changed from Table 1:") + 1 :]
    assert changed and not any("better" in line for line in changed)
    # no float noise: no time below the nanosecond the clock keeps, but 0
    for t in re.findall(r"(\d[\d.]*(?:e[+-]\d+)?) s\b", text):
        assert float(t) == 0 or float(t) >= 1e-9, t


@pytest.mark.parametrize(("noise", "hum"), [(1e-4, 0.0), (1e-3, 0.0), (3e-4, 0.006), (2e-3, 0.003)])
def test_reports_agree_with_themselves(tmp_path, noise, hum):
    log = log_file(tmp_path, noise, hum)
    out = tmp_path / "t.toml"
    proc = run_process(
        "tune", "--from", log, "--signal", "y", "--calm", "0:20", "--vibrating", "20:30", "-o", out
    )
    assert proc.returncode == 0, proc.stdout.decode() + proc.stderr.decode()
    check_report(proc.stdout.decode())
    report = tomllib.loads(out.read_text())["report"]
    assert report["calm_index_max"] >= report["calm_index_p99_5"]
    assert report["calm_index_counted"] >= report["calm_index_p99_5"]


def test_a_deadband_that_silences_calm_says_what_it_counts(tmp_path):
    """Calm noise all inside the deadband: its index is 0, and the report says what it counts instead."""
    log = log_file(tmp_path, 1e-3, 0.0)
    proc = run_process(
        "tune", "--from", log, "--signal", "y", "--calm", "0:20", "--vibrating", "20:30"
    )
    assert proc.returncode == 0, proc.stderr.decode()
    text = proc.stderr.decode()
    calm = next(line for line in text.splitlines() if line.startswith("calm raw index:"))
    # what was measured, then what the thresholds keep clear of, each said once
    assert re.match(r"calm raw index: 99.5th percentile 0, max 0 \(counted as [\d.]+: ", calm)


def test_panda_rec2_report_agrees_with_itself(tmp_path):
    path = realdata("panda-comanip/symbol17_rec2.csv")
    args = (
        "--calm",
        "0:0.6",
        "--calm",
        "3.8:4.3",
        "--vibrating",
        "1:1.4",
        "--vibrating",
        "3.3:3.7",
    )
    proc = run_process("tune", "--from", path, "--signal", "Fz", *args, "-o", tmp_path / "t.toml")
    assert proc.returncode == 0, proc.stdout.decode() + proc.stderr.decode()
    text = proc.stdout.decode()
    check_report(text)
    assert "from 0 s after its start" in text
