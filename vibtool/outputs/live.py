"""A live view in Foxglove: an MCAP result's channels served over the SDK's WebSocket server
(on 127.0.0.1 unless a host is given) as the rows are computed, a span as it closes."""

from __future__ import annotations

import logging
import re
from typing import TYPE_CHECKING

import foxglove
import numpy as np

from ..errors import ConfigError, arg, quote
from .timelines import (
    FIELDS,
    SAMPLE_DEFINITION,
    SAMPLE_TYPE,
    SPAN_DEFINITION,
    SPAN_FIELDS,
    SPAN_TYPE,
    LogClock,
    SpanTracker,
    float64_payloads,
    rows_of,
    sample_metadata,
    spans_topic,
    topic_of,
)

if TYPE_CHECKING:
    from ..observer.timeline import ObserverResult, StreamChunk

#: Where the server listens unless told otherwise: this machine only.
DEFAULT_HOST = "127.0.0.1"
#: Foxglove's usual WebSocket port (its "Open connection" dialog suggests it).
DEFAULT_PORT = 8765

# The SDK logs through `logging`; without a handler Python prints that on stderr amid
# vibtool's lines. A NullHandler, as a library should add, leaves it to the application.
logging.getLogger("foxglove").addHandler(logging.NullHandler())

#: Messages queued per client before the oldest are dropped: the SDK's 1024 would drop
#: most of a burst (a 64 KiB read is thousands of rows) that a viewer takes in a few ms.
BACKLOG = 1 << 16


class LiveSignal:
    """One signal's channels on a :class:`LiveView`, advertised with the first rows."""

    def __init__(
        self, context: foxglove.Context, name: str, v_min: float, unit: str | None = None
    ) -> None:
        self.name = name
        self.topic = topic_of(name)
        self.spans_topic = spans_topic(name)
        self._context = context
        self._v_min = float(v_min)
        self._unit = unit
        self._clock: LogClock | None = None
        self._tracker: SpanTracker | None = None
        self._samples: foxglove.Channel | None = None
        self._spans: foxglove.Channel | None = None

    @property
    def watched(self) -> bool:
        """Whether a client is subscribed to the samples (False before the first rows)."""
        return self._samples is not None and self._samples.has_sinks()

    def publish(self, rows: ObserverResult | StreamChunk, *, start_ns: int | None = None) -> int:
        """Send the rows' samples and the spans they closed; how many spans. ``start_ns`` (the
        first sample's absolute time) is read with the first rows; DataError for a bad time."""
        time = np.asarray(rows.time, dtype=np.float64)
        if time.size == 0:
            return 0
        if self._clock is None:
            self._clock = LogClock(self.name, float(time[0]), start_ns)
            self._tracker = SpanTracker(self._v_min, rows.sample_period)
            meta = sample_metadata(self.name, self._unit, absolute=start_ns is not None)
            self._samples, self._spans = (
                foxglove.Channel(
                    topic,
                    schema=foxglove.Schema(name=msgtype, encoding="ros2msg", data=text.encode()),
                    message_encoding="cdr",
                    context=self._context,
                    metadata=meta,
                )
                for topic, msgtype, text in (
                    (self.topic, SAMPLE_TYPE, SAMPLE_DEFINITION),
                    (self.spans_topic, SPAN_TYPE, SPAN_DEFINITION),
                )
            )
        assert self._tracker is not None and self._samples is not None
        if self._samples.has_sinks():  # nobody listening: no payloads to make
            self._log(self._samples, np.column_stack([getattr(rows, n) for n in FIELDS]), time)
        return self._send_spans(self._tracker.add(time, rows.index_raw, rows.eta))

    def finish(self) -> int:
        """The rows have ended: send the span still open (its recovery NaN); 1 if one was."""
        return 0 if self._tracker is None else self._send_spans(self._tracker.close())

    def _send_spans(self, spans: dict[str, np.ndarray]) -> int:
        assert self._spans is not None
        return self._log(self._spans, rows_of(spans, SPAN_FIELDS), spans["start"])

    def _log(self, channel: foxglove.Channel, rows: np.ndarray, times: np.ndarray) -> int:
        assert self._clock is not None
        stamps = self._clock(times, "the live view's").tolist()
        for payload, stamp in zip(float64_payloads(rows), stamps):
            channel.log(payload, log_time=stamp)
        return len(stamps)


