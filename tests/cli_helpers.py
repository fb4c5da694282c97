"""Run the installed ``vibtool`` command as a real process."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_data"
STIFF_CSV = SAMPLE / "stiff_interaction.csv"
SMOOTH_CSV = SAMPLE / "smooth_interaction.csv"


def vibtool_command() -> list[str]:
    """The installed console script beside this interpreter, else ``python -m vibtool``."""
    beside = Path(sys.executable).with_name("vibtool")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("vibtool")
    return [found] if found else [sys.executable, "-m", "vibtool"]


def run(*args: str, input: bytes | None = None, cwd: Path | None = None, timeout: float = 120):
    """Run ``vibtool *args``; return the CompletedProcess (bytes stdout/stderr)."""
    return subprocess.run(
        [*vibtool_command(), *map(str, args)],
        input=input,
        capture_output=True,
        cwd=cwd,
        timeout=timeout,
        check=False,
    )


def assert_clean_error(proc) -> str:
    """Exit 2, nothing on stdout, one ``Error:`` line on stderr, no traceback."""
    err = proc.stderr.decode()
    assert proc.returncode == 2, (proc.returncode, err)
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if not line.startswith("Warning:")]
    assert len(lines) == 1, err
    assert lines[0].startswith("Error: "), err
    return lines[0]
