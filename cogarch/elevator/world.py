"""The SciRoc world builder: the challenge config, and one seeded variant of the arena per run.

A challenge directory holds ``config.yaml`` (this module reads it), the arena as a simulator
scenario (``world.yaml``, docs/scenarios.md), the data hub's shop list and the mission. Each
seed gives other moods, positions, answer delays and destination floors; the same seed gives
the same world, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.elevator.passengers import Passenger
from cogarch.errors import ConfigError
from cogarch.sim.scenario import PersonSpec, Scenario, load_scenario
from cogarch.sim.yaml_document import Located, load_yaml
from cogarch.tier4_skills.localization.config import LocalizationConfig, read_localization
from cogarch.observations import MOODS

#: The fault variants a run can inject (see :class:`cogarch.elevator.faults.ElevatorFaults`).
FAULTS: dict[str, str] = {
    "doors_stay_closed": "the cab doors stay closed the first time it is called",
    "door_blocked": "a person stands in the doorway and only moves when asked",
    "no_press": "the first person asked to press a button refuses",
    "no_answer": "nobody answers the robot's first request",
}

CONFIG_KEYS = ("mission", "problem", "world", "navigation", "shop_list", "time_limit", "robot", "elevator", "passengers",
               "variation", "faults", "door_blocker", "less_helpful", "localization")

#: How the robot knows where it is: the simulator's true pose, or the particle filter
#: (cogarch/tier4_skills/localization) on drifting odometry and the laser.
LOCALIZATIONS = ("particle_filter", "perfect")

#: The worlds a run can be in: ``helpful`` (the default, for now) and ``less_helpful``.
WORLDS = ("less_helpful", "helpful")


@dataclass(frozen=True)
class LessHelpful:
    """What the less helpful world does that the helpful one does not (config ``less_helpful``).

    Attributes:
        varied_replies: people answer in varied wording from the simulator's corpus
            (cogarch/sim/replies.yaml) instead of one fixed sentence per request.
        wrong_floor_rate: (min, max): each seed draws the rate at which people are wrong
            about the floor (say the one above or below), per person and floor.
        dont_know_rate: the rate at which a person does not know which floor it is.
        silence_rate: the rate at which a person says nothing to one question.
        mood_confusion: the camera's mood confusion matrix (rows: true mood, columns: read,
            in MOODS order), or None for a perfect reading.
        riders_anywhere: riders stand where they like in the cab (a 3 x 3 grid of spots in
            an order drawn per seed), not along its right-hand wall.
        late_exit_rate: the share of riders who step out late at their floor.
        late_exit_delay: (min, max) seconds those riders take.
        odometry_noise: (linear, angular, heading) drift of the base's odometry, as the
            scenario's ``odometry_noise_*`` (docs/scenarios.md); None keeps the scenario's.
        localization: ``particle_filter`` (the robot localises from its laser and drives on
            the estimate) or ``perfect`` (the simulator's pose, as in the helpful world).
    """

    varied_replies: bool = True
    wrong_floor_rate: tuple[float, float] = (0.0, 0.15)
    dont_know_rate: float = 0.1
    silence_rate: float = 0.05
    mood_confusion: tuple[tuple[float, ...], ...] | None = None
    riders_anywhere: bool = True
    late_exit_rate: float = 0.3
    late_exit_delay: tuple[float, float] = (1.5, 5.0)
    odometry_noise: tuple[float, float, float] | None = (0.02, 0.03, 0.02)
    localization: str = "particle_filter"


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
        less_helpful: what the less helpful world adds to the helpful one.
        localization: the localisation skill's parameters (section ``localization``).
        transport: the ``transport:`` section (a
            :class:`~cogarch.transport.zenoh_session.ZenohSettings`: certificates, access
            control, ``insecure``) for the runs that open one (``cogarch run --split``), or None.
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
    less_helpful: LessHelpful = field(default_factory=LessHelpful)
    transport: Any = None
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)


@dataclass
class SciRocWorld:
    """One run's world: the scenario to simulate, who rides where, the faults.

    Attributes:
        world: ``less_helpful`` or ``helpful``.
        cab_spots: the order riders take the cab's grid spots in (riders anywhere), or None
            for the right-hand wall.
        wrong_floor_rate: the rate drawn for this seed.
        localization: how the robot knows its pose (one of LOCALIZATIONS).
    """

    scenario: Scenario
    passengers: list[Passenger]
    faults: tuple[str, ...]
    seed: int
    door_blocker: str | None = None
    world: str = "helpful"
    cab_spots: list[int] | None = None
    wrong_floor_rate: float = 0.0
    localization: str = "perfect"


def _path(node: Located, base: Path) -> Path:
    path = Path(node.text())
    path = path if path.is_absolute() else base / path
    if not path.is_file():
        raise node.error(f"file not found: {path}")
    return path


def _fault_list(node: Located) -> tuple[str, ...]:
    return tuple(item.choice(tuple(FAULTS)) for item in node.items())


def load_config(path: str | Path, time_limit: float | None = None) -> ChallengeConfig:
    """Read a challenge: a directory with ``config.yaml``, or the config file itself;
    ``time_limit`` (s, > 0) replaces the config's own when given.

    Raises:
        ConfigError: naming the file, line and key of the first problem, or a time limit
            that is not > 0.
    """
    if time_limit is not None:
        if not time_limit > 0:
            raise ConfigError(f"the time limit must be > 0 s, got {time_limit}", key="time_limit")
        return replace(load_config(path), time_limit=float(time_limit))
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
    less_helpful = LessHelpful()
    less_node = doc.get("less_helpful", None)
    if less_node is not None:
        less_helpful = _read_less_helpful(less_node)
    localization = LocalizationConfig()
    localization_node = doc.get("localization", None)
    if localization_node is not None:
        localization = read_localization(localization_node)
    transport = None
    transport_node = doc.get("transport", None)
    if transport_node is not None:  # checked now, even when this run opens no transport
        from cogarch.transport.settings import transport_settings

        transport = transport_settings(transport_node, base)
    doc.finish()
    return ChallengeConfig(base, mission, problem, world, navigation, shop_list, time_limit, robot, elevator,
                           passengers, variation, faults, door_blocker, scenario, less_helpful,
                           transport, localization)


def _rate(node: Located) -> float:
    return node.number(minimum=0, maximum=1)


def _rate_range(node: Located) -> tuple[float, float]:
    if isinstance(node.value, (int, float)):
        value = _rate(node)
        return (value, value)
    low, high = node.numbers((2,), "a rate or [min, max] rates")
    if not 0 <= low <= high <= 1:
        raise node.error(f"expected 0 <= min <= max <= 1, got {[low, high]}")
    return (float(low), float(high))


def _read_less_helpful(node: Located) -> LessHelpful:
    from cogarch.sim.people_sensor import FER2013_CONFUSION

    d = LessHelpful()
    sec = node.section()
    confusion = d.mood_confusion
    confusion_node = sec.get("mood_confusion", None)
    if confusion_node is not None:
        if confusion_node.value == "fer2013":
            confusion = FER2013_CONFUSION
        elif confusion_node.value in (None, "perfect"):
            confusion = None
        else:
            rows = tuple(tuple(float(v) for v in row.numbers((len(MOODS),), "a row of "
                                                             f"{len(MOODS)} probabilities"))
                         for row in confusion_node.items())
            if len(rows) != len(MOODS) or any(abs(sum(r) - 1.0) > 1e-6 for r in rows):
                raise confusion_node.error(f"expected 'fer2013', 'perfect' or {len(MOODS)} rows "
                                           f"(true {', '.join(MOODS)}) of probabilities that "
                                           "each sum to 1")
            confusion = rows
    delay = sec.value("late_exit_delay", lambda n: n.numbers((2,), "[min, max] seconds"),
                      d.late_exit_delay)
    if not 0 <= delay[0] <= delay[1]:
        raise sec.get("late_exit_delay").error(f"expected 0 <= min <= max, got {list(delay)}")
    odometry = d.odometry_noise
    odometry_node = sec.get("odometry_noise", None)
    if odometry_node is not None:
        odometry = _odometry_noise(odometry_node)
    out = LessHelpful(
        varied_replies=sec.value("varied_replies", Located.boolean, d.varied_replies),
        wrong_floor_rate=sec.value("wrong_floor_rate", _rate_range, d.wrong_floor_rate),
        dont_know_rate=sec.value("dont_know_rate", _rate, d.dont_know_rate),
        silence_rate=sec.value("silence_rate", _rate, d.silence_rate),
        mood_confusion=confusion,
        riders_anywhere=sec.value("riders_anywhere", Located.boolean, d.riders_anywhere),
        late_exit_rate=sec.value("late_exit_rate", _rate, d.late_exit_rate),
        late_exit_delay=(float(delay[0]), float(delay[1])),
        odometry_noise=odometry,
        localization=sec.value("localization", lambda n: n.choice(LOCALIZATIONS),
                               d.localization))
    sec.finish()
    return out


def _odometry_noise(node: Located) -> tuple[float, float, float] | None:
    """``scenario`` (keep the world's) or {linear, angular, heading} (docs/scenarios.md)."""
    if node.value == "scenario":
        return None
    sec = node.section()
    noise = tuple(sec.value(key, lambda n: n.number(minimum=0), 0.0)
                  for key in ("linear", "angular", "heading"))
    sec.finish()
    return (noise[0], noise[1], noise[2])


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


def build_world(config: ChallengeConfig, seed: int, faults: tuple[str, ...] = (),
                world: str = "helpful") -> SciRocWorld:
    """The arena of one run: people varied by ``seed``, the config's faults plus ``faults``.

    Args:
        world: ``helpful`` (the default until the mission succeeds often enough in the
            other: fixed sentences, always right, perfect moods, riders along the right-hand
            wall; the same as before the less helpful world existed) or ``less_helpful``
            (varied and sometimes wrong answers, misread moods, riders anywhere, late exits,
            as in config ``less_helpful``).

    Raises:
        ConfigError: an unknown fault or world name.
    """
    if world not in WORLDS:
        raise ConfigError(f"unknown world '{world}'; known: {', '.join(WORLDS)}", key="world")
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
    arena = scenario.with_people(people)
    if world == "helpful":
        return SciRocWorld(arena, passengers, all_faults, seed, blocker, world)
    return _less_helpful(config.less_helpful, arena, passengers, all_faults, seed, blocker)


def _less_helpful(less: LessHelpful, arena: Scenario, passengers: list[Passenger],
                  faults: tuple[str, ...], seed: int, blocker: str | None) -> SciRocWorld:
    """The helpful world of a seed made less helpful, from a random stream of its own (the
    helpful world's draws stay the same)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xE04, 1]))
    wrong = float(rng.uniform(*less.wrong_floor_rate))
    people = [replace(p, dialogue=replace(p.dialogue, varied=less.varied_replies,
                                          wrong_floor_rate=wrong,
                                          dont_know_rate=less.dont_know_rate,
                                          silence_rate=less.silence_rate))
              for p in arena.people]
    arena = replace(arena.with_people(people),
                    people_sensor=replace(arena.people_sensor, mood_confusion=less.mood_confusion))
    if less.odometry_noise is not None:
        linear, angular, heading = less.odometry_noise
        arena = replace(arena, robot=replace(arena.robot, odometry_noise_linear=linear,
                                             odometry_noise_angular=angular,
                                             odometry_noise_heading=heading))
    order = [int(k) for k in rng.permutation(9)] if less.riders_anywhere else None
    late = []
    for p in passengers:
        is_late, delay = rng.random(), rng.uniform(*less.late_exit_delay)
        late.append(replace(p, exit_delay=float(delay) if is_late < less.late_exit_rate else 0.0))
    return SciRocWorld(arena, late, faults, seed, blocker, "less_helpful", order, wrong,
                       less.localization)


def _in_cab(scenario: Scenario, x: float, y: float) -> bool:
    assert scenario.elevator is not None
    xmin, ymin, xmax, ymax = scenario.elevator.cab
    return xmin <= x <= xmax and ymin <= y <= ymax
