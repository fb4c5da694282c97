"""The C and C++ examples (``examples/c``) build from the kernel's source and give vibtool's numbers.

``observe_csv`` against ``vibtool analyze`` on generated logs, every number equal
(read back from ``%.17g`` and from ``repr``); ``admittance_loop`` (g++) against
:class:`vibtool.StreamingObserver` over the force it logged, and the gain it
applied being ``K* eta`` (eq. 14); both built with ``-fsanitize=address,undefined``
(no recovery, leaks checked) over long and hostile signals, which must run clean
and still give vibtool's numbers.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import REPO

from vibtool import ObserverConfig, StreamingObserver, observe
from vibtool.observer.config import config_to_toml

EXAMPLES = REPO / "examples" / "c"
TOOLS = ("make", "cc", "g++")

pytestmark = pytest.mark.skipif(
    any(shutil.which(t) is None for t in TOOLS), reason="needs make, cc and g++"
)

PAPER = {  # the slider's tuning (Table 1 of the paper), in the tuning file's names
    "wide_window": 0.25,
    "narrow_window": 0.03,
    "scale": 20.0,
    "rise_limit": 12.5,
    "fall_limit": 0.5,
    "v_min": 17.0,
    "v_max": 34.0,
    "eta_min": 0.02,
}
TS = 0.002
STRICT = [  # the examples and the kernel compile without a warning
    "CFLAGS=-std=c99 -Wall -Wextra -pedantic -Werror",
    "CXXFLAGS=-std=c++17 -Wall -Wextra -pedantic -Werror",
]


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("examples")
    for target in ("all", "admittance_loop", "sanitized"):
        done = subprocess.run(
            ["make", "-C", str(EXAMPLES), f"BUILD={out}", target, *STRICT],
            capture_output=True,
            text=True,
            check=False,
        )
        assert done.returncode == 0, done.stderr
    return out


def signal(kind: str, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) * TS
    if kind == "burst":  # a 20 Hz burst in the middle of a slow motion
        mid = (t > t[-1] / 3) & (t < 2 * t[-1] / 3)
        return 0.05 * np.sin(2 * np.pi * 0.2 * t) + 0.02 * np.sin(2 * np.pi * 20 * t) * mid
    if kind == "noise":
        return rng.standard_normal(n)
    if kind == "plateaus":  # runs of equal values: flat tops, ties, constant windows
        return np.resize(np.repeat(rng.integers(-2, 3, n // 7 + 1), 7), n).astype(float)
    if kind == "alternating":  # every sample an extremum with h = 1; ties at h > 1
        return np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    if kind == "huge":  # pair terms of 1e303: the sums overflow to inf and come back
        return np.where(np.arange(n) % 40 < 20, 1e300, -1e300) * (np.arange(n) < n // 2)
    if kind == "tiny":  # subnormal values and differences
        return rng.integers(0, 4, n) * 5e-324 + np.where(np.arange(n) % 30 < 15, 1e-300, 0.0)
    raise ValueError(kind)


def args_for(config: dict[str, float | str]) -> list[str]:
    given = [f"{k}={v}" if isinstance(v, str) else f"{k}={v!r}" for k, v in config.items()]
    return [*given, f"sample_period={TS!r}"]


def run_observe_csv(exe: Path, t: np.ndarray, y: np.ndarray, config: dict[str, float | str]):
    text = "time,value\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), y.tolist()))
    done = subprocess.run(
        [str(exe), *args_for(config)], input=text, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0 and done.stderr == "", done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "time,value,index_raw,index,eta"
    return np.array([[float(x) for x in line.split(",")] for line in lines[1:]]).reshape(-1, 5)


def assert_same_numbers(got: np.ndarray, want: np.ndarray) -> None:
    assert got.shape == want.shape
    bad = np.argwhere(got.view(np.uint64) != want.view(np.uint64))
    assert bad.size == 0, f"first difference at row, column {bad[0]}: {got[tuple(bad[0])]!r}"


CONFIGS = {
    "paper": PAPER,
    "saturation and deadband": {**PAPER, "saturation": 40.0, "min_amplitude": 0.01},
    "no limits": {k: v for k, v in PAPER.items() if not k.endswith("_limit")},
    # the other readings of the limits (docs/rate-limits.md), each where it bites
    "per sample": {**PAPER, "rise_limit": 0.05, "fall_limit": 0.002, "limit_unit": "per-sample"},
    "scaled": {**PAPER, "rise_limit": 0.5, "fall_limit": 0.02, "limit_unit": "scaled"},
    "relative": {**PAPER, "saturation": 40.0, "limit_unit": "relative"},
}


@pytest.mark.parametrize("config", list(CONFIGS.values()), ids=list(CONFIGS))
@pytest.mark.parametrize("kind", ["burst", "noise", "plateaus"])
def test_observe_csv_is_vibtool_analyze(built, tmp_path, kind, config):
    t = np.arange(3000) * TS
    y = signal(kind, t.size)
    log, tuning, out = tmp_path / "log.csv", tmp_path / "tuning.toml", tmp_path / "out.csv"
    log.write_text(
        "time,value\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), y.tolist()))
    )
    tuning.write_text(config_to_toml(ObserverConfig(**config)))
    cli = [sys.executable, "-m", "vibtool", "analyze", str(log), "--signal", "value"]
    done = subprocess.run(
        [*cli, "--config", str(tuning), "-o", str(out)], capture_output=True, text=True, cwd=REPO
    )
    assert done.returncode == 0, done.stderr
    lines = out.read_text().splitlines()
    assert lines[0] == "time,value,index_raw,index,eta"
    want = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    got = run_observe_csv(built / "observe_csv", t, y, config)
    assert_same_numbers(got, want)
    assert kind == "plateaus" or got[:, 4].min() < 1.0  # the observer saw something


HOSTILE = ["plateaus", "alternating", "huge", "tiny", "noise"]


@pytest.mark.parametrize("saturation", [None, 30.0], ids=["saturation off", "saturation on"])
@pytest.mark.parametrize("kind", HOSTILE)
def test_sanitized_example_runs_clean_on_hostile_signals(built, kind, saturation):
    """Long signals (100 000 samples, 400 wide windows) under ASan and UBSan: no report,
    no leak, and still vibtool's numbers bit for bit."""
    config = {**PAPER, "narrow_window": 0.006, "wide_window": 0.5}  # h = 2: ties everywhere
    if saturation is not None:
        config["saturation"] = saturation
    t = np.arange(100_000) * TS
    y = signal(kind, t.size, seed=len(kind))
    got = run_observe_csv(built / "observe_csv_sanitized", t, y, config)
    res = observe(t, y, ObserverConfig(**config), sample_period=TS)
    want = np.column_stack([t, y, res.index_raw, res.index, res.eta])
    assert_same_numbers(got, want)


