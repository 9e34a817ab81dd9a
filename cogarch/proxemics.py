"""The paper's proxemic zones: personal-zone radius by mood, and Hall's fixed zones."""

from __future__ import annotations

from collections.abc import Mapping

#: Personal-zone radius (m) by mood (Ginés et al. 2019): how far the robot keeps from a person.
#: The social layer's default table, the simulator's ground truth and the metrics all use it.
PERSONAL_ZONE_RADIUS: dict[str, float] = {"positive": 0.6, "neutral": 0.9, "negative": 1.6}

#: Hall's fixed zones (m), the outer edge of each: intimate, personal, social.
HALL_ZONES: dict[str, float] = {"intimate": 0.45, "personal": 1.2, "social": 3.6}


def zone_radius_of_belief(probabilities: Mapping[str, float] | None, level: float = 0.8,
                          radii: Mapping[str, float] = PERSONAL_ZONE_RADIUS) -> float:
    """The personal-zone radius (m) for a mood belief: the largest radius among the moods
    the person may well be in.

    The candidates are the most probable moods that together hold ``level`` of the
    probability. A sure belief (one mood above ``level``) gives that mood's radius; an
    unsure one the larger of its candidates' (a person read "positive 0.55, negative 0.4"
    gets the negative zone: a wrong small zone intrudes, a wrong large one only detours).
    No belief (the face never read) is the paper's neutral.

    Raises:
        ValueError: ``level`` outside (0, 1] or a mood without a radius.
    """
    if not 0.0 < level <= 1.0:
        raise ValueError(f"level must be in (0, 1], got {level}")
    if not probabilities:
        return radii["neutral"]
    unknown = [m for m in probabilities if m not in radii]
    if unknown:
        raise ValueError(f"mood '{unknown[0]}' has no zone radius; known: {', '.join(radii)}")
    total = sum(probabilities.values())
    held, chosen = 0.0, []
    for mood, p in sorted(probabilities.items(), key=lambda kv: -kv[1]):
        chosen.append(mood)
        held += p / total if total > 0 else 0.0
        if held >= level - 1e-12:
            break
    return max(radii[m] for m in chosen)
