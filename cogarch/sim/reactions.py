"""How simulated people react to the robot, after HuNavSim's behaviours.

HuNavSim (Pérez-Higueras et al. 2023) gives each simulated person a behaviour towards the
robot: *regular* (the social-force model: they treat the robot like another walker),
*impassive* (they ignore it), *surprised* (they stop and stare at it), *scared* (they step
away), *curious* (they come up to it and stop at a social distance) and *threatening* (they
block its way). Here those are *reactions*: they start when the robot comes within a person's
``trigger_distance`` and change where that person heads (their social-force target), how fast
and where they look, for a while; the walking or standing the scenario gave them resumes
afterwards. Each start is a :class:`ReactionEvent` in the world's log, which the experiments
count (how often a navigation method frightens or gets blocked by someone).

Reactions are off unless a scenario turns them on (``reactions: by_mood``: each person reacts
as their mood suggests, :data:`MOOD_REACTION`) or names one for a person (``reaction:``), so
the paper's experiments keep the plain social-force people they were measured with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: The reactions, in HuNavSim's order.
REACTIONS = ("regular", "impassive", "surprised", "scared", "curious", "threatening")

#: What a person of each mood does when reactions follow moods: an upset person keeps away
#: from the robot, a cheerful one is curious about it, a neutral one walks on as usual.
MOOD_REACTION = {"negative": "scared", "positive": "curious", "neutral": "regular"}

#: The scenario-level switch: ``off`` (everyone regular) or ``by_mood``.
REACTION_MODES = ("off", "by_mood")


@dataclass(frozen=True)
class ReactionParams:
    """When a reaction starts and what it does (every distance from centre to centre, m).

    Attributes:
        trigger_distance: the robot within this distance starts the reaction.
        duration: how long a surprised stare, a curious visit or a block lasts (s).
        retreat_distance: a scared person backs away until the robot is this far.
        retreat_speed: how fast a scared person backs away (m/s).
        approach_distance: a curious person stops this far from the robot (Hall's personal
            zone ends at 1.2 m).
        block_distance: a threatening person stands this far ahead of the robot.
        cooldown: seconds after a reaction ends before the same person reacts again.
    """

    trigger_distance: float = 2.0
    duration: float = 6.0
    retreat_distance: float = 2.5
    retreat_speed: float = 0.6
    approach_distance: float = 1.2
    block_distance: float = 0.9
    cooldown: float = 15.0

    def __post_init__(self) -> None:
        for name in ("trigger_distance", "duration", "retreat_distance", "retreat_speed",
                     "approach_distance", "block_distance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.cooldown < 0:
            raise ValueError(f"cooldown must be >= 0, got {self.cooldown}")


@dataclass(frozen=True)
class ReactionEvent:
    """A person started reacting to the robot."""

    time: float
    person: str
    reaction: str
    distance: float


@dataclass
class Reacting:
    """A person's reaction state: what they do while it lasts.

    Attributes:
        reaction: which reaction this person has.
        params: its parameters.
        active: the reaction is under way.
        until: when a timed reaction ends (s).
        next_allowed: no new reaction before this time (s).
        target: where the reaction takes them now, or None to stand still.
        speed: how fast they go there (m/s), or None for their own walking speed.
        face_robot: they turn to look at the robot.
    """

    reaction: str = "regular"
    params: ReactionParams = ReactionParams()
    active: bool = False
    until: float = 0.0
    next_allowed: float = 0.0
    target: tuple[float, float] | None = None
    speed: float | None = None
    face_robot: bool = False

    @property
    def ignores_robot(self) -> bool:
        """An impassive person leaves the robot out of their social force."""
        return self.reaction == "impassive"

    def update(self, x: float, y: float, now: float,
               robot: tuple[float, float, float] | None) -> str | None:
        """Start, steer or end the reaction; the reaction's name when it starts now.

        Args:
            x, y: the person's position.
            now: the world time (s).
            robot: the robot's (x, y, yaw) when on the person's floor, else None.
        """
        if self.reaction in ("regular", "impassive"):
            return None
        if robot is None:
            self._end(now)
            return None
        rx, ry, ryaw = robot
        dx, dy = x - rx, y - ry
        d = math.hypot(dx, dy)
        started = None
        if not self.active:
            if d > self.params.trigger_distance or now < self.next_allowed:
                return None
            self.active, self.until = True, now + self.params.duration
            started = self.reaction
        away = (dx / d, dy / d) if d > 1e-9 else (math.cos(ryaw), math.sin(ryaw))
        p = self.params
        if self.reaction == "scared":
            # Back away from the robot, facing it, until it is far enough off.
            if d >= p.retreat_distance:
                self._end(now)
                return started
            step = p.retreat_distance - d + 0.2
            self.target = (x + away[0] * step, y + away[1] * step)
            self.speed, self.face_robot = p.retreat_speed, True
        elif now >= self.until:
            self._end(now)
        elif self.reaction == "surprised":
            self.target, self.speed, self.face_robot = None, None, True
        elif self.reaction == "curious":
            self.target = (rx + away[0] * p.approach_distance, ry + away[1] * p.approach_distance)
            self.speed, self.face_robot = None, True
        elif self.reaction == "threatening":
            self.target = (rx + math.cos(ryaw) * p.block_distance,
                           ry + math.sin(ryaw) * p.block_distance)
            self.speed, self.face_robot = None, True
        return started

    def _end(self, now: float) -> None:
        if self.active:
            self.next_allowed = now + self.params.cooldown
        self.active, self.target, self.speed, self.face_robot = False, None, None, False


def reaction_for(mode: str, mood: str, chosen: str | None) -> str:
    """The reaction a person gets: their own, else their mood's when the scenario says so."""
    if chosen is not None:
        return chosen
    return MOOD_REACTION[mood] if mode == "by_mood" else "regular"
