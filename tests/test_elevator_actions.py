"""Each elevator action's decisions on hand-built situations in a small simulated cab.

One cab (the SciRoc mock-up's: 1.7 x 2.4 m, a 1 m door in its upper wall), the robot and a
few people placed by hand, the real skills (people tracker, dialogue) and one action run
on its own until it ends.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.clock import SimClock
from cogarch.elevator.run import AddressingRobot
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.runtime import Runtime
from cogarch.sim.adapter import SimulatorComponent
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World
from cogarch.tier2_planner.executive import Executive
from cogarch.tier2_planner.fragments import builtin_domain_path, load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier3_actions.base import ActionFeedback, ActionStatus
from cogarch.tier3_actions.elevator import (
    AskFloorAction,
    AskPressAction,
    CallElevatorAction,
    EnterElevatorAction,
    ExitElevatorAction,
    WaitDoorsAction,
    WaitFloorAction,
)
from cogarch.tier3_actions.elevator.geometry import ElevatorGeometry
from cogarch.tier4_skills.dialogue.skill import DialogueSkill
from cogarch.tier4_skills.dialogue.understanding import understand
from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

PROBLEM = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge" / "problem.pddl"
CAB = [-3.62, -3.8, -1.92, -1.4]
DOOR = [-3.27, -1.35, -2.27, -1.35]

SCENE = """
map:
  resolution: 0.05
  rooms: [[-6.0, -3.85, 1.0, 1.5]]
  walls:
    - [-3.67, -3.85, -3.67, -1.35]
    - [-1.87, -3.85, -1.87, -1.35]
    - [-3.67, -1.35, -3.27, -1.35]
    - [-2.27, -1.35, -1.87, -1.35]
waypoints:
  wp_elevator_door: [-2.77, -0.5, -1.57]
  wp_elevator: [-3.3, -3.45, 1.32]
  wp_end: [0.22, -0.5, 0.0]
robot: {{start: {start}, floor: {floor}, radius: 0.27}}
elevator:
  cab: [-3.62, -3.8, -1.92, -1.4]
  door: [-3.27, -1.35, -2.27, -1.35]
  floors: [0, 1, 2, 3]
  floor: {cab_floor}
  door_cycle_time: 1
  door_hold_time: 60
