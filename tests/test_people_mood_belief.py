"""Mood as a belief per track: gates, hysteresis, the 1-in-5 misread sequence, zone radius."""

from __future__ import annotations

import pytest

from cogarch.proxemics import PERSONAL_ZONE_RADIUS, zone_radius_of_belief
from cogarch.tier4_skills.people.mood_belief import (FACE_SCORE_KEY, FACE_SIZE_KEY, MoodBelief,
                                                     MoodFilter, MoodGates)
from cogarch.tier4_skills.people.observations import PersonObservation
from cogarch.tier4_skills.people.tracking import PeopleTracker


def reading(mood: str, p: float = 0.9) -> dict[str, float]:
    rest = (1 - p) / 2
    return {m: p if m == mood else rest for m in ("positive", "neutral", "negative")}


def test_one_misread_frame_in_five_keeps_the_mood_steady():
    belief, moods = MoodBelief(), []
    filt = MoodFilter()
    for k in range(100):
        # Every fifth frame the network reads the smiling person as negative, just as sure.
        filt.update(belief, reading("negative" if k % 5 == 4 else "positive"), 0.1 * k)
        moods.append(belief.mood)
    assert moods[0] == "neutral" and moods[1] == "positive"  # two 0.9 readings to adopt
    assert set(moods[1:]) == {"positive"}
    assert belief.confidence > 0.7


def test_a_real_change_is_adopted_after_four_consistent_frames():
    belief, filt = MoodBelief(), MoodFilter()
    for k in range(50):
        filt.update(belief, reading("positive"), 0.1 * k)
    changed_at = None
    for k in range(1, 20):
        filt.update(belief, reading("negative"), 5 + 0.1 * k)
        if belief.mood == "negative":
            changed_at = k
            break
    assert changed_at == 4  # the number stated in MoodFilter's docstring


def test_gates_turn_away_small_faces_unsure_faces_and_unsure_readings():
    filt = MoodFilter(MoodGates(min_face_px=40, min_face_score=0.3, min_model_confidence=0.6))
    belief = MoodBelief()
    # A noise image reads "happy 0.56": below the model-confidence gate.
    assert not filt.update(belief, {"positive": 0.56, "neutral": 0.3, "negative": 0.14}, 0.0)
    assert not filt.update(belief, reading("negative", 0.95), 0.1, face_size=20)
    assert not filt.update(belief, reading("negative", 0.95), 0.2, face_score=0.1)
    assert belief.mood == "neutral" and not belief.observed and belief.rejected == 3
    assert belief.confidence == 0.0
    assert filt.update(belief, reading("negative", 0.95), 0.3, face_size=80, face_score=0.8)
    assert belief.observed and belief.readings == 1


def test_tracker_reads_the_face_quality_the_pipeline_puts_in_extra():
    tracker = PeopleTracker()
    for k in range(5):
        tracker.update([PersonObservation((2.0, 0.0, 1.0), "map", 0.1 * k, mood="negative",
                                          mood_probabilities=reading("negative", 0.95),
                                          facing_robot=True,
                                          extra={FACE_SIZE_KEY: 12.0, FACE_SCORE_KEY: 0.9})],
                       0.1 * k)
    (track,) = tracker.tracks
    # A 12-pixel face is too small to read: the person stays neutral, unread.
    assert track.mood == "neutral" and track.mood_probabilities is None
    assert track.mood_seen_at is None and track.mood_belief.rejected == 5


def test_filter_parameters_and_moods_are_checked():
    with pytest.raises(ValueError, match="adopt"):
        MoodFilter(adopt=0.2)
    with pytest.raises(ValueError, match="not one of"):
        MoodFilter().update(MoodBelief(), {"happy": 1.0}, 0.0)


def test_zone_radius_of_a_belief_is_the_largest_of_the_likely_moods():
    assert zone_radius_of_belief(None) == PERSONAL_ZONE_RADIUS["neutral"]
    sure = {"positive": 0.9, "neutral": 0.06, "negative": 0.04}
    assert zone_radius_of_belief(sure) == PERSONAL_ZONE_RADIUS["positive"]
    unsure = {"positive": 0.55, "neutral": 0.05, "negative": 0.40}
    assert zone_radius_of_belief(unsure) == PERSONAL_ZONE_RADIUS["negative"]
    # A stricter level takes in more candidates, never a smaller zone.
    torn = {"positive": 0.7, "neutral": 0.25, "negative": 0.05}
    assert zone_radius_of_belief(torn, level=0.6) == PERSONAL_ZONE_RADIUS["positive"]
    assert zone_radius_of_belief(torn, level=0.9) == PERSONAL_ZONE_RADIUS["neutral"]
    with pytest.raises(ValueError, match="level"):
        zone_radius_of_belief(sure, level=0.0)


def test_elevator_detection_score_matches_tracks_to_people_one_to_one():
    from cogarch.elevator.scoring import match_one_to_one

    people = {"a": (0.0, 0.0), "b": (0.8, 0.0)}
    # One track between two people detects one of them (the closer), not both.
    assert match_one_to_one([(0.3, 0.0)], people, 0.6) == {"a"}
    assert match_one_to_one([(0.3, 0.0), (0.9, 0.0)], people, 0.6) == {"a", "b"}
    assert match_one_to_one([(5.0, 5.0)], people, 0.6) == set()
