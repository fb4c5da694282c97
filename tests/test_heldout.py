"""A tuning made on one recording holds on the next: the Panda logs, and logs of our own.

``tests/data/panda-comanip`` holds three recordings of a person guiding a
Franka Panda; ``Fz`` oscillates at 8-20 Hz during faster motion. The segments
below were labelled as a user would: from a plot of the 8-20 Hz band's RMS in
0.1 s bins, calm where it stays under 0.1 N, vibrating where it passes 0.35 N
(each at least 0.25 s). The tuning is made on recording 2 and judged on 3 and 5
by reading the timeline ``analyze`` writes, not by the tuner's own check:

* on a calm stretch, once ``T_w`` + the recovery have passed since the stretch
  began (a stretch may begin while the index is still coming down from a burst
  just before it), eta = 1 on every sample;
* on a vibrating stretch, eta < 1 for most of it.

The same holds on synthetic recordings "of the same kind" (another seed, other
burst times, noise a little louder, vibration a little weaker), which the tuner
never saw.
"""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import run

from vibtool.observer.config import load_config

#: (calm, vibrating) segments per recording, seconds from its start.
LABELS = {
    "symbol17_rec2.csv": (
        ["0:0.6", "3.8:4.2", "8.1:8.6"],
        ["1:1.5", "3.3:3.7", "4.75:5", "7.1:7.4"],
    ),
    "symbol17_rec3.csv": (["0:0.6", "5.3:6.7", "7:7.6", "8.6:9.6"], ["3.9:4.6"]),
    "symbol17_rec5.parquet": (
        ["0:1.4", "5:7.5", "10.5:11", "11.8:12.9"],
        ["9.45:9.85", "14.2:14.7"],
    ),
}
#: Calm stretches that begin a few tenths of a second after a burst.
AFTER_A_BURST = {"symbol17_rec3.csv": "5.3:6.7", "symbol17_rec5.parquet": "10.5:11"}


def panda(name: str):
    return realdata(f"panda-comanip/{name}")


def _segment_flags(kind: str, texts: list[str]) -> list[str]:
    return [flag for text in texts for flag in (f"--{kind}", text)]