people:
{people}
simulation: {{rate_hz: 10}}
"""


def person(pid: str, x: float, y: float, floor: int = 0, **dialogue: object) -> str:
    extra = "".join(f"\n    {k}: {v}" for k, v in dialogue.items())
    return f"  - id: {pid}\n    position: [{x}, {y}]\n    floor: {floor}\n    " \
           f"response_delay: 0.5{extra}"


def scene(people: list[str], start: str = "wp_elevator_door", floor: int = 0,
          cab_floor: int = 0, doors_open: bool = True,
          walls: tuple[str, ...] = ()) -> tuple[Runtime, World, KnowledgeBase]:
    text = SCENE.format(start=start, floor=floor, cab_floor=cab_floor,
                        people="\n".join(people) if people else "  []")
    for wall in walls:
        text = text.replace("  walls:\n", f"  walls:\n    - {wall}\n", 1)
    if not people:
        text = text.replace("people:\n  []", "people: []")
    world = World.from_scenario(parse_scenario(text), 0)
    if doors_open:
        assert world.elevator is not None
        world.elevator.door.open()
    domain = load_domain([builtin_domain_path(f) for f in
                          ("topological_navigation", "social_navigation", "elevator")])
    kb = KnowledgeBase(domain)
    kb.load_problem(PROBLEM)
    graph = KnowledgeGraph()
    runtime = Runtime(clock=SimClock(world.time), graph=graph, robot=AddressingRobot(world, graph))
    runtime.add(SimulatorComponent(world=world))
    runtime.activate("simulator")
    graph.add_node("tiago", "robot")
    graph.add_node("main_elevator", "elevator", door=DOOR, cab=CAB, floors=[0, 1, 2, 3])
    runtime.add(Executive(kb, domain))
    runtime.add(DialogueSkill())
    runtime.add(PeopleDetectorSkill())
    runtime.activate("dialogue", "test")
    runtime.activate("people_detector", "test")
    runtime.run(duration=1.0)  # doors open, the tracker sees who is there
    return runtime, world, kb


def run(runtime: Runtime, action, arguments: tuple[str, ...], duration: float = 60.0):
    runtime.add(action)
    action.dispatch(arguments)
    runtime.activate(action.name, "test-executive")
    runtime.run(duration=duration, until=lambda: action.done)
    return action.feedback


def robot_said(runtime: Runtime) -> list[str]:
    return [t.text for t in runtime.components["dialogue"].transcript if t.speaker == "tiago"]


def in_cab(world: World, x: float = -3.3, y: float = -3.2, yaw: float = 1.57) -> None:
    world.robot.teleport(x, y, yaw)


# ------------------------------------------------------------------------ ask_floor
def test_ask_floor_wrong_answer_ends_the_stop() -> None:
    runtime, world, kb = scene([person("rider", -2.2, -2.6, replies="{ask_floor: 'Third floor.'}")])
    in_cab(world)
    kb.add_fact(("cab_stopped", "main_elevator"))
    action = AskFloorAction(answer_timeout=3.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.FAILED
    assert "floor 3, not floor 2" in feedback.reason
    assert not kb.has_fact("cab_stopped", ("main_elevator",))
    assert runtime.graph.node("main_elevator")["last_stop_floor"] == 3


def test_ask_floor_needs_two_sources_when_two_can_be_asked() -> None:
    runtime, world, kb = scene([
        person("near", -2.3, -2.4, replies="{ask_floor: 'This is floor 2.'}"),
        person("far", -2.2, -3.4, replies="{ask_floor: 'Second floor, yes.'}")])
    in_cab(world)
    # Seen on the way in (the camera does not see them from the robot's corner now).
    runtime.graph.update_node("main_elevator", riders_seen=[[-2.3, -2.4], [-2.2, -3.4]])
    action = AskFloorAction(answer_timeout=3.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    speakers = {speaker for _, speaker, _ in action.answers}
    assert len(speakers) == 2 and action.recognitions[-1][1] == 2


def test_ask_floor_people_who_disagree_are_asked_again() -> None:
    runtime, world, kb = scene([
        person("wrong", -2.3, -2.4, replies="{ask_floor: 'This is floor 2.'}"),
        person("right", -2.2, -3.4, replies="{ask_floor: 'No, we are on three.'}")])
    in_cab(world)
    runtime.graph.update_node("main_elevator", riders_seen=[[-2.3, -2.4], [-2.2, -3.4]])
    action = AskFloorAction(answer_timeout=2.0, timeout=20.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    # One says 2 (the robot's floor), one says 3: the robot does not get out on one word.
    assert feedback.status is ActionStatus.FAILED
    assert len(action.answers) >= 2


def test_ask_floor_unsure_answer_gets_a_confirming_question() -> None:
    runtime, world, kb = scene([person("rider", -2.2, -2.6,
                                       replies="{ask_floor: 'I think it is two.'}")])
    in_cab(world)
    action = AskFloorAction(answer_timeout=3.0)
    run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert "Did you say the second floor?" in robot_said(runtime)


def test_ask_floor_a_yes_to_the_question_back_counts_whoever_it_is_attributed_to() -> None:
    # The same voice's yes may come attributed to their track (the tracker has them now)
    # where their unsure answer came from their voice alone: the yes still confirms the
    # floor asked back about (less helpful world, seed 47, where it was lost).
    runtime, world, kb = scene([])
    in_cab(world)
    runtime.graph.add_node("person_12", "person")
    action = AskFloorAction(answer_timeout=3.0, timeout=30.0)
    runtime.add(action)
    action.dispatch(("tiago", "main_elevator", "floor_2"))
    runtime.activate(action.name, "test-executive")
    runtime.run(duration=0.5)
    action.listen("waiting_right", understand("I think it's three."), voice="waiting_right")
    assert "Did you say the third floor?" in robot_said(runtime)
    action.listen("person_12", understand("Yes, that's right."), voice="waiting_right")
    assert action.belief.votes == {"waiting_right": (3, 0.9)}


def test_ask_floor_no_answer_gives_up_with_its_reason() -> None:
    runtime, world, kb = scene([person("silent", -2.2, -2.6, willing_to_interact="false")])
    in_cab(world)
    action = AskFloorAction(answer_timeout=2.0, timeout=8.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.FAILED
    assert "nobody said which floor this is" in feedback.reason


# ------------------------------------------------------------------------ requests
def test_call_elevator_refusal_moves_on_to_the_next_person() -> None:
    runtime, world, kb = scene([
        person("grumpy", -3.5, -0.8, compliance=0.0),
        person("kind", -1.9, -0.9, compliance=1.0)], doors_open=False)
    world.robot.teleport(-2.77, 0.6, -1.57)
    action = CallElevatorAction(answer_timeout=3.0, timeout=40.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "floor_0"))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    answers = [h.text for h in runtime.components["dialogue"].heard]
    assert any("No" in a for a in answers) and any("Sure" in a for a in answers)


def test_ask_press_no_answer_then_asks_again() -> None:
    runtime, world, kb = scene([person("rider", -2.2, -2.6, compliance=1.0)])
    in_cab(world)
    action = AskPressAction(answer_timeout=2.0, timeout=20.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    assert robot_said(runtime)[0] == "I am going to floor 2."


def test_ask_press_turns_to_the_floor_when_the_cab_stops_before_anyone_pressed() -> None:
    # Alone in the cab, nobody to press: someone calls the cab and its doors open on a
    # floor. This may be the robot's floor: it finds out which (cab_stopped), instead of
    # asking for the button on while the stop passes; the request is not confirmed.
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world)
    runtime.graph.update_node("main_elevator", robot_entered_at=0.0)
    action = AskPressAction(answer_timeout=6.0, timeout=20.0)
    runtime.add(action)
    action.dispatch(("tiago", "main_elevator", "floor_2"))
    runtime.activate(action.name, "test-executive")
    runtime.run(duration=2.0, until=lambda: action.done)
    assert not action.done  # nobody answered, the doors stay shut: it waits
    assert world.elevator is not None
    world.elevator.door.open()
    runtime.run(duration=8.0, until=lambda: action.done)
    assert action.feedback.status is ActionStatus.SUCCEEDED, action.feedback.reason
    assert kb.has_fact("cab_stopped", ("main_elevator",))
    assert runtime.graph.node("main_elevator")["press_unconfirmed"] is True


@pytest.mark.parametrize("unconfirmed", [True, False],
                         ids=["nobody agreed to press", "someone had pressed"])
def test_ask_floor_asks_for_the_button_again_after_a_wrong_floor_when_alone(unconfirmed) -> None:
    # Nobody in the cab: a wrong floor retracts the request, so the replan asks for the
    # button again (someone at the doors may press it). Also when someone had pressed it:
    # a wrong answer at its stop may have let the robot ride past its floor, served, and it
    # then waited alone in an idle cab until the time ran out (less helpful world, seed 11).
    runtime, world, kb = scene([person("outside", -2.77, -0.9, replies="{ask_floor: 'Third floor.'}")])
    in_cab(world)
    kb.add_fact(("cab_stopped", "main_elevator"))
    kb.add_fact(("floor_requested", "main_elevator", "floor_2"))
    runtime.graph.update_node("main_elevator", press_unconfirmed=unconfirmed)
    action = AskFloorAction(answer_timeout=3.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.FAILED and "floor 3" in feedback.reason
    assert not kb.has_fact("floor_requested", ("main_elevator", "floor_2"))


# ------------------------------------------------------------------------ doors and ride
def test_wait_doors_asks_someone_standing_in_the_doorway_to_step_aside() -> None:
    runtime, world, kb = scene([person("blocker", -2.77, -1.05, compliance=1.0)])
    world.robot.teleport(-2.77, 0.3, -1.57)
    action = WaitDoorsAction(blocker_patience=1.0, timeout=30.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "floor_0"))
    assert any("step aside" in t for t in robot_said(runtime))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason


def test_wait_floor_marks_a_new_place_for_the_people_tracker() -> None:
    runtime, world, kb = scene([person("rider", -2.2, -2.6)], doors_open=False)
    in_cab(world)
    runtime.graph.update_node("main_elevator", robot_entered_at=0.0)
    world.press_elevator(2, "rider")
    action = WaitFloorAction(timeout=30.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "floor_2"))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    assert "stop at" in runtime.graph.node("tiago")["place"]


# ------------------------------------------------------------------------ enter and exit
def test_enter_elevator_backs_off_for_people_coming_out() -> None:
    # A rider in the doorway, on their way out (or pinned there by the robot coming in).
    runtime, world, kb = scene([person("leaving", -2.77, -1.5, compliance=0.0)])
    world.robot.teleport(-2.77, -0.6, -1.57)
    action = EnterElevatorAction(timeout=15.0)
    run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "wp_elevator",
                          "floor_0"))
    assert "Sorry, after you." in robot_said(runtime)


def pinned_in_the_doorway(compliance: float) -> tuple[Runtime, World, KnowledgeBase]:
    """A trolley just outside the door pins a person in the doorway: the way out is
    blocked until they agree to make room."""
    runtime, world, kb = scene([person("pinned", -2.77, -1.05, compliance=compliance)],
                               walls=("[-3.2, -0.7, -2.35, -0.7]",), start="wp_end")
    in_cab(world, -2.77, -2.8, 1.57)
    return runtime, world, kb


def test_exit_elevator_backs_off_and_asks_when_the_doorway_is_blocked() -> None:
    runtime, world, kb = pinned_in_the_doorway(compliance=0.0)
    action = ExitElevatorAction(timeout=12.0, let_out_time=0.5, max_backoffs=1)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator", "wp_elevator_door",
                                     "floor_0"))
    said = robot_said(runtime)
    assert any("after you" in t for t in said)
    assert any("make room" in t for t in said)
    assert feedback.status is ActionStatus.FAILED
    assert "doorway" in feedback.reason
    assert world.elevator is not None and world.elevator.inside(world.robot.x, world.robot.y)


@pytest.mark.parametrize("module", ["call", "doors", "enter", "ask_press", "wait_floor",
                                    "ask_floor", "exit", "geometry", "search", "floor_belief"])
def test_one_module_per_action(module: str) -> None:
    import importlib

    importlib.import_module(f"cogarch.tier3_actions.elevator.{module}")


def test_doorway_block_asks_the_blocker_asked_least_recently() -> None:
    from cogarch.tier3_actions.elevator.base import DoorwayBlock

    said: list[tuple[str, str | None]] = []

    class Asker:
        now = 0.0

        def speak(self, text: str, to: str | None) -> None:
            said.append((text, to))

    asker, block = Asker(), DoorwayBlock(make_room_after=2.0, ask_every=3.0)
    assert block.blocked(0.0) == 0.0 and not block.must_act(1.0)
    assert block.blocked(2.5) == 2.5 and block.must_act(2.5)
    assert block.ask_room(asker, "room?", ["a", "b"])  # type: ignore[arg-type]
    asker.now = 1.0
    assert not block.ask_room(asker, "room?", ["a", "b"])  # type: ignore[arg-type]
    for t in (3.0, 6.0, 9.0):
        asker.now = t
        assert block.ask_room(asker, "room?", ["a", "b"])  # type: ignore[arg-type]
    assert [to for _, to in said] == ["a", "b", "a", "b"]
    block.clear()
    assert block.since is None


def test_ride_floors_counts_the_floors_from_how_long_the_doors_stayed_shut() -> None:
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world)
    action = AskFloorAction()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    graph = runtime.graph
    graph.update_node("main_elevator", travel_time_per_floor=4.0, door_cycle_time=2.0,
                      boarded_floor=0, boarding_opening=1, floor_known=[1, 0],
                      door_openings=2, last_ride_s=12.2)  # 2 s + 2 floors x 4 s + 2 s
    assert action.ride_floors() == ({2}, True)
    graph.update_node("main_elevator", floor_known=[2, 2], door_openings=3, last_ride_s=8.1)
    assert action.ride_floors() == ({1, 3}, False)
    graph.update_node("main_elevator", last_ride_s=10.0)  # 1.5 floors: the cab stood idle
    assert action.ride_floors() is None
    graph.update_node("main_elevator", last_ride_s=8.1, door_openings=4)  # a stop between
    assert action.ride_floors() is None
    graph.update_node("main_elevator", door_openings=3, last_ride_s=None)  # closing not seen
    assert action.ride_floors() is None


def test_ride_floors_chain_over_stops_whose_floor_nobody_told() -> None:
    # Alone in the cab from floor 0: a stop two floors up (nobody said which), then two
    # floors again: the cab is back at floor 0 (4 is no floor), not "cannot tell".
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world)
    action = AskFloorAction()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    graph = runtime.graph
    graph.update_node("main_elevator", travel_time_per_floor=4.0, door_cycle_time=2.0,
                      boarded_floor=0, boarding_opening=1, floor_known=[1, 0],
                      door_openings=3, rides=[[2, 12.1], [3, 11.9]])
    assert action.ride_floors() == ({0}, False)  # two rides: not as sure as one
    graph.update_node("main_elevator", door_openings=2)
    assert action.ride_floors() == ({2}, True)
    graph.update_node("main_elevator", door_openings=3, rides=[[2, 12.1], [3, 7.9]])
    assert action.ride_floors() == ({1, 3}, False)
    graph.update_node("main_elevator", rides=[[2, 12.1], [3, 10.0]])  # the cab stood idle
    assert action.ride_floors() is None
    graph.update_node("main_elevator", rides=[[3, 7.9]])  # the first ride not seen
    assert action.ride_floors() is None


def test_someone_untracked_in_the_open_doorway_is_not_a_closed_door() -> None:
    # A rider stands in the open doorway and the tracker has lost them: their body stops
    # most beams near the door line, but beams past them reach the hall, which no closed
    # door allows. Taken for closed doors, the stop was judged over with the doors open.
    runtime, world, kb = scene([person("blocker", -2.77, -0.6), person("second", -4.5, 0.5)])
    in_cab(world)
    blocker, second = world.people_by_id["blocker"], world.people_by_id["second"]

    def place(p, x: float, y: float) -> None:  # type: ignore[no-untyped-def]
        p.x, p.y, p.anchor = x, y, (x, y)

    place(blocker, -2.77, -1.35)  # in the doorway, doors open
    runtime.run(duration=0.5)
    action = AskFloorAction()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    action.geometry = ElevatorGeometry.from_graph(runtime.graph, "main_elevator")
    action.people = lambda: []  # type: ignore[method-assign]
    assert action.door_view() is not False
    # Two side by side fill the doorway: no beam gets through, all end on their bodies,
    # a body's radius off the door line: still no closed door.
    place(blocker, -3.0, -1.35)
    place(second, -2.54, -1.35)
    runtime.run(duration=0.3)
    assert action.door_view() is not False
    place(second, -5.0, 0.5)
    place(blocker, -5.0, 0.0)  # gone: the doorway is seen open
    runtime.run(duration=0.3)
    assert action.door_view() is True
    assert world.elevator is not None
    world.elevator.door.close()
    runtime.run(duration=3.0)
    assert action.door_view() is False


class _SetClock:
    """Mixed into an elevator action: its time and laser view of the doors are what the test
    sets (``t``, ``view``)."""

    t = 0.0
    view: bool | None = None

    @property
    def now(self) -> float:
        return self.t

    def door_view(self) -> bool | None:
        return self.view


class _Clocked(_SetClock, AskFloorAction):
    """ask_floor with the time and the laser's view of the doors set by the test."""

    view: bool | None = True


