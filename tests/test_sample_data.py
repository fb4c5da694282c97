"""The committed sample logs: reproducible, consistent, small, and showing what they claim."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import vibtool

ROOT = Path(__file__).resolve().parent.parent
SAMPLE_DIR = ROOT / "sample_data"
SCRIPT = ROOT / "scripts" / "make_sample_data.py"
LOGS = ("smooth_interaction", "stiff_interaction")
COLUMNS = ["time", "force", "velocity", "desired_velocity"]


def _read_csv(path: Path) -> pd.DataFrame:
    return pd.read_csv(path)


def _observe(name: str) -> vibtool.ObserverResult:
    df = _read_csv(SAMPLE_DIR / f"{name}.csv")
    return vibtool.observe(df.time.to_numpy(), df.velocity.to_numpy(), vibtool.preset("slider"))


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory) -> Path:
    """Run the script as a user would, into a fresh folder."""
    out = tmp_path_factory.mktemp("sample_data")
    subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out)], check=True, capture_output=True, cwd=out
    )
    return out


@pytest.mark.parametrize("name", LOGS)
def test_regenerating_gives_the_committed_numbers(regenerated, name):
    committed = _read_csv(SAMPLE_DIR / f"{name}.csv")
    fresh = _read_csv(regenerated / f"{name}.csv")
    assert list(fresh.columns) == COLUMNS
    assert fresh.shape == committed.shape
    np.testing.assert_allclose(fresh.to_numpy(), committed.to_numpy(), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", LOGS)
def test_csv_and_parquet_hold_the_same_data(name):
    csv = _read_csv(SAMPLE_DIR / f"{name}.csv")
    parquet = pd.read_parquet(SAMPLE_DIR / f"{name}.parquet")
    assert list(csv.columns) == list(parquet.columns) == COLUMNS
    pd.testing.assert_frame_equal(csv, parquet, check_exact=True)


@pytest.mark.parametrize("name", LOGS)
def test_logs_are_500_hz_from_zero_for_8_to_10_s(name):
    t = _read_csv(SAMPLE_DIR / f"{name}.csv").time.to_numpy()
    assert t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 0.002, atol=1e-9)
    assert 8.0 <= t[-1] <= 10.0


def test_sample_data_is_under_one_mib():
    files = [SAMPLE_DIR / f"{name}.{ext}" for name in LOGS for ext in ("csv", "parquet")]
    assert all(f.is_file() for f in files)
    assert sum(f.stat().st_size for f in SAMPLE_DIR.iterdir() if f.is_file()) < 2**20


def test_smooth_log_never_reaches_v_min():
    r = _observe("smooth_interaction")
    assert r.index.max() < r.config.v_min
    assert np.all(r.eta == 1.0)


def test_stiff_log_vibrates_and_lowers_eta_for_a_visible_span():
    r = _observe("stiff_interaction")
    assert r.index_raw.max() > 2.0 * r.config.v_max
    assert r.index.max() > r.config.v_min
    below = r.eta < 1.0
    assert below.sum() * r.windows.sample_period > 1.0  # more than a second
    assert r.eta.min() < 0.5
    assert np.all(r.eta[r.time < 2.0] == 1.0)  # smooth at first
