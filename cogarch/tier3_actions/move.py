"""The ``move`` action: drive to a waypoint with the navigation skill."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cogarch.errors import CogarchError
from cogarch.tier3_actions.base import ActionComponent
from cogarch.tier3_actions.symbols import ParameterRoles, pose_in_map


class MoveAction(ActionComponent):
    """``move(?r ?from ?to)``: navigate to the destination waypoint's pose in the graph.

    The waypoint symbol becomes the pose of its transform arc ``map -> <waypoint>``; the
    navigation skill (a dependency, activated with the action) drives there; its progress is
    the action's, and its failure (no path, stuck after recoveries) aborts the action with the
    skill's reason so the executive can replan.

    Args:
        parameters: role -> PDDL parameter index; ``destination`` is 2 by default.
        xy_tolerance: metres; the navigation skill's own tolerance when None.
        social_mode: the navigation social layer mode to use ("default", "lu_smart", "mood");
            None leaves the skill's mode as it is.
        face_destination: also reach the waypoint's yaw.
    """

    name = "move"
    pddl_action = "move"
    dependencies = ("navigation",)
    rate_hz = 10.0
    default_roles: Mapping[str, int] = {"destination": 2}

    def __init__(self, name: str | None = None, *, parameters: Mapping[str, int] | None = None,
                 xy_tolerance: float | None = None, social_mode: str | None = None,
                 face_destination: bool = False, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.roles = ParameterRoles(self.pddl_action, self.default_roles, parameters)
        self.xy_tolerance = xy_tolerance
        self.social_mode = social_mode
        self.face_destination = face_destination
        self.destination: str | None = None
        self.goal: tuple[float, float, float] | None = None

    #: The navigation skill's component name.
    navigation_skill = "navigation"

    @property
    def navigation(self) -> Any:
        return self.dependency(self.navigation_skill)

    def on_start(self) -> None:
        if self.resolve():
            self.drive()

    def resolve(self) -> bool:
        """Turn the destination symbol into a pose; abort (False) when the graph has none."""
        try:
            self.destination = self.roles.pick(self.arguments, "destination")
            self.goal = pose_in_map(self.graph, self.destination, "waypoint")
        except CogarchError as exc:
            self.abort(str(exc))
            return False
        if self.social_mode is not None:
            self.navigation.set_social_mode(self.social_mode)
        return True

    def drive(self) -> None:
        """(Re)send the destination to the navigation skill."""
        assert self.goal is not None
        x, y, yaw = self.goal
        self.navigation.set_goal(x, y, yaw if self.face_destination else None,
                                 xy_tolerance=self.xy_tolerance)

    def step(self) -> None:
        if self.done:
            return
        navigation = self.navigation
        status = navigation.status.name
        self.report_progress(float(navigation.progress))
        if status == "SUCCEEDED":
            self.succeed()
        elif status == "FAILED":
            self.abort(f"navigation to '{self.destination}' failed: "
                       f"{navigation.failure_reason or 'no reason given'}")

    def on_cancel(self) -> None:
        self.navigation.cancel()

    def on_deactivate(self) -> None:
        navigation = self.runtime.components.get(self.navigation_skill)
        if navigation is not None and navigation.active and navigation.status.name == "ACTIVE":
            navigation.cancel()


class CrossAction(MoveAction):
    """``cross(?r ?from ?to ?d ?ro_from ?ro_to)``: drive through an open door into the next room.

    The planner only plans it with the door open (``door_opened``), so crossing is driving
    to ``?to`` through the doorway, which the navigation skill's map has free; a door that
    closed meanwhile blocks the path, and the navigation failure aborts the action so the
    executive replans (``open_door`` first).
    """

    name = "cross"
    pddl_action = "cross"
