"""Fault variants of the elevator challenge, injected into the simulated world while it runs."""

from __future__ import annotations

from dataclasses import replace

from cogarch.components import Component


class ElevatorFaults(Component):
    """Makes the world misbehave the way the robot must cope with.

    - ``doors_stay_closed``: the first time the cab opens on the robot's floor, the doors
      shut again at once (the call is lost; the robot must notice and ask again).
    - ``door_blocked``: ``blocker`` stands in the doorway on the hall side and steps aside,
      beside the door, only once asked (and willing: they answer "go ahead").
    - ``no_press``: everybody refuses the robot's first request to press a button (it must
      ask again, or someone else).
    - ``no_answer``: nobody answers the robot's first request to press a button (it must
      time out and ask again). With both, the first request meets silence, the second a no.

    The request faults sit between the robot's voice and the simulated people's ears: people
    decide their answer when they hear the robot, so the fault changes how they listen to
    that one request and nothing else.

    Args:
        world: the simulated world.
        faults: the variants to inject.
        blocker: the person who blocks the door (``door_blocked``).
    """

    name = "elevator_faults"
    rate_hz = 20.0

    def __init__(self, world, faults: tuple[str, ...], blocker: str | None = None,  # type: ignore[no-untyped-def]
                 name: str | None = None) -> None:
        super().__init__(name)
        self.world = world
        self.faults = tuple(faults)
        self.blocker = blocker
        self.log: list[tuple[float, str]] = []
        self._released = False
        self._heard = 0  # transcript lines already looked at
        self._doors_done = "doors_stay_closed" not in self.faults
        self._press_done = "no_press" not in self.faults
        self._answer_done = "no_answer" not in self.faults
        if blocker is not None:
            person = world.people_by_id[blocker]
            door = world.elevator.door
            cx, cy = door.centre
            # On the hall side, right at the door: in everybody's way.
            person.behaviour = "static"
            person.x, person.y = cx, cy + 0.33
            person.anchor = (person.x, person.y)
            person.floor = world.robot.floor
            self.log.append((world.time, f"{blocker} blocks the doorway"))

    def on_activate(self) -> None:
        conversation = self.world.conversation
        if not getattr(conversation.robot_says, "_fault_wrapper", False):
            original = conversation.robot_says

            def robot_says(text: str, to: str | None = None) -> None:
                self._hear(original, text, to)

            robot_says._fault_wrapper = True  # type: ignore[attr-defined]
            conversation.robot_says = robot_says  # type: ignore[method-assign]

    def _hear(self, original, text: str, to: str | None) -> None:  # type: ignore[no-untyped-def]
        """People hear the robot; the first request to press meets the injected fault."""
        change: dict[str, object] = {}
        if "press" in text.lower():
            if not self._answer_done:
                change, self._answer_done = {"willing_to_interact": False}, True
                self.log.append((self.world.time, f"nobody answers {text!r}"))
            elif not self._press_done:
                change, self._press_done = {"compliance": 0.0}, True
                self.log.append((self.world.time, f"everybody refuses {text!r}"))
        saved = [(p, p.dialogue) for p in self.world.people]
        if change:
            for person, dialogue in saved:
                person.dialogue = replace(dialogue, **change)  # type: ignore[arg-type]
        try:
            original(text, to)  # answers are decided now, by who hears what
        finally:
            for person, dialogue in saved:
                person.dialogue = dialogue

    def _release_blocker(self) -> None:
        """Once the blocker agrees to make way, they go and stand beside the door."""
        world = self.world
        if self.blocker is None or self._released:
            return
        transcript = world.conversation.transcript
        new = transcript[self._heard:]
        self._heard = len(transcript)
        if any(u.speaker == self.blocker and u.text in _make_way_replies() for u in new):
            person = world.people_by_id[self.blocker]
            cx, cy = world.elevator.door.centre
            # Beside the door, still by the buttons: first straight out of the doorway onto
            # the hall side (where they may have been pushed into it), then sideways along
            # the front of the cab. Heading straight for the spot would walk them into the
            # door jamb, where the crowd model pins them in everybody's way.
            person.behaviour = "walk"
            person.waypoints = [(person.x, max(person.y, cy + 0.45)), (cx + 0.8, cy + 0.45),
                                (cx + 1.3, cy + 0.4)]
            person.waypoint_index = 0
            person.loop = False
            person.wait = 0.0
            person.wait_until = 0.0
            person.speed = 0.8
            self._released = True
            self.log.append((world.time, f"{self.blocker} steps aside"))

    def step(self) -> None:
        world = self.world
        self._release_blocker()
        cab = world.elevator
        if not self._doors_done and cab.floor == world.robot.floor and not cab.moving \
                and cab.door.state == "opening":
            cab.door.close()
            cab.requests = [f for f in cab.requests if f != cab.floor]
            self._doors_done = True
            self.log.append((world.time, "the doors stay closed"))


def _make_way_replies() -> set[str]:
    """Every way a simulated person agrees to make way (fixed and varied replies)."""
    from cogarch.sim.dialogue_behaviour import DEFAULT_REPLIES, load_reply_corpus

    return {DEFAULT_REPLIES["make_way"], *load_reply_corpus().get("make_way", ())}
