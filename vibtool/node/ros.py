"""The ROS 2 node: subscriptions, publishers, parameters, diagnostics, its run loop (docs/robot.md).

rclpy loads when a node starts, so the rest of vibtool neither needs nor loads it.
"""

from __future__ import annotations

import math
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import InputError, VibtoolError
from ..outputs.timelines import FIELDS, topic_of
from ..readers.messages.rosmsg import resolve_path
from ..readers.patterns import is_pattern
from ..survey.configs import SignalConfigs
from .fields import (
    SignalSpec,
    expand_patterns,
    message_class,
    split_signal,
    typestore_of,
    value_of,
)
from .record import Recorder
from .tracker import LOG_PERIOD, Output, SignalTracker, assess, bad_line, refusal, set_live

#: The type of the stamped record of value, index_raw, index and eta.
RECORD_TYPE = "sensor_msgs/msg/JointState"
#: Depth of the reliable queues: a backlog this long is kept, not dropped.
DEPTH = 1000
#: Seconds the loop waits for work at most, so a stop signal is seen this soon.
TICK = 0.05


def _msg(msgtype: str) -> Any:
    return message_class(msgtype, "vibtool node")


def reliable_qos() -> Any:
    """Reliable, keep-last :data:`DEPTH`: a backlog is kept, not dropped."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        depth=DEPTH, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE
    )


def start_node(name: str, namespace: str | None = None) -> tuple[Any, Any, Any]:
    """A node in a context of its own, without rclpy's signal handlers: context, node, executor."""
    try:
        import rclpy
    except ImportError as exc:
        raise VibtoolError(
            f"vibtool node needs ROS 2's rclpy, which cannot be imported ({exc}): "
            "pip install 'vibtool[ros2]', or source a ROS 2 installation"
        ) from None
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node(name, namespace=namespace, context=context)
    except BaseException:
        context.try_shutdown()
        raise
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    return context, node, executor


@dataclass(frozen=True)
class NodeOptions:
    """How the node runs, as the command line gave it.

    Attributes
    ----------
    signals : tuple of str
        ``/topic.field.path`` of each signal.
    configs : SignalConfigs
        The observer's parameters, per signal (``--config`` tables).
    rate : float or None
        Input rate (Hz); None: ``T_s`` measured on the first samples.
    time_source : str
        ``auto``, ``header`` or ``log`` (when the node received the message).
    qos : str
        ``reliable`` (keep-last 1000) or ``sensor-data`` (ROS 2's profile), for the subscriptions.
    fail_above : float or None
        Stop, status 1, at the first index above this.
    name, namespace : str
        The node's.
    stale_after : float
        Seconds without input that make the diagnostics ERROR.
    record : str or None
        An MCAP file to write the inputs and outputs to (:mod:`vibtool.node.record`).
    overwrite : bool
        Replace an existing ``record`` file.
    """

    signals: tuple[str, ...]
    configs: SignalConfigs
    rate: float | None = None
    time_source: str = "auto"
    qos: str = "reliable"
    fail_above: float | None = None
    name: str = "vibtool"
    namespace: str = ""
    stale_after: float = 0.1
    record: str | None = None
    overwrite: bool = False


@dataclass(frozen=True)
class NodeResult:
    """How the node ended (``SIGINT``, ``SIGTERM``, ``fail_above``), after how many inputs."""

    reason: str
    messages: int
    # with fail_above: the signal whose index exceeded it, its index and time (s from its start)
    signal: str | None = None
    index: float | None = None
    time: float | None = None


@dataclass
class _Signal:
    spec: SignalSpec
    tracker: SignalTracker
    publishers: tuple[Any, ...] = ()  # eta, index, record
    last_seen: float | None = None  # monotonic time of its last message
    skipped_reported: int = 0  # skipped samples up to the last diagnostics
    bad_logged: int = 0  # bad samples up to the last log line
    logged_at: float = -math.inf
    channel: int = -1  # its channel in the --record file


