"""``tune --from LOG`` without segments: it finds the episodes and sets the steady lines aside.

Generated logs carry slow motion, white noise, a steady tone stronger than the
vibration, and bursts of vibration at known times; the survey must name the bursts'
band, set the tone aside, and suggest calm segments outside every burst and
vibrating ones inside them, as options that ``tune`` then takes as they stand.
"""

from __future__ import annotations

import re
import shlex

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import run_process
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vibtool.series.segments import Segment
from vibtool.tuning.fromlog import survey_signal

#: Bursts (s) of every generated log, 16 s long.
BURSTS = ((3.0, 5.0), (9.0, 10.5), (13.0, 14.0))
DURATION = 16.0


def generated(rate, f_line, f_burst, burst_amplitude, noise, seed=0):
    """Time, and slow motion + noise + a steady line (amplitude 1) + bursts at :data:`BURSTS`."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(DURATION * rate)) / rate
    y = 5.0 * np.sin(2 * np.pi * 0.3 * t) + np.sin(2 * np.pi * f_line * t + 0.7)
    y += noise * rng.standard_normal(t.size)
    for a, b in BURSTS:
        inside = (t >= a) & (t < b)
        y[inside] += burst_amplitude * np.sin(2 * np.pi * f_burst * (t[inside] - a))
    return t, y


def overlaps(seg: Segment, a: float, b: float) -> bool:
    return seg.start < b and a < seg.end


def check_suggestion(s, f_line, f_burst, margin):
    """The survey names the bursts' band and the line, and segments on the right side of each burst."""
    assert s.band is not None and s.band[0] - margin <= f_burst <= s.band[1] + margin
    assert not s.band[0] <= f_line <= s.band[1]
    assert any(abs(f - f_line) <= margin for f, _ in s.lines)
    assert s.calm and s.vibrating
    for seg in s.calm:
        assert not any(overlaps(seg, a, b) for a, b in BURSTS), seg
    # a vibrating segment may reach half a frame out, where its frames are mostly burst
    edge = s.frame_s / 2
    for seg in s.vibrating:
        assert any(a - edge <= seg.start and seg.end <= b + edge for a, b in BURSTS), seg


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    rate=st.sampled_from([200.0, 500.0, 1000.0, 2000.0, 5000.0]),
    line_at=st.floats(0.0, 1.0),
    burst_at=st.floats(0.0, 1.0),
    burst_amplitude=st.floats(0.1, 1.0),
    snr_db=st.floats(15.0, 40.0),
    seed=st.integers(0, 2**16),
)
def test_bursts_are_found_and_a_stronger_steady_line_is_set_aside(
    rate, line_at, burst_at, burst_amplitude, snr_db, seed
):
    # six of the survey's 4 Hz bins apart: nearer, the line's leakage in a quarter-second
    # Hann frame (-36 dB four bins off) can hide the weakest bursts
    top = min(rate / 2, 200.0)
    f_line = 12.0 + line_at * 0.2 * top
    f_burst = f_line + 24.0 + burst_at * (0.85 * top - f_line - 24.0)
    # the burst's power over the noise's in the three 4 Hz bins the survey averages
    noise = burst_amplitude * np.sqrt(rate / (48.0 * 10 ** (snr_db / 10)))
    t, y = generated(rate, f_line, f_burst, burst_amplitude, noise, seed)
    s = survey_signal(t, y)
    check_suggestion(s, f_line, f_burst, margin=4.0)


@pytest.mark.parametrize("rate", [200.0, 1000.0, 5000.0])
def test_a_log_of_steady_lines_has_no_episodes(rate):
    t, y = generated(rate, 20.0, 60.0, 0.0, 0.05)
    y += 0.5 * np.sin(2 * np.pi * 60.0 * t)
    s = survey_signal(t, y)
    assert s.episodes is None and s.band is None and not s.calm and not s.vibrating
    assert {round(f / 4) for f, _ in s.lines} >= {5, 15}
    text = s.to_text()
    assert "episodes: none" in text and "--calm T0:T1 --vibrating T2:T3" in text
    aside = next(line for line in text.splitlines() if line.startswith("set aside"))
    assert all(f"{f:.3g} Hz" in aside for f, _ in s.lines)


