"""Regenerate ``docs/figures/*.png``: one figure of each kind, from the sample logs and real logs.

Each figure is made the way a user makes it, on the command line (``analyze
--plot``, ``tune --from ... --plot``, ``simulate --plot``, several signals in one
figure). The PNGs are then stored with a 256-colour palette
(Pillow's adaptive palette, optimised), which keeps each under about 150 KB for
the README; the figures vibtool writes are full colour.

Usage::

    python scripts/make_figures.py [--realdata ../shared/realdata] [--only NAME ...]

The real logs are those of ``../shared/realdata`` (see its SOURCES.md).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET = REPO / "docs" / "figures"
STIFF = "sample_data/stiff_interaction.csv"
#: A figure: its file name, and how to make it into a path given the real logs' folder.
Maker = Callable[[Path, Path], None]


def vibtool(*args: object) -> None:
    """Run the command line, as a user would; stop on failure."""
    argv = [sys.executable, "-m", "vibtool", *map(str, args)]
    proc = subprocess.run(argv, cwd=REPO, capture_output=True, check=False)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv[2:])} failed: {proc.stderr.decode().strip()}")


def analyze(out: Path, real: Path) -> None:
    vibtool("analyze", STIFF, "--signal", "velocity", "--plot", out, "-o", out.with_suffix(".csv"))


def analyze_zoom(out: Path, real: Path) -> None:
    vibtool(
        "analyze", STIFF, "--signal", "velocity", "--no-extrema", "--start", "3", "--end", "8",
        "--plot", out, "-o", out.with_suffix(".csv"),
    )  # fmt: skip


def tune_band(out: Path, real: Path) -> None:
    vibtool(
        "tune", "--from", STIFF, "--signal", "velocity", "--calm", "0:2.5", "--vibrating", "3:8",
        "--plot", out, "-o", out.with_suffix(".toml"),
    )  # fmt: skip


def tune_survey(out: Path, real: Path) -> None:
    log = real / "panda-comanip" / "symbol17_rec2.csv"
    vibtool("tune", "--from", log, "--signal", "Fz", "--dedupe", "--plot", out)


def simulate(out: Path, real: Path) -> None:
    vibtool("simulate", "--plant", "slider", "--scenario", "stiff-hold", "--plot", out)


def signals(out: Path, real: Path) -> None:
    """The three forces of the Tecnalia log, a row each, with a tuning from its Fy."""
    log = real / "tecnalia-force" / "Trial_3.csv"
    tuning = out.with_suffix(".toml")
    vibtool(
        "tune", "--from", log, "--signal", "objectLeftFy", "--calm", "0:3.2",
        "--vibrating", "4:7.6", "-o", tuning,
    )  # fmt: skip
    forces = [arg for column in ("Fx", "Fy", "Fz") for arg in ("--signal", f"objectLeft{column}")]
    vibtool(
        "analyze", log, *forces, "--config", tuning, "--plot", out, "-o", out.with_suffix(".csv")
    )


FIGURES: dict[str, Maker] = {
    "analyze": analyze,
    "analyze_zoom": analyze_zoom,
    "analyze_signals": signals,
    "tune_band": tune_band,
    "tune_survey": tune_survey,
    "simulate": simulate,
}


def store(made: Path, target: Path) -> int:
    """Write ``made`` to ``target`` with a 256-colour palette; its size in bytes."""
    from PIL import Image

    with Image.open(made) as image:
        small = image.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    part = target.with_name(f".{target.name}.part")
    small.save(part, format="PNG", optimize=True)
    os.replace(part, target)
    return target.stat().st_size


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realdata", type=Path, default=REPO.parent / "shared" / "realdata")
    parser.add_argument("--only", nargs="*", choices=sorted(FIGURES), help="figures to make")
    args = parser.parse_args(argv)
    TARGET.mkdir(parents=True, exist_ok=True)
    for name in args.only or FIGURES:
        with tempfile.TemporaryDirectory() as folder:
            made = Path(folder) / f"{name}.png"
            FIGURES[name](made, args.realdata.resolve())
            size = store(made, TARGET / made.name)
        print(f"docs/figures/{name}.png  {size / 1024:.0f} KB")


if __name__ == "__main__":
    main()
