"""Start-up cost of ``vibtool analyze`` on a small log, whole process, against a floor (issue 10).

Run: ``python benchmarks/bench_startup.py`` (``--repeats N``, default 7; ``--quick`` for 3).

* the floor: ``python -c`` that reads the 5000-row sample with ``numpy.loadtxt``
  and writes five of its columns with ``numpy.savetxt``;
* ``vibtool analyze sample_data/stiff_interaction.csv --signal force`` (CSV to a
  pipe), ``-o FILE.csv`` and ``--format json``: target <= 1.5 x the floor (issue 19);
* which of vibtool's message readers (bag, MCAP) such a CSV run imports: none, by
  ``python -X importtime``;
* ``vibtool --help``;
* a fresh process that imports vibtool and observes 1 M samples, against a fresh
  process that imports numpy and ``scipy.ndimage`` and runs the max and min
  filters of the narrow window over the same samples (issue 19): target <= 1.3 x.

Each figure is the best of several runs in this same run, alternated, so machine
load affects all alike. Modules are byte-compiled once first (into a temporary
``PYTHONPYCACHEPREFIX``), as an installed package is. Not a test: it prints,
it does not assert.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import installed_env

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data" / "stiff_interaction.csv"
TARGET = 1.5

FLOOR = (
    "import numpy as np,sys; a=np.loadtxt(sys.argv[1],delimiter=',',skiprows=1); "
    "np.savetxt(sys.stdout,np.c_[a,a[:,:1]],delimiter=',')"
)
SIGNAL = (
    "import sys, numpy as np; n = int(sys.argv[1]); t = np.arange(n) / 500.0; "
    "y = np.sin(2*np.pi*20*t) + 0.2*np.random.default_rng(0).normal(size=n); "
)
FRESH_FLOOR = SIGNAL + (
    "from scipy.ndimage import maximum_filter1d, minimum_filter1d; "
    "maximum_filter1d(y, 17); minimum_filter1d(y, 17)"
)
FRESH_OBSERVE = SIGNAL + "from vibtool import observe, preset; observe(t, y, preset('slider'))"
FRESH_TARGET = 1.3
#: Modules a CSV input must not import (python -X importtime names them).
MESSAGE_READERS = ("rosbags", "mcap")


def _vibtool(*args: str) -> list[str]:
    return [
        sys.executable,
        "-c",
        "import sys; from vibtool.cli import main; sys.exit(main())",
        *args,
    ]


def _wall(cmd: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, check=True)
    return time.perf_counter() - start


def _output(cmd: list[str], env: dict[str, str]) -> list[str]:
    done = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True, check=True)
    return done.stdout.split()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true", help="3 repeats")
    opts = parser.parse_args()
    repeats = 3 if opts.quick else opts.repeats
    with tempfile.TemporaryDirectory() as tmp:
        env = installed_env(Path(tmp) / "pyc")
        out = Path(tmp) / "out.csv"
        runs = {
            "floor: numpy loadtxt + savetxt": [sys.executable, "-c", FLOOR, str(SAMPLE)],
            "analyze (CSV to a pipe)": _vibtool("analyze", str(SAMPLE), "--signal", "force"),
            "analyze -o out.csv": _vibtool(
                "analyze", str(SAMPLE), "--signal", "force", "-o", str(out), "--force"
            ),
            "analyze --format json": _vibtool(
                "analyze", str(SAMPLE), "--signal", "force", "--format", "json"
            ),
            "vibtool --help": _vibtool("--help"),
        }
        for cmd in runs.values():  # byte-compile, warm the file cache
            _wall(cmd, env)
        best = {name: float("inf") for name in runs}
        for _ in range(repeats):
            for name, cmd in runs.items():
                best[name] = min(best[name], _wall(cmd, env))
        floor = best["floor: numpy loadtxt + savetxt"]
        print(
            f"whole process, best of {repeats} ({SAMPLE.name}, {sum(1 for _ in SAMPLE.open()) - 1} rows):"
        )
        for name, seconds in best.items():
            ratio = seconds / floor
            verdict = ""
            if name.startswith("analyze"):
                verdict = "  ok" if ratio <= TARGET else f"  ABOVE the {TARGET}x target"
            print(f"  {name:<34} {seconds:7.3f} s  {ratio:5.2f} x floor{verdict}")
        imported = subprocess.run(
            [sys.executable, "-X", "importtime", *runs["analyze (CSV to a pipe)"][1:]],
            env=env, cwd=ROOT, capture_output=True, text=True, check=True,
        ).stderr  # fmt: skip
        readers = sorted(
            {m for m in MESSAGE_READERS if f" {m}\n" in imported or f" {m}." in imported}
        )
        print(f"  message readers imported for a CSV: {', '.join(readers) or 'none'}")
        samples = str(1_000_000)
        fresh = {
            "numpy + scipy.ndimage max/min filters": [sys.executable, "-c", FRESH_FLOOR, samples],
            "import vibtool + observe": [sys.executable, "-c", FRESH_OBSERVE, samples],
        }
        for cmd in fresh.values():
            _wall(cmd, env)
        fresh_best = {name: float("inf") for name in fresh}
        for _ in range(repeats):
            for name, cmd in fresh.items():
                fresh_best[name] = min(fresh_best[name], _wall(cmd, env))
        floor, ours = fresh_best.values()
        ratio = ours / floor
        print(f"fresh process, {int(samples):,} samples, best of {repeats}:")
        for name, seconds in fresh_best.items():
            print(f"  {name:<38} {seconds:7.3f} s  {seconds / floor:5.2f} x floor")
        verdict = "ok" if ratio <= FRESH_TARGET else f"ABOVE the {FRESH_TARGET}x target"
        print(f"  ratio {ratio:.2f} (target <= {FRESH_TARGET}) {verdict}")


if __name__ == "__main__":
    main()
