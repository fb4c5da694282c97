"""Every command in the README's shell blocks runs as shown, on real files.

The README names files a reader has (``run.bag``, ``log.csv``): :data:`PLACEHOLDERS`
maps each to a file this test makes or takes from ``sample_data`` and the real
logs, under that name in a scratch folder, and the command runs there. What
feeds a pipe (``tail -n +1 -f log.csv``, ``ros2 topic echo``) is replaced by
the bytes it would print (:data:`PRODUCERS`). Commands that set up or check the
project itself (pip, pytest, ruff, mypy, benchmarks, shell completion) are
left to CI and the tests that own them (:data:`NOT_RUN`).
"""

from __future__ import annotations

import re
import shlex
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import (
    EPOCH_NS,
    REALDATA,
    humble,
    joint_state_message,
    noetic,
    stiff_frame,
    stiff_messages,
    write_ros1_bag,
    write_ros2_bag,
)
from cli_helpers import REPO, SAMPLE, run

README = REPO / "README.md"
#: First words of commands this test does not run, and who checks them instead.
NOT_RUN = {
    "pip": "installation: CI installs from the project's files",
    "python": "the suite and the benchmarks: CI and benchmarks/",
    "ruff": "lint: CI",
    "mypy": "types: CI",
    "eval": "shell completion: tests/test_cli.py",
    "export": "sets the environment of the Dask commands below it",
    "dask": "a Dask cluster: tests/test_survey.py runs a two-worker LocalCluster",
    "_VIBTOOL_COMPLETE=fish_source": "shell completion: tests/test_cli.py",
}
#: Commands not run on their own (their pipes still are), and why.
NOT_RUN_ALONE = {
    "ros2": "ROS 2 is not installed here: tests/test_viewer_files.py reads bags with rosbags"
}
#: Exit statuses a command may end with, by a flag it carries: a gate that trips says 1.
GATES = ("--fail-above", "--check")


def _messages(store, *, ros1: bool):
    """/wrench and /twist of the stiff sample, and /joint_states with three joints."""
    frame = stiff_frame()
    yield from stiff_messages(store, ros1=ros1, log_offset_ns=150_000)
    joints = ["shoulder_joint", "upper_joint", "elbow_joint"]
    for time_s, velocity in zip(frame["time"], frame["velocity"]):
        ns = EPOCH_NS + round(time_s * 1e9)
        msg = joint_state_message(store, ns, joints, [0.0, 0.5, float(velocity)], ros1=ros1)
        yield "/joint_states", "sensor_msgs/msg/JointState", ns + 150_000, msg


def _run_bag(path: Path) -> None:
    write_ros1_bag(path, sorted(_messages(noetic(), ros1=True), key=lambda m: m[2]))


def _ros2_bag(path: Path) -> None:
    write_ros2_bag(path, sorted(_messages(humble(), ros1=False), key=lambda m: m[2]))


def _echo_csv() -> bytes:
    """``ros2 topic echo --csv /wrench`` of the stiff sample: one WrenchStamped a line."""
    frame = stiff_frame()
    lines = []
    for time_s, force in zip(frame["time"], frame["force"]):
        ns = EPOCH_NS + round(time_s * 1e9)
        lines.append(f"{ns // 10**9},{ns % 10**9},tool,{force!r},1.0,2.0,0.1,0.2,0.3\n")
    return "".join(lines).encode()


def _copy(source: Path) -> Callable[[Path], None]:
    def make(path: Path) -> None:
        if source.is_dir():
            shutil.copytree(source, path)
        else:
            shutil.copyfile(source, path)

    return make


