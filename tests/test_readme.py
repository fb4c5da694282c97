"""Every command in the shell blocks of the README and ``docs/*.md`` runs as shown.

The pages name files a reader has (``run.bag``, ``log.csv``): :data:`PLACEHOLDERS`
maps each to a file this test makes, or takes from ``sample_data`` or the real
logs, under that name in a scratch folder, and the command runs there. Each file
is made when a command first needs it, so a command that needs a log of
``../shared/realdata`` skips (through :func:`bag_helpers.realdata`) where that
folder is absent, and every other command runs. What feeds a pipe (``tail -n +1 -f
log.csv``, ``ros2 topic echo``) is replaced by the bytes it would print
(:data:`PRODUCERS`). Commands that set up or check the project itself (pip,
pytest, ruff, mypy, benchmarks, shell completion) are left to CI and the tests
that own them (:data:`NOT_RUN`).

The pages are also held to what a reader relies on without running anything:
their links lead somewhere, the files they name exist, and every word a shell
would expand as a glob is quoted, so bash and zsh pass the same words.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from bag_helpers import (
    DATA,
    EPOCH_NS,
    REALDATA,
    humble,
    joint_state_message,
    noetic,
    realdata,
    stiff_frame,
    stiff_messages,
    write_ros1_bag,
    write_ros2_bag,
)
from cli_helpers import REPO, SAMPLE, run

README = REPO / "README.md"
PAGES = [README, *sorted((REPO / "docs").glob("*.md"))]
#: First words of commands this test does not run (an environment variable set
#: before a command counts as its first word), and who checks them instead.
NOT_RUN = {
    "pip": "installation: CI installs from the project's files",
    "python": "the suite and the benchmarks: CI and benchmarks/",
    "ruff": "lint: CI",
    "mypy": "types: CI",
    "eval": "shell completion: tests/test_cli.py",
    "_VIBTOOL_COMPLETE": "shell completion: tests/test_cli.py",
    "export": "sets the environment of the Dask commands below it",
    "dask": "a Dask cluster: tests/test_survey.py runs a two-worker LocalCluster",
    "VIBTOOL_FUZZ": "the long fuzz profile: the tests/test_hostile_*.py it names",
    "VIBTOOL_FUZZ_SEED": "other fuzz cases: the tests/test_hostile_*.py it names",
}
#: Commands not run on their own (their pipes still are), and why.
NOT_RUN_ALONE = {
    "ros2": "ROS 2 is not installed here: tests/test_viewer_files.py reads bags with rosbags"
}
#: Commands with these words need what a test machine has not, and are not run.
NOT_RUN_WITH = {"tcp://SCHEDULER": "a Dask scheduler: tests/test_survey.py runs a LocalCluster"}
#: Exit statuses a command may end with, by a flag it carries: a gate that trips says 1.
GATES = ("--fail-above", "--check")
#: Options whose value is a file the command writes.
OUTPUTS = (
    "-o",
    "--output",
    "--plot",
    "--extrema",
    "--timelines",
    "--summary-output",
    "--merge-into",
)
#: How the pages spell the folder of shared logs (beside the repository).
SHARED = "../shared/realdata"


def _checkout(word: str) -> str:
    """A shared log's path as it is here: beside the repository, else the copy in tests/data."""
    if not word.startswith(SHARED):
        return word
    rest = word[len(SHARED) :]
    carried = Path(str(DATA) + rest)
    if rest and not REALDATA.exists() and carried.exists():
        return str(carried)
    return str(REALDATA) + rest


_ASSIGNMENT = re.compile(r"^([A-Z_][A-Z0-9_]*)=(\S+)$")
_ENVIRONMENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")


@dataclass(frozen=True)
class Command:
    """One command line of a page's ``sh`` block, as a shell is given it."""

    page: str
    #: The line, continuations joined and the block's variables put in.
    text: str

    @property
    def shell_words(self) -> list[str]:
        """The words as a shell splits the line."""
        return shlex.split(self.text, comments=True)

    @property
    def words(self) -> list[str]:
        """The words, with the paths to the shared logs as they are in this checkout."""
        return [_checkout(word) for word in self.shell_words]

    @property
    def first(self) -> str:
        """The program, or the name of the environment variable set before it."""
        word = self.words[0]
        return word.split("=", 1)[0] if _ENVIRONMENT.match(word) else word

    def __str__(self) -> str:
        return f"{self.page}: {self.text}"