def test_one_scan_that_looks_closed_is_no_closing_of_the_doors() -> None:
    runtime, world, kb = scene([], doors_open=False)
    action = _Clocked()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    node = lambda: runtime.graph.node("main_elevator")  # noqa: E731
    views = [(0.0, True), (0.1, False), (0.2, True), (0.3, None), (0.4, True)]
    for t, view in views:  # someone passing the doorway: one scan looks closed
        action.t, action.view = t, view
        action.watch_doors()
        assert not action.doors_closed()
    assert node()["doors_seen"] == "open" and node().get("doors_closed_seen_at") is None
    for t in (1.0, 1.3, 1.7):  # the doors close, seen for 0.7 s
        action.t, action.view = t, False
        action.watch_doors()
    assert action.doors_closed()
    assert node()["doors_closing_seen_at"] == 1.0  # the ride clock dates from the first scan
    for t in (5.0, 10.9):  # seen shut while the cab rides
        action.t, action.view = t, False
        action.watch_doors()
    for t in (11.0, 11.5, 11.7):  # they open again 10 s later: a stop, a 10 s ride
        action.t, action.view = t, True
        action.watch_doors()
    assert node()["door_openings"] == 1 and node()["last_ride_s"] == pytest.approx(10.0)


def test_enter_elevator_rides_where_it_is_when_riders_stand_in_its_way() -> None:
    # Riders standing in the back of the cab, where the robot wanted to ride: once it is
    # in and clear of the doorway, it rides there rather than backing out of the cab.
    runtime, world, kb = scene([person("r1", -3.3, -3.2, compliance=0.0),
                                person("r2", -2.77, -3.0, compliance=0.0),
                                person("r3", -2.25, -3.2, compliance=0.0)])
    world.robot.teleport(-2.77, -0.6, -1.57)
    action = EnterElevatorAction(timeout=30.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "wp_elevator",
                                     "floor_0"))
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    assert "Sorry, after you." not in robot_said(runtime)
    geometry = action.geometry
    assert geometry is not None and geometry.inside(world.robot.x, world.robot.y)
    assert geometry.distance_to_door_line(world.robot.x, world.robot.y) >= 0.5



