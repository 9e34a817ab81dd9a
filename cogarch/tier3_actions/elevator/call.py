"""``call_elevator``: ask someone by the door to press the call button (the robot may not)."""

from __future__ import annotations

import math

from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.elevator.geometry import floor_number
from cogarch.tier3_actions.elevator.search import HelperSearch


class CallElevatorAction(ElevatorAction):
    """``call_elevator(?r ?e ?wp ?f)``: ask someone by the door to press the call button.

    The robot asks the tracked person nearest to the door (who can reach the buttons), and
    the next one when the answer is no or does not come; the call is made when someone
    agrees. People may also have called the cab already: doors seen open count as called.
    """

    name = "call_elevator"
    pddl_action = "call_elevator"
    default_timeout = 60.0

    def begin(self) -> None:
        assert self.geometry is not None
        self.floor = floor_number(self.arguments[3])
        x, y, _ = self.pose()
        cx, cy = self.geometry.door_centre
        door = math.atan2(cy - y, cx - x)
        door_xy = self.geometry.door_centre
        # The buttons are by the door: whoever stands nearest to it is asked first.
        self.search = HelperSearch(self, [door - 0.8, door + 0.8, door],
                                   lambda p: math.hypot(p[0] - door_xy[0], p[1] - door_xy[1]))

    def tick(self) -> None:
        assert self.geometry is not None
        if self.doorway_open():
            self.succeed()
            return
        request = (f"Excuse me, could you please press the elevator button for floor "
                   f"{self.floor}? I am not allowed to press it myself.")
        for heard, reading in self.new_readings("request"):
            self.search.answered(heard.speaker)
            verdict = self.judge_request(heard, reading, request)
            if verdict == "agreed":
                self.succeed()
                return
            if verdict == "next":
                self._question_at = -math.inf  # ask the next person now
                self._clarified = 0
        if not self.question_pending:
            self.search.step(request)

    def waiting_for(self) -> str:
        return "nobody agreed to call the elevator"

