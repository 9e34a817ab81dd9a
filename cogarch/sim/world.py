"""The simulated world: robot, people, doors and elevator on a floor plan, stepped deterministically."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cogarch.errors import ConfigError
from cogarch.robot import LaserScan, Utterance
from cogarch.sim.conversation import Conversation
from cogarch.sim.doors import Door
from cogarch.sim.elevator import Elevator, ElevatorEvent
from cogarch.sim.floor_plan import FloorPlan
from cogarch.sim.laser import Laser
from cogarch.sim.people import SimPerson, SocialForceModel
from cogarch.sim.reactions import Reacting, ReactionEvent, reaction_for
from cogarch.sim.people_sensor import PeopleSensor
from cogarch.sim.robot import SimRobot
from cogarch.sim.scenario import Scenario
from cogarch.observations import PersonObservation

if TYPE_CHECKING:
    from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

#: A body closer than this (m, surface to surface) to the robot counts as touching it.
CONTACT_GAP = 0.01
#: A contact ends once the gap is wider than this (m).
CONTACT_RELEASE = 0.08


@dataclass(frozen=True)
class PersonState:
    """One person's ground truth at one instant."""

    id: str
    x: float
    y: float
    yaw: float
    vx: float
    vy: float
    mood: str
    floor: int


@dataclass(frozen=True)
class WorldSnapshot:
    """The ground truth of one step, for metrics: robot (x, y, yaw, v, w, floor) and people."""

    t: float
    robot: tuple[float, float, float, float, float, int]
    people: tuple[PersonState, ...]