def test_exit_elevator_asks_standing_riders_to_make_room_and_does_not_back_off() -> None:
    # A rider who ignores the robot stands between it and the doorway: backing off would
    # not move them, so the robot asks again and again (nobody else to ask here).
    runtime, world, kb = scene([person("stander", -2.77, -2.1, compliance=0.0,
                                       reaction="impassive")], start="wp_end")
    in_cab(world, -2.77, -3.2, 1.57)
    action = ExitElevatorAction(timeout=14.0, let_out_time=0.5)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator", "wp_elevator_door",
                                     "floor_0"))
    said = robot_said(runtime)
    assert feedback.status is ActionStatus.FAILED
    assert not any("after you" in t for t in said), said
    assert sum("make room" in t for t in said) >= 2, said


def test_enter_elevator_follows_someone_walking_in_ahead_instead_of_backing_off() -> None:
    # A boarder between the robot and the door walks into the cab: the robot waits behind
    # them and follows them in (backing off and waiting for a clear doorway lets the doors
    # close on it), and does not ask them for room either.
    runtime, world, kb = scene([person("boarder", -2.77, -1.0, compliance=0.0)])
    world.robot.teleport(-2.77, -0.2, -1.57)
    world.move_person_to("boarder", (-2.3, -3.3))
    action = EnterElevatorAction(timeout=30.0)
    feedback = run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "wp_elevator",
                                     "floor_0"))
    said = robot_said(runtime)
    assert feedback.status is ActionStatus.SUCCEEDED, feedback.reason
    assert "Sorry, after you." not in said, said
    assert not any("make room" in t for t in said), said


