"""Labels tables and the one judgement, end to end through ``vibtool tune``, ``analyze``
and ``compare`` (docs/tuning.md, "How a tuning is judged" and "A labels table").

The logs are written here: a slow 0.4 Hz hand motion, sensor noise and 15 Hz bursts at
known times; one log's clock starts at 100 s, so its segments are in that zero.
"""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import assert_clean_error, run

from vibtool.observer.config import load_config

RATE = 1000.0
#: (file, bursts (s from its start), clock start, seed, burst amplitude)
LOGS = {
    "a.csv": ([(2, 3), (5, 6)], 0.0, 1, 0.5),
    "b.parquet": ([(1.5, 2.5), (4, 5.2)], 0.0, 2, 0.4),
    "c.csv": ([(2.5, 3.5), (6, 6.8)], 100.0, 3, 0.45),
}
#: Segments (the log's times): calm ones include one that starts 0.1 s after a burst.
LABELS = {
    "a.csv": (["0:1.5", "3.1:4.5", "6.5:8"], ["2:3", "5:6"]),
    "b.parquet": (["0:1.2", "2.6:3.8", "5.5:8"], ["1.5:2.5", "4:5.2"]),
    "c.csv": (["100:102.2", "103.6:105.8", "107:108"], ["102.5:103.5", "106:106.8"]),
}


def _write_log(path: Path, bursts, t0: float, seed: int, amp: float) -> None:
    n = int(8 * RATE)
    since = np.arange(n) / RATE
    y = 2.0 * np.sin(2 * np.pi * 0.4 * since)
    y += 0.01 * np.random.default_rng(seed).standard_normal(n)
    for a, b in bursts:
        on = (since >= a) & (since <= b)
        y[on] += amp * np.sin(2 * np.pi * 15 * since[on])
    frame = pd.DataFrame({"time": t0 + since, "Fz": y})
    if path.suffix == ".parquet":
        frame.to_parquet(path)
    else:
        frame.to_csv(path, index=False)


def _rows(names, labels=LABELS) -> pd.DataFrame:
    rows = [
        (name, float(a), float(b), kind)
        for name in names
        for kind, texts in zip(("calm", "vibrating"), labels[name], strict=True)
        for a, b in (text.split(":") for text in texts)
    ]
    return pd.DataFrame(rows, columns=["log", "start_s", "end_s", "label"])


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("labelled")
    for name, (bursts, t0, seed, amp) in LOGS.items():
        _write_log(folder / name, bursts, t0, seed, amp)
    _rows(["a.csv", "b.parquet"]).to_json(folder / "train.json", orient="records")
    _rows(["c.csv"]).to_parquet(folder / "held.parquet")
    _rows(["a.csv"]).to_csv(folder / "a.labels.csv", index=False)
    return folder


def _segment_flags(name: str) -> list[str]:
    calm, vibrating = LABELS[name]
    return [f for t in calm for f in ("--calm", t)] + [
        f for t in vibrating for f in ("--vibrating", t)
    ]


def _ok(*args):
    done = run(*args)
    assert done.returncode == 0, done.stdout.decode() + done.stderr.decode()
    return done


def _judged(text: str) -> list[str]:
    """The segment and total lines of a judgement, without their indentation."""
    return [
        line.strip()
        for line in text.splitlines()
        if re.match(r"\s+(calm|vibrating|total|all logs)\b", line)
    ]


def test_tune_analyze_and_compare_judge_a_tuning_alike(logs: Path) -> None:
    """The same tuning on the same segments: the same figures from all three commands,
    and the shares of eta < 1 those of the timeline itself."""
    a, tuned = logs / "a.csv", logs / "a.toml"
    tune = _ok("tune", "--from", a, "--signal", "Fz", *_segment_flags("a.csv"), "-o", tuned)
    analyze = _ok("analyze", a, "--signal", "Fz", "--config", tuned, *_segment_flags("a.csv"))
    labelled = _ok(
        "analyze", "--labels", logs / "a.labels.csv", "--signal", "Fz", "--config", tuned
    )
    said = _judged(tune.stdout.decode())
    assert said and said == _judged(analyze.stderr.decode()) == _judged(labelled.stdout.decode())
    # a calm segment right after a burst starts recovering: eta < 1, but no false alarm
    assert re.search(r"calm 3\.1:4\.5: eta < 1 for 0\.\d+ s, all within the grace", " ".join(said))
    assert "calm 0 s false alarm (0.0% of calm, 0 alarms)" in said[-1]
    compare = _ok(
        "compare", a, "--signal", "Fz", "--config", tuned, *_segment_flags("a.csv"),
        "--format", "json", "--check",
    )  # fmt: skip
    (case,) = json.loads(compare.stdout)["cases"]
    time = next(o for o in case["observers"] if o["observer"] == "time")
    on = re.search(r"eta < 1 for ([\d.]+)% of it\)", said[-1]).group(1)
    assert f"{100 * time['vibrating_on_fraction']:.1f}" == on
    assert time["false_alarms"] == 0 and time["false_alarm_fraction"] == 0.0 and time["detected"]
    delays = [float(d) for d in re.findall(r"from ([\d.]+) s after its start", " ".join(said))]
    assert time["segment_delays_s"] == pytest.approx(delays, abs=5e-4)
    # the reference: the timeline analyze writes, read on the segments
    timeline = pd.read_csv(
        io.BytesIO(_ok("analyze", a, "--signal", "Fz", "--config", tuned).stdout)
    )
    shares = []
    for text in LABELS["a.csv"][1]:
        lo, hi = map(float, text.split(":"))
        inside = timeline["eta"][(timeline["time"] >= lo) & (timeline["time"] <= hi)]
        shares.append(f"{(inside < 1).mean():.1%}")
    assert shares == re.findall(r"vibrating \S+: eta < 1 for ([\d.]+%)", " ".join(said))


