"""People hearing the robot and answering by their scripted dialogue behaviour, after a delay."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cogarch.robot import Utterance
from cogarch.sim.dialogue_behaviour import recognise_intent
from cogarch.sim.people import SimPerson

if TYPE_CHECKING:
    from cogarch.sim.world import World

#: Intents answered by one person only (the nearest willing one) when the robot asks everyone.
_ONE_ANSWER = ("call_elevator", "press_button", "ask_floor", "make_way")

#: How far (m) someone may stand from the cab door and still reach the buttons.
BUTTON_REACH = 1.5

#: Seconds someone who went to press the buttons for the robot keeps trying to get there.
ERRAND_PATIENCE = 20.0
#: Seconds they then stand by the buttons, at most, for the cab to come and leave again.
STAND_BY = 90.0


@dataclass
class _Errand:
    """Someone who agreed to press a button out of their reach: walking to it (``spot``), to
    press ``floor`` there, stand by and walk back ``home``."""

    person: str
    floor: int
    spot: tuple[float, float]
    home: tuple[float, float]
    since: float
    pressed_at: float | None = None
    cab_came: bool = False  # the cab opened on their floor since they pressed


@dataclass
class _PendingReply:
    due: float
    speaker: str
    text: str
    action: Callable[[], None] | None


class Conversation:
    """What the robot says and what people answer.

    Args:
        world: the world whose people listen.
        hearing_range: metres within which people hear the robot (same floor).
    """

    def __init__(self, world: World, hearing_range: float = 3.0) -> None:
        self.world = world
        self.hearing_range = hearing_range
        self.transcript: list[Utterance] = []  # everything said by anyone, in order
        self._pending: list[_PendingReply] = []
        self._errands: list[_Errand] = []
        self._heard: list[Utterance] = []
        self._called_attention: set[str] = set()
        self._floor_belief: dict[tuple[str, int], int | None] = {}  # (person, true floor)
        self._floor_said: dict[str, int] = {}  # what each person last said the floor was
        self.robot_target: int | None = None  # the floor the robot said it goes to

    def robot_says(self, text: str, to: str | None = None) -> None:
        """The robot speaks; listeners schedule their answers."""
        world = self.world
        now = world.time
        self.transcript.append(Utterance("robot", text, now))
        intent, floor = recognise_intent(text)
        if "going to floor" in text.lower() and floor is not None:
            self.robot_target = floor
        listeners = self._listeners(to)
        answered_one = False
        for person in listeners:
            behaviour = person.dialogue
            # One draw per listener keeps the random stream independent of who answers.
            draw = float(world.rng_dialogue.random())
            varied = behaviour.varied or behaviour.wrong_floor_rate > 0 or \
                behaviour.dont_know_rate > 0 or behaviour.silence_rate > 0
            # Words and silence draw from their own numbers, only in a world that varies them
            # (the helpful world's random stream stays as it was).
            words, silence = (float(world.rng_dialogue.random()),
                              float(world.rng_dialogue.random())) if varied else (0.0, 1.0)
            custom = behaviour.custom_intent(text) if behaviour.willing_to_interact else None
            if custom is not None:
                self._schedule(person, custom.say, self._then(person, custom.then, custom.name))
                continue
            if not behaviour.willing_to_interact or intent is None or intent not in behaviour.intents:
                continue
            if intent in _ONE_ANSWER and answered_one:
                continue
            if silence < behaviour.silence_rate and intent not in ("greet", "farewell"):
                continue  # heard it, and says nothing
            self._words = words
            reply, action = self._answer(person, intent, floor,
                                         draw < behaviour.compliance_for(person.mood))
            answered_one = True
            self._schedule(person, reply, action)

    def _listeners(self, to: str | None) -> list[SimPerson]:
        world = self.world
        robot = world.robot
        if to is not None:
            person = world.people_by_id.get(to)
            if person is None or person.floor != robot.floor:
                return []
            # Addressed people hear from a little farther away.
            if math.hypot(person.x - robot.x, person.y - robot.y) > 1.5 * self.hearing_range:
                return []
            return [person]
        near = [(math.hypot(p.x - robot.x, p.y - robot.y), i, p) for i, p in enumerate(world.people)
                if p.floor == robot.floor]
        return [p for d, _, p in sorted(near) if d <= self.hearing_range]

    def _answer(self, person: SimPerson, intent: str, floor: int | None,
                complies: bool) -> tuple[str, Callable[[], None] | None]:
        behaviour = person.dialogue
        world = self.world
        if intent == "greet":
            return self._say(behaviour, "greet"), None
        if intent == "farewell":
            return self._say(behaviour, "farewell"), None
        if intent == "ask_floor":
            believed = self._believed_floor(person)
            if believed is None:
                return self._say(behaviour, "dont_know"), None
            self._floor_said[person.id] = believed
            if self.robot_target is not None and believed != self.robot_target and \
                    behaviour.varied and self._words < 0.15:
                return self._say(behaviour, "not_yours"), None
            return self._say(behaviour, "ask_floor", floor=believed), None
        if intent == "confirm":
            said = self._floor_said.get(person.id)
            if said is None:
                return self._say(behaviour, "dont_know"), None
            if floor == said:
                return self._say(behaviour, "confirm_yes", floor=said), None
            return self._say(behaviour, "confirm_no", floor=said), None
        if intent == "call_elevator":
            # The hall button calls the cab to the floor where the person stands.
            return self._press(person, person.floor, complies, "call_elevator")
        if intent == "press_button":
            return self._press(person, floor, complies, "press_button")
        # make_way
        if not complies:
            return self._say(behaviour, "refuse"), None
        spot = world.step_aside_spot(person)
        if spot is None:
            return self._say(behaviour, "refuse"), None
        return self._say(behaviour, "make_way"), lambda: world.move_person_to(person.id, spot)

    def _then(self, person: SimPerson, then: str, intent: str) -> Callable[[], None] | None:
        """What a person does after answering one of the scenario's own intents."""
        world = self.world
        if then == "take_item":
            return lambda: world.handovers.append((world.time, person.id, intent))
        if then == "make_way":
            spot = world.step_aside_spot(person)
            return None if spot is None else (lambda: world.move_person_to(person.id, spot))
        return None

    def _press(self, person: SimPerson, floor: int | None, complies: bool,
               reply: str) -> tuple[str, Callable[[], None] | None]:
        behaviour = person.dialogue
        world = self.world
        if floor is None:
            return self._say(behaviour, "press_button.no_floor"), None
        if not complies:
            return self._say(behaviour, "refuse"), None
        elevator = world.elevator
        if elevator is None or floor not in elevator.floors:
            return self._say(behaviour, "press_button.out_of_reach"), None
        if not self._reaches_buttons(person):
            # Someone standing a few metres off walks over, as people do; someone walking
            # somewhere of their own (or riding) does not.
            spot = self._button_spot(person)
            if spot is None:
                return self._say(behaviour, "press_button.out_of_reach"), None
            going = [e.home for e in self._errands if e.person == person.id]
            home = going[0] if going else person.anchor or (person.x, person.y)
            return self._say(behaviour, "press_button.walk"), \
                lambda: self._go_press(person, floor, spot, home)
        return self._say(behaviour, reply, floor=floor), lambda: self._press_now(person, floor)

    def _press_now(self, person: SimPerson, floor: int) -> None:
        self.world.press_elevator(floor, person.id)
        for errand in self._errands:  # pressed again by the buttons: they stand by anew
            if errand.person == person.id and errand.pressed_at is not None:
                errand.pressed_at, errand.cab_came = self.world.time, False

    def _button_spot(self, person: SimPerson) -> tuple[float, float] | None:
        """Where a person standing in the hall goes to reach the buttons: beside the cab
        door (where hall buttons are), on their side of it, a step out into the hall; None
        for anyone not standing in the hall (walking, in the cab)."""
        elevator = self.world.elevator
        assert elevator is not None
        if person.behaviour != "static" or elevator.inside(person.x, person.y):
            return None
        x1, y1, x2, y2 = elevator.door.segment
        cx, cy = elevator.door.centre
        width = math.hypot(x2 - x1, y2 - y1)
        if width <= 1e-6:
            return None
        tx, ty = (x2 - x1) / width, (y2 - y1) / width
        xmin, ymin, xmax, ymax = elevator.cab
        nx, ny = cx - 0.5 * (xmin + xmax), cy - 0.5 * (ymin + ymax)  # out of the cab
        norm = math.hypot(nx, ny) or 1.0
        nx, ny = nx / norm, ny / norm
        side = 1.0 if (person.x - cx) * tx + (person.y - cy) * ty >= 0 else -1.0
        beside = 0.5 * width + 0.5
        return (cx + side * beside * tx + 0.3 * nx, cy + side * beside * ty + 0.3 * ny)

    def _go_press(self, person: SimPerson, floor: int, spot: tuple[float, float],
                  home: tuple[float, float]) -> None:
        self._errands = [e for e in self._errands if e.person != person.id]  # asked anew
        self._errands.append(_Errand(person.id, floor, spot, home, self.world.time))
        self.world.move_person_to(person.id, spot)

    def _run_errands(self) -> None:
        """People who went to press a button for the robot: they press once within reach,
        then stand by the buttons until the cab has come and left again (the robot, alone
        in the cab, may ask for its floor too) or ``STAND_BY`` s have passed, and go back
        where they stood. An errand someone else changed (the person was sent elsewhere) is
        over."""
        world = self.world
        elevator = world.elevator
        kept = []
        for errand in self._errands:
            person = world.people_by_id.get(errand.person)
            if person is None or person.behaviour != "static" or person.anchor != errand.spot:
                continue
            if errand.pressed_at is None:
                if world.time - errand.since > ERRAND_PATIENCE:
                    world.move_person_to(person.id, errand.home)
                    continue
                if math.hypot(person.x - errand.spot[0], person.y - errand.spot[1]) <= 0.3 \
                        or self._reaches_buttons(person):
                    world.press_elevator(errand.floor, person.id)
                    errand.pressed_at = world.time
            else:
                assert elevator is not None
                if not elevator.moving and elevator.floor == person.floor and \
                        elevator.door.is_open:
                    errand.cab_came = True
                if (errand.cab_came and elevator.moving) or \
                        world.time - errand.pressed_at > STAND_BY:
                    world.move_person_to(person.id, errand.home)
                    continue
            kept.append(errand)
        self._errands = kept

    def _say(self, behaviour: Any, key: str, **values: object) -> str:
        return behaviour.reply(key, getattr(self, "_words", 0.0), **values)

    def _believed_floor(self, person: SimPerson) -> int | None:
        """The floor the person thinks the cab is at: sometimes not sure, sometimes wrong
        (one above or below), drawn once per floor so that they say the same when asked
        again."""
        true = self._floor_of(person)
        key = (person.id, true)
        if key not in self._floor_belief:
            behaviour = person.dialogue
            believed: int | None = true
            if behaviour.wrong_floor_rate > 0 or behaviour.dont_know_rate > 0:
                rng = self.world.rng_dialogue
                unsure, wrong, up = (float(v) for v in rng.random(3))
                floors = list(self.world.elevator.floors) if self.world.elevator else [true]
                if unsure < behaviour.dont_know_rate:
                    believed = None
                elif wrong < behaviour.wrong_floor_rate:
                    near = [f for f in (true + 1, true - 1) if f in floors] or [true]
                    believed = near[0] if up < 0.5 or len(near) == 1 else near[1]
            self._floor_belief[key] = believed
        return self._floor_belief[key]

    def _floor_of(self, person: SimPerson) -> int:
        elevator = self.world.elevator
        if elevator is not None and elevator.inside(person.x, person.y) and elevator.moving:
            return elevator.floor
        return person.floor

    def _reaches_buttons(self, person: SimPerson) -> bool:
        elevator = self.world.elevator
        assert elevator is not None
        if elevator.inside(person.x, person.y):
            return True
        cx, cy = elevator.door.centre
        return math.hypot(person.x - cx, person.y - cy) <= BUTTON_REACH

    def _schedule(self, person: SimPerson, text: str, action: Callable[[], None] | None) -> None:
        due = self.world.time + person.dialogue.response_delay
        self._pending.append(_PendingReply(due, person.id, text, action))

    def step(self) -> None:
        """Deliver due answers and let attention callers greet a robot passing by."""
        world = self.world
        now = world.time
        if self._pending:
            due = [r for r in self._pending if r.due <= now + 1e-9]
            if due:
                self._pending = [r for r in self._pending if r.due > now + 1e-9]
                for reply in due:
                    self._deliver(reply)
        if self._errands:
            self._run_errands()
        robot = world.robot
        for person in world.people:
            behaviour = person.dialogue
            if not behaviour.attention_caller or not behaviour.willing_to_interact:
                continue
            d = math.hypot(person.x - robot.x, person.y - robot.y) if person.floor == robot.floor \
                else math.inf
            if d <= behaviour.attention_distance and person.id not in self._called_attention:
                self._called_attention.add(person.id)
                self._schedule(person, behaviour.reply("attention"), None)
            elif d > behaviour.attention_distance + 1.0:
                self._called_attention.discard(person.id)  # re-armed once the robot has left

    def _deliver(self, reply: _PendingReply) -> None:
        world = self.world
        person = world.people_by_id.get(reply.speaker)
        if person is not None and person.floor == world.robot.floor:
            world.face_robot(person)
            utterance = Utterance(reply.speaker, reply.text, world.time)
            self._heard.append(utterance)
            self.transcript.append(utterance)
        if reply.action is not None:
            reply.action()

    def heard(self) -> list[Utterance]:
        """What the robot heard since the last call."""
        out, self._heard = self._heard, []
        return out
