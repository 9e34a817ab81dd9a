"""What a people sensor reports: the common interface of the camera pipeline and the simulated sensor.

A core type: the robot interface (cogarch.robot), the simulator and the people skill all use it,
so it lives below the tiers and the core never imports a tier for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: The paper's three moods.
MOODS = ("positive", "neutral", "negative")


@dataclass(frozen=True)
class PersonObservation:
    """One person seen in one frame.

    Attributes:
        position: (x, y, z) of the person in ``frame`` (metres); the torso point for the camera.
        frame: the frame of ``position`` (e.g. ``base_link``, the camera optical frame, ``map``).
        stamp: time of the observation (clock seconds).
        confidence: detector score in [0, 1].
        mood: the mood read from a visible face, or None when no face was seen.
        mood_probabilities: probability per mood in MOODS, when a face was seen.
        box: (x1, y1, x2, y2) image box in pixels, for the camera pipeline.
        facing_robot: whether the face was visible (the mood is only observed then).
        sensor_id: an identity from the sensor when it has one (the simulator's ground truth
            is NOT given here; tracking assigns the ids).
    """

    position: tuple[float, float, float]
    frame: str
    stamp: float
    confidence: float = 1.0
    mood: str | None = None
    mood_probabilities: dict[str, float] | None = None
    box: tuple[float, float, float, float] | None = None
    facing_robot: bool = False
    extra: dict[str, object] = field(default_factory=dict)
