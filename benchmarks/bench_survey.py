"""Speed of ``vibtool survey`` against the targets of issue 10, from one run.

Run: ``python benchmarks/bench_survey.py`` (``--loop N``: how many ``vibtool
analyze`` processes the shell loop runs, default 20, scaled to 200; ``--loop
200`` runs them all; ``--keep DIR`` writes the logs into DIR and reuses them).

1. 200 CSV logs of 5000 rows (500 Hz, a 20 Hz burst in each, seeds differ):
   ``vibtool survey DIR --signal velocity -o survey.json`` as one process
   (default ``--jobs``: the cores), against a shell loop of ``vibtool analyze
   LOG --signal velocity`` processes, one per log. Target: >= 10x.
2. 4 Parquet logs of 2,000,000 samples: ``vibtool survey DIR --jobs 2`` against
   ``--jobs 1``, whole processes (target >= 1.6x on 2 cores), and ``--scheduler``
   on a two-worker ``dask.distributed.LocalCluster`` (processes, one thread
   each; target: within 20 % of ``--jobs 2``). The cluster is started before the
   clock; its first survey (its workers loading the compiled kernel) and its
   best are both shown. Beside them, what two cores give at that moment: two
   ``--jobs 1`` processes side by side, half the logs each (on a shared
   machine, less than 2x; ``--jobs 2`` cannot beat it).

Each figure is the best of a few repeats (the machine is shared: other work only
adds time). Not a test: it prints, and checks only that every way gives the
same rows.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from _timing import best_of

RATE = 500.0
SMALL_LOGS, SMALL_ROWS = 200, 5000
LARGE_LOGS, LARGE_ROWS = 4, 2_000_000


def signal(n: int, seed: int) -> pd.DataFrame:
    """Time and a velocity: slow motion, a 20 Hz vibration in bursts, noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    burst = (np.sin(2 * np.pi * 0.05 * t + seed) > 0.5) * 0.05 * np.sin(2 * np.pi * 20 * t)
    v = 0.05 * np.sin(2 * np.pi * 0.2 * t) + burst + 0.0002 * rng.standard_normal(n)
    return pd.DataFrame({"time": t, "velocity": v})


def make_logs(root: Path) -> tuple[Path, Path]:
    """The small CSV logs and the large Parquet logs (reused when already there)."""
    small, large = root / "small", root / "large"
    if not (small / f"log{SMALL_LOGS - 1:03d}.csv").exists():
        small.mkdir(parents=True, exist_ok=True)
        for k in range(SMALL_LOGS):
            signal(SMALL_ROWS, k).to_csv(small / f"log{k:03d}.csv", index=False)
    if not (large / f"big{LARGE_LOGS - 1}.parquet").exists():
        large.mkdir(parents=True, exist_ok=True)
        for k in range(LARGE_LOGS):
            signal(LARGE_ROWS, 1000 + k).to_parquet(large / f"big{k}.parquet")
    return small, large


def vibtool() -> list[str]:
    beside = Path(sys.executable).with_name("vibtool")
    return [str(beside)] if beside.exists() else [sys.executable, "-m", "vibtool"]


def small_logs(small: Path, loop: int, out: Path) -> None:
    logs = sorted(small.glob("*.csv"))
    survey_cmd = [*vibtool(), "survey", str(small), "--signal", "velocity", "-o", str(out)]

    def survey() -> None:
        out.unlink(missing_ok=True)
        subprocess.run(survey_cmd, check=True, stderr=subprocess.DEVNULL)

    one = [*vibtool(), "analyze", "{}", "--signal", "velocity", "--format", "json"]
    script = "for f in " + " ".join(map(str, logs[:loop])) + "; do "
    script += " ".join(one).replace("{}", '"$f"') + " > /dev/null; done"

    def shell_loop() -> None:
        subprocess.run(["bash", "-c", script], check=True, stderr=subprocess.DEVNULL)

    surveyed = best_of(3, survey)
    looped = best_of(1, shell_loop) * len(logs) / loop
    scaled = "" if loop == len(logs) else f" ({loop} timed, scaled to {len(logs)})"
    print(f"{len(logs)} logs of {SMALL_ROWS} rows, whole processes:")
    print(f"  vibtool survey (jobs = cores = {os.cpu_count()}): {surveyed:8.2f} s")
    print(f"  shell loop of vibtool analyze{scaled}: {looped:8.2f} s")
    print(f"  ratio {looped / surveyed:6.1f}x  (target >= 10x)")


def large_logs(large: Path, out: Path) -> None:
    from distributed import Client, LocalCluster

    base = [*vibtool(), "survey", str(large), "--signal", "velocity", "-o", str(out), "--force"]
    rows = {}

    def timed(name: str, repeats: int, *how: str) -> float:
        def once() -> None:
            subprocess.run([*base, *how], check=True, stderr=subprocess.DEVNULL)
            rows[name] = json.loads(out.read_text())

        return best_of(repeats, once)

    one = timed("jobs=1", 2, "--jobs", "1")
    two = timed("jobs=2", 2, "--jobs", "2")
    logs = sorted(map(str, large.glob("*.parquet")))
    halves = [logs[: len(logs) // 2], logs[len(logs) // 2 :]]

    def side_by_side() -> None:
        procs = [
            subprocess.Popen(
                [*vibtool(), "survey", *half, "--signal", "velocity", "--jobs", "1"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            for half in halves
        ]
        for proc in procs:
            proc.wait()

    ceiling = one / best_of(2, side_by_side)
    with (
        LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        Client(cluster),
    ):
        address = cluster.scheduler_address
        cold = timed("dask", 1, "--scheduler", address)  # the workers load the kernel
        warm = min(cold, timed("dask", 2, "--scheduler", address))
    assert rows["jobs=1"] == rows["jobs=2"] == rows["dask"], "the executors disagree"
    print(f"{LARGE_LOGS} logs of {LARGE_ROWS:,} samples, whole processes:")
    print(f"  --jobs 1: {one:8.2f} s")
    print(f"  --jobs 2: {two:8.2f} s   speed-up {one / two:4.2f}x  (target >= 1.6x)")
    print(
        f"  what this machine gives now: two --jobs 1 processes side by side, "
        f"{LARGE_LOGS // 2} logs each: {ceiling:4.2f}x"
    )
    print(
        f"  --scheduler (LocalCluster, 2 workers): first {cold:6.2f} s ({cold / two - 1:+.0%}), "
        f"best {warm:6.2f} s ({warm / two - 1:+.0%} against --jobs 2; target within 20 %)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loop", type=int, default=20, help="analyze processes to time")
    parser.add_argument("--keep", type=Path, help="write the logs here and reuse them")
    args = parser.parse_args()
    root = args.keep or Path(tempfile.mkdtemp(prefix="bench_survey."))
    try:
        small, large = make_logs(root)
        with open("/proc/loadavg") as load:
            print(f"load average before: {load.read().split()[0]} on {os.cpu_count()} cores")
        small_logs(small, min(args.loop, SMALL_LOGS), root / "survey.json")
        large_logs(large, root / "large.json")
    finally:
        if args.keep is None:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
