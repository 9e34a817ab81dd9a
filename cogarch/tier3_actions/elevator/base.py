"""What every elevator action shares: geometry, the people tracked, talking, the laser, the KB."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cogarch.errors import CogarchError, ConfigError
from cogarch.knowledge_graph.graph import GraphError
from cogarch.tier3_actions.base import ActionComponent
from cogarch.tier3_actions.elevator.geometry import ElevatorGeometry, Point
from cogarch.tier3_actions.facing import stop
from cogarch.tier3_actions.symbols import heading_error, robot_pose, wrapped
from cogarch.tier4_skills.dialogue.understanding import Reading, understand


def floors_in_ride(ride_s: float | None, per_floor: float, cycle: float) -> int | None:
    """Floors the cab travelled in one ride whose doors stayed shut ``ride_s`` seconds (a
    door cycle to close, the travel, a cycle to open); None when the time was not seen or
    fits no whole number of floors (the cab stood idle, the doors were held)."""
    if ride_s is None:
        return None
    travel = float(ride_s) - 2.0 * cycle
    n = round(travel / per_floor)
    if n < 1 or abs(travel - n * per_floor) > 0.35 * per_floor:
        return None
    return int(n)


def floors_after_rides(start: int, rides: list[int], floors: set[int]) -> set[int]:
    """The floors the cab can be at after rides of ``rides`` floors each (up or down) from
    ``start``, staying within the building's ``floors``."""
    possible = {start}
    for n in rides:
        possible = {f + d for f in possible for d in (n, -n) if f + d in floors}
    return possible


#: Metres from the door line within which a beam's end is on the closed doors (door_view).
DOOR_PANEL = 0.12

#: Seconds the laser must see the doors' new state before a change counts (watch_doors).
DOORS_SETTLE = 0.6


class DoorwayBlock:
    """The robot's way through the cab's doorway is blocked: since when, and when it last
    asked for room (``enter_elevator`` and ``exit_elevator`` share it).

    Args:
        make_room_after: seconds blocked before the robot does something about it.
        ask_every: seconds between two requests for room.
    """

    def __init__(self, make_room_after: float, ask_every: float) -> None:
        self.make_room_after = float(make_room_after)
        self.ask_every = float(ask_every)
        self.since: float | None = None
        self.asked_at = -math.inf
        self.asked: list[str] = []  # whom, in order
        self.clear_since: float | None = None

    def clear(self) -> None:
        """The way is free again."""
        self.since = None

    def clear_for(self, now: float, busy: bool, hold: float = 1.5) -> bool:
        """While backed off: True once the doorway has been clear (not ``busy``) for
        ``hold`` seconds, time to go again."""
        if busy:
            self.clear_since = None
            return False
        if self.clear_since is None:
            self.clear_since = now
        return now - self.clear_since >= hold

    def blocked(self, now: float) -> float:
        """The way is blocked now: seconds it has been so."""
        if self.since is None:
            self.since = now
        return now - self.since

    def must_act(self, now: float) -> bool:
        """Blocked for ``make_room_after`` seconds (call after :meth:`blocked`)."""
        return self.since is not None and now - self.since >= self.make_room_after

    def ask_room(self, action: ElevatorAction, text: str, blockers: list[str]) -> bool:
        """Ask for room if it is time to (again): the blocker asked least recently first,
        since asking the one who just refused again helps least. True when it asked."""
        if action.now - self.asked_at < self.ask_every:
            return False
        fresh = [b for b in blockers if b not in self.asked]
        to = fresh[0] if fresh else min(blockers, key=self.asked.index, default=None)
        if to is not None:
            if to in self.asked:
                self.asked.remove(to)
            self.asked.append(to)
        action.speak(text, to)
        self.asked_at = action.now
        return True


