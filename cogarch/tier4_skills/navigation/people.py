"""The people the navigation layers see: pose, velocity and mood read from the knowledge graph."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from cogarch.observations import MOODS

#: The paper's rule: a person whose face was never seen counts as neutral.
DEFAULT_MOOD = "neutral"


@dataclass(frozen=True)
class Person:
    """One person in the map frame.

    Attributes:
        id: the graph node id.
        x, y: position (m, map frame).
        yaw: body heading (rad), used when the person is still.
        vx, vy: velocity (m/s, map frame).
        mood: "positive", "neutral" or "negative".
        mood_probabilities: the people tracker's mood belief, ((mood, probability), ...),
            or None when no face reading has counted yet (the social layer then sizes the
            zone by ``mood``; with a belief, by :func:`cogarch.proxemics.zone_radius_of_belief`).
        mood_observed: False when the people tracker says no face reading of this person
            ever counted (``mood`` is then the paper's default, not a reading); True when it
            did or nobody says (a mood given by a scenario or another node).
        last_seen: when the people tracker last saw them (s, its clock), None when nobody
            says; a remembered person out of view has an old one.
    """

    id: str
    x: float
    y: float
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    mood: str = DEFAULT_MOOD
    mood_probabilities: tuple[tuple[str, float], ...] | None = None
    mood_observed: bool = True
    last_seen: float | None = None

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


def normalise_mood(mood: Any) -> str:
    """A mood from MOODS; anything else (None, unknown text) is the default mood."""
    return mood if mood in MOODS else DEFAULT_MOOD


def people_from_graph(graph: Any, frame: str = "map") -> list[Person]:
    """Every ``person`` node with a pose in ``frame`` (people without a pose arc are skipped).

    The pose is the transform arc ``frame -> <person id>``; ``velocity`` is ``[vx, vy]`` in the
    map frame; ``mood`` may be missing (neutral); ``mood_probabilities`` (the people
    detector's belief, a mood -> probability mapping) is kept when it is one over known moods.
    """
    people = []
    for node_id in graph.nodes("person"):
        try:
            x, y, yaw = graph.pose2d(node_id, frame)
        except Exception:  # noqa: BLE001 - a person not localised yet has no zone
            continue
        attrs = graph.node(node_id)
        velocity = attrs.get("velocity") or (0.0, 0.0)
        try:
            vx, vy = float(velocity[0]), float(velocity[1])
        except (TypeError, ValueError, IndexError):
            vx = vy = 0.0
        people.append(Person(node_id, x, y, yaw, vx, vy, normalise_mood(attrs.get("mood")),
                             _belief(attrs.get("mood_probabilities")),
                             attrs.get("mood_observed") is not False,
                             _stamp(attrs.get("last_seen"))))
    return people


def _stamp(value: Any) -> float | None:
    """A ``last_seen`` time, or None when there is none (or it is not a number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _belief(value: Any) -> tuple[tuple[str, float], ...] | None:
    """A mood belief from a person node, or None when there is none (or it is not one)."""
    if not isinstance(value, dict) or not value:
        return None
    try:
        belief = tuple(sorted((str(m), float(p)) for m, p in value.items()))
    except (TypeError, ValueError):
        return None
    if any(m not in MOODS or not math.isfinite(p) or p < 0 for m, p in belief) \
            or sum(p for _, p in belief) <= 0:
        return None
    return belief