class World:
    """Everything simulated, advanced by ``step(dt)``.

    Use ``World.from_scenario(load_scenario(path), seed)``. Same scenario and seed give a
    bit-identical run: every random draw comes from generators spawned from the seed, one
    per noise source, so adding a sensor reading elsewhere does not shift the others.

    Attributes:
        scenario: what the world was built from.
        time: simulated seconds since the start.
        robot: the robot's true state (``x, y, yaw, v, w, floor``).
        people: every simulated person; ``people_by_id`` indexes them.
        doors: door id -> Door (the elevator's cab door is ``elevator.door``, not listed here).
        elevator: the elevator, or None.
        waypoints: name -> (x, y, yaw).
        floor_plan: the static walls (doors open), the same on every floor.
        collisions: contact events of the robot with walls or people so far.
        history: one WorldSnapshot per step (when ``record_history``).
        elevator_events: what the elevator did ("departed"/"arrived").
    """

    def __init__(self, scenario: Scenario, seed: int | None = None, *,
                 record_history: bool = True) -> None:
        self.scenario = scenario
        self.seed = scenario.seed if seed is None else int(seed)
        sequence = np.random.SeedSequence(self.seed)
        odometry, laser, sensor, dialogue = sequence.spawn(4)
        self.rng = np.random.default_rng(sequence)
        self.rng_dialogue = np.random.default_rng(dialogue)
        self.time = 0.0
        self.steps = 0
        self.floor_plan, self._source_map = _build_floor_plan(scenario)
        self.robot = SimRobot(scenario.robot, scenario.robot_start, scenario.robot_floor,
                              np.random.default_rng(odometry))
        self.people: list[SimPerson] = [_make_person(spec, scenario.reactions)
                                        for spec in scenario.people]
        self.people_by_id = {p.id: p for p in self.people}
        self.doors: dict[str, Door] = {
            d.id: Door(d.id, d.segment, d.thickness, d.floor, d.state, d.cycle_time,
                       d.robot_can_open, d.auto_close_after) for d in scenario.doors}
        self.elevator: Elevator | None = None
        if scenario.elevator is not None:
            e = scenario.elevator
            door = Door("elevator_door", e.door, e.door_thickness, e.floor, "closed",
                        e.door_cycle_time, robot_can_open=False)
            self.elevator = Elevator(e.cab, door, list(e.floors), e.floor,
                                     e.travel_time_per_floor, e.door_hold_time)
        self.waypoints = dict(scenario.waypoints)
        self.laser = Laser(scenario.laser, np.random.default_rng(laser))
        self.people_sensor = PeopleSensor(scenario.people_sensor, np.random.default_rng(sensor))
        self.social_force = SocialForceModel(scenario.social_force)
        self.conversation = Conversation(self)
        #: (time, person, intent) each time a person took what the robot handed over
        #: (a scenario intent with ``then: take_item``).
        self.handovers: list[tuple[float, str, str]] = []
        self.collisions = 0
        self.record_history = record_history
        self.history: list[WorldSnapshot] = []
        self.elevator_events: list[ElevatorEvent] = []
        #: Every reaction a person started towards the robot, in order.
        self.reaction_events: list[ReactionEvent] = []
        self._door_masks: dict[str, np.ndarray] = {}
        self._plans: dict[tuple[int, frozenset[str]], FloorPlan] = {}
        self._contacts: set[str] = set()
        self._blocked_by: set[str] = set()
        self._departed_from: int | None = None
        self._scan: LaserScan | None = None
        self._scan_step = -1
        self._occupancy_map: OccupancyMap | None = None
        self._check_start()
        if record_history:
            self._record()

    @classmethod
    def from_scenario(cls, scenario: Scenario, seed: int | None = None, *,
                      record_history: bool = True) -> World:
        """A fresh world for ``scenario`` (``seed`` defaults to the scenario's)."""
        return cls(scenario, seed, record_history=record_history)

    # ------------------------------------------------------------------------- floor plans
    def plan(self, floor: int | None = None) -> FloorPlan:
        """The walls of ``floor`` (the robot's by default) with its closed doors, cached."""
        if not self.doors and self.elevator is None:
            return self.floor_plan  # nothing ever closes (asked several times a step)
        floor = self.robot.floor if floor is None else floor
        solid = frozenset(d.id for d in self.doors.values() if d.floor == floor and d.is_solid)
        if self.elevator is not None and self.elevator.door_solid_on(floor):
            solid = solid | {self.elevator.door.id}
        key = (floor, solid)
        plan = self._plans.get(key)
        if plan is None:
            if not solid:
                plan = self.floor_plan
            else:
                mask = np.zeros(self.floor_plan.shape, dtype=bool)
                for door_id in solid:
                    mask |= self._door_mask(door_id)
                plan = self.floor_plan.with_solid(mask)
            if len(self._plans) > 32:
                self._plans.clear()
            self._plans[key] = plan
        return plan

    def _door_mask(self, door_id: str) -> np.ndarray:
        mask = self._door_masks.get(door_id)
        if mask is None:
            door = self.elevator.door if self.elevator is not None and door_id == self.elevator.door.id \
                else self.doors[door_id]
            mask = self.floor_plan.segment_mask((*door.segment, door.thickness))
            self._door_masks[door_id] = mask
        return mask

    @property
    def occupancy_map(self) -> OccupancyMap:
        """The static map for navigation (the navigation skill's OccupancyMap class).

        For a ROS map file this is the file itself (unknown cells kept); for scenario geometry
        it is the rasterised walls. Doors are left open, as in a map built with doors open;
        the laser sees them when they are closed.
        """
        if self._occupancy_map is None:
            from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

            if self._source_map is not None:
                self._occupancy_map = self._source_map
            else:
                plan = self.floor_plan
                data = np.where(plan.occupied, 100, 0).astype(np.int8)
                self._occupancy_map = OccupancyMap(
                    data=data, resolution=plan.resolution, origin=(*plan.origin, 0.0),
                    source=str(self.scenario.source or self.scenario.name))
        return self._occupancy_map

    # ------------------------------------------------------------------------------ physics
    def step(self, dt: float) -> None:
        """Advance everything by ``dt`` seconds."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self._advance(dt, self.time + dt)

    def advance_to(self, t: float) -> None:
        """Step to time ``t`` exactly (the runtime's clock), so no rounding piles up."""
        if t > self.time:
            self._advance(t - self.time, t)

    def _advance(self, dt: float, end: float) -> None:
        self.time = end
        self.steps += 1
        self._step_doors(dt)
        self._step_robot(dt)
        floors = sorted({p.floor for p in self.people})
        robot = self.robot
        self._update_reactions()
        for floor in floors:
            group = [p for p in self.people if p.floor == floor]
            robot_state = None
            if robot.floor == floor:
                vx, vy = robot.velocity
                robot_state = (robot.x, robot.y, vx, vy, robot.radius)
            self.social_force.step(group, self.plan(floor), dt, self.time, robot_state)
        for person in self.people:
            if person.reacting.face_robot and person.floor == robot.floor:
                person.yaw = math.atan2(robot.y - person.y, robot.x - person.x)
        self._count_contacts()
        self.conversation.step()
        if self.record_history:
            self._record()

    def _update_reactions(self) -> None:
        """Start, steer or end each person's reaction to the robot (cogarch/sim/reactions.py)."""
        robot = self.robot
        for person in self.people:
            reacting = person.reacting
            if reacting.reaction in ("regular", "impassive"):
                continue
            was_active = reacting.active
            pose = (robot.x, robot.y, robot.yaw) if person.floor == robot.floor else None
            started = reacting.update(person.x, person.y, self.time, pose)
            if started is not None:
                self.reaction_events.append(ReactionEvent(
                    self.time, person.id, started,
                    math.hypot(person.x - robot.x, person.y - robot.y)))
            if was_active and not reacting.active and reacting.reaction == "scared" \
                    and person.behaviour == "static":
                # Someone who stepped back stays there instead of walking back at the robot.
                person.anchor = (person.x, person.y)

    def _step_doors(self, dt: float) -> None:
        # Whether a doorway is clear only matters to a door that is open (it may not close).
        for door in self.doors.values():
            door.step(dt, not door.is_open or self._doorway_clear(door))
        elevator = self.elevator
        if elevator is None:
            return
        clear = not elevator.door.is_open or self._doorway_clear(elevator.door, elevator.floor)
        events = elevator.step(dt, self.time, clear)
        for event in events:
            self.elevator_events.append(event)
            if event.kind == "departed":
                self._departed_from = event.floor
            elif event.kind == "arrived" and self._departed_from is not None:
                self._carry(self._departed_from, event.floor)
                self._departed_from = None

    def _carry(self, from_floor: int, to_floor: int) -> None:
        """Everything inside the cab arrives with it."""
        assert self.elevator is not None
        cab = self.elevator
        if self.robot.floor == from_floor and cab.inside(self.robot.x, self.robot.y):
            self.robot.floor = to_floor
            self._scan_step = -1
        for person in self.people:
            if person.floor == from_floor and cab.inside(person.x, person.y):
                person.floor = to_floor

    def _doorway_clear(self, door: Door, floor: int | None = None) -> bool:
        floor = door.floor if floor is None else floor
        x1, y1, x2, y2 = door.segment
        bodies = [(p.x, p.y, p.radius) for p in self.people if p.floor == floor]
        if self.robot.floor == floor:
            bodies.append((self.robot.x, self.robot.y, self.robot.radius))
        for x, y, r in bodies:
            if _point_segment_distance(x, y, x1, y1, x2, y2) < r + door.thickness:
                return False
        return True

    def _step_robot(self, dt: float) -> None:
        """Drive the base unless the move would push it further into a wall or a person."""
        robot = self.robot
        plan = self.plan(robot.floor)
        x, y, yaw, v, w = robot.propose(dt)
        blocked = self._blocked_by
        blocked.clear()
        clearance_new = plan.clearance_at(x, y)
        if clearance_new < robot.radius and \
                clearance_new < plan.clearance_at(robot.x, robot.y) - 1e-12:
            blocked.add("#wall")
        for person in self.people:
            if person.floor != robot.floor:
                continue
            reach = person.radius + robot.radius
            new_d = math.hypot(person.x - x, person.y - y)
            if new_d < reach and new_d < math.hypot(person.x - robot.x, person.y - robot.y):
                blocked.add(person.id)
        if blocked:
            robot.block()
        else:
            robot.apply(x, y, yaw, v, w, dt)

    def _count_contacts(self) -> None:
        """Count each new contact of the robot with a wall or a person once, however long it lasts.

        A contact starts when the robot pushes against something or the gap closes, and ends
        only once the gap opens past CONTACT_RELEASE, so grazing does not count many times.
        """
        robot = self.robot
        touching: set[str] = set(self._blocked_by)
        for p in self.people:
            if p.floor != robot.floor:
                continue
            gap = math.hypot(p.x - robot.x, p.y - robot.y) - p.radius - robot.radius
            if gap < CONTACT_GAP or (p.id in self._contacts and gap < CONTACT_RELEASE):
                touching.add(p.id)
        wall_gap = self.plan(robot.floor).clearance_at(robot.x, robot.y) - robot.radius
        if wall_gap < 0.0 or ("#wall" in self._contacts and wall_gap < CONTACT_RELEASE):
            touching.add("#wall")
        self.collisions += len(touching - self._contacts)
        self._contacts = touching

    def _record(self) -> None:
        r = self.robot
        self.history.append(WorldSnapshot(
            self.time, (r.x, r.y, r.yaw, r.v, r.w, r.floor),
            tuple(PersonState(p.id, p.x, p.y, p.yaw, p.vx, p.vy, p.mood, p.floor)
                  for p in self.people)))

    def _check_start(self) -> None:
        plan = self.plan(self.robot.floor)
        source = str(self.scenario.source) if self.scenario.source else None
        where = self.scenario.locations
        if plan.clearance_at(self.robot.x, self.robot.y) < 0.5 * self.robot.radius:
            key, line = where.get("robot", ("robot.start", None))
            raise ConfigError(f"the robot starts inside a wall at ({self.robot.x:.2f}, "
                              f"{self.robot.y:.2f})", file=source, line=line, key=key)
        rows, cols = plan.occupied.shape
        (x0, y0), res = plan.origin, plan.resolution
        x1, y1 = x0 + cols * res, y0 + rows * res
        for i, goal in enumerate(self.scenario.goals):
            key, line = where.get(f"goals[{i}]", (f"goals[{i}]", None))
            x, y = goal.pose[0], goal.pose[1]
            if not (x0 <= x < x1 and y0 <= y < y1):
                raise ConfigError(f"goal '{goal.name}' at ({x:.2f}, {y:.2f}) is outside the map "
                                  f"(x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g})", file=source,
                                  line=line, key=key)
            if plan.clearance_at(x, y) < 0.5 * self.robot.radius:
                raise ConfigError(f"goal '{goal.name}' at ({x:.2f}, {y:.2f}) is inside a wall "
                                  "(the robot cannot stand there)", file=source, line=line,
                                  key=key)
        for i, person in enumerate(self.people):
            if self.plan(person.floor).clearance_at(person.x, person.y) < 0.5 * person.radius:
                key, line = where.get(person.id, (f"people[{i}].position", None))
                raise ConfigError(f"person '{person.id}' starts inside a wall at "
                                  f"({person.x:.2f}, {person.y:.2f})", file=source, line=line,
                                  key=key)

    # ------------------------------------------------------------------------------ sensing
    def laser_scan(self) -> LaserScan:
        """The robot's laser scan now (computed once per step)."""
        if self._scan is None or self._scan_step != self.steps:
            robot = self.robot
            bodies = [p for p in self.people if p.floor == robot.floor]
            arrays = (np.array([p.x for p in bodies]), np.array([p.y for p in bodies]),
                      np.array([p.radius for p in bodies]))
            self._scan = self.laser.scan(self.plan(robot.floor), robot.pose, self.time, arrays)
            self._scan_step = self.steps
        return self._scan

    @property
    def last_scan(self) -> LaserScan | None:
        """The scan last taken (None before the first), without taking one: a recorder reads
        it without drawing from the noise stream."""
        return self._scan

    def observe_people(self) -> list[PersonObservation]:
        """What the simulated people sensor sees now, in base_link."""
        robot = self.robot
        visible = [p for p in self.people if p.floor == robot.floor]
        return self.people_sensor.observe(self.plan(robot.floor), robot.pose, visible, self.time)

    # ---------------------------------------------------------------------------- speaking
    def say(self, text: str, to: str | None = None) -> None:
        """The robot speaks; people within hearing answer later through ``heard``."""
        self.conversation.robot_says(text, to)

    def heard(self) -> list[Utterance]:
        return self.conversation.heard()

    @property
    def transcript(self) -> list[Utterance]:
        """Everything said so far by the robot and the people."""
        return list(self.conversation.transcript)

    # ------------------------------------------------------------------- doors, elevator
    def open_door(self, door_id: str, by: str = "robot") -> None:
        """Open a door. The robot may only open doors with ``robot_can_open``.

        Raises:
            KeyError: no such door.
            PermissionError: the robot tried a door it cannot open.
        """
        door = self._door(door_id)
        if by == "robot" and not door.robot_can_open:
            raise PermissionError(f"the robot cannot open door '{door_id}'")
        door.open()

    def close_door(self, door_id: str, by: str = "robot") -> None:
        door = self._door(door_id)
        if by == "robot" and not door.robot_can_open:
            raise PermissionError(f"the robot cannot close door '{door_id}'")
        door.close()

    def _door(self, door_id: str) -> Door:
        door = self.doors.get(door_id)
        if door is None and self.elevator is not None and door_id == self.elevator.door.id:
            door = self.elevator.door
        if door is None:
            from cogarch.errors import closest

            raise KeyError(f"unknown door '{door_id}'{closest(door_id, self.doors)}; "
                           f"known: {', '.join(self.doors) or 'none'}")
        return door

    def press_elevator(self, floor: int, person_id: str) -> None:
        """A person presses the elevator button for ``floor`` (only people may).

        Raises:
            RuntimeError: there is no elevator.
            ElevatorPermissionError: ``person_id`` is the robot or not a person here.
        """
        from cogarch.sim.elevator import ElevatorPermissionError

        if self.elevator is None:
            raise RuntimeError("this world has no elevator")
        if person_id not in self.people_by_id:
            raise ElevatorPermissionError(f"'{person_id}' is not a person in this world; only "
                                          "people press the elevator buttons")
        self.elevator.press(floor, person_id, self.time)

    # ---------------------------------------------------------------------- people helpers
    def person(self, person_id: str) -> SimPerson:
        return self.people_by_id[person_id]

    def face_robot(self, person: SimPerson) -> None:
        """A standing person turns to the robot (someone talking looks at who they talk to)."""
        if person.speed_now < 0.1:
            person.yaw = math.atan2(self.robot.y - person.y, self.robot.x - person.x)

    def step_aside_spot(self, person: SimPerson, distance: float = 0.8) -> tuple[float, float] | None:
        """A free spot ``distance`` from the person, away from the robot or to either side;
        for someone in a cab with no such spot in it, a step out of the open doors."""
        robot = self.robot
        plan = self.plan(person.floor)
        away = math.atan2(person.y - robot.y, person.x - robot.x)
        inside_cab = self.elevator is not None and self.elevator.inside(person.x, person.y)
        for offset in (math.pi / 2, -math.pi / 2, 0.0, math.pi / 4, -math.pi / 4):
            a = away + offset
            x = person.x + distance * math.cos(a)
            y = person.y + distance * math.sin(a)
            if plan.clearance_at(x, y) < person.radius + 0.05:
                continue
            if math.hypot(x - robot.x, y - robot.y) < robot.radius + person.radius + 0.3:
                continue
            if inside_cab and self.elevator is not None and not self.elevator.inside(x, y):
                continue
            return (x, y)
        if inside_cab:
            return self._step_out_of_cab_spot(person)
        return None

    def _door_frame(self) -> tuple[float, float, float, float, float, float, float]:
        """The cab doorway's centre (cx, cy), unit tangent (tx, ty), unit normal pointing out
        of the cab (nx, ny) and half width."""
        cab = self.elevator
        assert cab is not None
        x1, y1, x2, y2 = cab.door.segment
        cx, cy = cab.door.centre
        half = 0.5 * math.hypot(x2 - x1, y2 - y1)
        tx, ty = (x2 - x1) / (2 * half or 1.0), (y2 - y1) / (2 * half or 1.0)
        nx, ny = -ty, tx  # the door's normal, turned below to point out of the cab
        xmin, ymin, xmax, ymax = cab.cab
        if nx * (cx - 0.5 * (xmin + xmax)) + ny * (cy - 0.5 * (ymin + ymax)) < 0:
            nx, ny = -nx, -ny
        return cx, cy, tx, ty, nx, ny, half

    def _step_out_of_cab_spot(self, person: SimPerson) -> tuple[float, float] | None:
        """Where someone in a cab too full to step aside in goes to let the robot out: out
        of the open doors, a step to one side of the doorway (the side nearer them first),
        as people in a lift do; None while the doors are shut on their floor."""
        cab = self.elevator
        if cab is None or not cab.door_open_on(person.floor):
            return None
        robot, plan = self.robot, self.plan(person.floor)
        cx, cy, tx, ty, nx, ny, half = self._door_frame()
        side = 1.0 if (person.x - cx) * tx + (person.y - cy) * ty >= 0 else -1.0
        for s in (side, -side):
            for out in (0.6, 1.0):
                x = cx + out * nx + s * (half + person.radius + 0.2) * tx
                y = cy + out * ny + s * (half + person.radius + 0.2) * ty
                if plan.clearance_at(x, y) < person.radius + 0.05:
                    continue
                if math.hypot(x - robot.x, y - robot.y) < robot.radius + person.radius + 0.3:
                    continue
                return (x, y)
        return None

    def move_person_to(self, person_id: str, spot: tuple[float, float]) -> None:
        """Make a person walk to ``spot`` and stand there; from inside the cab to a spot
        outside it, through the doorway (straight at it, they would walk into the door
        frame and stay there, pinned in the doorway)."""
        person = self.people_by_id[person_id]
        cab = self.elevator
        if cab is not None and cab.inside(person.x, person.y) and not cab.inside(*spot):
            cx, cy, tx, ty, nx, ny, half = self._door_frame()
            lane = max(person.radius + 0.05 - half, min(half - person.radius - 0.05,
                       (person.x - cx) * tx + (person.y - cy) * ty))
            depth = (person.x - cx) * nx + (person.y - cy) * ny
            route = [(cx + lane * tx + d * nx, cy + lane * ty + d * ny)
                     for d in ((-0.35, 0.35) if depth < -0.35 else (0.35,))]
            person.behaviour, person.waypoints = "walk", [*route, spot]
            person.waypoint_index, person.loop = 0, False
            person.wait = person.wait_until = 0.0
            return
        person.behaviour = "static"
        person.anchor = spot

    # --------------------------------------------------------------------------- history
    def robot_trajectory(self) -> np.ndarray:
        """(N, 4) rows t, x, y, yaw of the recorded robot poses (metrics' Trajectory.from_rows)."""
        return np.array([(s.t, s.robot[0], s.robot[1], s.robot[2]) for s in self.history])

    def person_trajectory(self, person_id: str) -> tuple[np.ndarray, list[str]]:
        """(N, 3) rows t, x, y of one person, and their mood per row."""
        rows, moods = [], []
        for snapshot in self.history:
            for state in snapshot.people:
                if state.id == person_id:
                    rows.append((snapshot.t, state.x, state.y))
                    moods.append(state.mood)
                    break
        return np.array(rows).reshape(-1, 3), moods

    def people_trajectories(self) -> dict[str, tuple[np.ndarray, list[str]]]:
        """``person_trajectory`` of everyone recorded, from one pass over the history (one
        pass per person cost as much as a tenth of a run's simulation)."""
        rows: dict[str, list[tuple[float, float, float]]] = {}
        moods: dict[str, list[str]] = {}
        for snapshot in self.history:
            t = snapshot.t
            for state in snapshot.people:
                mine = rows.get(state.id)
                if mine is None:  # (ids are unique within a snapshot)
                    mine = rows[state.id] = []
                    moods[state.id] = []
                mine.append((t, state.x, state.y))
                moods[state.id].append(state.mood)
        return {pid: (np.array(r).reshape(-1, 3), moods[pid]) for pid, r in rows.items()}


def _point_segment_distance(px: float, py: float, x1: float, y1: float, x2: float, y2: float) -> float:
    dx, dy = x2 - x1, y2 - y1
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((px - x1) * dx + (py - y1) * dy) / length2))
    return math.hypot(px - (x1 + t * dx), py - (y1 + t * dy))


