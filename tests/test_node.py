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
import re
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
# from this session's pid: two sessions on one machine (two worktrees) do not share a domain
# test by test, which mixed one run's samples into the other's
_DOMAINS = itertools.count(os.getpid())

# A feeder: publishes samples from a JSON file, as many as each line of stdin asks for, once
# the node's subscription has matched; then waits. WrenchStamped on /wrench from
# [stamp_ns, force_z], JointState on /joint_states from [stamp_ns, names, velocities], or
# Float64 (no header) on /force from [_, value].
FEEDER = r"""
import json, sys
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

samples = json.load(open(sys.argv[1]))
kind = sys.argv[2]
joints = kind == "joints"
rclpy.init()
node = rclpy.create_node("feeder")
qos = QoSProfile(depth=len(samples) + 10, reliability=ReliabilityPolicy.RELIABLE)
if joints:
    pub = node.create_publisher(JointState, "/joint_states", qos)
elif kind == "float":
    pub = node.create_publisher(Float64, "/force", qos)
else:
    pub = node.create_publisher(WrenchStamped, "/wrench", qos)
print("ready", flush=True)
pos = 0
for line in sys.stdin:
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.02)
    for sample in samples[pos : pos + int(line)]:
        if kind == "float":
            pub.publish(Float64(data=sample[1]))
            continue
        msg = JointState() if joints else WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(sample[0], 10**9)
        msg.header.frame_id = "tool0"
        if joints:
            msg.name, msg.velocity = sample[1], sample[2]
        else:
            msg.wrench.force.z = sample[1]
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
def process(
    args: list[str], env: dict[str, str]
) -> Iterator[tuple[subprocess.Popen[str], Lines, Lines]]:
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


def feeder(
    tmp_path: Path, samples: list[list[Any]], env: dict[str, str], kind: str = "wrench"
) -> Any:
    script = tmp_path / "feeder.py"
    script.write_text(FEEDER)
    data = tmp_path / f"{kind}.json"
    data.write_text(json.dumps(samples))
    return process([sys.executable, str(script), str(data), kind], env)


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
            msgtype,
            topic,
            got.append,
            QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE),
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
    csv = tmp_path / f"samples{next(_DOMAINS)}.csv"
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
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(fake), os.environ.get("PYTHONPATH", "")]),
    }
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


def send(feed: subprocess.Popen[str], count: int) -> None:
    """Ask the feeder for its next ``count`` samples."""
    assert feed.stdin is not None
    feed.stdin.write(f"{count}\n")
    feed.stdin.flush()


@needs_rclpy
def test_bad_data_is_skipped_counted_and_reported(
    tmp_path: Path, ros_env: dict[str, str], probe: Probe
) -> None:
    """NaN, inf, a repeated and a backward time are skipped (η repeats), a gap is counted;
    /diagnostics says ERROR with the counts, a log line says them, SIGTERM ends it cleanly;
    the kept samples' η are analyze's of the kept samples."""
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Float64

    samples = samples_of(vibration(700))
    del samples[400:410]  # a gap of 11 T_s
    samples[300][1] = math.nan
    samples[310][1] = math.inf
    samples[320][0] = samples[319][0]  # the same time again
    samples[330][0] = samples[328][0]  # back in time
    skipped = {300, 310, 320, 330}
    etas = probe.listen(ETA_TOPIC, Float64)
    reports = probe.listen("/diagnostics", DiagnosticArray, depth=100)
    with node_process(ros_env, *OBSERVER) as (node, _, err):
        probe.matched(ETA_TOPIC, "/diagnostics")
        with feeder(tmp_path, samples, ros_env) as (feed, out, _):
            out.wait_for("ready", feed)
            send(feed, len(samples))
            probe.spin_until(lambda: len(etas) >= len(samples), "every eta")

            def counted() -> dict[str, str] | None:
                for array in reports:
                    values = {kv.key: kv.value for kv in array.status[0].values}
                    if values["messages"] == str(len(samples)):
                        return values
                return None

            probe.spin_until(lambda: counted() is not None, "a report of every message")
            err.wait_for("samples skipped", node)
        node.send_signal(signal.SIGTERM)
        assert node.wait(DEADLINE) == 0
        stderr = err.closed()
    values = counted()
    assert values is not None
    assert values["skipped_not_finite"] == "2"
    assert values["skipped_time_not_increasing"] == "2"
    assert values["gaps"] == "5"  # the gap, and the two steps around each skipped sample
    last = next(a.status[0] for a in reports if a.status[0].values[0].value == str(len(samples)))
    assert last.level == bytes([2]), last  # ERROR: skipped since the last report, or stale
    said = r"4 of \d+ samples skipped \(not finite 2, time not after the previous 2\); 5 gaps"
    assert re.search(said, stderr), stderr
    assert "stopped by SIGTERM after 690 messages" in stderr
    assert "Traceback" not in stderr
    got = np.array([m.data for m in etas])
    assert len(got) == len(samples)
    for k in skipped:  # a skipped sample repeats the previous η
        assert got[k] == got[k - 1]
    kept = [s for k, s in enumerate(samples) if k not in skipped]
    offline = analyze_eta(tmp_path, kept, *OBSERVER)
    np.testing.assert_array_equal(np.delete(got, sorted(skipped)), offline["eta"])


@needs_rclpy
@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_stop_signal_ends_cleanly(ros_env: dict[str, str], stop: signal.Signals) -> None:
    """SIGINT and SIGTERM end a waiting node with status 0 and no traceback."""
    with node_process(ros_env, "--preset", "iad") as (node, out, err):
        err.wait_for("waiting for /wrench", node)
        node.send_signal(stop)
        assert node.wait(DEADLINE) == 0
        stderr = err.closed()
    assert "Traceback" not in stderr
    assert stderr.splitlines()[-1] == f"vibtool node: stopped by {stop.name} after 0 messages"


@needs_rclpy
def test_type_without_the_field_is_an_error_listing_fields(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    """A field the topic's type lacks: one Error line, at start, listing the fields."""
    with feeder(tmp_path, samples_of(np.zeros(3)), ros_env) as (feed, out, _):
        out.wait_for("ready", feed)
        cmd = [*vibtool_command(), "node", "--signal", "/wrench.wrench.force.q"]
        done = subprocess.run(cmd, capture_output=True, text=True, env=ros_env, timeout=DEADLINE)
    assert done.returncode == 2
    errors = [line for line in done.stderr.splitlines() if line.startswith("Error:")]
    assert len(errors) == 1 and done.stderr.splitlines()[-1] == errors[0], done.stderr
    assert (
        "topic /wrench (geometry_msgs/msg/WrenchStamped) has no field 'wrench.force.q'" in errors[0]
    )
    assert "wrench.force.x, wrench.force.y, wrench.force.z, wrench.torque.x" in errors[0]
    assert "Traceback" not in done.stderr


