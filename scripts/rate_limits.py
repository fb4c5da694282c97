"""Print docs/rate-limits.md's tables: each reading of the paper's rate limits, simulated.

Section 7 gives "Rising Limit 12.5 s^-1, Falling Limit 0.5 s^-1" for both prototypes.
Each reading below is a set of ``vibtool simulate`` flags; for each plant the script runs
the stiff hold (Figs. 15, 19) for 10 s and for 60 s, the free move (Fig. 13), the slider's
stiff move (Fig. 16), and the observer alone on a one-second burst, and prints one
Markdown table per plant.

Usage::

    python scripts/rate_limits.py [--plant slider|iad]
"""

from __future__ import annotations

import argparse

import numpy as np

from vibtool import observe
from vibtool.observer.config import preset, resolve_config
from vibtool.simulation.engine import simulate_run
from vibtool.simulation.names import SAMPLE_PERIOD
from vibtool.simulation.report import VIBRATION_THRESHOLD, high_pass, run_metrics
from vibtool.simulation.request import SimulationRequest

#: The uncontrolled stiff hold's vibration (docs/simulate.md): frequency (Hz), amplitude (m/s).
VIBRATION = {"slider": (21.7, 0.108), "iad": (3.4, 0.24)}
#: A peak of the high-passed velocity above this (m/s) is an oscillation: a sinusoid whose
#: RMS is the simulation's vibration threshold.
PEAK = VIBRATION_THRESHOLD * np.sqrt(2.0)
#: The observer alone sees the stiff hold's vibration from 0.5 s to this time (s), then stillness.
BURST_END = 3.5


def readings(plant: str) -> dict[str, list[str]]:
    """Each reading's flags for ``vibtool simulate --plant PLANT``, by its name in the docs."""
    c = preset(plant)
    w, lam, vmax = c.wide_window, c.scale, c.v_max
    return {
        "(a) index units / s (default)": [],
        "(b1) fraction of V / s": ["--no-control"],  # V never leaves V_{-1} = 0: eta stays 1
        "(b2) fraction of V_max / s": ["--rise-limit", f"{12.5 * vmax:g}", "--fall-limit", f"{0.5 * vmax:g}"],
        "(b3) fraction of max(V, target) / s": ["--limit-unit", "relative"],
        "(c) index units / sample": ["--limit-unit", "per-sample"],
        "(d) lambda index units / s": ["--limit-unit", "scaled"],
        "(e) Table 1: T_w lambda, T_w lambda / 20": ["--rise-limit", f"{w * lam:g}", "--fall-limit", f"{w * lam / 20:g}"],
        "(f) no limits": ["--rise-limit", "1e9", "--fall-limit", "1e9"],
    }  # fmt: skip


def config_of(plant: str, flags: list[str]):
    pairs = dict(zip(flags[::2], flags[1::2], strict=False))
    overrides = {
        "rise_limit": float(pairs["--rise-limit"]) if "--rise-limit" in pairs else None,
        "fall_limit": float(pairs["--fall-limit"]) if "--fall-limit" in pairs else None,
        "limit_unit": pairs.get("--limit-unit"),
    }
    return resolve_config(preset=plant, **overrides)


def run(plant: str, flags: list[str], scenario: str, duration: float | None = None):
    request = SimulationRequest(
        plant=plant, scenario=scenario, strategy="gain", config=config_of(plant, flags),
        duration=duration,
    )  # fmt: skip
    return simulate_run(request, scenario, controlled="--no-control" not in flags)


def oscillations(velocity: np.ndarray) -> int:
    """Peaks of the velocity above 1 Hz that exceed :data:`PEAK`."""
    hp = high_pass(velocity, SAMPLE_PERIOD)
    inner = hp[1:-1]
    return int(np.count_nonzero((inner > PEAK) & (inner >= hp[:-2]) & (inner > hp[2:])))


def bursts(velocity: np.ndarray) -> int:
    """Vibrations: the 0.25 s running RMS above 1 Hz past the threshold, after >= 1 s below."""
    hp = high_pass(velocity, SAMPLE_PERIOD)
    width = int(round(0.25 / SAMPLE_PERIOD))
    power = np.convolve(hp * hp, np.ones(width) / width)[: hp.size]
    above = np.r_[False, np.sqrt(power) > VIBRATION_THRESHOLD, False]
    starts = np.flatnonzero(above[1:] & ~above[:-1])
    ends = np.flatnonzero(~above[1:] & above[:-1])
    quiet = starts[1:] - ends[:-1] >= int(round(1.0 / SAMPLE_PERIOD))
    return int(starts.size > 0) + int(np.count_nonzero(quiet))


def burst_recovery(plant: str, flags: list[str]) -> float | None:
    """Seconds from the end of a 3 s burst (the stiff hold's vibration, then stillness)
    until eta is 1 again; None: not within a minute."""
    if "--no-control" in flags:
        return 0.0
    f, amp = VIBRATION[plant]
    t = np.arange(int(round(61.0 / SAMPLE_PERIOD))) * SAMPLE_PERIOD
    y = amp * np.sin(2 * np.pi * f * (t - 0.5)) * ((t >= 0.5) & (t < BURST_END))
    eta = observe(t, y, config_of(plant, flags), sample_period=SAMPLE_PERIOD).eta
    low = np.flatnonzero(eta < 1.0)
    if low.size == 0:
        return 0.0
    return None if low[-1] == t.size - 1 else float(t[low[-1] + 1] - BURST_END)


def row(plant: str, flags: list[str]) -> list[str]:
    hold = run(plant, flags, "stiff-hold")
    m = run_metrics(hold)
    without = run_metrics(run(plant, ["--no-control"], "stiff-hold"))
    low = np.flatnonzero(hold["eta"] < 1.0)
    long = run(plant, flags, "stiff-hold", 60.0)
    free = run(plant, flags, "free-move")
    recovery = burst_recovery(plant, flags)
    cells = [
        "-" if low.size == 0 else f"{hold['time'][low[0]]:.2f}",
        "not" if m.time_to_suppression_s is None else f"{m.time_to_suppression_s:.2f}",
        str(oscillations(hold["velocity"])),
        f"{m.vibration_rms_last_s / without.vibration_rms_last_s:.2g}",
        f"{m.min_eta:.2g} / {hold['eta'][-1]:.2g}",
        f"{bursts(long['velocity'])}, {long['eta'][-1]:.2g}",
        "> 59.5" if recovery is None else f"{recovery:.1f}",
        f"{free['eta'].min():.2g}",
    ]
    if plant == "slider":
        move = run_metrics(run(plant, flags, "stiff-move"))
        moved = run_metrics(run(plant, ["--no-control"], "stiff-move"))
        cells.append(f"{move.vibration_rms_last_s / moved.vibration_rms_last_s:.2g}")
    return cells


def table(plant: str) -> str:
    head = [
        "reading",
        "flags",
        "η < 1 from (s)",
        "onset to suppression (s)",
        "oscillations",
        "last-second ratio",
        "lowest / final η",
        "60 s: bursts, final η",
        "η < 1 after a burst (s)",
        "free-move lowest η",
    ]
    if plant == "slider":
        head.append("stiff-move ratio")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, flags in readings(plant).items():
        shown = f"`{' '.join(flags)}`" if flags else "(none)"
        lines.append("| " + " | ".join([name, shown, *row(plant, flags)]) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", choices=["slider", "iad"], action="append")
    for plant in parser.parse_args().plant or ["slider", "iad"]:
        print(f"### {plant}\n\n{table(plant)}\n")


if __name__ == "__main__":
    main()
