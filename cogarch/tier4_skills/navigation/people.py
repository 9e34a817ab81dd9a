"""The people the navigation layers see: pose, velocity and mood read from the knowledge graph."""

from __future__ import annotations

import dataclasses
import logging
import math
from typing import Any

from cogarch.observations import MOODS

log = logging.getLogger(__name__)

#: The paper's rule: a person whose face was never seen counts as neutral.
DEFAULT_MOOD = "neutral"
#: m/s: no person moves faster (a sprinter's top speed is about 12.4 m/s). A faster track is
#: a tracking error, and a zone stretched by it would cover the map (or not fit in memory).
MAX_PERSON_SPEED = 12.5


@dataclasses.dataclass(frozen=True)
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

    def problem(self) -> str | None:
        """Why no layer can draw this person's zone (a position or velocity that is not a
        finite number, a speed no person has), or None when it can."""
        if not (math.isfinite(self.x) and math.isfinite(self.y)):
            return f"position ({self.x}, {self.y}) is not finite"
        if not (math.isfinite(self.vx) and math.isfinite(self.vy)):
            return f"velocity ({self.vx}, {self.vy}) is not finite"
        if self.speed > MAX_PERSON_SPEED:
            return f"speed {self.speed:g} m/s is over {MAX_PERSON_SPEED} m/s, faster than any person"
        return None


def normalise_mood(mood: Any) -> str:
    """A mood from MOODS; anything else (None, unknown text) is the default mood."""
    return mood if mood in MOODS else DEFAULT_MOOD


def people_from_graph(graph: Any, frame: str = "map") -> list[Person]:
    """Every ``person`` node with a pose in ``frame`` (people without a pose arc are skipped).

    The pose is the transform arc ``frame -> <person id>``; ``velocity`` is ``[vx, vy]`` in the
    map frame; ``mood`` may be missing (neutral); ``mood_probabilities`` (the people
    detector's belief, a mood -> probability mapping) is kept when it is one over known moods.
    What a glitching tracker may write is not passed on, and each kind is logged once per
    person: a pose that is not finite (no zone can be drawn: the person is skipped), a
    velocity that is not finite or faster than any person (the person counts as still).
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
        person = Person(node_id, x, y, yaw, vx, vy, normalise_mood(attrs.get("mood")),
                        _belief(attrs.get("mood_probabilities")),
                        attrs.get("mood_observed") is not False, _stamp(attrs.get("last_seen")))
        problem = person.problem()
        if problem is not None and problem.startswith("position"):
            _warn_once(node_id, problem, "skipped")
            continue
        if problem is not None:
            _warn_once(node_id, problem, "taken as still")
            person = dataclasses.replace(person, vx=0.0, vy=0.0)
        people.append(person)
    return people


#: (person, what was wrong) already logged: a glitching track repeats every tick.
_warned: set[tuple[str, str]] = set()


def _warn_once(node_id: str, problem: str, outcome: str) -> None:
    kind = problem.split(" ", 1)[0]
    if (node_id, kind) not in _warned:
        _warned.add((node_id, kind))
        log.warning("person %r in the graph: %s; %s by the navigation layers", node_id,
                    problem, outcome)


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
