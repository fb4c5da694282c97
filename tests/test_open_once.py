"""One ``vibtool analyze`` opens its log once, and a damaged length is refused before it is allocated.

The opens are counted in a real ``vibtool analyze`` process by an audit hook
(:func:`sys.addaudithook`, event ``open``) on logs written here by the formats'
own writers: a ROS 1 bag, ROS 2 bags of mcap and sqlite3 storage (a folder: its
metadata.yaml and its storage file once each; SQLite opens its database in C,
where no audit event is raised, and no Python ``sqlite3.connect`` happens), a
bare ROS 2 ``.mcap`` storage file and an MCAP file of the ``mcap`` writer. A
pattern makes analyze list the log before it reads it.
"""

from __future__ import annotations

import json
import math
import shutil
import struct
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
from bag_helpers import EPOCH_NS, stiff_ros1_bag, stiff_ros2_bag, write_json_mcap

_COUNT = """
import collections, json, sys
root = sys.argv[1]
seen = collections.Counter()
def hook(event, args):
    if event in ("open", "sqlite3.connect") and args and str(args[0]).startswith(root):
        seen[event + " " + str(args[0])[len(root) + 1:]] += 1
sys.addaudithook(hook)
from vibtool.cli import main
sys.argv = ["vibtool", *sys.argv[2:]]
try:
    main()
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "opens": seen}))
"""


def _opens(root: Path, *args: object) -> Counter[str]:
    done = subprocess.run(
        [sys.executable, "-c", _COUNT, str(root), *map(str, args)],
        capture_output=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr.decode()
    got = json.loads(done.stdout.decode().splitlines()[-1])
    assert got["code"] in (0, 1), done.stderr.decode()
    return Counter(got["opens"])


def _json_mcap(path: Path) -> Path:
    records = []
    for k in range(2000):
        ns = EPOCH_NS + k * 1_000_000
        records.append(("/a", ns, {"x": math.sin(0.044 * k), "y": math.cos(0.003 * k)}))
        records.append(("/b", ns + 1000, {"z": 0.5 * math.sin(0.069 * k)}))
    return write_json_mcap(path, records)


def _bare_mcap(path: Path) -> Path:
    folder = stiff_ros2_bag(path.parent / "made", storage="mcap")
    (storage,) = folder.glob("*.mcap")
    return Path(shutil.copy(storage, path))


STIFF = ("/wrench.wrench.force.*", "--signal", "/twist.twist.linear.x")
CASES = {
    "ros1": (lambda d: stiff_ros1_bag(d / "stiff.bag"), STIFF, {"stiff.bag": 1}),
    "ros2_mcap": (
        lambda d: stiff_ros2_bag(d / "bag", storage="mcap"),
        STIFF,
        {"bag/metadata.yaml": 1, "bag/bag.mcap": 1},
    ),
    "ros2_sqlite3": (
        lambda d: stiff_ros2_bag(d / "bag", storage="sqlite3"),
        STIFF,
        {"bag/metadata.yaml": 1},
    ),
    "ros2_mcap_file": (lambda d: _bare_mcap(d / "stiff.mcap"), STIFF, {"stiff.mcap": 1}),
    "json_mcap": (
        lambda d: _json_mcap(d / "plain.mcap"),
        ("/a.*", "--signal", "/b.z"),
        {"plain.mcap": 1},
    ),
}


@pytest.mark.parametrize("kind", list(CASES))
def test_analyze_opens_each_file_of_its_log_once(tmp_path: Path, kind: str) -> None:
    make, signals, expected = CASES[kind]
    (tmp_path / "log").mkdir()
    log = make(tmp_path / "log")
    out = tmp_path / "out"
    out.mkdir()
    opens = _opens(tmp_path / "log", "analyze", log, "--signal", *signals, "-o", out / "t.csv")
    assert opens == Counter({f"open {name}": n for name, n in expected.items()})
    assert (out / "t.csv").stat().st_size > 0


# ---------------------------------------------------------------- the guard against damaged lengths

_READ = """
import resource, sys
import vibtool.readers
from vibtool.errors import InputError
from vibtool.readers import inventory
soft, hard = resource.getrlimit(resource.RLIMIT_AS)
with open("/proc/self/status") as status:
    size = next(int(l.split()[1]) * 1024 for l in status if l.startswith("VmSize:"))
# a gigabyte more than the process has: a damaged length allocated is a MemoryError
resource.setrlimit(resource.RLIMIT_AS, (size + 2**30, hard))
try:
    inventory(sys.argv[1])
except InputError as exc:
    print("refused:", exc)
"""


def _refusal(path: Path) -> str:
    done = subprocess.run(
        [sys.executable, "-c", _READ, str(path)], capture_output=True, timeout=120
    )
    assert done.returncode == 0 and b"MemoryError" not in done.stderr, done.stderr.decode()
    return done.stdout.decode()


def test_a_bag_header_of_gigabytes_is_refused_not_allocated(tmp_path: Path) -> None:
    """rosbags reads the bag header record by its ``uint32`` length (byte 13): 4 GiB
    asked of a small file is refused by the size of the file."""
    bag = stiff_ros1_bag(tmp_path / "stiff.bag")
    data = bytearray(bag.read_bytes())
    struct.pack_into("<I", data, 13, 0xFFFFFF00)
    bag.write_bytes(bytes(data))
    said = _refusal(bag)
    assert f"says {0xFFFFFF00} bytes follow at byte 17" in said and f"of its {len(data)}" in said


def test_an_mcap_string_of_gigabytes_is_refused_not_allocated(tmp_path: Path) -> None:
    """``mcap`` reads a Schema's name by its ``uint32`` length from the file, inside a
    record it checked only against its own 4 GiB limit."""
    path = _json_mcap(tmp_path / "plain.mcap")
    data = bytearray(path.read_bytes())
    at = data.index(b"a_json") - 4  # the length of the first schema's name
    assert struct.unpack_from("<I", data, at)[0] == len("a_json")
    struct.pack_into("<I", data, at, 0xFFFFFF00)
    path.write_bytes(bytes(data))
    said = _refusal(path)
    assert f"says {0xFFFFFF00} bytes follow" in said and f"of its {len(data)}" in said
