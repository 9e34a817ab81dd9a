"""The SciRoc world builder: the challenge config, and one seeded variant of the arena per run.

A challenge directory holds ``config.yaml`` (this module reads it), the arena as a simulator
scenario (``world.yaml``, docs/scenarios.md), the data hub's shop list and the mission. Each
seed gives other moods, positions, answer delays and destination floors; the same seed gives
the same world, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from cogarch.elevator.passengers import Passenger
from cogarch.errors import ConfigError
from cogarch.sim.scenario import PersonSpec, Scenario, load_scenario
from cogarch.sim.yaml_document import Located, load_yaml
from cogarch.observations import MOODS

#: The fault variants a run can inject (see :class:`cogarch.elevator.faults.ElevatorFaults`).
FAULTS: dict[str, str] = {
    "doors_stay_closed": "the cab doors stay closed the first time it is called",
    "door_blocked": "a person stands in the doorway and only moves when asked",
    "no_press": "the first person asked to press a button refuses",
    "no_answer": "nobody answers the robot's first request",
}

CONFIG_KEYS = ("mission", "problem", "world", "navigation", "shop_list", "time_limit", "robot", "elevator", "passengers",
               "variation", "faults", "door_blocker")


@dataclass(frozen=True)
class Variation:
    """What changes from seed to seed.

    Attributes:
        position_jitter: standing people move up to this far (m) along x and y.
        moods: people whose mood is drawn per seed.
        mood_weights: the probability of each mood in the draw.
        response_delay: (min, max) seconds people take to answer, drawn per person.
    """

    position_jitter: float = 0.0
    moods: tuple[str, ...] = ()
    mood_weights: dict[str, float] = field(default_factory=lambda: {m: 1.0 for m in MOODS})
    response_delay: tuple[float, float] | None = None


@dataclass(frozen=True)
class ChallengeConfig:
    """A challenge directory, validated.

    Attributes:
        directory: where the files are.
        mission, problem, world, shop_list: paths of the mission YAML, the PDDL problem with
            what the robot knows at the start, the scenario YAML and the shop list.
        navigation: navigation parameters over the defaults, or None.
        time_limit: seconds (SciRoc: 5 minutes).
        robot: the robot's PDDL instance name.
        elevator: the elevator's PDDL instance name.
        passengers: person id -> destination floor, or None for a floor drawn per seed.
        variation: what changes from seed to seed.
        faults: fault variants injected in every run of this config.
        door_blocker: the person who stands in the doorway in the ``door_blocked`` variant.
        scenario: the arena, loaded.
    """

    directory: Path
    mission: Path
    problem: Path
    world: Path
    navigation: Path | None
    shop_list: Path
    time_limit: float
    robot: str
    elevator: str
    passengers: dict[str, int | None]
    variation: Variation
    faults: tuple[str, ...]
    door_blocker: str | None
    scenario: Scenario


@dataclass
class SciRocWorld:
    """One run's world: the scenario to simulate, who rides where, the faults."""

    scenario: Scenario
    passengers: list[Passenger]
    faults: tuple[str, ...]
    seed: int
    door_blocker: str | None = None


def _path(node: Located, base: Path) -> Path:
    path = Path(node.text())
    path = path if path.is_absolute() else base / path
    if not path.is_file():
        raise node.error(f"file not found: {path}")
    return path


def _fault_list(node: Located) -> tuple[str, ...]:
    return tuple(item.choice(tuple(FAULTS)) for item in node.items())


