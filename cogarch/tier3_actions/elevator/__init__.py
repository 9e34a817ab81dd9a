"""Elevator actions (SciRoc E04): call, wait for the doors, enter, ask to press, ride, ask the floor, exit.

The robot never presses a button: it asks people, by speaking to the tracked person best
placed to help (the dialogue skill), understands what they answer
(:mod:`cogarch.tier4_skills.dialogue.understanding`), and senses the doors with its laser.
Each action reads the elevator's geometry from its knowledge-graph node (attributes
``door`` = the doorway segment ``[x1, y1, x2, y2]`` and ``cab`` = ``[xmin, ymin, xmax,
ymax]`` in the map) and the waypoints' poses from their transform arcs. What an action senses
that the plan could not foresee it writes to the knowledge base itself (a wrong floor ends
the stop, doors that closed are no longer open), so the executive's replan starts from the
truth.

Inside the cab and in its doorway the robot drives itself with a short straight-line
controller guarded by the laser instead of the navigation skill: a crowded cab leaves no
room for costmap inflation and proxemic zones, and every person there is within reach by
design.

One module per action; ``base`` holds what they share (senses, talking, driving),
``geometry`` the cab and its doorway, ``search`` finding someone to ask, ``floor_belief``
deciding the floor from several sources.
"""

from __future__ import annotations

from cogarch.tier3_actions.elevator.ask_floor import AskFloorAction
from cogarch.tier3_actions.elevator.ask_press import AskPressAction
from cogarch.tier3_actions.elevator.base import ElevatorAction
from cogarch.tier3_actions.elevator.call import CallElevatorAction
from cogarch.tier3_actions.elevator.doors import WaitDoorsAction
from cogarch.tier3_actions.elevator.enter import EnterElevatorAction
from cogarch.tier3_actions.elevator.exit import ExitElevatorAction
from cogarch.tier3_actions.elevator.geometry import ElevatorGeometry, Point, floor_number
from cogarch.tier3_actions.elevator.search import HelperSearch
from cogarch.tier3_actions.elevator.wait_floor import WaitFloorAction

#: Every elevator action, by PDDL action name.
ELEVATOR_ACTIONS: dict[str, type[ElevatorAction]] = {
    cls.pddl_action: cls for cls in (CallElevatorAction, WaitDoorsAction, EnterElevatorAction,
                                     AskPressAction, WaitFloorAction, AskFloorAction,
                                     ExitElevatorAction)}

__all__ = ["ELEVATOR_ACTIONS", "AskFloorAction", "AskPressAction", "CallElevatorAction",
           "ElevatorAction", "ElevatorGeometry", "EnterElevatorAction", "ExitElevatorAction",
           "HelperSearch", "Point", "WaitDoorsAction", "WaitFloorAction", "floor_number"]
