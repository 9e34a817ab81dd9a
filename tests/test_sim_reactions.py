"""People react to the robot as documented when it comes within their trigger distance."""

from __future__ import annotations

import math

import pytest

from cogarch.errors import ConfigError
from cogarch.sim.reactions import MOOD_REACTION, ReactionParams
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World

# The robot drives along y = 3 towards a person standing at x = 6, facing it.
ROOM = """
map:
  rooms: [[0, 0, 12, 6]]
robot:
  start: [{start}, 3.0, 0.0]
  max_linear_speed: 0.3
{extra}
people:
  - {{id: p, position: [6.0, {y}, 3.1416], mood: {mood}{person}}}
"""


def world(reaction: str | None = None, mood: str = "neutral", start: float = 2.0, y: float = 3.0,
          extra: str = "", params: str = "") -> World:
    person = f", reaction: {reaction}" if reaction else ""
    if params:
        person += f", reaction_params: {{{params}}}"
    return World.from_scenario(parse_scenario(ROOM.format(start=start, y=y, mood=mood,
                                                          person=person, extra=extra)))


def drive(w: World, seconds: float, speed: float = 0.3, dt: float = 0.05,
          stop_at: float | None = None) -> list[float]:
    """Drive straight at ``speed``; the robot-person distance per step."""
    out = []
    for _ in range(int(round(seconds / dt))):
        p = w.people[0]
        d = math.hypot(p.x - w.robot.x, p.y - w.robot.y)
        go = speed if stop_at is None or w.robot.x < stop_at else 0.0
        w.robot.command(go, 0.0)
        w.step(dt)
        out.append(d)
    return out


def test_a_regular_person_stands_their_ground_and_nothing_is_logged() -> None:
    w = world()
    drive(w, 8.0, stop_at=4.5)
    p = w.people[0]
    assert math.hypot(p.x - 6.0, p.y - 3.0) < 0.2 and not w.reaction_events


def test_a_scared_person_steps_back_from_the_robot_and_stays_away() -> None:
    w = world("scared")
    drive(w, 14.0, stop_at=4.5)                         # robot stops 1.5 m short of them
    p = w.people[0]
    assert [e.reaction for e in w.reaction_events] == ["scared"]
    assert w.reaction_events[0].distance <= ReactionParams().trigger_distance + 0.02
    assert p.x > 6.3                                     # backed away, along the robot's line
    assert math.hypot(p.x - w.robot.x, p.y - w.robot.y) >= ReactionParams().retreat_distance - 0.1
    assert abs(math.remainder(p.yaw - math.pi, 2 * math.pi)) < 0.3   # still facing the robot


def test_a_curious_person_comes_up_and_stops_at_a_social_distance_then_leaves() -> None:
    w = world("curious", start=2.5, params="trigger_distance: 3.6, duration: 8.0")
    near = drive(w, 8.0, stop_at=2.6)                    # robot waits 3.4 m away
    p = w.people[0]
    gap = math.hypot(p.x - w.robot.x, p.y - w.robot.y)
    assert w.reaction_events[0].reaction == "curious"
    assert abs(gap - ReactionParams().approach_distance) < 0.15
    assert min(near) > ReactionParams().approach_distance - 0.15     # never closer
    drive(w, 12.0, speed=0.0)                            # interest fades: back to their spot
    assert p.x > 5.5


def test_a_threatening_person_steps_into_the_robots_way() -> None:
    # They stand 1 m to the side of the robot's line; when it comes near they block it.
    w = world("threatening", y=4.0, params="trigger_distance: 2.5, duration: 20")
    drive(w, 12.0, stop_at=4.0)
    p = w.people[0]
    assert w.reaction_events[0].reaction == "threatening"
    ahead = p.x - w.robot.x
    assert abs(p.y - 3.0) < 0.3 and 0.5 < ahead < 1.3     # in front of the robot, on its line


def test_a_surprised_person_stops_and_stares_while_walking() -> None:
    w = World.from_scenario(parse_scenario(ROOM.format(
        start=2.0, y=3.0, mood="neutral", extra="",
        person=", waypoints: [[6, 0.5], [6, 5.5]], speed: 0.6, reaction: surprised, "
               "reaction_params: {trigger_distance: 5.0, duration: 3.0}")))
    w.step(0.05)
    p = w.people[0]
    stood = []
    for _ in range(40):                                  # 2 s: within the 3 s stare
        w.robot.command(0.0, 0.0)
        w.step(0.05)
        stood.append(p.speed_now)
    assert w.reaction_events[0].reaction == "surprised"
    assert max(stood[-20:]) < 0.05
    assert abs(math.remainder(p.yaw - math.atan2(w.robot.y - p.y, w.robot.x - p.x),
                              2 * math.pi)) < 0.1
    for _ in range(60):                                   # then walks on
        w.step(0.05)
    assert p.speed_now > 0.3


def test_an_impassive_person_does_not_make_way() -> None:
    # A walker crossing the robot's spot: the regular one swerves round the robot, the
    # impassive one keeps to their line until the bodies touch.
    def closest(reaction: str) -> float:
        w = World.from_scenario(parse_scenario(ROOM.format(
            start=6.0, y=0.8, mood="neutral", extra="",
            person=f", waypoints: [[6.0, 5.5]], loop: false, reaction: {reaction}")))
        return min(drive(w, 8.0, speed=0.0))

    assert closest("impassive") < closest("regular") - 0.1


def test_reactions_by_mood_follow_the_table_and_default_off() -> None:
    assert MOOD_REACTION == {"negative": "scared", "positive": "curious", "neutral": "regular"}
    assert world(mood="negative").people[0].reacting.reaction == "regular"
    on = world(mood="negative", extra="reactions: by_mood")
    assert on.people[0].reacting.reaction == "scared"
    chosen = world("threatening", mood="negative", extra="reactions: by_mood")
    assert chosen.people[0].reacting.reaction == "threatening"


@pytest.mark.parametrize("person, extra, key", [
    (", reaction: angry", "", "people[0].reaction"),
    (", reaction: scared, reaction_params: {trigger_distance: -1}", "",
     "people[0].reaction_params.trigger_distance"),
    (", reaction: scared, reaction_params: {trigger: 1}", "", "people[0].reaction_params"),
    ("", "reactions: sometimes", "reactions"),
])
def test_bad_reaction_settings_name_the_key(person: str, extra: str, key: str) -> None:
    with pytest.raises(ConfigError) as info:
        parse_scenario(ROOM.format(start=2.0, y=3.0, mood="neutral", person=person, extra=extra))
    assert info.value.key.startswith(key) and info.value.line is not None
