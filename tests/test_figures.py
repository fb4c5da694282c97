"""Figures people can publish: each kind written, read back with matplotlib's image reader, checked.

Every figure vibtool draws (``analyze --plot``, with ``--no-extrema`` and
``--start/--end``, several signals in one figure, ``tune --from ... --plot``
with segments and without, ``simulate --plot``, the two baselines' figures) is
written to a PNG and opened with :func:`matplotlib.image.imread`: its size is
``FIGSIZE × DPI`` pixels, it has ink and many colours, and the time with
``eta < 1`` (or the baseline's alarm) is tinted where the run says, on every
panel, read off the pixels at the place the axes put that time. Axis labels
carry units (the real Tecnalia log names them: ``objectLeftFz (N)``), the
legends do not cover any axes, and extrema markers are thinned where they would
pile up (a property test of the thinning itself).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from bag_helpers import realdata
from cli_helpers import STIFF_CSV, run
from hypothesis import given
from hypothesis import strategies as st
from matplotlib.colors import to_rgb
from matplotlib.image import imread
from matplotlib.transforms import Bbox

import vibtool
from vibtool.cli.analyze import analyze as analyze_command
from vibtool.errors import ConfigError
from vibtool.outputs.plotting import (
    DPI,
    FIGSIZE,
    SHADE_ALPHA,
    SHADE_COLOR,
    FigureOptions,
    index_unit,
    plot_result,
    squared,
    thin_points,
    true_spans,
)
from vibtool.series.units import unit_of_column, without_unit
from vibtool.simulation.engine import simulate
from vibtool.simulation.request import SimulationRequest
from vibtool.tuning.fromlog import tune_from_log
from vibtool.tuning.plot import REACH, frequency_range
from vibtool.tuning.result import LogSurvey, LogTuning

TECNALIA = "tecnalia-force/Trial_3.csv"  # GPL: only in ../shared (realdata skips without it)
PANDA = "panda-comanip/symbol17_rec2.csv"
#: ``analyze`` has the figure's options (cli/options.py, wired in cli/analyze.py).
WIRED = {"no_extrema", "start", "end"} <= {p.name for p in analyze_command.params}
needs_wiring = pytest.mark.skipif(not WIRED, reason="analyze has no --no-extrema/--start/--end")
SHADE = 1.0 - SHADE_ALPHA * (1.0 - np.array(to_rgb(SHADE_COLOR)))  # the tint over white


def _pixels(figsize: tuple[float, float]) -> tuple[int, int]:
    return round(figsize[0] * DPI), round(figsize[1] * DPI)


def _image(path, figsize: tuple[float, float] = FIGSIZE) -> np.ndarray:
    """The PNG's RGB pixels, checked: its size, ink on paper and many colours."""
    rgb = imread(path)[..., :3]
    width, height = _pixels(figsize)
    assert rgb.shape[:2] == (height, width)
    flat = rgb.reshape(-1, 3)
    assert flat.min() < 0.2 and flat.max() > 0.9  # not a blank page
    assert len(np.unique((flat * 255).round() @ [65536, 256, 1])) > 50
    return rgb


def _share(rgb: np.ndarray, colour: np.ndarray, tol: float = 0.012) -> float:
    """The share of pixels of ``colour``."""
    return float(np.mean(np.all(np.abs(rgb - colour) < tol, axis=-1)))


def _columns(rgb: np.ndarray, ax, times: np.ndarray) -> np.ndarray:
    """The median colour of the axes' pixel column at each time (after the figure was drawn)."""
    height = rgb.shape[0]
    box = ax.get_window_extent()
    top, bottom = int(height - box.y1) + 3, int(height - box.y0) - 3
    xs = ax.transData.transform(np.column_stack((times, np.zeros_like(times))))[:, 0]
    return np.array([np.median(rgb[top:bottom, int(round(x))], axis=0) for x in xs])


def _tinted_where(rgb: np.ndarray, axes, spans: np.ndarray, span: tuple[float, float], tint):
    """Assert each panel is tinted inside the longest span and not in the longest gap."""
    spans = spans[np.argsort(spans[:, 0] - spans[:, 1])]  # longest first
    inside = np.linspace(*spans[0], 9)[1:-1]
    edges = np.concatenate(([span[0]], spans.ravel(), [span[1]])).reshape(-1, 2)
    gap = edges[np.argmax(edges[:, 1] - edges[:, 0])]
    outside = np.linspace(*gap, 9)[1:-1]
    for ax in axes:
        # most columns, not all: a vertical grid line may cross one
        assert np.mean(np.all(np.abs(_columns(rgb, ax, inside) - tint) < 0.02, axis=1)) >= 0.7
        assert np.mean(np.any(np.abs(_columns(rgb, ax, outside) - tint) > 0.02, axis=1)) >= 0.7