def _blocks(page: Path, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", page.read_text(), flags=re.M | re.S)


def page_commands(page: Path) -> list[Command]:
    """The commands of a page's ``sh`` blocks.

    A line ``NAME=value`` sets a shell variable for the rest of its block; ``$NAME``
    in later lines is replaced by its value.
    """
    name = page.relative_to(REPO).as_posix()
    commands = []
    for block in _blocks(page, "sh"):
        variables: dict[str, str] = {}
        for line in block.replace("\\\n", " ").splitlines():
            assigned = _ASSIGNMENT.match(line.strip())
            if assigned:
                variables[assigned.group(1)] = assigned.group(2)
                continue
            for variable, value in variables.items():
                line = line.replace(f"${variable}", value)
            if shlex.split(line, comments=True):
                commands.append(Command(name, line.strip()))
    return commands


COMMANDS = [c for page in PAGES for c in page_commands(page)]


def _split_command(command: Command) -> tuple[str | None, list[str], str | None]:
    """(producer, vibtool words, file stdout is redirected to) of one pipeline."""
    words = command.words
    producer = None
    if "|" in words:
        at = words.index("|")
        producer, words = shlex.join(words[:at]), words[at + 1 :]
    redirect = None
    if ">" in words:
        at = words.index(">")
        words, redirect = words[:at], words[at + 1]
    return producer, words, redirect


# --- the files the pages name ------------------------------------------------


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


def _mcap_file(path: Path) -> None:
    """The stiff sample as one MCAP file (/wrench, /twist, /joint_states): a bag's storage."""
    folder = path.with_name(path.name + ".bag")
    write_ros2_bag(
        folder, sorted(_messages(humble(), ros1=False), key=lambda m: m[2]), storage="mcap"
    )
    shutil.move(next(folder.glob("*.mcap")), path)
    shutil.rmtree(folder)


def _echo_csv() -> bytes:
    """``ros2 topic echo --csv /wrench`` of the stiff sample: one WrenchStamped a line."""
    frame = stiff_frame()
    lines = []
    for time_s, force in zip(frame["time"], frame["force"]):
        ns = EPOCH_NS + round(time_s * 1e9)
        lines.append(f"{ns // 10**9},{ns % 10**9},tool,{force!r},1.0,2.0,0.1,0.2,0.3\n")
    return "".join(lines).encode()


def _force_table(path: Path) -> None:
    """Three force columns ``Fx``, ``Fy``, ``Fz`` (N) of the stiff sample's force, 500 Hz."""
    frame = stiff_frame()
    force = frame["force"].to_numpy()
    table = pd.DataFrame({"time": frame["time"], "Fx": force, "Fy": 0.5 * force, "Fz": -force})
    table.to_csv(path, index=False)


def _copy(source: Path) -> Callable[[Path], None]:
    def make(path: Path) -> None:
        shutil.copyfile(source, path)

    return make


def _shared_copy(relative: str) -> Callable[[Path], None]:
    def make(path: Path) -> None:
        shutil.copyfile(realdata(relative), path)

    return make


def _mkdir(path: Path) -> Path:
    path.mkdir(parents=True, exist_ok=True)
    return path


def _folder(path: Path, files: dict[str, Path]) -> None:
    _mkdir(path)
    for name, source in files.items():
        (path / name).symlink_to(source)


def _panda(path: Path) -> None:
    logs = realdata("panda-comanip")
    _folder(path, {p.name: p for p in logs.glob("symbol17_*")})


def _need_shared(words: list[str]) -> None:
    """Skip unless every shared log that ``words`` name is here."""
    for word in words:
        if word.startswith(str(REALDATA)):
            realdata(Path(word).relative_to(REALDATA).as_posix())


def _written_by(name: str) -> Callable[[Path], None]:
    """Make ``name`` by running the page command that writes it (``-o name``)."""

    def make(path: Path) -> None:
        words = next(w for c in COMMANDS if (w := c.words)[-2:] == ["-o", name])
        _need_shared(words)
        done = run(*words[1:-1], path)
        assert done.returncode == 0, done.stderr

    return make


def _tuning(path: Path) -> None:
    done = run("tune", "--fl", "2", "--fh", "15", "--rate", "500", "-o", path)
    assert done.returncode == 0, done.stderr


def _force_tuning(path: Path) -> None:
    trial = realdata("tecnalia-force/Trial_3.csv")
    args = ("--signal", "objectLeftFy", "--calm", "0:3.2", "--vibrating", "4:7.6", "-o", path)
    done = run("tune", "--from", trial, *args)
    assert done.returncode == 0, done.stderr


def _panda_labels(table: str) -> Callable[[Path], None]:
    """The Panda labels table ``train`` or ``held`` of tests/test_labels.py (logs absolute)."""

    def make(path: Path) -> None:
        import test_labels

        rows = test_labels.PANDA_TRAIN if table == "train" else test_labels.PANDA_HELD
        test_labels.panda_rows(rows).to_csv(path, index=False)

    return make


def _two_logs_tuning(path: Path) -> None:
    table = path.with_name("train.csv")
    if not table.exists():
        _panda_labels("train")(table)
    done = run("tune", "--labels", table, "--signal", "Fz", "-o", path)
    assert done.returncode == 0, done.stderr


def _page_files() -> dict[str, Callable[[Path], None]]:
    """The files the pages show whole: a ``toml`` block whose first line is ``# NAME``."""
    files: dict[str, Callable[[Path], None]] = {}
    for page in PAGES:
        for block in _blocks(page, "toml"):
            named = re.match(r"# (\S+\.toml)\n", block)
            if named:
                files[named.group(1)] = lambda path, text=block: path.write_text(text)
    return files


#: The pages' file names, and how this test makes each.
PLACEHOLDERS: dict[str, Callable[[Path], None]] = {
    "log.csv": _copy(SAMPLE / "stiff_interaction.csv"),
    "run.csv": _copy(SAMPLE / "stiff_interaction.csv"),
    "log.parquet": _copy(SAMPLE / "stiff_interaction.parquet"),
    "ft.csv": _force_table,
    "run.bag": _run_bag,
    "rosbag2_folder": _ros2_bag,
    "run.mcap": _mcap_file,
    "recording.mcap": _shared_copy("evo/nav2_turtlebot.mcap"),
    "logs": lambda path: _folder(
        path,
        {"a.csv": SAMPLE / "stiff_interaction.csv", "b.csv": SAMPLE / "smooth_interaction.csv"},
    ),
    "runs": lambda path: _mcap_file(_mkdir(path / "monday") / "run.mcap"),
    "bags": lambda path: (_run_bag(_mkdir(path) / "run.bag"), _ros2_bag(path / "ros2")),
    "panda": _panda,
    # files a command reads that an earlier command writes
    "tuning.toml": _tuning,
    "tuned.toml": _tuning,
    "fy.toml": _force_tuning,
    "panda.toml": _written_by("panda.toml"),
    "odom.toml": _written_by("odom.toml"),
    "train.csv": _panda_labels("train"),
    "held_out.csv": _panda_labels("held"),
    "two.toml": _two_logs_tuning,
    **_page_files(),
}

#: Commands that feed a pipe, and what they would print.
PRODUCERS: dict[str, Callable[[Path], bytes]] = {
    "tail -n +1 -f log.csv": lambda folder: (folder / "log.csv").read_bytes(),
    "ros2 topic echo --csv /wrench": lambda folder: _echo_csv(),
}


def _named(name: str, words: list[str]) -> bool:
    """Whether a word is the file ``name`` or a path inside it (``panda/x.csv``)."""
    return any(w == name or w.rstrip("/") == name or w.startswith(name + "/") for w in words)


class Files:
    """The placeholders, each made in one scratch folder the first time it is asked for."""

    def __init__(self, root: Path) -> None:
        self.root = root
        (root / "sample_data").symlink_to(SAMPLE)

    def get(self, name: str) -> Path:
        path = self.root / name
        if not path.exists() and not path.is_symlink():
            try:
                PLACEHOLDERS[name](path)
            except BaseException:  # a skip too: leave no half-made file for the next test
                if path.is_dir():
                    shutil.rmtree(path)
                path.unlink(missing_ok=True)
                raise
        return path


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Files:
    return Files(tmp_path_factory.mktemp("readme"))


# --- the tests ---------------------------------------------------------------


def test_the_pages_have_commands_and_every_one_is_run_or_accounted_for():
    firsts = {c.first for c in COMMANDS}
    assert len(COMMANDS) > 50
    assert {c.page for c in COMMANDS} >= {"README.md", "docs/inputs.md", "docs/survey.md"}
    assert firsts <= {"vibtool", "tail", "ros2", *NOT_RUN}, firsts


def test_the_pages_follow_a_growing_log_from_its_first_line():
    # `tail -f` starts at the last ten lines: the CSV header would be lost
    followed = [c.text for c in COMMANDS if c.first == "tail"]
    assert followed and all(c.startswith("tail -n +1 -f ") for c in followed), followed


def test_the_readme_keeps_ci_test_command_and_its_length():
    text = README.read_text()
    assert "pip install '.[test]' && python -m pytest" in text.splitlines()
    assert len(text.splitlines()) <= 300


def _runs(command: Command) -> bool:
    if any(word in command.text for word in NOT_RUN_WITH):
        return False
    return command.first not in NOT_RUN and (
        "|" in command.words or command.first not in NOT_RUN_ALONE
    )


@pytest.mark.parametrize("command", [c for c in COMMANDS if _runs(c)], ids=lambda c: str(c)[:80])
def test_page_command_runs(command: Command, files: Files, tmp_path: Path):
    producer, words, redirect = _split_command(command)
    assert words[0] == "vibtool", command
    _need_shared(words)
    # each command in a fresh folder of links to what it reads, so outputs never collide
    outputs = [words[i + 1] for i, w in enumerate(words[:-1]) if w in OUTPUTS]
    work = tmp_path / "work"
    work.mkdir()
    (work / "sample_data").symlink_to(SAMPLE)
    read = [w for w in words if w not in outputs] + ([] if producer is None else [producer])
    for name in PLACEHOLDERS:
        if _named(name, read) or (producer is not None and name in producer):
            (work / name).symlink_to(files.get(name))
    stdin = None
    if producer is not None:
        assert producer in PRODUCERS, f"no stand-in for {producer!r}: add one to PRODUCERS"
        stdin = PRODUCERS[producer](work)
    if "--foxglove" in words:
        # the page's port may be taken on a shared machine: any free one serves as well
        words[words.index("--foxglove") + 1] = "0"
    done = run(*words[1:], input=stdin, cwd=work)
    allowed = {0, 1} if any(gate in words for gate in GATES) else {0}
    assert done.returncode in allowed, (str(command), done.stderr.decode()[-2000:])
    assert b"Traceback" not in done.stderr
    if redirect is not None:
        (work / redirect).write_bytes(done.stdout)
    for name in outputs:
        produced = work / name
        assert produced.exists(), (str(command), name)
        assert produced.is_dir() or produced.stat().st_size > 0, (str(command), name)
    if redirect is not None and redirect.endswith(".csv"):
        rows = np.loadtxt(work / redirect, delimiter=",", skiprows=1)
        assert rows.shape[1] == 5 and np.isfinite(rows).all()
    if redirect is not None and redirect.endswith(".json"):
        assert json.loads((work / redirect).read_text())


# --- what the pages promise without running ----------------------------------

#: Each shell, set to refuse a glob that matches nothing (zsh does by default).
SHELLS = {
    "bash": ["bash", "--norc", "--noprofile", "-O", "failglob", "-c"],
    "zsh": ["zsh", "-f", "-c"],
}
_STUBBED = ("vibtool", "tail", "ros2", "pip", "python", "ruff", "mypy", "dask")
# One printf per program, ending its record with an empty word: the programs of a
# pipeline append to the file side by side, and one write each keeps them apart.
_STUBS = " ".join(
    f"{name}() {{ printf '%s\\0' {name} \"$@\" '' >> \"$OUT\"; }};" for name in _STUBBED
)


def _programs(words: list[str]) -> list[list[str]]:
    """The words each program of a command line is given: pipes and ``&&`` split it."""
    parts: list[list[str]] = [[]]
    for word in words:
        if word in ("|", "&&"):
            parts.append([])
        else:
            parts[-1].append(word)
    programs = []
    for part in parts:
        while part and _ENVIRONMENT.match(part[0]):
            part = part[1:]
        if ">" in part:
            at = part.index(">")
            part = part[:at] + part[at + 2 :]
        if part and part[0] in _STUBBED:
            programs.append(part)
    return programs


@pytest.mark.parametrize("shell", SHELLS)
def test_bash_and_zsh_give_each_command_its_words(shell: str, tmp_path: Path):
    """Run every command in the shell, each program a function that records its words.

    An unquoted glob (``/joint_states.velocity[2]``, ``objectLeftF*``) that matches
    no file is refused (zsh's default, bash's ``failglob``); one that matches a file
    changes the words, which the comparison with ``shlex`` sees.
    """
    if shutil.which(shell) is None:
        pytest.skip(f"{shell} is not installed")
    # completion lines run a command substitution and write to ~: tests/test_cli.py
    checked = [c for c in COMMANDS if "$(" not in c.text and "~" not in c.text]
    assert len(checked) > 50
    for command in checked:
        out = tmp_path / "words"
        out.write_bytes(b"")
        done = subprocess.run(
            [*SHELLS[shell], f"{_STUBS} {command.text}"],
            cwd=tmp_path,
            env={"OUT": str(out), "PATH": "/usr/bin:/bin"},
            capture_output=True,
            timeout=60,
        )
        assert done.returncode == 0, (str(command), done.stderr.decode())
        recorded = [r.split("\0") for r in out.read_text().split("\0\0")[:-1]]
        # the programs of a pipeline run side by side: their order in the file is not theirs
        assert sorted(recorded) == sorted(_programs(command.shell_words)), str(command)


#: A page's own headings, as GitHub makes anchors of them.
def _anchors(page: Path) -> set[str]:
    headings = re.findall(r"^#+ (.*)$", page.read_text(), flags=re.M)
    slugs = (
        re.sub(r"[^\w\- ]", "", h.lower().replace("`", "")).replace(" ", "-") for h in headings
    )
    return set(slugs)


def test_every_link_of_the_pages_leads_somewhere():
    broken = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+://", target):
                continue
            path, _, anchor = target.partition("#")
            linked = (page.parent / path).resolve() if path else page
            if not linked.exists() or (anchor and anchor not in _anchors(linked)):
                broken.append(f"{page.name}: {target}")
    assert not broken


_ROOTS = ("vibtool/", "tests/", "benchmarks/", "scripts/", "docs/", "sample_data/")


def test_every_file_the_pages_name_exists():
    missing = []
    for page in PAGES:
        text = page.read_text()
        for name in re.findall(r"`([\w./-]+)`", text):
            if name.startswith(_ROOTS):
                path = REPO / name
            elif name.endswith(".py") and "/" in name:
                path = REPO / "vibtool" / name  # a module named from the package
            else:
                continue
            if not path.exists():
                missing.append(f"{page.name}: {name}")
    assert not missing


def test_the_layout_table_names_modules_that_exist():
    """Each row of docs/architecture.md: a folder, then modules of that folder (or of vibtool/)."""
    rows = re.findall(
        r"^\| `(vibtool/[\w/]*)` \| (.*) \|$", (REPO / "docs/architecture.md").read_text(), re.M
    )
    assert len(rows) >= 10
    missing = []
    for folder, cell in rows:
        for name in re.findall(r"`([\w/]+\.py)`", cell):
            path = REPO / "vibtool" / name if "/" in name else REPO / folder / name
            if not path.exists():
                missing.append(f"{folder}: {name}")
    assert not missing
    named = {folder for folder, _ in rows}
    packages = {
        p.parent.relative_to(REPO).as_posix() + "/" for p in (REPO / "vibtool").rglob("__init__.py")
    }
    assert packages <= named
