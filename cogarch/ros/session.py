"""The ROS outputs of one run: what ``--record`` / ``--live`` / ``--realtime`` attach to a runtime."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The Foxglove WebSocket server's default port (Foxglove's own default).
DEFAULT_LIVE_PORT = 8765
#: The live server listens on loopback only unless told otherwise.
DEFAULT_LIVE_HOST = "127.0.0.1"


@dataclass(frozen=True)
class RosOptions:
    """How a run speaks ROS.

    Attributes:
        record: an MCAP file to record the run into (None: no recording).
        live: serve the topics over the Foxglove WebSocket protocol while the run goes on.
        live_host, live_port: where the live server listens.
        realtime: pace the simulated clock to the wall clock (for watching live).
    """

    record: str | Path | None = None
    live: bool = False
    live_host: str = DEFAULT_LIVE_HOST
    live_port: int = DEFAULT_LIVE_PORT
    realtime: bool = False

    @property
    def active(self) -> bool:
        return self.record is not None or self.live or self.realtime


class RosSession:
    """The publisher component and its sinks on one runtime; :meth:`close` when the run ends.

    Args:
        runtime: the runtime, with its components added (and the ones that run from the
            start activated), so the publisher ticks after them.
        options: what to attach.
    """

    def __init__(self, runtime: Any, options: RosOptions) -> None:
        from cogarch.ros.run_topics import RunPublisher

        self.options = options
        self.recorder: Any = None
        self.live: Any = None
        sinks: list[Any] = []
        if options.record is not None:
            from cogarch.ros.recorder import McapRecorder

            self.recorder = McapRecorder(options.record)
            sinks.append(self.recorder)
        if options.live:
            from cogarch.ros.live import LiveServer

            self.live = LiveServer(options.live_host, options.live_port)
            sinks.append(self.live)
        if options.realtime:
            from cogarch.clock import PacedClock

            paced = PacedClock(runtime.clock)
            runtime.clock = paced
            runtime.scheduler.clock = paced
        self.publisher = RunPublisher(sinks)
        self._started = time.perf_counter()
        self.closed = False
        if sinks:
            runtime.add(self.publisher)
            runtime.activate(self.publisher.name)
        if self.live is not None:
            print(f"cogarch: serving the run live on {self.live.url} (Foxglove: Open "
                  "connection -> Foxglove WebSocket)", file=sys.stderr, flush=True)

    def close(self) -> dict[str, Any]:
        """Publish the last state, close the sinks; returns what was written."""
        if self.closed:
            return self.summary()
        if self.publisher.active:
            self.publisher.step()  # the run's final state, whatever tick it ended on
        for sink in self.publisher.sinks:
            sink.close()
        self.closed = True
        return self.summary()

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {"topics": dict(sorted(self.publisher.counts.items()))}
        if self.recorder is not None:
            out["bag"] = str(self.recorder.path)
            out["bag_bytes"] = self.recorder.path.stat().st_size if self.closed else None
            out["bag_messages"] = self.recorder.messages
        if self.live is not None:
            out["live"] = self.live.url
        return out


def attach(runtime: Any, options: RosOptions | None) -> RosSession | None:
    """A session on ``runtime`` when ``options`` ask for anything, else None."""
    if options is None or not options.active:
        return None
    return RosSession(runtime, options)
