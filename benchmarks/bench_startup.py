"""Start-up cost of ``vibtool analyze`` on a small log, whole process, against a floor (issue 10).

Run: ``python benchmarks/bench_startup.py`` (``--repeats N``, default 7; ``--quick`` for 3).

* the floor: ``python -c`` that reads the 5000-row sample with ``numpy.loadtxt``
  and writes it back with ``numpy.savetxt``;
* ``vibtool analyze sample_data/stiff_interaction.csv --signal force`` (CSV to a
  pipe), ``-o FILE.csv`` and ``--format json``: target <= 2.5 x the floor;
* ``vibtool --help``;
* the crossover that sets :data:`vibtool.observer.engine.PYTHON_SAMPLES`: a fresh
  process's cost of loading the compiled kernel (importing numba, loading its
  cache, one tiny run) against the interpreted loop's time a sample.

Each figure is the best of several runs in this same run, alternated, so machine
load affects all alike. Modules are byte-compiled once first (into a temporary
``PYTHONPYCACHEPREFIX``), as an installed package is. Not a test: it prints,
it does not assert.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data" / "stiff_interaction.csv"
TARGET = 2.5

FLOOR = (
    "import numpy as np,sys; a=np.loadtxt(sys.argv[1],delimiter=',',skiprows=1); "
    "np.savetxt(sys.stdout,a,delimiter=',')"
)
KERNEL = (
    "import time,numpy as np; s=time.perf_counter(); "
    "from vibtool.observer.engine import run_observer; "
    "from vibtool.observer.loop import KernelState; "
    "run_observer(KernelState(2, 4), np.arange(8.0), np.zeros(8), 2, 4, 1.0, 1.0, 1.0, 1.0, "
    "0.5, 1.0, 0.0, compiled=True); print(time.perf_counter()-s)"
)
LOOP = (
    "import sys,time,numpy as np; from vibtool import preset; "
    "from vibtool.observer.engine import run_observer; from vibtool.observer.loop import "
    "KernelState; from vibtool.observer.offline import kernel_limits; "
    "from vibtool.observer.windows import window_sizes; n=int(sys.argv[1]); c=preset('slider'); "
    "t=np.arange(n)/500.0; y=np.sin(2*np.pi*20*t)+0.2*np.random.default_rng(0).normal(size=n); "
    "w=window_sizes(c.wide_window, c.narrow_window, 0.002); s=time.perf_counter(); "
    "run_observer(KernelState(w.half_narrow, w.wide), t, y, w.half_narrow, w.wide, c.scale, "
    "*kernel_limits(c, 0.002), c.v_min, c.v_max, c.eta_min, c.min_amplitude, compiled=False); "
    "print((time.perf_counter()-s)/n); print(int('numba' in sys.modules)); "
    "from vibtool.observer.engine import PYTHON_SAMPLES; print(PYTHON_SAMPLES)"
)


def _env(prefix: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = prefix
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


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
    parser.add_argument("--quick", action="store_true", help="3 repeats, a shorter crossover run")
    opts = parser.parse_args()
    repeats = 3 if opts.quick else opts.repeats
    with tempfile.TemporaryDirectory() as tmp:
        env = _env(str(Path(tmp) / "pyc"))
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
        _output([sys.executable, "-c", KERNEL], env)  # byte-compile what it imports, untimed
        kernel = min(float(_output([sys.executable, "-c", KERNEL], env)[0]) for _ in range(repeats))
        n = 50_000 if opts.quick else 200_000
        per, numba, limit = _output([sys.executable, "-c", LOOP, str(n)], env)
        per_sample = float(per)
        print("observer loop, compiled or interpreted:")
        print(f"  loading the compiled kernel (numba, cache, first call): {kernel:.3f} s")
        print(
            f"  interpreted loop: {per_sample * 1e6:.2f} us a sample ({n} samples; numba "
            f"imported: {'yes' if int(numba) else 'no'})"
        )
        print(f"  crossover: {kernel / per_sample:,.0f} samples; PYTHON_SAMPLES = {int(limit):,}")


if __name__ == "__main__":
    main()
