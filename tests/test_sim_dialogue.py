"""Scripted people answering the robot: intents, delays, compliance by mood, attention callers."""

from __future__ import annotations

import pytest

from cogarch.sim.dialogue_behaviour import COMPLIANCE_BY_MOOD, DialogueBehaviour, recognise_intent
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World

CAB = """
map:
  rooms: [[0, 0, 8, 6]]
  walls: [[0, 2, 1.5, 2], [2.5, 2, 4, 2], [4, 0, 4, 2]]
robot:
  start: [2.0, 1.0, 1.571]
elevator:
  cab: [0.05, 0.05, 3.95, 1.95]
  door: [1.5, 2, 2.5, 2]
  floors: [0, 1, 2]
people:
{people}
"""


def world(people: str) -> World:
    return World.from_scenario(parse_scenario(CAB.format(people=people)))


def run(w: World, seconds: float) -> None:
    for _ in range(int(round(seconds / 0.05))):
        w.step(0.05)


@pytest.mark.parametrize("text, intent, floor", [
    ("Could you press the button for floor 2, please?", "press_button", 2),
    ("Please push the third floor", "press_button", 3),
    ("What floor is this?", "ask_floor", None),
    ("Excuse me, please let me out", "make_way", None),
    ("Hello!", "greet", None),
    ("Thank you, bye", "farewell", None),
    ("Could someone call the elevator?", "call_elevator", None),
    ("The weather is nice", None, None),
])
def test_intent_recognition(text: str, intent: str | None, floor: int | None) -> None:
    assert recognise_intent(text) == (intent, floor)


def test_answer_arrives_after_the_response_delay_through_heard() -> None:
    w = world("  - {id: ann, position: [1.0, 1.0], response_delay: 1.5}")
    w.say("Hello, I am a robot", to="ann")
    run(w, 1.0)
    assert w.heard() == []
    run(w, 0.6)
    (reply,) = w.heard()
    assert (reply.speaker, reply.text) == ("ann", "Hello robot!")
    assert reply.stamp == pytest.approx(1.5, abs=0.051)
    assert w.heard() == []                 # drained


def test_a_compliant_person_presses_the_button_and_the_cab_goes() -> None:
    w = world("  - {id: ann, position: [1.0, 1.0], mood: positive}")
    w.say("Could you press the button for floor 2?")
    run(w, 1.1)
    (reply,) = w.heard()
    assert reply.text == "Sure, I pressed the button for floor 2."
    assert w.elevator is not None and w.elevator.presses[0][1:] == (2, "ann")
    run(w, 9.0)
    assert w.elevator.floor == 2 and w.robot.floor == 2 and w.person("ann").floor == 2
    w.say("What floor is this?")
    run(w, 1.1)
    assert w.heard()[0].text == "This is floor 2."


def test_someone_waiting_outside_calls_the_elevator_to_their_floor() -> None:
    w = world("  - {id: ann, position: [2.0, 2.6], mood: positive, floor: 1}")
    w.robot.teleport(2.6, 3.2, 0.0, floor=1)
    w.say("Could you call the elevator, please?")
    run(w, 1.1)
    assert w.heard()[0].text == "Sure, I called the elevator."
    assert w.elevator is not None and w.elevator.presses[0][1:] == (1, "ann")
    run(w, 4.0 + 2.2)
    assert w.elevator.floor == 1 and w.elevator.door_open_on(1)


def test_someone_out_of_reach_walks_to_the_buttons_presses_stands_by_and_goes_back() -> None:
    """Asked from a few metres off, a willing person walks over (they do not answer "I can't
    reach them"), presses, stands by the buttons until the cab has come and left (so that a
    robot alone in the cab can still ask for its floor), then goes back where they stood."""
    w = world("  - {id: ann, position: [6.0, 4.5], mood: positive, floor: 1}")
    w.robot.teleport(4.5, 3.5, 0.0, floor=1)
    w.say("Could you call the elevator, please?")
    run(w, 1.1)
    assert w.heard()[0].text == "Sure, I'll go and press it."
    assert w.elevator is not None and w.elevator.presses == []
    run(w, 6.0)  # ~3.3 m at a walking pace
    assert w.elevator.presses and w.elevator.presses[0][1:] == (1, "ann")
    ann = w.person("ann")
    assert ann.y < 3.0 and abs(ann.x - 2.0) < 1.5  # by the door
    run(w, 8.0)  # the cab comes up from floor 0 and opens
    assert w.elevator.floor == 1 and w.elevator.door_open_on(1)
    w.robot.teleport(2.0, 1.0, 1.571, floor=1)  # the robot gets in, alone
    w.say("Could you press the button for floor 2, please?")
    run(w, 1.1)
    assert w.heard()[0].text == "Sure, I pressed the button for floor 2."
    run(w, 45.0)  # the doors close, the cab leaves with the robot: ann goes back
    assert w.robot.floor == 2
    assert abs(ann.x - 6.0) < 0.3 and abs(ann.y - 4.5) < 0.3


def test_someone_walking_by_out_of_reach_does_not_go_to_the_buttons() -> None:
    w = world("  - {id: bob, position: [5.0, 4.5], waypoints: [[7.5, 4.5], [5.0, 4.5]], mood: positive}")
    w.robot.teleport(5.5, 3.5, 0.0)
    w.say("Could you call the elevator, please?")
    run(w, 1.1)
    assert w.heard()[0].text == "Sorry, I can't reach the buttons from here."
    run(w, 5.0)
    assert w.elevator is not None and w.elevator.presses == []


