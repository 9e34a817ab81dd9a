"""Simulation scenarios: the YAML format (map, robot, waypoints, people, doors, elevator, goals)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from cogarch.errors import ConfigError
from cogarch.sim.dialogue_behaviour import (DEFAULT_REPLIES, INTENTS, THEN_ACTIONS, CustomIntent,
                                            DialogueBehaviour)
from cogarch.sim.reactions import REACTION_MODES, REACTIONS, ReactionParams
from cogarch.sim.floor_plan import Box, Wall
from cogarch.sim.laser import LaserSpec
from cogarch.sim.people import BEHAVIOURS, SocialForceParams
from cogarch.sim.people_sensor import PeopleSensorSpec
from cogarch.sim.robot import RobotSpec
from cogarch.sim.yaml_document import Located, Section, load_yaml, parse_yaml
from cogarch.observations import MOODS

Pose = tuple[float, float, float]


@dataclass(frozen=True)
class MapSpec:
    """Where the walls come from: a ROS map file, scenario geometry, or both (geometry added).

    Attributes:
        file: a ROS map_server YAML (unknown cells are solid in the simulator).
        resolution: cell size (m) when rasterising geometry without a file.
        bounds: (xmin, ymin, xmax, ymax) of the grid for geometry without a file.
        walls: thick segments (x1, y1, x2, y2, thickness).
        boxes: filled rectangles (xmin, ymin, xmax, ymax).
    """

    file: Path | None = None
    resolution: float = 0.05
    bounds: Box | None = None
    walls: tuple[Wall, ...] = ()
    boxes: tuple[Box, ...] = ()


@dataclass(frozen=True)
class PersonSpec:
    """One person as written in the scenario (a fresh SimPerson is made for every world)."""

    id: str
    pose: Pose
    mood: str = "neutral"
    floor: int = 0
    behaviour: str = "static"
    waypoints: tuple[tuple[float, float], ...] = ()
    loop: bool = True
    wait: float = 0.0
    speed: float = 1.0
    radius: float = 0.25
    group: str | None = None
    dialogue: DialogueBehaviour = field(default_factory=DialogueBehaviour)
    reaction: str | None = None
    reaction_params: ReactionParams = field(default_factory=ReactionParams)


@dataclass(frozen=True)
class GroupSpec:
    """An F-formation: members on a circle around the o-space centre, facing it (a group with
    waypoints walks them together, each member at its place in the formation)."""

    id: str
    centre: tuple[float, float]
    radius: float
    members: tuple[str, ...]
    floor: int = 0


@dataclass(frozen=True)
class DoorSpec:
    id: str
    segment: tuple[float, float, float, float]
    thickness: float = 0.1
    floor: int = 0
    state: str = "closed"
    cycle_time: float = 2.0
    robot_can_open: bool = True
    auto_close_after: float | None = None


@dataclass(frozen=True)
class ElevatorSpec:
    cab: Box
    door: tuple[float, float, float, float]
    floors: tuple[int, ...]
    floor: int = 0
    travel_time_per_floor: float = 4.0
    door_cycle_time: float = 2.0
    door_hold_time: float = 8.0
    door_thickness: float = 0.1


@dataclass(frozen=True)
class Goal:
    """A place the robot is meant to reach (the experiment runner reads these)."""

    name: str
    pose: Pose


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; build worlds with ``World.from_scenario(scenario, seed)``.

    Attributes:
        name: scenario name.
        source: the YAML file it came from (None when built in code).
        map: wall geometry.
        robot_start: (x, y, yaw) of the robot; robot_floor its floor.
        robot: base geometry and limits.
        laser, people_sensor: sensor models.
        waypoints: name -> (x, y, yaw), written to the graph as waypoint nodes.
        people: every person, F-formation members included.
        groups: the F-formations.
        doors, elevator: what opens and closes.
        goals: where the robot should go, in order.
        social_force: people-motion weights.
        seed: the default seed.
        rate_hz: the simulator component's rate.
        duration: a suggested run length (s) for experiments, or None.
        locations: "robot", a person id or "goals[i]" -> (key path, line) of its pose in the
            file, for errors found when the world is built.
    """

    name: str
    map: MapSpec
    robot_start: Pose = (0.0, 0.0, 0.0)
    robot_floor: int = 0
    robot: RobotSpec = field(default_factory=RobotSpec)
    laser: LaserSpec = field(default_factory=LaserSpec)
    people_sensor: PeopleSensorSpec = field(default_factory=PeopleSensorSpec)
    waypoints: dict[str, Pose] = field(default_factory=dict)
    people: tuple[PersonSpec, ...] = ()
    groups: tuple[GroupSpec, ...] = ()
    doors: tuple[DoorSpec, ...] = ()
    elevator: ElevatorSpec | None = None
    goals: tuple[Goal, ...] = ()
    social_force: SocialForceParams = field(default_factory=SocialForceParams)
    seed: int = 0
    rate_hz: float = 20.0
    duration: float | None = None
    reactions: str = "off"
    source: Path | None = None
    locations: dict[str, tuple[str, int | None]] = field(default_factory=dict, compare=False)

    def with_people(self, people: list[PersonSpec] | tuple[PersonSpec, ...]) -> Scenario:
        """A copy with another set of people (experiments vary moods and positions)."""
        return replace(self, people=tuple(people))


