"""SciRoc E04 scoring of one elevator run: achievements, skills, penalties and the 300 s limit.

The score is computed from ground truth (the simulator's robot and people, on their floors),
never from what the robot believed, except where the rules judge a belief ("recognising the
floor to be reached" is the robot's answer to "which floor is this?" checked against the cab's
real floor). Proximity counts only between a robot and a person on the same floor.
"""

from __future__ import annotations

import math

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cogarch.evaluation.metrics import (
    HALL_ZONES,
    PERSONAL_ZONE_RADIUS,
    PersonTrack,
    Trajectory,
    collisions,
    min_centre_distance,
    path_length,
    personal_space_intrusion,
)

#: The achievements of SciRoc E04 (kmi-robots datahub-sciroc-showcase data/E04.json).
ACHIEVEMENTS: dict[str, str] = {
    "entered_elevator": "Entering the elevator.",
    "recognised_floor": "Recognising the floor to be reached.",
    "exited_at_right_floor": "Getting out from the elevator at the right floor.",
}

#: The skills of SciRoc E04, each scored as a fraction in [0, 1].
SKILLS: dict[str, str] = {
    "navigation_proxemics": "Navigation respecting proxemics",
    "people_detection": "People Detection",
    "spoken_dialogue": "Spoken Dialogue",
}

#: The dialogue acts the rules ask for: announce the goal floor, have the button pressed,
#: recognise the floor by asking, ask to be let out.
DIALOGUE_ACTS: tuple[str, ...] = ("announce_goal", "ask_press", "ask_floor", "ask_exit")

#: Far enough that a person on another floor never comes near the robot in the metrics.
_ELSEWHERE = 1.0e6

Box = tuple[float, float, float, float]


@dataclass(frozen=True)
class ScoringRules:
    """Points and thresholds; the defaults weigh achievements over skills over style.

    Attributes:
        achievement_points: points per achievement.
        skill_points: points for a skill scored 1.0 (scaled by the skill's fraction).
        collision_points: deducted per contact episode.
        intimate_points: deducted per entry into someone's intimate zone.
        door_blocking_points: deducted per episode of standing in the doorway while people pass.
        wrong_floor_points: deducted per exit from the cab at a floor that is not the target.
        time_limit_s: the mission's time limit.
        meeting_distance: a person counts as met (for the proxemics skill) within this distance.
        door_blocking_min_s: shorter overlaps in the doorway are passing, not blocking.
    """

    achievement_points: float = 100.0
    skill_points: float = 50.0
    collision_points: float = 50.0
    intimate_points: float = 20.0
    door_blocking_points: float = 20.0
    wrong_floor_points: float = 100.0
    time_limit_s: float = 300.0
    meeting_distance: float = HALL_ZONES["social"]
    door_blocking_min_s: float = 1.0


@dataclass(frozen=True)
class FloorRecognition:
    """One answer the robot accepted to "which floor is this?".

    Attributes:
        time: when it was accepted (s).
        believed: the floor the robot concluded.
        actual: the floor the cab really was at.
    """

    time: float
    believed: int
    actual: int


@dataclass
class MissionRecord:
    """Everything the scorer needs from one run.

    Attributes:
        robot: the robot's ground-truth trajectory in the map frame of its current floor.
        robot_floor: the robot's floor at each robot sample (the cab's floor while inside it).
        robot_in_cab: whether the robot is inside the cab at each robot sample.
        people: every simulated person's ground-truth track.
        people_floor: each person's floor at each of their samples (by person id).
        robot_radius: the robot's footprint radius (m).
        target_floor: the floor of the data hub's goal shop.
        doorway: the box round the cab door (both sides of the door line) where standing
            while people pass blocks them.
        elevator_area: the cab and its doorway; proxemics is not judged there (a crowded cab
            has everyone close by design).
        floor_recognitions: every floor answer the robot accepted.
        end_reached: the robot reached the end point on its floor.
        detected_people: ground-truth ids the people tracker found (matched one to one by
            position, see :func:`match_one_to_one`).
        observable_people: ground-truth ids the people sensor could see at some moment (in
            its view and range, in line of sight, not hidden by someone closer).
        dialogue_acts: which of :data:`DIALOGUE_ACTS` the robot performed and got an answer to.
        sim_time_s: simulated duration of the run.
        failure: why the mission stopped early, if it did (a state's failure, a timeout...).
    """

    robot: Trajectory
    robot_floor: np.ndarray
    robot_in_cab: np.ndarray
    people: Sequence[PersonTrack]
    people_floor: Mapping[str, np.ndarray]
    robot_radius: float
    target_floor: int
    doorway: Box
    elevator_area: Box
    floor_recognitions: Sequence[FloorRecognition] = ()
    end_reached: bool = False
    detected_people: frozenset[str] | set[str] = frozenset()
    observable_people: frozenset[str] | set[str] = frozenset()
    dialogue_acts: Mapping[str, bool] = field(default_factory=dict)
    sim_time_s: float = 0.0
    failure: str | None = None

    def __post_init__(self) -> None:
        n = len(self.robot)
        self.robot_floor = np.asarray(self.robot_floor, dtype=int)
        self.robot_in_cab = np.asarray(self.robot_in_cab, dtype=bool)
        if len(self.robot_floor) != n or len(self.robot_in_cab) != n:
            raise ValueError("robot_floor and robot_in_cab need one value per robot sample")
        for person in self.people:
            floors = self.people_floor.get(person.id)
            if floors is None or len(floors) != len(person.t):
                raise ValueError(f"person '{person.id}': people_floor needs one floor per sample")
        unknown = sorted(set(self.dialogue_acts) - set(DIALOGUE_ACTS))
        if unknown:
            raise ValueError(f"unknown dialogue act(s) {unknown}; expected {list(DIALOGUE_ACTS)}")


