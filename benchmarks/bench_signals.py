"""Speed of reading several signals of one log at once, against the targets of issue 10.

Run: ``python benchmarks/bench_signals.py`` (``--keep DIR`` keeps the logs in DIR
for the next run; by default they are cached in the temporary folder).

The logs are those of ``bench_readers.py``: 1,000,000 ``geometry_msgs/msg/WrenchStamped``
messages on ``/wrench`` as a plain MCAP file, a ROS 2 bag with sqlite3 storage and
one with mcap storage, written by real writers. In the same run:

* ``read_signals`` of the six fields ``/wrench.wrench.force.x`` .. ``torque.z`` against
  ``read_signal`` of ``force.x`` alone, each in a fresh process (so nothing is
  cached from an earlier read), the reading alone and reading plus
  ``vibtool.observe`` of every signal read. Target for the MCAP file: six signals
  take <= 1.5 x the time of one;
* ``vibtool analyze LOG --signal /wrench.wrench.force.x ... -o out.parquet``, the
  whole process, with the six ``--signal`` options against the first alone, for
  each log. Target for the MCAP file: six signals take <= 1.5 x the time of one
  (the issue's figure; the library figures above say where the time goes);
* the one-signal ``analyze`` of the sqlite3 bag, the whole process: target
  <= 3 s; and, for where the time goes, opening the bag with rosbags alone.

Each figure is the best of three runs. Not a test: it prints, it does not assert.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_readers import make_logs, run_analyze, vibtool_command

N = 1_000_000
FIELDS = [f"/wrench.wrench.{a}.{b}" for a in ("force", "torque") for b in "xyz"]
REPEATS = 3

# Runs in a fresh process: imports first (not timed), then the read (and the observer).
_DRIVER = """
import json, sys, time
import numpy as np, mcap.reader, rosbags.highlevel, rosbags.typesys
import vibtool
from vibtool.readers import read_signal, read_signals
from vibtool.series.request import SignalRequest
log, observe, names = sys.argv[1], sys.argv[2] == "1", sys.argv[3].split(",")
config = vibtool.preset("slider")
if observe:
    vibtool.observe(np.arange(1000) / 500.0, np.sin(np.arange(1000)), config)  # load the kernel
requests = [SignalRequest(signal=n) for n in names]
start = time.perf_counter()
signals = read_signals(log, requests) if len(requests) > 1 else [read_signal(log, requests[0])]
read = time.perf_counter() - start
if observe:
    for s in signals:
        vibtool.observe(s.time, s.value, config, signal_name=s.name)
json.dump({"read": read, "total": time.perf_counter() - start, "n": len(signals[0].time)}, sys.stdout)
"""


def timed(log: Path, names: list[str], observe: bool) -> dict[str, float]:
    """The best read and read + observe times of ``names`` from ``log``, each run a fresh process."""
    best = {"read": float("inf"), "total": float("inf")}
    for _ in range(REPEATS):
        done = subprocess.run(
            [sys.executable, "-c", _DRIVER, str(log), "1" if observe else "0", ",".join(names)],
            capture_output=True,
            text=True,
            check=True,
        )
        got = json.loads(done.stdout)
        best = {k: min(best[k], got[k]) for k in best}
    return best


def analyze_wall(log: Path, names: list[str], out: Path) -> float:
    """The best wall time of ``vibtool analyze LOG --signal NAME ... -o out``, the whole process."""
    cmd = [*vibtool_command(), "analyze", str(log), *(a for n in names for a in ("--signal", n))]
    cmd += ["-o", str(out), "--force"]
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        best = min(best, time.perf_counter() - start)
    return best


def split_read(bag: Path) -> str:
    """Opening the bag with rosbags (which counts its messages) against reading the field."""
    script = """
import sys, time
from pathlib import Path
import rosbags.highlevel
from vibtool.readers.messages.rosbag import open_rosbags
start = time.perf_counter()
with open_rosbags(Path(sys.argv[1]), sys.argv[1], None) as reader:
    opened = time.perf_counter() - start
print(f"{opened:.2f}")
"""
    best = min(
        float(
            subprocess.run(
                [sys.executable, "-c", script, str(bag)], capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(REPEATS)
    )
    return f"{best:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs in this folder")
    args = parser.parse_args()
    folder = args.keep or Path(tempfile.gettempdir()) / "vibtool-bench-logs"
    import numpy as np

    import vibtool

    print(f"vibtool {vibtool.__version__}, numpy {np.__version__}, {os.cpu_count()} cores")
    logs = make_logs(folder, N)
    for name in ("mcap", "bag-sqlite3", "bag-mcap"):
        log = logs[name]
        one = timed(log, FIELDS[:1], observe=True)
        six = timed(log, FIELDS, observe=True)
        ratio_read = six["read"] / one["read"]
        ratio_all = six["total"] / one["total"]
        mark = ""
        if name == "mcap":
            mark = f" (target <= 1.5 x {'PASS' if ratio_read <= 1.5 else 'FAIL'})"
        print(f"{name}, {N:,} messages:")
        print(
            f"  read: one signal {one['read']:.2f} s, six with read_signals {six['read']:.2f} s: "
            f"{ratio_read:.2f} x{mark}"
        )
        print(
            f"  read + observe each: one {one['total']:.2f} s, six {six['total']:.2f} s: "
            f"{ratio_all:.2f} x"
        )
    bag = logs["bag-sqlite3"]
    with tempfile.TemporaryDirectory() as scratch:
        out = Path(scratch) / "out.parquet"
        run_analyze(bag, out)  # load the observer kernel's cache
        print("vibtool analyze LOG --signal ... -o out.parquet, whole process, six against one:")
        for name in ("mcap", "bag-sqlite3", "bag-mcap"):
            one_wall = analyze_wall(logs[name], FIELDS[:1], out)
            six_wall = analyze_wall(logs[name], FIELDS, out)
            ratio = six_wall / one_wall
            mark = ""
            if name == "mcap":
                mark = f" (target <= 1.5 x {'PASS' if ratio <= 1.5 else 'FAIL'})"
            print(f"  {name}: one {one_wall:.2f} s, six {six_wall:.2f} s: {ratio:.2f} x{mark}")
        walls = [run_analyze(bag, out) for _ in range(REPEATS)]
    numbers = [w for w in walls if isinstance(w, float)]
    if not numbers:
        print(f"vibtool analyze sqlite3 bag: failed ({walls[0]})")
        return
    wall = min(numbers)
    verdict = "PASS" if wall <= 3 else "FAIL"
    print(
        f"vibtool analyze {bag.name} --signal {FIELDS[0]} -o out.parquet, whole process: "
        f"{wall:.2f} s (target <= 3 s {verdict}); of which opening the bag with rosbags: "
        f"{split_read(bag)}"
    )


if __name__ == "__main__":
    start = time.perf_counter()
    main()
    print(f"(benchmark took {time.perf_counter() - start:.0f} s)")
