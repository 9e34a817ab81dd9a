"""``exit_elevator``: ask to be let out, let others out first, back off when blocked, drive out."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cogarch.tier3_actions.elevator.base import DoorwayBlock, ElevatorAction
from cogarch.tier3_actions.elevator.geometry import Point
from cogarch.tier3_actions.facing import stop, turn_towards
from cogarch.tier3_actions.symbols import pose_in_map, wrapped


class ExitElevatorAction(ElevatorAction):
    """``exit_elevator(?r ?e ?cab ?to ?f)``: ask to be let out and drive out to the entrance.

    Riders getting out here go first (while anyone walks in the cab or its doorway, up to
    ``let_out_time`` seconds). If the doors close before the robot is through, the stop is
    over: ``cab_stopped``, ``floor_recognised`` and ``floor_requested`` are retracted, and
    the replan asks for the button again.

    Blocked on the way out for ``make_room_after`` seconds by people in the cab's doorway
    (coming in, or riders standing in front), it says so, backs off to where it rode and
    goes again once the doorway has been clear for a moment (at most ``max_backoffs``
    times, as ``enter_elevator`` does on the way in); after that it asks them to make room.

    Args:
        speed: m/s while driving out.
        let_out_time: seconds the robot lets others get out first, at most.
        make_room_after: seconds blocked before backing off (or asking for room).
        max_backoffs: times the robot backs off before only asking.
    """

    name = "exit_elevator"
    pddl_action = "exit_elevator"
    default_timeout = 40.0

    def __init__(self, name: str | None = None, *, speed: float = 0.4,
                 let_out_time: float = 10.0, make_room_after: float = 2.0,
                 max_backoffs: int = 2, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.speed = float(speed)
        self.let_out_time = float(let_out_time)
        self.make_room_after = float(make_room_after)
        self.max_backoffs = int(max_backoffs)
        self.phase = "out"
        self._backoffs = 0
        self._ride_spot: Point | None = None
        self.target: Point | None = None
        self.route: list[Point] = []
        self.block = DoorwayBlock(make_room_after, ask_every=3.0)
        self._lane = 0.0
        self._lane_at = -math.inf

    def begin(self) -> None:
        assert self.geometry is not None
        x, y, _ = pose_in_map(self.graph, self.arguments[3], "entrance waypoint")
        self.target = (x, y)
        self.route = [self.geometry.door_point(0.45), self.geometry.door_point(-0.3), (x, y)]
        self.block = DoorwayBlock(self.make_room_after, ask_every=3.0)
        self._lane, self._lane_at = 0.0, -math.inf
        self.phase = "out"
        self._backoffs = 0
        rx, ry, _ = self.pose()
        self._ride_spot = (rx, ry)
        self.dialogue.say("Please, let me exit.")
        self._calm_since: float | None = None

    def _stop_is_over(self) -> None:
        e, f = self.arguments[1], self.arguments[4]
        self.retract("cab_stopped", e)
        self.retract("floor_recognised", self.arguments[0], f)
        self.retract("floor_requested", e, f)

    def let_others_out_first(self) -> bool:
        """True while riders getting out here are still on their way (at most ``let_out_time``)."""
        if self.now - self.started_at >= self.let_out_time:
            return False
        if self.people_moving_by_the_cab():
            self._calm_since = None
            return True
        if self._calm_since is None:
            self._calm_since = self.now
        return self.now - self._calm_since < 1.0

    def tick(self) -> None:
        assert self.geometry is not None and self.target is not None
        x, y, _ = self.pose()
        out = not self.geometry.inside(x, y, margin=0.35)
        if not out and self.geometry.inside(x, y) and self.doors_closed():
            stop(self.runtime)
            self._stop_is_over()
            self.abort("the elevator doors closed before the robot got out")
            return
        if self.phase == "back_off":
            self.step_back_off()
            return
        if self.let_others_out_first():
            stop(self.runtime)  # a velocity command holds until the next one
            return
        if not out and self.blocked_ahead(0.12, self.distance_to(self.route[0])):
            stop(self.runtime)
            self.block.blocked(self.now)
            blockers = self.in_the_way((x, y))
            if self.block.must_act(self.now) and self._backoffs < self.max_backoffs \
                    and self.geometry.inside(x, y) and self.coming_in(blockers):
                self.start_back_off()
                return
            if self.block.must_act(self.now) and self.try_another_lane((x, y)):
                return
            # Riders standing in front of the robot: ask them (the one asked least recently
            # first) to make room, again and again; backing off would not move them.
            if self.block.since is not None and self.now - self.block.since >= 0.5:
                self.block.ask_room(self, "Excuse me, could you make room, please? I need to "
                                          "get out.", blockers)
            return
        self.block.clear()
        if self.drive_towards(self.route[0], self.speed, tolerance=0.15,
                              through=len(self.route) > 1):
            self.route.pop(0)
            if not self.route:
                self.succeed()

    def coming_in(self, blockers: list[str]) -> bool:
        """Someone in the way stands in the doorway or walks into the cab: on their way in
        (riders standing in the cab are not, nor riders the robot nudges towards the door,
        and backing off does not move them)."""
        coming = set(self.people_in_the_doorway(0.3))
        coming |= {node for node in self.people_moving_by_the_cab()
                   if self.inward_speed(node) > 0.1}
        return any(b in coming for b in blockers)

    def try_another_lane(self, robot: Point) -> bool:
        """Blocked by riders standing in front: head for the side of the doorway farthest
        from them, when the doorway leaves room for the robot there. True when the route
        changed."""
        assert self.geometry is not None and self.target is not None
        radius = float(getattr(self.runtime.robot, "radius", 0.27))
        slack = 0.5 * self.geometry.door_width - radius - 0.05
        if slack <= 0.02 or self.now - self._lane_at < 3.0:
            return False
        self._lane_at = self.now
        (x1, y1, x2, y2) = self.geometry.door
        length = math.hypot(x2 - x1, y2 - y1) or 1.0
        ux, uy = (x2 - x1) / length, (y2 - y1) / length
        people = [(px, py) for _, px, py in self.people() if self.geometry.inside(px, py, 0.3)]

        def lane(offset: float, depth: float) -> Point:
            px, py = self.geometry.door_point(depth)  # type: ignore[union-attr]
            return (px + offset * ux, py + offset * uy)

        def clearance(offset: float) -> float:
            a, b = lane(offset, 0.45), lane(offset, -0.3)
            return min((min(math.hypot(a[0] - px, a[1] - py), math.hypot(b[0] - px, b[1] - py))
                        for px, py in people), default=math.inf)

        best = max((-slack, 0.0, slack), key=clearance)
        if clearance(best) < radius + 0.25 or best == self._lane:
            return False
        self._lane = best
        self.route = [lane(best, 0.45), lane(best, -0.3), self.target]
        self.block.clear()
        return True

    def in_the_way(self, robot: Point) -> list[str]:
        """Tracked people between the robot and the hall, close ahead: riders standing in
        front of it, or people coming in through the doorway."""
        assert self.geometry is not None
        cx, cy = self.geometry.door_centre
        half = 0.5 * self.geometry.door_width
        out = []
        for node, px, py in self.people():
            at_door = self.geometry.inside(px, py, margin=0.1) or (
                abs(px - cx) <= half + 0.3 and self.geometry.distance_to_door_line(px, py) <= 0.8)
            if at_door and math.hypot(px - robot[0], py - robot[1]) <= 1.5:
                out.append(node)
        return self.nearest([p for p in self.people() if p[0] in out], robot)

    def start_back_off(self) -> None:
        """Blocked on the way out (someone coming in, riders in front): say so, back off to
        where the robot rode, out of the doorway's way, and go again once the doorway has
        been clear for a moment, as ``enter_elevator`` does on the way in."""
        assert self.geometry is not None
        blockers = self.in_the_way(self.pose()[:2])
        self.speak("Sorry, go ahead. Please let me out after you.",
                   blockers[0] if blockers else None)
        self.phase = "back_off"
        self._backoffs += 1
        self._back_off_reached = False
        self.block.clear_since = None
        self._back_off_started = self.now

    def step_back_off(self) -> None:
        assert self.geometry is not None and self._ride_spot is not None
        if not self._back_off_reached:
            # Reverse to the riding spot facing the door: no turning round in a full cab.
            x, y, yaw = self.pose()
            d = self.distance_to(self._ride_spot)
            if d <= 0.12 or self.now - self._back_off_started >= 6.0 or \
                    self.blocked_behind(0.1):
                stop(self.runtime)
                self._back_off_reached = True
            else:
                self.runtime.robot.send_velocity(-min(0.2, 0.6 * d + 0.05), 0.0)
            return
        if not turn_towards(self.runtime, self.geometry.door_centre, tolerance=0.2):
            return
        x, y, _ = self.pose()
        busy = bool(self.people_moving_by_the_cab()) or bool(self.in_the_way((x, y)) and
                                                             self.blocked_ahead(0.5))
        if self.block.clear_for(self.now, busy):
            self.dialogue.say("Please, let me exit.")
            self.block.asked_at = self.now
            self.route = [self.geometry.door_point(0.45), self.geometry.door_point(-0.3),
                          self.target]  # type: ignore[list-item]
            self.phase = "out"
            self.block.clear()
            self._lane = 0.0
            self.started_at = self.now  # a fresh time budget for the way out

    def blocked_behind(self, clearance: float) -> bool:
        """Something within ``clearance`` of the robot's back."""
        beams = self.body_and_beams()
        if beams is None:
            return False
        radius, angles, ranges = beams
        behind = np.abs(wrapped(angles - math.pi)) <= 0.9
        return bool(np.any(behind & np.isfinite(ranges) & (ranges < radius + clearance)))

    def on_timeout(self) -> None:
        x, y, _ = self.pose()
        if self.geometry is not None and self.geometry.inside(x, y):
            self._stop_is_over()

    def waiting_for(self) -> str:
        if self.phase == "back_off":
            return "people kept coming in or standing in the doorway while the robot waited"
        return "the doorway stayed blocked"