def test_a_tuning_from_two_logs_holds_on_a_third(logs: Path) -> None:
    tuned = logs / "two.toml"
    tune = _ok("tune", "--labels", logs / "train.json", "--signal", "Fz", "-o", tuned)
    report = tune.stdout.decode()
    assert "  a.csv:\n" in report and "  b.parquet:\n" in report
    # each log's segments, in its own times, before the figures pooled from them
    assert report.startswith(
        "segments (s, each log's times):\n"
        "  a.csv: calm: 0:1.5 3.1:4.5 6.5:8   vibrating: 2:3 5:6\n"
        "  b.parquet: calm: 0:1.2 2.6:3.8 5.5:8   vibrating: 1.5:2.5 4:5.2\n"
    )
    assert re.search(r"all logs: calm 0 s false alarm .* vibrating 4 of 4 detected", report)
    assert load_config(tuned).v_min > 0
    held = logs / "held.parquet"
    analyze = _ok("analyze", "--labels", held, "--signal", "Fz", "--config", tuned)
    assert "  c.csv:\n" in analyze.stdout.decode()
    assert "vibrating 2 of 2 detected" in analyze.stdout.decode()
    compare = _ok(
        "compare", "--labels", held, "--signal", "Fz", "--config", tuned, "--check",
        "--format", "json",
    )  # fmt: skip
    (case,) = json.loads(compare.stdout)["cases"]
    assert case["calm"][0] == [100.0, 102.2]  # the log's own times


def test_one_log_is_a_one_row_labels_table(logs: Path) -> None:
    by_flags, by_table = logs / "flags.toml", logs / "table.toml"
    _ok(
        "tune", "--from", logs / "a.csv", "--signal", "Fz", *_segment_flags("a.csv"), "-o", by_flags
    )
    _ok("tune", "--labels", logs / "a.labels.csv", "--signal", "Fz", "-o", by_table)
    assert load_config(by_flags) == load_config(by_table)


def test_a_tuning_that_fails_on_labels_exits_1(logs: Path, tmp_path: Path) -> None:
    tuned = logs / "a.toml"
    if not tuned.exists():
        _ok(
            "tune",
            "--from",
            logs / "a.csv",
            "--signal",
            "Fz",
            *_segment_flags("a.csv"),
            "-o",
            tuned,
        )
    # the bursts labelled calm, a calm stretch labelled vibrating
    swapped = {"c.csv": (LABELS["c.csv"][1], ["100:102.2"])}
    table = tmp_path / "swapped.csv"
    frame = _rows(["c.csv"], swapped)
    frame["log"] = str(logs / "c.csv")  # absolute
    frame.to_csv(table, index=False)
    analyze = run("analyze", "--labels", table, "--signal", "Fz", "--config", tuned)
    assert analyze.returncode == 1
    assert (
        "false alarm" in analyze.stdout.decode() and "the tuning fails" in analyze.stderr.decode()
    )
    common = (
        "--labels",
        table,
        "--signal",
        "Fz",
        "--config",
        tuned,
        "--format",
        "json",
    )
    assert run("compare", *common).returncode == 0  # without --check, a report
    failed = run("compare", *common, "--check")
    assert failed.returncode == 1 and "check failed" in failed.stderr.decode()


