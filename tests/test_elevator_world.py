"""The SciRoc world builder, the simulated passengers and the fault variants."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.elevator.faults import ElevatorFaults
from cogarch.elevator.passengers import ElevatorPassengers, Passenger
from cogarch.elevator.world import build_world, load_config
from cogarch.errors import ConfigError
from cogarch.runtime import Runtime
from cogarch.sim.world import World

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"


@pytest.fixture(scope="module")
def config():
    return load_config(CHALLENGE)


def test_config_reads_the_example(config):
    assert config.time_limit == 300
    assert config.robot == "tiago" and config.elevator == "main_elevator"
    assert config.passengers["rider"] == 0 and config.passengers["waiting_left"] is None
    assert config.scenario.elevator.floors == (0, 1, 2, 3)
    assert set(config.scenario.waypoints) >= {"wp_start", "wp_waiting_zone", "wp_elevator",
                                              "wp_end"}


def test_seeds_vary_the_people_and_repeat_exactly(config):
    a, b, a_again = build_world(config, 1), build_world(config, 2), build_world(config, 1)
    assert a.scenario.people == a_again.scenario.people
    assert [(p.id, p.destination) for p in a.passengers] == \
        [(p.id, p.destination) for p in a_again.passengers]
    assert a.scenario.people != b.scenario.people
    moods = {build_world(config, s).scenario.people[2].mood for s in range(12)}
    assert len(moods) > 1  # waiting_left's mood is drawn per seed
    for world in (a, b):
        by_id = {p.id: p for p in world.scenario.people}
        for passenger in world.passengers:
            assert passenger.destination != by_id[passenger.id].floor


def _write(tmp_path, text: str) -> Path:
    for name in ("mission.yaml", "problem.pddl", "world.yaml", "shop_list.json"):
        (tmp_path / name).write_text((CHALLENGE / name).read_text())
    (tmp_path / "config.yaml").write_text(text)
    return tmp_path


BASE = ("mission: mission.yaml\nproblem: problem.pddl\nworld: world.yaml\n"
        "shop_list: shop_list.json\n")


@pytest.mark.parametrize("extra, message, key", [
    ("passengers: {nobody: 2}\n", "no person 'nobody'", "passengers.nobody"),
    ("passengers: {rider: 7}\n", "serves floors", "passengers.rider"),
    ("faults: [gremlins]\n", "expected one of", "faults[0]"),
    ("variation: {mood_weights: {happy: 1}}\n", "unknown mood", "variation.mood_weights.happy"),
    ("colour: red\n", "unknown key 'colour'", "colour"),
])
def test_bad_configs_name_the_key(tmp_path, extra, message, key):
    path = _write(tmp_path, BASE + extra)
    with pytest.raises(ConfigError, match=message) as info:
        load_config(path)
    assert info.value.key == key and info.value.file.endswith("config.yaml")


def test_missing_file_and_unknown_fault(tmp_path, config):
    path = _write(tmp_path, BASE.replace("world.yaml", "nowhere.yaml"))
    with pytest.raises(ConfigError, match="file not found"):
        load_config(path)
    with pytest.raises(ConfigError, match="unknown fault 'gremlin'"):
        build_world(config, 0, ("gremlin",))


def _step(world, components, seconds, dt=0.05):
    for i in range(int(round(seconds / dt))):
        world.step(dt)
        if i % 2 == 0:
            for component in components:
                component.step()


def test_passengers_let_riders_out_board_press_and_get_out(config):
    world = World.from_scenario(config.scenario, 0)
    runtime = Runtime()
    passengers = ElevatorPassengers(world, [Passenger("rider", 0), Passenger("waiting_left", 3),
                                            Passenger("waiting_right", 2)])
    runtime.add(passengers)
    _step(world, [passengers], 2.0)
    world.press_elevator(0, "waiting_back")  # somebody calls the cab down
    _step(world, [passengers], 100.0)
    log = [(who, what) for _, who, what in passengers.log]
    # The rider gets out before anybody boards.
    assert log.index(("rider", "getting out")) < log.index(("waiting_left", "boarding"))
    assert ("waiting_left", "pressed 3") in log and ("waiting_right", "pressed 2") in log
    people = world.people_by_id
    assert people["rider"].floor == 0 and people["waiting_right"].floor == 2
    assert people["waiting_left"].floor == 3
    assert not world.elevator.inside(people["waiting_left"].x, people["waiting_left"].y)
    assert [p.state for p in passengers.passengers.values()] == ["arrived"] * 3
    assert world.collisions == 0


@pytest.mark.parametrize("stands", [(-2.77, -2.0), (-2.2, -1.6)],
                         ids=["in front of the robot", "in front of the door frame"])
def test_a_rider_asked_for_room_in_a_full_cab_steps_out_and_gets_in_again(config, stands):
    """Standing between the robot and the doors with no room beside them, a rider asked to
    make room steps out of the open cab, lets the robot out, and gets in again (before, they
    could only refuse: the robot asked until it gave up, and the mission ran out of time).
    From beside the doorway they go round the door frame, not into it."""
    from dataclasses import replace

    world = World.from_scenario(config.scenario, 0)
    rider, robot = world.people_by_id["rider"], world.robot
    rider.dialogue = replace(rider.dialogue, compliance=1.0, response_delay=0.5)
    robot.teleport(-2.77, -2.9, 1.57, floor=1)      # in the cab at floor 1, facing the doors
    rider.x, rider.y = rider.anchor = stands
    passengers = ElevatorPassengers(world, [Passenger("rider", 3)])
    Runtime().add(passengers)
    world.press_elevator(1, "waiting_back")         # the doors open here
    _step(world, [passengers], 3.0)
    assert world.elevator.door_open_on(1)
    world.say("Please, let me exit.")
    _step(world, [passengers], 0.5)
    world.say("Excuse me, could you make room, please? I need to get out.", to="rider")
    _step(world, [passengers], 4.0)
    assert "Sure, go ahead." in [u.text for u in world.transcript if u.speaker == "rider"]
    assert not world.elevator.inside(rider.x, rider.y)            # out of the cab
    cx, _ = world.elevator.door.centre
    assert abs(rider.x - cx) > 0.5 + rider.radius                 # beside the doorway
    assert ("rider", "stepped out to make room") in [(w, t) for _, w, t in passengers.log]
    _step(world, [passengers], 3.0)
    assert passengers.passengers["rider"].state == "waiting"      # the robot is still in
    robot.teleport(-0.5, 0.5)                                     # the robot got out
    _step(world, [passengers], 8.0)
    assert passengers.passengers["rider"].state == "riding"
    assert world.elevator.inside(rider.x, rider.y)


def test_someone_who_stepped_aside_for_the_robot_on_the_way_in_lets_it_in_first(config):
    """Asked to make room on their way into the cab, a passenger steps aside and lets the
    robot in first (they used to walk straight back into its way, until the doors closed
    on it), then gets in after it."""
    from dataclasses import replace

    world = World.from_scenario(config.scenario, 0)
    person, robot = world.people_by_id["waiting_left"], world.robot
    person.dialogue = replace(person.dialogue, compliance=1.0, response_delay=0.5)
    robot.teleport(-2.77, -0.3, -1.57)             # in the hall, facing the doors
    passengers = ElevatorPassengers(world, [Passenger("waiting_left", 3)])
    Runtime().add(passengers)
    world.press_elevator(0, "waiting_back")         # the cab comes down from floor 1
    for _ in range(400):
        _step(world, [passengers], 0.1)
        if passengers.passengers["waiting_left"].state == "boarding":
            break
    world.say("Excuse me, could you make room for me, please?", to="waiting_left")
    _step(world, [passengers], 2.0)
    log = [what for _, who, what in passengers.log if who == "waiting_left"]
    assert log == ["boarding", "stepped aside"], log
    _step(world, [passengers], 4.0)                 # the robot has not got in yet
    assert passengers.passengers["waiting_left"].state == "waiting"
    robot.teleport(-3.3, -3.4, 1.57)                # now it is in
    _step(world, [passengers], 8.0)
    assert passengers.passengers["waiting_left"].state == "riding"


def test_nobody_picks_a_cab_spot_touching_the_robot(config):
    """A spot 0.6 m from the robot's centre leaves 0.08 m between two bodies: taken, people
    stood touching it (0.55 m from its centre was enough before)."""
    world = World.from_scenario(config.scenario, 0)
    passengers = ElevatorPassengers(world, [Passenger("rider", 0)])
    spot = passengers.geometry.spots[0]
    world.robot.teleport(spot[0] - 0.6, spot[1], floor=0)
    world.people_by_id["rider"].floor = 3  # nobody else on floor 0's cab spots
    assert passengers._free_spot((spot,), 0) is None
    world.robot.teleport(spot[0] - 0.8, spot[1])
    assert passengers._free_spot((spot,), 0) == spot


def test_a_passenger_the_doors_closed_on_rides_on_and_gets_out_at_their_floor(config):
    """Someone on their way out when the cab leaves rides on and gets out when it is back at
    their floor (they used to stay "leaving" in the cab for good, in everybody's way)."""
    world = World.from_scenario(config.scenario, 0)
    passengers = ElevatorPassengers(world, [Passenger("rider", 0)])
    Runtime().add(passengers)
    rider_trip = passengers.passengers["rider"]
    rider_trip.state, rider_trip.pressed = "leaving", True  # as if the doors had shut on them
    world.press_elevator(0, "waiting_back")           # the cab leaves floor 1 for floor 0
    _step(world, [passengers], 30.0)
    log = [what for _, who, what in passengers.log if who == "rider"]
    assert log[:2] == ["carried on", "pressed 0"], log      # their stop is over: again
    assert log[2:4] == ["getting out", "arrived"], log
    rider = world.people_by_id["rider"]
    assert rider.floor == 0 and not world.elevator.inside(rider.x, rider.y)


def test_fault_doors_stay_closed_once(config):
    world = World.from_scenario(config.scenario, 0)
    faults = ElevatorFaults(world, ("doors_stay_closed",))
    Runtime().add(faults)
    world.press_elevator(0, "waiting_left")
    _step(world, [faults], 15.0)
    assert world.elevator.floor == 0 and world.elevator.door.state == "closed"
    world.press_elevator(0, "waiting_left")  # asked again: this time it opens
    _step(world, [faults], 4.0)
    assert world.elevator.door.is_open


def test_fault_door_blocker_stands_in_the_doorway(config):
    sworld = build_world(config, 0, ("door_blocked",))
    assert sworld.door_blocker == "waiting_back"
    assert "waiting_back" not in [p.id for p in sworld.passengers]
    world = World.from_scenario(sworld.scenario, 0)
    ElevatorFaults(world, sworld.faults, sworld.door_blocker)
    blocker = world.people_by_id["waiting_back"]
    cx, cy = world.elevator.door.centre
    assert abs(blocker.x - cx) < 0.05 and 0 < blocker.y - cy < 0.5


def test_fault_first_request_unanswered_then_refused(config):
    world = World.from_scenario(config.scenario, 0)
    faults = ElevatorFaults(world, ("no_answer", "no_press"))
    runtime = Runtime()
    runtime.add(faults)
    runtime.activate("elevator_faults")
    world.robot.teleport(-2.9, 0.26, -1.57)
    request = "Could you press the button for floor 0?"
    answers = []
    for _ in range(3):
        world.say(request)
        _step(world, [], 3.0)
        answers.append([u.text for u in world.heard() if u.speaker != "greeter"])
    assert answers[0] == []                      # nobody answers the first request
    assert answers[1] and all("No" in a for a in answers[1])   # everybody refuses the second
    assert any("pressed the button" in a or "reach" in a for a in answers[2])


# ------------------------------------------------------------------ the less helpful world
def test_the_less_helpful_world_varies_and_the_helpful_one_is_as_before(config):
    from cogarch.sim.people_sensor import FER2013_CONFUSION

    less, helpful = build_world(config, 3, world="less_helpful"), build_world(config, 3)
    assert less.world == "less_helpful" and helpful.world == "helpful"
    assert less.scenario.people_sensor.mood_confusion == FER2013_CONFUSION
    assert helpful.scenario.people_sensor.mood_confusion is None
    assert all(p.dialogue.varied for p in less.scenario.people)
    assert not any(p.dialogue.varied or p.dialogue.wrong_floor_rate for p in
                   helpful.scenario.people)
    assert 0.0 <= less.wrong_floor_rate <= 0.15 and less.cab_spots is not None
    # The helpful world draws exactly what it drew before the less helpful one existed.
    assert [replace_dialogue(p) for p in less.scenario.people] == \
        [replace_dialogue(p) for p in helpful.scenario.people]
    with pytest.raises(ConfigError, match="unknown world"):
        build_world(config, 3, world="friendly")


def replace_dialogue(person):
    from dataclasses import replace

    return replace(person, dialogue=None)


def test_less_helpful_config_keys_are_checked(tmp_path):
    text = (CHALLENGE / "config.yaml").read_text()
    for bad, message in [("  wrong_floor_rate: [0.3, 0.1]", "min <= max"),
                         ("  mood_confusion: [[1, 0], [0, 1]]", "row of 3"),
                         ("  colour: red", "colour")]:
        body = text.replace("  wrong_floor_rate: [0.0, 0.15]  # each seed",
                            bad + "\n  # each seed") if "wrong" in bad else \
            text.replace("  mood_confusion: fer2013 ", bad + "\n  #") if "mood" in bad else \
            text + bad + "\n"
        for name in ("mission.yaml", "problem.pddl", "world.yaml", "navigation.yaml",
                     "shop_list.json"):
            (tmp_path / name).write_text((CHALLENGE / name).read_text())
        (tmp_path / "config.yaml").write_text(body)
        with pytest.raises(ConfigError, match=message):
            load_config(tmp_path)


def test_simulated_people_answer_in_varied_words_and_are_sometimes_wrong():
    from cogarch.sim.conversation import Conversation
    from cogarch.sim.dialogue_behaviour import DialogueBehaviour
    from cogarch.sim.scenario import parse_scenario
    from cogarch.tier4_skills.dialogue.understanding import understand

    world = World.from_scenario(parse_scenario("""
map: {rooms: [[0, 0, 6, 4]]}
robot: {start: [1.0, 2.0, 0.0]}
people: [{id: p, position: [2.0, 2.0]}]
elevator: {cab: [4.0, 0.5, 5.5, 2.0], door: [4.0, 2.5, 5.0, 2.5], floors: [0, 1, 2, 3], floor: 2}
"""), 0)
    person = world.people_by_id["p"]
    person.dialogue = DialogueBehaviour(varied=True, wrong_floor_rate=0.3, response_delay=0.0)
    texts, floors = set(), []
    for k in range(60):
        conversation = Conversation(world)  # a fresh memory: a new draw of what they believe
        conversation.robot_says("Excuse me, which floor is this?", "p")
        world.step(0.1)
        conversation.step()
        for u in conversation.heard():
            texts.add(u.text)
            reading = understand(u.text)
            if reading.floor is not None:
                floors.append(reading.floor)
    assert len(texts) >= 8  # varied wording
    # They stand on the ground floor: mostly right, sometimes one floor off.
    assert floors.count(1) >= 1 and set(floors) <= {0, 1}
    assert floors.count(0) >= len(floors) // 2


def test_camera_misreads_moods_by_the_confusion_matrix():
    import numpy as np

    from cogarch.sim.people_sensor import FER2013_CONFUSION, PeopleSensorSpec

    accuracy = np.mean([FER2013_CONFUSION[i][i] for i in range(3)])
    assert 0.6 <= accuracy <= 0.7
    with pytest.raises(ValueError, match="sum to 1"):
        PeopleSensorSpec(mood_confusion=((1.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.0, 0.0, 1.0)))