#: The README's file names, and how this test makes each.
PLACEHOLDERS: dict[str, Callable[[Path], None]] = {
    "log.csv": _copy(SAMPLE / "stiff_interaction.csv"),
    "run.csv": _copy(SAMPLE / "stiff_interaction.csv"),
    "log.parquet": _copy(SAMPLE / "stiff_interaction.parquet"),
    "run.bag": _run_bag,
    "rosbag2_folder": _ros2_bag,
    "recording.mcap": _copy(REALDATA / "evo" / "nav2_turtlebot.mcap"),
    "run.mcap": lambda path: _mcap_file(path),
    "logs": lambda path: _folder(
        path,
        {"a.csv": SAMPLE / "stiff_interaction.csv", "b.csv": SAMPLE / "smooth_interaction.csv"},
    ),
    "runs": lambda path: _mcap_file(_mkdir(path / "monday") / "run.mcap"),
    "bags": lambda path: (_run_bag(_mkdir(path) / "run.bag"), _ros2_bag(path / "ros2")),
    "panda": lambda path: _folder(
        path, {p.name: p for p in (REALDATA / "panda-comanip").glob("symbol17_*")}
    ),
}


def _mkdir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def _folder(path: Path, files: dict[str, Path]) -> None:
    _mkdir(path)
    for name, source in files.items():
        (path / name).symlink_to(source)


def _mcap_file(path: Path) -> None:
    """The stiff sample as one MCAP file (/wrench, /twist, /joint_states): a bag's storage."""
    folder = path.with_name(path.name + ".bag")
    write_ros2_bag(
        folder, sorted(_messages(humble(), ros1=False), key=lambda m: m[2]), storage="mcap"
    )
    shutil.move(next(folder.glob("*.mcap")), path)
    shutil.rmtree(folder)


def _force_tuning(path: Path) -> None:
    trial = REALDATA / "tecnalia-force" / "Trial_3.csv"
    args = ("--signal", "objectLeftFy", "--calm", "0:3.2", "--vibrating", "4:7.6", "-o", path)
    done = run("tune", "--from", trial, *args)
    assert done.returncode == 0, done.stderr


#: Files a command reads that an earlier README command writes.
PLACEHOLDERS["tuning.toml"] = PLACEHOLDERS["tuned.toml"] = lambda path: _tuning(path)
PLACEHOLDERS["fy.toml"] = _force_tuning
#: Options whose value is a file the command writes.
OUTPUTS = ("-o", "--output", "--plot", "--extrema", "--timelines", "--summary-output")


def _tuning(path: Path) -> None:
    done = run("tune", "--fl", "2", "--fh", "15", "--rate", "500", "-o", path)
    assert done.returncode == 0, done.stderr


#: Commands that feed a pipe, and what they would print.
PRODUCERS: dict[str, Callable[[Path], bytes]] = {
    "tail -n +1 -f log.csv": lambda folder: (folder / "log.csv").read_bytes(),
    "ros2 topic echo --csv /wrench": lambda folder: _echo_csv(),
}


#: Where the README's paths to the shared logs point, in this checkout.
SHARED = {"../shared/realdata": str(REALDATA)}
_ASSIGNMENT = re.compile(r"^([A-Z_][A-Z0-9_]*)=(\S+)$")


def readme_commands() -> list[str]:
    """The commands of the README's ``sh`` blocks, continuation lines joined, comments cut.

    A line ``NAME=value`` sets a shell variable for the rest of its block; ``$NAME``
    in later lines is replaced by its value.
    """
    blocks = re.findall(r"^```sh\n(.*?)^```", README.read_text(), flags=re.M | re.S)
    commands = []
    for block in blocks:
        variables: dict[str, str] = {}
        for line in block.replace("\\\n", " ").splitlines():
            assigned = _ASSIGNMENT.match(line.strip())
            if assigned:
                value = assigned.group(2)
                for shown, real in SHARED.items():
                    value = value.replace(shown, real)
                variables[assigned.group(1)] = value
                continue
            for name, value in variables.items():
                line = line.replace(f"${name}", value)
            words = shlex.split(line, comments=True)
            if words:
                commands.append(shlex.join(words) if "|" not in line else _uncomment(line))
    return commands