TOP_LEVEL_KEYS = ("name", "map", "robot", "laser", "people_sensor", "waypoints", "people",
                  "groups", "doors", "elevator", "goals", "social_force", "seed", "simulation",
                  "reactions")


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file.

    Raises:
        ConfigError: naming the file, line and key path (``people[2].mood``) of the first problem.
    """
    path = Path(path)
    return _read(load_yaml(path), path)


def parse_scenario(text: str, source: str | Path | None = None) -> Scenario:
    """Validate a scenario given as YAML text (``source`` names it in errors, resolves map files)."""
    return _read(parse_yaml(text, str(source) if source else None),
                 Path(source) if source else None)


def _read(root: Located, path: Path | None) -> Scenario:
    doc = root.section()
    base = path.parent if path is not None else Path.cwd()
    name = doc.value("name", Located.text, path.stem if path else "scenario")
    map_spec = _read_map(doc.get("map").section(), base)
    waypoints: dict[str, Pose] = {}
    wp_node = doc.get("waypoints", None)
    if wp_node is not None:
        for key, node in wp_node.section():
            waypoints[key] = _pose(node, waypoints)
    robot_start: Pose = (0.0, 0.0, 0.0)
    robot_floor = 0
    robot = RobotSpec()
    locations: dict[str, tuple[str, int | None]] = {}
    robot_node = doc.get("robot", None)
    if robot_node is not None:
        robot_section = robot_node.section()
        start_node = robot_section.mapping.get("start", robot_node)
        locations["robot"] = (start_node.path, start_node.line)
        robot_start, robot_floor, robot = _read_robot(robot_section, waypoints)
    laser = _read_laser(doc.get("laser", None))
    sensor = _read_sensor(doc.get("people_sensor", None))
    people: list[PersonSpec] = []
    people_node = doc.get("people", None)
    if people_node is not None:
        for item in people_node.items():
            people.append(_read_person(item.section(), waypoints))
            located = item.value.get("position", item) if isinstance(item.value, dict) else item
            locations[people[-1].id] = (located.path, located.line)
    groups: list[GroupSpec] = []
    groups_node = doc.get("groups", None)
    if groups_node is not None:
        for item in groups_node.items():
            group, members = _read_group(item.section(), waypoints)
            groups.append(group)
            people.extend(members)
            for k, member in enumerate(item.value["members"].value):
                locations.setdefault(members[k].id, (member.path, member.line))
    _check_unique([p.id for p in people], _person_nodes(people_node, groups_node), "person id")
    doors: list[DoorSpec] = []
    doors_node = doc.get("doors", None)
    if doors_node is not None:
        door_items = doors_node.items()
        doors = [_read_door(item.section()) for item in door_items]
        _check_unique([d.id for d in doors], door_items, "door id")
    elevator_node = doc.get("elevator", None)
    elevator = _read_elevator(elevator_node.section()) if elevator_node is not None else None
    goals: list[Goal] = []
    goals_node = doc.get("goals", None)
    if goals_node is not None:
        for i, item in enumerate(goals_node.items()):
            locations[f"goals[{i}]"] = (item.path, item.line)
            if isinstance(item.value, str):
                if item.value not in waypoints:
                    raise item.error(f"unknown waypoint '{item.value}'; known: "
                                     f"{', '.join(waypoints) or 'none'}")
                goals.append(Goal(item.value, waypoints[item.value]))
            else:
                goals.append(Goal(f"goal_{i}", _pose(item, waypoints)))
    social = _read_social_force(doc.get("social_force", None))
    reactions = doc.value("reactions", lambda n: n.choice(REACTION_MODES), "off")
    seed = doc.value("seed", lambda n: n.integer(minimum=0), 0)
    rate_hz, duration = 20.0, None
    sim_node = doc.get("simulation", None)
    if sim_node is not None:
        sim = sim_node.section()
        rate_hz = sim.value("rate_hz", lambda n: n.number(minimum=0, strict_minimum=True), 20.0)
        duration = sim.value("duration", lambda n: n.number(minimum=0, strict_minimum=True), None)
        sim.finish()
    doc.finish()
    scenario = Scenario(name=name, map=map_spec, robot_start=robot_start, robot_floor=robot_floor,
                        robot=robot, laser=laser, people_sensor=sensor, waypoints=waypoints,
                        people=tuple(people), groups=tuple(groups), doors=tuple(doors),
                        elevator=elevator, goals=tuple(goals), social_force=social, seed=seed,
                        rate_hz=rate_hz, duration=duration, reactions=reactions, source=path,
                        locations=locations)
    if elevator is not None:
        if robot_floor not in elevator.floors:
            raise ConfigError(f"the robot starts on floor {robot_floor}, which the elevator "
                              f"does not serve ({list(elevator.floors)})", file=root.file,
                              line=locations.get("robot", ("", None))[1], key="robot.floor")
        for person in people:
            if person.floor not in elevator.floors:
                key, line = locations[person.id]
                raise ConfigError(f"person '{person.id}' is on floor {person.floor}, which the "
                                  f"elevator does not serve ({list(elevator.floors)})",
                                  file=root.file, line=line, key=key.rsplit(".position", 1)[0] + ".floor")
    return scenario


# ------------------------------------------------------------------------------- sections
def _pose(node: Located, waypoints: dict[str, Pose]) -> Pose:
    """[x, y], [x, y, yaw] or the name of a waypoint."""
    if isinstance(node.value, str):
        if node.value not in waypoints:
            raise node.error(f"unknown waypoint '{node.value}'; known: {', '.join(waypoints) or 'none'}")
        return waypoints[node.value]
    values = node.numbers((2, 3), "[x, y] or [x, y, yaw] (metres, radians) or a waypoint name")
    return (values[0], values[1], values[2] if len(values) == 3 else 0.0)


def _point(node: Located, waypoints: dict[str, Pose]) -> tuple[float, float]:
    x, y, _ = _pose(node, waypoints)
    return (x, y)


def _read_map(sec: Section, base: Path) -> MapSpec:
    file = None
    file_node = sec.get("file", None)
    if file_node is not None:
        file = Path(file_node.text())
        if not file.is_absolute():
            file = base / file
        if not file.is_file():
            raise file_node.error(f"map file not found: {file}")
    resolution = sec.value("resolution", lambda n: n.number(minimum=0, strict_minimum=True), 0.05)
    thickness = sec.value("wall_thickness", lambda n: n.number(minimum=0, strict_minimum=True), 0.1)
    bounds = sec.value("bounds", lambda n: _box(n, "bounds"), None)
    walls: list[Wall] = []
    walls_node = sec.get("walls", None)
    if walls_node is not None:
        for item in walls_node.items():
            if isinstance(item.value, dict):
                w = item.section()
                a = w.get("from").numbers((2,), "[x, y]")
                b = w.get("to").numbers((2,), "[x, y]")
                t = w.value("thickness", lambda n: n.number(minimum=0, strict_minimum=True), thickness)
                w.finish()
                walls.append((a[0], a[1], b[0], b[1], t))
            else:
                x1, y1, x2, y2 = item.numbers((4,), "[x1, y1, x2, y2] or {from: [x, y], to: [x, y]}")
                walls.append((x1, y1, x2, y2, thickness))
    rooms_node = sec.get("rooms", None)
    if rooms_node is not None:
        for item in rooms_node.items():
            xmin, ymin, xmax, ymax = _box(item, "a room")
            corners = [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)]
            for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1]):
                walls.append((ax, ay, bx, by, thickness))
    boxes: list[Box] = []
    boxes_node = sec.get("boxes", None)
    if boxes_node is not None:
        boxes = [_box(item, "a box") for item in boxes_node.items()]
    sec.finish()
    if file is None and not walls and not boxes:
        raise sec.error("a map needs 'file' (a ROS map YAML) or geometry ('rooms', 'walls', 'boxes')")
    if file is None and bounds is None:
        xs = [v for w in walls for v in (w[0], w[2])] + [v for b in boxes for v in (b[0], b[2])]
        ys = [v for w in walls for v in (w[1], w[3])] + [v for b in boxes for v in (b[1], b[3])]
        margin = thickness + 2 * resolution
        bounds = (min(xs) - margin, min(ys) - margin, max(xs) + margin, max(ys) + margin)
    return MapSpec(file=file, resolution=resolution, bounds=bounds, walls=tuple(walls),
                   boxes=tuple(boxes))


def _box(node: Located, what: str) -> Box:
    xmin, ymin, xmax, ymax = node.numbers((4,), f"{what} as [xmin, ymin, xmax, ymax]")
    if xmax <= xmin or ymax <= ymin:
        raise node.error(f"expected {what} as [xmin, ymin, xmax, ymax] with xmin < xmax and "
                         f"ymin < ymax, got {node.plain()}")
    return (xmin, ymin, xmax, ymax)


def _positive(n: Located) -> float:
    return n.number(minimum=0, strict_minimum=True)


def _non_negative(n: Located) -> float:
    return n.number(minimum=0)


def _read_robot(sec: Section, waypoints: dict[str, Pose]) -> tuple[Pose, int, RobotSpec]:
    d = RobotSpec()
    start = sec.value("start", lambda n: _pose(n, waypoints), (0.0, 0.0, 0.0))
    floor = sec.value("floor", Located.integer, 0)
    spec = RobotSpec(
        radius=sec.value("radius", _positive, d.radius),
        max_linear_speed=sec.value("max_linear_speed", _positive, d.max_linear_speed),
        max_angular_speed=sec.value("max_angular_speed", _positive, d.max_angular_speed),
        max_linear_accel=sec.value("max_linear_accel", _non_negative, d.max_linear_accel),
        max_angular_accel=sec.value("max_angular_accel", _non_negative, d.max_angular_accel),
        odometry_noise_linear=sec.value("odometry_noise_linear", _non_negative,
                                        d.odometry_noise_linear),
        odometry_noise_angular=sec.value("odometry_noise_angular", _non_negative,
                                         d.odometry_noise_angular),
        odometry_noise_heading=sec.value("odometry_noise_heading", _non_negative,
                                         d.odometry_noise_heading),
    )
    sec.finish()
    return start, floor, spec


def _degrees(n: Located) -> float:
    return math.radians(n.number(minimum=0, maximum=360, strict_minimum=True))


def _read_laser(node: Located | None) -> LaserSpec:
    d = LaserSpec()
    if node is None:
        return d
    sec = node.section()
    spec = LaserSpec(fov=sec.value("fov_deg", _degrees, d.fov),
                     beams=sec.value("beams", lambda n: n.integer(minimum=2), d.beams),
                     range_min=sec.value("range_min", _non_negative, d.range_min),
                     range_max=sec.value("range_max", _positive, d.range_max),
                     noise=sec.value("noise", _non_negative, d.noise),
                     offset_x=sec.value("offset_x", Located.number, d.offset_x))
    sec.finish()
    if spec.range_min >= spec.range_max:
        raise sec.error(f"laser range_min ({spec.range_min}) must be below range_max ({spec.range_max})")
    return spec


def _read_sensor(node: Located | None) -> PeopleSensorSpec:
    d = PeopleSensorSpec()
    if node is None:
        return d
    sec = node.section()
    spec = PeopleSensorSpec(
        fov=sec.value("fov_deg", _degrees, d.fov),
        range_min=sec.value("range_min", _non_negative, d.range_min),
        range_max=sec.value("range_max", _positive, d.range_max),
        face_range=sec.value("face_range", _non_negative, d.face_range),
        face_angle=sec.value("face_angle_deg", _degrees, d.face_angle),
        position_noise=sec.value("position_noise", _non_negative, d.position_noise),
        miss_rate=sec.value("miss_rate", lambda n: n.number(minimum=0, maximum=1), d.miss_rate),
        mood_accuracy=sec.value("mood_accuracy", lambda n: n.number(minimum=0, maximum=1),
                                d.mood_accuracy),
        torso_height=sec.value("torso_height", _non_negative, d.torso_height))
    sec.finish()
    return spec


_PERSON_KEYS_DIALOGUE = ("willing_to_interact", "attention_caller", "attention_distance",
                         "compliance", "response_delay", "intents", "replies", "understands")


def _read_understands(node: Located) -> tuple[CustomIntent, ...]:
    """``understands: {take_cup: {say: "Thank you!", then: take_item, hears: "cup"}}``."""
    import re

    found = []
    for name, value in node.section():
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name):
            raise value.error(f"an intent name is a word such as take_cup, got {name!r}")
        sec = value.section()
        say = sec.value("say", Located.text)
        then = sec.value("then", lambda n: n.choice(THEN_ACTIONS), "none")
        hears = sec.value("hears", Located.text, "")
        if hears:
            try:
                re.compile(hears)
            except re.error as exc:
                raise sec.get("hears").error(f"not a regular expression: {exc}") from None
        sec.finish()
        found.append(CustomIntent(name, say, then, hears.lower()))
    return tuple(found)


def _read_dialogue(sec: Section) -> DialogueBehaviour:
    d = DialogueBehaviour()
    intents = d.intents
    intents_node = sec.get("intents", None)
    if intents_node is not None:
        intents = tuple(item.choice(INTENTS) for item in intents_node.items())
    replies: dict[str, str] = {}
    replies_node = sec.get("replies", None)
    if replies_node is not None:
        for key, value in replies_node.section():
            if key not in DEFAULT_REPLIES:
                raise value.error(f"unknown reply '{key}'; expected one of {', '.join(DEFAULT_REPLIES)}")
            replies[key] = value.text()
    return DialogueBehaviour(
        willing_to_interact=sec.value("willing_to_interact", Located.boolean, d.willing_to_interact),
        attention_caller=sec.value("attention_caller", Located.boolean, d.attention_caller),
        attention_distance=sec.value("attention_distance", _positive, d.attention_distance),
        compliance=sec.value("compliance", lambda n: n.number(minimum=0, maximum=1), None),
        response_delay=sec.value("response_delay", _non_negative, d.response_delay),
        intents=intents, replies=replies,
        understands=sec.value("understands", _read_understands, ()))


def _read_person(sec: Section, waypoints: dict[str, Pose], *, group: str | None = None,
                 default_pose: Pose | None = None, floor: int = 0) -> PersonSpec:
    pid = sec.value("id", Located.text)
    if default_pose is None:
        pose = sec.value("position", lambda n: _pose(n, waypoints))
    else:
        pose = sec.value("position", lambda n: _pose(n, waypoints), default_pose)
    yaw_node = sec.get("yaw", None)
    if yaw_node is not None:
        pose = (pose[0], pose[1], yaw_node.number())
    mood = sec.value("mood", lambda n: n.choice(MOODS), "neutral")
    floor = sec.value("floor", Located.integer, floor)
    path: tuple[tuple[float, float], ...] = ()
    path_node = sec.get("waypoints", None)
    if path_node is not None:
        path = tuple(_point(item, waypoints) for item in path_node.items())
        if not path:
            raise path_node.error("expected at least one waypoint")
    behaviour = sec.value("behaviour", lambda n: n.choice(BEHAVIOURS), "walk" if path else "static")
    if behaviour == "walk" and not path:
        raise sec.error(f"person '{pid}' walks but has no 'waypoints'")
    spec = PersonSpec(
        id=pid, pose=pose, mood=mood, floor=floor, behaviour=behaviour, waypoints=path,
        loop=sec.value("loop", Located.boolean, True),
        wait=sec.value("wait", _non_negative, 0.0),
        speed=sec.value("speed", _positive, 1.0),
        radius=sec.value("radius", _positive, 0.25),
        group=group, dialogue=_read_dialogue(sec),
        reaction=sec.value("reaction", lambda n: n.choice(REACTIONS), None),
        reaction_params=_read_reaction_params(sec.get("reaction_params", None)))
    sec.finish()
    return spec


def _read_reaction_params(node: Located | None) -> ReactionParams:
    d = ReactionParams()
    if node is None:
        return d
    sec = node.section()
    values = {name: sec.value(name, _non_negative if name == "cooldown" else _positive,
                              getattr(d, name))
              for name in ReactionParams.__dataclass_fields__}
    sec.finish()
    return ReactionParams(**values)


def _read_group(sec: Section, waypoints: dict[str, Pose]) -> tuple[GroupSpec, list[PersonSpec]]:
    gid = sec.value("id", Located.text)
    centre = sec.value("centre", lambda n: _point(n, waypoints)) if sec.has("centre") \
        else sec.value("center", lambda n: _point(n, waypoints))
    radius = sec.value("radius", _positive, 0.7)
    floor = sec.value("floor", Located.integer, 0)
    orientation = sec.value("orientation", Located.number, 0.0)
    members_node = sec.get("members")
    items = members_node.items()
    if len(items) < 2:
        raise members_node.error(f"an F-formation needs at least 2 members, got {len(items)}")
    route: tuple[tuple[float, float], ...] = ()
    route_node = sec.get("waypoints", None)
    if route_node is not None:
        route = tuple(_point(item, waypoints) for item in route_node.items())
        if not route:
            raise route_node.error("expected at least one waypoint")
    loop = sec.value("loop", Located.boolean, True)
    speed = sec.value("speed", _positive, 1.0)
    members: list[PersonSpec] = []
    for i, item in enumerate(items):
        angle = orientation + 2.0 * math.pi * i / len(items)
        ox, oy = radius * math.cos(angle), radius * math.sin(angle)
        x, y = centre[0] + ox, centre[1] + oy
        facing = math.atan2(-oy, -ox)  # everyone looks into the o-space
        member = _read_person(item.section(), waypoints, group=gid, default_pose=(x, y, facing),
                              floor=floor)
        if member.behaviour != "static":
            raise item.error("set 'waypoints' on the group, not on its members")
        if route:
            # A walking group keeps its formation: each member walks the route at its offset.
            member = replace(member, behaviour="walk", loop=loop, speed=speed,
                             waypoints=tuple((wx + ox, wy + oy) for wx, wy in route))
        members.append(member)
    sec.finish()
    return GroupSpec(gid, centre, radius, tuple(m.id for m in members), floor), members


def _read_door(sec: Section) -> DoorSpec:
    from cogarch.sim.doors import DOOR_STATES

    spec = DoorSpec(
        id=sec.value("id", Located.text),
        segment=sec.value("segment", lambda n: n.numbers((4,), "[x1, y1, x2, y2]")),
        thickness=sec.value("thickness", _positive, 0.1),
        floor=sec.value("floor", Located.integer, 0),
        state=sec.value("state", lambda n: n.choice(("closed", "open")), "closed"),
        cycle_time=sec.value("cycle_time", _non_negative, 2.0),
        robot_can_open=sec.value("robot_can_open", Located.boolean, True),
        auto_close_after=sec.value("auto_close_after", _positive, None))
    assert spec.state in DOOR_STATES
    sec.finish()
    return spec


def _read_elevator(sec: Section) -> ElevatorSpec:
    floors_node = sec.get("floors")
    floors = tuple(item.integer() for item in floors_node.items())
    if len(floors) < 2 or len(set(floors)) != len(floors):
        raise floors_node.error(f"expected at least two distinct floor numbers, got {list(floors)}")
    floor_node = sec.get("floor", None)
    floor = floors[0] if floor_node is None else floor_node.integer()
    if floor not in floors:
        assert floor_node is not None
        raise floor_node.error(f"the start floor {floor} is not in floors {list(floors)}")
    spec = ElevatorSpec(
        cab=sec.value("cab", lambda n: _box(n, "the cab")),
        door=sec.value("door", lambda n: n.numbers((4,), "[x1, y1, x2, y2]")),
        floors=floors, floor=floor,
        travel_time_per_floor=sec.value("travel_time_per_floor", _non_negative, 4.0),
        door_cycle_time=sec.value("door_cycle_time", _non_negative, 2.0),
        door_hold_time=sec.value("door_hold_time", _non_negative, 8.0),
        door_thickness=sec.value("door_thickness", _positive, 0.1))
    sec.finish()
    return spec


def _read_social_force(node: Located | None) -> SocialForceParams:
    d = SocialForceParams()
    if node is None:
        return d
    sec = node.section()
    values = {name: sec.value(name, Located.number, getattr(d, name))
              for name in SocialForceParams.__dataclass_fields__}
    sec.finish()
    return SocialForceParams(**values)


def _person_nodes(people_node: Located | None, groups_node: Located | None) -> list[Located]:
    """The mapping of every person in reading order: ``people`` first, then group members."""
    nodes = list(people_node.value) if people_node is not None else []
    for group in groups_node.value if groups_node is not None else []:
        nodes.extend(group.value["members"].value)
    return nodes


def _check_unique(ids: list[str], nodes: list[Located], what: str) -> None:
    seen: set[str] = set()
    for pid, node in zip(ids, nodes):
        if pid in seen:
            raise node.error(f"duplicate {what} '{pid}'")
        seen.add(pid)