def test_segments_are_in_the_logs_times_and_rounded():
    t, y = generated(1000.0, 30.0, 80.0, 0.5, 0.05)
    s = survey_signal(t + 100.0, y)
    for seg in (*s.calm, *s.vibrating):
        assert 100.0 <= seg.start < seg.end <= 100.0 + DURATION
        # to the 0.1 s a 0.125 s hop resolves: no float noise in the label
        assert re.fullmatch(r"\d+(\.\d)?:\d+(\.\d)?", seg.label), seg.label
    moved = [(seg.start - 100.0, seg.end - 100.0) for seg in s.vibrating]
    assert all(any(a <= start and end <= b for a, b in BURSTS) for start, end in moved)


def suggested_command(stdout: str) -> list[str]:
    """The ``vibtool tune ...`` line a survey ends with, as arguments."""
    line = stdout.strip().splitlines()[-1]
    assert line.lstrip().startswith("vibtool tune --from "), stdout
    return shlex.split(line)[1:]


def test_the_suggested_command_tunes_as_it_stands(tmp_path):
    """End to end: survey a generated log, paste its command, get a tuning for the bursts."""
    t, y = generated(500.0, 25.0, 60.0, 0.5, 0.03)
    log = tmp_path / "log.csv"
    pd.DataFrame({"time": t, "y": y}).to_csv(log, index=False)
    proc = run_process("tune", "--from", log, "--signal", "y")
    assert proc.returncode == 0, proc.stderr.decode()
    text = proc.stdout.decode()
    assert re.search(r"set aside, steady throughout.* 2[45](\.\d)? Hz", text), text
    args = suggested_command(text)
    assert "--calm" in args and "--vibrating" in args
    out = tmp_path / "tuning.toml"
    proc = run_process(*args, "-o", out)
    assert proc.returncode == 0, proc.stdout.decode() + proc.stderr.decode()
    band = re.search(r"vibration band: ([\d.]+) to ([\d.]+) Hz", proc.stdout.decode())
    assert band is not None and float(band[1]) <= 60.0 <= float(band[2])
    assert out.exists()


#: Where the shared Panda recordings vibrate (SOURCES.md, and a spectrogram of Fz):
#: the 8-20 Hz oscillation of fast motion; rec2's 3.3-3.7 s is one such stretch.
PANDA = ("symbol17_rec2.csv", "symbol17_rec3.csv", "symbol17_rec5.parquet")


def in_the_oscillation(low: float, high: float) -> bool:
    """Most of the band ``low..high`` (Hz) lies in the 8-20 Hz oscillation."""
    return min(high, 20.0) - max(low, 8.0) >= 0.5 * (high - low)


@pytest.mark.parametrize("name", PANDA)
def test_panda_recordings_give_the_oscillation_not_the_line(name):
    path = realdata(f"panda-comanip/{name}")
    proc = run_process("tune", "--from", path, "--signal", "Fz")
    assert proc.returncode == 0, proc.stderr.decode()
    text = proc.stdout.decode()
    band = re.search(r"suggested band: --fl ([\d.]+) --fh ([\d.]+)", text)
    assert band is not None, text
    low, high = float(band[1]), float(band[2])
    assert not low <= 71.8 <= high
    assert in_the_oscillation(low, high), text
    assert re.search(r"set aside, steady throughout .*71\.8 Hz", text), text
    args = suggested_command(text)
    calm = [
        Segment(*map(float, args[i + 1].split(":")), "calm")
        for i, a in enumerate(args)
        if a == "--calm"
    ]
    assert calm and args.count("--vibrating") >= 1
    if name == "symbol17_rec2.csv":
        assert not any(overlaps(seg, 3.3, 3.7) for seg in calm), calm


def test_panda_rec2_suggestion_tunes(tmp_path):
    path = realdata("panda-comanip/symbol17_rec2.csv")
    text = run_process("tune", "--from", path, "--signal", "Fz").stdout.decode()
    proc = run_process(*suggested_command(text), "-o", tmp_path / "t.toml")
    assert proc.returncode == 0, proc.stdout.decode() + proc.stderr.decode()
    band = re.search(r"vibration band: ([\d.]+) to ([\d.]+) Hz", proc.stdout.decode())
    assert band is not None and in_the_oscillation(float(band[1]), float(band[2]))