def test_enter_elevator_takes_a_rider_at_the_front_of_the_cab_for_a_rider() -> None:
    # A rider standing just inside the cab, right of the doorway's middle, is not coming
    # out: the robot does not back off for them, and heads through the doorway's left lane.
    runtime, world, kb = scene([person("front", -2.5, -1.8, compliance=0.0)])
    world.robot.teleport(-2.77, -0.6, -1.57)
    action = EnterElevatorAction(timeout=12.0)
    run(runtime, action, ("tiago", "main_elevator", "wp_elevator_door", "wp_elevator", "floor_0"))
    assert "Sorry, after you." not in robot_said(runtime)
    assert action.entry_route()[1][0] < -2.77  # the lane away from the rider


def test_enter_elevator_sees_through_an_empty_doorway_with_its_laser() -> None:
    for people, empty in (([], True), ([person("pinned", -2.77, -1.6, compliance=0.0)], False)):
        runtime, world, kb = scene(people)
        world.robot.teleport(-2.77, -0.4, -1.57)
        action = EnterElevatorAction(timeout=5.0)
        runtime.add(action)
        action.dispatch(("tiago", "main_elevator", "wp_elevator_door", "wp_elevator", "floor_0"))
        runtime.activate(action.name, "test-executive")
        runtime.run(duration=0.3)
        assert action.doorway_seen_empty() is empty


