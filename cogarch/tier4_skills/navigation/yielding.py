"""Yielding to walkers: stand still, for a bounded time, when a walking person's zone is about
to cross the robot's path.

A zone is a cost, so the planners go on as long as a cheaper way exists; against a person who
walks across the route faster than the robot (0.5 against 0.3 m/s in the walking-people
experiment) that means meeting them: the stretched Gaussian keeps the robot out of where the
walker is *going*, not out of where the walker will *be* when the robot gets there. What a
polite person does instead is wait for the walker to pass. This module decides that, by time
to conflict:

* it predicts, over ``horizon`` seconds, the robot going on along its global path at its top
  speed, and the zone each walker sweeps: their personal zone (radius + ``margin``) along the
  segment they cover at their tracked velocity in that time -- where they may be, whether they
  walk on or stop (walkers stop at a turn or a door), not only where they will be at each
  instant (constant velocity alone let the robot go on behind a walker that then turned back
  into it);
* the *intrusion* of a prediction is how deep (m) it gets into that swept zone, and the time
  to conflict is when going on first enters it;
* when going on intrudes and the robot stands outside the walker's *lane* (the zone along the
  whole line they walk on, ahead of them), the robot yields: it stands where it is, at the side.
  It goes on again as soon as going on does not intrude (the walker has passed), or when it
  finds itself in the walker's lane (the walker is coming at the robot itself, or turned back
  towards it): standing there only lets them walk into it, so it gets out of the way along the
  planners' detour round the stretched zone. (Comparing how deep standing and going on get
  within the horizon alone made the robot stand in a walker's lane and let them walk up to
  it: 0.82 m from a 1.6 m zone in tests/test_yielding.py's crossing room.)
* a wait for one person is capped (``max_wait`` seconds per goal): after that the robot goes
  on, the planners taking the cheapest way, so it never waits forever for someone who walks
  to and fro.

The zones themselves (the mood-covariance Gaussians of :mod:`social_layer`) are unchanged;
this is only *when* the robot moves. See docs/social_layer.md, "Walking people".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cogarch.errors import ConfigError


@dataclass
class YieldRecord:
    """How long the robot stood for one walker during the current goal.

    Attributes:
        person: the graph node id.
        radius: the walker's personal-zone radius (m).
        time_to_conflict: when the wait began, in how many seconds going on would have put
            the robot in the walker's zone.
        seconds: time spent standing for them.
        capped: the wait reached the cap and the robot went on.
    """

    person: str
    radius: float
    time_to_conflict: float
    seconds: float = 0.0
    capped: bool = False

    def describe(self, cap: float) -> str:
        text = (f"yielded to {self.person} for {self.seconds:.1f} s (going on would have "
                f"entered their {self.radius:g} m zone in {self.time_to_conflict:.1f} s)")
        if self.capped:
            text += f", then went on at the {cap:g} s cap"
        return text


@dataclass(frozen=True)
class Walker:
    """A walking person as the yield decision sees them: position, velocity, zone radius."""

    id: str
    x: float
    y: float
    vx: float
    vy: float
    radius: float


@dataclass(frozen=True)
class Conflict:
    """The walker the robot yields to now, and why."""

    person: str
    radius: float
    time_to_conflict: float   # s until going on enters the zone
    intrusion: float          # m: how deep going on would get into the zone they sweep


class WalkerYield:
    """Decides, each control cycle, whether to stand still for a walker.

    Args:
        horizon: how far ahead (s) both the robot and the walkers are predicted.
        step: prediction time step (s).
        margin: added to each zone radius (m): the people tracker's position error.
        max_wait: cap (s) on the time spent standing for one person during one goal;
            0 turns yielding off.
        min_speed: people slower than this (m/s) are not walkers (the people tracker's
            ``walking_speed``: a standing person's tracked speed is noise up to ~0.2 m/s).
    """

    def __init__(self, *, horizon: float = 5.0, step: float = 0.1, margin: float = 0.1,
                 max_wait: float = 15.0, min_speed: float = 0.2) -> None:
        checks = {"horizon": horizon > 0, "step": 0 < step <= horizon, "margin": margin >= 0,
                  "max_wait": max_wait >= 0, "min_speed": min_speed >= 0}
        for key, ok in checks.items():
            if not ok:
                raise ConfigError(f"invalid value {locals()[key]!r}",
                                  key=f"behavior_server.walker_yield.{key}")
        self.horizon = float(horizon)
        self.step = float(step)
        self.margin = float(margin)
        self.max_wait = float(max_wait)
        self.min_speed = float(min_speed)
        self.times = np.arange(0.0, self.horizon + 1e-9, self.step)
        #: This goal's waits, by person id.
        self.records: dict[str, YieldRecord] = {}
        self._yielding: str | None = None

    @property
    def enabled(self) -> bool:
        return self.max_wait > 0

    @property
    def yielding_to(self) -> str | None:
        """The person the robot stands for now, or None."""
        return self._yielding

    def reset(self) -> None:
        """A new goal: forget the waits."""
        self.records = {}
        self._yielding = None

    # ------------------------------------------------------------------ prediction
    def robot_track(self, pose: tuple[float, float, float], path: np.ndarray,
                    speed: float) -> np.ndarray:
        """(len(times), 2): the robot going on along ``path`` at ``speed`` from ``pose``."""
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        start = np.array([[pose[0], pose[1]]])
        if len(path) == 0:
            return np.repeat(start, len(self.times), axis=0)
        nearest = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        points = np.concatenate([start, path[nearest:]])
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
        s = np.minimum(speed * self.times, along[-1])
        return np.stack([np.interp(s, along, points[:, 0]), np.interp(s, along, points[:, 1])],
                        axis=1)

    def in_lane(self, x: float, y: float, walker: Walker) -> bool:
        """Whether (x, y) is in the walker's lane: within their zone's radius of the line they
        walk on, ahead of them (any distance ahead).

        Without ``margin``: the margin widens the zone where going on might enter it (a
        conflict is counted sooner), but widening the lane would count a robot at its edge,
        whom a walker passes by the zone's edge if it stands, as in the lane, and send it on
        into the lane (a robot on a straightened path 9 cm nearer the line went on and met
        the walker: tests/test_yielding.py)."""
        speed = math.hypot(walker.vx, walker.vy)
        if speed == 0:
            return math.hypot(x - walker.x, y - walker.y) < walker.radius
        ux, uy = walker.vx / speed, walker.vy / speed
        ahead = max(0.0, (x - walker.x) * ux + (y - walker.y) * uy)
        return math.hypot(x - walker.x - ahead * ux, y - walker.y - ahead * uy) \
            < walker.radius

    def intrusion(self, track: np.ndarray, walker: Walker) -> tuple[float, float]:
        """(how deep (m) ``track`` gets into the zone the walker sweeps over the horizon, the
        first time (s) it is in it, inf if never).

        The swept zone is the union of the walker's zone along the segment it covers at its
        tracked velocity in ``horizon`` seconds: where it may be, whether it goes on or stops
        (walkers stop, at a door or a turn), not only where it will be at each instant.
        """
        ax, ay = walker.x, walker.y
        bx, by = ax + walker.vx * self.horizon, ay + walker.vy * self.horizon
        ux, uy = bx - ax, by - ay
        length2 = ux * ux + uy * uy
        px, py = track[:, 0] - ax, track[:, 1] - ay
        s = np.clip((px * ux + py * uy) / length2, 0.0, 1.0) if length2 > 0 \
            else np.zeros(len(track))
        depth = walker.radius + self.margin - np.hypot(px - s * ux, py - s * uy)
        inside = depth > 0
        if not inside.any():
            return 0.0, math.inf
        return float(depth.max()), float(self.times[int(np.argmax(inside))])

    # -------------------------------------------------------------------- decision
    def decide(self, pose: tuple[float, float, float], path: np.ndarray, speed: float,
               walkers: list[Walker], dt: float) -> Conflict | None:
        """The walker to stand still for this cycle (``dt`` s since the last one), or None to
        go on. Only people walking at ``min_speed`` or more are considered."""
        if not self.enabled:
            return None
        if self._yielding is not None:  # the last cycle was spent standing
            self.records[self._yielding].seconds += dt
        going = self.robot_track(pose, path, speed)
        worst: Conflict | None = None
        for walker in walkers:
            if math.hypot(walker.vx, walker.vy) < self.min_speed:
                continue
            record = self.records.get(walker.id)
            if record is not None and record.seconds >= self.max_wait:
                record.capped = True
                continue
            go, ttc = self.intrusion(going, walker)
            if go <= 0.0 or self.in_lane(pose[0], pose[1], walker):
                continue  # no conflict, or standing here would not help
            if worst is None or ttc < worst.time_to_conflict:
                worst = Conflict(walker.id, walker.radius, ttc, go)
        if worst is None:
            self._yielding = None
            return None
        if worst.person not in self.records:
            self.records[worst.person] = YieldRecord(worst.person, worst.radius,
                                                     worst.time_to_conflict)
        self._yielding = worst.person
        return worst

    def notes(self) -> list[str]:
        """One line per person the robot stood for during this goal."""
        return [r.describe(self.max_wait) for r in self.records.values() if r.seconds > 0]
