"""Finding someone to ask: look around, face the best-placed person, ask them by name."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from cogarch.tier3_actions.elevator.geometry import Point
from cogarch.tier3_actions.facing import stop, turn_towards

if TYPE_CHECKING:
    from cogarch.tier3_actions.elevator.base import ElevatorAction


class HelperSearch:
    """Finding someone to ask: look around, face the best-placed person, ask them by name.

    The camera sees a narrow cone and the tracker forgets people it has not seen for a
    moment, so the robot remembers where it saw people during the search, turns to the best
    one (by ``rank``) until the tracker has them again, and addresses that track. A refusal
    or no answer moves on to the next; when everyone was asked, it looks around again.
    Someone who ignored the robot twice (no answer at all) is not asked again: people who
    walk about would otherwise look like someone new at every round.

    Args:
        action: the elevator action searching.
        look_headings: map-frame headings (rad) to look along, in order.
        rank: sort key of a remembered (x, y); lower is better.
        pause: seconds between two rounds of asking everybody.
    """

    def __init__(self, action: ElevatorAction, look_headings: Sequence[float],
                 rank: Any, pause: float = 4.0) -> None:
        self.action = action
        self.pause = pause
        self._round_over: float | None = None
        self.look_headings = list(look_headings)
        self.rank = rank
        self.seen: dict[str, Point] = {}
        self.asked: list[Point] = []
        self._looking = list(self.look_headings)
        self._facing_since: float | None = None
        self.target: Point | None = None
        self.asked_nodes: set[str] = set()     # this round
        self.ignored: dict[str, int] = {}      # node -> questions left unanswered
        self._last_asked: str | None = None
        self._answered = False

    def answered(self, node: str) -> None:
        """Someone answered (the action tells the search, whatever the answer)."""
        if node == self._last_asked:
            self._answered = True

    def remember(self) -> None:
        for node, x, y in self.action.people():
            self.seen[node] = (x, y)

    def _candidates(self) -> list[Point]:
        points = [p for node, p in self.seen.items()
                  if node not in self.asked_nodes and self.ignored.get(node, 0) < 2 and
                  all(math.hypot(p[0] - a[0], p[1] - a[1]) > 0.5 for a in self.asked)]
        # One point per person: tracks of one body may have been renamed while turning.
        unique: list[Point] = []
        for p in sorted(points, key=self.rank):
            if all(math.hypot(p[0] - q[0], p[1] - q[1]) > 0.5 for q in unique):
                unique.append(p)
        return unique

    def step(self, text: str) -> None:
        """Look, face or ask; call every tick while no question is pending."""
        action = self.action
        if self._last_asked is not None and not self._answered:
            self.ignored[self._last_asked] = self.ignored.get(self._last_asked, 0) + 1
        self._last_asked = None
        self.remember()
        if self._looking:
            x, y, _ = action.pose()
            heading = self._looking[0]
            if turn_towards(action.runtime, (x + math.cos(heading), y + math.sin(heading)),
                            tolerance=0.2):
                self._looking.pop(0)
            return
        candidates = self._candidates()
        if not candidates:
            if self.asked or not self.seen:
                # Everyone was asked: give people a moment before asking round again.
                if self._round_over is None:
                    self._round_over = action.now
                if action.now - self._round_over < self.pause:
                    return
                self._round_over = None
                self.asked, self.seen, self.asked_nodes = [], {}, set()
                self._looking = list(self.look_headings)
                if not self._looking:  # nowhere to look: speak to whoever hears
                    action.ask(text, None)
            return
        target = candidates[0]
        if self.target is None or math.hypot(target[0] - self.target[0],
                                             target[1] - self.target[1]) > 0.5:
            self.target, self._facing_since = target, None
        if not turn_towards(action.runtime, target, tolerance=0.25):
            return
        stop(action.runtime)
        if self._facing_since is None:
            self._facing_since = action.now
        visible = [(node, px, py) for node, px, py in action.people()
                   if math.hypot(px - target[0], py - target[1]) <= 0.7]
        if visible:
            node = min(visible, key=lambda v: math.hypot(v[1] - target[0], v[2] - target[1]))[0]
            self.asked.append(target)
            self.asked_nodes.add(node)
            self._last_asked, self._answered = node, False
            action.ask(text, node)
        elif action.now - self._facing_since > 1.5:  # they left: forget them
            self.asked.append(target)