@needs_rclpy
def test_parameters_set_at_run_time(tmp_path: Path, ros_env: dict[str, str], probe: Probe) -> None:
    """v_min and v_max set by a parameter client change η from the next sample; a window,
    or v_min above v_max, is refused with the reason and changes nothing."""
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    from std_msgs.msg import Float64

    from vibtool import preset
    from vibtool.observer.offline import control_ratio

    samples = samples_of(vibration(700))
    etas = probe.listen(ETA_TOPIC, Float64)
    indices = probe.listen(INDEX_TOPIC, Float64)
    client = AsyncParameterClient(probe.node, "vibtool")

    def set_params(**values: float) -> Any:
        future = client.set_parameters([Parameter(k, value=v) for k, v in values.items()])
        probe.spin_until(future.done, "the parameter service")
        return future.result().results

    with node_process(ros_env, *OBSERVER, "--rate", "500") as (node, _, err):
        probe.matched(ETA_TOPIC, INDEX_TOPIC)
        probe.spin_until(lambda: client.services_are_ready(), "the parameter services")
        with feeder(tmp_path, samples, ros_env) as (feed, out, _):
            out.wait_for("ready", feed)
            send(feed, 300)
            probe.spin_until(lambda: len(etas) >= 300 and len(indices) >= 300, "300 eta")
            (window,) = set_params(wide_window=0.5)
            (crossed,) = set_params(v_min=100.0)
            both = set_params(v_min=2, v_max=10)  # integers, as `ros2 param set` sends 2
            send(feed, 400)
            probe.spin_until(lambda: len(etas) >= 700 and len(indices) >= 700, "700 eta")
        node.send_signal(signal.SIGINT)
        assert node.wait(DEADLINE) == 0
    assert not window.successful
    assert "restart the node with --wide-window" in window.reason
    assert not crossed.successful and "must be smaller than v_max" in crossed.reason
    assert all(r.successful for r in both)
    eta = np.array([m.data for m in etas])
    index = np.array([m.data for m in indices])
    slider = preset("slider")
    before = control_ratio(index[:300], slider.v_min, slider.v_max, slider.eta_min)
    after = control_ratio(index[300:], 2.0, 10.0, slider.eta_min)
    np.testing.assert_array_equal(eta[:300], before)
    np.testing.assert_array_equal(eta[300:], after)
    assert (after < control_ratio(index[300:], slider.v_min, slider.v_max, slider.eta_min)).any()


