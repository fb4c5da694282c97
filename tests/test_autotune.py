"""Tuning from a log (``vibtool.tuning``): bands, remedies, thresholds, errors, output."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

from vibtool import observe, preset
from vibtool.errors import DataError, InputError
from vibtool.observer.config import config_from_mapping
from vibtool.series.segments import Segment, parse_segment
from vibtool.simulation.engine import simulate_run
from vibtool.simulation.report import high_pass
from vibtool.simulation.request import SimulationRequest
from vibtool.tuning.fromlog import survey_signal, tune_from_logs
from vibtool.tuning.plot import plot_log_tuning, plot_survey
from vibtool.tuning.result import LogTuning
from vibtool.tuning.search import REQUIRED_SEPARATION

RATE = 500.0


def tune_from_signal(t, y, calm, vibrating, **kwargs) -> LogTuning:
    """One log's samples tuned as ``tune --from`` tunes a log."""
    return tune_from_logs([("", t, y, (*calm, *vibrating), None)], **kwargs)


def synthetic(
    *,
    calm_s: float = 20.0,
    vib_s: float = 10.0,
    f_vib: float = 20.0,
    amp: float = 0.01,
    noise: float = 1e-4,
    hum: float = 0.0,
    f_hum: float = 30.0,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Human motion (0.4 and 1.1 Hz) and sensor noise; a sine at ``f_vib`` after ``calm_s``."""
    rng = np.random.default_rng(seed)
    t = np.arange(int((calm_s + vib_s) * RATE)) / RATE
    human = 0.05 * np.sin(2 * np.pi * 0.4 * t) + 0.03 * np.sin(2 * np.pi * 1.1 * t + 1.0)
    vibration = np.where(t >= calm_s, amp * np.sin(2 * np.pi * f_vib * (t - calm_s)), 0.0)
    disturbance = hum * np.sin(2 * np.pi * f_hum * t)
    return t, human + vibration + disturbance + noise * rng.standard_normal(t.size)


def segs(kind: str, *texts: str) -> list[Segment]:
    return [parse_segment(text, kind) for text in texts]


def tune_synthetic(**kwargs) -> LogTuning:
    t, y = synthetic(**kwargs)
    calm_s = kwargs.get("calm_s", 20.0)
    end = calm_s + kwargs.get("vib_s", 10.0)
    return tune_from_signal(
        t, y, segs("calm", f"0:{calm_s:g}"), segs("vibrating", f"{calm_s:g}:{end:g}")
    )


def assert_separates(result: LogTuning, t: np.ndarray, y: np.ndarray) -> None:
    """One pass of the tuning over the whole log: calm stays at eta = 1 once a burst's
    window and recovery have passed, and eta < 1 for most of each vibrating segment."""
    cfg = result.tuning.config
    run = observe(t, y, cfg, sample_period=1 / RATE)
    since = t - t[0]
    grace = cfg.wide_window + (cfg.saturation - cfg.v_min) / cfg.fall_limit
    for seg in result.segments:
        inside = (since >= seg.start) & (since <= seg.end)
        if seg.kind == "calm":
            before = [v.end for v in result.segments if v.kind != "calm" and v.end <= seg.start]
            settled = inside & (since >= max(before, default=-np.inf) + grace)
            assert run.eta[settled].min() == 1.0, seg
        else:
            assert np.mean(run.eta[inside] < 1.0) >= 0.5, seg
    # nan when no span of eta < 1 ended (the vibration lasts to the end of the log)
    assert not run.summary().worst_recovery_s > result.recovery_s + 1 / RATE


# --------------------------------------------------------------------------- the band


@pytest.mark.parametrize("f_vib", [8.0, 20.0, 41.3])
def test_f_high_is_recovered_within_the_spectral_resolution(f_vib):
    r = tune_synthetic(f_vib=f_vib)
    assert r.ok, r.problem
    res = r.calm_spectrum.resolution_hz
    assert abs(r.bands.f_high_hz - f_vib) <= res
    assert r.bands.f_low_hz <= f_vib <= r.bands.f_high_hz
    assert abs(r.bands.peak_hz - f_vib) <= res
    assert r.bands.human_top_hz < 2.0
    # Table 1 is applied to the measured band
    assert r.table1.config.wide_window == pytest.approx(3 / r.bands.f_low_hz)
    # to six significant digits, as the tuning file carries it
    assert r.tuning.config.wide_window == pytest.approx(r.table1.config.wide_window, rel=1e-6)


def _stiff_then_free(seed: int = 0) -> tuple[np.ndarray, np.ndarray, float]:
    """A simulated log: 10 s of free motion, then 10 s of a stiff hold without control."""
    request = SimulationRequest("slider", "stiff-hold", "gain", preset("slider"), seed=seed)
    free = simulate_run(request, "free-move", controlled=False)
    stiff = simulate_run(request, "stiff-hold", controlled=False)
    t_free = free["time"]
    t = np.concatenate([t_free, stiff["time"] + t_free[-1] + 0.002])
    y = np.concatenate([free["measured_velocity"], stiff["measured_velocity"]])
    # the known vibration frequency: zero crossings of the stiff hold's vibration
    hp = high_pass(stiff["measured_velocity"], 0.002)[1000:]
    crossings = np.count_nonzero(np.diff(np.signbit(hp)))
    return t, y, crossings / 2 / (hp.size * 0.002)


def test_simulated_stiff_hold_band_is_recovered():
    t, y, f_true = _stiff_then_free()
    assert 19 < f_true < 24  # docs/simulate.md: the slider's stiff hold vibrates near 21.7 Hz
    r = tune_from_signal(t, y, segs("calm", "0:10"), segs("vibrating", "11:20"))
    assert r.ok, r.problem
    res = r.calm_spectrum.resolution_hz
    assert abs(r.bands.f_high_hz - f_true) <= res
    assert r.bands.f_low_hz - res <= f_true <= r.bands.f_high_hz + res
    assert_separates(r, t, y)
    assert all(d is not None and d < 2.0 for d in r.verification.delays_s)


# --------------------------------------------------------------------------- remedies


def test_clean_signal_keeps_table_1_narrow_window():
    t, y = synthetic()
    r = tune_from_signal(t, y, segs("calm", "0:20"), segs("vibrating", "20:30"))
    assert r.remedy == "table1"
    assert r.tuning.config.narrow_window == pytest.approx(r.table1.config.narrow_window, rel=1e-6)
    assert r.tuning.config.min_amplitude == 0.0
    assert r.chosen.separation >= REQUIRED_SEPARATION
    assert_separates(r, t, y)


def test_white_noise_is_answered_with_a_deadband():
    t, y = synthetic(noise=1e-3)
    r = tune_from_signal(t, y, segs("calm", "0:20"), segs("vibrating", "20:30"))
    assert dict(r.separations)["table1"] < REQUIRED_SEPARATION  # Table 1's T_n lets noise through
    assert r.remedy in ("deadband", "both") and r.tuning.config.min_amplitude > 0
    cfg = r.tuning.config
    assert 0 < cfg.min_amplitude < 2 * 0.01  # below the vibration's peak-to-peak
    # a narrow window kept, or lengthened with the deadband when that separates better
    assert cfg.narrow_window >= r.table1.config.narrow_window * (1 - 1e-6)
    assert (r.remedy == "both") == (cfg.narrow_window > r.table1.config.narrow_window * 1.001)
    assert any("min_amplitude" in c for c in r.changes)
    assert_separates(r, t, y)


def test_a_hum_faster_than_the_band_is_answered_with_a_longer_narrow_window():
    # a 30 Hz disturbance on every segment: its extrema pass Table 1's window for a
    # 10 Hz band, and a deadband would have to eat most of the vibration to stop them
    t, y = synthetic(f_vib=10.0, hum=0.006, f_hum=30.0)
    r = tune_from_signal(t, y, segs("calm", "0:20"), segs("vibrating", "20:30"))
    assert r.remedy == "narrow"
    assert dict(r.separations)["narrow"] > dict(r.separations).get("deadband", 0.0)
    assert r.tuning.config.narrow_window > r.table1.config.narrow_window
    # never longer than one period of f_h (the paper's eq. 3 asks for half a period)
    assert r.tuning.config.narrow_window <= 1 / r.bands.f_high_hz + 1e-12
    assert any(c.startswith("narrow_window") for c in r.changes)
    assert_separates(r, t, y)


def test_thresholds_keep_their_margins():
    r = tune_synthetic(noise=3e-4)
    cfg, c = r.tuning.config, r.chosen
    assert cfg.v_min >= 1.25 * c.calm_high
    assert cfg.v_max <= c.vibrating_typical / 1.25
    assert cfg.v_max >= 1.5 * cfg.v_min
    calm_margin, vib_margin = r.margins()
    assert calm_margin >= 1.25 and vib_margin >= 1.25
    # the index rises to V_max within a wide window, saturates one ramp above it, and falls
    # from there to V_min within the recovery
    assert cfg.rise_limit >= cfg.v_max / cfg.wide_window
    assert cfg.saturation == pytest.approx(2 * cfg.v_max - cfg.v_min, rel=1e-6)
    assert (cfg.saturation - cfg.v_min) / cfg.fall_limit == pytest.approx(r.recovery_s, rel=1e-5)


# --------------------------------------------------------------------------- inseparable


def test_segments_without_vibration_give_no_tuning():
    t, y = synthetic(amp=0.0)
    r = tune_from_signal(t, y, segs("calm", "0:15"), segs("vibrating", "15:30"))
    assert not r.ok and r.tuning is None
    assert "no vibration band" in r.problem


def test_vibration_drowned_in_noise_gives_no_tuning():
    t, y = synthetic(amp=0.005, noise=2e-3)
    r = tune_from_signal(t, y, segs("calm", "0:20"), segs("vibrating", "20:30"))
    assert r.bands is not None  # the spectrum sees it ...
    assert not r.ok  # ... but the index cannot tell the segments apart, or not without alarms
    assert "cannot be separated" in r.problem or "eta < 1 on calm" in r.problem
    assert [s.label for s in r.segments if s.kind == "calm"] == ["0:20"]


# --------------------------------------------------------------------------- segments


@pytest.mark.parametrize("text", ["", "3", "a:b", "1-2", "1:2:3", "nan:2", "inf:2"])
def test_unparseable_segments(text):
    with pytest.raises(InputError, match="T0:T1|finite"):
        parse_segment(text, "calm")


@pytest.mark.parametrize(("text", "needle"), [("5:3", "before"), ("2:2", "before")])
def test_bad_segment_bounds(text, needle):
    with pytest.raises(InputError, match=needle):
        parse_segment(text, "vibrating")


def test_segment_parsing():
    seg = parse_segment(" 2.5 : 8 ", "calm")
    assert (seg.start, seg.end, seg.kind, seg.label, seg.duration) == (
        2.5,
        8.0,
        "calm",
        "2.5:8",
        5.5,
    )
    assert parse_segment("1e-1:.5", "calm").end == 0.5


@pytest.mark.parametrize(
    ("calm", "vib", "error", "needle"),
    [
        (["0:20"], ["20:31"], InputError, "ends after the log"),
        (["0:21"], ["20:30"], InputError, "overlap"),
        (["0:5", "4:10"], ["20:30"], InputError, "overlap"),
        (["0:20"], ["20:20.05"], DataError, "samples"),
        (["0:20"], ["20:20.2"], DataError, "at least 0.25 s"),
        ([], ["20:30"], InputError, "at least one"),
    ],
)
def test_bad_segments_are_errors(calm, vib, error, needle):
    t, y = synthetic()
    with pytest.raises(error, match=needle):
        tune_from_signal(t, y, segs("calm", *calm), segs("vibrating", *vib))


def test_a_segment_may_end_at_the_nominal_end_of_the_log():
    t, y = synthetic()  # 15000 samples: the last is at 29.998 s
    assert tune_from_signal(t, y, segs("calm", "0:20"), segs("vibrating", "20:30")).ok


def test_several_segments_of_each_kind():
    t, y = synthetic(calm_s=20.0, vib_s=10.0)
    r = tune_from_signal(
        t, y, segs("calm", "0:9", "10:19.5"), segs("vibrating", "20.5:25", "25:30")
    )
    assert r.ok
    assert len(r.verification.delays_s) == 2
    assert r.report_items()["calm_segments"] == "0:9 10:19.5"
    assert_separates(r, t, y)


# --------------------------------------------------------------------------- output


def test_tuning_file_reads_back_with_its_report():
    r = tune_synthetic(noise=1e-3)
    data = tomllib.loads(r.tuning.to_toml())
    assert config_from_mapping(data) == r.tuning.config
    report = data["report"]
    assert report["remedy"] in ("deadband", "both")
    assert report["f_high_hz"] == pytest.approx(r.bands.f_high_hz, rel=1e-6)  # six digits
    assert report["detection_delay_s"] > 0
    assert "min_amplitude" in report["changes"]
    assert data["samples"]["half_narrow"] == r.tuning.windows.half_narrow
    js = json.loads(r.tuning.to_json())
    assert config_from_mapping(js) == r.tuning.config
    assert js["report"]["remedy"] == report["remedy"]


def test_report_text_names_the_choice_and_the_delay():
    text = tune_synthetic(noise=1e-3).to_text()
    assert "deadband" in text
    assert "one pass over the whole log" in text and "changed from Table 1" in text
    assert "vibrating 20:30: eta < 1 for" in text


def test_survey_finds_the_band_and_segments():
    t, y = synthetic()
    s = survey_signal(t, y)
    assert s.band is not None and s.band[0] <= 20.0 <= s.band[1]
    assert s.peaks and abs(s.peaks[0].frequency_hz - 20.0) <= s.spectrum.resolution_hz
    assert s.calm and all(x.end <= 20.0 for x in s.calm)
    assert s.vibrating and all(x.start >= 20.0 - s.frame_s / 2 for x in s.vibrating)
    text = s.to_text("log.csv")
    options = [f"--calm {x.label}" for x in s.calm] + [
        f"--vibrating {x.label}" for x in s.vibrating
    ]
    assert " ".join(options) in text


def test_survey_of_pure_noise_suggests_nothing():
    rng = np.random.default_rng(1)
    t = np.arange(5000) / RATE
    s = survey_signal(t, 1e-3 * rng.standard_normal(t.size))
    assert s.band is None and not s.vibrating
    assert "T2:T3" in s.to_text()


def test_figures():
    r = tune_synthetic(noise=1e-3)
    fig = plot_log_tuning(r)
    assert len(fig.axes) == 2
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert any(label.startswith("V_min") for label in labels)
    t, y = synthetic()
    assert len(plot_survey(survey_signal(t, y)).axes) == 1
