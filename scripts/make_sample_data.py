"""Write the two sample interaction logs in ``sample_data/`` (CSV and Parquet).

Usage::

    python scripts/make_sample_data.py            # writes the repository's sample_data/
    python scripts/make_sample_data.py --out DIR  # writes DIR/ instead (created if missing)

Existing files are replaced, each atomically.

Each log is 10 s at 500 Hz (5001 rows) with the columns

``time``
    s, ``k * 0.002`` from 0;
``force``
    N, the handle force measured by the force sensor;
``velocity``
    m/s, the measured robot velocity;
``desired_velocity``
    m/s, the admittance output: the velocity the controller is asked to reach.

How the data are made
---------------------
Both logs come from one closed-loop simulation of the one-DOF slider of the
paper (section 7.1) with a human hand on its handle. Nothing is synthesised
after the fact: the vibration in ``stiff_interaction`` is a resonance of the
simulated loop.

* **Admittance** (eq. 8), ``m = 2 kg``, ``c = 60 Ns/m``: the measured force is
  turned into the desired velocity, discretised exactly for a zero-order hold,
  ``vd[k+1] = a vd[k] + (1 - a) f[k] / c`` with ``a = exp(-c T_s / m)``.
* **Velocity controller**, every ``T_s = 2 ms``: proportional gain
  ``K = 4000 N/(m/s)`` on ``vd - v_measured`` plus friction compensation
  ``C_r vd``. The motor force reaches the robot after a delay of 5 samples
  (10 ms: computation, communication and amplifier).
* **Robot**: the ball screw's reflected inertia ``M_r = 40 kg`` with viscous
  friction ``C_r = 100 Ns/m``, pushed by the motor and the hand.
* **Human arm**: the hand (``m_h = 0.8 kg``) holds the handle rigidly, so the
  sensor measures the muscle force minus the force accelerating the hand. The
  arm pulls the hand toward an intended motion through a spring ``k_h`` and a
  damper ``c_h = 10 Ns/m``: ``dF_spring/dt = k_h (v_intended - v)``, written
  in rate form so that a change of stiffness (co-contraction) does not make
  the force jump. The muscles add physiological tremor: seeded white noise
  band-passed to 7-11 Hz (2nd-order Butterworth), 0.1 N rms when relaxed,
  0.5 N rms when stiff (tremor grows with activation).
* The continuous part (robot, hand, spring) is integrated with 10
  semi-implicit Euler sub-steps per control period, the motor force held
  (zero-order hold); the controller sees the state only at the 500 Hz samples.
* **Sensors**: seeded Gaussian noise, 0.02 N on the force and 1e-4 m/s on the
  velocity; the controller uses the noisy readings. The logged values are
  rounded to the sensor resolution, 0.001 N and 1e-6 m/s, and time to 1 ms,
  which keeps the CSV short (the Parquet files hold exactly the same rounded
  numbers).

The two scenarios:

``smooth_interaction``
    compliant arm (``k_h = 300 N/m``) moving back and forth at 0.4 Hz with an
    intended velocity of 0.3 m/s amplitude (measured: about 0.27 m/s, force
    within +-17 N). The arm's tremor barely reaches the velocity; the observer
    finds no vibration (index about 2, far below ``V_min``).
``stiff_interaction``
    the same motion for one cycle, then from 2.5 s to 3.0 s the operator
    stiffens the arm to ``k_h = 6500 N/m`` while slowing to a steady push at
    0.1 m/s (as in Fig. 14 of the paper). With that stiffness the
    admittance loop is marginally stable (linearised closed loop: damping
    ratio about 0.05 at 7.7 Hz), so the stronger tremor makes it buzz at
    about 8 Hz with a velocity amplitude of 2-6 cm/s for five seconds. From
    8.0 s to 8.5 s the arm relaxes again and the buzz dies out; the intended
    velocity returns to zero by 9 s. With the paper's slider parameters the
    observer's raw index on ``velocity`` peaks above 100 (``V_max = 34``),
    the rate-limited index passes ``V_min = 17`` after about 4.3 s and eta
    falls to ``eta_min``; the slow falling limit keeps it there to the end.

The observer is not in the loop (the logs are "without vibration controller"),
so they show what the observer would report. Everything is deterministic: one
fixed seed per log, and the same numbers on every run.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import signal

from vibtool.outputs.files import atomic_output

SAMPLE_PERIOD = 0.002
N_SAMPLES = 5001
SEED = 2016
LOGS = ("smooth_interaction", "stiff_interaction")
COLUMNS = ("time", "force", "velocity", "desired_velocity")
#: Decimal places kept per column (sensor resolution).
DECIMALS = {"time": 3, "force": 3, "velocity": 6, "desired_velocity": 6}
DEFAULT_OUT = Path(__file__).resolve().parent.parent / "sample_data"


@dataclass(frozen=True)
class Plant:
    """Physical and controller constants of the simulated slider (SI units).

    Attributes
    ----------
    virtual_mass, virtual_damping : float
        Admittance ``m`` (kg) and ``c`` (Ns/m), paper section 7.1.
    gain : float
        Proportional velocity gain ``K`` (N per m/s).
    delay_steps : int
        Actuator delay in control periods.
    robot_mass, robot_damping : float
        ``M_r`` (kg) and viscous friction ``C_r`` (Ns/m); ``C_r`` is also the
        friction compensation gain.
    hand_mass, arm_damping : float
        The hand's mass (kg) and the arm's damping ``c_h`` (Ns/m).
    substeps : int
        Integration sub-steps per control period.
    force_noise, velocity_noise : float
        Standard deviations of the sensor noise (N, m/s).
    """

    virtual_mass: float = 2.0
    virtual_damping: float = 60.0
    gain: float = 4000.0
    delay_steps: int = 5
    robot_mass: float = 40.0
    robot_damping: float = 100.0
    hand_mass: float = 0.8
    arm_damping: float = 10.0
    substeps: int = 10
    force_noise: float = 0.02
    velocity_noise: float = 1e-4


@dataclass(frozen=True)
class Inputs:
    """What the human does, per sample: stiffness, intended velocity, tremor force."""

    stiffness: np.ndarray
    intended_velocity: np.ndarray
    tremor: np.ndarray


def smoothstep(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """0 before ``t0``, 1 after ``t1``, a smooth cubic in between."""
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def unit_tremor(
    n: int, rng: np.random.Generator, band: tuple[float, float] = (7.0, 11.0)
) -> np.ndarray:
    """Band-passed white noise with unit rms: the shape of physiological tremor."""
    sos = signal.butter(2, band, btype="bandpass", fs=1.0 / SAMPLE_PERIOD, output="sos")
    x = signal.sosfilt(sos, rng.standard_normal(n))
    return x / math.sqrt(float(np.mean(x * x)))


def human_inputs(name: str, t: np.ndarray, rng: np.random.Generator) -> Inputs:
    """The arm's stiffness, intention and tremor for scenario ``name``."""
    motion = 0.3 * np.sin(2.0 * math.pi * 0.4 * t)
    if name == "smooth_interaction":
        active = np.zeros_like(t)
        intended = motion
    elif name == "stiff_interaction":
        active = smoothstep(t, 2.5, 3.0) * (1.0 - smoothstep(t, 8.0, 8.5))
        blend = smoothstep(t, 2.5, 3.5)
        intended = motion * (1.0 - blend) + 0.1 * blend * (1.0 - smoothstep(t, 8.0, 9.0))
    else:
        raise ValueError(f"unknown scenario {name!r}")
    stiffness = 300.0 + (6500.0 - 300.0) * active
    tremor = unit_tremor(t.size, rng) * (0.1 + 0.4 * active)
    return Inputs(stiffness, intended, tremor)