@dataclass(frozen=True)
class Penalty:
    """One kind of penalty: how many times and how many points in all."""

    kind: str
    count: int
    points: float
    detail: str = ""


@dataclass
class Score:
    """The score sheet of one run."""

    outcome: str  # "success" or "failure"
    reason: str
    points: float
    max_points: float
    achievements: dict[str, bool]
    skills: dict[str, float]
    penalties: list[Penalty]
    metrics: dict[str, Any]
    #: Why a skill is below 1.0, naming the people (skill -> text; absent when 1.0).
    skill_notes: dict[str, str] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.outcome == "success"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the report's ``outcome``, ``score``, ``achievements``, ``penalties``..."""
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "score": round(self.points, 2),
            "max_score": self.max_points,
            "achievements": dict(self.achievements),
            "skills": {k: round(v, 4) for k, v in self.skills.items()},
            "skill_notes": dict(self.skill_notes),
            "penalties": [{"kind": p.kind, "count": p.count, "points": p.points,
                           "detail": p.detail} for p in self.penalties],
            "metrics": self.metrics,
        }

    def table(self) -> str:
        """A plain-text score table for the terminal."""
        rows = [("achievement", ACHIEVEMENTS[k], "yes" if v else "no") for k, v in
                self.achievements.items()]
        rows += [("skill", SKILLS[k], f"{v:.2f}" + (f"  ({self.skill_notes[k]})"
                                                    if k in self.skill_notes else ""))
                 for k, v in self.skills.items()]
        rows += [("penalty", f"{p.kind} x{p.count}", f"-{p.points:g}") for p in self.penalties]
        width = max(len(r[1]) for r in rows)
        lines = [f"{'':12} {'':{width}}  result", "-" * (width + 22)]
        lines += [f"{kind:12} {what:{width}}  {result}" for kind, what, result in rows]
        lines.append("-" * (width + 22))
        lines.append(f"{'score':12} {'':{width}}  {self.points:g} / {self.max_points:g}")
        lines.append(f"{'outcome':12} {'':{width}}  {self.outcome}"
                     + (f" ({self.reason})" if self.reason else ""))
        return "\n".join(lines)


# ---------------------------------------------------------------------------- helpers
def _in_box(x: np.ndarray, y: np.ndarray, box: Box) -> np.ndarray:
    xmin, ymin, xmax, ymax = box
    return (x >= xmin) & (x <= xmax) & (y >= ymin) & (y <= ymax)


