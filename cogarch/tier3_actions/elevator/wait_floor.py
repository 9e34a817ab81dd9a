"""``wait_floor``: ride until the cab stops somewhere new and its doors open."""

from __future__ import annotations

from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.facing import turn_towards


class WaitFloorAction(ElevatorAction):
    """``wait_floor(?r ?e ?f)``: ride until the cab stops somewhere and its doors open.

    The doors must have been seen closed (the cab leaving) since the robot got in and since
    the last stop it judged, then open (the settled view of :meth:`watch_doors`), so a stop already judged is not taken for a new one.
    Every elevator action notes what it sees of the doors on the elevator's graph node.
    """

    name = "wait_floor"
    pddl_action = "wait_floor"
    default_timeout = 120.0

    def tick(self) -> None:
        assert self.geometry is not None
        if not turn_towards(self.runtime, self.geometry.door_centre, tolerance=0.2):
            return
        # The settled view of the doors (open for DOORS_SETTLE s, see watch_doors), not one
        # scan: with someone in the open doorway most scans cannot tell.
        if self.doors_open() and self.new_stop():
            # Somewhere new: what the robot remembers of the old floor's people is stale.
            robots = self.graph.nodes("robot")
            if robots:
                self.graph.update_node(robots[0], place=f"{self.elevator_symbol()} stop at "
                                                        f"{self.now:.1f} s")
            self.succeed()

    def waiting_for(self) -> str:
        return "the cab never stopped with its doors open"

