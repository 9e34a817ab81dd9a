"""Clocks: a deterministic simulated clock and the wall clock, behind one interface."""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    """What the scheduler needs from a clock."""

    def now(self) -> float:
        """Seconds since the clock started."""

    def wait_until(self, t: float) -> None:
        """Return once ``now() >= t``."""


class SimClock:
    """Simulated time: ``wait_until`` jumps straight to the next due tick, so runs are as fast
    as the CPU allows and bit-for-bit reproducible."""

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)

    def now(self) -> float:
        return self._t

    def wait_until(self, t: float) -> None:
        if t > self._t:
            self._t = t


class WallClock:
    """Real time for a real robot: ``wait_until`` sleeps."""

    def __init__(self) -> None:
        self._start = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._start

    def wait_until(self, t: float) -> None:
        delay = t - self.now()
        if delay > 0:
            time.sleep(delay)


class PacedClock:
    """A simulated clock slowed to real time, for watching a run live.

    Time still comes from the wrapped clock (a run paced or not gives the same stamps);
    ``wait_until`` first sleeps until as much wall time has passed as simulated time will
    have. A run slower than real time is never sped up.

    Args:
        inner: the clock whose time is kept (a SimClock).
        speed: simulated seconds per wall second.
    """

    def __init__(self, inner: Clock, speed: float = 1.0) -> None:
        if not speed > 0:
            raise ValueError(f"speed must be > 0, got {speed}")
        self.inner = inner
        self.speed = float(speed)
        self._sim_start = inner.now()
        self._wall_start = time.monotonic()

    def now(self) -> float:
        return self.inner.now()

    def wait_until(self, t: float) -> None:
        delay = (t - self._sim_start) / self.speed - (time.monotonic() - self._wall_start)
        if delay > 0:
            time.sleep(delay)
        self.inner.wait_until(t)