def test_a_person_who_refuses_does_not_press() -> None:
    w = world("  - {id: bob, position: [1.0, 1.0], mood: negative, compliance: 0.0}")
    w.say("Please press floor 1", to="bob")
    run(w, 1.1)
    assert w.heard()[0].text == "No, sorry."
    assert w.elevator is not None and w.elevator.presses == []


def test_compliance_by_mood_decides_over_many_asks() -> None:
    assert COMPLIANCE_BY_MOOD["positive"] > COMPLIANCE_BY_MOOD["neutral"] > COMPLIANCE_BY_MOOD["negative"]
    w = world("  - {id: bob, position: [1.0, 1.0], mood: negative}")
    yes = 0
    for _ in range(200):
        w.say("Please press floor 0", to="bob")
        run(w, 1.05)
        yes += sum(u.text.startswith("Sure") for u in w.heard())
    assert yes / 200 == pytest.approx(COMPLIANCE_BY_MOOD["negative"], abs=0.1)


def test_only_the_nearest_willing_person_answers_a_request_to_all() -> None:
    w = world("  - {id: far, position: [3.5, 1.0], mood: positive}\n"
              "  - {id: near, position: [1.4, 1.0], mood: positive, willing_to_interact: false}\n"
              "  - {id: mid, position: [2.8, 1.6], mood: positive}")
    w.say("What floor is this?")
    run(w, 1.1)
    assert [u.speaker for u in w.heard()] == ["mid"]
    w.say("Hello everybody")
    run(w, 1.1)
    assert sorted(u.speaker for u in w.heard()) == ["far", "mid"]   # greetings from all willing


def test_out_of_hearing_range_nobody_answers() -> None:
    w = world("  - {id: ann, position: [7.0, 5.0]}")
    w.say("Hello")
    run(w, 2.0)
    assert w.heard() == []


def test_attention_caller_greets_a_robot_passing_by_once() -> None:
    w = world("  - {id: cal, position: [2.0, 4.0, -1.571], attention_caller: true}")
    run(w, 1.5)
    assert w.heard() == []                 # robot is 3 m away, inside the cab
    w.robot.teleport(2.0, 2.6, 1.571)
    run(w, 2.5)
    assert [u.text for u in w.heard()] == ["Hello robot!"]
    run(w, 5.0)
    assert w.heard() == []                 # not again while the robot stays near


def test_make_way_moves_the_person_aside() -> None:
    w = world("  - {id: ann, position: [2.0, 1.6, -1.571], mood: positive}")
    w.robot.teleport(2.0, 0.8, 1.571)
    before = w.person("ann").x, w.person("ann").y
    w.say("Excuse me, let me out please", to="ann")
    run(w, 4.0)
    assert w.heard()[0].text == "Sure, go ahead."
    p = w.person("ann")
    assert abs(p.x - before[0]) > 0.5      # stepped to the side, inside the cab
    assert w.elevator is not None and w.elevator.inside(p.x, p.y)


def test_custom_replies_and_intents() -> None:
    w = world("  - {id: ann, position: [1.0, 1.0], replies: {greet: 'Hi there!'}, "
              "intents: [greet]}")
    w.say("Hello")
    run(w, 1.1)
    assert w.heard()[0].text == "Hi there!"
    w.say("What floor is this?")
    run(w, 1.1)
    assert w.heard() == []                 # not an intent this person answers
    assert DialogueBehaviour(compliance=0.5).compliance_for("negative") == 0.5


def test_the_person_who_answers_turns_to_the_robot_so_the_face_shows() -> None:
    w = world("  - {id: ann, position: [2.0, 1.8, 1.571], mood: positive}")
    w.robot.teleport(2.0, 0.6, 1.571)
    assert w.observe_people() == [] or w.observe_people()[0].mood is None
    w.say("Hello", to="ann")
    run(w, 1.1)
    assert w.heard()
    (obs,) = [o for o in w.observe_people()]
    assert obs.mood == "positive"


def test_a_scenario_intent_is_answered_before_the_built_in_ones() -> None:
    w = world("  - id: ann\n    position: [1.0, 1.0]\n    understands:\n"
              "      take_cup: {say: 'Thank you!', then: take_item}\n"
              "      leave: {say: 'Bye then', hears: 'go away'}\n")
    w.say("Hello Ann, please take the cup")  # a greeting too, but the cup comes first
    run(w, 1.1)
    assert [u.text for u in w.heard()] == ["Thank you!"]
    assert [(who, what) for _, who, what in w.handovers] == [("ann", "take_cup")]
    w.say("Please go away")
    run(w, 1.1)
    assert [u.text for u in w.heard()] == ["Bye then"] and len(w.handovers) == 1
    w.say("Hello")                           # the built-in intents still answer
    run(w, 1.1)
    assert [u.text for u in w.heard()] == ["Hello robot!"]


@pytest.mark.parametrize("intent, message", [
    ("take_cup: {say: 'Thanks', then: take_it}", "then: expected one of take_item, make_way, "
                                                 "none, got 'take_it' (did you mean 'take_item'?)"),
    ("take_cup: {then: take_item}", "missing required key 'say'"),
    ("take_cup: {say: 'Thanks', hear: cup}", "unknown key 'hear'"),
])
def test_bad_scenario_intents_are_errors(intent: str, message: str) -> None:
    from cogarch.errors import ConfigError

    with pytest.raises(ConfigError) as raised:
        world(f"  - id: ann\n    position: [1.0, 1.0]\n    understands:\n      {intent}\n")
    assert message in str(raised.value)
