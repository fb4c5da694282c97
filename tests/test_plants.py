"""The plant models: eqs. (9)-(11) of the section-5 plant, and the closed-loop axis pieces."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vibtool.errors import ConfigError
from vibtool.simulation.names import AXES, PLANTS, PROTOTYPES, SAMPLE_PERIOD
from vibtool.simulation.plants import (
    CONTROLLER_1,
    CONTROLLER_2,
    PROTOTYPE_PARAMETERS,
    AxisPlant,
    AxisState,
    Gains,
    HumanArm,
    LoopState,
    PDController,
    Section5Plant,
    Section5State,
    admittance_step,
    axis_plant,
    axis_step,
    delay_steps,
    handle_force,
    initial_loop_state,
    loop_step,
    section5_robot,
    section5_step,
    sense,
    sensor_noise,
)


def steady_state_ratio(gain: float, robot_damping: float) -> float:
    """``S_r = K / (K + C)``, eq. (10)."""
    return gain / (gain + robot_damping)


def time_constant(
    gain: float, derivative_time: float, robot_inertia: float, robot_damping: float
) -> float:
    """``tau = (M + K T_d) / (K + C)``, eq. (11), seconds."""
    return (robot_inertia + gain * derivative_time) / (gain + robot_damping)


#: The paper's figures for the two controllers of section 5.3: (controller, S_r, tau).
PAPER = [(CONTROLLER_1, 0.99, 0.15), (CONTROLLER_2, 0.55, 0.82)]
# An admittance this light follows the force within one step (exp(-c T_s / m) == 0),
# so a force step is a v_d step: the plant alone, as in eq. (9).
STEP_INPUT = {"mass": 1e-9, "damping": 1.0}


def step_response(plant: Section5Plant, controller: PDController, seconds: float) -> np.ndarray:
    """Velocity after each step for a unit step of v_d at t = 0."""
    state, out = Section5State(), []
    for _ in range(int(round(seconds / plant.sample_period))):
        state = section5_step(plant, state, 1.0, controller, **STEP_INPUT)
        out.append(state.velocity)
    return np.array(out)


def measured_ratio_and_tau(v: np.ndarray, dt: float) -> tuple[float, float]:
    """S_r from the final value; tau from a log-linear fit of the decaying deviation."""
    final = v[-1]
    deviation = np.abs(v - final)
    t = dt * np.arange(1, v.size + 1)
    keep = deviation > 1e-6 * abs(final)
    slope = np.polyfit(t[keep][:200], np.log(deviation[keep][:200]), 1)[0]
    return final, -1.0 / slope


def test_derived_robot_values():
    m_r, c_r = section5_robot(500.0, 0.484, 0.55, 0.82)
    assert m_r == pytest.approx(503.4545, rel=1e-6)
    assert c_r == pytest.approx(409.0909, rel=1e-6)
    plant = Section5Plant()
    assert (plant.inertia, plant.viscous_friction) == (m_r, c_r)


@pytest.mark.parametrize(("controller", "ratio", "tau"), PAPER)
def test_eqs_10_11_give_the_papers_figures(controller, ratio, tau):
    plant = Section5Plant()
    assert steady_state_ratio(controller.gain, plant.viscous_friction) == pytest.approx(ratio, 0.01)
    got = time_constant(
        controller.gain, controller.derivative_time, plant.inertia, plant.viscous_friction
    )
    assert got == pytest.approx(tau, rel=0.01)


@pytest.mark.parametrize(("controller", "ratio", "tau"), PAPER)
def test_simulated_step_response_gives_s_r_and_tau_within_3_percent(controller, ratio, tau):
    plant = Section5Plant()
    v = step_response(plant, controller, seconds=12 * tau)
    got_ratio, got_tau = measured_ratio_and_tau(v, plant.sample_period)
    assert got_ratio == pytest.approx(ratio, rel=0.03)
    assert got_tau == pytest.approx(tau, rel=0.03)


@given(
    gain=st.floats(10.0, 1e5),
    derivative_time=st.floats(0.0, 1.0),
    inertia=st.floats(1.0, 2000.0),
    damping=st.floats(1.0, 2000.0),
)
def test_step_response_matches_eq_9_for_any_pd_and_robot(gain, derivative_time, inertia, damping):
    """Eq. (9) at the samples: v = S_r + (v(0+) - S_r) exp(-t / tau), exactly."""
    plant = Section5Plant(inertia=inertia, viscous_friction=damping)
    controller = PDController(gain, derivative_time)
    ratio = steady_state_ratio(gain, damping)
    tau = time_constant(gain, derivative_time, inertia, damping)
    jump = gain * derivative_time / (inertia + gain * derivative_time)
    v = step_response(plant, controller, seconds=0.1)
    t = SAMPLE_PERIOD * np.arange(1, v.size + 1)
    np.testing.assert_allclose(v, ratio + (jump - ratio) * np.exp(-t / tau), rtol=1e-9, atol=1e-12)


@given(mass=st.floats(0.1, 500.0), damping=st.floats(0.1, 500.0), force=st.floats(-100, 100))
def test_admittance_is_exact_for_a_held_force(mass, damping, force):
    vd, out = 0.0, []
    for _ in range(50):
        vd = admittance_step(vd, force, mass, damping, SAMPLE_PERIOD)
        out.append(vd)
    t = SAMPLE_PERIOD * np.arange(1, 51)
    expected = force / damping * (1.0 - np.exp(-damping * t / mass))
    np.testing.assert_allclose(out, expected, rtol=1e-9, atol=1e-12)


def test_delays_must_be_whole_steps():
    assert delay_steps(0.0) == 0
    assert delay_steps(0.006) == 3
    for bad in (0.003, -0.002, 0.0021):
        with pytest.raises(ConfigError, match="whole number of 2 ms steps"):
            delay_steps(bad)


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        ({"inertia": -3.0}, "inertia must be > 0"),
        ({"mass": 0.0}, "mass must be > 0"),
        ({"coulomb_friction": -1.0}, "coulomb_friction must be >= 0"),
        ({"actuator_delay": 0.003}, "actuator_delay must be a whole number"),
        ({"force_noise": math.nan}, "force_noise must be finite"),
        ({"force_limit": -5.0}, "force_limit must be > 0"),
    ],
)
def test_bad_plant_parameters_are_rejected(change, needle):
    with pytest.raises(ConfigError, match=needle):
        axis_plant("slider", **change)


def test_unknown_plant_and_axis_list_the_valid_ones():
    with pytest.raises(ConfigError, match="valid plants: slider, iad"):
        axis_plant("crane")
    with pytest.raises(ConfigError, match="valid axes: x, y"):
        axis_plant("iad", axis="z")


def test_choice_lists_match_the_parameter_table():
    assert tuple(PROTOTYPE_PARAMETERS) == PROTOTYPES == PLANTS[:2]
    assert tuple(PROTOTYPE_PARAMETERS["iad"]["inertia"]) == AXES


def test_iad_axes_have_the_table_2_inertias():
    assert axis_plant("iad", "x").inertia == 500.0
    assert axis_plant("iad", "y").inertia == 325.0


def test_an_infinite_force_limit_means_none():
    assert axis_plant("slider", force_limit=math.inf).force_limit is None


def test_bad_arm_is_rejected():
    with pytest.raises(ConfigError, match="stiffness must be >= 0"):
        HumanArm(mass=1.0, stiffness=-1.0, damping=1.0)


def test_coulomb_friction_holds_a_small_force_and_yields_to_a_large_one():
    plant = axis_plant("slider")  # 10 N of Coulomb friction
    free = HumanArm(0.0, 0.0, 0.0)
    held = axis_step(plant, free, AxisState(), 9.0, 0.0, 0.0)
    assert held == AxisState(0.0, 0.0, 0.0)
    moved = axis_step(plant, free, AxisState(), 20.0, 0.0, 0.0)
    assert moved.velocity > 0.0


def test_step_functions_are_pure():
    plant, arm = axis_plant("slider"), HumanArm(0.8, 5000.0, 150.0)
    state = AxisState(0.001, 0.02, 0.5)
    assert axis_step(plant, arm, state, 12.0, 0.0, 0.0) == axis_step(
        plant, arm, state, 12.0, 0.0, 0.0
    )
    assert state == AxisState(0.001, 0.02, 0.5)


def test_loop_state_delay_lines_have_the_delays_length():
    plant = axis_plant("slider", actuator_delay=0.008, force_delay=0.0, velocity_delay=0.004)
    state = initial_loop_state(plant)
    assert (len(state.commands), len(state.forces), len(state.velocities)) == (4, 0, 2)


def test_sensor_noise_is_seeded_and_tremor_has_its_rms():
    plant, arm = axis_plant("slider"), HumanArm(0.8, 300.0, 15.0, tremor=0.5)
    a, b = sensor_noise(plant, arm, 5000, 7), sensor_noise(plant, arm, 5000, 7)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0], sensor_noise(plant, arm, 5000, 8)[0])
    assert np.sqrt(np.mean(a[2] ** 2)) == pytest.approx(0.5, rel=1e-9)
    assert np.std(a[1]) == pytest.approx(plant.velocity_noise, rel=0.05)


def linear_modes(plant: AxisPlant, arm: HumanArm, gains: Gains) -> np.ndarray:
    """Poles ``s = ln(z) / T_s`` (1/s) of the loop linearised at rest: why an axis vibrates.

    Without Coulomb friction, the force limit and noise a step is linear in the state, so
    its matrix comes out exactly from the steps of the unit vectors (docs/simulate.md).
    """
    linear = dataclasses.replace(plant.replace(coulomb_friction=0.0), force_limit=None)
    base = initial_loop_state(linear)
    sizes = (len(base.forces), len(base.velocities), len(base.commands))
    n = 4 + sum(sizes)

    def step(x: np.ndarray) -> np.ndarray:
        b = 4 + sizes[0]
        c = b + sizes[1]
        vals = list(map(float, x))
        state = LoopState(
            AxisState(*vals[:3]), vals[3], tuple(vals[4:b]), tuple(vals[b:c]), tuple(vals[c:])
        )
        force = handle_force(arm, state.axis, 0.0, 0.0)
        new, _ = loop_step(
            linear, arm, state, force, sense(state, force, 0.0, 0.0), gains, (0.0, 0.0)
        )
        return np.array(
            [*new.axis, new.desired_velocity, *new.forces, *new.velocities, *new.commands]
        )

    matrix = np.column_stack([step(e) for e in np.eye(n)])
    z = np.linalg.eigvals(matrix)
    z = z[np.abs(z) > 1e-12]
    return np.log(z.astype(complex)) / plant.sample_period


def _worst_pole(plant, arm, eta):
    poles = linear_modes(plant, arm, Gains(plant.mass, plant.damping, eta, 0.0))
    return poles[np.argmax(poles.real)]


@pytest.mark.parametrize(("plant_name", "arm_damping"), [("slider", 150.0), ("iad", 100.0)])
def test_stiff_arm_loop_is_unstable_at_full_gain_and_stable_at_eta_min(plant_name, arm_damping):
    """Why stiff-hold vibrates without the controller and not with it (docs/simulate.md)."""
    plant, arm = axis_plant(plant_name), HumanArm(0.8, 5000.0, arm_damping)
    assert _worst_pole(plant, arm, 1.0).real > 0.5
    assert _worst_pole(plant, arm, 0.02).real < 0.0


def test_relaxed_arm_loop_is_stable_at_full_gain():
    for name in ("slider", "iad"):
        assert _worst_pole(axis_plant(name), HumanArm(0.8, 300.0, 15.0), 1.0).real < 0.0
