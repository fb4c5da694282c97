"""The random inputs of a run: sensor noise and the arm's physiological tremor, seeded."""

from __future__ import annotations

import math

import numpy as np

from .axis import AxisPlant, HumanArm

__all__ = ["sensor_noise", "tremor_force"]


def sensor_noise(
    plant: AxisPlant, arm: HumanArm, steps: int, seed: int | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeded noise for a run: force sensor, velocity sensor, tremor.

    The same seed gives the same three arrays, so a run with and a run without
    the controller see exactly the same noise.

    Parameters
    ----------
    plant : AxisPlant
        The sensors' noise levels and the control period.
    arm : HumanArm
        Its tremor RMS.
    steps : int
        Samples of each.
    seed : int or None
        Seed of :func:`numpy.random.default_rng`.

    Returns
    -------
    tuple of numpy.ndarray
        Force noise (N), velocity noise (m/s) and tremor force (N, see
        :func:`tremor_force`).
    """
    rng = np.random.default_rng(seed)
    force = plant.force_noise * rng.standard_normal(steps)
    velocity = plant.velocity_noise * rng.standard_normal(steps)
    return force, velocity, tremor_force(arm.tremor, steps, plant.sample_period, rng)


def tremor_force(
    rms: float, steps: int, sample_period: float, rng: np.random.Generator
) -> np.ndarray:
    """White noise shaped to the 8-12 Hz band of physiological tremor.

    The shape is the magnitude of a 2nd-order Butterworth band-pass applied in
    the frequency domain (numpy's FFT: scipy.signal would cost a second of
    import time per run), then scaled to the requested RMS.

    Parameters
    ----------
    rms : float
        RMS of the result, N; 0 gives zeros.
    steps : int
        Samples.
    sample_period : float
        Seconds between samples.
    rng : numpy.random.Generator
        Source of the white noise (``steps`` draws, also when ``rms`` is 0).

    Returns
    -------
    numpy.ndarray
        Tremor force, N.
    """
    white = rng.standard_normal(steps)
    if rms == 0.0 or steps < 2:
        return np.zeros(steps)
    f = np.fft.rfftfreq(steps, sample_period)
    centre, width = math.sqrt(8.0 * 12.0), 12.0 - 8.0
    with np.errstate(divide="ignore"):
        detune = (f * f - centre * centre) / (f * width)
    gain = 1.0 / np.sqrt(1.0 + detune * detune)
    shaped = np.fft.irfft(np.fft.rfft(white) * gain, n=steps)
    return shaped * (rms / math.sqrt(float(np.mean(shaped * shaped))))