def _legends_off_data(fig) -> None:
    """No legend overlaps any panel, and every legend lies inside the figure (once drawn)."""
    boxes = [ax.get_window_extent() for ax in fig.axes]
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for legend in legends:
        lb = legend.get_window_extent()
        for box in boxes:
            overlap = Bbox.intersection(lb, box)
            assert overlap is None or overlap.width * overlap.height < 1.0
        assert fig.bbox.x0 <= lb.x0 and lb.x1 <= fig.bbox.x1 + 1
        assert fig.bbox.y0 <= lb.y0 and lb.y1 <= fig.bbox.y1 + 1


def _stiff() -> vibtool.ObserverResult:
    frame = pd.read_csv(STIFF_CSV)
    return vibtool.observe(
        frame["time"].to_numpy(),
        frame["velocity"].to_numpy(),
        vibtool.preset("slider"),
        signal_name="velocity",
    )


def _tecnalia(columns: list[str]) -> list[vibtool.ObserverResult]:
    config = vibtool.tune_bands(2.0, 15.0).config
    out = []
    for column in columns:
        s = vibtool.read_signal(realdata(TECNALIA), vibtool.SignalRequest(signal=column))
        out.append(vibtool.observe(s.time, s.value, config, signal_name=s.name))
    return out


def _markers(ax) -> dict[str, int]:
    return {
        line.get_marker(): len(line.get_xdata())
        for line in ax.get_lines()
        if line.get_linestyle() == "None" and line.get_marker() in ("^", "v")
    }


# --- analyze -------------------------------------------------------------------------------


def test_analyze_figure_shades_every_panel_where_the_summary_says(tmp_path):
    png = tmp_path / "stiff.png"
    proc = run(
        "analyze", STIFF_CSV, "--signal", "velocity", "--plot", png, "-o", tmp_path / "t.csv"
    )
    assert proc.returncode == 0, proc.stderr.decode()
    r = _stiff()
    spans = true_spans(r.time, r.eta < 1.0)
    np.testing.assert_array_equal(spans, np.array(r.summary().eta_spans))  # the summary's spans
    path = tmp_path / "library.png"
    fig = plot_result(r, path)
    rgb = _image(path)
    np.testing.assert_array_equal(_image(png), rgb)  # the command draws what the library does
    _tinted_where(rgb, fig.axes, spans, (0.0, float(r.time[-1])), SHADE)
    sig, idx, eta = fig.axes
    assert sig.get_ylabel() == "velocity (signal units)"  # the CSV does not say
    assert idx.get_ylabel() == "index (index units)"
    assert eta.get_ylabel() == "η (dimensionless)"
    assert eta.get_xlabel() == "time (s)"
    _legends_off_data(fig)
    fig = plot_result(r, signal_unit="m/s")
    assert [ax.get_ylabel() for ax in fig.axes[:2]] == ["velocity (m/s)", "index (m/s²)"]


def test_zoom_and_no_extrema_in_the_library(tmp_path):
    r = _stiff()
    path = tmp_path / "zoom.svg"
    fig = plot_result(r, path, options=FigureOptions(extrema=False, start=3.0, end=6.0))
    assert path.read_text().lstrip().startswith("<?xml")
    for ax in fig.axes:
        assert ax.get_xlim() == (3.0, 6.0)
        assert not _markers(ax)
        for line in ax.get_lines():
            x = np.asarray(line.get_xdata(), dtype=float)
            if x.size > 2:  # data, not a threshold line
                assert x.min() >= 3.0 - r.sample_period and x.max() <= 6.0 + r.sample_period
    # with extrema, the legend counts those inside the window only
    fig = plot_result(r, options=FigureOptions(start=3.0, end=6.0))
    inside = (r.time >= 3.0) & (r.time <= 6.0)
    counts = _markers(fig.axes[0])
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert f"maxima ({np.count_nonzero(r.kind[inside] == 1)}" in " ".join(labels)
    assert counts["^"] <= np.count_nonzero(r.kind[inside] == 1)