class ElevatorAction(ActionComponent):
    """What every elevator action shares: geometry, people, talking, the laser, the KB.

    Args:
        timeout: seconds before the action gives up (and the executive replans).
        answer_timeout: seconds to wait for an answer before asking someone else.
        executive: the executive component whose knowledge base sensed facts go to.
    """

    dependencies = ("dialogue", "people_detector")
    rate_hz = 10.0
    default_timeout = 60.0
    default_answer_timeout = 6.0

    def __init__(self, name: str | None = None, *, timeout: float | None = None,
                 answer_timeout: float | None = None, executive: str = "executive",
                 **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.timeout = float(self.default_timeout if timeout is None else timeout)
        answer_timeout = self.default_answer_timeout if answer_timeout is None \
            else answer_timeout
        for key, value in (("timeout", self.timeout), ("answer_timeout", answer_timeout)):
            if not value > 0:
                raise ConfigError(f"{key} must be > 0 s, got {value}", key=f"{self.name}.{key}")
        self.answer_timeout = float(answer_timeout)
        self.executive_name = executive
        self.started_at = 0.0
        self.geometry: ElevatorGeometry | None = None
        self._question_at = -math.inf
        self._question_to: str | None = None
        self._heard_index = 0
        self._clarified = 0

    # ------------------------------------------------------------------ lifecycle
    def on_start(self) -> None:
        self.started_at = self.now
        self._question_at = -math.inf
        self._question_to = None
        self._heard_index = len(self.dialogue.heard)
        self._clarified = 0
        try:
            self.geometry = ElevatorGeometry.from_graph(self.graph, self.elevator_symbol())
            self.begin()
        except CogarchError as exc:
            self.abort(str(exc))

    def elevator_symbol(self) -> str:
        return self.arguments[1]

    def begin(self) -> None:
        """Subclass hook: the run starts (``self.geometry`` is set)."""

    def step(self) -> None:
        if self.done:
            return
        if self.now - self.started_at > self.timeout:
            self.on_timeout()
            if not self.done:
                stop(self.runtime)
                self.abort(f"{self.pddl_action} gave up after {self.timeout:g} s: "
                           f"{self.waiting_for()}")
            return
        try:
            self.watch_doors()
            self.tick()
        except CogarchError as exc:
            stop(self.runtime)
            self.abort(str(exc))

    def tick(self) -> None:
        """Subclass hook: one step of the action."""

    def waiting_for(self) -> str:
        """What the action was still waiting for, for the timeout's reason."""
        return "no progress"

    def on_timeout(self) -> None:
        """Subclass hook: correct the knowledge base before a timeout aborts the run."""

    def on_cancel(self) -> None:
        stop(self.runtime)

    # ------------------------------------------------------------------ the robot's senses
    @property
    def dialogue(self) -> Any:
        return self.dependency("dialogue")

    @property
    def kb(self) -> Any:
        return self.runtime.component(self.executive_name).kb

    @property
    def base_frame(self) -> str:
        return getattr(self.runtime.robot, "base_frame", "base_link")

    def pose(self) -> tuple[float, float, float]:
        return robot_pose(self.graph, self.base_frame)

    def people(self) -> list[tuple[str, float, float]]:
        """Tracked people (id, x, y) in the map, as the people detector put them in the graph."""
        out = []
        for person in self.graph.nodes("person"):
            try:
                x, y, _ = self.graph.pose2d(person)
            except GraphError:
                continue
            out.append((person, x, y))
        return out

    def people_moving_by_the_cab(self, speed: float = 0.15) -> list[str]:
        """Tracked people walking in the cab or within a metre of its door (getting in or out)."""
        assert self.geometry is not None
        cx, cy = self.geometry.door_centre
        out = []
        for node, x, y in self.people():
            near = self.geometry.inside(x, y, margin=0.2) or (
                abs(x - cx) <= self.geometry.door_width and
                self.geometry.distance_to_door_line(x, y) <= 1.0)
            vx, vy = (self.graph.node(node).get("velocity") or (0.0, 0.0))[:2]
            if near and math.hypot(vx, vy) > speed:
                out.append(node)
        return out

    def inward_speed(self, node: str) -> float:
        """How fast a tracked person walks into the cab (m/s, negative: out of it)."""
        assert self.geometry is not None
        dx, dy = self.geometry.door_point(1.0)
        cx, cy = self.geometry.door_centre
        vx, vy = (self.graph.node(node).get("velocity") or (0.0, 0.0))[:2]
        return float(vx * (dx - cx) + vy * (dy - cy))

    def people_in_the_doorway(self, depth: float = 0.3) -> list[str]:
        """Tracked people in the doorway: within ``depth`` of the door line inside the cab
        or within 0.8 m of it outside (someone there is passing through, or about to)."""
        assert self.geometry is not None
        cx, _ = self.geometry.door_centre
        half = 0.5 * self.geometry.door_width
        return [node for node, px, py in self.people()
                if abs(px - cx) <= half + 0.25 and self.geometry.distance_to_door_line(px, py)
                <= (depth if self.geometry.inside(px, py) else 0.8)]

    def people_in_cab(self) -> list[tuple[str, float, float]]:
        assert self.geometry is not None
        return [p for p in self.people() if self.geometry.inside(p[1], p[2], margin=0.1)]

    def beams_towards(self, point: Point, half_width: float) -> tuple[np.ndarray, np.ndarray]:
        """(angles in the map, ranges) of the laser beams passing within ``half_width`` of
        ``point`` sideways."""
        scan = self.runtime.robot.laser_scan()
        if scan is None:
            return np.zeros(0), np.zeros(0)
        x, y, yaw = self.pose()
        d = math.hypot(point[0] - x, point[1] - y)
        if d < 1e-6:
            return np.zeros(0), np.zeros(0)
        bearing = math.atan2(point[1] - y, point[0] - x) - yaw
        half_angle = math.atan2(half_width, d)
        angles = scan.angles()
        keep = np.abs(wrapped(angles - bearing)) <= half_angle
        return angles[keep] + yaw, np.asarray(scan.ranges)[keep]

    def door_view(self) -> bool | None:
        """What the laser says of the doorway: open (beams reach past the door line), closed,
        or None when it cannot tell (the door is out of its field of view or hidden).

        Beams that end on a tracked person are left out: a person in front of the door is not
        the door.
        """
        assert self.geometry is not None
        x, y, _ = self.pose()
        centre = self.geometry.door_centre
        d = math.hypot(centre[0] - x, centre[1] - y)
        angles, ranges = self.beams_towards(centre, 0.5 * self.geometry.door_width - 0.12)
        if len(ranges) < 2:
            return None
        finite = np.where(np.isfinite(ranges), ranges, 30.0)
        ex, ey = x + finite * np.cos(angles), y + finite * np.sin(angles)
        on_person = np.zeros(len(ranges), dtype=bool)
        for _, px, py in self.people():
            on_person |= np.hypot(ex - px, ey - py) <= 0.4
        seen = ~on_person
        if not np.any(seen):
            return None
        beyond = finite[seen] > d + 0.45
        if np.mean(beyond) >= 0.5:
            return True
        if np.mean(beyond) >= 0.15:
            # Beams pass through: no closed door lets them. Someone the tracker lost stands
            # in the open doorway and stops the others near the door line, which looks
            # like a closed door (a stop judged over while the doors stood open).
            return None
        # Closed doors stop the beams on the door line (a panel a few cm thick); something
        # nearer or farther is in the way. (A person standing in the doorway stops them a
        # body's radius off the line: that is no closed door.)
        x1, y1, x2, y2 = self.geometry.door
        length = math.hypot(x2 - x1, y2 - y1) or 1.0
        off_line = np.abs((ex - x1) * (y2 - y1) - (ey - y1) * (x2 - x1)) / length
        stopped = seen.copy()
        stopped[seen] = ~beyond
        return False if np.all(off_line[stopped] < DOOR_PANEL) else None

    def doorway_open(self) -> bool:
        """The laser sees through the doorway (False when closed or when it cannot tell)."""
        return self.door_view() is True

    def watch_doors(self) -> None:
        """Keep what the laser last saw of the doors on the elevator's graph node.

        The riding actions take turns (asking, waiting, asking again) while the cab moves;
        the node is their shared memory of when the doors were last seen closed.

        A change (open to closed, closed to open) counts once the laser has seen it for
        :data:`DOORS_SETTLE` seconds without a reading of the old state between, and dates
        from its first reading: someone passing the doorway can make one scan look like
        closed doors (a stop judged over, a stop taken for a new one), real doors take a
        whole door cycle to move. Doors out of sight for longer than the shortest ride
        (:meth:`shortest_ride`) and open again count as closed meanwhile, their ride's time
        unknown.
        """
        view = self.door_view()
        node = self.elevator_symbol()
        seen = self.graph.node(node)
        blind_since = seen.get("doors_unread_since")
        if view is None:
            if blind_since is None:
                self.graph.update_node(node, doors_unread_since=self.now)
            return
        if blind_since is not None:
            sight: dict[str, Any] = {"doors_unread_since": None}
            if view and seen.get("doors_seen") == "open" and \
                    self.now - float(blind_since) >= self.shortest_ride():
                # Out of sight (a rider between the robot and the doors) for longer than
                # the cab takes to close, go one floor and open, and open now: it went
                # somewhere meanwhile. A closing not seen (its ride's time unknown), so
                # that this opening is a stop; missed, the robot rode on past its floor.
                sight.update(doors_seen="closed", doors_seen_at=blind_since,
                             doors_closed_seen_at=blind_since, doors_closing_seen_at=None,
                             doors_change_since=None)
            self.graph.update_node(node, **sight)
            seen = self.graph.node(node)
        state = "open" if view else "closed"
        before, before_at = seen.get("doors_seen"), seen.get("doors_seen_at")
        if before == state:
            attrs: dict[str, Any] = {"doors_seen_at": self.now, "doors_change_since": None}
            if not view:
                attrs["doors_closed_seen_at"] = self.now
            self.graph.update_node(node, **attrs)
            return
        since = seen.get("doors_change_since")
        if before is not None:
            if since is None or seen.get("doors_change_to") != state:
                self.graph.update_node(node, doors_change_since=self.now, doors_change_to=state)
                return
            if self.now - float(since) < DOORS_SETTLE:
                return
        changed_at = self.now if since is None else float(since)
        watched = before_at is not None and changed_at - float(before_at) <= 1.0
        attrs = {"doors_seen": state, "doors_seen_at": self.now, "doors_change_since": None}
        if not view:
            attrs["doors_closed_seen_at"] = self.now
            if before == "open":
                # The doors began to close in view: the ride clock starts (None: missed).
                attrs["doors_closing_seen_at"] = changed_at if watched else None
        elif before == "closed":
            # The doors opened: a stop. How long they stayed shut (closing seen and opening
            # seen) tells how far the cab travelled (:meth:`ride_floors`).
            closing = seen.get("doors_closing_seen_at")
            opening = int(seen.get("door_openings") or 0) + 1
            attrs["door_openings"] = opening
            attrs["last_ride_s"] = changed_at - float(closing) \
                if closing is not None and watched else None
            attrs["doors_closing_seen_at"] = None
            # Every ride's time, by the opening that ended it: rides chain from the last
            # stop of known floor over stops whose floor nobody told (ride_floors).
            rides = [r for r in seen.get("rides") or [] if int(r[0]) > opening - 8]
            attrs["rides"] = rides + [[opening, attrs["last_ride_s"]]]
        self.graph.update_node(node, **attrs)

    def shortest_ride(self) -> float:
        """Seconds the doors stay shut on the shortest ride: closing, one floor, opening
        (the elevator node's timing; 8 s when it has none)."""
        timing = self.cab_timing()
        if timing is None:
            return 8.0
        per_floor, cycle = timing
        return per_floor + 2.0 * cycle

    def cab_timing(self) -> tuple[float, float] | None:
        """(seconds per floor, seconds per door cycle) from the elevator node (what the robot
        knows of the building), or None when it has no timing."""
        node = self.graph.node(self.elevator_symbol())
        per_floor, cycle = node.get("travel_time_per_floor"), node.get("door_cycle_time")
        if per_floor is None or cycle is None:
            return None
        return float(per_floor), float(cycle)

    def doors_closed(self) -> bool:
        """The doors are closed, as :meth:`watch_doors` settled it and the laser sees now
        (one scan that looks closed is not enough)."""
        seen = self.graph.node(self.elevator_symbol())
        at = seen.get("doors_seen_at")
        return seen.get("doors_seen") == "closed" and at is not None and \
            self.now - float(at) <= 0.25

    def doors_open(self, hold: float = 2.0) -> bool:
        """The doors are open, as :meth:`watch_doors` settled it (seen open for
        :data:`DOORS_SETTLE` seconds), and last seen so at most ``hold`` seconds ago.

        Scans the laser cannot read (someone standing in the doorway, or between the robot
        and the door) do not undo a settled opening: taking each of them for "not open"
        kept a stop with a person in the open doorway from ever counting (seed 20: the
        doors stood open 17 s at the robot's floor, read open, unreadable, open, ...).
        """
        seen = self.graph.node(self.elevator_symbol())
        at = seen.get("doors_seen_at")
        return seen.get("doors_seen") == "open" and at is not None and \
            self.now - float(at) <= hold

    def note_floor_here(self, floor: int | None) -> None:
        """The floor of the cab at this stop (the doors' latest opening), for the ride clock
        of the next stop; None: not known."""
        node = self.graph.node(self.elevator_symbol())
        self.graph.update_node(self.elevator_symbol(), floor_known=None if floor is None else
                               [int(node.get("door_openings") or 0), int(floor)])

    def ride_floors(self) -> tuple[set[int], bool] | None:
        """Where the cab can be now, by how long its doors stayed shut on each ride since
        the last stop whose floor the robot knows: ({floors}, the last floor known is the
        boarding floor and one ride led here), or None when it cannot tell (a closing or
        opening not seen, a ride whose time fits no whole number of floors: the cab stood
        idle, doors held).

        Rides chain over stops whose floor nobody told (the robot alone in the cab, or
        asking for its button while the cab stopped): from floor 0, two floors then two
        floors again leaves {0} (4 is no floor). The cab's timing (seconds per floor, per
        door cycle) is what the robot knows of the building, as it knows the map: the
        elevator node's ``travel_time_per_floor`` and ``door_cycle_time``.
        """
        node = self.graph.node(self.elevator_symbol())
        known = node.get("floor_known")
        timing = self.cab_timing()
        if known is None or timing is None:
            return None
        per_floor, cycle = timing
        openings = int(node.get("door_openings") or 0)
        first = int(known[0])
        rides = {int(r[0]): r[1] for r in node.get("rides") or []}
        if not rides and node.get("last_ride_s") is not None:
            rides = {openings: node.get("last_ride_s")}  # one ride noted the old way
        if openings <= first:
            return None
        floors_travelled = [floors_in_ride(rides.get(j), per_floor, cycle)
                            for j in range(first + 1, openings + 1)]
        if any(n is None for n in floors_travelled):
            return None
        floors = set(node.get("floors") or [])
        possible = floors_after_rides(int(known[1]), floors_travelled, floors)  # type: ignore[arg-type]
        return possible, len(floors_travelled) == 1 and \
            node.get("boarded_floor") == int(known[1]) and first == node.get("boarding_opening")

    def new_stop(self) -> bool:
        """The doors were seen closed since the robot got in and since the last stop judged
        (so doors open now mean a stop not judged yet)."""
        judged = max(self.elevator_note("robot_entered_at"), self.elevator_note("stop_judged_at"))
        return self.elevator_note("doors_closed_seen_at") > judged

    def elevator_note(self, key: str, default: float = -math.inf) -> float:
        value = self.graph.node(self.elevator_symbol()).get(key)
        return default if value is None else float(value)

    def blocked_ahead(self, clearance: float, reach: float = math.inf) -> bool:
        """Something within ``clearance`` of the robot's front along its way.

        Args:
            clearance: metres of the way ahead that must be free for the robot's body.
            reach: metres the robot still has to drive; obstacles beyond are not in the way.
        """
        beams = self.body_and_beams()
        if beams is None:
            return False
        radius, angles, ranges = beams
        finite = np.isfinite(ranges)
        along = np.where(finite, ranges * np.cos(angles), np.inf)
        lateral = np.where(finite, ranges * np.sin(angles), np.inf)
        # The body swept over the next stretch of the way (up to the goal) must stay clear.
        stretch = min(clearance, reach)
        past = np.clip(along, 0.0, stretch)
        gap = np.hypot(along - past, lateral)
        return bool(np.any((along > 0.0) & (gap < radius + 0.03)))

    def body_and_beams(self) -> tuple[float, np.ndarray, np.ndarray] | None:
        """(the robot's radius, beam angles in its frame, ranges) of the latest laser scan,
        or None before the first scan: what the blocked-way checks read."""
        scan = self.runtime.robot.laser_scan()
        if scan is None:
            return None
        radius = float(getattr(self.runtime.robot, "radius", 0.27))
        return radius, scan.angles(), np.asarray(scan.ranges)

    def distance_to(self, point: Point) -> float:
        x, y, _ = self.pose()
        return math.hypot(point[0] - x, point[1] - y)

    # ------------------------------------------------------------------ talking
    def new_answers(self) -> list[Any]:
        """Responses heard since the last call (from anyone)."""
        heard = self.dialogue.heard
        new = heard[self._heard_index:]
        self._heard_index = len(heard)
        return [h for h in new if h.time >= self._question_at]

    def new_readings(self, context: str = "floor") -> list[tuple[Any, Reading]]:
        """Responses heard since the last question, each with what the robot understood
        (``context``: what it asked, see :func:`understand`)."""
        return [(heard, understand(heard.text, context=context)) for heard in self.new_answers()]

    def judge_request(self, heard: Any, reading: Reading, request: str) -> str | None:
        """What an answer to a request (call the cab, press a button) means for the action.

        Returns ``"agreed"`` (a clear yes), ``"next"`` (no, or does not know: ask somebody
        else now) or None (keep listening). A yes the robot is not sure of, or a question
        back ("Which floor?"), gets the request again, to that person, once per question.
        """
        if reading.intent == "agree" and reading.confident:
            return "agreed"
        if reading.intent in ("refuse", "dont_know") and reading.confident:
            return "next"
        if reading.intent in ("agree", "refuse", "question", "answer"):
            if self._clarified < 2:
                self._clarified += 1
                prefix = "Sorry, I did not quite get that. " if reading.intent != "question" \
                    else ""
                self.ask(prefix + request, heard.speaker if self._is_person(heard.speaker)
                         else None)
                return None
            return "next"
        return None

    def _is_person(self, node: str) -> bool:
        return self.graph.has_node(node) and self.graph.node_type(node) == "person"

    def speak(self, text: str, to: str | None) -> None:
        """Say ``text`` to a tracked person (or everyone in earshot when None).

        An adapter that can aim its voice at a tracked person (``aim_speech``) is told whom
        the robot faces, so that the person meant hears it.
        """
        self._aim(to)
        self.dialogue.say(text, to=to)

    def _aim(self, to: str | Point | None) -> None:
        robot = self.runtime.robot
        if to is not None and hasattr(robot, "aim_speech"):
            robot.aim_speech(to)

    def ask_towards(self, text: str, point: Point) -> None:
        """Ask whoever stands at ``point`` (a rider seen there), by aiming the voice there."""
        self._aim(point)
        self.dialogue.ask(text, to=None)
        self._question_at = self.now
        self._question_to = None
        self._heard_index = len(self.dialogue.heard)

    def ask(self, text: str, to: str | None) -> None:
        """Ask ``to`` (a tracked person node, or everyone in earshot when None)."""
        self._aim(to)
        self.dialogue.ask(text, to=to)
        self._question_at = self.now
        self._question_to = to
        self._heard_index = len(self.dialogue.heard)

    @property
    def question_pending(self) -> bool:
        return self.now - self._question_at < self.answer_timeout

    def nearest(self, people: list[tuple[str, float, float]], point: Point) -> list[str]:
        """Person ids by distance to ``point``."""
        return [p[0] for p in sorted(people, key=lambda p: math.hypot(p[1] - point[0],
                                                                      p[2] - point[1]))]

    # ------------------------------------------------------------------ kb
    def retract(self, *fact: str) -> None:
        """Remove a fact the world no longer supports (sensed, not planned)."""
        self.kb.remove_fact(tuple(fact))

    # ------------------------------------------------------------------ driving
    def drive_towards(self, target: Point, speed: float, tolerance: float = 0.08,
                      through: bool = False) -> bool:
        """One step of a straight-line approach; True once within ``tolerance`` (and
        stopped there, unless ``through``).

        ``through``: the target is a point on the way (in the doorway), not a place to stop
        at: no slowing down for it. Slowing to a halt at each of the doorway's route points
        kept the robot in the doorway twice as long as driving through it, long enough for
        someone walking in behind it to be held up there (a door-blocking episode)."""
        x, y, yaw = self.pose()
        d = math.hypot(target[0] - x, target[1] - y)
        if d <= tolerance:
            if not through:
                stop(self.runtime)
            return True
        error = heading_error((x, y, yaw), target)
        angular = max(-1.0, min(1.0, 2.0 * error))
        linear = speed * max(0.0, math.cos(error)) ** 4 if abs(error) < 0.6 else 0.0
        if not through:
            linear = min(linear, 0.6 * d + 0.05)
        self.runtime.robot.send_velocity(linear, angular)
        return False