@needs_rclpy
def test_fail_above_exits_1_after_the_crossing_sample(
    tmp_path: Path, ros_env: dict[str, str], probe: Probe
) -> None:
    """--fail-above: exit 1 once the first index above it has been published, and say so."""
    from std_msgs.msg import Float64

    samples = samples_of(vibration(700))
    indices = probe.listen(INDEX_TOPIC, Float64)
    with node_process(ros_env, *OBSERVER, "--rate", "500", "--fail-above", "5") as (node, _, err):
        probe.matched(INDEX_TOPIC)
        with feeder(tmp_path, samples, ros_env) as (feed, out, _):
            out.wait_for("ready", feed)
            send(feed, len(samples))
            assert node.wait(DEADLINE) == 1
            stderr = err.closed()
            probe.spin_until(lambda: bool(indices) and indices[-1].data > 5, "the crossing")
    index = np.array([m.data for m in indices])
    assert (index[:-1] <= 5).all()
    assert "exceeds --fail-above 5" in stderr.splitlines()[-1]
    assert "Traceback" not in stderr


@needs_rclpy
def test_pattern_names_each_joint_by_name(
    tmp_path: Path, ros_env: dict[str, str], probe: Probe
) -> None:
    """/joint_states.velocity[*]: a signal per joint, found by name in every message (the
    order changes halfway), each η equal to analyze of that joint's samples."""
    from sensor_msgs.msg import JointState

    n = 600
    first, second = vibration(n, seed=4), 0.5 * vibration(n, seed=5)
    samples = samples_of(first)
    for k, sample in enumerate(samples):  # the second half lists the joints the other way round
        pair = [("shoulder", float(first[k])), ("elbow", float(second[k]))]
        names, values = zip(*(pair if k < n // 2 else pair[::-1]))
        samples[k] = [sample[0], list(names), list(values)]
    # each joint's stamped record says which input it answers, so no answer can be taken
    # for another: the first input's go out as their publishers are made, and the probe may
    # not have matched them yet (under load it had not)
    topics = {j: f"/vibtool/joint_states/velocity/{j}" for j in ("shoulder", "elbow")}
    got = {joint: probe.listen(topic, JointState) for joint, topic in topics.items()}
    last = samples[-1][0]
    signal_ = "/joint_states.velocity[*]"
    with process([*vibtool_command(), "node", "--signal", signal_, *OBSERVER], ros_env) as (
        node,
        _,
        err,
    ):
        with feeder(tmp_path, samples, ros_env, "joints") as (feed, out, _):
            out.wait_for("ready", feed)
            send(feed, 1)  # the first message makes the signals (and their publishers)
            err.wait_for("watching /joint_states.velocity[elbow]", node)
            probe.matched(*topics.values())
            send(feed, n - 1)
            probe.spin_until(
                lambda: all(r and _stamp_ns(r[-1]) == last for r in got.values()), "every record"
            )
        node.send_signal(signal.SIGINT)
        assert node.wait(DEADLINE) == 0
    for joint, values in (("shoulder", first), ("elbow", second)):
        offline = analyze_eta(tmp_path, samples_of(values), *OBSERVER)
        k = [(_stamp_ns(m) - samples[0][0]) // 2_000_000 for m in got[joint]]
        assert k == list(range(n - len(k), n)) and len(k) >= n - 1  # in order, none lost after
        # the index differs between the joints, so a lookup by position would show here
        np.testing.assert_array_equal([m.position[2] for m in got[joint]], offline["index"][k])
        np.testing.assert_array_equal([m.position[3] for m in got[joint]], offline["eta"][k])


def _stamp_ns(message: Any) -> int:
    return message.header.stamp.sec * 10**9 + message.header.stamp.nanosec


@needs_rclpy
def test_record_holds_inputs_and_outputs(
    tmp_path: Path, ros_env: dict[str, str], probe: Probe
) -> None:
    """--record: analyze of the recorded input topic gives the η recorded beside it, and the
    η the node published; both read back by analyze's own MCAP reader."""
    from std_msgs.msg import Float64

    samples = samples_of(vibration(400))
    etas = probe.listen(ETA_TOPIC, Float64)
    rec = tmp_path / "run.mcap"
    with node_process(ros_env, *OBSERVER, "--rate", "500", "--record", str(rec)) as (node, _, e):
        probe.matched(ETA_TOPIC)
        with feeder(tmp_path, samples, ros_env) as (feed, out, _):
            out.wait_for("ready", feed)
            send(feed, len(samples))
            probe.spin_until(lambda: len(etas) >= len(samples), "every eta")
        assert not rec.exists()  # written beside its name until the node stops
        node.send_signal(signal.SIGTERM)
        assert node.wait(DEADLINE) == 0, e.closed()

    def timeline(signal_: str) -> dict[str, np.ndarray]:
        out = tmp_path / f"{next(_DOMAINS)}.csv"
        done = run_process("analyze", rec, "--signal", signal_, *OBSERVER, "-o", out, "--force")
        assert done.returncode == 0, done.stderr.decode()
        table = np.genfromtxt(out, delimiter=",", names=True)
        return {name: np.asarray(table[name]) for name in ("value", "eta")}

    offline = timeline(SIGNAL)
    recorded = timeline("/vibtool/wrench/wrench/force/z.eta")["value"]
    published = np.array([m.data for m in etas])
    np.testing.assert_array_equal(offline["value"], [v for _, v in samples])
    np.testing.assert_array_equal(recorded, published)
    np.testing.assert_array_equal(offline["eta"], published)
    assert published.min() < 1


@needs_rclpy
def test_log_time_namespace_name_and_sensor_data_qos(
    tmp_path: Path, ros_env: dict[str, str], probe: Probe
) -> None:
    """A type without a header: times are when the node received each message (its record's
    stamps), and η is the whole-array observer's of those times; outputs and parameters live under the
    node's namespace and name; a best-effort subscription takes a reliable publisher."""
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    from vibtool import observe, preset

    samples = samples_of(vibration(300))
    ns = "/arm/vibtool/force/data"
    etas = probe.listen(f"{ns}/eta", Float64)
    records = probe.listen(ns, JointState)
    args = ["--signal", "/force.data", "--preset", "slider", "--rate", "500", "--qos"]
    args += ["sensor-data", "--namespace", "/arm", "--name", "vib"]
    with process([*vibtool_command(), "node", *args], ros_env) as (node, _, err):
        probe.matched(f"{ns}/eta", ns)
        from rclpy.parameter_client import AsyncParameterClient

        client = AsyncParameterClient(probe.node, "/arm/vib")
        probe.spin_until(client.services_are_ready, "the node's parameters under /arm/vib")
        future = client.get_parameters(["v_min"])
        probe.spin_until(future.done, "v_min")
        assert future.result().values[0].double_value == preset("slider").v_min
        with feeder(tmp_path, samples, ros_env, "float") as (feed, out, _):
            out.wait_for("ready", feed)
            for k in range(len(samples)):  # one at a time: best effort keeps only 5
                send(feed, 1)
                probe.spin_until(lambda k=k: len(records) > k, f"record {k}")
            probe.spin_until(lambda: len(etas) >= len(samples), "every eta")
        node.send_signal(signal.SIGINT)
        assert node.wait(DEADLINE) == 0
    assert "subscribed to /force (std_msgs/msg/Float64)" in err.text
    assert all(r.name == ["value", "index_raw", "index", "eta"] for r in records)
    stamps = np.array([r.header.stamp.sec * 10**9 + r.header.stamp.nanosec for r in records])
    assert [r.position[0] for r in records] == [v for _, v in samples]
    assert (np.diff(stamps) > 0).all()  # receipt times
    eta = np.array([m.data for m in etas])
    np.testing.assert_array_equal(eta, [r.position[3] for r in records])
    t = np.array([(ns - int(stamps[0])) / 10**9 for ns in stamps.tolist()])
    whole = observe(t, np.array([v for _, v in samples]), preset("slider"), sample_period=0.002)
    np.testing.assert_array_equal([r.position[2] for r in records], whole.index)
    np.testing.assert_array_equal(eta, whole.eta)


@needs_rclpy
def test_header_time_asked_of_a_type_without_header(
    tmp_path: Path, ros_env: dict[str, str]
) -> None:
    with feeder(tmp_path, samples_of(np.zeros(3)), ros_env, "float") as (feed, out, _):
        out.wait_for("ready", feed)
        cmd = [*vibtool_command(), "node", "--signal", "/force.data", "--time-source", "header"]
        done = subprocess.run(cmd, capture_output=True, text=True, env=ros_env, timeout=DEADLINE)
    assert done.returncode == 2
    assert done.stderr.splitlines()[-1] == (
        "Error: topic /force (std_msgs/msg/Float64) has no header, so its times cannot come "
        "from header.stamp; pass --time-source log"
    )
