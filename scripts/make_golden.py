"""Record the outputs of ``tests/golden_cases.py`` in ``tests/golden/`` (run before a refactor)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

from golden_cases import CASES  # noqa: E402

# relative to the repository (the working directory), as tests/test_golden.py runs them
REAL = "../shared/realdata"


def record(name: str, argv: list[str], target: Path) -> None:
    with tempfile.TemporaryDirectory() as out:
        args = [a.format(sample="sample_data", real=REAL, out=out) for a in argv]
        vibtool = Path(sys.executable).with_name("vibtool")
        proc = subprocess.run([str(vibtool), *args], cwd=REPO, capture_output=True, check=False)
        case = target / name
        if case.exists():
            shutil.rmtree(case)
        case.mkdir(parents=True)
        for stream, data in (("stdout", proc.stdout), ("stderr", proc.stderr)):
            data = data.replace(out.encode(), b"{out}").replace(REAL.encode(), b"{real}")
            (case / stream).write_bytes(data)
        (case / "status").write_text(f"{proc.returncode}\n")
        for path in sorted(Path(out).iterdir()):
            shutil.copyfile(path, case / f"file-{path.name}")


def main() -> None:
    target = REPO / "tests" / "golden"
    for name, argv in CASES.items():
        record(name, argv, target)
        print(name, (target / name / "status").read_text().strip(), file=sys.stderr)
    (target / "cases.json").write_text(json.dumps(CASES, indent=1) + "\n")


if __name__ == "__main__":
    main()
