"""Every benchmark of this folder against this tree and an old one, in one run (issue 18).

Run: ``python benchmarks/side_by_side.py`` (``--old REV``, default ``17abbb7``, the tree
before the C observer, whose observer is numba's; ``--only NAME...`` for some
benchmarks). It checks the old revision out into a temporary git worktree and copies
this folder's scripts into it, so both trees run the same benchmark code; then runs each
benchmark in the old tree and in this one, one after the other (so both see the same
machine), each tree with its own byte-compiled modules (``PYTHONPYCACHEPREFIX``, as an
installed package has them) and, for the old tree, its own numba cache, warmed first.
It prints each line of this tree's output with the old tree's figures beside it and
new / old for each figure that differs. A benchmark the old tree cannot run (its API
differed) is named with the error it gave. Not a test: it prints, it does not assert.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: Each benchmark and its arguments: the quicker modes, so the whole run takes minutes.
BENCHMARKS = {
    "bench_observer.py": [],
    "bench_observers.py": [],
    "bench_csv.py": [],
    "bench_simulate.py": [],
    "bench_startup.py": ["--repeats", "5"],
    "bench_readers.py": ["--whole"],
    "bench_signals.py": [],
    "bench_survey.py": ["--large"],
    "bench_node.py": [],
}
NUMBER = re.compile(r"-?\d[\d,]*(?:\.\d+)?(?:e[+-]?\d+)?")


def _env(tree: Path, scratch: Path, name: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(scratch / f"pyc-{name}")
    env["NUMBA_CACHE_DIR"] = str(scratch / f"numba-{name}")
    env["PYTHONPATH"] = str(tree)
    return env


def _run(tree: Path, script: str, args: list[str], env: dict[str, str]) -> tuple[str, str | None]:
    """The benchmark's output, and why it failed (None if it did not).

    In a session of its own, its output in files rather than pipes: what it leaves
    running when it fails (a ROS node) is ended with it and cannot hold the run up.
    """
    cmd = [sys.executable, str(tree / "benchmarks" / script), *args]
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(
            cmd, cwd=tree, env=env, stdout=out, stderr=err, start_new_session=True
        )
        code = proc.wait()
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    if code == 0:
        return stdout, None
    return stdout, (stderr.strip().splitlines() or [f"exit status {code}"])[-1]


def _figures(line: str) -> list[float]:
    return [float(n.replace(",", "")) for n in NUMBER.findall(line)]


def _beside(new: str, old: str) -> list[str]:
    """This tree's lines, each with the old tree's figures of the same line beside it."""
    new_lines, old_lines = new.splitlines(), old.splitlines()
    shapes = [[NUMBER.sub("#", line) for line in lines] for lines in (new_lines, old_lines)]
    matched: dict[int, int] = {}
    for block in difflib.SequenceMatcher(None, *shapes, autojunk=False).get_matching_blocks():
        matched.update((block.a + k, block.b + k) for k in range(block.size))
    out = []
    for i, line in enumerate(new_lines):
        out.append(line)
        if i not in matched:
            continue
        mine, theirs = _figures(line), _figures(old_lines[matched[i]])
        pairs = [(a, b) for a, b in zip(mine, theirs) if a != b]
        if pairs:
            ratios = ", ".join(f"{a / b:.2f}" if b else "-" for a, b in pairs)
            olds = ", ".join(f"{b:g}" for _, b in pairs)
            out.append(f"      old tree: {olds}   new / old: {ratios}")
    unmatched = [line for j, line in enumerate(old_lines) if j not in matched.values()]
    if unmatched:
        out.append("  old tree's lines of another shape:")
        out += [f"    {line}" for line in unmatched]
    return out


def _old_tree(rev: str, scratch: Path) -> Path:
    tree = scratch / "old"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
        check=True,
        capture_output=True,
    )
    shutil.rmtree(tree / "benchmarks")
    shutil.copytree(ROOT / "benchmarks", tree / "benchmarks")
    return tree


def _warm(tree: Path, env: dict[str, str]) -> None:
    """Byte-compile the tree and load (for numba: compile and cache) its observer once."""
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", str(tree / "vibtool")], env=env, check=True
    )
    code = "import numpy as np, vibtool; vibtool.observe(np.arange(5000)/500, np.zeros(5000), vibtool.preset('slider'))"
    subprocess.run([sys.executable, "-c", code], cwd=tree, env=env, check=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", default="17abbb7", help="the old revision [17abbb7]")
    parser.add_argument("--only", nargs="+", choices=sorted(BENCHMARKS), help="these only")
    args = parser.parse_args()
    with open("/proc/loadavg") as load:
        print(f"load average before: {load.read().split()[0]} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="side_by_side.") as name:
        scratch = Path(name)
        old = _old_tree(args.old, scratch)
        try:
            envs = {"old": _env(old, scratch, "old"), "new": _env(ROOT, scratch, "new")}
            _warm(old, envs["old"])
            _warm(ROOT, envs["new"])
            for script in args.only or BENCHMARKS:
                print(f"\n=== {script} {' '.join(BENCHMARKS[script])} (old: {args.old}) ===")
                old_out, old_error = _run(old, script, BENCHMARKS[script], envs["old"])
                new_out, new_error = _run(ROOT, script, BENCHMARKS[script], envs["new"])
                if new_error is not None:
                    print(f"  this tree cannot run it: {new_error}")
                    continue
                if old_error is not None:
                    print(f"  the old tree cannot run it: {old_error}")
                print("\n".join(_beside(new_out, old_out if old_error is None else "")))
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                capture_output=True,
            )


if __name__ == "__main__":
    main()