def _tune(log, calm, vibrating, out, signal="Fz"):
    done = run(
        "tune", "--from", log, "--signal", signal,
        *_segment_flags("calm", calm), *_segment_flags("vibrating", vibrating),
        "-o", out,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout.decode() + done.stderr.decode()
    return load_config(out)


def _timeline(log, config_path, signal="Fz", calm=(), vibrating=()) -> pd.DataFrame:
    """The timeline of ``analyze --config``, judged on the segments by analyze itself too."""
    done = run(
        "analyze", log, "--signal", signal, "--config", config_path, "--format", "csv",
        *_segment_flags("calm", list(calm)), *_segment_flags("vibrating", list(vibrating)),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr.decode()
    if calm or vibrating:
        assert "one pass over the whole log" in done.stderr.decode()
    return pd.read_csv(io.BytesIO(done.stdout))


def _span(text: str) -> tuple[float, float]:
    a, b = text.split(":")
    return float(a), float(b)


def assert_holds(timeline: pd.DataFrame, calm, vibrating, config) -> dict[str, float]:
    """The two rules of the module docstring; returns the share of eta < 1 per stretch."""
    since = timeline["time"] - timeline["time"].iloc[0]
    grace = config.wide_window + (config.saturation - config.v_min) / config.fall_limit
    shares = {}
    for text in calm:
        a, b = _span(text)
        settled = timeline["eta"][(since >= a + grace) & (since <= b)]
        assert (settled == 1.0).all(), (text, settled.min())
        shares[f"calm {text}"] = float((timeline["eta"][(since >= a) & (since <= b)] < 1).mean())
    for text in vibrating:
        a, b = _span(text)
        share = float((timeline["eta"][(since >= a) & (since <= b)] < 1).mean())
        assert share >= 0.5, (text, share)
        shares[f"vibrating {text}"] = share
    return shares


@pytest.fixture(scope="module")
def panda_tuning(tmp_path_factory):
    out = tmp_path_factory.mktemp("panda") / "tuned.toml"
    calm, vibrating = LABELS["symbol17_rec2.csv"]
    return out, _tune(panda("symbol17_rec2.csv"), calm, vibrating, out)


@pytest.mark.parametrize("name", ["symbol17_rec3.csv", "symbol17_rec5.parquet"])
def test_a_tuning_from_one_panda_recording_holds_on_another(panda_tuning, name):
    path, config = panda_tuning
    calm, vibrating = LABELS[name]
    timeline = _timeline(panda(name), path, calm=calm, vibrating=vibrating)
    shares = assert_holds(timeline, calm, vibrating, config)
    assert AFTER_A_BURST[name] in " ".join(shares)


def test_analyze_says_when_a_tuning_fails_on_labelled_segments(panda_tuning):
    path, _ = panda_tuning
    # the labels swapped: the vibration is called calm, a calm stretch vibrating
    done = run(
        "analyze", panda("symbol17_rec3.csv"), "--signal", "Fz", "--config", path,
        "--calm", "3.9:4.6", "--vibrating", "5.3:6.7", "-o", "-",
    )  # fmt: skip
    assert done.returncode == 1
    err = done.stderr.decode()
    assert "the tuning fails on the segments: eta < 1 on calm 3.9:4.6" in err
    assert "under 50% of vibrating 5.3:6.7 (" in err
    assert done.stdout.count(b"\n") > 9000  # the timeline is still written


def test_the_tuned_index_comes_back_within_the_recovery(panda_tuning):
    path, config = panda_tuning
    assert config.saturation is not None and config.fall_limit is not None
    assert (config.saturation - config.v_min) / config.fall_limit == pytest.approx(0.25, rel=1e-3)
    timeline = _timeline(panda("symbol17_rec5.parquet"), path)
    raw, eta, t = timeline["index_raw"], timeline["eta"], timeline["time"]
    # every time eta returns to 1, the raw index has been at or under V_min for at most 0.25 s
    returns = np.flatnonzero((eta.to_numpy()[1:] == 1) & (eta.to_numpy()[:-1] < 1)) + 1
    assert returns.size >= 2
    for i in returns:
        k = i
        while k > 0 and raw.iloc[k - 1] <= config.v_min:
            k -= 1
        assert t.iloc[i] - t.iloc[k] <= 0.25 + 0.002


# --------------------------------------------------------------------------- our own recordings

RATE = 1000.0


def recording(seed: int, *, bursts, duration=12.0, noise=0.05, tone=0.1, vib=0.6, held=0.3):
    """A guided-robot force log: slow human force, a 70 Hz tone, held samples, 8-20 Hz bursts."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * RATE)) / RATE
    human = 2.0 * np.sin(2 * np.pi * 0.3 * t + rng.uniform(0, 6)) + 0.5 * np.sin(
        2 * np.pi * 1.3 * t
    )
    y = human + tone * np.sin(2 * np.pi * 71.8 * t) + noise * rng.standard_normal(t.size)
    for start, end in bursts:
        inside = (t >= start) & (t < end)
        f = rng.uniform(12, 16)
        envelope = np.sin(np.pi * (t[inside] - start) / (end - start)) ** 0.3
        y[inside] += vib * envelope * np.sin(2 * np.pi * f * t[inside] + rng.uniform(0, 6))
    hold = rng.random(t.size) < held  # the sensor updates slower than the log: values repeat
    hold[0] = False
    for i in np.flatnonzero(hold):
        y[i] = y[i - 1]
    return pd.DataFrame({"time": t, "Fz": y})


def _labels(bursts, duration):
    """Vibrating: the middle of each burst; calm: from 0.6 s after one to 0.3 s before the next."""
    vibrating = [f"{a + 0.1:g}:{b - 0.1:g}" for a, b in bursts]
    edges = [0.0, *[x for a, b in bursts for x in (a, b)], duration]
    calm = []
    for start, end in zip(edges[::2], edges[1::2]):
        a, b = (start + 0.6 if start else 0.0), end - 0.3
        if b - a >= 0.3:
            calm.append(f"{a:g}:{b:g}")
    return calm, vibrating


TRAIN_BURSTS = [(1.0, 2.0), (4.0, 4.8), (7.0, 8.0), (10.0, 10.6)]


@pytest.mark.parametrize(
    ("seed", "bursts", "louder", "weaker"),
    [
        (11, [(2.0, 2.6), (5.5, 6.5), (9.0, 9.5)], 1.0, 1.0),
        (12, [(1.5, 2.5), (6.0, 6.6)], 1.2, 1.0),
        (13, [(3.0, 3.7), (8.0, 9.0)], 1.0, 0.8),
    ],
)
def test_a_tuning_holds_on_recordings_of_the_same_kind_it_never_saw(
    tmp_path, seed, bursts, louder, weaker
):
    train = tmp_path / "train.csv"
    recording(1, bursts=TRAIN_BURSTS).to_csv(train, index=False)
    calm, vibrating = _labels(TRAIN_BURSTS, 12.0)
    config = _tune(train, calm, vibrating, tmp_path / "tuned.toml")
    other = tmp_path / "other.csv"
    recording(seed, bursts=bursts, noise=0.05 * louder, tone=0.1 * louder, vib=0.6 * weaker).to_csv(
        other, index=False
    )
    calm, vibrating = _labels(bursts, 12.0)
    timeline = _timeline(other, tmp_path / "tuned.toml", calm=calm, vibrating=vibrating)
    assert_holds(timeline, calm, vibrating, config)
