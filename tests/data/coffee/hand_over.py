"""The coffee robot's plug-in action: hand the cup over and wait until it is taken."""

from __future__ import annotations

from typing import Any

from cogarch.errors import CogarchError
from cogarch.tier3_actions.base import ActionComponent


class HandOverAction(ActionComponent):
    """``hand_over(?r ?wp ?p)``: offer the cup to ``?p`` and succeed when they answer.

    Args:
        timeout: seconds to wait for the person to take the cup.
        offer: what the robot says.
    """

    name = "hand_over"
    pddl_action = "hand_over"
    dependencies = ("dialogue", "people_detector")

    def __init__(self, name: str | None = None, *, timeout: float = 20.0,
                 offer: str = "Here is your coffee, please take the cup",
                 **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        if not timeout > 0:
            raise ValueError(f"timeout must be > 0 s, got {timeout}")
        self.timeout = float(timeout)
        self.offer = offer
        self.person = ""
        self._started = 0.0

    #: Seconds to wait for the person to be tracked before offering to whoever is near.
    find_time = 5.0

    def on_start(self) -> None:
        self.person = self.arguments[2]
        self._started = self.now
        self._offered = False

    def _offer(self) -> None:
        # "alice" is a graph node once the tracker's track is bound to her
        # (cogarch.sim.identities); until then the robot speaks to whoever is near.
        to = self.person if self.graph.has_node(self.person) else None
        self.dependency("dialogue").say(self.offer, to=to)
        self._offered = True
        self._started = self.now
        self.log.info("offered the cup to %s", self.person)

    def step(self) -> None:
        if self.done:
            return
        if not self._offered:
            if self.graph.has_node(self.person) or self.now - self._started > self.find_time:
                self._offer()
            return
        for heard in self.dependency("dialogue").listen(since=self._started):
            if self._is_person(heard.speaker):
                self.log.info("%s took the cup after %.1f s", self.person,
                              self.now - self._started)
                self.succeed()
                return
        if self.now - self._started > self.timeout:
            self.abort(f"{self.person} did not take the cup within {self.timeout:g} s")

    def _is_person(self, node: str) -> bool:
        """The speaker's track is bound to the person the plan names."""
        if node == self.person:
            return True
        try:
            return self.graph.node(node).get("name") == self.person
        except CogarchError:
            return False