def _sample_index(sample_t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """For each time, the index of the last sample at or before it (the first one before any)."""
    return np.clip(np.searchsorted(sample_t, times, side="right") - 1, 0, len(sample_t) - 1)


def _moods_at(person: PersonTrack, times: np.ndarray) -> list[str]:
    if isinstance(person.mood, str):
        return [person.mood] * len(times)
    moods = list(person.mood)
    return [moods[i] for i in _sample_index(person.t, times)]


def _episodes(flags: np.ndarray, t: np.ndarray, min_duration: float = 0.0) -> int:
    """Number of contiguous runs of True lasting at least ``min_duration`` seconds."""
    count = 0
    start = None
    for i, flag in enumerate(flags):
        if flag and start is None:
            start = i
        end_run = start is not None and (not flag or i == len(flags) - 1)
        if end_run:
            last = i if flag else i - 1
            assert start is not None
            if t[last] - t[start] >= min_duration:
                count += 1
            start = None
    return count


def comparable_people(record: MissionRecord, judged: np.ndarray | None = None
                      ) -> list[PersonTrack]:
    """People resampled at the robot's times, moved far away whenever they cannot be compared.

    A person is comparable at a robot sample when on the robot's floor and, if ``judged`` is
    given, where ``judged`` is True. The metrics functions then measure only what counts.
    """
    t = record.robot.t
    out: list[PersonTrack] = []
    for person in record.people:
        xy = person.positions_at(t)
        floor = np.asarray(record.people_floor[person.id])[_sample_index(person.t, t)]
        keep = floor == record.robot_floor
        if judged is not None:
            keep &= judged
        x = np.where(keep, xy[:, 0], _ELSEWHERE)
        y = np.where(keep, xy[:, 1], _ELSEWHERE)
        out.append(PersonTrack(person.id, t.copy(), x, y, _moods_at(person, t), person.radius))
    return out


def match_one_to_one(tracked: Sequence[tuple[float, float]],
                     people: Mapping[str, tuple[float, float]], max_distance: float) -> set[str]:
    """Ground-truth ids matched to tracked positions, each track and person used once.

    Closest pairs first within ``max_distance`` (m), so one track standing between two people
    detects one of them, not both.
    """
    pairs = sorted((math.hypot(tx - px, ty - py), i, pid)
                   for i, (tx, ty) in enumerate(tracked)
                   for pid, (px, py) in people.items()
                   if math.hypot(tx - px, ty - py) <= max_distance)
    used: set[int] = set()
    matched: set[str] = set()
    for _, i, pid in pairs:
        if i not in used and pid not in matched:
            used.add(i)
            matched.add(pid)
    return matched


# ------------------------------------------------------------------------------ scoring
def score_run(record: MissionRecord, rules: ScoringRules = ScoringRules()) -> Score:
    """Score one run by the E04 rules.

    Returns:
        the score sheet; ``outcome`` is "success" only when every achievement is met, the end
        point is reached within the time limit, with no collision and no wrong floor.
    """
    robot = record.robot
    t = robot.t
    in_cab = record.robot_in_cab
    same_floor_people = comparable_people(record)
    in_hall = ~in_cab & ~_in_box(robot.x, robot.y, record.elevator_area)
    hall_people = comparable_people(record, judged=in_hall)

    # Achievements.
    entered = bool(np.any(in_cab))
    recognised = any(r.believed == record.target_floor and r.actual == record.target_floor
                     for r in record.floor_recognitions)
    # A ride is a stay in the cab that ends on another floor than it began; stepping in and
    # back out on the same floor (the doors closed on the way in) is no ride.
    exit_floors: list[int] = []
    entered_at = int(record.robot_floor[0])
    for i in range(1, len(t)):
        if in_cab[i] and not in_cab[i - 1]:
            entered_at = int(record.robot_floor[i])
        elif in_cab[i - 1] and not in_cab[i] and int(record.robot_floor[i]) != entered_at:
            exit_floors.append(int(record.robot_floor[i]))
    final_exit_right = bool(exit_floors) and not in_cab[-1] \
        and exit_floors[-1] == record.target_floor
    achievements = {"entered_elevator": entered, "recognised_floor": recognised,
                    "exited_at_right_floor": final_exit_right}

    # Proxemics, judged in the hall: who was met, whose mood-dependent zone was entered.
    proxemics: dict[str, dict[str, Any]] = {}
    for person in hall_people:
        d = np.hypot(person.x - robot.x, person.y - robot.y)
        if not np.any(d < rules.meeting_distance):
            continue
        radius = np.array([PERSONAL_ZONE_RADIUS[m] for m in person.mood])
        inside = d < radius
        moods_inside = sorted({m for m, k in zip(person.mood, inside) if k})
        proxemics[person.id] = {"intrusions": _episodes(inside, t), "d_min": float(d.min()),
                                "moods": moods_inside or sorted(set(person.mood))}
        if np.any(inside):  # the deepest intrusion: how far into which zone
            k = int(np.argmin(np.where(inside, d, np.inf)))
            proxemics[person.id]["deepest"] = {"d": float(d[k]), "radius": float(radius[k]),
                                               "time": float(t[k])}
    met = len(proxemics)
    intruded = sum(1 for p in proxemics.values() if p["intrusions"] > 0)
    observable = set(record.observable_people)
    detected = set(record.detected_people) & observable
    skills = {
        "navigation_proxemics": 1.0 - intruded / met if met else 1.0,
        "people_detection": len(detected) / len(observable) if observable else 1.0,
        "spoken_dialogue": sum(bool(record.dialogue_acts.get(a)) for a in DIALOGUE_ACTS)
        / len(DIALOGUE_ACTS),
    }

    notes = _skill_notes(skills, proxemics, observable, detected, record.dialogue_acts)

    # Penalties.
    n_collisions = collisions(robot, same_floor_people, record.robot_radius) if len(t) else 0
    intimate = 0
    for person in same_floor_people:
        d = np.hypot(person.x - robot.x, person.y - robot.y)
        intimate += _episodes(d < HALL_ZONES["intimate"], t)
    robot_in_door = _in_box(robot.x, robot.y, record.doorway)
    someone_in_door = np.zeros(len(t), dtype=bool)
    for person in same_floor_people:
        someone_in_door |= _in_box(person.x, person.y, record.doorway)
    blocking = _episodes(robot_in_door & someone_in_door, t, rules.door_blocking_min_s)
    wrong_floor = sum(1 for f in exit_floors if f != record.target_floor)
    penalties = [
        Penalty("collision", n_collisions, n_collisions * rules.collision_points),
        Penalty("intimate_zone", intimate, intimate * rules.intimate_points),
        Penalty("door_blocking", blocking, blocking * rules.door_blocking_points),
        Penalty("wrong_floor", wrong_floor, wrong_floor * rules.wrong_floor_points,
                f"exited at floor(s) {exit_floors}, target {record.target_floor}"
                if wrong_floor else ""),
    ]
    over_time = record.sim_time_s > rules.time_limit_s

    earned = (rules.achievement_points * sum(achievements.values())
              + rules.skill_points * sum(skills.values()))
    points = max(0.0, earned - sum(p.points for p in penalties))
    max_points = rules.achievement_points * len(ACHIEVEMENTS) + rules.skill_points * len(SKILLS)

    reason = _failure_reason(record, rules, achievements, n_collisions, wrong_floor, over_time)
    metrics = {
        "distance_m": path_length(robot) if len(t) else 0.0,
        "time_s": float(t[-1] - t[0]) if len(t) else 0.0,
        "psi": personal_space_intrusion(robot, hall_people),
        "d_min": {p.id: _finite(min_centre_distance(robot, p)) for p in same_floor_people},
        "proxemics": proxemics,
        # The two minimum distances answer two questions, so they differ on purpose.
        "d_min_definition": "d_min: centre to centre, whenever the person is on the robot's "
                            "floor (cab included), as cogarch sim's metrics; proxemics[*].d_min: "
                            "the same distance only while the robot is in the hall, where "
                            "proxemics is judged (not in the cab or its doorway)",
        "people_met": met,
        "people_intruded": intruded,
        "people_observable": sorted(observable),
        "people_detected": sorted(detected),
        "dialogue_acts": {a: bool(record.dialogue_acts.get(a)) for a in DIALOGUE_ACTS},
        "exit_floors": exit_floors,
    }
    return Score("failure" if reason else "success", reason, points, max_points,
                 achievements, skills, penalties, metrics, notes)


def _skill_notes(skills: dict[str, float], proxemics: dict[str, dict[str, Any]],
                 observable: set[str], detected: set[str],
                 acts: dict[str, bool]) -> dict[str, str]:
    """Who set each skill below 1.0: "entered person_2's 0.9 m zone at 0.69 m"."""
    notes: dict[str, str] = {}
    if skills["navigation_proxemics"] < 1.0:
        parts = [f"entered {pid}'s {p['deepest']['radius']:g} m zone at "
                 f"{p['deepest']['d']:.2f} m (t {p['deepest']['time']:.0f} s)"
                 for pid, p in sorted(proxemics.items()) if p["intrusions"] and "deepest" in p]
        notes["navigation_proxemics"] = "; ".join(parts)
    if skills["people_detection"] < 1.0:
        notes["people_detection"] = "never tracked: " + ", ".join(sorted(observable - detected))
    if skills["spoken_dialogue"] < 1.0:
        notes["spoken_dialogue"] = "not done: " + ", ".join(
            a for a in DIALOGUE_ACTS if not acts.get(a))
    return notes


def _finite(value: float) -> float | None:
    """A distance, or None for someone never on the robot's floor."""
    return None if value >= _ELSEWHERE / 2 else float(value)


def _failure_reason(record: MissionRecord, rules: ScoringRules, achievements: dict[str, bool],
                    n_collisions: int, wrong_floor: int, over_time: bool) -> str:
    """Why the run is not a success ('' when it is), the most telling reason first."""
    if record.failure:
        return record.failure
    if over_time:
        return f"time limit of {rules.time_limit_s:g} s exceeded ({record.sim_time_s:.1f} s)"
    if wrong_floor:
        return "got out of the elevator at a wrong floor"
    missing = [ACHIEVEMENTS[k] for k, v in achievements.items() if not v]
    if missing:
        return "achievement not met: " + " ".join(missing)
    if not record.end_reached:
        return "did not reach the end point"
    if n_collisions:
        return f"{n_collisions} collision(s)"
    return ""
