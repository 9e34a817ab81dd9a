"""The people tracker forgets only people it should see: field of view, occlusion, drift, gate."""

from __future__ import annotations

import math

import pytest

from cogarch.knowledge_graph.transforms import Transform
from cogarch.runtime import Runtime
from cogarch.tier4_skills.people.field_of_view import SensorView
from cogarch.observations import PersonObservation
from cogarch.tier4_skills.people.projection import CameraIntrinsics
from cogarch.tier4_skills.people.skill import PeopleDetectorSkill
from cogarch.tier4_skills.people.tracking import PeopleTracker

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"
FACING_X = (0.0, 0.0, 0.0)          # the robot at the origin looking along +x
FACING_BACK = (0.0, 0.0, math.pi)   # ... and looking the other way


def seen(x: float, y: float, t: float, mood: str | None = None) -> PersonObservation:
    return PersonObservation(position=(x, y, 1.0), frame="map", stamp=t, confidence=0.8,
                             mood=mood, facing_robot=mood is not None)


def run(tracker: PeopleTracker, t0: float, t1: float, pose, frame=lambda t: []) -> None:
    """Update at 10 Hz over [t0, t1) with the sensor at ``pose`` and ``frame(t)`` observations."""
    for k in range(round((t1 - t0) * 10)):
        t = round(t0 + 0.1 * k, 6)
        tracker.update(frame(t), t, sensor_pose=pose)


def test_view_contains_points_well_inside_the_cone_only():
    view = SensorView(fov=math.radians(58), range_min=0.3, range_max=6.0, margin=0.2)
    assert view.contains(FACING_X, (3.0, 0.0))
    assert not view.contains(FACING_BACK, (3.0, 0.0))
    assert not view.contains(FACING_X, (3.0, 3.0 * math.tan(math.radians(29))))  # on the edge
    assert view.contains(FACING_X, (3.0, 3.0 * math.tan(math.radians(29)) - 0.3))
    assert not view.contains(FACING_X, (5.9, 0.0))   # within the margin of the range
    assert not view.contains(FACING_X, (0.4, 0.0))   # too close to see whole
    assert view.contains((1.0, 1.0, math.pi / 2), (1.0, 4.0))
    with pytest.raises(ValueError, match="range_min < range_max"):
        SensorView(range_min=3.0, range_max=2.0)


def test_view_from_camera_intrinsics():
    # A 640-pixel-wide Xtion-like camera: fx = 320 / tan(29 deg) gives 58 degrees.
    fx = 320 / math.tan(math.radians(29))
    view = SensorView.from_intrinsics(CameraIntrinsics(fx, fx, 319.5, 239.5), 640,
                                      range_max=5.0, frame="xtion_link")
    assert math.degrees(view.fov) == pytest.approx(58.0, abs=0.01)
    assert (view.range_max, view.frame) == (5.0, "xtion_link")
    # An off-centre principal point: the narrower side sets the symmetric cone.
    off = SensorView.from_intrinsics(CameraIntrinsics(fx, fx, 219.5, 239.5), 640)
    assert off.fov < view.fov


def test_person_leaving_the_field_of_view_is_kept_then_forgotten_when_missed_in_view():
    tracker = PeopleTracker(view=SensorView())
    run(tracker, 0.0, 1.0, FACING_X, lambda t: [seen(3.0, 0.0, t, "negative")])
    (track,) = tracker.tracks
    run(tracker, 1.0, 21.0, FACING_BACK)  # turned away for 20 s: out of view, kept
    assert [t.id for t in tracker.tracks] == [track.id]
    assert track.mood == "negative" and track.missed == 0.0
    run(tracker, 21.0, 22.9, FACING_X)  # looking again, nobody there: missed < 2 s, kept
    assert tracker.tracks
    run(tracker, 22.9, 23.3, FACING_X)
    assert tracker.tracks == [] and track.missed > 2.0


def test_person_inside_the_view_but_not_detected_is_dropped_after_the_timeout():
    tracker = PeopleTracker(view=SensorView(), timeout=2.0)
    run(tracker, 0.0, 0.5, FACING_X, lambda t: [seen(3.0, 0.5, t)])
    run(tracker, 0.5, 2.4, FACING_X)
    assert len(tracker.tracks) == 1  # 1.9 s missed
    run(tracker, 2.4, 2.7, FACING_X)
    assert tracker.tracks == []


def test_out_of_view_timeout_bounds_how_long_an_unseen_person_is_remembered():
    tracker = PeopleTracker(view=SensorView(), out_of_view_timeout=5.0)
    run(tracker, 0.0, 0.5, FACING_X, lambda t: [seen(3.0, 0.0, t)])
    run(tracker, 0.5, 5.0, FACING_BACK)
    assert tracker.tracks
    run(tracker, 5.0, 5.7, FACING_BACK)
    assert tracker.tracks == []


