"""The observer says when it cannot see a log: too slow a rate, a wrong scale, too little data."""

from __future__ import annotations

import math
import shlex

import numpy as np
import pytest
from cli_helpers import run
from hypothesis import given
from hypothesis import strategies as st

from vibtool.errors import ConfigError
from vibtool.observer.config import PRESETS, load_config
from vibtool.observer.offline import observe
from vibtool.observer.windows import check_rate, fitting_band, watched_band
from vibtool.series.request import SignalRequest
from vibtool.tuning.table1 import table1


@given(
    rate=st.floats(4.0, 5000.0),
    f_low=st.floats(0.05, 20.0),
    octaves=st.floats(1.0, 8.0),
)
def test_a_tuning_is_refused_exactly_when_its_band_reaches_nyquist(rate, f_low, octaves):
    config = table1(f_low, f_low * 2**octaves)
    _, f_high = watched_band(config)
    assert math.isclose(f_high, f_low * 2**octaves)
    if f_high < rate / 2 and config.narrow_window >= 1 / rate:
        check_rate(config, 1 / rate)
    else:
        with pytest.raises(ConfigError, match="vibtool tune --fl"):
            check_rate(config, 1 / rate)


@given(rate=st.floats(2.0, 200.0), name=st.sampled_from(sorted(PRESETS)))
def test_the_suggested_band_fits_the_log_it_was_suggested_for(rate, name):
    f_low, f_high = fitting_band(PRESETS[name], 1 / rate)
    assert 0 < f_low < f_high <= rate / 4
    check_rate(table1(f_low, f_high), 1 / rate)


def test_the_advice_for_a_slow_log_is_a_command_that_runs_and_fits(tmp_path):
    rate = 1 / 0.036000000000001364  # the nav2 odometry's rate, as its stamps give it
    with pytest.raises(ConfigError) as caught:
        check_rate(PRESETS["slider"], 1 / rate)
    message = str(caught.value)
    assert "27.78 Hz" in message and "Nyquist 13.89 Hz" in message, message
    assert "0.036000000000001364" not in message
    command = message.split("tuning that fits the log: ")[1].split(", then")[0]
    words = shlex.split(command)
    assert words[:2] == ["vibtool", "tune"]
    words[words.index("-o") + 1] = str(tmp_path / "tuning.toml")
    done = run(*words[1:])
    assert done.returncode == 0, done.stderr
    check_rate(load_config(tmp_path / "tuning.toml"), 1 / rate)


def _summary(t, y, config, **kwargs):
    return observe(t, y, config, signal_name=kwargs.pop("signal", "value")).summary(**kwargs)


def test_a_log_shorter_than_the_wide_window_is_not_judged():
    config = PRESETS["iad"]
    t = np.arange(200) / 500.0  # 0.4 s, T_w = 1 s
    y = np.sin(2 * np.pi * 5 * t)
    found = _summary(t, y, config)
    assert not found.judged and not found.eta_spans
    assert "shorter than the wide window" in found.caveats[0]
    assert "not judged: value: the log lasts 0.398 s" in found.to_text()
    assert "eta < 1       never" not in found.to_text()


def test_a_constant_signal_is_not_judged():
    config = PRESETS["slider"]
    t = np.arange(2000) / 500.0
    y = np.full_like(t, 0.25)
    found = _summary(t, y, config)
    assert not found.judged
    assert found.caveats == (
        "value: the signal is constant (0.25 throughout): there is nothing to observe",
    )


@given(gain=st.floats(1e3, 1e6))
def test_a_signal_in_other_units_is_held_above_v_max_and_said_so(gain):
    # the same small vibration, in units a thousand times or more smaller than the preset's
    config = PRESETS["slider"]
    rng = np.random.default_rng(1)
    t = np.arange(3000) / 1000.0
    y = gain * (0.001 * rng.standard_normal(t.size) + 0.01 * np.sin(2 * np.pi * 4 * t))
    words = SignalRequest().command("my log.csv")  # the log as a command names it
    found = _summary(t, y, config, unit="N", signal="Fz", source=words)
    assert found.judged and len(found.caveats) == 1
    assert "other units than the tuning's (the log says N)" in found.caveats[0]
    assert "vibtool tune --from 'my log.csv' --signal Fz" in found.caveats[0]


def test_a_burst_is_not_a_wrong_scale():
    config = PRESETS["slider"]
    t = np.arange(5000) / 500.0
    y = np.where((t > 4) & (t < 5.5), 0.5 * np.sin(2 * np.pi * 12 * t), 0.0)
    y = y + 1e-6 * np.sin(2 * np.pi * 0.3 * t)
    found = _summary(t, y, config)
    assert found.caveats == () and found.judged and found.eta_spans
