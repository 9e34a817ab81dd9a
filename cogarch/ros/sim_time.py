"""``use_sim_time``: the mission's clock is the robot's ``/clock`` (a simulator's time).

A ROS 2 node with ``use_sim_time`` takes its time from ``/clock`` (rosgraph_msgs/Clock), so it
keeps pace with a simulator served faster or slower than real time, or one that falls
behind under load. :class:`RobotClock` is that clock behind cogarch's
:class:`~cogarch.clock.Clock` interface: ``now()`` is the newest ``/clock`` time, and
``wait_until(t)`` waits until the robot's time has reached ``t``.

A robot whose ``/clock`` stops is not waited for forever: after ``silence`` wall seconds
without a new time, the clock goes on at wall pace from the last ``/clock`` (so the
navigation's watchdog sees the silent robot and the mission's time limits still pass). Once
the robot's node is closed (the run is over), the clock stays at the last time it gave.
"""

from __future__ import annotations

import time
from typing import Any

from cogarch.ros.messages import RosError, seconds

#: ROS 2's /clock subscription (rclcpp ClockQoS) is best effort, keep last 1; a best-effort
#: reader matches reliable publishers too.
CLOCK_QOS = "sensor_data"


class RobotClock:
    """The robot's simulated time from ``/clock``.

    Args:
        reader: a reader of ``/clock`` (rosgraph_msgs/msg/Clock), e.g.
            ``node.reader("/clock", "rosgraph_msgs/msg/Clock", CLOCK_QOS)``.
        wait: wall seconds to wait for the first ``/clock`` message.
        silence: wall seconds without a new time after which the clock runs on wall time.
        poll: wall seconds between two looks at ``/clock`` while waiting.

    Raises:
        RosError: (at the first ``now()``) no ``/clock`` within ``wait``.
    """

    def __init__(self, reader: Any, *, wait: float = 15.0, silence: float = 1.0,
                 poll: float = 0.002) -> None:
        self.reader: Any = reader
        self.wait = float(wait)
        self.silence = float(silence)
        self.poll = float(poll)
        self._t: float | None = None
        self._at = 0.0  # wall time (monotonic) the newest /clock time came
        self._given = -float("inf")  # never backwards, when /clock comes back after a silence

    def _take(self) -> None:
        if self.reader is None:
            return
        try:
            messages = self.reader.take()
        except Exception:  # noqa: BLE001 - the robot's node was closed: the run is over
            if self._t is None:
                raise
            self.reader = None  # the clock stops at the robot's last time
            self._at = float("inf")
            return
        if messages:
            t = max(seconds(m.clock) for m in messages)
            if self._t is None or t > self._t:
                self._t, self._at = t, time.monotonic()

    def now(self) -> float:
        self._take()
        if self._t is None:
            deadline = time.monotonic() + self.wait
            while self._t is None:
                if time.monotonic() > deadline:
                    raise RosError(f"no time on '{self.reader.topic}' within {self.wait:g} s "
                                   "(use_sim_time needs a robot or simulator that publishes "
                                   "/clock)")
                time.sleep(0.01)
                self._take()
        quiet = max(0.0, time.monotonic() - self._at)
        self._given = max(self._given,
                          self._t + (quiet - self.silence if quiet > self.silence else 0.0))
        return self._given

    def wait_until(self, t: float) -> None:
        while self.now() < t:
            time.sleep(self.poll)


__all__ = ["RobotClock", "CLOCK_QOS"]