def test_the_axis_is_the_logs_times_as_the_summary_gives_them():
    r = _stiff()
    shifted = vibtool.observe(r.time + 23.37, r.value, r.config, signal_name="velocity")
    fig = plot_result(shifted, options=FigureOptions(start=25.0, end=27.0))
    assert fig.axes[-1].get_xlim() == (25.0, 27.0)
    assert fig.axes[-1].get_xlabel() == "time (s)"
    whole = plot_result(shifted).axes[-1].get_xlim()
    assert whole == (float(shifted.time[0]), float(shifted.time[-1]))


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"start": 5.0, "end": 2.0}, "end=2.0 must be after start=5.0"),
        ({"end": float("nan")}, "finite"),
    ],
)
def test_bad_stretches_are_config_errors(options, match):
    with pytest.raises(ConfigError, match=match):
        FigureOptions(**options)


def test_nothing_to_draw_or_units_that_do_not_match_are_config_errors():
    with pytest.raises(ConfigError, match="nothing to draw"):
        plot_result([])
    with pytest.raises(ConfigError, match="2 units for 1 results"):
        plot_result([_stiff()], signal_unit=["m/s", "N"])


def test_a_stretch_past_the_log_says_how_long_the_log_is():
    with pytest.raises(
        ConfigError, match=r"start=50.0 leaves no samples of velocity.*runs from 0 s to 10 s"
    ):
        plot_result(_stiff(), options=FigureOptions(start=50.0))


@needs_wiring
def test_analyze_no_extrema_start_end_from_the_command(tmp_path):
    png = tmp_path / "zoom.png"
    args = ["analyze", STIFF_CSV, "--signal", "velocity", "-o", tmp_path / "t.csv", "--plot", png]
    proc = run(*args, "--no-extrema", "--start", "3", "--end", "6")
    assert proc.returncode == 0, proc.stderr.decode()
    zoomed = _image(png)
    reference = tmp_path / "ref.png"
    plot_result(_stiff(), reference, options=FigureOptions(extrema=False, start=3.0, end=6.0))
    np.testing.assert_array_equal(zoomed, imread(reference)[..., :3])  # what the library draws


@needs_wiring
@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--start", "2"], "--start changes the figure; add --plot"),
        (["--plot", "{tmp}/f.png", "--start", "5", "--end", "2"], "--end 2.0 must be after"),
        (["--plot", "{tmp}/f.png", "--start", "50"], "--start 50.0 leaves no samples"),
    ],
)
def test_figure_options_fail_with_one_error_line_and_no_file(tmp_path, extra, message):
    extra = [a.replace("{tmp}", str(tmp_path)) for a in extra]
    proc = run("analyze", STIFF_CSV, "--signal", "velocity", "-o", tmp_path / "t.csv", *extra)
    assert proc.returncode == 2
    lines = proc.stderr.decode().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and message in lines[0]
    assert list(tmp_path.iterdir()) == []


# --- units, several signals, markers ------------------------------------------------------


def test_units_from_the_log_and_a_row_per_signal(tmp_path):
    rs = _tecnalia(["objectLeftFx", "objectLeftFz"])
    path = tmp_path / "two.png"
    fig = plot_result(rs, path)
    rgb = _image(path, tuple(fig.get_size_inches()))
    assert len(fig.axes) == 6
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == [
        "objectLeftFx (N)",
        "index (N/s)",
        "η (dimensionless)",
        "objectLeftFz (N)",
        "index (N/s)",
        "η (dimensionless)",
    ]
    assert fig.axes[0].get_shared_x_axes().joined(fig.axes[0], fig.axes[5])
    origin = float(rs[0].time[0])
    for row, r in zip((fig.axes[:3], fig.axes[3:]), rs):
        spans = true_spans(r.time - origin, r.eta < 1.0)
        assert len(spans)
        _tinted_where(rgb, row, spans, (0.0, float(r.time[-1] - origin)), SHADE)
    _legends_off_data(fig)
    # a unit the caller knows wins over the name's
    assert plot_result(rs[0], signal_unit="kN").axes[1].get_ylabel() == "index (kN/s)"


