"""One name per person across the tiers: each tracked person bound to the simulated person it is.

The people tracker names what it sees ``person_1``, ``person_2``... and gives a new id when it
loses someone and finds them again; the scenario and the PDDL problem call the same person
``alice``. On a real robot a face or badge recogniser would bind the two; in the simulator the
ground truth stands in for it. :class:`PersonIdentities` writes the binding where every tier
reads it:

- the track's graph node gets ``name: alice`` (the dialogue skill's transcript, the elevator's
  addressing and the plots read it);
- a PDDL symbol (``symbols``) becomes a graph node of type ``named_person`` whose frame is a child of the
  track's frame, so an action given the PDDL symbol ``alice`` finds her pose with
  ``graph.pose2d("alice")`` wherever the tracker has her now.
"""

from __future__ import annotations

import math
from typing import Any

from cogarch.components import Component
from cogarch.knowledge_graph.transforms import Transform

#: The graph node type of a person's name (the PDDL symbol), bound to a track.
NAMED_PERSON_TYPE = "named_person"


class PersonIdentities(Component):
    """Binds each tracked ``person`` node to the simulated person standing where it is.

    Args:
        world: the simulated world (ground truth).
        symbols: the names to give a ``named_person`` node (the PDDL problem's person
            objects); other people only name their track. A name must not be one the tracker
            may use as an id.
        match_distance: metres between a track and the person it is taken for.

    Attributes:
        bindings: track id -> person name, every binding made (a lost track keeps its name).
    """

    name = "person_identities"
    rate_hz = 5.0

    def __init__(self, world: Any, name: str | None = None, *,
                 symbols: tuple[str, ...] | list[str] | set[str] = (),
                 match_distance: float = 0.6, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        if not match_distance > 0:
            raise ValueError(f"match_distance must be > 0 m, got {match_distance}")
        self.world = world
        self.symbols = set(symbols)
        self.match_distance = float(match_distance)
        self.bindings: dict[str, str] = {}
        self._current: dict[str, str] = {}  # person name -> the track bound to it now

    def name_of(self, node: str | None) -> str | None:
        """The person's name for a track id (None when never bound)."""
        return None if node is None else self.bindings.get(node)

    def step(self) -> None:
        graph = self.graph
        robot_floor = self.world.robot.floor
        taken: set[str] = set()
        for track in sorted(graph.nodes("person")):
            try:
                x, y, _ = graph.pose2d(track)
            except Exception:  # noqa: BLE001 - a track without a pose yet
                continue
            best, best_d = None, self.match_distance
            for person in self.world.people:
                if person.floor != robot_floor or person.id in taken:
                    continue
                d = math.hypot(person.x - x, person.y - y)
                if d <= best_d:
                    best, best_d = person.id, d
            if best is None:
                continue
            taken.add(best)
            if graph.node(track).get("name") != best:
                graph.update_node(track, name=best)
            self.bindings[track] = best
            if best in self.symbols:
                self._bind_symbol(best, track)

    def _bind_symbol(self, person: str, track: str) -> None:
        graph = self.graph
        if self._current.get(person) == track and graph.has_node(person) \
                and graph.parent_frame(person) == track:
            return
        if graph.has_node(person) and graph.node_type(person) != NAMED_PERSON_TYPE:
            return  # the name is already a node of its own (a waypoint...): do not hijack it
        if graph.has_node(person):
            parent = graph.parent_frame(person)
            if parent is not None:
                graph.remove_transform(parent, person)
        graph.add_node(person, NAMED_PERSON_TYPE, track=track)
        graph.update_node(person, track=track)
        graph.set_transform(track, person, Transform.from_2d(0.0, 0.0, 0.0))
        self._current[person] = track
