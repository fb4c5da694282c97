"""The frequency-domain observer: its magnitude, offline == streaming, and the command."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run
from hypothesis import example, given
from hypothesis import strategies as st

import vibtool.baselines.spectral as spectral_module
from vibtool.baselines.spectral import (
    SPECTRAL_COLUMNS,
    SpectralConfig,
    spectral_observer,
)
from vibtool.errors import ConfigError

RATE = 500.0


def reference_raw(y: np.ndarray, n: int, cutoff: float, window: str, ts: float) -> np.ndarray:
    """Independent reference: the full complex FFT of each window, amplitudes by definition."""
    m = np.arange(n)
    w = np.ones(n) if window == "rectangular" else 0.5 - 0.5 * np.cos(2 * np.pi * m / n)
    freqs = np.fft.fftfreq(n, ts)
    out = np.zeros(y.size)
    for end in range(n - 1, y.size):
        x = np.fft.fft(y[end - n + 1 : end + 1] * w)
        amp = np.abs(x) / w.sum()
        # single-sided: positive-frequency bins doubled, 0 and N/2 (no mirror) as they are
        k = np.arange(n // 2 + 1)
        single = np.where((k == 0) | (2 * k == n), amp[k], 2 * amp[k])
        keep = np.abs(freqs[k]) >= cutoff * (1 - 1e-9)  # a bin centre up to rounding counts
        out[end] = single[keep].max()
    return out


@pytest.mark.parametrize("window", ["hann", "rectangular"])
@pytest.mark.parametrize("smoothing", [1.0, 0.1])
def test_index_of_a_bin_centred_sine_above_the_cutoff_is_its_amplitude(window, smoothing):
    n = 256
    t = np.arange(2000) / RATE
    f = 11 * RATE / n  # bin 11, 21.48 Hz
    y = 0.037 * np.sin(2 * np.pi * f * t + 0.3)
    cfg = SpectralConfig(window_samples=n, cutoff=4.0, smoothing=smoothing, window=window)
    r = spectral_observer(t, y, cfg)
    assert np.allclose(r.index[n - 1 :], 0.037, rtol=1e-12, atol=0)
    assert np.allclose(r.index_raw[n - 1 :], 0.037, rtol=1e-12, atol=0)
    assert np.all(r.frequency[n - 1 :] == f)
    assert np.all(r.index[: n - 1] == 0) and np.all(np.isnan(r.frequency[: n - 1]))


@given(
    st.sampled_from([16, 64, 100, 256]),
    st.floats(0.5, 240.0),
    st.floats(1e-3, 10.0),
    st.floats(0.0, 60.0),
    st.sampled_from(["hann", "rectangular"]),
)
@example(16, 1.0, 1.0, 5e-324, "rectangular")  # once took 0 Hz in: the cut-off underflowed
def test_index_of_a_pure_sine_equals_its_fft_magnitude(n, freq, amplitude, cutoff, window):
    t = np.arange(n + 40) / RATE
    y = amplitude * np.sin(2 * np.pi * freq * t)
    cfg = SpectralConfig(window_samples=n, cutoff=cutoff, smoothing=1.0, window=window)
    r = spectral_observer(t, y, cfg)
    ref = reference_raw(y, n, cutoff, window, 1 / RATE)
    assert np.allclose(r.index_raw, ref, rtol=1e-9, atol=1e-12 * amplitude)
    assert np.array_equal(r.index, r.index_raw)  # no smoothing


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


def test_blocks_of_the_strided_view_join_without_seams(monkeypatch):
    rng = np.random.default_rng(3)
    y = rng.standard_normal(3000)
    t = np.arange(y.size) / RATE
    whole = spectral_observer(t, y, SpectralConfig(window_samples=64))
    monkeypatch.setattr(spectral_module, "BLOCK_ROWS", 7)
    blocks = spectral_observer(t, y, SpectralConfig(window_samples=64))
    assert np.array_equal(whole.index, blocks.index)
    assert np.array_equal(whole.frequency, blocks.frequency, equal_nan=True)


def test_smoothing_is_the_exponential_recurrence():
    rng = np.random.default_rng(4)
    y = rng.standard_normal(400)
    t = np.arange(y.size) / RATE
    raw = spectral_observer(t, y, SpectralConfig(window_samples=32, smoothing=1.0)).index_raw
    r = spectral_observer(t, y, SpectralConfig(window_samples=32, smoothing=0.25))
    s = raw[31]
    for k in range(31, y.size):
        s = s + 0.25 * (raw[k] - s)
        assert r.index[k] == pytest.approx(s, rel=1e-12)


def test_a_sine_below_the_cutoff_is_not_watched():
    t = np.arange(2000) / RATE
    low = 0.3 * np.sin(2 * np.pi * 0.4 * t)  # the human's motion
    r = spectral_observer(t, low, SpectralConfig())
    assert r.index.max() < 0.01  # Hann leakage above 4 Hz stays below the threshold


@pytest.mark.parametrize(
    "kwargs",
    [
        {"window_samples": 3},
        {"window_samples": 10.5},
        {"smoothing": 0.0},
        {"smoothing": 1.5},
        {"cutoff": -1.0},
        {"window": "kaiser"},
    ],
)
def test_bad_settings_are_config_errors(kwargs):
    with pytest.raises(ConfigError):
        SpectralConfig(**kwargs)


def test_cutoff_above_nyquist_is_refused():
    with pytest.raises(ConfigError, match="highest FFT bin"):
        spectral_observer(np.arange(300) / RATE, np.zeros(300), SpectralConfig(cutoff=300.0))


# --------------------------------------------------------------------------- command


def test_analyze_spectral_prints_the_library_timeline():
    proc = run(
        "analyze",
        STIFF_CSV,
        "--observer",
        "spectral",
        "--signal",
        "velocity",
        "--fft-window",
        "128",
        "--cutoff",
        "5",
        "--smoothing",
        "0.2",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    out = pd.read_csv(io.BytesIO(proc.stdout))
    assert tuple(out.columns) == SPECTRAL_COLUMNS
    df = pd.read_csv(STIFF_CSV)
    ref = spectral_observer(
        df["time"], df["velocity"], SpectralConfig(window_samples=128, cutoff=5.0, smoothing=0.2)
    )
    assert np.array_equal(out["index"].to_numpy(), ref.index)
    assert np.array_equal(out["frequency"].to_numpy(), ref.frequency, equal_nan=True)


def test_analyze_spectral_fail_above_uses_the_index():
    proc = run(
        "analyze",
        STIFF_CSV,
        "--observer",
        "spectral",
        "--signal",
        "velocity",
        "--fail-above",
        "0.02",
        "-o",
        "-",
    )
    assert proc.returncode == 1
    proc = run(
        "analyze",
        STIFF_CSV,
        "--observer",
        "spectral",
        "--signal",
        "velocity",
        "--fail-above",
        "10",
        "-o",
        "-",
    )
    assert proc.returncode == 0


@pytest.mark.parametrize(
    "extra",
    [
        ["--cutoff", "400"],
        ["--smoothing", "0"],
        ["--fft-window", "2"],
        ["--stream"],
        ["--plot", "x.png"],
    ],
)
def test_bad_spectral_options_are_one_error_line(extra, tmp_path):
    proc = run(
        "analyze", STIFF_CSV, "--observer", "spectral", "--signal", "velocity", *extra, cwd=tmp_path
    )
    assert_clean_error(proc)


def test_default_observer_is_unchanged():
    plain = run("analyze", STIFF_CSV, "--signal", "velocity")
    explicit = run("analyze", STIFF_CSV, "--signal", "velocity", "--observer", "time")
    assert plain.returncode == explicit.returncode == 0
    assert plain.stdout == explicit.stdout
    assert plain.stdout.splitlines()[0] == b"time,value,index_raw,index,eta"


# --------------------------------------------------------------------------- the timeline methods


def test_the_result_has_the_timeline_methods():
    t = np.arange(600) / RATE
    r = spectral_observer(t, 0.02 * np.sin(2 * np.pi * 30 * t), SpectralConfig(window_samples=64))
    assert r.to_text().endswith("\n")
    frame = r.to_frame()
    assert list(frame.columns) == list(r.columns()) == list(SPECTRAL_COLUMNS)
    for name, column in r.columns().items():
        assert np.array_equal(frame[name].to_numpy(), column, equal_nan=True), name
    assert r.to_text() == r.to_text("value")
