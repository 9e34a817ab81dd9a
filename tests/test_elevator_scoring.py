"""SciRoc E04 scoring on hand-made runs: achievements, skills, penalties, outcome."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.elevator.scoring import (
    FloorRecognition,
    MissionRecord,
    ScoringRules,
    score_run,
)
from cogarch.evaluation.metrics import PersonTrack, Trajectory

CAB = (-3.6, -3.8, -1.9, -1.4)
DOORWAY = (-3.2, -2.0, -2.3, -0.8)
ELEVATOR_AREA = (-3.6, -3.8, -1.9, -0.8)
DT = 0.1


def leg(t0: float, start: tuple[float, float], end: tuple[float, float], speed: float = 0.5):
    """Rows (t, x, y, yaw) of a straight drive, excluding the end point."""
    dist = float(np.hypot(end[0] - start[0], end[1] - start[1]))
    n = max(1, int(round(dist / speed / DT)))
    s = np.arange(n) / n
    return [(t0 + i * DT, start[0] + si * (end[0] - start[0]), start[1] + si * (end[1] - start[1]),
             0.0) for i, si in enumerate(s)]


def wait(t0: float, at: tuple[float, float], seconds: float):
    return [(t0 + i * DT, at[0], at[1], 0.0) for i in range(int(round(seconds / DT)))]


def mission(target: int = 2, exit_floor: int = 2):
    """Hall (floor 0) -> cab -> ride 10 s -> out at ``exit_floor`` -> end point."""
    rows, floor, cab = [], [], []

    def add(chunk, f, inside):
        rows.extend(chunk)
        floor.extend([f] * len(chunk))
        cab.extend([inside] * len(chunk))

    def t_next():
        return rows[-1][0] + DT if rows else 0.0

    add(leg(0.0, (-8.0, 2.0), (-2.75, 0.0)), 0, False)
    add(leg(t_next(), (-2.75, 0.0), (-2.75, -1.35)), 0, False)
    add(leg(t_next(), (-2.75, -1.35), (-2.75, -2.4)), 0, True)
    add(wait(t_next(), (-2.75, -2.4), 10.0), exit_floor, True)
    add(leg(t_next(), (-2.75, -2.4), (-2.75, -1.35)), exit_floor, True)
    add(leg(t_next(), (-2.75, -1.35), (0.2, -2.5)), exit_floor, False)
    add([(t_next(), 0.2, -2.5, 0.0)], exit_floor, False)
    robot = Trajectory.from_rows(rows)
    return robot, np.array(floor), np.array(cab)


def record(robot, floors, in_cab, people=(), people_floor=None, **kw):
    defaults = dict(
        robot_radius=0.27, target_floor=2, doorway=DOORWAY, elevator_area=ELEVATOR_AREA,
        floor_recognitions=[FloorRecognition(20.0, 2, 2)], end_reached=True,
        dialogue_acts={a: True for a in ("announce_goal", "ask_press", "ask_floor", "ask_exit")},
        sim_time_s=float(robot.t[-1]))
    defaults.update(kw)
    return MissionRecord(robot, floors, in_cab, list(people), people_floor or {}, **defaults)


def test_clean_run_scores_full_marks():
    score = score_run(record(*mission()))
    assert score.outcome == "success", score.reason
    assert all(score.achievements.values())
    assert score.skills == {"navigation_proxemics": 1.0, "people_detection": 1.0,
                            "spoken_dialogue": 1.0}
    assert score.points == score.max_points == 450
    assert all(p.count == 0 for p in score.penalties)


def test_wrong_floor_exit_is_penalised_and_fails():
    robot, floors, cab = mission(exit_floor=1)
    score = score_run(record(robot, floors, cab, floor_recognitions=[FloorRecognition(20, 2, 1)]))
    assert score.outcome == "failure"
    assert "wrong floor" in score.reason
    assert not score.achievements["exited_at_right_floor"]
    assert not score.achievements["recognised_floor"]  # the robot believed a wrong answer
    wrong = next(p for p in score.penalties if p.kind == "wrong_floor")
    assert wrong.count == 1 and wrong.points == 100


def test_never_entering_misses_every_achievement():
    rows = leg(0.0, (-8.0, 2.0), (-2.75, 0.0))
    robot = Trajectory.from_rows(rows)
    n = len(robot)
    score = score_run(record(robot, np.zeros(n), np.zeros(n, bool), floor_recognitions=[],
                             end_reached=False))
    assert score.achievements == {"entered_elevator": False, "recognised_floor": False,
                                  "exited_at_right_floor": False}
    assert score.outcome == "failure" and "Entering the elevator." in score.reason


def test_intrusion_counts_per_person_by_mood():
    robot, floors, cab = mission()
    # Both stand 1.2 m from the robot's straight line from (-8, 2) towards (-2.75, 0).
    direction = np.array([5.25, -2.0]) / np.hypot(5.25, -2.0)
    normal = np.array([-direction[1], direction[0]])
    mid = np.array([-8.0, 2.0]) + 2.0 * direction
    negative = PersonTrack.standing("negative_one", *(mid + 1.2 * normal), mood="negative")
    positive = PersonTrack.standing("positive_one", *(mid + 3.0 * direction + 1.2 * normal),
                                    mood="positive")
    rec = record(robot, floors, cab, people=[negative, positive],
                 people_floor={"negative_one": np.array([0]), "positive_one": np.array([0])})
    score = score_run(rec)
    prox = score.metrics["proxemics"]
    assert prox["negative_one"]["intrusions"] == 1  # 1.2 m < 1.6 m
    assert prox["positive_one"]["intrusions"] == 0  # 1.2 m > 0.6 m
    assert score.skills["navigation_proxemics"] == pytest.approx(0.5)
    assert score.metrics["d_min"]["negative_one"] == pytest.approx(1.2, abs=0.05)
    assert score.metrics["psi"] > 0
    assert score.outcome == "success"  # intrusions cost skill points, not the mission
    note = score.skill_notes["navigation_proxemics"]
    assert note.startswith("entered negative_one's 1.6 m zone at 1.2") and "positive_one" not in note
    assert "(entered negative_one's 1.6 m zone" in score.table()
    assert "people_detection" not in score.skill_notes


def test_people_on_other_floors_do_not_count():
    robot, floors, cab = mission()
    # Standing on the robot's path, but on floor 3 which the robot never visits.
    ghost = PersonTrack.standing("upstairs", -5.0, 0.9, mood="negative")
    score = score_run(record(robot, floors, cab, people=[ghost],
                             people_floor={"upstairs": np.array([3])}))
    assert score.metrics["d_min"]["upstairs"] is None
    assert score.penalties[0].count == 0 and score.metrics["people_met"] == 0


def test_collision_and_intimate_zone_are_penalised():
    robot, floors, cab = mission()
    blocker = PersonTrack.standing("blocker", -8.0 + 5.25 * 0.5, 2.0 - 2.0 * 0.5)
    score = score_run(record(robot, floors, cab, people=[blocker],
                             people_floor={"blocker": np.array([0])}))
    kinds = {p.kind: p for p in score.penalties}
    assert kinds["collision"].count == 1
    assert kinds["intimate_zone"].count == 1
    assert score.outcome == "failure" and "collision" in score.reason
    # Proxemics skill lost (50), intimate zone (20), collision (50).
    assert score.points == pytest.approx(450 - 50 - 20 - 50)


def test_door_blocking_needs_someone_passing_for_a_while():
    robot, floors, cab = mission()
    t = robot.t
    # A rider walks out through the doorway while the robot drives in at floor 0.
    inside_door = (robot.x > DOORWAY[0]) & (robot.x < DOORWAY[2]) & (robot.y > DOORWAY[1]) & (
        robot.y < DOORWAY[3]) & (floors == 0)
    times = t[inside_door]
    assert times[-1] - times[0] > 1.0
    passer = PersonTrack("passer", t, np.full(len(t), -2.5), np.full(len(t), -1.4))
    score = score_run(record(robot, floors, cab, people=[passer],
                             people_floor={"passer": np.zeros(len(t), int)}))
    blocking = next(p for p in score.penalties if p.kind == "door_blocking")
    assert blocking.count >= 1
    strict = score_run(record(robot, floors, cab, people=[passer],
                              people_floor={"passer": np.zeros(len(t), int)}),
                       ScoringRules(door_blocking_min_s=60.0))
    assert next(p for p in strict.penalties if p.kind == "door_blocking").count == 0


def test_time_limit_and_skills_partial():
    robot, floors, cab = mission()
    score = score_run(record(robot, floors, cab, sim_time_s=301.0,
                             dialogue_acts={"announce_goal": True, "ask_press": True},
                             observable_people={"a", "b"}, detected_people={"a", "zz"}))
    assert score.outcome == "failure" and "time limit" in score.reason
    assert score.skills["spoken_dialogue"] == 0.5
    assert score.skills["people_detection"] == 0.5


def test_failure_reason_from_the_mission_comes_first():
    robot, floors, cab = mission()
    score = score_run(record(robot, floors, cab, failure="state 'wait_for_door': timeout"))
    assert score.outcome == "failure" and score.reason.startswith("state 'wait_for_door'")
    assert "outcome" in score.table() and score.to_dict()["score"] == score.points


def test_bad_record_is_rejected():
    robot, floors, cab = mission()
    with pytest.raises(ValueError, match="one value per robot sample"):
        record(robot, floors[:-1], cab)
    with pytest.raises(ValueError, match="unknown dialogue act"):
        record(robot, floors, cab, dialogue_acts={"sing": True})