@pytest.mark.parametrize(
    "text",
    [
        "time,value\n0,1\n0,2\n",  # a repeated time
        "time,value\n0,1\n0.002,nan\n",
        "time,value\n0,1\ninf,2\n",
        "time,value\n0,1\n0.002\n",  # one field
        "time,value\n0,1\n0.002,1,3\n",
        "time,value\n0,1x\n",
        "time,value\n" + "9" * 5000 + ",1\n",
        "",
    ],
)
def test_sanitized_example_refuses_bad_rows_cleanly(built, text):
    exe = built / "observe_csv_sanitized"
    done = subprocess.run(
        [str(exe), *args_for(PAPER)], input=text, capture_output=True, text=True, check=False
    )
    assert done.returncode == 2
    assert done.stderr.startswith("Error: ") and done.stderr.count("\n") == 1, done.stderr


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["wide_window=0.25"],
        ["colour=blue"],
        [*args_for(PAPER), "v_min=40"],
        [*args_for(PAPER), "limit_unit=per-minute"],
    ],
)
def test_example_refuses_bad_arguments(built, args):
    done = subprocess.run(
        [str(built / "observe_csv_sanitized"), *args], input="", capture_output=True, text=True
    )
    assert done.returncode == 2 and done.stderr.startswith("Error: "), done.stderr


def read_loop(exe: Path, *args: str) -> dict[str, np.ndarray]:
    done = subprocess.run([str(exe), *args], capture_output=True, text=True, check=False)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    lines = done.stdout.splitlines()
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return dict(zip(lines[0].split(","), rows.T, strict=True))


@pytest.mark.parametrize("name", ["admittance_loop", "admittance_loop_sanitized"])
def test_cpp_admittance_loop_scales_its_gain_by_eta(built, name):
    loop = read_loop(built / name)
    calm = read_loop(built / name, "no-observer", "seconds=6")
    assert np.array_equal(loop["gain"], 4000.0 * loop["eta"])  # eq. 14, K = K* eta
    assert np.all(calm["gain"] == 4000.0)
    # the contact chatters at the fixed gain and is calm with eta
    last = slice(-1000, None)
    assert np.ptp(calm["force"][last]) > 1000.0 and np.ptp(loop["force"][last]) < 1.0
    # eta is what vibtool computes over the force the loop read
    config = ObserverConfig(
        wide_window=0.25, narrow_window=0.03, scale=0.02, rise_limit=40.0, fall_limit=2.0,
        v_min=10.0, v_max=30.0, eta_min=0.1,
    )  # fmt: skip
    ref = StreamingObserver(config, 0.001).process(loop["time"], loop["force"])
    assert_same_numbers(
        np.column_stack([loop["index"], loop["eta"]]), np.column_stack([ref.index, ref.eta])
    )
