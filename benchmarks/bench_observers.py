"""Cost per sample of the three observers in one run, as ratios to the time-domain observer.

Run: ``python benchmarks/bench_observers.py`` (``--quick`` for a smaller, faster run).

The paper claims its time-domain observer is cheaper than frequency-domain
methods (section 1, on ref. [19]). This compares like with like, on the same
500 Hz velocity-like signal:

* per sample, streaming (one call per sample, as in a control loop):
  ``StreamingObserver.update``, and ``StreamingObserver.process`` in chunks (the
  C kernel over a chunk); the baselines have no streaming form;
* offline (whole arrays): ``vibtool.observe`` against ``passivity_observer``
  and ``spectral_observer`` (N = 256, a strided view and batched ``rfft``),
  and the floor of the time-domain method: ``scipy.ndimage``'s max and min
  filters of the narrow window over the same samples.

Each timing is the best of several repeats in this same run, so machine load
affects all figures alike. Not a test: it prints, it does not assert.
"""

from __future__ import annotations

import argparse
import os

import numpy as np
from _timing import best_of
from scipy.ndimage import maximum_filter1d, minimum_filter1d

import vibtool
from vibtool.baselines.passivity import passivity_observer
from vibtool.baselines.spectral import SpectralConfig, spectral_observer
from vibtool.observer.streaming import StreamingObserver

RATE = 500.0
CONFIG = vibtool.preset("slider")
SPECTRAL = SpectralConfig(window_samples=256)


def make_signal(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time, velocity (slow motion, 12 Hz bursts, noise) and a force that follows it."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    burst = (np.sin(2 * np.pi * 0.05 * t) > 0.5) * 0.05 * np.sin(2 * np.pi * 12 * t)
    v = 0.2 * np.sin(2 * np.pi * 0.4 * t) + burst + 0.002 * rng.standard_normal(n)
    f = 60.0 * v + 0.02 * rng.standard_normal(n)
    return t, v, f


def bench_streaming(n: int, chunk: int, repeats: int) -> dict[str, float]:
    """Microseconds per sample, one call per sample (and the chunked time-domain path)."""
    t, v, _ = make_signal(n)
    tl, vl = t.tolist(), v.tolist()
    ts = 1 / RATE

    def time_update():
        update = StreamingObserver(CONFIG, ts).update
        for a, b in zip(tl, vl):
            update(a, b)

    def time_process():
        obs = StreamingObserver(CONFIG, ts)
        for i in range(0, n, chunk):
            obs.process(t[i : i + chunk], v[i : i + chunk])

    runs = {"time update": time_update, "time process": time_process}
    return {name: best_of(repeats, func) / n * 1e6 for name, func in runs.items()}


def bench_offline(n: int, repeats: int) -> dict[str, float]:
    """Nanoseconds per sample over whole arrays."""
    t, v, f = make_signal(n)
    runs = {
        "time observe": lambda: vibtool.observe(t, v, CONFIG),
        "scipy max+min floor": lambda: (maximum_filter1d(v, 17), minimum_filter1d(v, 17)),
        "passivity_observer": lambda: passivity_observer(t, f, v),
        "spectral_observer": lambda: spectral_observer(t, v, SPECTRAL),
    }
    return {name: best_of(repeats, func) / n * 1e9 for name, func in runs.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    args = parser.parse_args()
    repeats = 2 if args.quick else 3
    n_stream = 20_000 if args.quick else 100_000
    n_off = 200_000 if args.quick else 1_000_000

    print(
        f"vibtool {vibtool.__version__}, numpy {np.__version__}, {os.cpu_count()} cores; "
        f"spectral N = {SPECTRAL.window_samples}, {SPECTRAL.window} window"
    )
    st = bench_streaming(n_stream, 4096, repeats)
    base = st["time update"]
    print(
        f"streaming, one call per sample, {n_stream:,} samples (us/sample, ratio to "
        f"StreamingObserver.update):"
    )
    for name, us in st.items():
        print(f"  {name:<20} {us:8.3f} us  x {us / base:6.2f}")
    off = bench_offline(n_off, repeats)
    base_off = off["time observe"]
    print(f"offline, whole arrays, {n_off:,} samples (ns/sample, ratio to vibtool.observe):")
    for name, ns in off.items():
        print(f"  {name:<20} {ns:8.1f} ns  x {ns / base_off:6.2f}")
    offline = off["spectral_observer"] / base_off
    print(
        f"'the time-domain observer is cheaper than frequency-domain methods': "
        f"{'HOLDS' if offline > 1 else 'DOES NOT HOLD'} here (spectral N = 256 costs "
        f"{offline:.1f} x offline)"
    )


if __name__ == "__main__":
    main()
