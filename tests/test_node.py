"""``vibtool node`` on a real DDS graph: real processes, a real publisher, η collected by rclpy.

Every test runs on the loopback interface only (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``)
and in a ROS domain of its own (per xdist worker and test), so parallel tests do not hear
each other. Discovery is waited for by polling matched counts, never by sleeping; every wait
has a deadline. The tests skip where rclpy cannot be imported, except the one that checks
what a user without it sees.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from cli_helpers import run_process, vibtool_command

try:
    import rclpy  # noqa: F401

    HAVE_RCLPY = True
except ImportError:
    HAVE_RCLPY = False

needs_rclpy = pytest.mark.skipif(not HAVE_RCLPY, reason="rclpy is not importable")

#: Seconds any one wait may take (the machine is shared: starting a process can take seconds).
DEADLINE = 90.0
#: The flags both the node and analyze get: the slider's windows, the index rising fast.
OBSERVER = ("--preset", "slider", "--rise-limit", "2000", "--fall-limit", "2000")
ETA_TOPIC = "/vibtool/wrench/wrench/force/z/eta"
INDEX_TOPIC = "/vibtool/wrench/wrench/force/z/index"
SIGNAL = "/wrench.wrench.force.z"
_DOMAINS = itertools.count()

# A feeder: publishes WrenchStamped samples [[stamp_ns, value], ...] from a JSON file, as many
# as each line of stdin asks for, once the node's subscription has matched; then waits.
FEEDER = r"""
import json, sys
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import WrenchStamped

samples = json.load(open(sys.argv[1]))
rclpy.init()
node = rclpy.create_node("feeder")
pub = node.create_publisher(
    WrenchStamped, "/wrench", QoSProfile(depth=len(samples) + 10, reliability=ReliabilityPolicy.RELIABLE)
)
print("ready", flush=True)
pos = 0
for line in sys.stdin:
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.02)
    for stamp, value in samples[pos : pos + int(line)]:
        msg = WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
        msg.header.frame_id = "tool0"
        msg.wrench.force.z = value
        pub.publish(msg)
    pos += int(line)
    print("sent", pos, flush=True)
"""


class Lines:
    """What a process writes on one pipe, read by a thread as it comes."""

    def __init__(self, pipe: Any) -> None:
        self.text = ""
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, args=(pipe,), daemon=True)
        self._thread.start()

    def _read(self, pipe: Any) -> None:
        for line in pipe:
            with self._lock:
                self.text += line

    def wait_for(self, needle: str, proc: subprocess.Popen[str]) -> None:
        deadline = time.monotonic() + DEADLINE
        while needle not in self.text:
            assert proc.poll() is None or needle in self.text, self.text[-2000:]
            assert time.monotonic() < deadline, f"no {needle!r} in: {self.text[-2000:]}"
            time.sleep(0.02)  # reading a pipe, not waiting for discovery

    def closed(self) -> str:
        self._thread.join(DEADLINE)
        return self.text


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """Loopback only, and a domain of this test's own (this process and its children)."""
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").lstrip("gw") or 0)
    domain = 10 + 20 * (worker % 4) + next(_DOMAINS) % 20  # up to 89: Fast DDS allows 232
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    return dict(os.environ)


@contextlib.contextmanager
def process(args: list[str], env: dict[str, str]) -> Iterator[tuple[subprocess.Popen[str], Lines, Lines]]:
    """A real process with pipes; killed at the end if still running."""
    proc = subprocess.Popen(
        args,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        yield proc, Lines(proc.stdout), Lines(proc.stderr)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=DEADLINE)


def node_process(env: dict[str, str], *args: str) -> contextlib.AbstractContextManager[Any]:
    return process([*vibtool_command(), "node", "--signal", SIGNAL, *args], env)


def feeder(tmp_path: Path, samples: list[list[Any]], env: dict[str, str]) -> Any:
    script = tmp_path / "feeder.py"
    script.write_text(FEEDER)
    data = tmp_path / "samples.json"
    data.write_text(json.dumps(samples))
    return process([sys.executable, str(script), str(data)], env)