def _uncomment(line: str) -> str:
    return " ".join(shlex.split(line, comments=True, posix=False)) if "#" in line else line.strip()


def _split_command(command: str) -> tuple[str | None, list[str], str | None]:
    """(producer, vibtool words, file stdout is redirected to) of one pipeline."""
    producer = None
    if "|" in command:
        producer, command = (part.strip() for part in command.split("|", 1))
    words = shlex.split(command)
    redirect = None
    if ">" in words:
        at = words.index(">")
        words, redirect = words[:at], words[at + 1]
    return producer, words, redirect


COMMANDS = readme_commands()


def _written_by_readme(name: str) -> Callable[[Path], None]:
    """Make ``name`` by running the README command that writes it (``-o name``)."""

    def make(path: Path) -> None:
        words = next(w for c in COMMANDS if (w := shlex.split(c))[-2:] == ["-o", name])
        done = run(*words[1:-1], path)
        assert done.returncode == 0, done.stderr

    return make


PLACEHOLDERS["panda.toml"] = _written_by_readme("panda.toml")
PLACEHOLDERS["odom.toml"] = _written_by_readme("odom.toml")


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A scratch folder holding every placeholder and a link to ``sample_data``."""
    root = tmp_path_factory.mktemp("readme")
    for name, make in PLACEHOLDERS.items():
        make(root / name)
    (root / "sample_data").symlink_to(SAMPLE)
    return root


def test_the_readme_has_commands_and_every_one_is_run_or_accounted_for():
    firsts = {shlex.split(c)[0] for c in COMMANDS}
    assert len(COMMANDS) > 20
    assert firsts <= {"vibtool", "tail", "ros2", *NOT_RUN}, firsts


def test_the_readme_follows_a_growing_log_from_its_first_line():
    # `tail -f` starts at the last ten lines: the CSV header would be lost
    followed = [c for c in COMMANDS if c.startswith("tail")]
    assert followed and all(c.startswith("tail -n +1 -f ") for c in followed), followed


#: Commands with these words need what a test machine has not, and are not run.
NOT_RUN_WITH = {"tcp://SCHEDULER": "a Dask scheduler: tests/test_survey.py runs a LocalCluster"}


def _runs(command: str) -> bool:
    first = shlex.split(command)[0]
    if any(word in command for word in NOT_RUN_WITH):
        return False
    return first not in NOT_RUN and ("|" in command or first not in NOT_RUN_ALONE)


@pytest.mark.parametrize("command", [c for c in COMMANDS if _runs(c)], ids=lambda c: c[:70])
def test_readme_command_runs(command: str, folder: Path, tmp_path: Path):
    producer, words, redirect = _split_command(command)
    stdin = None
    if producer is not None:
        assert producer in PRODUCERS, f"no stand-in for {producer!r}: add one to PRODUCERS"
        stdin = PRODUCERS[producer](folder)
    assert words[0] == "vibtool", command
    # each command in a fresh copy of the folder's names, so outputs never collide
    outputs = [words[i + 1] for i, w in enumerate(words[:-1]) if w in OUTPUTS]
    work = tmp_path / "work"
    work.mkdir()
    for entry in folder.iterdir():
        if entry.name not in outputs:
            (work / entry.name).symlink_to(entry)
    done = run(*words[1:], input=stdin, cwd=work)
    allowed = {0, 1} if any(gate in words for gate in GATES) else {0}
    assert done.returncode in allowed, (command, done.stderr.decode()[-2000:])
    assert b"Traceback" not in done.stderr
    if redirect is not None:
        (work / redirect).write_bytes(done.stdout)
    for name in outputs:
        produced = work / name
        assert produced.exists() and produced.stat().st_size > 0, (command, name)
    if redirect is not None and redirect.endswith(".csv"):
        rows = np.loadtxt(work / redirect, delimiter=",", skiprows=1)
        assert rows.shape[1] == 5 and np.isfinite(rows).all()
