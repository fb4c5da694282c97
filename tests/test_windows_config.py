"""Window sizes and :class:`ObserverConfig`: validation, TOML/JSON round trips, presets."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vibtool import ConfigError, DataError, ObserverConfig, load_config, preset
from vibtool.observer.config import (
    FIELD_NAMES,
    LIMIT_UNITS,
    PRESETS,
    config_from_mapping,
    config_to_json,
    config_to_toml,
)
from vibtool.observer.windows import sample_period, window_sizes

BASE = {"wide_window": 0.25, "narrow_window": 0.03}


# -- window sizes ------------------------------------------------------------------
def test_sample_period_is_the_median_step():
    assert sample_period([0.0, 1.0, 2.0, 10.0, 11.0]) == 1.0
    assert sample_period([0.0, 0.002]) == 0.002
    with pytest.raises(DataError):
        sample_period([0.0])
    with pytest.raises(DataError):
        sample_period([0.0, 0.0, 0.0, 1.0])


def test_window_sizes_properties():
    win = window_sizes(0.25, 0.03, 0.002)
    assert win.narrow == 2 * win.half_narrow + 1
    assert win.sample_period == 0.002


def test_window_sizes_errors():
    with pytest.raises(ConfigError, match="sample period"):
        window_sizes(0.25, 0.03, 0.0)
    with pytest.raises(ConfigError, match="wide window"):  # w = 1 <= h = 1
        window_sizes(1.0, 1.0, 1.0)


# -- validation -----------------------------------------------------------------
@pytest.mark.parametrize(
    "changes",
    [
        {"v_min": 30.0, "v_max": 30.0},
        {"v_min": 31.0, "v_max": 30.0},
        {"rise_limit": -1.0},
        {"fall_limit": -1e-12},
        {"wide_window": 0.03},  # equal to the narrow window
        {"wide_window": 0.01},
        {"narrow_window": 0.0},
        {"narrow_window": -0.03},
        {"wide_window": -1.0, "narrow_window": -2.0},
        {"scale": 0.0},
        {"scale": -20.0},
        {"saturation": 0.0},
        {"saturation": -5.0},
        {"eta_min": -0.01},
        {"eta_min": 1.5},
        {"scale": "20"},
        {"v_min": True},
        {"rise_limit": [1.0]},
        {"min_amplitude": -1.0},
        {"min_amplitude": -5e-324},
        {"min_amplitude": None},  # not optional: 0 is "off"
        {"min_amplitude": "0.1"},
    ],
)
def test_invalid_configs(changes):
    with pytest.raises(ConfigError):
        ObserverConfig(**{**BASE, **changes})


@pytest.mark.parametrize("name", FIELD_NAMES)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_is_rejected(name, value):
    with pytest.raises(ConfigError, match=name):
        ObserverConfig(**{**BASE, name: value})


def test_valid_edge_values():
    cfg = ObserverConfig(**BASE, rise_limit=0.0, fall_limit=0.0, eta_min=0.0)
    assert cfg.rise_limit == 0.0 and cfg.fall_limit == 0.0
    assert ObserverConfig(**BASE, eta_min=1.0).eta_min == 1.0
    cfg = ObserverConfig(wide_window=1, narrow_window=0.5, scale=3)  # ints become floats
    assert type(cfg.wide_window) is float and type(cfg.scale) is float


def test_config_is_frozen_and_replace_validates():
    cfg = ObserverConfig(**BASE)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.scale = 3.0  # type: ignore[misc]
    with pytest.raises(ConfigError):
        cfg.replace(v_min=40.0)
    assert cfg.replace(scale=None) == cfg  # None leaves the field as it is


# -- TOML / JSON round trips ------------------------------------------------------------
positive = st.floats(
    min_value=0.0, exclude_min=True, allow_infinity=False, allow_nan=False, allow_subnormal=True
)
non_negative = st.floats(min_value=0.0, allow_infinity=False, allow_nan=False, allow_subnormal=True)
finite = st.floats(allow_infinity=False, allow_nan=False, allow_subnormal=True)


@st.composite
def configs(draw) -> ObserverConfig:
    narrow = draw(positive.filter(lambda x: x < 1e300))
    wide = draw(st.floats(min_value=narrow, exclude_min=True, allow_infinity=False))
    v_min = draw(finite.filter(lambda x: abs(x) < 1e300))
    v_max = draw(st.floats(min_value=v_min, exclude_min=True, allow_infinity=False))
    return ObserverConfig(
        wide_window=wide,
        narrow_window=narrow,
        scale=draw(positive),
        rise_limit=draw(st.none() | non_negative),
        fall_limit=draw(st.none() | non_negative),
        saturation=draw(st.none() | positive),
        v_min=v_min,
        v_max=v_max,
        eta_min=draw(st.floats(0.0, 1.0, allow_subnormal=True)),
        min_amplitude=draw(st.just(0.0) | non_negative),
        limit_unit=draw(st.sampled_from(LIMIT_UNITS)),
    )


def assert_same_bits(a: ObserverConfig, b: ObserverConfig) -> None:
    assert a == b
    for name in FIELD_NAMES:
        x, y = getattr(a, name), getattr(b, name)
        if x is None or isinstance(x, str):
            assert y == x, name
        else:  # == would let 0.0 and -0.0 pass
            assert np.float64(x).tobytes() == np.float64(y).tobytes(), (name, x, y)


@given(cfg=configs())
def test_toml_round_trip_is_exact(cfg, tmp_path_factory):
    path = tmp_path_factory.mktemp("cfg") / "observer.toml"
    path.write_text(config_to_toml(cfg), encoding="utf-8")
    assert_same_bits(load_config(path), cfg)


@given(cfg=configs())
def test_json_round_trip_is_exact(cfg, tmp_path_factory):
    path = tmp_path_factory.mktemp("cfg") / "observer.json"
    path.write_text(config_to_json(cfg), encoding="utf-8")
    assert_same_bits(load_config(path), cfg)


def test_informational_tables_are_skipped(tmp_path):
    cfg = preset("slider")
    text = config_to_toml(cfg, {"samples": {"h": 8, "w": 125}, "report": {"note": "tuned"}})
    assert "[samples]" in text and "[report]" in text
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    assert load_config(path) == cfg


def test_omitted_optional_keys_mean_off(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("wide_window = 0.25\nnarrow_window = 0.03\n", encoding="utf-8")
    cfg = load_config(path)
    assert cfg.rise_limit is None and cfg.fall_limit is None and cfg.saturation is None
    assert "rise_limit" not in config_to_toml(cfg)


def test_min_amplitude_validation_and_default():
    assert ObserverConfig(**BASE).min_amplitude == 0.0  # off: the paper's observer
    # the newest fields last, so positional use is unchanged
    assert FIELD_NAMES[-2:] == ("min_amplitude", "limit_unit")
    with pytest.raises(ConfigError, match=r"min_amplitude must be >= 0 signal units.*-0\.1"):
        ObserverConfig(**BASE, min_amplitude=-0.1)
    cfg = ObserverConfig(**BASE, min_amplitude=-0.0)  # accepted, stored as +0.0
    assert math.copysign(1.0, cfg.min_amplitude) == 1.0
    assert type(ObserverConfig(**BASE, min_amplitude=1).min_amplitude) is float
    assert preset("slider").replace(min_amplitude=0.02).min_amplitude == 0.02


def test_min_amplitude_in_files(tmp_path):
    """Off (0) is not written, so paper-semantics files are as before and load in older
    versions; a deadband is written and read back; a file without the key means 0."""
    cfg = preset("slider")
    assert "min_amplitude" not in config_to_toml(cfg)
    assert "min_amplitude" not in config_to_json(cfg)
    assert cfg.to_dict()["min_amplitude"] == 0.0  # the full record still has it
    on = cfg.replace(min_amplitude=0.015)
    assert "min_amplitude = 0.015\n" in config_to_toml(on)
    for name, text in (("c.toml", config_to_toml(on)), ("c.json", config_to_json(on))):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        assert load_config(path) == on
    path = tmp_path / "neg.toml"
    path.write_text(
        "wide_window = 0.25\nnarrow_window = 0.03\nmin_amplitude = -1.0\n", encoding="utf-8"
    )
    with pytest.raises(ConfigError, match="min_amplitude"):
        load_config(path)


def test_unknown_key_lists_valid_keys(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(
        "wide_window = 0.25\nnarrow_window = 0.03\nrise_limt = 12.5\n", encoding="utf-8"
    )
    with pytest.raises(ConfigError) as info:
        load_config(path)
    msg = str(info.value)
    assert "rise_limt" in msg
    for name in FIELD_NAMES:
        assert name in msg
    with pytest.raises(ConfigError, match="valid keys"):
        config_from_mapping({**BASE, "Scale": 20.0})


def test_load_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("wide_window = = 1\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid"):
        load_config(bad)
    short = tmp_path / "short.toml"
    short.write_text("wide_window = 0.25\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="narrow_window"):
        load_config(short)
    invalid = tmp_path / "invalid.toml"
    invalid.write_text("wide_window = 0.25\nnarrow_window = 0.03\nv_min = 40.0\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="v_min"):
        load_config(invalid)


# -- presets ------------------------------------------------------------------------
def test_slider_preset_matches_section_7_1():
    # T_w 0.25 s, T_n 0.03 s, L_r 12.5 /s, L_f 0.5 /s, eta_min 0.02, V_min 17, V_max 34, lambda 20
    assert preset("slider") == ObserverConfig(
        wide_window=0.25,
        narrow_window=0.03,
        scale=20.0,
        rise_limit=12.5,
        fall_limit=0.5,
        saturation=None,
        v_min=17.0,
        v_max=34.0,
        eta_min=0.02,
    )


def test_iad_preset_matches_section_7_2():
    # T_w 1 s, T_n 0.25 s, L_r 12.5 /s, L_f 0.5 /s, eta_min 0.02, V_min 3, V_max 20, lambda 20
    assert preset("iad") == ObserverConfig(
        wide_window=1.0,
        narrow_window=0.25,
        scale=20.0,
        rise_limit=12.5,
        fall_limit=0.5,
        saturation=None,
        v_min=3.0,
        v_max=20.0,
        eta_min=0.02,
    )


def test_unknown_preset_lists_valid_ones():
    with pytest.raises(ConfigError) as info:
        preset("robot")
    assert all(name in str(info.value) for name in PRESETS)
