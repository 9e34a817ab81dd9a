"""``ask_press``: announce the target floor and ask a rider to press its button."""

from __future__ import annotations

import math

from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.elevator.geometry import Point, floor_number
from cogarch.tier3_actions.elevator.search import HelperSearch


class AskPressAction(ElevatorAction):
    """``ask_press(?r ?e ?f)``: announce the target floor and ask a rider to press its button.

    Asks whoever hears first, then each rider it saw on the way in (nearest first), all
    without turning away from the door, which it keeps watching; when they all refused or
    stayed silent, it looks round for the riders and asks them one after the other until one
    agrees. If the cab stops somewhere new meanwhile (doors open), the robot turns to
    finding out which floor that is (``cab_stopped``; the request noted as not confirmed,
    so that a wrong floor has it asked for again).
    """

    name = "ask_press"
    pddl_action = "ask_press"
    default_timeout = 45.0

    def begin(self) -> None:
        self.floor = floor_number(self.arguments[2])
        self.graph.update_node(self.elevator_symbol(), press_unconfirmed=False)
        self.dialogue.say(f"I am going to floor {self.floor}.")
        self._question_at = -math.inf
        self._broadcasts = 0
        seen = self.graph.node(self.elevator_symbol()).get("riders_seen") or []
        x0, y0, _ = self.pose()
        self._riders: list[Point] = sorted(((float(p[0]), float(p[1])) for p in seen),
                                           key=lambda p: math.hypot(p[0] - x0, p[1] - y0))
        assert self.geometry is not None
        x, y, yaw = self.pose()
        # The riders stand around the robot: look towards each corner of the cab in turn.
        xmin, ymin, xmax, ymax = self.geometry.cab
        corners = [(xmin + 0.3, ymin + 0.3), (xmax - 0.3, ymin + 0.3), (xmax - 0.3, ymax - 0.3),
                   (xmin + 0.3, ymax - 0.3)]
        bearings = sorted((math.atan2(cy - y, cx - x) for cx, cy in corners),
                          key=lambda b: (b - yaw) % (2 * math.pi))
        self.search = HelperSearch(self, bearings, lambda p: math.hypot(p[0] - x, p[1] - y))

    def stopped_meanwhile(self) -> bool:
        """The cab stopped somewhere new, doors open, before anyone agreed to press (riders
        pressed their own floors, or someone called the cab): True once the doors are
        settled open (:meth:`doors_open`) at a stop not judged yet. (Not every scan: with
        someone in the open doorway most cannot tell, and the stop passed unnoticed.)"""
        return self.doors_open() and self.new_stop()

    def tick(self) -> None:
        text = f"Could you please press the button for floor {self.floor}?"
        if self.stopped_meanwhile():
            # This may be the robot's floor: find out which floor it is now (ask_floor, with
            # whoever is at the door), rather than ask on for the button while the stop
            # passes. The request is noted as not confirmed: a wrong floor asks again.
            self.graph.update_node(self.elevator_symbol(), press_unconfirmed=True)
            self.kb.add_fact(("cab_stopped", self.arguments[1]))
            self.succeed()
            return
        for heard, reading in self.new_readings("request"):
            self.search.answered(heard.speaker)
            verdict = self.judge_request(heard, reading, text)
            if verdict == "agreed":
                self.dialogue.say("Thank you!")
                self.succeed()
                return
            if verdict == "next":
                self._question_at = -math.inf  # ask the next rider now
                self._clarified = 0
        if not self.question_pending:
            if self._broadcasts < 1:
                # The riders are all within earshot: ask without turning from the door.
                self._broadcasts += 1
                self.ask(text, None)
            elif self._riders:
                # Then each rider seen on the way in, in turn, still facing the door.
                self.ask_towards(text, self._riders.pop(0))
            else:
                self.search.step(text)

    def waiting_for(self) -> str:
        return "nobody in the cab agreed to press the button"