def _make_person(spec: object, reactions: str = "off") -> SimPerson:
    from cogarch.sim.scenario import PersonSpec

    assert isinstance(spec, PersonSpec)
    return SimPerson(id=spec.id, x=spec.pose[0], y=spec.pose[1], yaw=spec.pose[2], mood=spec.mood,
                     floor=spec.floor, behaviour=spec.behaviour, waypoints=list(spec.waypoints),
                     loop=spec.loop, wait=spec.wait, speed=spec.speed, radius=spec.radius,
                     group=spec.group, dialogue=spec.dialogue,
                     reacting=Reacting(reaction_for(reactions, spec.mood, spec.reaction),
                                       spec.reaction_params))


def _build_floor_plan(scenario: Scenario) -> tuple[FloorPlan, OccupancyMap | None]:
    spec = scenario.map
    source_map = None
    if spec.file is not None:
        from cogarch.tier4_skills.navigation.occupancy_map import load_map

        source_map = load_map(spec.file)
        source_map.require_axis_aligned("the simulator")
        # Unknown cells are solid: the robot must not drive off the mapped area.
        plan = FloorPlan((source_map.data < 0) | (source_map.data >= 50), source_map.resolution,
                         source_map.origin[:2])
        extra = np.zeros(plan.shape, dtype=bool)
        for wall in spec.walls:
            extra |= plan.segment_mask(wall)
        for box in spec.boxes:
            extra |= plan.box_mask(box)
        if extra.any():
            from cogarch.tier4_skills.navigation.occupancy_map import OCCUPIED, OccupancyMap

            plan = plan.with_solid(extra)
            # Navigation's map shows the added furniture too.
            source_map = OccupancyMap(np.where(extra, OCCUPIED, source_map.data),
                                      source_map.resolution, source_map.origin, source_map.source)
        return plan, source_map
    assert spec.bounds is not None
    return FloorPlan.from_geometry(spec.bounds, spec.resolution, spec.walls, spec.boxes), None
