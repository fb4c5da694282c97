"""Round trip of ``vibtool node``: from publishing an input to receiving its η, beside a bare echo.

One process publishes ``geometry_msgs/msg/WrenchStamped`` on ``/wrench`` at a fixed rate;
two other processes answer each message: ``vibtool node`` (its record of the index and η on
``/vibtool/wrench/wrench/force/z``, published right after η, stamped with the input's stamp,
which says which input it answers) and a bare rclpy node that republishes the force as
``std_msgs/msg/Float64`` on ``/echo``. Both answer the same messages in the same run, so
the load of the machine weighs on both alike; the echo's answer carries the input's number.
Answers that never come (a reliable keep-last queue of 1000 overflowed) are counted. Run::

    python benchmarks/bench_node.py [--rates 500 1000] [--messages 3000]

Loopback only (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) in domain ``--domain``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ECHO = r"""
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import Float64

rclpy.init()
node = rclpy.create_node("echo")
qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
pub = node.create_publisher(Float64, "/echo", qos)
node.create_subscription(
    WrenchStamped, "/wrench", lambda m: pub.publish(Float64(data=m.wrench.force.z)), qos
)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
    pass
"""

#: The node's stamped record of value, index_raw, index and η (sensor_msgs/msg/JointState).
RECORD = "/vibtool/wrench/wrench/force/z"


def vibtool_command() -> list[str]:
    beside = Path(sys.executable).with_name("vibtool")
    return [str(beside)] if beside.exists() else [sys.executable, "-m", "vibtool"]


def measure(rate: float, messages: int) -> dict[str, np.ndarray]:
    """Round trips (s) of each answerer at ``rate`` Hz over ``messages`` inputs."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    node = rclpy.create_node("bench")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    pub = node.create_publisher(WrenchStamped, "/wrench", qos)
    # arrival times of the answers to input k: the node's record (its η, with the input's
    # stamp, which says which input it answers) and the echo (the input's number)
    eta_at: dict[int, int] = {}
    echo_at: dict[int, int] = {}
    period = 1e9 / rate
    stamp0 = time.time_ns()

    def on_record(m: JointState) -> None:
        ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        eta_at.setdefault(round((ns - stamp0) / period), time.perf_counter_ns())

    subs = [
        node.create_subscription(JointState, RECORD, on_record, qos),
        node.create_subscription(
            Float64, "/echo", lambda m: echo_at.setdefault(int(m.data), time.perf_counter_ns()), qos
        ),
    ]
    deadline = time.monotonic() + 120
    while pub.get_subscription_count() < 2 or any(s.get_publisher_count() < 1 for s in subs):
        assert time.monotonic() < deadline, "discovery did not finish"
        executor.spin_once(timeout_sec=0.05)
    sent = []
    start = time.perf_counter_ns() + 100_000_000
    for k in range(messages):
        due = start + round(k * period)
        while (now := time.perf_counter_ns()) < due:
            executor.spin_once(timeout_sec=(due - now) / 1e9)
        msg = WrenchStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp0 + round(k * period), 10**9)
        msg.wrench.force.z = float(k)  # the echo's answer says which input it answers
        sent.append(time.perf_counter_ns())
        pub.publish(msg)
    quiet = time.monotonic() + 5  # answers still coming: wait until 5 s without any
    while (len(eta_at) < messages or len(echo_at) < messages) and time.monotonic() < quiet:
        before = len(eta_at) + len(echo_at)
        executor.spin_once(timeout_sec=0.05)
        if len(eta_at) + len(echo_at) > before:
            quiet = time.monotonic() + 5
    executor.shutdown()
    node.destroy_node()
    sent_at = np.array(sent)
    return {
        name: (np.array([got[k] for k in sorted(got)]) - sent_at[sorted(got)]) / 1e9
        for name, got in (("vibtool node", eta_at), ("rclpy echo", echo_at))
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rates", type=float, nargs="+", default=[500.0, 1000.0])
    parser.add_argument("--messages", type=int, default=3000)
    parser.add_argument("--domain", type=int, default=77)
    args = parser.parse_args()
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    import rclpy

    with tempfile.TemporaryDirectory() as tmp:
        echo_py = Path(tmp, "echo.py")
        echo_py.write_text(ECHO)
        print(f"{'rate Hz':>6} {'answerer':<13} {'p50 ms':>7} {'p99 ms':>7} {'max ms':>7}")
        for rate in args.rates:
            # a fresh pair per rate: --rate gives the node T_s, so η comes from the first message
            cmd = [*vibtool_command(), "node", "--signal", "/wrench.wrench.force.z"]
            node = subprocess.Popen([*cmd, "--preset", "slider", "--rate", str(rate)])
            echo = subprocess.Popen([sys.executable, str(echo_py)])
            rclpy.init()
            try:
                trips = measure(rate, args.messages)
            finally:
                rclpy.shutdown()
                for proc in (node, echo):
                    proc.terminate()
                    proc.wait(30)
            p99 = {}
            for name, t in trips.items():
                p50, p99[name], top = np.percentile(t, [50, 99, 100]) * 1e3
                lost = args.messages - t.size
                print(
                    f"{rate:>6g} {name:<13} {p50:>7.3f} {p99[name]:>7.3f} {top:>7.3f}"
                    f"{f'  ({lost} answers lost)' if lost else ''}"
                )
            bound = max(2.0, 2 * p99["rclpy echo"])
            ok = "within" if p99["vibtool node"] <= bound else "OVER"
            print(
                f"{'':>6} p99 ratio node/echo {p99['vibtool node'] / p99['rclpy echo']:.2f}; "
                f"bound max(2 ms, 2 x echo p99) = {bound:.3f} ms: {ok}"
            )


if __name__ == "__main__":
    main()
