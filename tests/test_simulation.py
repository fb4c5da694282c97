"""Closed-loop scenarios: the qualitative results of Figs. 9-10, 13-16 and 18-19 as assertions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vibtool.errors import ConfigError, DataError
from vibtool.observer.config import preset
from vibtool.observer.offline import control_ratio
from vibtool.simulation.engine import simulate, simulate_run
from vibtool.simulation.report import VIBRATION_THRESHOLD, Comparison, check_tuning, high_pass
from vibtool.simulation.request import SimulationRequest
from vibtool.simulation.run import TIMELINE_COLUMNS, force_profile


def request(plant="slider", scenario="stiff-hold", strategy="gain", **kw) -> SimulationRequest:
    config = kw.pop("config", preset("iad" if plant == "iad" else "slider"))
    return SimulationRequest(plant, scenario, strategy, config, **kw)


def compare(req: SimulationRequest) -> Comparison:
    return simulate(req).main


@pytest.fixture(scope="module")
def slider_hold() -> Comparison:
    return compare(request(duration=5.0))


@pytest.fixture(scope="module")
def slider_free() -> Comparison:
    return compare(request(scenario="free-move", duration=6.0))


@pytest.fixture(scope="module")
def iad_hold() -> Comparison:
    return compare(request("iad", duration=5.0))


def test_slider_stiff_hold_vibrates_without_the_controller(slider_hold):
    """Fig. 14: a sustained vibration, still there in the last second."""
    m = slider_hold.uncontrolled_metrics
    assert m.vibration_rms_last_s > 5 * VIBRATION_THRESHOLD
    assert m.suppressed_s is None
    assert m.min_eta == 1.0


def test_slider_stiff_hold_is_suppressed_with_the_controller(slider_hold):
    """Fig. 15: eta drops and the vibration stops (here ~2 s: the rate limits, docs)."""
    with_, without = slider_hold.controlled_metrics, slider_hold.uncontrolled_metrics
    assert with_.vibration_rms_last_s <= 0.2 * without.vibration_rms_last_s
    assert with_.min_eta < 1.0
    assert with_.time_to_suppression_s is not None and with_.time_to_suppression_s < 3.0


def test_iad_stiff_hold_vibrates_without_and_is_stabilised_with(iad_hold):
    """Figs. 18 and 19."""
    without, with_ = iad_hold.uncontrolled_metrics, iad_hold.controlled_metrics
    assert without.vibration_rms_last_s > 5 * VIBRATION_THRESHOLD
    assert with_.vibration_rms_last_s <= 0.2 * without.vibration_rms_last_s
    assert with_.min_eta == pytest.approx(0.02)


@pytest.mark.parametrize("plant", ["slider", "iad"])
def test_free_motion_is_the_same_with_and_without_the_controller(plant, slider_free):
    """Fig. 13: no vibration, eta stays 1, and the two runs are the same run."""
    comp = slider_free if plant == "slider" else compare(request(plant, "free-move", duration=6.0))
    assert comp.controlled_metrics.min_eta == 1.0
    assert comp.controlled_metrics.onset_s is None
    for name in TIMELINE_COLUMNS:
        np.testing.assert_array_equal(comp.controlled[name], comp.uncontrolled[name])


def test_free_motion_follows_the_person(slider_free):
    run = slider_free.controlled
    assert np.max(run["velocity"]) > 0.2  # the intended 0.3 m/s, through the admittance
    assert slider_free.controlled_metrics.tracking_rms < 0.02


def test_stiff_move_vibrates_without_and_moves_smoothly_with():
    """Fig. 16: moving at 0.5 m/s while stiff; the controller removes the vibration."""
    comp = compare(request(scenario="stiff-move", duration=5.0))
    without, with_ = comp.uncontrolled_metrics, comp.controlled_metrics
    assert without.vibration_rms_last_s > 5 * VIBRATION_THRESHOLD
    assert with_.vibration_rms_last_s <= 0.2 * without.vibration_rms_last_s
    late = comp.controlled["time"] > 3.0
    assert np.mean(comp.controlled["velocity"][late]) == pytest.approx(0.5, abs=0.05)


def _band_amplitude(run, start, stop):
    """RMS of the velocity above the human band between two times."""
    t = run["time"]
    hp = high_pass(run["velocity"], 0.002)
    return float(np.sqrt(np.mean(hp[(t >= start) & (t < stop)] ** 2)))


@pytest.mark.parametrize(("strategy", "v_min", "v_max"), [("admittance", 15, 25), ("gain", 5, 15)])
def test_section5_profile_damps_the_high_frequency_part_only(strategy, v_min, v_max):
    """Figs. 9 and 10: same response to the slow part, less to the fast part."""
    config = preset("slider").replace(v_min=v_min, v_max=v_max, eta_min=0.0)
    comp = compare(request("section5", "profile", strategy, config=config, duration=31.0))
    slow = [r["velocity"][r["time"] < 13.0] for r in (comp.uncontrolled, comp.controlled)]
    fast = [_band_amplitude(r, 25.0, 30.0) for r in (comp.uncontrolled, comp.controlled)]
    np.testing.assert_array_equal(slow[1], slow[0])  # eta = 1 there: the very same run
    assert fast[1] < 0.5 * fast[0]
    assert comp.controlled["eta"][comp.controlled["time"] < 20.0].min() == 1.0


def test_force_profile_has_the_four_parts_of_fig_8():
    t = np.arange(0.0, 40.0, 0.002)
    f = force_profile(t)
    assert np.all(f[(t >= 13) & (t < 20)] == 10.0) and np.all(f[t >= 30] == 10.0)
    assert np.ptp(f[t < 13]) > 30 and np.ptp(f[(t >= 20) & (t < 30)]) > 30


def test_timeline_has_one_row_per_2ms_step(slider_hold):
    run = slider_hold.controlled
    assert tuple(run.columns) == TIMELINE_COLUMNS
    assert len(run) == 2501
    # whole nanoseconds over 1e9, as vibtool node times a ROS stamp (simulate --ros2)
    np.testing.assert_array_equal(run["time"], [k * 2_000_000 / 10**9 for k in range(2501)])
    assert list(run.columns) == list(TIMELINE_COLUMNS)


def test_no_control_run_holds_eta_at_1_but_still_observes(slider_hold):
    run = slider_hold.uncontrolled
    assert np.all(run["eta"] == 1.0)
    assert run["index"].max() > 34.0


def test_same_seed_same_run_other_seed_other_run():
    a = simulate_run(request(duration=2.0, seed=3), "stiff-hold", True)
    b = simulate_run(request(duration=2.0, seed=3), "stiff-hold", True)
    c = simulate_run(request(duration=2.0, seed=4), "stiff-hold", True)
    for name in TIMELINE_COLUMNS:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["velocity"], c["velocity"])


def test_check_passes_a_sensible_tuning_and_fails_a_broken_one(slider_hold, slider_free):
    assert check_tuning(slider_hold, slider_free).passed
    broken = preset("slider").replace(v_min=1000.0, v_max=2000.0)
    hold = compare(request(config=broken, duration=3.0))
    verdict = check_tuning(hold, slider_free)
    assert not verdict.passed
    assert "ratio 1 > 0.2" in verdict.criteria[0].reason


def test_check_fails_when_free_motion_trips_the_observer(slider_hold):
    touchy = preset("slider").replace(v_min=0.5, v_max=10.0)
    free = compare(request(scenario="free-move", config=touchy, duration=3.0))
    verdict = check_tuning(slider_hold, free)
    assert not verdict.criteria[1].passed and "eta dropped" in verdict.criteria[1].reason


def test_simulate_with_check_runs_both_scenarios():
    report = simulate(request(scenario="stiff-move", duration=2.0, check=True))
    assert [c.scenario for c in report.comparisons] == ["stiff-move", "stiff-hold", "free-move"]
    assert report.verdict is not None
    assert report.to_dict()["check"]["passed"] == report.verdict.passed


def test_an_unstable_simulation_names_the_step_and_state():
    req = request(duration=2.0, plant_overrides={"force_limit": float("inf"), "actuator_gain": 4e7})
    with pytest.raises(DataError, match=r"unstable at step \d+ \(t = .* s\): velocity = "):
        simulate(req)


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"plant": "crane"}, "valid plants: slider, iad, section5"),
        ({"scenario": "dance"}, "valid scenarios: free-move, stiff-hold"),
        ({"strategy": "luck"}, "valid strategys: gain, admittance, damping"),
        ({"plant": "section5", "scenario": "free-move"}, "no person in the loop"),
        ({"duration": 0.5}, "at least 1 s"),
        ({"control": False, "check": True}, "drop control$"),
        ({"plant_overrides": {"inertia": -1.0}}, "inertia must be > 0"),
        ({"arm_overrides": {"stiffness": -1.0}}, "stiffness must be >= 0"),
    ],
)
def test_bad_requests_are_config_errors(kw, needle):
    with pytest.raises(ConfigError, match=needle):
        simulate(request(**kw))


@settings(max_examples=20)
@given(amplitude=st.floats(0.0, 0.5), frequency=st.floats(0.05, 0.4))
def test_slow_motion_is_not_vibration(amplitude, frequency):
    """The human band: motion well below 1 Hz leaves (almost) nothing above it."""
    t = np.arange(0.0, 20.0, 0.002)
    v = amplitude * np.sin(2 * np.pi * frequency * t)
    assert np.sqrt(np.mean(high_pass(v, 0.002) ** 2)) <= 0.01 * amplitude + 1e-12


def test_profile_has_the_eta_0_reference_of_figs_9_10():
    config = preset("slider").replace(v_min=5, v_max=15, eta_min=0.0)
    comp = compare(request("section5", "profile", "gain", config=config, duration=5.0))
    assert comp.reference is not None and np.all(comp.reference["eta"] == 0.0)
    # controller 2 throughout (S_r = 0.55, tau = 0.82 s) follows the slow sine less well
    assert np.max(comp.reference["velocity"]) < 0.7 * np.max(comp.uncontrolled["velocity"])
    assert "eta_held_at_0" in comp.to_dict()


def test_plot_has_two_columns_or_one_without_the_controller(slider_hold):
    fig = slider_hold.plot()
    assert len(fig.axes) == 6
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles == [
        "without vibration controller (η = 1)",
        "with vibration controller (gain strategy)",
    ]
    alone = Comparison("stiff-hold", slider_hold.uncontrolled, None)
    assert len(alone.plot().axes) == 3


@pytest.mark.parametrize("plant", ["slider", "iad"])
@pytest.mark.parametrize("delay", [0, 1, 3])
def test_eta_delay_applies_each_eta_that_many_steps_later(plant: str, delay: int) -> None:
    """The eta applied at step k is the observer's of sample k - delay (1 before any)."""
    scenario = "stiff-hold"
    config = preset("slider").replace(v_min=4.0, v_max=8.0)
    req = request(plant, scenario, config=config, duration=1.5, eta_delay=delay)
    run = simulate_run(req, scenario, True)
    seen = control_ratio(run["index"], config.v_min, config.v_max, config.eta_min)
    assert seen.min() < 0.5  # eta does fall
    np.testing.assert_array_equal(run["eta"][:delay], 1.0)
    np.testing.assert_array_equal(run["eta"][delay:], seen[: len(seen) - delay])