class _ClockedWait(_SetClock, WaitFloorAction):
    """wait_floor with the time and the laser's view of the doors set by the test."""


def test_wait_floor_counts_a_stop_whose_open_doorway_someone_half_hides() -> None:
    # Seed 20 of the less helpful world: at the robot's floor the doors stood open 17 s with
    # a person in the doorway; the laser read open, cannot tell, open, cannot tell... and a
    # stop that had to be seen open for 0.5 s in a row by every scan never counted.
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world, x=-2.77, y=-3.2, yaw=1.57)  # facing the door
    runtime.run(duration=0.2)
    action = _ClockedWait()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    action.geometry = ElevatorGeometry.from_graph(runtime.graph, "main_elevator")
    action.begin()
    action.feedback = ActionFeedback(ActionStatus.RUNNING, 0.0)
    runtime.graph.update_node("main_elevator", robot_entered_at=0.0)

    def tick(t: float, view: bool | None) -> None:
        action.t, action.view = t, view
        action.watch_doors()
        action.tick()

    for i in range(30):  # the doors closed: the cab rides
        tick(1.0 + 0.1 * i, False)
    assert not action.done
    for i in range(40):  # open at a stop, someone in the doorway: every other scan unreadable
        tick(10.0 + 0.1 * i, True if i % 2 == 0 else None)
    assert action.feedback.status is ActionStatus.SUCCEEDED
    # (and a stop is not one scan: open readings between closed ones are no stop)
    action2 = _ClockedWait("wait_floor_2")
    runtime.add(action2)
    action2.arguments = action.arguments
    action2.geometry = action.geometry
    action2.begin()
    action2.feedback = ActionFeedback(ActionStatus.RUNNING, 0.0)
    runtime.graph.update_node("main_elevator", stop_judged_at=15.0)
    for i in range(30):
        action2.t, action2.view = 20.0 + 0.1 * i, False if i % 3 else True
        action2.watch_doors()
        action2.tick()
    assert not action2.done