def _advance(plant: Plant, spring: float, v: float, u: float, human: tuple) -> tuple:
    """Integrate robot + hand on the arm's spring over one control period.

    Semi-implicit (symplectic) Euler with ``plant.substeps`` sub-steps; the
    motor force ``u`` and the human's ``(k_h, v_intended, tremor)`` are held.
    """
    k_h, v_i, tremor = human
    h = SAMPLE_PERIOD / plant.substeps
    mass = plant.robot_mass + plant.hand_mass
    for _ in range(plant.substeps):
        muscle = spring + plant.arm_damping * (v_i - v) + tremor
        v += h * (u - plant.robot_damping * v + muscle) / mass
        spring += h * k_h * (v_i - v)
    return spring, v


def _sensor_force(plant: Plant, spring: float, v: float, u: float, human: tuple) -> float:
    """Force between hand and handle: the muscle force minus what accelerates the hand."""
    _, v_i, tremor = human
    muscle = spring + plant.arm_damping * (v_i - v) + tremor
    accel = (u - plant.robot_damping * v + muscle) / (plant.robot_mass + plant.hand_mass)
    return muscle - plant.hand_mass * accel


def simulate(inputs: Inputs, rng: np.random.Generator, plant: Plant = Plant()) -> dict:
    """Run the closed loop; return the logged columns (unrounded) as arrays."""
    n = inputs.stiffness.size
    f_noise = (plant.force_noise * rng.standard_normal(n)).tolist()
    v_noise = (plant.velocity_noise * rng.standard_normal(n)).tolist()
    humans = zip(
        inputs.stiffness.tolist(), inputs.intended_velocity.tolist(), inputs.tremor.tolist()
    )
    a_adm = math.exp(-plant.virtual_damping * SAMPLE_PERIOD / plant.virtual_mass)
    v = vd = spring = 0.0
    pending = [0.0] * plant.delay_steps  # motor forces on their way to the robot
    rows = []
    for human, fn, vn in zip(humans, f_noise, v_noise):
        u = pending.pop(0)
        force = _sensor_force(plant, spring, v, u, human) + fn
        v_meas = v + vn
        rows.append((force, v_meas, vd))
        pending.append(plant.gain * (vd - v_meas) + plant.robot_damping * vd)
        spring, v = _advance(plant, spring, v, u, human)
        vd = a_adm * vd + (1.0 - a_adm) * force / plant.virtual_damping
    force, velocity, desired = (np.array(c) for c in zip(*rows))
    return {"force": force, "velocity": velocity, "desired_velocity": desired}


