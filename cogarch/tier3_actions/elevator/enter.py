"""``enter_elevator``: drive into the cab to a free spot, letting people out first, and face the door."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cogarch.tier3_actions.elevator.base import DoorwayBlock, ElevatorAction
from cogarch.tier3_actions.elevator.geometry import Point, floor_number
from cogarch.tier3_actions.facing import stop, turn_towards
from cogarch.tier3_actions.symbols import heading_error, pose_in_map


class EnterElevatorAction(ElevatorAction):
    """``enter_elevator(?r ?e ?from ?cab ?f)``: drive into the cab and turn to face the door.

    The robot heads for the free spot of the cab farthest from the riders, asks whoever
    stands in its way to make room, and turns round once inside. If the doors close before
    it is through, the action fails and ``doors_open`` and ``elevator_called`` are retracted
    (the call was served), so the replan asks for the cab again.

    When it is blocked by people on their way out (walking in the cab or its doorway, or
    standing in the doorway, pinned there by the robot itself), it says "after you", backs
    off in front of the door and comes back once the doorway has been clear for a moment (at
    most ``max_yields`` times; after that it asks for room). Riders standing where they like
    are not on their way out: once the robot is in the cab and clear of the doorway, blocked
    by them, it rides where it is. Doors seen closing with the robot in the cab mean the ride
    has begun: it rides where it is too (backing out would put it out at the next stop).

    Args:
        speed: m/s while driving in.
        make_room_after: seconds blocked before asking people to make room (or yielding).
        max_yields: times the robot backs off to let people out before only asking.
        yield_distance: metres in front of the door line the robot backs off to.
    """

    name = "enter_elevator"
    pddl_action = "enter_elevator"
    default_timeout = 40.0

    def __init__(self, name: str | None = None, *, speed: float = 0.4,
                 make_room_after: float = 2.0, max_yields: int = 2,
                 yield_distance: float = 1.4, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.speed = float(speed)
        self.make_room_after = float(make_room_after)
        self.phase = "approach"
        self.spot: Point | None = None
        self.route: list[Point] = []
        self.block = DoorwayBlock(self.make_room_after, ask_every=4.0)
        self.max_yields = int(max_yields)
        self.yield_distance = float(yield_distance)
        self._yields = 0

    def begin(self) -> None:
        assert self.geometry is not None
        self.phase = "approach"
        self.block = DoorwayBlock(self.make_room_after, ask_every=4.0)
        self._yields = 0
        self._began_at = self.now
        self._boarding_opening = int(self.graph.node(self.elevator_symbol()).get(
            "door_openings") or 0)
        self._settled_inside = False
        self._riders: dict[tuple[float, float], Point] = {}
        self._going_in: dict[str, float] = {}  # person -> last seen walking into the cab
        self._going_out: dict[str, float] = {}  # ... out of it
        self._following_since: float | None = None
        cab_symbol = self.arguments[3]
        x, y, _ = pose_in_map(self.graph, cab_symbol, "cab waypoint")
        self.spot = self.free_spot((x, y))
        self.route = self.entry_route()

    def entry_route(self) -> list[Point]:
        """Through the doorway, then to the spot: along the doorway's lane farthest from the
        riders standing just inside (the middle when nobody is near), so that a rider at the
        front of the cab does not block the way in."""
        assert self.geometry is not None and self.spot is not None
        radius = float(getattr(self.runtime.robot, "radius", 0.27))
        # (the jambs are walls of some thickness: keep well clear of them)
        slack = max(0.0, 0.5 * self.geometry.door_width - radius - 0.12)
        x1, y1, x2, y2 = self.geometry.door
        width = self.geometry.door_width or 1.0
        ux, uy = (x2 - x1) / width, (y2 - y1) / width
        riders = [(px, py) for _, px, py in self.people_in_cab()]

        def lane(offset: float, depth: float) -> Point:
            px, py = self.geometry.door_point(depth)  # type: ignore[union-attr]
            return (px + offset * ux, py + offset * uy)

        def clearance(offset: float) -> float:
            inside = lane(offset, 0.45)
            return min((math.hypot(inside[0] - px, inside[1] - py) for px, py in riders),
                       default=math.inf)

        offsets = (0.0, -slack, slack) if slack > 0.02 else (0.0,)
        best = max(offsets, key=lambda o: (min(clearance(o), 1.0), -abs(o)))
        return [lane(best, -0.3), lane(best, 0.45), self.spot]

    def free_spot(self, preferred: Point) -> Point:
        """A point of the cab clear of the riders (the preferred one when nobody is near)."""
        assert self.geometry is not None
        xmin, ymin, xmax, ymax = self.geometry.cab
        riders = [(px, py) for _, px, py in self.people_in_cab()]
        margin = 0.33
        if min((math.hypot(preferred[0] - px, preferred[1] - py) for px, py in riders),
               default=math.inf) >= 0.75:
            return preferred  # the cab waypoint leaves the side lanes to the riders
        best, best_score = preferred, -math.inf
        for gx in np.linspace(xmin + margin, xmax - margin, 5):
            for gy in np.linspace(ymin + margin, ymax - margin - 0.6, 6):
                gap = min((math.hypot(gx - px, gy - py) for px, py in riders), default=2.0)
                score = min(gap, 1.0) - 0.5 * math.hypot(gx - preferred[0], gy - preferred[1])
                if score > best_score:
                    best, best_score = (float(gx), float(gy)), score
        return best

    def tick(self) -> None:
        assert self.geometry is not None and self.spot is not None
        x, y, _ = self.pose()
        # Once in the doorway the robot holds the doors open itself (and sees only its jambs).
        in_doorway = self.geometry.inside(x, y) or \
            self.geometry.distance_to_door_line(x, y) <= 0.2
        if self.phase in ("approach", "yield") and self.geometry.inside(x, y) and \
                self.doors_closed():
            # The doors closed with the robot in the cab: it rides from where it is (backing
            # out now would mean getting out at whatever floor the cab stops at next).
            self.settle()
            return
        if self.phase == "approach":
            for _, px, py in self.people_in_cab():
                self._riders[(round(px, 1), round(py, 1))] = (px, py)
            self.watch_walkers()
            if not in_doorway and self.doors_closed():
                stop(self.runtime)
                # The call was served and is over: the replan asks for the cab again.
                self.retract("doors_open", self.arguments[1], self.arguments[4])
                self.retract("elevator_called", self.arguments[1], self.arguments[4])
                self.abort("the elevator doors closed before the robot got in")
                return
            # Someone in the doorway is let through before the robot drives into it.
            # (A rider standing at the front of the cab is not passing through.)
            passing = set(self.people_in_the_doorway(0.3)) | (
                set(self.people_in_the_doorway(0.5)) & set(self.people_moving_by_the_cab()))
            doorway_taken = not self.geometry.inside(x, y) and \
                self.distance_to(self.geometry.door_centre) <= 1.2 and bool(passing)
            if doorway_taken or self.blocked_ahead(0.12, self.distance_to(self.route[0])):
                stop(self.runtime)
                if self.following((x, y)):
                    return
                self.block.blocked(self.now)
                if not self.block.must_act(self.now):
                    return
                if self._yields < self.max_yields and not self.deep_inside((x, y)) and \
                        self.people_coming_out((x, y)):
                    self.start_yield()
                    return
                if self.deep_inside((x, y)):
                    # Riders standing in the way: the robot is in, out of the doorway, and
                    # rides here rather than asking them to shuffle round it.
                    self.settle()
                    return
                blockers = self.nearest(self.people(), (x, y))
                self.block.ask_room(self, "Excuse me, could you make room for me, please?",
                                    blockers[:2])
                return
            self.block.clear()
            self._following_since = None
            if self.drive_towards(self.route[0], self.speed, tolerance=0.12,
                                  through=len(self.route) > 1):
                self.route.pop(0)
                if len(self.route) == 1:
                    # In the doorway: the riders are in view now; a spot clear of them.
                    self.spot = self.free_spot(self.spot)
                    self.route = [self.spot]
                if not self.route:
                    self.phase = "turn"
        if self.phase == "yield":
            self.step_yield()
            return
        if self.phase == "turn":
            if turn_towards(self.runtime, self.geometry.door_centre, tolerance=0.15):
                # Who was in the cab on the way in: whom to ask for the button without
                # turning away from the door. Doors seen closing while the robot was in
                # already began the ride: the next opening is a new stop.
                closed = self.elevator_note("doors_closed_seen_at")
                entered = closed - 0.01 if closed >= self._began_at and self._settled_inside \
                    else self.now
                boarded = floor_number(self.arguments[4])
                self.graph.update_node(self.elevator_symbol(), robot_entered_at=entered,
                                       riders_seen=[list(p) for p in self._riders.values()],
                                       boarded_floor=boarded, last_stop_floor=None,
                                       boarding_opening=self._boarding_opening,
                                       floor_known=[self._boarding_opening, boarded])
                self.succeed()

    def deep_inside(self, robot: Point) -> bool:
        """The robot's body is in the cab and clear of the doorway."""
        assert self.geometry is not None
        radius = float(getattr(self.runtime.robot, "radius", 0.27))
        return self.geometry.inside(*robot) and \
            self.geometry.distance_to_door_line(*robot) >= radius + 0.3

    def settle(self) -> None:
        """Ride from here: stop and turn to face the door."""
        stop(self.runtime)
        self._settled_inside = True
        self.route = []
        self.phase = "turn"

    def following(self, robot: Point, patience: float = 8.0) -> bool:
        """Someone walks into the cab just ahead of the robot: it waits behind them (for at
        most ``patience`` seconds) and follows them in, instead of backing off as for people
        coming out or asking them for room. True while it waits."""
        ahead = self.people_going_in(robot)
        if not ahead:
            self._following_since = None
            return False
        if self._following_since is None:
            self._following_since = self.now
        if self.now - self._following_since > patience:
            return False
        self.block.clear()
        return True

    def doorway_seen_empty(self) -> bool:
        """The laser sees through the middle of the doorway, past where anyone standing in
        it would be: a track placed in the doorway is someone further in (the camera's
        depth is rough at the doorway's edge), not a person pinned there."""
        assert self.geometry is not None
        x, y, _ = self.pose()
        if self.geometry.inside(x, y):
            return False
        angles, ranges = self.beams_towards(self.geometry.door_point(0.3), 0.2)
        if len(ranges) < 2:
            return False
        far = self.geometry.distance_to_door_line(x, y) + 0.4
        finite = np.where(np.isfinite(ranges), ranges, 30.0)
        return bool(np.all(finite * np.abs(np.cos(angles - math.atan2(
            self.geometry.door_point(1.0)[1] - self.geometry.door_centre[1],
            self.geometry.door_point(1.0)[0] - self.geometry.door_centre[0]))) > far))

    def watch_walkers(self) -> None:
        """Note who walks into the cab and who walks out of it, by or in its doorway."""
        # (Above the tracker's noise on someone standing: up to 0.1 m/s.)
        for node in set(self.people_in_the_doorway(0.8)) | set(self.people_moving_by_the_cab()):
            speed = self.inward_speed(node)
            if speed > 0.15:
                self._going_in[node] = self.now
            elif speed < -0.15:
                self._going_out[node] = self.now

    def walked_in(self, node: str) -> bool:
        """The person was last seen walking into the cab (a rider now, not on the way out)."""
        return self._going_in.get(node, -math.inf) > self._going_out.get(node, -math.inf)

    def people_going_in(self, robot: Point) -> list[str]:
        """Tracked people close ahead who walk into the cab, or who stand in its doorway
        having walked in a moment ago (waiting for those in front of them)."""
        doorway = set(self.people_in_the_doorway(0.5))
        return [node for node, px, py in self.people()
                if math.hypot(px - robot[0], py - robot[1]) <= 1.5 and
                (node in doorway or node in self.people_moving_by_the_cab()) and
                self.now - self._going_in.get(node, -math.inf) <= 3.0]

    def people_coming_out(self, robot: Point) -> list[str]:
        """Tracked people on their way out close ahead of the robot: walking out of the cab,
        or standing in the doorway (pinned there by the robot coming in). Riders standing
        in the cab are not coming out (they are asked to make room), nor people walking in
        ahead of the robot (it follows them)."""
        assert self.geometry is not None
        going_in = set(self.people_going_in(robot))
        moving = set(self.people_moving_by_the_cab())
        out = {node for node in moving if self.inward_speed(node) < -0.05}
        if not self.doorway_seen_empty():
            out |= {node for node in self.people_in_the_doorway(0.3)
                    if not self.walked_in(node)}
        return [node for node, px, py in self.people()
                if node in out and node not in going_in and
                math.hypot(px - robot[0], py - robot[1]) <= 1.5]

    def start_yield(self) -> None:
        """Let the people out first: back off to a point in front of the door, out of their
        way, and come back once the doorway has been clear for a moment."""
        assert self.geometry is not None
        self.speak("Sorry, after you.", None)
        self.phase = "yield"
        self._yields += 1
        self._yield_point = self.geometry.door_point(-self.yield_distance)
        self._yield_reached = False
        self.block.clear_since = None
        self._yield_started = self.now

    def step_yield(self) -> None:
        assert self.geometry is not None and self.spot is not None
        if not self._yield_reached:
            facing = abs(heading_error(self.pose(), self._yield_point)) < 0.5
            if facing and self.blocked_ahead(0.12, self.distance_to(self._yield_point)) and \
                    self.now - self._yield_started < 8.0:
                stop(self.runtime)  # someone behind the robot: wait for them, don't push
                return
            if self.drive_towards(self._yield_point, self.speed, tolerance=0.15) or \
                    self.now - self._yield_started >= 8.0:
                self._yield_reached = True
            return
        if not turn_towards(self.runtime, self.geometry.door_centre, tolerance=0.2):
            return
        if self.block.clear_for(self.now, self.way_out_busy()):
            # Back in: a fresh spot (the riders moved) and a fresh time budget.
            self.spot = self.free_spot(self.spot)
            self.route = self.entry_route()
            self.phase = "approach"
            self.block.clear()
            self.started_at = self.now

    def way_out_busy(self) -> bool:
        """While backed off: someone still comes out (walks out of the cab, or stands in
        the doorway without having walked in). People walking into the cab, and riders
        walking to their places inside, do not keep the robot out: the doors do not wait
        for it, so it follows them in."""
        assert self.geometry is not None
        self.watch_walkers()
        for node, px, py in self.people():
            if self.walked_in(node):
                continue
            vx, vy = (self.graph.node(node).get("velocity") or (0.0, 0.0))[:2]
            near_door = self.geometry.distance_to_door_line(px, py) <= 0.6 and \
                abs(px - self.geometry.door_centre[0]) <= 0.5 * self.geometry.door_width + 0.2
            if self.geometry.inside(px, py, margin=-0.3) or not near_door and \
                    not self.geometry.inside(px, py, margin=0.2):
                continue  # deep in the cab, or away from it
            if self.inward_speed(node) < -0.05 or near_door:
                return True
        return False

    def waiting_for(self) -> str:
        if self.phase == "yield":
            return "people kept coming out of the cab"
        return "the way into the cab stayed blocked" if self.phase == "approach" else \
            "could not turn round in the cab"