def test_without_a_view_every_unseen_frame_is_a_miss():
    tracker = PeopleTracker()
    run(tracker, 0.0, 0.5, FACING_X, lambda t: [seen(3.0, 0.0, t)])
    run(tracker, 0.5, 2.7, FACING_BACK)
    assert tracker.tracks == []


def test_person_hidden_behind_someone_seen_is_not_missed():
    tracker = PeopleTracker(view=SensorView())
    both = lambda t: [seen(2.0, 0.0, t), seen(4.0, 0.1, t)]  # noqa: E731
    run(tracker, 0.0, 0.5, FACING_X, both)
    front_only = lambda t: [seen(2.0, 0.0, t)]  # noqa: E731 - the far one is behind
    run(tracker, 0.5, 5.0, FACING_X, front_only)
    assert len(tracker.tracks) == 2
    off_line = PeopleTracker(view=SensorView())
    run(off_line, 0.0, 0.5, FACING_X, lambda t: [seen(2.0, -0.8, t), seen(4.0, 0.8, t)])
    run(off_line, 0.5, 5.0, FACING_X, lambda t: [seen(2.0, -0.8, t)])
    assert len(off_line.tracks) == 1  # nobody on its line of sight: it was missed


def test_unseen_walker_slows_to_a_stop_instead_of_drifting_away():
    tracker = PeopleTracker(view=SensorView(), velocity_hold=0.5, velocity_decay=1.0,
                            walker_out_of_view_timeout=30.0)
    walk = lambda t: [seen(2.0, -1.0 + 0.5 * t, t)]  # noqa: E731 - 0.5 m/s along +y
    run(tracker, 0.0, 3.0, FACING_X, walk)
    (track,) = tracker.tracks
    assert track.velocity[1] == pytest.approx(0.5, abs=0.1)
    last_y = track.position[1]
    run(tracker, 3.0, 25.0, FACING_BACK)  # out of view for 22 s
    assert tracker.tracks == [track]
    x, y, _ = track.predicted(25.0)
    # At most speed x (hold + decay) = 0.75 m on; constant velocity would have gone 11 m.
    assert 0.3 < y - last_y <= track.speed * 1.5 + 1e-9
    assert math.hypot(*track.velocity_at(25.0)) < 1e-6
    # Within velocity_hold of the last sighting it still walks on at full speed.
    held = track.last_seen + 0.4
    assert track.predicted(held)[1] == pytest.approx(last_y + track.velocity[1] * 0.4)


def test_a_walker_out_of_view_is_remembered_for_less_time_than_a_standing_person():
    tracker = PeopleTracker(view=SensorView(), out_of_view_timeout=30.0,
                            walker_out_of_view_timeout=4.0)
    people = lambda t: [seen(2.0, -1.0 + 0.5 * t, t), seen(4.0, 0.0, t)]  # noqa: E731
    run(tracker, 0.0, 3.0, FACING_X, people)
    walker, stander = tracker.tracks
    assert walker.speed > 0.4 and stander.speed < 0.1
    run(tracker, 3.0, 6.8, FACING_BACK)
    assert tracker.tracks == [walker, stander]
    run(tracker, 6.8, 7.3, FACING_BACK)
    assert tracker.tracks == [stander]


def test_two_people_near_each_other_keep_their_moods_through_a_look_away():
    tracker = PeopleTracker(view=SensorView())
    faces = lambda t: [seen(3.0, 0.0, t, "negative"), seen(3.0, 1.0, t, "positive")]  # noqa: E731
    run(tracker, 0.0, 1.0, FACING_X, faces)
    ids = {t.mood: t.id for t in tracker.tracks}
    run(tracker, 1.0, 16.0, FACING_BACK)
    # Seen again, now turned away (no faces), the observations in the other order.
    backs = lambda t: [seen(3.05, 0.95, t), seen(2.95, 0.05, t)]  # noqa: E731
    run(tracker, 16.0, 17.0, FACING_X, backs)
    assert {t.mood: t.id for t in tracker.tracks} == ids
    by_id = {t.id: t for t in tracker.tracks}
    assert by_id[ids["negative"]].position[1] == pytest.approx(0.05, abs=0.05)
    assert by_id[ids["positive"]].position[1] == pytest.approx(0.95, abs=0.05)


def test_a_remembered_negative_person_does_not_take_over_a_newcomer():
    tracker = PeopleTracker(view=SensorView(), gate_distance=1.0, gate_growth=0.5, max_gate=1.5)
    run(tracker, 0.0, 1.0, FACING_BACK, lambda t: [seen(-3.0, 0.0, t, "negative")])
    (negative,) = tracker.tracks
    assert tracker.gate(negative, 30.0) == 1.5  # 1 + 0.5 x 29 s without the cap
    # 20 s later somebody without a face in view comes to 2 m from where they were.
    run(tracker, 1.0, 21.0, FACING_X)
    run(tracker, 21.0, 21.5, FACING_BACK, lambda t: [seen(-3.0, 2.0, t)])
    newcomer = [t for t in tracker.tracks if t.id != negative.id]
    assert len(newcomer) == 1 and newcomer[0].mood == "neutral"
    assert negative.position == pytest.approx((-3.0, 0.0, 1.0), abs=0.1)


