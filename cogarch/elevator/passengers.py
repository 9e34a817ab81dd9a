"""Simulated elevator passengers: people who wait, let riders out, board, press and get out.

The simulator moves people and the cab; this adds what people do with an elevator in the
SciRoc arena. A passenger waits in the hall for the cab to open on their floor, lets the
riders who get out there (and a robot that asked to be let out) go first, walks in to a free spot, presses their floor and rides;
at their floor they walk out to a free spot in the hall. Nobody here calls the cab from the
hall: in the mission the robot asks someone to (``call_elevator``), and the waiting people
then board with it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from cogarch.components import Component
from cogarch.sim.elevator import Elevator
from cogarch.sim.people import SimPerson

#: Seconds someone who stepped aside for the robot on their way in lets it go first.
LET_IN_PATIENCE = 8.0

#: What a passenger is doing.
PASSENGER_STATES = ("waiting", "boarding", "riding", "leaving", "arrived")

Point = tuple[float, float]


@dataclass
class Passenger:
    """One person's trip.

    Attributes:
        id: the simulated person.
        destination: the floor they want.
        state: one of PASSENGER_STATES.
        spot: the cab spot taken while boarding and riding.
        pressed: whether they pressed their destination button.
        exit_delay: seconds they take, once the doors open at their floor, before they
            step out (someone finishing a conversation, looking up from their phone).
        stood_aside_at: when they last stepped aside on their way in for the robot, who
            then goes first.
    """

    id: str
    destination: int
    state: str = "waiting"
    spot: Point | None = None
    pressed: bool = False
    exit_delay: float = 0.0
    ready_at: float | None = None
    stood_aside_at: float | None = None


@dataclass(frozen=True)
class CabGeometry:
    """Where people stand in and in front of the cab.

    Attributes:
        spots: standing spots inside the cab, in the order people take them.
        hall_spots: spots in the hall where people go after getting out.
        door_outside: a point in front of the doorway, on the hall side.
        door_inside: a point just inside the doorway.
    """

    spots: tuple[Point, ...]
    hall_spots: tuple[Point, ...]
    door_outside: Point
    door_inside: Point

    @classmethod
    def for_cab(cls, cab: tuple[float, float, float, float],
                door: tuple[float, float, float, float],
                hall_spots: tuple[Point, ...] = ()) -> CabGeometry:
        """Spots in a cab whose door is on its upper (max y) side.

        People stand along the right-hand wall, back first; the left-hand side is left for
        the robot, which gets in last, rides in the back-left corner where nobody has to pass
        it on the way out, and crosses the left half of the cab on its way in and out. They walk in and out through the right half of the
        doorway. Without ``hall_spots``, people getting out stand 1.5 m to either side of the
        door or 2 m out into the hall.
        """
        xmin, ymin, xmax, ymax = cab
        margin = 0.3
        middle = 0.5 * (ymin + ymax) - 0.1
        # The front spot stays clear of the robot's way through the middle of the doorway.
        spots = ((xmax - margin, ymin + margin), (xmax - margin, middle),
                 (xmax - 0.28, ymax - 0.65))
        cx = 0.5 * (door[0] + door[2]) + 0.1
        dy = door[1]
        if not hall_spots:
            hall_spots = ((cx - 1.6, dy + 0.6), (cx + 1.4, dy + 0.6), (cx - 1.8, dy + 2.0),
                          (cx + 1.6, dy + 2.0))
        return cls(spots, hall_spots, (cx, dy + 0.7), (cx, dy - 0.5))

    def anywhere(self, cab: tuple[float, float, float, float], order: list[int]) -> CabGeometry:
        """The same doorway and hall, with riders standing where they like: the spots of a
        3 x 3 grid over the cab, taken in ``order`` (a permutation of 0..8, drawn per seed),
        the robot's corner and the way through the doorway included."""
        xmin, ymin, xmax, ymax = cab
        margin = 0.3
        grid = [(xmin + margin + i * 0.5 * (xmax - xmin - 2 * margin),
                 ymin + margin + j * 0.5 * (ymax - ymin - 2 * margin - 0.3))
                for j in range(3) for i in range(3)]
        if sorted(order) != list(range(len(grid))):
            raise ValueError(f"order must be a permutation of 0..{len(grid) - 1}, got {order}")
        return CabGeometry(tuple(grid[k] for k in order), self.hall_spots, self.door_outside,
                           self.door_inside)


