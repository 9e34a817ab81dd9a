"""One time base for several processes: a runtime publishes its clock, others follow it.

Like ROS's ``/clock`` with ``use_sim_time``: the process that runs the simulator (or the robot)
publishes its clock with a :class:`ClockPublisher`, and every other process runs its runtime on
a :class:`FollowedClock`, so components everywhere stamp and time things on the same clock,
even when the simulation runs faster than real time. A :class:`PacedClock` runs simulated time
at a fixed multiple of real time, so that processes following it can keep up.
"""

from __future__ import annotations

import struct
import threading
import time

from cogarch.components import Component
from cogarch.transport.bus import Bus, TransportError, check_name, process_token_expr

CLOCK_PREFIX = "cogarch/clock"


def clock_key(source: str) -> str:
    return f"{CLOCK_PREFIX}/{check_name(source, 'clock source process id')}"


class ClockPublisher(Component):
    """Publishes the runtime's clock on ``cogarch/clock/<process id>`` at ``rate_hz``.

    Args:
        bus: where to publish.
        name: component name (default ``clock_publisher``).
        rate_hz: publications per second of the runtime's clock (the followers' resolution).
    """

    name = "clock_publisher"
    rate_hz = 100.0

    def __init__(self, bus: Bus, *, name: str | None = None, rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        self.bus = bus
        self._key = clock_key(bus.process_id)

    def step(self) -> None:
        self.bus.publish(self._key, struct.pack("<d", self.now))


class FollowedClock:
    """The clock of another process: ``now()`` is the last time it published.

    ``wait_until(t)`` blocks until the source's time reaches ``t``.

    Args:
        bus: where the source publishes.
        source: the process id of the runtime whose clock to follow.
        stall_timeout: seconds of real time ``wait_until`` waits for the source's clock to move
            before reporting it stalled.

    Raises:
        TransportError: (from ``wait_until``) the source left the network or stalled.
    """

    def __init__(self, bus: Bus, source: str, *, stall_timeout: float = 10.0) -> None:
        self.source = source
        self.stall_timeout = float(stall_timeout)
        self._t = 0.0
        self._started = False
        self._gone = False
        self._changed = threading.Condition()
        self._handles = [
            bus.subscribe(clock_key(source), self._on_time),
            bus.watch_tokens(process_token_expr(source), lambda key: None, self._on_gone),
        ]

    def now(self) -> float:
        return self._t

    @property
    def started(self) -> bool:
        """Whether the source's clock was heard at least once."""
        return self._started

    def wait_started(self, timeout: float) -> bool:
        """Block until the source's clock is heard (or ``timeout`` s of real time)."""
        with self._changed:
            return self._changed.wait_for(lambda: self._started, timeout)

    def wait_until(self, t: float) -> None:
        deadline = time.monotonic() + self.stall_timeout
        with self._changed:
            while self._t < t:
                if self._gone:
                    raise TransportError(f"clock source '{self.source}' left the network")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TransportError(f"clock of '{self.source}' did not advance for "
                                         f"{self.stall_timeout:g} s (stuck at {self._t:.3f} s)")
                before = self._t
                self._changed.wait(left)
                if self._t > before:
                    deadline = time.monotonic() + self.stall_timeout

    def close(self) -> None:
        for handle in self._handles:
            handle.close()
        self._handles = []

    def _on_time(self, key: str, payload: bytes) -> None:
        (t,) = struct.unpack("<d", payload)
        with self._changed:
            if t > self._t:  # never backwards, even if publications are reordered
                self._t = t
            self._started = True
            self._changed.notify_all()

    def _on_gone(self, key: str) -> None:
        with self._changed:
            self._gone = True
            self._changed.notify_all()


class PacedClock:
    """Simulated time running ``speed`` times faster than real time.

    Deterministic in what it returns (time only moves in ``wait_until``, as with ``SimClock``),
    but ``wait_until`` sleeps so that other processes following it can keep up.

    Args:
        speed: simulated seconds per real second (> 0).
        start: the initial time.
    """

    def __init__(self, speed: float = 1.0, start: float = 0.0) -> None:
        if speed <= 0:
            raise ValueError(f"speed must be > 0, got {speed}")
        self.speed = float(speed)
        self._t = float(start)
        self._real_start = time.monotonic()
        self._sim_start = self._t

    def now(self) -> float:
        return self._t

    def wait_until(self, t: float) -> None:
        if t <= self._t:
            return
        real_due = self._real_start + (t - self._sim_start) / self.speed
        delay = real_due - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        self._t = t
