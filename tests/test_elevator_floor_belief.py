"""Deciding the floor from several sources that may be wrong."""

from __future__ import annotations

from cogarch.tier3_actions.elevator.floor_belief import FloorBelief


def test_one_answer_is_not_enough_while_others_can_be_asked() -> None:
    belief = FloorBelief(target=2)
    assert belief.decision(nobody_else=False) == "wait"
    belief.hear("a", 2, 0.95)
    assert belief.decision(nobody_else=False) == "ask"
    assert belief.decision(nobody_else=True) == "target"
    belief.hear("b", 2, 0.9)
    assert belief.decision(nobody_else=False) == "target"


def test_disagreement_asks_again_and_the_majority_wins() -> None:
    belief = FloorBelief(target=2)
    belief.hear("a", 2, 0.95)
    belief.hear("b", 3, 0.95)
    assert belief.decision(nobody_else=True) == "ask"
    belief.hear("c", 3, 0.9)
    assert belief.decision(nobody_else=False) == "other"
    assert belief.support()[2] == 3


def test_not_your_floor_counts_against_the_target() -> None:
    belief = FloorBelief(target=2)
    belief.hear("a", None, 0.85)
    belief.hear("b", 1, 0.95)
    assert belief.decision(nobody_else=False) == "other"


def test_a_floor_the_stops_rule_out_needs_more_than_one_word() -> None:
    belief = FloorBelief(target=2, ruled_out=frozenset({1}))
    belief.hear("a", 1, 0.95)
    belief.hear("b", 1, 0.95)
    assert belief.decision(nobody_else=False) == "ask"  # two, but both said the last stop
    assert belief.decision(nobody_else=True) == "other"  # nobody else: the best there is


def test_the_same_source_counts_once() -> None:
    belief = FloorBelief(target=2)
    belief.hear("a", 2, 0.95)
    belief.hear("a", 2, 0.95)
    assert belief.decision(nobody_else=False) == "ask"


def test_the_ride_clock_breaks_a_tie_between_two_people() -> None:
    belief = FloorBelief(target=2)
    belief.hear("a", 2, 0.95)
    belief.hear("b", 1, 0.95)
    assert belief.decision(nobody_else=True) == "ask"
    belief.ride({2}, from_boarding=True)  # two floors up from the ground floor
    assert belief.decision(nobody_else=True) == "target"


def test_the_ride_clock_alone_decides_when_nobody_answers() -> None:
    belief = FloorBelief(target=2)
    belief.ride({2}, from_boarding=True)
    assert belief.decision(nobody_else=False) == "ask"
    assert belief.decision(nobody_else=True) == "target"
    other = FloorBelief(target=2)
    other.ride({1, 3}, from_boarding=False)  # one floor from 2, up or down: not 2
    assert other.decision(nobody_else=True) == "other"
    unsure = FloorBelief(target=2)
    unsure.ride({2, 0}, from_boarding=False)  # up or down from 1: says nothing
    assert unsure.decision(nobody_else=True) == "wait"


def test_not_your_floor_after_naming_another_floor_keeps_that_floor() -> None:
    # Asked again, someone who said "ground floor" says "not yours yet": that agrees with
    # what they said, it must not take the floor away (the next stop's ride clock counts
    # from it; less helpful world, seed 47).
    belief = FloorBelief(target=2)
    belief.hear("a", 0, 0.9)
    belief.hear("a", None, 0.8)
    assert belief.votes["a"] == (0, 0.9)
    assert belief.decision(nobody_else=True) == "other" and belief.support()[2] == 0
    # Saying the robot's floor and then "not yours" is a change of mind: the last word.
    changed = FloorBelief(target=2)
    changed.hear("a", 2, 0.9)
    changed.hear("a", None, 0.8)
    assert changed.votes["a"] == (None, 0.8)