class Probe:
    """An rclpy node in this process: subscribes to topics and collects what arrives."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.got: dict[str, list[Any]] = {}
        self.subs: dict[str, Any] = {}

    def listen(self, topic: str, msgtype: Any, depth: int = 2000) -> list[Any]:
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        got = self.got.setdefault(topic, [])
        self.subs[topic] = self.node.create_subscription(
            msgtype, topic, got.append, QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        )
        return got

    def spin_until(self, done: Callable[[], bool], what: str) -> None:
        deadline = time.monotonic() + DEADLINE
        while not done():
            assert time.monotonic() < deadline, f"timed out waiting for {what}"
            self.executor.spin_once(timeout_sec=0.05)

    def matched(self, *topics: str) -> None:
        """Wait until each subscription has matched a publisher (discovery is done)."""
        self.spin_until(
            lambda: all(self.subs[t].get_publisher_count() >= 1 for t in topics),
            f"publishers of {topics}",
        )

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def probe(ros_env: dict[str, str]) -> Iterator[Probe]:
    p = Probe()
    yield p
    p.close()


def samples_of(values: np.ndarray, start_ns: int = 1_750_000_000_123_456_789) -> list[list[Any]]:
    """``[stamp_ns, value]`` at 500 Hz from ``start_ns``."""
    return [[start_ns + 2_000_000 * k, float(v)] for k, v in enumerate(values)]


def vibration(n: int, seed: int = 3) -> np.ndarray:
    """A 10 Hz oscillation whose amplitude grows, on noise: η falls below 1 on the way."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    return 0.012 * (k / n) * np.sin(2 * np.pi * 10 * k * 0.002) + rng.normal(0, 1e-4, n)


def analyze_eta(tmp_path: Path, samples: list[list[Any]], *flags: str) -> dict[str, np.ndarray]:
    """``vibtool analyze`` of the samples as CSV (time in s from the first stamp, exactly)."""
    csv = tmp_path / "samples.csv"
    origin = samples[0][0]
    rows = [f"{(ns - origin) / 10**9!r},{float(v)!r}" for ns, v in samples]
    csv.write_text("time,value\n" + "\n".join(rows) + "\n")
    out = tmp_path / "timeline.csv"
    done = run_process("analyze", csv, "--signal", "value", *flags, "-o", out, "--force")
    assert done.returncode == 0, done.stderr.decode()
    table = np.genfromtxt(out, delimiter=",", names=True)
    return {name: np.asarray(table[name]) for name in ("index", "eta")}


def test_without_rclpy_one_error_line(tmp_path: Path) -> None:
    """A Python where rclpy cannot be imported: one Error line saying how to install it."""
    fake = tmp_path / "nothing"
    fake.mkdir()
    (fake / "rclpy.py").write_text("raise ImportError('No module named rclpy')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(fake), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [*vibtool_command(), "node", "--signal", SIGNAL],
        capture_output=True,
        text=True,
        env=env,
        timeout=DEADLINE,
    )
    assert done.returncode == 2
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), done.stderr
    assert "pip install 'vibtool[ros2]'" in lines[0]


@needs_rclpy
def test_eta_equals_analyze(tmp_path: Path, ros_env: dict[str, str], probe: Probe) -> None:
    """One η per message, in order, equal to vibtool analyze of the same samples, every one."""
    from std_msgs.msg import Float64

    samples = samples_of(vibration(700))
    etas = probe.listen(ETA_TOPIC, Float64)
    indices = probe.listen(INDEX_TOPIC, Float64)
    with node_process(ros_env, *OBSERVER) as (node, _, err):
        err.wait_for("waiting for /wrench", node)  # the node is up before any publisher
        probe.matched(ETA_TOPIC, INDEX_TOPIC)
        with feeder(tmp_path, samples, ros_env) as (feed, out, _):
            out.wait_for("ready", feed)
            feed.stdin.write(f"{len(samples)}\n")
            feed.stdin.flush()
            probe.spin_until(lambda: len(etas) >= len(samples), "every eta")
            probe.spin_until(lambda: len(indices) >= len(samples), "every index")
            assert "subscribed to /wrench (geometry_msgs/msg/WrenchStamped)" in err.text
        node.send_signal(signal.SIGINT)
        assert node.wait(DEADLINE) == 0
    offline = analyze_eta(tmp_path, samples, *OBSERVER)
    got_eta = np.array([m.data for m in etas])
    assert len(etas) == len(samples)  # none extra
    assert offline["eta"].min() < 0.9  # the run does vibrate: the comparison means something
    np.testing.assert_array_equal(got_eta, offline["eta"])
    np.testing.assert_array_equal(np.array([m.data for m in indices]), offline["index"])