@pytest.mark.parametrize(
    ("rows", "said"),
    [
        ([{"log": "c.csv", "start": 100, "end_s": 101, "label": "calm"}],
         r"no column 'start_s'; it has 'log', 'start', 'end_s', 'label'"),
        ([{"log": "c.csv", "start_s": 100, "end_s": 101, "label": "quiet"}],
         r"row 2: label 'quiet' is not one of calm, vibrating"),
        ([{"log": "nowhere.csv", "start_s": 0, "end_s": 1, "label": "calm"}],
         r"log 'nowhere.csv' not found"),
        ([{"log": "c.csv", "start_s": 107, "end_s": 109, "label": "calm"}],
         r"row 2 \(calm 107:109 of c.csv\) ends after the log, which runs from 100 s to 107\.999 s"),
        ([{"log": "c.csv", "start_s": 3, "end_s": 2, "label": "calm"}],
         r"start_s 3 and end_s 2 must be finite seconds, start_s before end_s"),
    ],
)  # fmt: skip
@pytest.mark.parametrize("command", ["tune", "analyze", "compare"])
def test_a_bad_labels_table_is_one_error(logs: Path, rows, said: str, command: str) -> None:
    table = logs / f"bad-{command}-{abs(hash(said))}.csv"
    pd.DataFrame(rows).to_csv(table, index=False)
    error = assert_clean_error(run(command, "--labels", table, "--signal", "Fz"))
    assert "--labels" in error and re.search(said, error), error


def test_unit_names_a_signal_whose_column_names_none(logs: Path) -> None:
    c = logs / "c.csv"
    summary = _ok("analyze", c, "--signal", "Fz", "--unit", "N", "--summary", "--format", "json")
    assert json.loads(summary.stdout)["signals"][0]["unit"] == "N"
    plain = _ok("analyze", c, "--signal", "Fz", "--summary", "--format", "json")
    assert json.loads(plain.stdout)["signals"][0]["unit"] is None
    compare = _ok(
        "compare", c, "--signal", "Fz", "--unit", "N", "--calm", "100:102", "--format", "table",
    )  # fmt: skip
    assert "signal Fz (N);" in compare.stdout.decode()
    figure, unnamed = logs / "unit.svg", logs / "no-unit.svg"
    _ok("tune", "--from", c, "--signal", "Fz", "--unit", "N", "--plot", figure)
    _ok("tune", "--from", c, "--signal", "Fz", "--plot", unnamed)
    assert "(N²/Hz)" in figure.read_text() and "signal units" not in figure.read_text()
    assert "(signal units)²/Hz" in unnamed.read_text()
    drawn = logs / "analyze-unit.svg"
    _ok("analyze", c, "--signal", "Fz", "--unit", "N", "--plot", drawn, "--summary")
    assert "(N/s)" in drawn.read_text() and "index units" not in drawn.read_text()


def panda_rows(names: dict[str, tuple[list[str], list[str]]]) -> pd.DataFrame:
    """A labels table of shared Panda recordings, their paths absolute (skips without them)."""
    rows = _rows(list(names), names)
    rows["log"] = [str(realdata(f"panda-comanip/{name}")) for name in rows["log"]]
    return rows


#: The Panda labels of tests/test_heldout.py, less rec5's 14.2:14.7, whose power is mostly
#: the 3.9 Hz of the guiding motion: with it the pooled band starts at 3.9 Hz and no
#: tuning separates the segments (1.91x of the 2.34x needed).
PANDA_TRAIN = {
    "symbol17_rec2.csv": (
        ["0:0.6", "3.8:4.2", "8.1:8.6"],
        ["1:1.5", "3.3:3.7", "4.75:5", "7.1:7.4"],
    ),
    "symbol17_rec5.parquet": (["0:1.4", "5:7.5", "10.5:11", "11.8:12.9"], ["9.45:9.85"]),
}
PANDA_HELD = {"symbol17_rec3.csv": (["0:0.6", "5.3:6.7", "7:7.6", "8.6:9.6"], ["3.9:4.6"])}


def test_a_panda_tuning_from_two_recordings_holds_on_the_third(tmp_path: Path) -> None:
    train, held = tmp_path / "train.csv", tmp_path / "held.csv"
    panda_rows(PANDA_TRAIN).to_csv(train, index=False)
    panda_rows(PANDA_HELD).to_csv(held, index=False)
    tuned = tmp_path / "panda.toml"
    tune = _ok("tune", "--labels", train, "--signal", "Fz", "-o", tuned)
    assert "vibrating 5 of 5 detected" in tune.stdout.decode()
    analyze = _ok("analyze", "--labels", held, "--signal", "Fz", "--config", tuned)
    said = _judged(analyze.stdout.decode())
    assert "calm 0 s false alarm (0.0% of calm, 0 alarms); vibrating 1 of 1 detected" in said[-1]
    compare = _ok(
        "compare", "--labels", held, "--signal", "Fz", "--config", tuned, "--check",
        "--format", "json",
    )  # fmt: skip
    (case,) = json.loads(compare.stdout)["cases"]
    time = next(o for o in case["observers"] if o["observer"] == "time")
    assert f"{100 * time['vibrating_on_fraction']:.1f}%" in said[-1]
