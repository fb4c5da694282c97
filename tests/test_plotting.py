"""plot_result: the three-panel figure, atomic PNG output and fast drawing of long logs."""

from __future__ import annotations

import dataclasses
import struct
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure

import vibtool
from vibtool.errors import InputError
from vibtool.outputs.plotting import MAX_MARKERS, envelope_indices, plot_result

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _result(n: int = 2500, seed: int = 0) -> vibtool.ObserverResult:
    """Slow motion, then a 10 Hz buzz: both the index and eta move."""
    t = np.arange(n) / 500.0
    rng = np.random.default_rng(seed)
    y = 0.2 * np.sin(2 * np.pi * 0.4 * t) + 0.05 * np.sin(2 * np.pi * 10 * t) * (t > 1.0)
    y += 1e-4 * rng.standard_normal(n)
    return vibtool.observe(t, y, vibtool.preset("slider"), signal_name="velocity")


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def _leftovers(folder) -> list:
    return sorted(p.name for p in folder.iterdir())


def test_saves_a_valid_png_of_plausible_size(tmp_path):
    path = tmp_path / "run.png"
    fig = plot_result(_result(), path, signal_unit="m/s")
    assert isinstance(fig, Figure)
    width, height = _png_size(path)
    assert (width, height) == tuple(round(s * fig.dpi) for s in fig.get_size_inches())
    assert 20_000 < path.stat().st_size < 2_000_000
    assert _leftovers(tmp_path) == ["run.png"]


def test_three_panels_with_labels_thresholds_and_extrema():
    r = _result()
    fig = plot_result(r, title="my run", signal_unit="m/s")
    sig, idx, eta = fig.axes
    assert fig.get_suptitle() == "my run"
    assert sig.get_ylabel() == "velocity (m/s)"
    assert idx.get_ylabel() == "index (m/s²)"
    assert eta.get_ylabel() == "η (dimensionless)"
    assert eta.get_xlabel() == "time (s)"
    assert sig.get_shared_x_axes().joined(sig, eta)
    assert eta.get_ylim() == (0.0, 1.05)
    labels = [t.get_text() for t in idx.get_legend().get_texts()]
    assert {"index", "V_min = 17", "V_max = 34"} <= set(labels)
    assert any(label.startswith("index_raw") for label in labels)
    assert "η_min = 0.02" in [t.get_text() for t in eta.get_legend().get_texts()]
    markers = {
        line.get_marker(): len(line.get_xdata())
        for line in sig.get_lines()
        if line.get_linestyle() == "None"
    }
    assert markers["^"] == np.count_nonzero(r.kind == 1)
    assert markers["v"] == np.count_nonzero(r.kind == -1)


def test_huge_raw_index_is_clipped_so_the_index_stays_readable():
    t = np.arange(1000) / 500.0
    r = vibtool.observe(t, np.sin(2 * np.pi * 40 * t), vibtool.preset("slider"))
    idx = plot_result(r).axes[1]
    assert r.index_raw.max() > 3 * max(r.index.max(), r.config.v_max)
    assert idx.get_ylim()[1] < r.index_raw.max()
    assert "index_raw (clipped)" in [t.get_text() for t in idx.get_legend().get_texts()]


def test_default_title_names_signal_and_parameters():
    title = plot_result(_result()).get_suptitle()
    assert "velocity" in title and "T_w = 0.25 s" in title and "λ = 20" in title


@pytest.mark.parametrize(
    ("unit", "shown"),
    [
        ("per-second", "L_r = 12.5/s, L_f = 0.5/s"),
        ("per-sample", "L_r = 12.5/sample, L_f = 0.5/sample"),
        ("scaled", "L_r = 12.5 λ/s, L_f = 0.5 λ/s"),
        ("relative", "L_r = 12.5/s (relative), L_f = 0.5/s (relative)"),
    ],
)
def test_title_gives_the_rate_limits_in_their_unit(unit, shown):
    config = dataclasses.replace(
        vibtool.preset("slider"), rise_limit=12.5, fall_limit=0.5, limit_unit=unit
    )
    t = np.arange(1000) / 500.0
    title = plot_result(vibtool.observe(t, np.sin(40 * t), config)).get_suptitle()
    assert title.endswith(shown)