def make_log(name: str) -> pd.DataFrame:
    """Simulate scenario ``name`` and return the rounded log."""
    rng = np.random.default_rng([SEED, LOGS.index(name)])
    t = np.arange(N_SAMPLES) * SAMPLE_PERIOD
    columns = {"time": t, **simulate(human_inputs(name, t, rng), rng)}
    return pd.DataFrame({c: np.round(columns[c], DECIMALS[c]) for c in COLUMNS})


def write_log(frame: pd.DataFrame, out_dir: Path, name: str) -> list[Path]:
    """Write ``frame`` as ``name.csv`` and ``name.parquet``, each atomically."""
    paths = [out_dir / f"{name}.csv", out_dir / f"{name}.parquet"]
    with atomic_output(paths[0], overwrite=True) as tmp:
        # repr of a rounded float is its shortest decimal: "0.123456", not 17 digits
        frame.to_csv(tmp, index=False, lineterminator="\n")
    with atomic_output(paths[1], overwrite=True) as tmp:
        frame.to_parquet(tmp, index=False, engine="pyarrow", compression="zstd")
    return paths


def main(out_dir: str | Path | None = None) -> list[Path]:
    """Write both logs into ``out_dir`` (default: the repository's ``sample_data/``).

    Returns
    -------
    list of Path
        The files written.
    """
    out = DEFAULT_OUT if out_dir is None else Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [p for name in LOGS for p in write_log(make_log(name), out, name)]


def _cli(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="output folder")
    for path in main(parser.parse_args(argv).out):
        print(f"wrote {path} ({path.stat().st_size} bytes)")


if __name__ == "__main__":
    _cli()