class TurningRobot:
    """A robot standing at the origin whose camera replays frames and turns on a schedule."""

    base_frame = "base_link"
    radius = 0.3

    def __init__(self, frames, people_sensor_view: SensorView | None = None) -> None:
        self.frames = frames
        self.calls = 0
        if people_sensor_view is not None:
            self.people_sensor_view = people_sensor_view

    def people_observations(self) -> list[PersonObservation]:
        frame = self.frames[self.calls] if self.calls < len(self.frames) else []
        self.calls += 1
        return frame


def test_skill_keeps_a_person_the_robot_turned_away_from_and_publishes_the_decayed_velocity():
    frames = [[seen(3.0, -1.0 + 0.05 * k, 0.1 * k)] for k in range(30)]
    robot = TurningRobot(frames, people_sensor_view=SensorView(fov=math.radians(58)))
    runtime = Runtime(robot=robot)
    runtime.graph.set_transform("map", "odom", Transform.from_2d(0.0, 0.0, 0.0))
    runtime.graph.set_transform("odom", "base_link", Transform.from_2d(0.0, 0.0, 0.0))
    skill = PeopleDetectorSkill(walker_out_of_view_timeout=30.0)
    runtime.add(skill)
    runtime.activate("people_detector")
    runtime.run(duration=3.0)
    assert skill.sensor_view is robot.people_sensor_view
    (person,) = runtime.graph.nodes("person")
    assert runtime.graph.node(person)["velocity"][1] == pytest.approx(0.5, abs=0.15)
    runtime.graph.set_transform("odom", "base_link", Transform.from_2d(0.0, 0.0, math.pi))
    runtime.run(duration=10.0)
    assert runtime.graph.nodes("person") == [person]
    assert math.hypot(*runtime.graph.node(person)["velocity"]) < 0.01
    runtime.graph.set_transform("odom", "base_link", Transform.from_2d(0.0, 0.0, 0.0))
    runtime.run(duration=2.5)
    assert runtime.graph.nodes("person") == []


def test_skill_takes_the_simulated_sensor_view_and_view_options():
    from cogarch.sim.adapter import make_sim_runtime
    from cogarch.sim.scenario import load_scenario

    scenario = load_scenario(EXAMPLES / "paper_experiments" / "exp2_three_moods.yaml")
    runtime, _ = make_sim_runtime(scenario, seed=0)
    skill = PeopleDetectorSkill(range_max=4.0)
    runtime.add(skill)
    runtime.activate("people_detector")
    assert skill.sensor_view.fov == pytest.approx(scenario.people_sensor.fov)
    assert skill.sensor_view.range_max == 4.0
    assert skill.sensor_view.frame == "base_link"
    with pytest.raises(ValueError, match="fov"):
        PeopleDetectorSkill(fov_deg=0)
    with pytest.raises(ValueError, match="max_gate"):
        PeopleTracker(max_gate=0.5)


def test_people_remembered_out_of_view_are_dropped_when_the_robot_changes_floor():
    """The robot's belief of where it is (its graph node's ``place``), not the adapter's
    ground truth: a simulated robot's ``floor`` is ignored."""
    frames = [[seen(3.0, 0.0, 0.1 * k), seen(-3.0, 0.0, 0.1 * k)] for k in range(10)]
    frames += [[seen(3.0, 0.0, 0.1 * k)] for k in range(10, 60)]  # ahead: still seen
    robot = TurningRobot(frames, people_sensor_view=SensorView())
    runtime = Runtime(robot=robot)
    runtime.graph.add_node("tiago", "robot", place="floor 0")
    runtime.graph.set_transform("map", "odom", Transform.from_2d(0.0, 0.0, 0.0))
    runtime.graph.set_transform("odom", "base_link", Transform.from_2d(0.0, 0.0, 0.0))
    runtime.add(PeopleDetectorSkill())
    runtime.activate("people_detector")
    runtime.run(duration=1.0)
    ahead, behind = sorted(runtime.graph.nodes("person"))  # seen at (3, 0) and (-3, 0)
    runtime.run(duration=3.0)  # the one behind is out of view, kept
    assert sorted(runtime.graph.nodes("person")) == [ahead, behind]
    robot.floor = 1  # the truth changes, the belief not yet: nothing is dropped
    runtime.run(duration=0.2)
    assert sorted(runtime.graph.nodes("person")) == [ahead, behind]
    runtime.graph.update_node("tiago", place="floor 1")
    runtime.run(duration=0.2)
    assert runtime.graph.nodes("person") == [ahead]  # seen: in view, so it stays
