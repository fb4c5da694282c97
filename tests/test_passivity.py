"""The passivity observer (Hannaford & Ryu 2002): formulas, streaming, and the command."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pandas as pd
import pytest
from cli_helpers import STIFF_CSV, assert_clean_error, run
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from vibtool.baselines.passivity import (
    PASSIVITY_COLUMNS,
    passivity_observer,
)
from vibtool.errors import ConfigError, DataError

# f: force on the robot (N), v: handle velocity (m/s), T_s = 0.5 s (binary-exact)
HAND_T = [0.0, 0.5, 1.0, 1.5, 2.0]
HAND_F = [2.0, -1.0, -3.0, 0.5, 4.0]
HAND_V = [1.0, 2.0, 1.0, -2.0, 0.0]
# by hand: p = f v = 2, -2, -3, -1, 0 W; E = 0.5 * running sum = 1, 0, -1.5, -2, -2 J;
# alpha = -E / (T_s v^2): 0 (E > 0), 0 (E = 0), 1.5/(0.5*1) = 3, 2/(0.5*4) = 1,
# 0 (v = 0: no damping can dissipate)
HAND_P = [2.0, -2.0, -3.0, -1.0, 0.0]
HAND_E = [1.0, 0.0, -1.5, -2.0, -2.0]
HAND_ALPHA = [0.0, 0.0, 3.0, 1.0, 0.0]


def test_energy_and_damping_match_a_hand_computed_case():
    r = passivity_observer(HAND_T, HAND_F, HAND_V)
    assert r.sample_period == 0.5
    assert r.power.tolist() == HAND_P
    assert r.energy.tolist() == HAND_E
    assert r.alpha.tolist() == HAND_ALPHA
    assert r.active.tolist() == [False, False, True, True, True]


def test_given_sample_period_is_used_instead_of_the_median_step():
    r = passivity_observer([0.0, 1.0, 3.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0], sample_period=0.25)
    assert r.energy.tolist() == [0.25, 0.5, 0.75]


def test_velocity_floor_turns_damping_off_at_low_speed():
    v = np.array([1e-3, 1e-7, -1e-3])
    f = np.array([-1.0 / (0.002 * 1e-3), 0.0, 0.0])  # E = -1 J throughout
    r = passivity_observer([0.0, 0.002, 0.004], f, v, sample_period=0.002, velocity_floor=1e-6)
    alpha = r.alpha
    assert np.allclose(r.energy, -1.0) and alpha[1] == 0.0
    assert alpha[0] == alpha[2] == pytest.approx(1.0 / (0.002 * 1e-6))


finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@given(
    arrays(np.float64, st.integers(1, 200), elements=finite),
    st.data(),
    st.sampled_from([0.001, 0.002, 0.01, 0.3]),
)
def test_energy_equals_an_exact_sum(force, data, ts):
    n = force.size
    velocity = data.draw(arrays(np.float64, n, elements=finite))
    t = np.arange(n) * ts
    r = passivity_observer(t, force, velocity, sample_period=ts)
    assert np.array_equal(r.power, force * velocity)
    # independent reference: a correctly rounded sum of the products, then scaled
    p = (force * velocity).tolist()
    exact = np.array([math.fsum(p[: k + 1]) * ts for k in range(n)])
    scale = np.cumsum(np.abs(p)) * ts
    assert np.all(np.abs(r.energy - exact) <= 1e-12 * scale + 1e-300)
    # where the controller acts, its damping dissipates exactly the deficit in one sample
    act = r.alpha > 0
    assert np.allclose(r.alpha[act] * velocity[act] ** 2 * ts, -r.energy[act], rtol=1e-12)
    assert np.all(r.alpha[r.energy >= 0] == 0.0)


def test_bad_input_is_refused():
    with pytest.raises(DataError, match="strictly increase"):
        passivity_observer([0.0, 0.0], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(DataError, match="equal length"):
        passivity_observer([0.0, 1.0], [1.0, 1.0], [1.0])
    with pytest.raises(DataError, match="not finite"):
        passivity_observer([0.0, 1.0], [math.nan, 1.0], [1.0, 1.0])
    with pytest.raises(ConfigError):
        passivity_observer([0.0, 1.0], [1.0, 1.0], [1.0, 1.0], sample_period=0.0)


# --------------------------------------------------------------------------- command


def _hand_csv(tmp_path):
    path = tmp_path / "port.csv"
    pd.DataFrame({"time": HAND_T, "force": HAND_F, "velocity": HAND_V}).to_csv(path, index=False)
    return path


def test_analyze_passivity_prints_the_hand_computed_timeline(tmp_path):
    proc = run(
        "analyze",
        _hand_csv(tmp_path),
        "--observer",
        "passivity",
        "--force-column",
        "force",
        "--velocity-column",
        "velocity",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    out = pd.read_csv(io.BytesIO(proc.stdout))
    assert tuple(out.columns) == PASSIVITY_COLUMNS
    assert out["energy"].tolist() == HAND_E
    assert out["alpha"].tolist() == HAND_ALPHA
    assert out["power"].tolist() == HAND_P


def test_analyze_passivity_json_from_stdin_by_position(tmp_path):
    data = _hand_csv(tmp_path).read_bytes()
    proc = run(
        "analyze",
        "-",
        "--observer",
        "passivity",
        "--force-column",
        "2",
        "--velocity-column",
        "3",
        "--format",
        "json",
        input=data,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    rows = json.loads(proc.stdout)
    assert [r["energy"] for r in rows] == HAND_E


def test_analyze_passivity_on_the_stiff_sample_log_matches_the_library(tmp_path):
    out = tmp_path / "po.csv"
    proc = run(
        "analyze",
        STIFF_CSV,
        "--observer",
        "passivity",
        "--force-column",
        "force",
        "--velocity-column",
        "velocity",
        "-o",
        out,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    df = pd.read_csv(STIFF_CSV)
    ref = passivity_observer(df["time"], df["force"], df["velocity"])
    got = pd.read_csv(out)
    assert np.array_equal(got["energy"].to_numpy(), ref.energy)
    # the sample log's stiff buzz is passive at the port, as the paper's Fig. 17
    assert got["energy"].min() > 0


def test_missing_column_names_the_option_and_lists_the_columns(tmp_path):
    proc = run(
        "analyze",
        _hand_csv(tmp_path),
        "--observer",
        "passivity",
        "--force-column",
        "forse",
        "--velocity-column",
        "velocity",
    )
    line = assert_clean_error(proc)
    assert "--force-column" in line and "'time', 'force', 'velocity'" in line
    proc = run(
        "analyze",
        _hand_csv(tmp_path),
        "--observer",
        "passivity",
        "--force-column",
        "force",
        "--velocity-column",
        "speed",
    )
    line = assert_clean_error(proc)
    assert "--velocity-column" in line and "'time', 'force', 'velocity'" in line


def test_passivity_needs_both_columns(tmp_path):
    line = assert_clean_error(
        run("analyze", _hand_csv(tmp_path), "--observer", "passivity", "--force-column", "force")
    )
    assert "--velocity-column" in line


def test_columns_with_different_times_are_refused(tmp_path):
    path = tmp_path / "gap.csv"
    path.write_text("time,force,velocity\n0,1,1\n0.5,,1\n1,1,1\n1.5,1,1\n")
    line = assert_clean_error(
        run(
            "analyze",
            path,
            "--observer",
            "passivity",
            "--nan",
            "drop",
            "--force-column",
            "force",
            "--velocity-column",
            "velocity",
        )
    )
    assert "same times" in line


@pytest.mark.parametrize(
    "extra", [["--stream"], ["--extrema", "x.csv"], ["--plot", "x.png"], ["--fail-above", "1"]]
)
def test_what_the_passivity_observer_does_not_do_is_refused(tmp_path, extra):
    proc = run(
        "analyze",
        _hand_csv(tmp_path),
        "--observer",
        "passivity",
        "--force-column",
        "force",
        "--velocity-column",
        "velocity",
        *extra,
        cwd=tmp_path,
    )
    assert_clean_error(proc)
    assert not (tmp_path / "x.csv").exists() and not (tmp_path / "x.png").exists()


def test_port_columns_without_the_passivity_observer_are_refused(tmp_path):
    line = assert_clean_error(
        run("analyze", _hand_csv(tmp_path), "--signal", "velocity", "--force-column", "force")
    )
    assert "--observer passivity" in line


def test_existing_output_is_not_overwritten_without_force(tmp_path):
    out = tmp_path / "po.csv"
    out.write_text("keep\n")
    args = (
        "analyze",
        _hand_csv(tmp_path),
        "--observer",
        "passivity",
        "--force-column",
        "force",
        "--velocity-column",
        "velocity",
        "-o",
        out,
    )
    assert_clean_error(run(*args))
    assert out.read_text() == "keep\n"
    assert run(*args, "--force").returncode == 0
    assert pd.read_csv(out)["energy"].tolist() == HAND_E


# --------------------------------------------------------------------------- the timeline methods


def test_the_result_has_the_timeline_methods():
    r = passivity_observer(HAND_T, HAND_F, HAND_V)
    frame = r.to_frame()
    assert list(frame.columns) == list(r.columns()) == list(PASSIVITY_COLUMNS)
    for name, column in r.columns().items():
        assert np.array_equal(frame[name].to_numpy(), column), name
    assert r.to_text() == r.to_text("force", "velocity")
    assert r.to_text().startswith("observer      passivity")