class _ObserverNode:
    """The node's state; rclpy objects are made by :func:`run_node` and handed in."""

    def __init__(
        self,
        node: Any,
        options: NodeOptions,
        say: Callable[[str], None],
        recorder: Recorder | None,
    ):
        from rclpy.qos import qos_profile_sensor_data

        self.node, self.options, self.say = node, options, say
        self.recorder = recorder
        self.Float64, self.JointState = _msg("std_msgs/msg/Float64"), _msg(RECORD_TYPE)
        self.out_qos = reliable_qos()
        self.in_qos = self.out_qos if options.qos == "reliable" else qos_profile_sensor_data
        self.live: dict[str, float] = {}  # the parameters set while running
        self.signals: list[_Signal] = []
        self.topics: dict[str, list[_Signal]] = {}
        # per topic, the patterns (/joint_states.velocity[*]) its first message expands
        self.patterns: dict[str, list[str]] = {}
        for text in options.signals:
            topic = node.resolve_topic_name(split_signal(text).topic)
            self.topics.setdefault(topic, [])
            if is_pattern(text, table=False):
                self.patterns.setdefault(topic, []).append(text)
            else:
                self._add_signal(text, topic)
        self.waiting = set(self.topics)
        self.subscriptions: list[Any] = []
        self.failed: NodeResult | None = None
        self.messages = 0
        self.DiagnosticArray = _msg("diagnostic_msgs/msg/DiagnosticArray")
        self.diagnostics = node.create_publisher(self.DiagnosticArray, "/diagnostics", 10)
        node.create_timer(1.0, self.report)
        self._declare_parameters()

    def _add_signal(self, name: str, topic: str) -> None:
        sig = _Signal(
            split_signal(name),
            SignalTracker(self.options.configs.for_signal(name), self.options.rate),
        )
        base = topic_of(name).lstrip("/")
        sig.publishers = (
            self.node.create_publisher(self.Float64, f"{base}/eta", self.out_qos),
            self.node.create_publisher(self.Float64, f"{base}/index", self.out_qos),
            self.node.create_publisher(self.JointState, base, self.out_qos),
        )
        if self.recorder is not None:
            sig.channel = self.recorder.output_channel(name)
        if self.live:  # parameters set before this signal was known
            sig.tracker.config = sig.tracker.config.replace(**self.live)
        self.signals.append(sig)
        self.topics[topic].append(sig)

    # -- parameters --------------------------------------------------------------------------
    def _declare_parameters(self) -> None:
        ParameterDescriptor = _msg("rcl_interfaces/msg/ParameterDescriptor")
        first = self.signals[0].tracker.config if self.signals else self.options.configs.default
        for name, value in first.to_dict().items():
            why = refusal(name)
            text = why or "maps the index to eta; settable while the node runs"
            self.node.declare_parameter(
                name, value, ParameterDescriptor(description=text, dynamic_typing=True)
            )
        self.node.add_on_set_parameters_callback(self._on_set)

    def _on_set(self, params: list[Any]) -> Any:
        changes = [(p.name, p.value) for p in params]
        why = set_live([s.tracker for s in self.signals], changes)
        if why is None:
            self.live.update((name, float(value)) for name, value in changes)
        return _msg("rcl_interfaces/msg/SetParametersResult")(
            successful=why is None, reason=why or ""
        )

    # -- graph -------------------------------------------------------------------------------
    def find_topics(self) -> None:
        """Subscribe to each awaited topic that the graph now has."""
        if not self.waiting:
            return
        graph = dict(self.node.get_topic_names_and_types())
        for topic in sorted(self.waiting):
            types = graph.get(topic)
            if not types:
                continue
            if len(types) > 1:
                raise InputError(f"topic {topic} has several types ({', '.join(types)})")
            self._subscribe(topic, types[0])
            self.waiting.discard(topic)
            self.say(f"vibtool node: subscribed to {topic} ({types[0]})")

    def _subscribe(self, topic: str, msgtype: str) -> None:
        cls = message_class(msgtype, f"topic {topic}")
        store = typestore_of(cls, msgtype)
        for sig in self.topics[topic]:
            resolve_path(msgtype, sig.spec.path, store, topic=topic)
        has = cls.get_fields_and_field_types().get("header") == "std_msgs/Header"
        if self.options.time_source == "header" and not has:
            raise InputError(
                f"topic {topic} ({msgtype}) has no header, so its times cannot come from "
                f"header.stamp; pass --time-source log"
            )
        header = has and self.options.time_source != "log"
        patterns = self.patterns.pop(topic, [])
        recorded = None
        if self.recorder is not None:
            recorded = self.recorder.input_channel(topic, msgtype, store)

        def on_message(msg: Any) -> None:
            if patterns:  # the first message says which signals the patterns name
                known = {s.spec.name for s in self.topics[topic]}
                for name in expand_patterns(patterns, topic, msgtype, msg):
                    if name not in known:
                        self._add_signal(name, topic)
                        self.say(f"vibtool node: watching {name}")
                patterns.clear()
            self.on_message(msg, self.topics[topic], header, recorded)

        self.subscriptions.append(
            self.node.create_subscription(cls, topic, on_message, self.in_qos)
        )

    # -- data --------------------------------------------------------------------------------
    def on_message(
        self, msg: Any, signals: list[_Signal], header: bool, recorded: int | None
    ) -> None:
        """Every signal of one message: push, publish, and check the gate."""
        if self.failed is not None:
            return
        now = self.node.get_clock().now().nanoseconds
        seen = time.monotonic()
        self.messages += 1
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec if header else now
        if recorded is not None and self.recorder is not None:
            from rclpy.serialization import serialize_message

            self.recorder.message(recorded, now, serialize_message(msg), stamp)
        for sig in signals:
            sig.last_seen = seen
            for out in sig.tracker.push(stamp, value_of(msg, sig.spec)):
                self._publish(sig, out, msg.header.frame_id if header else "")
                limit = self.options.fail_above
                if limit is not None and out.kept and out.index > limit:
                    at = (out.stamp_ns - (sig.tracker.first_stamp_ns or 0)) / 10**9
                    name = sig.spec.name
                    self.failed = NodeResult("fail_above", self.messages, name, out.index, at)
                    return

    def _publish(self, sig: _Signal, out: Output, frame_id: str) -> None:
        eta_pub, index_pub, record_pub = sig.publishers
        eta_pub.publish(self.Float64(data=out.eta))
        index_pub.publish(self.Float64(data=out.index))
        record = self.JointState()
        record.header.stamp.sec, record.header.stamp.nanosec = divmod(out.stamp_ns, 10**9)
        record.header.frame_id = frame_id
        record.name = list(FIELDS)
        record.position = [out.value, out.index_raw, out.index, out.eta]
        record_pub.publish(record)
        if self.recorder is not None:
            self.recorder.output(sig.channel, out)

    # -- diagnostics -------------------------------------------------------------------------
    def report(self) -> None:
        """The 1 Hz diagnostics, and a log line where bad data came since the last."""
        DiagnosticStatus = _msg("diagnostic_msgs/msg/DiagnosticStatus")
        KeyValue = _msg("diagnostic_msgs/msg/KeyValue")
        array = self.DiagnosticArray()
        array.header.stamp = self.node.get_clock().now().to_msg()
        now = time.monotonic()
        for sig in self.signals:
            health = assess(
                sig.tracker,
                sig.spec.topic,
                age_s=None if sig.last_seen is None else now - sig.last_seen,
                stale_after=self.options.stale_after,
                skipped_before=sig.skipped_reported,
            )
            sig.skipped_reported = sum(sig.tracker.tally.skipped.values())
            status = DiagnosticStatus(
                level=bytes([health.level]),
                name=f"vibtool: {sig.spec.name}",
                message=health.message,
                hardware_id=sig.spec.topic,
                values=[KeyValue(key=k, value=v) for k, v in health.values.items()],
            )
            array.status.append(status)
            self.log_bad(sig, now)
        self.diagnostics.publish(array)

    def log_bad(self, sig: _Signal, now: float, *, period: float = LOG_PERIOD) -> None:
        """Log the signal's counts if bad data came since the last line, ``period`` s ago."""
        bad = sig.tracker.tally.bad
        if bad > sig.bad_logged and now - sig.logged_at >= period:
            self.node.get_logger().warning(bad_line(sig.spec.name, sig.tracker))
            sig.bad_logged, sig.logged_at = bad, now


