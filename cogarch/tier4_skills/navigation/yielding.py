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

Walkers who go to and fro (a patrol, a beat across a corridor) are learned as *beats*
(:class:`Beat`), by place, from every track on them (the people tracker loses a walker out of
the camera's view and starts a new track when they come back): the line, its ends, the turns
and waits seen there. The way is then checked over ``beat_horizon`` seconds against every
place the beat's walker may be (:meth:`Beat.predict`), seen or not; the robot goes on while a
second more still leaves a safe place to stand, stands (turned to watch the walker) when
not, and goes once the whole crossing is clear. A beat that crossed the way becomes a lane
(:meth:`WalkerYield.lanes`) the navigation skill plans round when a way round exists.

The zones themselves (the mood-covariance Gaussians of :mod:`social_layer`) are unchanged;
this is only *when* and *which way* the robot moves. See docs/social_layer.md, "Walking
people".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cogarch.errors import ConfigError

_TURN_TOLERANCE = 0.5       # m: a stop or reversal this near a beat's end is a turn there
_BEAT_WIDTH = 0.8           # m: a track this near a beat's line (and along it) is on it
_BEAT_REACH = 3.0           # m beyond a beat's ends that still counts as on it
_MIN_BEAT = 0.6             # m walked along a line before it counts as a beat (noise: ~0.3)
_CONFIRM = 10               # sightings in a row walking one way before a line is a beat
_FRESH = 0.5                # s: a track seen longer ago than this teaches a beat nothing
_LANE_CLEARANCE = 0.15      # m more round a lane: the controller cuts the planned corner
_END_SLACK = 0.3            # m a lane reaches beyond the ends seen (the tracker lags at a turn)
_WAIT_SLACK = 0.5           # s: a watched wait at a turn counts this much shorter
_SLOW_FACTOR = 0.95         # going on is also checked at this fraction of the top speed
_ALONG_COS = math.cos(math.radians(35.0))  # the way runs along a beat within this angle
_LOOKAHEAD = 1.0            # s: going on this long must leave a safe place to stand
_LOOKAHEAD_DISTANCE = 0.3   # m: the path point whose direction the robot turns to first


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
    seen: float | None = None  # when last seen (s), None: now


@dataclass(frozen=True)
class Conflict:
    """The walker the robot yields to now, and why."""

    person: str
    radius: float
    time_to_conflict: float   # s until going on enters the zone
    intrusion: float          # m: how deep going on would get into the zone they sweep
    look_at: tuple[float, float] | None = None  # where to look while standing (the walker)


# ---------------------------------------------------------------------- walkers' beats
@dataclass
class Beat:
    """A line a walker walks to and fro on, learned from the tracks (whatever their ids).

    The people tracker loses a walker who leaves the camera's view (and starts a new track
    when they come back), so what a walker does is remembered here, by place: the line, how
    far along it they were seen (``lo`` .. ``hi``), at which ends they were seen to turn, their
    speed, and where and when they were last seen going which way.
    """

    id: str                  # the first track's id (names the walker in the notes)
    ox: float
    oy: float
    ux: float                # unit direction of the line
    uy: float
    lo: float                # extent seen along it (m from (ox, oy))
    hi: float
    speed: float             # the walking speed seen (m/s)
    radius: float            # the largest zone radius of a walker seen on it (m)
    seen: float              # time last seen (s)
    s: float                 # where, along the line
    direction: int           # +1 / -1 walking along +u / -u, 0 standing (at a turn)
    track: str               # the track last seen on it
    lo_turn: bool = False    # seen turning (or stopping) at that end
    hi_turn: bool = False
    stopped_at: float | None = None  # when they stopped at an end (standing there now)
    waits: list[float] = field(default_factory=list)  # how long they stood at ends (s)
    crossing: bool = False   # it crossed the robot's way: a lane to go round
    run: int = 0             # sightings in a row walking one way along it
    confirmed: bool = False  # seen walking one way for _CONFIRM sightings in a row

    def along(self, x: float, y: float) -> tuple[float, float]:
        """(position along the line, distance from it) of a point."""
        dx, dy = x - self.ox, y - self.oy
        return dx * self.ux + dy * self.uy, abs(dx * self.uy - dy * self.ux)

    def point(self, s: np.ndarray) -> np.ndarray:
        return np.stack([self.ox + s * self.ux, self.oy + s * self.uy], axis=-1)

    def predict(self, since: np.ndarray, waits: tuple[float, ...]) -> np.ndarray:
        """(len(waits), len(since)) positions along the line ``since`` s after last seen,
        one row per wait at each end (0 .. the longest).

        The walker walks on at their speed to the end they go to and turns there after the
        row's wait; an end where no turn was seen yet is taken where they were seen farthest
        (they may turn there: a walker walking away is not assumed to go on).
        """
        rows = []
        t_max = float(since[-1]) if len(since) else 0.0
        for wait in waits:
            times, places = [0.0], [self.s]
            t, s = 0.0, self.s
            direction = self.direction
            if direction == 0:  # standing at a turn: leaves within the wait, away from it
                direction = -1 if abs(s - self.hi) < abs(s - self.lo) else 1
                stood = 0.0 if self.stopped_at is None else self.seen - self.stopped_at
                t += max(0.0, wait - stood)
                times.append(t)
                places.append(s)
            while t <= t_max and self.hi - self.lo > 1e-6 and self.speed > 0:
                end = self.hi if direction > 0 else self.lo
                t += abs(end - s) / self.speed
                s = end
                times.append(t)
                places.append(s)
                t += wait
                times.append(t)
                places.append(s)
                direction = -direction
            rows.append(np.interp(since, times, places))
        return np.array(rows)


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
                 max_wait: float = 15.0, min_speed: float = 0.2, beat_horizon: float = 20.0,
                 turn_wait: float = 3.0, beat_memory: float = 60.0) -> None:
        checks = {"horizon": horizon > 0, "step": 0 < step <= horizon, "margin": margin >= 0,
                  "max_wait": max_wait >= 0, "min_speed": min_speed >= 0,
                  "beat_horizon": beat_horizon >= step, "turn_wait": turn_wait >= 0,
                  "beat_memory": beat_memory > 0}
        for key, ok in checks.items():
            if not ok:
                raise ConfigError(f"invalid value {locals()[key]!r}",
                                  key=f"behavior_server.walker_yield.{key}")
        self.horizon = float(horizon)
        self.step = float(step)
        self.margin = float(margin)
        self.max_wait = float(max_wait)
        self.min_speed = float(min_speed)
        self.beat_horizon = float(beat_horizon)
        self.turn_wait = float(turn_wait)
        self.beat_memory = float(beat_memory)
        self.times = np.arange(0.0, self.horizon + 1e-9, self.step)
        self.beat_times = np.arange(0.0, self.beat_horizon + 1e-9, self.step)
        #: The walkers' beats learned so far (kept across goals: they belong to the place).
        self.beats: list[Beat] = []
        self._points: dict[str, list[tuple[float, float]]] = {}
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
    @staticmethod
    def way_ahead(pose: tuple[float, float, float], path: np.ndarray) -> tuple[np.ndarray,
                                                                               np.ndarray]:
        """(points, distance along them) of the robot's way on: from ``pose`` to the path's
        point nearest it and along the path from there (the start alone for no path).
        :meth:`robot_track` walks it; one cycle's tracks share it."""
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        start = np.array([[pose[0], pose[1]]])
        if len(path) == 0:
            return start, np.zeros(1)
        nearest = int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))
        points = np.concatenate([start, path[nearest:]])
        return points, np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])

    def robot_track(self, pose: tuple[float, float, float], path: np.ndarray,
                    speed: float, times: np.ndarray | None = None, delay: float = 0.0,
                    stop_after: float = math.inf,
                    way: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """(len(times), 2): the robot going on along ``path`` at ``speed`` from ``pose``
        (``times``: :attr:`times` by default), starting after ``delay`` s (to turn to the
        path) and standing from ``stop_after`` s of driving on. ``way``: :meth:`way_ahead`
        of ``pose`` and ``path``, when the caller has it already."""
        times = self.times if times is None else times
        points, along = self.way_ahead(pose, path) if way is None else way
        if len(points) == 1:
            return np.repeat(points, len(times), axis=0)
        driving = np.clip(times - delay, 0.0, stop_after)
        s = np.minimum(speed * driving, along[-1])
        return np.stack([np.interp(s, along, points[:, 0]), np.interp(s, along, points[:, 1])],
                        axis=1)

    def in_lane(self, x: float, y: float, walker: Walker) -> bool:
        """Whether (x, y) is in the walker's lane: within their zone (+ ``margin``) of the
        line they walk on, ahead of them (any distance ahead)."""
        speed = math.hypot(walker.vx, walker.vy)
        if speed == 0:
            return math.hypot(x - walker.x, y - walker.y) < walker.radius + self.margin
        ux, uy = walker.vx / speed, walker.vy / speed
        ahead = max(0.0, (x - walker.x) * ux + (y - walker.y) * uy)
        return math.hypot(x - walker.x - ahead * ux, y - walker.y - ahead * uy) \
            < walker.radius + self.margin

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

    # ------------------------------------------------------------------------ beats
    def observe(self, people: list[Walker], now: float) -> None:
        """Learn the walkers' beats from this cycle's people (every tracked person: a walker
        slows down to turn, and the turn is what is learned)."""
        taken: set[str] = set()
        # The fastest first: a walker also remembered where they were last seen (a stale,
        # standing track) must not overwrite where they are now.
        for person in sorted(people, key=lambda p: -math.hypot(p.vx, p.vy)):
            if person.seen is not None and now - person.seen > _FRESH:
                continue  # remembered, not seen: where they were, not where they are
            speed = math.hypot(person.vx, person.vy)
            beat = self._beat_of(person, speed)
            if beat is not None and beat.id in taken:
                continue
            if beat is not None:
                taken.add(beat.id)
            if beat is None:
                if speed < self.min_speed:
                    continue  # a standing person
                beat = Beat(person.id, person.x, person.y, person.vx / speed, person.vy / speed,
                            0.0, 0.0, speed, person.radius, now, 0.0, 1, person.id)
                self.beats.append(beat)
                self._points[beat.id] = []
                taken.add(beat.id)
            points = self._points[beat.id]
            points.append((person.x, person.y))
            del points[:-600]
            self._fit(beat, points)
            s, _ = beat.along(person.x, person.y)
            along_v = person.vx * beat.ux + person.vy * beat.uy
            direction = 1 if along_v > 0.5 * self.min_speed else \
                -1 if along_v < -0.5 * self.min_speed else 0
            # A turn: walking towards an end, then stopped or coming back, near that end.
            if beat.direction > 0 >= direction and s > beat.hi - _TURN_TOLERANCE:
                beat.hi_turn = True
            if beat.direction < 0 <= direction and s < beat.lo + _TURN_TOLERANCE:
                beat.lo_turn = True
            if abs(along_v) >= self.min_speed:
                beat.speed = 0.9 * beat.speed + 0.1 * abs(along_v)
            # Someone walking, not tracker noise (or a track hopping between people standing
            # together): one way along the line for a second of sightings in a row.
            beat.run = beat.run + 1 if direction != 0 and direction == beat.direction \
                and abs(along_v) >= self.min_speed else 0
            beat.confirmed = beat.confirmed or beat.run >= _CONFIRM
            near_end = min(s - beat.lo, beat.hi - s) < _TURN_TOLERANCE
            if direction == 0 and beat.direction != 0 and near_end:
                beat.stopped_at = now
            elif direction != 0 and beat.stopped_at is not None:
                if beat.direction == 0 and now - beat.seen < 1.0:  # watched them leave
                    beat.waits.append(now - beat.stopped_at)
                beat.stopped_at = None
            beat.radius = max(beat.radius, person.radius)
            beat.seen, beat.s, beat.track, beat.direction = now, s, person.id, direction
        self.beats = [b for b in self.beats if now - b.seen <= self.beat_memory]
        self._merge()
        self._points = {b.id: self._points[b.id] for b in self.beats}

    def _merge(self) -> None:
        """One beat per line: a beat learned again (the walker seen first on part of it, or
        its line fitted afresh) joins the older one when they lie along each other and their
        extents overlap."""
        kept: list[Beat] = []
        for beat in self.beats:
            for older in kept:
                if abs(beat.ux * older.ux + beat.uy * older.uy) < 0.9:
                    continue
                lo0, off0 = older.along(*beat.point(np.array(beat.lo)))
                hi0, off1 = older.along(*beat.point(np.array(beat.hi)))
                if max(off0, off1) > _BEAT_WIDTH or min(lo0, hi0) > older.hi + _BEAT_REACH \
                        or max(lo0, hi0) < older.lo - _BEAT_REACH:
                    continue
                points = self._points[older.id] + self._points[beat.id]
                self._points[older.id] = points[-600:]
                self._fit(older, self._points[older.id])
                if beat.seen >= older.seen:
                    older.seen, older.track, older.direction = beat.seen, beat.track, \
                        beat.direction
                    older.s = older.along(*beat.point(np.array(beat.s)))[0]
                    older.stopped_at = beat.stopped_at
                older.radius = max(older.radius, beat.radius)
                older.crossing = older.crossing or beat.crossing
                older.lo_turn, older.hi_turn = older.lo_turn or beat.lo_turn, \
                    older.hi_turn or beat.hi_turn
                older.waits += beat.waits
                older.confirmed = older.confirmed or beat.confirmed
                break
            else:
                kept.append(beat)
        self.beats = kept

    def _beat_of(self, person: Walker, speed: float) -> Beat | None:
        """The beat a tracked person is on: their own track's, or the one they walk along."""
        best, best_off = None, _BEAT_WIDTH
        for beat in self.beats:
            if beat.track == person.id:
                return beat
            s, off = beat.along(person.x, person.y)
            if off >= best_off or not beat.lo - _BEAT_REACH <= s <= beat.hi + _BEAT_REACH:
                continue
            if speed >= self.min_speed:
                if abs(person.vx * beat.ux + person.vy * beat.uy) < 0.7 * speed:
                    continue  # walking across it, not along it
            elif min(abs(s - beat.lo), abs(s - beat.hi)) > _TURN_TOLERANCE:
                continue  # standing, and not at one of its ends: somebody else
            best, best_off = beat, off
        return best

    @staticmethod
    def _fit(beat: Beat, points: list[tuple[float, float]]) -> None:
        """The beat's line through the points seen on it (principal axis) and its extent."""
        xy = np.asarray(points, dtype=np.float64)
        if len(xy) >= 5:
            centre = xy.mean(axis=0)
            spread = np.cov((xy - centre).T)
            values, vectors = np.linalg.eigh(spread)
            if values[1] > 4 * max(values[0], 1e-9):  # a line, not a blob of noise
                ux, uy = vectors[:, 1]
                if ux * beat.ux + uy * beat.uy < 0:
                    ux, uy = -ux, -uy
                beat.ox, beat.oy, beat.ux, beat.uy = float(centre[0]), float(centre[1]), \
                    float(ux), float(uy)
        s = (xy[:, 0] - beat.ox) * beat.ux + (xy[:, 1] - beat.oy) * beat.uy
        beat.lo, beat.hi = float(s.min()), float(s.max())

    def _waits(self, beat: Beat) -> tuple[float, ...]:
        """The waits at the ends a beat's walker may make: from none to ``turn_wait`` until
        one was watched; then from the shortest watched (less the tracker's lag) to the
        longest."""
        if not beat.waits:
            return (0.0, 0.5 * self.turn_wait, self.turn_wait)
        shortest = max(0.0, min(beat.waits) - _WAIT_SLACK)
        return (shortest, 0.5 * (shortest + max(beat.waits)), max(beat.waits))

    def _beat_check(self, beat: Beat, pose: tuple[float, float, float], path: np.ndarray,
                    speed: float, now: float, delay: float,
                    way: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[str, float]:
        """What going on means for one beat: ("clear", inf), ("along", t) (the robot's way
        runs along the beat: waiting does not help, the planners pass the walker),
        ("approach", t) (going on a second more still leaves a safe place to stand),
        ("stand", t) (stand now: going on enters the walker's zone in t s) or
        ("go", t) (standing here would be no safer: the walker comes at the robot)."""
        since = (now - beat.seen) + self.beat_times
        waits = self._waits(beat)
        walker = beat.point(beat.predict(since, waits))            # (K, T, 2)
        reach = beat.radius + self.margin

        def first_hit(track: np.ndarray) -> int:
            gap = np.hypot(walker[..., 0] - track[:, 0], walker[..., 1] - track[:, 1])
            inside = (gap < reach).any(axis=0)
            return int(np.argmax(inside)) if inside.any() else -1

        way = self.way_ahead(pose, path) if way is None else way
        going = self.robot_track(pose, path, speed, self.beat_times, delay, way=way)
        hits = [first_hit(going), first_hit(self.robot_track(pose, path, _SLOW_FACTOR * speed,
                                                             self.beat_times, delay, way=way))]
        hits = [h for h in hits if h >= 0]
        if not hits:
            return "clear", math.inf
        hit = min(hits)
        ttc = float(self.beat_times[hit])
        a, b = going[max(hit - 10, 0)], going[min(hit + 10, len(going) - 1)]
        heading = math.hypot(b[0] - a[0], b[1] - a[1])
        if heading > 1e-6 and abs((b[0] - a[0]) * beat.ux + (b[1] - a[1]) * beat.uy) \
                > _ALONG_COS * heading:
            return "along", ttc
        if first_hit(self.robot_track(pose, path, speed, self.beat_times, delay,
                                      stop_after=_LOOKAHEAD, way=way)) < 0:
            return "approach", ttc
        if first_hit(self.robot_track(pose, path, 0.0, self.beat_times, way=way)) < 0:
            return "stand", ttc
        return "go", ttc

    # -------------------------------------------------------------------- decision
    def decide(self, pose: tuple[float, float, float], path: np.ndarray, speed: float,
               walkers: list[Walker], dt: float, now: float | None = None,
               people: list[Walker] | None = None, turn_rate: float = 0.0) -> Conflict | None:
        """The walker to stand still for this cycle (``dt`` s since the last one), or None to
        go on. Only people walking at ``min_speed`` or more are considered.

        With ``now`` (the clock, s) the beats are used too: ``people`` (every tracked person,
        default ``walkers``) teach them, and a beat that crosses the way is checked over
        ``beat_horizon`` against where its walker may be (:meth:`Beat.predict`), whether the
        walker is in view or not. ``turn_rate`` (rad/s, 0: none) is how fast the robot turns
        to its path before it drives."""
        if not self.enabled:
            return None
        if self._yielding is not None:  # the last cycle was spent standing
            self.records[self._yielding].seconds += dt
        worst: Conflict | None = None
        way = self.way_ahead(pose, path)  # every track of this cycle walks the same way
        by_beat: set[str] = set()
        if now is not None:
            self.observe(walkers if people is None else people, now)
            delay = self._turn_delay(pose, path, turn_rate)
            for beat in self.beats:
                if beat.hi - beat.lo < _MIN_BEAT or not beat.confirmed:
                    continue  # not walked far yet (or tracker noise round a standing person)
                record = self.records.get(beat.id)
                if record is not None and record.seconds >= self.max_wait:
                    record.capped = True  # then only the swept-zone rule below, as for anyone
                    continue
                verdict, ttc = self._beat_check(beat, pose, path, speed, now, delay, way)
                if verdict == "along":
                    continue  # the swept-zone rule below, as for any walker
                if verdict != "clear":
                    beat.crossing = True
                by_beat.add(beat.track)
                if verdict == "stand" and (worst is None or ttc < worst.time_to_conflict):
                    now_at = beat.point(beat.predict(np.array([now - beat.seen]), (0.0,)))
                    worst = Conflict(beat.id, beat.radius, ttc, 0.0,
                                     (float(now_at[0, 0, 0]), float(now_at[0, 0, 1])))
        going = self.robot_track(pose, path, speed, way=way)
        for walker in walkers:
            if walker.id in by_beat or math.hypot(walker.vx, walker.vy) < self.min_speed:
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

    def lanes(self) -> list[tuple[float, float, float, float, float]]:
        """The beats that crossed the robot's way, as lanes to plan round: (x0, y0, x1, y1,
        reach) -- the walked segment (0.3 m longer at each end) and the walker's zone radius
        + ``margin`` + 0.15 m (the controller cuts the planned corner round the lane's end:
        measured 1.55 m from a 1.6 m walker with the radius + margin alone)."""
        out = []
        for beat in self.beats:
            if beat.crossing and self.enabled and beat.confirmed \
                    and beat.hi - beat.lo >= _MIN_BEAT:
                (x0, y0), (x1, y1) = beat.point(np.array([beat.lo - _END_SLACK,
                                                          beat.hi + _END_SLACK]))
                out.append((float(x0), float(y0), float(x1), float(y1),
                            beat.radius + self.margin + _LANE_CLEARANCE))
        return out

    @staticmethod
    def _turn_delay(pose: tuple[float, float, float], path: np.ndarray,
                    turn_rate: float) -> float:
        """Seconds the robot needs to turn to its path's direction before it drives."""
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if turn_rate <= 0 or len(path) == 0:
            return 0.0
        d = np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])
        ahead = path[np.flatnonzero(d > _LOOKAHEAD_DISTANCE)]
        if len(ahead) == 0:
            return 0.0
        target = ahead[0]
        error = math.atan2(target[1] - pose[1], target[0] - pose[0]) - pose[2]
        error = math.atan2(math.sin(error), math.cos(error))
        return abs(error) / turn_rate

    def notes(self) -> list[str]:
        """One line per person the robot stood for during this goal."""
        return [r.describe(self.max_wait) for r in self.records.values() if r.seconds > 0]
