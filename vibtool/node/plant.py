"""``simulate --ros2``: the plant as an rclpy node, the observer a ``vibtool node`` process."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import VibtoolError, number
from ..observer.config import ObserverConfig, config_to_toml
from ..outputs.timelines import topic_of
from .fields import message_class
from .ros import TICK, reliable_qos, start_node

#: Seconds to wait for the observer's node to come up, or for one eta in lock-step.
PATIENCE = 60.0
#: Seconds a run in real time waits at its end for the eta still on their way.
DRAIN = 1.0


class DdsLoop:
    """The plant's rclpy node; called as ``(config, sample_period)``, a ``vibtool node`` for one run.

    Each run publishes the measured velocity as ``geometry_msgs/msg/TwistStamped`` on
    ``/vibtool_plant/run<n>/twist`` (``twist.linear.x``, stamped ``k T_s`` after the
    run's start) and takes ``(index_raw, index, eta)`` from the node's stamped record.
    In lock-step each sample waits for its eta; with ``realtime`` sample ``k`` is
    published at ``k T_s`` and the newest eta by ``(k + 1) T_s`` is taken.

    Parameters
    ----------
    realtime : bool
        Pace the plant at its rate and count the eta that come too late.
    """

    def __init__(self, realtime: bool = False) -> None:
        self.realtime = realtime
        self.context: Any = None  # rclpy starts with the first run that needs the observer
        self.runs: list[_Run] = []
        self.missed = self.samples = 0
        self.worst_late = 0.0

    def __call__(self, config: ObserverConfig, sample_period: float) -> _Run:
        if self.context is None:
            self.context, self.node, self.executor = start_node("vibtool_plant")
        self._finish()
        self.runs.append(_Run(self, config, sample_period, len(self.runs)))
        return self.runs[-1]

    def spin_until(self, done: Callable[[], bool], until: float, run: _Run) -> bool:
        """Spin until ``done()`` or the monotonic time ``until``; whether it was done."""
        while not done():
            left = until - time.monotonic()
            run.check_alive()
            # once at least, so a plant behind its schedule still takes what has arrived
            self.executor.spin_once(timeout_sec=max(0.0, min(left, TICK)))
            if left <= 0:
                return done()
        return True

    def _finish(self) -> None:
        run = self.runs[-1] if self.runs else None
        if run is not None and not run.ended:
            if self.realtime:
                self.spin_until(lambda: len(run.arrived) >= run.k, time.monotonic() + DRAIN, run)
                run.count_deadlines()
            run.stop()

    def deadlines(self) -> dict[str, Any]:
        """The real-time runs' missed deadlines, for the report."""
        return {"missed": self.missed, "samples": self.samples, "worst_late_s": self.worst_late}

    def close(self) -> None:
        """Stop the last run's node, then this one."""
        if self.context is None:
            return
        try:
            self._finish()
        finally:
            for run in self.runs:
                run.kill()
            self.executor.shutdown()
            self.node.destroy_node()
            self.context.try_shutdown()


class _Run:
    """One run's ``vibtool node`` process, the plant's publisher and the record subscription."""

    def __init__(self, loop: DdsLoop, config: ObserverConfig, dt: float, n: int) -> None:
        self.loop, self.dt = loop, dt
        self.step_ns = round(dt * 1e9)
        self.folder = tempfile.TemporaryDirectory(prefix="vibtool-plant-")
        folder = Path(self.folder.name)
        (folder / "observer.toml").write_text(config_to_toml(config))
        topic = f"/vibtool_plant/run{n}/twist"
        signal_ = f"{topic}.twist.linear.x"
        self.log = open(folder / "node.log", "w+")  # noqa: SIM115  (closed by stop())
        command = [sys.executable, "-m", "vibtool", "node", "--signal", signal_]
        command += ["--config", str(folder / "observer.toml"), "--rate", repr(1.0 / dt)]
        command += ["--time-source", "header", "--name", f"vibtool_run{n}"]
        self.process = subprocess.Popen(command, stdout=self.log, stderr=subprocess.STDOUT)
        self.Twist = message_class("geometry_msgs/msg/TwistStamped", "vibtool simulate")
        qos = reliable_qos()
        node = loop.node
        self.publisher = node.create_publisher(self.Twist, topic, qos)
        record = message_class("sensor_msgs/msg/JointState", "vibtool simulate")
        self.subscription = node.create_subscription(
            record, topic_of(signal_), self._on_record, qos
        )
        self.got: dict[int, tuple[float, float, float]] = {}
        self.arrived: dict[int, float] = {}
        self.latest = (0.0, 0.0, 1.0)
        self.k = 0
        self.ended = False
        self.origin_ns = node.get_clock().now().nanoseconds
        self.start = 0.0
        try:
            up = loop.spin_until(
                lambda: (
                    self.publisher.get_subscription_count() >= 1
                    and self.subscription.get_publisher_count() >= 1
                ),
                time.monotonic() + PATIENCE,
                self,
            )
            if not up:
                raise VibtoolError(
                    f"the observer's vibtool node did not appear in {number(PATIENCE)} s"
                )
        except BaseException:
            self.kill()
            raise

    def _on_record(self, msg: Any) -> None:
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        k = (stamp - self.origin_ns) // self.step_ns
        _, raw, index, eta = msg.position
        self.got[k] = (raw, index, eta)
        self.arrived[k] = time.monotonic()
        if k >= max(self.got):
            self.latest = self.got[k]

    def update(self, t: float, y: float) -> tuple[float, float, float]:
        """Publish sample ``k``; its ``(index_raw, index, eta)``, or in real time the newest."""
        k, loop = self.k, self.loop
        if k == 0:
            self.start = time.monotonic()
        due = self.start + k * self.dt
        if loop.realtime:
            loop.spin_until(lambda: False, due, self)
        msg = self.Twist()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(
            self.origin_ns + k * self.step_ns, 10**9
        )
        msg.twist.linear.x = y
        self.publisher.publish(msg)
        self.k += 1
        if loop.realtime:
            loop.spin_until(lambda: k in self.got, due + self.dt, self)
            return self.latest
        if not loop.spin_until(lambda: k in self.got, time.monotonic() + PATIENCE, self):
            raise VibtoolError(
                f"no eta for sample {k} from the observer's node in {number(PATIENCE)} s"
            )
        return self.got[k]

    def count_deadlines(self) -> None:
        """Add this run's eta that came after the next sample was due to the loop's count."""
        now, loop = time.monotonic(), self.loop
        for k in range(self.k):
            late = self.arrived.get(k, now) - (self.start + (k + 1) * self.dt)
            if late > 0:
                loop.missed += 1
                loop.worst_late = max(loop.worst_late, late)
        loop.samples += self.k

    def check_alive(self) -> None:
        if self.process.poll() is not None:
            self.log.seek(0)
            said = [line for line in self.log.read().splitlines() if line.strip()]
            raise VibtoolError(
                f"the observer's vibtool node ended (status {self.process.returncode}): "
                f"{said[-1] if said else 'it said nothing'}"
            )

    def stop(self) -> None:
        """SIGINT the node and wait for it."""
        self.process.send_signal(signal.SIGINT)
        try:
            self.process.wait(PATIENCE)
        finally:
            self.kill()

    def kill(self) -> None:
        if self.ended:
            return
        self.ended = True
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self.log.close()
        self.folder.cleanup()
        node = self.loop.node
        node.destroy_publisher(self.publisher)
        node.destroy_subscription(self.subscription)
