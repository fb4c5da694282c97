"""Outputs recorded before the code was reorganised stay byte for byte the same.

``scripts/make_golden.py`` recorded them (see ``tests/golden_cases.py``); a change
of behaviour that is meant re-records them in the same commit.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from bag_helpers import DATA, realdata
from cli_helpers import REPO, run
from golden_cases import CASES

GOLDEN = REPO / "tests" / "golden"


@pytest.mark.parametrize("name", sorted(CASES))
def test_output_unchanged(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    logs = [realdata(m) for a in CASES[name] for m in re.findall(r"\{real\}/(\S+)", a)]
    monkeypatch.chdir(REPO)
    out = tmp_path / "out"
    out.mkdir()
    # relative, so that a message cut to fit a terminal is cut alike wherever the clone lives;
    # the logs tests/data carries give the same bytes from there
    real = "tests/data" if any(p.is_relative_to(DATA) for p in logs) else "../shared/realdata"
    args = [a.format(sample="sample_data", real=real, out=str(out)) for a in CASES[name]]
    proc = run(*args, cwd=REPO)
    case = GOLDEN / name

    def tidy(data: bytes) -> bytes:
        return data.replace(str(out).encode(), b"{out}").replace(real.encode(), b"{real}")

    assert proc.returncode == int((case / "status").read_text())
    assert tidy(proc.stdout) == (case / "stdout").read_bytes()
    assert tidy(proc.stderr) == (case / "stderr").read_bytes()
    recorded = sorted(p.name.removeprefix("file-") for p in case.glob("file-*"))
    assert sorted(p.name for p in out.iterdir()) == recorded
    for name_ in recorded:
        assert (out / name_).read_bytes() == (case / f"file-{name_}").read_bytes(), name_
