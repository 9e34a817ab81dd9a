"""Where the elevator is: its cab and doorway in the map, and floor numbers from PDDL symbols."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from cogarch.errors import CogarchError
from cogarch.knowledge_graph.graph import GraphError

Point = tuple[float, float]


def floor_number(symbol: str) -> int:
    """The number of a floor object (``floor_2`` -> 2).

    Raises:
        CogarchError: the symbol does not end in a number.
    """
    match = re.search(r"(-?\d+)$", symbol)
    if match is None:
        raise CogarchError(f"cannot read a floor number from '{symbol}' (expected e.g. floor_2)")
    return int(match.group(1))



@dataclass(frozen=True)
class ElevatorGeometry:
    """The cab and its doorway, in the map.

    Attributes:
        door: the doorway segment (x1, y1, x2, y2).
        cab: (xmin, ymin, xmax, ymax) inside the cab.
    """

    door: tuple[float, float, float, float]
    cab: tuple[float, float, float, float]

    @property
    def door_centre(self) -> Point:
        x1, y1, x2, y2 = self.door
        return (0.5 * (x1 + x2), 0.5 * (y1 + y2))

    @property
    def door_width(self) -> float:
        x1, y1, x2, y2 = self.door
        return math.hypot(x2 - x1, y2 - y1)

    def door_point(self, depth: float) -> Point:
        """A point on the doorway's axis, ``depth`` metres into the cab (negative: outside)."""
        cx, cy = self.door_centre
        xmin, ymin, xmax, ymax = self.cab
        inward = (0.5 * (xmin + xmax) - cx, 0.5 * (ymin + ymax) - cy)
        x1, y1, x2, y2 = self.door
        nx, ny = -(y2 - y1), x2 - x1  # a normal of the door line...
        if nx * inward[0] + ny * inward[1] < 0:  # ...pointing into the cab
            nx, ny = -nx, -ny
        n = math.hypot(nx, ny) or 1.0
        return (cx + depth * nx / n, cy + depth * ny / n)

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        xmin, ymin, xmax, ymax = self.cab
        return xmin - margin <= x <= xmax + margin and ymin - margin <= y <= ymax + margin

    def distance_to_door_line(self, x: float, y: float) -> float:
        """Distance from a point to the (infinite) line through the doorway."""
        x1, y1, x2, y2 = self.door
        dx, dy = x2 - x1, y2 - y1
        length = math.hypot(dx, dy) or 1.0
        return abs((x - x1) * dy - (y - y1) * dx) / length

    @classmethod
    def from_graph(cls, graph: Any, elevator: str) -> ElevatorGeometry:
        """Read the elevator node's ``door`` and ``cab`` attributes.

        Raises:
            CogarchError: no such node or attributes missing.
        """
        try:
            node = graph.node(elevator)
        except GraphError:
            raise CogarchError(f"no elevator '{elevator}' in the knowledge graph") from None
        door, cab = node.get("door"), node.get("cab")
        if door is None or cab is None or len(door) != 4 or len(cab) != 4:
            raise CogarchError(f"elevator node '{elevator}' needs attributes door=[x1, y1, x2, "
                               f"y2] and cab=[xmin, ymin, xmax, ymax]; it has {sorted(node)}")
        return cls(tuple(float(v) for v in door), tuple(float(v) for v in cab))  # type: ignore[arg-type]