def test_several_signals_from_the_command_are_the_librarys_figure(tmp_path):
    """``analyze --signal A --signal B --plot``: one figure, a row each, what plot_result draws."""
    from vibtool.observer.config import resolve_config

    png = tmp_path / "two.png"
    columns = ["objectLeftFx", "objectLeftFz"]
    args = [a for c in columns for a in ("--signal", c)]
    tecnalia = realdata(TECNALIA)
    proc = run("analyze", tecnalia, *args, "--plot", png, "-o", tmp_path / "t.csv")
    assert proc.returncode == 0, proc.stderr.decode()
    config = resolve_config(None, None)  # what analyze uses without --preset or --config
    runs = []
    for column in columns:
        s = vibtool.read_signal(tecnalia, vibtool.SignalRequest(signal=column))
        runs.append(vibtool.observe(s.time, s.value, config, signal_name=s.name))
    fig = plot_result(runs, tmp_path / "lib.png")
    size = tuple(fig.get_size_inches())
    assert len(fig.axes) == 6 and size[0] > FIGSIZE[0]  # a row per signal, three columns
    np.testing.assert_array_equal(_image(png, size), _image(tmp_path / "lib.png", size))


def test_an_array_element_in_brackets_is_no_unit(tmp_path):
    # /topic.array[name] and [2] index an array: they are not a unit like "Fx [N]"
    bag = realdata("plotjuggler/fake_joint_state.bag")
    names = ["/fake_joints_state.position[joint_0]", "/fake_joints_state.position[2]"]
    rs = []
    for name in names:
        s = vibtool.read_signal(bag, vibtool.SignalRequest(signal=name, resample=True))
        rs.append(vibtool.observe(s.time, s.value, vibtool.preset("slider"), signal_name=s.name))
    fig = plot_result(rs)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[0] == f"{names[0]} (signal units)" and labels[1] == "index (index units)"
    assert labels[3] == f"{names[1]} (signal units)" and labels[4] == "index (index units)"
    assert f"{names[0]}, {names[1]}" in fig.get_suptitle()
    assert unit_of_column("/joint_states.velocity[elbow]") is None
    assert without_unit("/joint_states.velocity[elbow]") == "/joint_states.velocity[elbow]"
    assert unit_of_column("Fx [N]") == unit_of_column("/wrench/force/x (N)") == "N"
    pattern = "/fake_joints_state.position[*]"
    proc = run("analyze", bag, "--signal", pattern, "--resample", "--plot", tmp_path / "j.png")
    assert proc.returncode == 0, proc.stderr.decode()


def test_markers_pile_up_no_more_on_a_plateau():
    t = np.arange(6000) / 1000.0
    rng = np.random.default_rng(3)
    # a held, stepped force: long plateaus with sensor noise, where extrema crowd
    y = np.round(3 * np.sin(2 * np.pi * 0.3 * t)) + 0.02 * rng.standard_normal(t.size)
    r = vibtool.observe(t, y, vibtool.preset("slider"), signal_name="Fz (N)")
    maxima = np.count_nonzero(r.kind == 1)
    fig = plot_result(r)
    drawn = _markers(fig.axes[0])
    assert maxima > 100 and drawn["^"] < maxima / 2
    labels = " ".join(t.get_text() for t in fig.axes[0].get_legend().get_texts())
    assert f"maxima ({maxima}, {drawn['^']} drawn)" in labels
    top = next(line for line in fig.axes[0].get_lines() if line.get_marker() == "^")
    assert set(np.round(top.get_xdata(), 9)) <= set(np.round(r.time[r.kind == 1], 9))
    assert not _markers(plot_result(r, options=FigureOptions(extrema=False)).axes[0])


@given(
    st.lists(
        st.tuples(st.floats(0, 100), st.floats(-5, 5)),
        min_size=1,
        max_size=200,
    ),
    st.floats(0.01, 10),
    st.floats(0.01, 10),
)
def test_thinning_keeps_one_marker_per_occupied_cell(points, cell_x, cell_y):
    x, y = np.array(points).T
    keep = thin_points(x, y, cell_x, cell_y)
    assert np.all(np.diff(keep) > 0)
    cells = {
        (np.floor((a - x.min()) / cell_x), np.floor((b - y.min()) / cell_y)) for a, b in points
    }
    kept = [
        (np.floor((x[k] - x.min()) / cell_x), np.floor((y[k] - y.min()) / cell_y)) for k in keep
    ]
    assert len(kept) == len(set(kept)) == len(cells)  # one per cell, every cell


def test_index_units():
    assert [index_unit(u) for u in ("N", "m/s", "rad/s^2", "N m", "m/min", None)] == [
        "N/s",
        "m/s²",
        "rad/s³",
        "N m/s",
        "(m/min)/s",
        "index units",
    ]
    assert [squared(u) for u in ("N", "m/s", None)] == ["N²", "(m/s)²", "(signal units)²"]


