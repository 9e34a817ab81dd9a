"""``ask_floor``: ask which floor this is and decide from what people say; succeed only at the target."""

from __future__ import annotations

import math
from typing import Any

from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.elevator.floor_belief import FloorBelief
from cogarch.tier3_actions.elevator.geometry import Point, floor_number
from cogarch.tier4_skills.dialogue.understanding import Reading

#: Ordinals for the confirming question ("Did you say the third floor?").
_ORDINALS = {0: "ground", 1: "first", 2: "second", 3: "third", 4: "fourth", 5: "fifth"}


def floor_words(floor: int) -> str:
    """How the robot names a floor in a question: "the third floor", "floor 7"."""
    word = _ORDINALS.get(floor)
    return f"the {word} floor" if word else f"floor {floor}"


class AskFloorAction(ElevatorAction):
    """``ask_floor(?r ?e ?f)``: ask which floor this is; succeed only at the target floor.

    The robot asks everyone in earshot first, then the riders one by one, until its
    :class:`FloorBelief` decides: two sources agree and none disagrees, or nobody else is
    left to ask. An answer it is not sure of ("I think it's two", "Floor three?") gets a
    confirming question to the same person ("Did you say the second floor?"); an answer
    that names no floor ("No idea") moves on to the next person.

    A wrong floor retracts ``cab_stopped`` (this stop is judged) and ``floor_requested`` (the
    robot's floor may have been served unseen) and fails, so the executive replans to ask for
    the button again and wait for the next stop, and the floor of this stop is ruled out at
    the next.
    Doors that close before the robot decided end the stop the same way.

    Args:
        second_opinions: people asked for a second opinion before one answer must do.

    Attributes:
        recognitions: (time, floor) for every floor decided.
        answers: (time, speaker, reading) of every answer heard.
    """

    name = "ask_floor"
    pddl_action = "ask_floor"
    default_timeout = 25.0
    # The doors stay open for a limited time: a floor question gets a quick answer or none.
    default_answer_timeout = 3.5

    def __init__(self, name: str | None = None, *, second_opinions: int = 1,
                 **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.second_opinions = int(second_opinions)
        self.recognitions: list[tuple[float, int]] = []
        self.answers: list[tuple[float, str, Reading]] = []

    def begin(self) -> None:
        self.floor = floor_number(self.arguments[2])
        node = self.graph.node(self.elevator_symbol())
        last = node.get("last_stop_floor")
        ruled_out = {int(last)} if last is not None else (
            {int(node["boarded_floor"])} if node.get("boarded_floor") is not None else set())
        self.belief = FloorBelief(self.floor, frozenset(ruled_out))
        ride = self.ride_floors()
        if ride is not None:
            self.belief.ride(*ride)
        self._asked: list[str] = []            # speakers who answered or were asked
        self._asked_points: list[Point] = []   # where they stood
        self._riders = [(float(p[0]), float(p[1])) for p in node.get("riders_seen") or []]
        self._confirming: dict[str, int] = {}  # voice (or speaker) -> floor asked back about
        self._nobody_else_since: float | None = None
        self._asked_since_vote = 0
        self._votes_seen = 0

    # ------------------------------------------------------------------ listening
    def _where(self, node: str) -> Point | None:
        try:
            x, y, _ = self.graph.pose2d(node)
        except Exception:  # noqa: BLE001 - a speaker node has no pose
            return None
        return (x, y)

    def _heard_from(self, speaker: str) -> None:
        if speaker not in self._asked:
            self._asked.append(speaker)
        where = self._where(speaker)
        if where is not None:
            self._asked_points.append(where)

    def listen(self, speaker: str, reading: Reading, voice: str | None = None) -> None:
        """Take one answer into the belief, or ask back.

        Args:
            speaker: the graph node the answer is attributed to (whom to ask back).
            voice: whose voice it was as the robot adapter heard it (the simulator's person,
                a speech recogniser's speaker id): one voice is one source, even when the
                attribution to tracked people changes.
        """
        self.answers.append((self.now, speaker, reading))
        source = voice or speaker
        self._heard_from(speaker)
        addressable = speaker if self._is_person(speaker) else None
        # Questions back are kept by voice too: the same person's yes may come attributed
        # to another node (their track, once the tracker has them) than their answer did.
        if reading.floor is not None:
            asked_back = self._confirming.pop(source, None)
            if reading.confident or asked_back is not None:
                # Confident, or the second word of someone asked back: saying the same
                # floor again confirms it.
                confidence = 0.9 if asked_back == reading.floor else reading.confidence
                self.belief.hear(source, reading.floor, max(confidence, reading.confidence))
            else:
                self._confirming[source] = reading.floor
                self.ask(f"Did you say {floor_words(reading.floor)}?", addressable)
            return
        if source in self._confirming:
            floor = self._confirming.pop(source)
            if reading.intent == "agree":
                self.belief.hear(source, floor, 0.9)
            return  # a no without a floor: they did not mean it; ask someone else
        if reading.intent == "answer" and reading.relative is not None:
            # "The next one": this is not the robot's floor.
            self.belief.hear(source, None, reading.confidence)
        elif reading.intent == "question" and self._clarified < 1:
            self._clarified += 1
            self.ask(f"I am going to floor {self.floor}. Could you tell me which floor this "
                     f"is?", addressable)

    # ------------------------------------------------------------------ asking
    def next_person(self) -> tuple[str | None, Point | None]:
        """A tracked person in or by the cab not asked yet, else a rider seen on the way in."""
        assert self.geometry is not None
        cx, cy = self.geometry.door_centre

        def fresh(p: Point) -> bool:
            return all(math.hypot(p[0] - a[0], p[1] - a[1]) > 0.5 for a in self._asked_points)

        x, y, _ = self.pose()
        near = [(math.hypot(px - x, py - y), node, (px, py)) for node, px, py in self.people()
                if node not in self._asked and fresh((px, py)) and (
                    self.geometry.inside(px, py, margin=0.3) or math.hypot(px - cx, py - cy) <= 1.5)]
        if near:
            _, node, where = min(near)
            return node, where
        riders = [p for p in self._riders if fresh(p)]
        return (None, riders[0]) if riders else (None, None)

    def ask_next(self) -> bool:
        """Ask the next person; False when nobody is left to ask."""
        text = "Excuse me, which floor is this?"
        if self.belief.votes:
            self._asked_since_vote += 1
        node, where = self.next_person()
        if node is not None:
            self._asked.append(node)
            if where is not None:
                self._asked_points.append(where)
            self.ask(text, node)
            return True
        if where is not None:
            self._asked_points.append(where)
            self.ask_towards(text, where)
            return True
        return False

    # ------------------------------------------------------------------ deciding
    def tick(self) -> None:
        assert self.geometry is not None
        if self.doors_closed():
            self.end_stop(None)
            self.abort("the doors closed before the robot knew which floor this is")
            return
        for heard, reading in self.new_readings():
            self.listen(heard.speaker, reading, getattr(heard, "heard_as", None))
        # One confident answer must do when nobody else is left, or when the next ones
        # asked (``second_opinions``) said nothing new.
        nobody_else = (self._nobody_else_since is not None and
                       self.now - self._nobody_else_since >= 1.0) or \
            (self._asked_since_vote >= self.second_opinions and not self.question_pending)
        if not self.decide(nobody_else):
            self.ask_on()

    def decide(self, nobody_else: bool) -> bool:
        """Act on the belief: succeed at the target or end the stop elsewhere; False when
        it cannot decide yet."""
        votes = len(self.belief.votes)
        if votes != self._votes_seen:
            self._votes_seen, self._asked_since_vote = votes, 0
        decision = self.belief.decision(nobody_else)
        if decision == "target":
            self.note_floor_here(self.floor)
            self.graph.update_node(self.elevator_symbol(), last_stop_floor=self.floor)
            self.recognitions.append((self.now, self.floor))
            self.dialogue.say(f"Floor {self.floor}, this is my floor. Thank you!")
            self.succeed()
            return True
        if decision == "other":
            _, _, other = self.belief.support()
            if other is not None:
                self.recognitions.append((self.now, other))
            self.dialogue.say((f"Floor {other}, thank you. " if other is not None else
                               "Thank you. ") + f"Mine is floor {self.floor}.")
            self.end_stop(other)
            self.note_floor_here(other)
            # The robot cannot see the buttons: its floor may have been served while it was
            # not looking (a wrong answer at its stop), or never pressed (nobody agreed when
            # the cab stopped while the robot asked). It asks again: riders, or whoever is
            # at the open doors when it rides alone (waiting for a served floor, alone in
            # an idle cab, it waited until the time ran out).
            self.retract("floor_requested", self.arguments[1], self.arguments[2])
            self.abort(f"this is floor {other}, not floor {self.floor}" if other is not None
                       else f"this is not floor {self.floor}")
            return True
        return False

    def ask_on(self) -> None:
        """Ask the first question, or the next person, unless a question is pending."""
        if self.done or self.question_pending or self._confirming:
            if self._confirming and not self.question_pending:
                self._confirming.clear()  # no answer to the question back
            return
        if not self._asked and not self._asked_points and self._question_at == -math.inf:
            # Anyone in the cab or at the door knows the floor: speak to whoever hears.
            self.ask("Excuse me, which floor is this?", None)
            return
        if not self.ask_next() and self._nobody_else_since is None:
            self._nobody_else_since = self.now
            if not self.belief.votes:
                # Nobody answered anyone: ask everyone again.
                self._asked, self._asked_points = [], []
                self._nobody_else_since = None
                self.ask("Excuse me, does anyone know which floor this is?", None)

    def end_stop(self, floor: int | None) -> None:
        """This stop is judged: the replan waits for the next one, where this floor is
        ruled out."""
        self.graph.update_node(self.elevator_symbol(), stop_judged_at=self.now,
                               last_stop_floor=floor)
        self.retract("cab_stopped", self.arguments[1])

    def on_timeout(self) -> None:
        """Out of time: act on a single confident answer rather than on none."""
        self.decide(nobody_else=True)

    def waiting_for(self) -> str:
        yes, no, _ = self.belief.support()
        if not self.belief.votes:
            return "nobody said which floor this is"
        return f"the answers did not agree on which floor this is (for floor {self.floor}: " \
               f"{yes:.2f}, against: {no:.2f})"
