"""Speed of ``vibtool simulate``'s closed loop against the target of issue 4, as a ratio.

Run: ``python benchmarks/bench_simulate.py``.

One 60 s closed-loop run of the slider in stiff-hold (30,001 steps of 2 ms, the
:class:`~vibtool.observer.streaming.StreamingObserver` updated every step, the gain
strategy acting on its ``eta``), timed as the best of three in this run, after a
warm-up that loads the compiled kernel. Target: under 1 s. Not a test: it
prints, it does not assert.
"""

from __future__ import annotations

from _timing import best_of

import vibtool
from vibtool.simulation.engine import simulate_run
from vibtool.simulation.request import SimulationRequest

try:
    from vibtool.simulation.report import run_metrics
except ImportError:  # a tree before simulation.metrics was merged into report (side_by_side.py)
    from vibtool.simulation.metrics import run_metrics

TARGET_S = 1.0
DURATION_S = 60.0


def main() -> None:
    request = SimulationRequest(
        "slider", "stiff-hold", "gain", vibtool.preset("slider"), duration=DURATION_S
    )
    simulate_run(request, "stiff-hold", True)  # warm-up: imports, kernel load
    loop = best_of(3, lambda: simulate_run(request, "stiff-hold", True))
    run = simulate_run(request, "stiff-hold", True)
    metrics = best_of(3, lambda: run_metrics(run))
    print(
        f"closed loop, {len(run)} steps ({DURATION_S:g} s simulated): {loop:.3f} s, "
        f"{loop / len(run) * 1e6:.1f} us per step; target {TARGET_S:g} s, "
        f"ratio {loop / TARGET_S:.2f} (below 1 meets it)"
    )
    print(f"metrics of that run: {metrics:.3f} s")


if __name__ == "__main__":
    main()