# --- tune ---------------------------------------------------------------------------------


def test_tune_plot_on_a_band_shows_the_band_on_a_log_axis(tmp_path):
    png = tmp_path / "tuned.png"
    proc = run(
        "tune",
        "--from",
        STIFF_CSV,
        "--signal",
        "velocity",
        "--calm",
        "0:2.5",
        "--vibrating",
        "3:8",
        "--plot",
        png,
        "-o",
        tmp_path / "t.toml",
    )
    assert proc.returncode == 0, proc.stderr.decode()
    _image(png)
    r = tune_from_log(str(STIFF_CSV), vibtool.SignalRequest(signal="velocity"), ["0:2.5"], ["3:8"])
    assert isinstance(r, LogTuning) and r.bands is not None
    fig = r.plot()
    spectra, hist = fig.axes
    lo, hi = spectra.get_xlim()
    b = r.bands
    assert spectra.get_xscale() == "log" and hist.get_xscale() == "log"
    assert lo <= b.human_top_hz / 2 and b.f_high_hz * 2 <= hi <= b.f_high_hz * REACH * 1.001
    assert hi < 0.5 * float(r.calm_spectrum.frequency[-1])  # not up to Nyquist
    assert spectra.get_ylabel() == "PSD ((signal units)²/Hz)"
    assert "(index units, log scale)" in hist.get_xlabel()
    fig.canvas.draw()
    _legends_off_data(fig)


def test_tune_from_a_real_log_without_segments_shows_its_peaks(tmp_path):
    png, panda = tmp_path / "survey.png", realdata(PANDA)
    proc = run("tune", "--from", panda, "--signal", "Fz", "--dedupe", "--plot", png)
    assert proc.returncode == 0, proc.stderr.decode()
    _image(png, (FIGSIZE[0], 4.5))
    survey = tune_from_log(str(panda), vibtool.SignalRequest(signal="Fz", dedupe=True))
    assert isinstance(survey, LogSurvey) and survey.peaks
    ax = survey.plot().axes[0]
    lo, hi = ax.get_xlim()
    assert ax.get_xscale() == "log"
    assert all(lo <= p.frequency_hz <= hi for p in survey.peaks)
    assert lo <= 2.0  # the human band is in view


@given(st.lists(st.floats(0.1, 2000), max_size=6))
def test_frequency_range_holds_the_marks_inside_the_spectrum(marks):
    from vibtool.tuning.spectra import Spectrum

    spec = Spectrum(np.linspace(0, 500, 1001), np.ones(1001), 0.5)
    lo, hi = frequency_range(spec, marks)
    assert 0.5 <= lo < hi <= 500
    for m in marks:
        if 0.5 * REACH <= m <= 500 / REACH:
            assert lo <= m / REACH * 1.0001 and m * REACH <= hi * 1.0001


# --- simulate and the baselines -----------------------------------------------------------


def test_simulate_plot_shades_the_controlled_column(tmp_path):
    png = tmp_path / "sim.png"
    proc = run(
        "simulate",
        "--plant",
        "slider",
        "--scenario",
        "stiff-hold",
        "--duration",
        "3",
        "--plot",
        png,
    )
    assert proc.returncode == 0, proc.stderr.decode()
    comp = simulate(
        SimulationRequest("slider", "stiff-hold", "gain", vibtool.preset("slider"), duration=3.0)
    ).main
    path = tmp_path / "lib.png"
    fig = comp.plot()
    fig.savefig(path)
    rgb = _image(path, (12.0, 7.5))
    np.testing.assert_array_equal(_image(png, (12.0, 7.5)), rgb)
    left, right = fig.axes[0::2], fig.axes[1::2]
    assert [ax.get_ylabel() for ax in left] == [
        "velocity (m/s)",
        "index (m/s²)",
        "η (dimensionless)",
    ]
    run_ = comp.controlled
    assert run_ is not None
    spans = true_spans(run_["time"], run_["eta"] < 1.0)
    _tinted_where(rgb, right, spans, (0.0, float(run_["time"][-1])), SHADE)
    for ax in left:  # η = 1 throughout without the controller: nothing shaded
        assert np.all(np.any(np.abs(_columns(rgb, ax, np.linspace(0.5, 2.5, 7)) - SHADE) > 0.02, 1))
    _legends_off_data(fig)