def parse_address(address: str | int) -> tuple[str, int]:
    """The host and port of ``PORT`` (on :data:`DEFAULT_HOST`), ``HOST:PORT`` or ``[IPv6]:PORT``;
    ConfigError for anything else or a port past 65535 (0: any free port).

    Examples
    --------
    >>> parse_address("8765")
    ('127.0.0.1', 8765)
    >>> parse_address("0.0.0.0:9000")
    ('0.0.0.0', 9000)
    >>> parse_address("[::1]:8765")
    ('::1', 8765)
    """
    text = str(address).strip()
    host, colon, port = text.rpartition(":")
    bracketed = host.startswith("[") and host.endswith("]")
    host = host[1:-1] if bracketed else host
    # an IPv6 host needs its brackets, else its last group would read as the port
    host_ok = not colon or (host != "" and (bracketed or ":" not in host))
    if not (port.isascii() and port.isdigit() and int(port) <= 65535 and host_ok):
        raise ConfigError(
            f"{arg('foxglove')} {quote(text)} is not [HOST:]PORT with a port of 0 to 65535; "
            f"e.g. {arg('foxglove', DEFAULT_PORT)} (on {DEFAULT_HOST}), "
            f"{arg('foxglove', f'0.0.0.0:{DEFAULT_PORT}')} (every interface) or "
            f"{arg('foxglove', 0)} (any free port)"
        )
    return (host if colon else DEFAULT_HOST), int(port)


class LiveView:
    """A Foxglove WebSocket server on ``host:port`` (0: any free one), a context manager;
    ConfigError if it cannot listen there. ``publish`` each chunk to a :meth:`signal`."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> None:
        self.host = host
        self._context = foxglove.Context()  # its own: channels of two views never mix
        try:
            self._server = foxglove.start_server(
                name="vibtool",
                host=host,
                port=port,
                context=self._context,
                message_backlog_size=BACKLOG,
            )
        except RuntimeError as exc:  # the SDK's bind failure (FoxgloveError: ...)
            reason = re.sub(r"^.*?Failed to bind port: |\s*\(os error \d+\)$", "", str(exc))
            reason = reason.lower() or str(exc)
            fix = (
                f"give a host this machine has, e.g. {arg('foxglove', f'{DEFAULT_HOST}:{port}')}"
                if "lookup" in reason or "assign" in reason
                else f"choose another port with {arg('foxglove', 'PORT')}, or "
                f"{arg('foxglove', 0)} for any free one"
            )
            raise ConfigError(
                f"cannot serve the live view on {_join(host, port)}: {reason}; {fix}"
            ) from exc
        self._port = int(self._server.port)  # the server forgets it once stopped
        self._signals: dict[str, LiveSignal] = {}

    @property
    def port(self) -> int:
        """The port the server listens on (the one chosen, for port 0)."""
        return self._port

    @property
    def url(self) -> str:
        """``ws://HOST:PORT``, what to give Foxglove's "Open connection"."""
        return f"ws://{_join(self.host, self.port)}"

    def signal(self, name: str, *, v_min: float, unit: str | None = None) -> LiveSignal:
        """The channels of signal ``name`` (one object a name); ``v_min`` for the recoveries."""
        if name not in self._signals:
            self._signals[name] = LiveSignal(self._context, name, v_min, unit)
        return self._signals[name]

    def close(self) -> None:
        """Stop the server; clients are disconnected. Closing twice does nothing."""
        self._server.stop()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _join(host: str, port: int) -> str:
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
