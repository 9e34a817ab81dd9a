"""People tracker and people detector skill on hand-made observation sequences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.runtime import COMPONENTS, Runtime
from cogarch.observations import PersonObservation
from cogarch.tier4_skills.people.skill import PeopleDetectorSkill
from cogarch.tier4_skills.people.tracking import PeopleTracker


def seen(x: float, y: float, t: float, mood: str | None = None, frame: str = "map",
         probabilities: dict[str, float] | None = None) -> PersonObservation:
    return PersonObservation(position=(x, y, 1.0), frame=frame, stamp=t, confidence=0.8,
                             mood=mood, mood_probabilities=probabilities,
                             facing_robot=mood is not None)


def test_ids_stay_with_two_people_walking_past_each_other_closely():
    tracker = PeopleTracker()
    # A walks +x at 1 m/s along y=0.6, B walks -x along y=0; they pass at t=1. The order of
    # the observations alternates so that only positions can tell who is who.
    for k in range(21):
        t = k * 0.1
        tracker.update([seen(-1 + t, 0.6, t), seen(1 - t, 0.0, t)][:: -1 if k % 2 else 1], t)
    a, b = sorted(tracker.tracks, key=lambda tr: tr.id)
    assert [a.id, b.id] == ["person_1", "person_2"]
    assert a.position[0] == pytest.approx(1.0, abs=0.05) and a.position[1] == pytest.approx(0.6)
    assert b.position[0] == pytest.approx(-1.0, abs=0.05)
    assert a.velocity[0] == pytest.approx(1.0, abs=0.05)
    assert b.velocity[0] == pytest.approx(-1.0, abs=0.05)
    assert a.heading == pytest.approx(0.0, abs=0.05)
    assert abs(b.heading) == pytest.approx(math.pi, abs=0.05)


def test_person_without_a_face_is_neutral_then_keeps_the_last_mood_seen():
    tracker = PeopleTracker()
    tracker.update([seen(2, 0, 0.0)], 0.0)
    (track,) = tracker.tracks
    assert track.mood == "neutral" and track.mood_probabilities is None
    assert track.mood_confidence == 0.0
    reading = {"positive": 0.1, "neutral": 0.2, "negative": 0.7}
    for k in (1, 2, 3):
        tracker.update([seen(2, 0, 0.1 * k, mood="negative", probabilities=reading)], 0.1 * k)
    tracker.update([seen(2, 0, 0.4)], 0.4)  # turned away: no face
    (track,) = tracker.tracks
    assert track.mood == "negative"
    probabilities = track.mood_probabilities
    assert max(probabilities, key=probabilities.get) == "negative"
    assert sum(probabilities.values()) == pytest.approx(1.0)
    assert track.mood_confidence == pytest.approx(probabilities["negative"])
    assert track.mood_seen_at == pytest.approx(0.3) and track.last_seen == 0.4
    # One sure reading of another mood is not enough to change it; a few are.
    tracker.update([seen(2, 0, 0.5, mood="positive")], 0.5)
    assert tracker.tracks[0].mood == "negative"
    for k in range(6, 10):
        tracker.update([seen(2, 0, 0.1 * k, mood="positive")], 0.1 * k)
    assert tracker.tracks[0].mood == "positive"


def test_stale_track_is_dropped_and_a_newcomer_gets_a_new_id():
    tracker = PeopleTracker(timeout=1.0)
    tracker.update([seen(0, 0, 0.0)], 0.0)
    tracker.update([], 0.9)
    assert [t.id for t in tracker.tracks] == ["person_1"] and tracker.dropped == []
    tracker.update([], 1.1)
    assert tracker.tracks == [] and tracker.dropped == ["person_1"]
    tracker.update([seen(0, 0, 1.2)], 1.2)
    assert [t.id for t in tracker.tracks] == ["person_2"]


def test_far_observation_starts_a_new_track_instead_of_jumping():
    tracker = PeopleTracker(gate_distance=1.0)
    tracker.update([seen(0, 0, 0.0)], 0.0)
    tracker.update([seen(3, 0, 0.1)], 0.1)
    assert sorted(t.id for t in tracker.tracks) == ["person_1", "person_2"]
    assert tracker.track("person_1").position[:2] == (0.0, 0.0)


def test_coasting_track_is_found_again_after_a_missed_frame():
    tracker = PeopleTracker()
    for k in range(5):
        tracker.update([seen(0.1 * k, 0, 0.1 * k)], 0.1 * k)
    tracker.update([], 0.5)
    tracker.update([], 0.6)
    tracker.update([seen(0.7, 0, 0.7)], 0.7)
    assert [t.id for t in tracker.tracks] == ["person_1"]


def test_observations_in_robot_frame_are_transformed_with_the_graph():
    graph = KnowledgeGraph()
    graph.set_transform("map", "odom", Transform.from_2d(1.0, 0.0, 0.0))
    graph.set_transform("odom", "base_link", Transform.from_2d(0.0, 2.0, math.pi / 2))
    tracker = PeopleTracker()
    tracker.update([seen(1.0, 0.0, 0.0, frame="base_link")], 0.0, graph=graph)
    (track,) = tracker.tracks
    assert track.position[0] == pytest.approx(1.0) and track.position[1] == pytest.approx(3.0)
    with pytest.raises(ValueError, match="base_link"):
        PeopleTracker().update([seen(1, 0, 0, frame="base_link")], 0.0)


def test_invalid_parameters_and_moods_are_refused():
    with pytest.raises(ValueError, match="timeout"):
        PeopleTracker(timeout=0)
    with pytest.raises(ValueError, match="happy"):
        PeopleTracker().update([seen(0, 0, 0, mood="happy")], 0.0)


class ScriptedRobot:
    """A robot whose people sensor replays a fixed list of frames, one per call."""

    base_frame = "base_link"
    radius = 0.3

    def __init__(self, frames: list[list[PersonObservation]]) -> None:
        self.frames = frames
        self.calls = 0

    def people_observations(self) -> list[PersonObservation]:
        frame = self.frames[self.calls] if self.calls < len(self.frames) else []
        self.calls += 1
        return frame


def make_runtime(frames: list[list[PersonObservation]], **options) -> Runtime:
    runtime = Runtime(robot=ScriptedRobot(frames))
    runtime.graph.set_transform("map", "odom", Transform.from_2d(0.0, 0.0, 0.0))
    runtime.graph.set_transform("odom", "base_link", Transform.from_2d(5.0, 0.0, math.pi))
    runtime.add(PeopleDetectorSkill(**options))
    return runtime


def test_skill_writes_person_nodes_with_pose_mood_and_velocity():
    # At 10 Hz the skill ticks at t = 0, 0.1, ...; the person starts 2 m ahead of the robot,
    # which faces -x from (5, 0), and walks away from it along the map's -x axis for 3 s.
    frames = [[seen(2.0 + 0.1 * k, 0.0, round(0.1 * k, 10), frame="base_link",
                    mood="positive" if k == 2 else None)] for k in range(31)]
    runtime = make_runtime(frames)
    runtime.activate("people_detector")
    runtime.run(duration=3.05)
    graph = runtime.graph
    assert graph.nodes("person") == ["person_1"]
    node = graph.node("person_1")
    assert node["mood"] == "positive" and node["mood_observed"] is True
    # One sure reading (the simulator's kind) is adopted, with the belief's confidence.
    assert node["mood_probabilities"]["positive"] == pytest.approx(2 / 3)
    assert node["mood_confidence"] == pytest.approx(2 / 3)
    assert node["confidence"] == pytest.approx(0.8)
    assert node["last_seen"] == pytest.approx(3.0)
    assert node["velocity"][0] == pytest.approx(-1.0, abs=0.05)
    assert node["velocity"][1] == pytest.approx(0.0, abs=1e-9)
    x, y, yaw = graph.pose2d("person_1")
    assert x == pytest.approx(5.0 - 5.0, abs=0.05) and y == pytest.approx(0.0, abs=1e-9)
    assert abs(yaw) == pytest.approx(math.pi, abs=0.05)  # walking towards -x


def test_a_still_person_seen_with_noise_does_not_seem_to_walk():
    rng = np.random.default_rng(7)
    tracker = PeopleTracker()
    speeds = []
    for k in range(100):
        t = k * 0.1
        tracker.update([seen(3 + rng.normal(0, 0.05), 1 + rng.normal(0, 0.05), t)], t)
        speeds.append(tracker.tracks[0].speed)
    assert len(tracker.tracks) == 1
    assert np.mean(speeds) < 0.12 and max(speeds) < tracker.walking_speed + 0.1


def test_skill_neutral_default_and_removal_of_stale_people():
    frames = [[seen(2.0, 0.0, 0.0, frame="base_link")]]
    runtime = make_runtime(frames, timeout=0.5)
    runtime.activate("people_detector")
    runtime.run(duration=0.05)
    node = runtime.graph.node("person_1")
    assert node["mood"] == "neutral" and node["mood_probabilities"] is None
    assert node["mood_observed"] is False
    runtime.run(duration=0.5)
    assert "person_1" in runtime.graph
    runtime.run(duration=0.1)
    assert runtime.graph.nodes("person") == []
    assert "person_1" not in runtime.graph


def test_deactivating_the_skill_removes_its_people():
    runtime = make_runtime([[seen(1.0, 0.0, 0.0, frame="base_link")]])
    runtime.activate("people_detector")
    runtime.run(duration=0.05)
    assert runtime.graph.nodes("person") == ["person_1"]
    runtime.deactivate("people_detector")
    assert runtime.graph.nodes("person") == []


def test_skill_without_robot_fails_with_a_clear_reason():
    runtime = Runtime()
    runtime.add(PeopleDetectorSkill())
    runtime.activate("people_detector")
    component = runtime.component("people_detector")
    assert component.failed and "robot adapter" in component.failure_reason


def test_skill_is_a_builtin_component():
    assert COMPONENTS.resolve("people_detector") is PeopleDetectorSkill