def test_runs_of_different_parameters_give_them_in_their_rows_legends():
    t = np.arange(1000) / 500.0
    slider = vibtool.preset("slider")
    configs = [slider, dataclasses.replace(slider, wide_window=0.5)]
    runs = [
        vibtool.observe(t, np.sin(40 * t), c, signal_name=f"s{k}") for k, c in enumerate(configs)
    ]
    fig = plot_result(runs)
    assert fig.get_suptitle().endswith("(parameters in each row's legend)")
    for row, config in zip((fig.axes[0:3], fig.axes[3:6]), configs):
        texts = [text.get_text() for text in row[2].get_legend().get_texts()]
        assert any(f"T_w = {config.wide_window:g} s" in text for text in texts), texts


def test_result_plot_method_delegates(tmp_path):
    path = tmp_path / "m.png"
    assert isinstance(_result().plot(path), Figure)
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_refuses_to_overwrite_unless_asked(tmp_path):
    path = tmp_path / "run.png"
    path.write_bytes(b"keep me")
    with pytest.raises(InputError, match="already exists"):
        plot_result(_result(), path)
    assert path.read_bytes() == b"keep me"
    plot_result(_result(), path, overwrite=True)
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert _leftovers(tmp_path) == ["run.png"]


@pytest.mark.parametrize("folder", ["missing", "a_file"])
def test_unwritable_folder_raises_input_error_and_leaves_nothing(tmp_path, folder):
    (tmp_path / "a_file").write_text("not a folder")
    path = tmp_path / folder / "run.png"
    with pytest.raises(InputError):
        plot_result(_result(), path)
    assert not path.exists()
    assert _leftovers(tmp_path) == ["a_file"]


def test_failure_while_writing_leaves_no_partial_file(tmp_path, monkeypatch):
    def broken_savefig(self, fname, **kwargs):
        with open(fname, "wb") as f:
            f.write(PNG_MAGIC + b"half a picture")
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk on fire"):
        plot_result(_result(), tmp_path / "run.png")
    assert _leftovers(tmp_path) == []


def test_os_error_while_writing_is_an_input_error(tmp_path, monkeypatch):
    def full_disk(self, fname, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full_disk)
    with pytest.raises(InputError, match="No space left"):
        plot_result(_result(), tmp_path / "run.png")
    assert _leftovers(tmp_path) == []


def test_million_samples_plot_thinned_without_markers(tmp_path):
    n = 1_000_000
    t = np.arange(n) / 500.0
    rng = np.random.default_rng(1)
    y = 0.2 * np.sin(2 * np.pi * 0.3 * t) + 0.01 * rng.standard_normal(n)
    r = vibtool.observe(t, y, vibtool.preset("slider"), signal_name="velocity")
    assert r.extrema_indices().size > MAX_MARKERS
    fig = plot_result(r, tmp_path / "big.png")
    sig = fig.axes[0]
    assert all(len(line.get_xdata()) < 10_000 for ax in fig.axes for line in ax.get_lines())
    assert any("not marked" in t.get_text() for t in sig.get_legend().get_texts())
    assert _png_size(tmp_path / "big.png")[0] > 0


def test_envelope_keeps_every_bucket_extreme_in_time_order():
    rng = np.random.default_rng(2)
    y = rng.standard_normal(100_003)
    k = envelope_indices(y, buckets=500)
    assert np.all(np.diff(k) > 0)
    assert k[0] == 0 and k[-1] == y.size - 1
    assert y.argmax() in k and y.argmin() in k
    size = y.size // 500
    runs = -(-y.size // size)
    assert k.size <= 2 * runs + 2
    for b in (0, 123, runs - 1):
        chunk = y[b * size : (b + 1) * size]
        assert b * size + chunk.argmax() in k and b * size + chunk.argmin() in k


def test_envelope_keeps_short_lines_whole():
    np.testing.assert_array_equal(envelope_indices(np.zeros(50), buckets=100), np.arange(50))


def test_no_pyplot_and_no_matplotlib_at_import():
    code = (
        "import sys, numpy as np, vibtool\n"
        "assert 'matplotlib' not in sys.modules, 'vibtool imports matplotlib'\n"
        "t = np.arange(500) / 500.0\n"
        "r = vibtool.observe(t, np.sin(2 * np.pi * 12 * t), vibtool.preset('slider'))\n"
        "from vibtool.outputs.plotting import plot_result\n"
        "plot_result(r)\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot was imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