def load_config(path: str | Path) -> ChallengeConfig:
    """Read a challenge: a directory with ``config.yaml``, or the config file itself.

    Raises:
        ConfigError: naming the file, line and key of the first problem.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "config.yaml"
    if not path.is_file():
        raise ConfigError("no challenge config here (expected a directory with config.yaml, "
                          "or a config file)", file=str(path))
    base = path.parent
    doc = load_yaml(path).section()
    mission = doc.value("mission", lambda n: _path(n, base))
    problem = doc.value("problem", lambda n: _path(n, base))
    world = doc.value("world", lambda n: _path(n, base))
    navigation = doc.value("navigation", lambda n: _path(n, base), None)
    shop_list = doc.value("shop_list", lambda n: _path(n, base))
    time_limit = doc.value("time_limit", lambda n: n.number(minimum=0, strict_minimum=True), 300.0)
    robot = doc.value("robot", Located.text, "tiago")
    elevator = doc.value("elevator", Located.text, "main_elevator")
    scenario = load_scenario(world)
    if scenario.elevator is None:
        raise ConfigError("the challenge's world has no elevator", file=str(world), key="elevator")
    floors = scenario.elevator.floors
    people = {p.id for p in scenario.people}
    passengers: dict[str, int | None] = {}
    passengers_node = doc.get("passengers", None)
    if passengers_node is not None:
        for pid, node in passengers_node.section():
            if pid not in people:
                raise node.error(f"no person '{pid}' in {world.name}; people: "
                                 f"{', '.join(sorted(people))}")
            if node.value == "random":
                passengers[pid] = None
            else:
                floor = node.integer()
                if floor not in floors:
                    raise node.error(f"the elevator serves floors {list(floors)}, not {floor}")
                passengers[pid] = floor
    variation = Variation()
    variation_node = doc.get("variation", None)
    if variation_node is not None:
        variation = _read_variation(variation_node, people)
    faults = doc.value("faults", _fault_list, ())
    door_blocker = doc.value("door_blocker", Located.text, None)
    if door_blocker is not None and door_blocker not in people:
        raise ConfigError(f"no person '{door_blocker}' in {world.name}", file=str(path),
                          key="door_blocker")
    doc.finish()
    return ChallengeConfig(base, mission, problem, world, navigation, shop_list, time_limit, robot, elevator,
                           passengers, variation, faults, door_blocker, scenario)


def _read_variation(node: Located, people: set[str]) -> Variation:
    sec = node.section()
    jitter = sec.value("position_jitter", lambda n: n.number(minimum=0), 0.0)
    moods: tuple[str, ...] = ()
    moods_node = sec.get("moods", None)
    if moods_node is not None:
        moods = tuple(item.text() for item in moods_node.items())
        for item, pid in zip(moods_node.items(), moods):
            if pid not in people:
                raise item.error(f"no person '{pid}'; people: {', '.join(sorted(people))}")
    weights = {m: 1.0 for m in MOODS}
    weights_node = sec.get("mood_weights", None)
    if weights_node is not None:
        weights = {}
        for mood, value in weights_node.section():
            if mood not in MOODS:
                raise value.error(f"unknown mood '{mood}'; expected one of {', '.join(MOODS)}")
            weights[mood] = value.number(minimum=0)
        if sum(weights.values()) <= 0:
            raise weights_node.error("mood weights must not all be zero")
    delay = sec.value("response_delay", lambda n: n.numbers((2,), "[min, max] seconds"), None)
    if delay is not None and not 0 <= delay[0] <= delay[1]:
        raise sec.get("response_delay").error(f"expected 0 <= min <= max, got {list(delay)}")
    sec.finish()
    return Variation(jitter, moods, weights, delay)


def build_world(config: ChallengeConfig, seed: int, faults: tuple[str, ...] = ()) -> SciRocWorld:
    """The arena of one run: people varied by ``seed``, the config's faults plus ``faults``.

    Raises:
        ConfigError: an unknown fault name.
    """
    for fault in faults:
        if fault not in FAULTS:
            from cogarch.errors import closest

            raise ConfigError(f"unknown fault '{fault}'{closest(fault, FAULTS)}; known: "
                              f"{', '.join(FAULTS)}")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xE04]))
    scenario = config.scenario
    var = config.variation
    mood_names = list(var.mood_weights)
    weights = np.array([var.mood_weights[m] for m in mood_names], dtype=float)
    weights /= weights.sum()
    people: list[PersonSpec] = []
    for spec in scenario.people:
        # Every person draws the same numbers whatever is varied, so one change in the
        # config does not reshuffle everyone else.
        jitter = rng.uniform(-1.0, 1.0, 2) * var.position_jitter
        mood_draw = rng.choice(len(mood_names), p=weights)
        delay_draw = rng.random()
        x, y, yaw = spec.pose
        if spec.behaviour == "static" and not _in_cab(scenario, x, y):
            x, y = x + float(jitter[0]), y + float(jitter[1])
        mood = mood_names[mood_draw] if spec.id in var.moods else spec.mood
        dialogue = spec.dialogue
        if var.response_delay is not None:
            low, high = var.response_delay
            dialogue = replace(dialogue, response_delay=low + (high - low) * delay_draw)
        people.append(replace(spec, pose=(x, y, yaw), mood=mood, dialogue=dialogue))
    assert scenario.elevator is not None
    floors = list(scenario.elevator.floors)
    by_id = {p.id: p for p in people}
    passengers = []
    for pid, destination in config.passengers.items():
        others = [f for f in floors if f != by_id[pid].floor]
        drawn = int(rng.choice(others))
        passengers.append(Passenger(pid, drawn if destination is None else destination))
    all_faults = tuple(dict.fromkeys(config.faults + tuple(faults)))
    blocker = config.door_blocker if "door_blocked" in all_faults else None
    if "door_blocked" in all_faults and blocker is None:
        raise ConfigError("the door_blocked fault needs 'door_blocker' (a person id) in the "
                          "config", file=str(config.directory / "config.yaml"), key="door_blocker")
    if blocker is not None:
        passengers = [p for p in passengers if p.id != blocker]
    return SciRocWorld(scenario.with_people(people), passengers, all_faults, seed, blocker)


def _in_cab(scenario: Scenario, x: float, y: float) -> bool:
    assert scenario.elevator is not None
    xmin, ymin, xmax, ymax = scenario.elevator.cab
    return xmin <= x <= xmax and ymin <= y <= ymax