def run_node(options: NodeOptions, say: Callable[[str], None]) -> NodeResult:
    """Run the node until SIGINT, SIGTERM or ``fail_above``.

    Parameters
    ----------
    options : NodeOptions
        How to run.
    say : callable
        Takes a line for the user (waiting for a topic, ...).

    Returns
    -------
    NodeResult
        Why it ended.

    Raises
    ------
    VibtoolError
        Without rclpy; InputError for a bad signal, a topic whose type lacks the field.
    """
    stopped: list[str] = []

    def stop(signum: int, _frame: Any) -> None:
        stopped.append(signal.Signals(signum).name)

    for spec in options.signals:  # before any DDS traffic: a typo is an error at once
        split_signal(spec)
    recorder = Recorder(options.record, overwrite=options.overwrite) if options.record else None
    previous = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    context = None
    try:
        context, node, executor = start_node(options.name, options.namespace or None)
        observer = _ObserverNode(node, options, say, recorder)
        observer.find_topics()
        for topic in sorted(observer.waiting):
            say(f"vibtool node: waiting for {topic} to appear in the graph")
        while not stopped and observer.failed is None:
            observer.find_topics()
            executor.spin_once(timeout_sec=TICK)
        for sig in observer.signals:  # the counts at the end, if the last line missed some
            observer.log_bad(sig, time.monotonic(), period=0.0)
        executor.shutdown()
        node.destroy_node()
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    finally:
        if context is not None:
            context.try_shutdown()
        for s, handler in previous.items():
            signal.signal(s, handler)
    if recorder is not None:
        recorder.close()
    return observer.failed or NodeResult(stopped[0], observer.messages)