class ElevatorPassengers(Component):
    """Runs every passenger's trip, ticking with the simulator.

    Args:
        world: the simulated world (``cogarch.sim.world.World``).
        passengers: the trips, one per person who uses the elevator.
        geometry: cab and hall spots; by default the corners of the world's cab.
        walking_speed: m/s while getting in or out.
    """

    name = "elevator_passengers"
    rate_hz = 10.0

    def __init__(self, world, passengers: list[Passenger],  # type: ignore[no-untyped-def]
                 geometry: CabGeometry | None = None, *, walking_speed: float = 0.8,
                 name: str | None = None, rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        if world.elevator is None:
            raise ValueError("elevator passengers need a world with an elevator")
        self.world = world
        elevator: Elevator = world.elevator
        self.geometry = geometry or CabGeometry.for_cab(elevator.cab, elevator.door.segment)
        self.walking_speed = walking_speed
        self.passengers = {p.id: p for p in passengers}
        for p in passengers:
            if p.id not in world.people_by_id:
                raise ValueError(f"passenger '{p.id}' is not a person of the world")
            if p.destination not in elevator.floors:
                raise ValueError(f"passenger '{p.id}': the elevator serves {elevator.floors}, "
                                 f"not floor {p.destination}")
            person = world.people_by_id[p.id]
            if elevator.inside(person.x, person.y):
                p.state = "riding"
                p.spot = (person.x, person.y)
        self.log: list[tuple[float, str, str]] = []  # (time, passenger, what)

    # ---------------------------------------------------------------------------- queries
    def _person(self, passenger: Passenger) -> SimPerson:
        return self.world.people_by_id[passenger.id]

    def _open_floor(self) -> int | None:
        cab = self.world.elevator
        return None if cab.moving or not cab.door.is_open else cab.floor

    def _getting_out_at(self, floor: int) -> list[Passenger]:
        """Riders who get out here and have not yet reached their spot in the hall."""
        cab = self.world.elevator
        out = []
        for p in self.passengers.values():
            person = self._person(p)
            if person.floor != floor or p.destination != floor:
                continue
            if p.state == "leaving" or (p.state == "riding" and cab.inside(person.x, person.y)):
                out.append(p)
        return out

    def _robot_getting_out(self, floor: int) -> bool:
        """The robot is in the cab here and asked to be let out: people let it out first."""
        world = self.world
        robot = world.robot
        if robot.floor != floor or not world.elevator.inside(robot.x, robot.y):
            return False
        recent = [u for u in world.conversation.transcript[-12:]
                  if u.speaker == "robot" and world.time - u.stamp < 30.0]
        return any(re.search(r"\blet me (out|exit)\b", u.text.lower()) for u in recent)

    def _letting_robot_in(self, passenger: Passenger) -> bool:
        """They stepped aside for the robot on their way in: it goes first, until it is in
        the cab, says "after you" (it yields), or LET_IN_PATIENCE seconds have passed."""
        world = self.world
        since = passenger.stood_aside_at
        if since is None or world.time - since >= LET_IN_PATIENCE:
            return False
        if world.elevator.inside(world.robot.x, world.robot.y):
            return False
        return not any(u.speaker == "robot" and u.stamp >= since and "after you" in u.text.lower()
                       for u in world.conversation.transcript[-12:])

    def _free_spot(self, candidates: tuple[Point, ...], floor: int) -> Point | None:
        """The candidate with the most room to everyone (people and robot) on ``floor``:
        0.55 m between two people's centres, and a hand's breadth (0.15 m) between a body
        and the robot's (0.55 m from its centre had people stand touching it)."""
        world = self.world
        taken = [(q.x, q.y, 0.55) for q in world.people if q.floor == floor]
        taken += [(p.spot[0], p.spot[1], 0.55) for p in self.passengers.values()
                  if p.spot is not None and p.state in ("boarding", "riding")]
        robot = world.robot
        if robot.floor == floor:
            taken.append((robot.x, robot.y, robot.radius + 0.25 + 0.15))
        best, best_room = None, 0.0
        for c in candidates:
            room = min((math.hypot(c[0] - x, c[1] - y) - need for x, y, need in taken),
                       default=math.inf)
            if room > best_room:
                best, best_room = c, room
        return best

    # ----------------------------------------------------------------------------- acting
    def _walk(self, person: SimPerson, route: list[Point]) -> None:
        person.behaviour = "walk"
        person.waypoints = list(route)
        person.waypoint_index = 0
        person.loop = False
        person.wait = 0.0
        person.wait_until = 0.0
        person.speed = self.walking_speed

    def _note(self, passenger: Passenger, what: str) -> None:
        self.log.append((self.world.time, passenger.id, what))

    def step(self) -> None:
        world = self.world
        cab = world.elevator
        open_floor = self._open_floor()
        called = bool(cab.requests) or cab.moving
        for p in self.passengers.values():
            person = self._person(p)
            inside = cab.inside(person.x, person.y)
            if p.state == "riding" and not p.pressed and called and p.destination != cab.floor:
                world.press_elevator(p.destination, p.id)
                p.pressed = True
                self._note(p, f"pressed {p.destination}")
            if p.state == "waiting":
                if (open_floor == person.floor and p.destination != open_floor
                        and not self._getting_out_at(open_floor)
                        and not self._robot_getting_out(open_floor)
                        and not self._letting_robot_in(p)):
                    spot = self._free_spot(self.geometry.spots, open_floor)
                    if spot is not None:
                        p.spot = spot
                        p.state = "boarding"
                        self._walk(person, [self.geometry.door_outside, self.geometry.door_inside,
                                            spot])
                        self._note(p, "boarding")
            elif p.state == "boarding":
                if not inside and person.behaviour == "static" and open_floor == person.floor:
                    # Asked to make room on their way in, they stepped aside: they board
                    # again after the robot (getting in, or out).
                    p.state, p.spot, p.stood_aside_at = "waiting", None, world.time
                    self._note(p, "stepped aside")
                elif inside and person.behaviour == "static":
                    p.state = "riding"
                    self._note(p, "riding")
                    if not p.pressed:
                        world.press_elevator(p.destination, p.id)
                        p.pressed = True
                        self._note(p, f"pressed {p.destination}")
                elif not inside and open_floor != person.floor and person.waypoint_index <= 1:
                    # The doors closed before they got in: back to waiting where they are.
                    p.state, p.spot = "waiting", None
                    person.behaviour, person.anchor = "static", (person.x, person.y)
                    self._note(p, "missed the cab")
            elif p.state == "riding":
                if not inside and open_floor == person.floor and person.floor != p.destination:
                    # Asked to make room in a full cab, they stepped out of it: they get in
                    # again once whoever is getting out is out (their button stays pressed).
                    p.state, p.spot = "waiting", None
                    self._note(p, "stepped out to make room")
                elif open_floor != p.destination or person.floor != p.destination:
                    p.ready_at = None
                else:
                    if p.ready_at is None:
                        p.ready_at = world.time + p.exit_delay
                    if world.time < p.ready_at:
                        continue  # about to step out, late
                    spot = self._free_spot(self.geometry.hall_spots, person.floor) \
                        or self.geometry.door_outside
                    p.state, p.spot = "leaving", None
                    self._walk(person, [self.geometry.door_inside, self.geometry.door_outside,
                                        spot])
                    self._note(p, "getting out")
            elif p.state == "leaving":
                if not inside and person.behaviour == "static":
                    p.state = "arrived"
                    self._note(p, "arrived")
                elif inside and open_floor != person.floor:
                    # The doors closed before they were out: they ride on, press their floor
                    # again (its stop is over) and get out when the cab is back there (they
                    # had stayed "leaving" for good).
                    p.state, p.spot, p.ready_at = "riding", (person.x, person.y), None
                    p.pressed = False
                    person.behaviour, person.anchor = "static", (person.x, person.y)
                    self._note(p, "carried on")
                elif inside and person.behaviour == "static" and \
                        not self._robot_getting_out(person.floor):
                    # They stepped aside on their way out (asked to make room) and the robot
                    # is not getting out here: on they go.
                    spot = self._free_spot(self.geometry.hall_spots, person.floor) \
                        or self.geometry.door_outside
                    self._walk(person, [self.geometry.door_inside, self.geometry.door_outside,
                                        spot])
                    self._note(p, "getting out again")