def test_wait_floor_counts_a_stop_after_the_doors_were_out_of_sight_for_a_whole_ride() -> None:
    # Seed 45 of the less helpful world: a rider stood between the robot and the doors;
    # the laser could not tell while the cab closed, rode a floor and opened, then read
    # open again, the same as before: no closing seen, so no stop, twice, at its floor too.
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world, x=-2.77, y=-3.2, yaw=1.57)
    runtime.graph.update_node("main_elevator", travel_time_per_floor=4.0, door_cycle_time=2.0)
    action = _ClockedWait()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    action.geometry = ElevatorGeometry.from_graph(runtime.graph, "main_elevator")
    assert action.shortest_ride() == 8.0
    action.begin()
    action.feedback = ActionFeedback(ActionStatus.RUNNING, 0.0)
    runtime.graph.update_node("main_elevator", robot_entered_at=0.0, doors_seen="open",
                              doors_seen_at=1.0, stop_judged_at=1.0)

    def tick(t: float, view: bool | None) -> None:
        action.t, action.view = t, view
        action.watch_doors()
        action.tick()

    for i in range(40):  # someone in the way for 4 s, then open again: too short for a ride
        tick(2.0 + 0.1 * i, None)
    for i in range(10):
        tick(6.0 + 0.1 * i, True)
    assert not action.done
    for i in range(100):  # out of sight for 10 s, then open: the cab went somewhere
        tick(8.0 + 0.1 * i, None)
    for i in range(10):
        tick(18.0 + 0.1 * i, True)
    assert action.feedback.status is ActionStatus.SUCCEEDED
    node = runtime.graph.node("main_elevator")
    assert node["door_openings"] == 1 and node["last_ride_s"] is None  # its time unknown


class _ClockedPress(AskPressAction):
    """ask_press with the time and the laser's view of the doors set by the test."""

    t = 0.0
    view: bool | None = None

    @property
    def now(self) -> float:  # type: ignore[override]
        return self.t

    def door_view(self) -> bool | None:
        return self.view


def test_ask_press_notices_a_stop_whose_open_doorway_someone_half_hides() -> None:
    # As wait_floor: a stop while the robot asks for its button, a person in the open
    # doorway, every other scan unreadable. Each unreadable scan restarted a 0.5 s count.
    runtime, world, kb = scene([], doors_open=False)
    in_cab(world)
    runtime.run(duration=0.2)
    action = _ClockedPress()
    runtime.add(action)
    action.arguments = ("tiago", "main_elevator", "floor_2")
    action.geometry = ElevatorGeometry.from_graph(runtime.graph, "main_elevator")
    runtime.graph.update_node("main_elevator", robot_entered_at=0.0)
    for i in range(30):  # the doors shut: riding
        action.t, action.view = 1.0 + 0.1 * i, False
        action.watch_doors()
        assert not action.stopped_meanwhile()
    noticed = False
    for i in range(40):
        action.t, action.view = 10.0 + 0.1 * i, True if i % 2 == 0 else None
        action.watch_doors()
        noticed = noticed or action.stopped_meanwhile()
    assert noticed
