"""``wait_doors``: face the door, wait until it opens and the people getting out and in have passed."""

from __future__ import annotations

import math
from typing import Any

from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.facing import stop, turn_towards


class WaitDoorsAction(ElevatorAction):
    """``wait_doors(?r ?e ?wp ?f)``: face the door and wait until it opens and people have passed.

    Succeeds once the laser sees through the doorway and for ``clear_time`` seconds nobody
    tracked has stood in the doorway or walked in the cab or in front of it (riders got out,
    the waiting people got in). Someone
    standing still in the doorway for ``blocker_patience`` seconds is asked to step aside. On
    a timeout before the doors were seen open, the call is retracted, so the replan asks for
    the elevator again; so it is when the doors, once seen open, are seen shut again for
    ``closed_again_after`` seconds (that call was served; the action fails at once).

    Args:
        clear_time: seconds the doorway must stay free of people.
        blocker_patience: seconds before asking a person who stands in the doorway to move.
        closed_again_after: seconds of doors seen shut, after being open, before giving up.
    """

    name = "wait_doors"
    pddl_action = "wait_doors"
    default_timeout = 45.0

    def __init__(self, name: str | None = None, *, clear_time: float = 1.5,
                 blocker_patience: float = 5.0, closed_again_after: float = 1.0,
                 **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.closed_again_after = float(closed_again_after)
        self.clear_time = float(clear_time)
        self.blocker_patience = float(blocker_patience)
        self._open_since: float | None = None
        self._clear_since: float | None = None

    def begin(self) -> None:
        self._open_since = None
        self._clear_since = None
        self._blocked_since: float | None = None
        self._asked_aside_at = -math.inf
        self._seen_open = False  # the doors opened during this wait (the call was served)
        self._closed_since: float | None = None

    def in_doorway(self) -> list[str]:
        """Tracked people standing in or walking through the doorway (either side)."""
        assert self.geometry is not None
        cx, cy = self.geometry.door_centre
        half = 0.5 * self.geometry.door_width
        return [node for node, x, y in self.people()
                if abs(x - cx) <= half and self.geometry.distance_to_door_line(x, y) <= 0.5]

    def doorway_busy(self) -> bool:
        """People stand in the doorway or walk in or out of the cab."""
        return bool(self.in_doorway()) or bool(self.people_moving_by_the_cab())

    def standing_in_the_way(self) -> list[str]:
        """Tracked people standing still in the doorway or right in front of it."""
        assert self.geometry is not None
        cx, cy = self.geometry.door_centre
        half = 0.5 * self.geometry.door_width + 0.1
        out = []
        for node, x, y in self.people():
            vx, vy = (self.graph.node(node).get("velocity") or (0.0, 0.0))[:2]
            if abs(x - cx) <= half and self.geometry.distance_to_door_line(x, y) <= 1.0 \
                    and not self.geometry.inside(x, y, margin=-0.3) and math.hypot(vx, vy) < 0.15:
                out.append(node)
        return out

    def standing_in_front(self) -> list[str]:
        """Who of ``standing_in_the_way`` stands on the hall side (riders standing at the
        front of the cab are not in the way)."""
        assert self.geometry is not None
        where = {node: (x, y) for node, x, y in self.people()}
        return [node for node in self.standing_in_the_way()
                if node in where and not self.geometry.inside(*where[node], margin=0.05)]

    def doors_look_open(self) -> bool:
        """The laser sees through the doorway, or, with the doorway hidden behind people, the
        camera sees people inside the cab (only possible through open doors)."""
        view = self.door_view()
        if view is None:
            return bool(self.people_in_cab())
        return view

    def ask_blocker_aside(self) -> None:
        """Someone standing still in the doorway for long blocks everybody: ask them to move."""
        standing = self.standing_in_the_way()
        if not standing:
            self._blocked_since = None
            return
        if self._blocked_since is None:
            self._blocked_since = self.now
        if self.now - self._blocked_since >= self.blocker_patience and \
                self.now - self._asked_aside_at >= 4.0:
            self.speak("Excuse me, could you please step aside from the door? "
                       "People need to get through.", standing[0])
            self._asked_aside_at = self.now

    def tick(self) -> None:
        assert self.geometry is not None
        if not turn_towards(self.runtime, self.geometry.door_centre, tolerance=0.2):
            return
        self.ask_blocker_aside()
        view = self.door_view()
        # Doors seen open and then seen shut for a moment: this call was served and is over
        # (the cab may be leaving). Waiting on would wait for nothing: retract the call, so
        # the replan asks someone to call the cab again.
        if view is False and self._seen_open:
            if self._closed_since is None:
                self._closed_since = self.now
            if self.now - self._closed_since >= self.closed_again_after:
                self.retract("elevator_called", self.arguments[1], self.arguments[3])
                stop(self.runtime)
                self.abort("the doors closed again before the doorway was clear")
                return
        else:
            self._closed_since = None
        if not self.doors_look_open():
            self._open_since = None
            self._clear_since = None
            return
        self._seen_open = True
        if self._open_since is None:
            self._open_since = self.now
        # Someone standing right in front of the door is in the way of the robot and of the
        # people getting out, even when not quite in the doorway: not clear yet.
        if self.doorway_busy() or self.standing_in_front():
            self._clear_since = None
            return
        if self._clear_since is None:
            self._clear_since = self.now
        if self.now - self._clear_since >= self.clear_time:
            self.succeed()

    def on_timeout(self) -> None:
        if not self._seen_open:
            self.retract("elevator_called", self.arguments[1], self.arguments[3])

    def waiting_for(self) -> str:
        return "the doors did not open" if not self._seen_open else \
            "people kept passing through the doorway"

