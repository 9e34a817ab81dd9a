"""From PDDL symbols to metric data: which parameter is what, and where a symbol is in the map."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from cogarch.errors import CogarchError, ConfigError, closest
from cogarch.knowledge_graph.graph import GraphError

ROLES = ("robot", "origin", "destination", "person", "door")


class ActionArgumentError(CogarchError):
    """A dispatched action whose parameters cannot be turned into metric data."""


class ParameterRoles:
    """Which PDDL parameter of an action is the destination, the person, the door...

    PDDL parameter order differs by domain (``move(?r ?from ?to)`` here, ``goto(?to ?r)``
    elsewhere), so each action component takes a mapping role -> parameter index.

    Args:
        action: the PDDL action name (for messages).
        defaults: the roles this action needs, with their indices in the shipped domains.
        overrides: the user's indices (from a mission's ``actions:`` section or the
            constructor), merged over the defaults.

    Raises:
        ConfigError: an unknown role or a negative index.
    """

    def __init__(self, action: str, defaults: Mapping[str, int],
                 overrides: Mapping[str, int] | None = None) -> None:
        self.action = action
        self.indices = dict(defaults)
        for role, index in (overrides or {}).items():
            if role not in ROLES:
                raise ConfigError(f"unknown parameter role '{role}'{closest(role, ROLES)}; "
                                  f"roles: {', '.join(ROLES)}", key=f"{action}.{role}")
            if isinstance(index, bool) or not isinstance(index, int) or index < 0:
                raise ConfigError(f"expected a parameter index >= 0, got {index!r}",
                                  key=f"{action}.{role}")
            self.indices[role] = index

    def pick(self, arguments: Sequence[str], role: str) -> str:
        """The symbol playing ``role`` among the dispatched ``arguments``.

        Raises:
            ActionArgumentError: the action was dispatched with too few parameters.
        """
        index = self.indices[role]
        if index >= len(arguments):
            raise ActionArgumentError(
                f"{self.action}: the {role} is parameter {index}, but the action was dispatched "
                f"with {len(arguments)} parameters {tuple(arguments)}; set the '{role}' index")
        return arguments[index]


def pose_in_map(graph: Any, symbol: str, what: str, map_frame: str = "map"
                ) -> tuple[float, float, float]:
    """The (x, y, yaw) of a symbol's frame in the map (a waypoint's ``map -> <waypoint>`` arc).

    Raises:
        ActionArgumentError: the graph has no pose for it (naming the closest known frame).
    """
    try:
        return graph.pose2d(symbol, in_frame=map_frame)
    except GraphError:
        known = [n for n in graph.nodes() if graph.has_node(n)]
        raise ActionArgumentError(
            f"no pose for {what} '{symbol}' in the knowledge graph (expected a transform arc "
            f"{map_frame} -> {symbol}){closest(symbol, known)}") from None


def robot_pose(graph: Any, base_frame: str = "base_link", map_frame: str = "map"
               ) -> tuple[float, float, float]:
    """The robot's (x, y, yaw) in the map."""
    return pose_in_map(graph, base_frame, "robot base frame", map_frame)


def distance(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def wrapped(angles: np.ndarray) -> np.ndarray:
    """Angles (rad) brought into [-pi, pi), element-wise (a scan's beams: the modulo is ~20x
    cheaper than the angle of a complex exponential)."""
    return (angles + math.pi) % (2.0 * math.pi) - math.pi


def heading_error(robot: tuple[float, float, float], point: tuple[float, ...]) -> float:
    """Signed angle (rad) the robot must turn to face ``point``."""
    bearing = math.atan2(point[1] - robot[1], point[0] - robot[0])
    return math.atan2(math.sin(bearing - robot[2]), math.cos(bearing - robot[2]))
