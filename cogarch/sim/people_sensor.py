"""The simulated people sensor: what the camera pipeline would report, from ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cogarch.kernels import njit
from cogarch.sim.floor_plan import FloorPlan
from cogarch.sim.people import SimPerson
from cogarch.observations import MOODS, PersonObservation


@dataclass(frozen=True)
class PeopleSensorSpec:
    """The camera's reach and imperfections (TIAGo head Xtion-like defaults).

    Attributes:
        fov: horizontal field of view (rad), centred on the robot's heading.
        range_min: people closer than this are not detected (too close to see whole).
        range_max: people farther than this are not detected (m).
        face_range: the mood is read only within this distance (m).
        face_angle: and only when the person faces the robot within this angle (rad).
        position_noise: std (m) of the Gaussian position error, per axis.
        miss_rate: probability of missing a visible person in one frame.
        mood_accuracy: probability the mood read is the true one (else another one).
        mood_confusion: instead of ``mood_accuracy``, the probability of reading each mood
            (columns, in MOODS order) for each true mood (rows): a classifier's confusion
            matrix, e.g. :data:`FER2013_CONFUSION`.
        torso_height: z of the reported point (m).
    """

    fov: float = math.radians(58.0)
    range_min: float = 0.3
    range_max: float = 6.0
    face_range: float = 3.5
    face_angle: float = math.radians(60.0)
    position_noise: float = 0.05
    miss_rate: float = 0.05
    mood_accuracy: float = 1.0
    mood_confusion: tuple[tuple[float, ...], ...] | None = None
    torso_height: float = 1.0

    def __post_init__(self) -> None:
        if self.mood_confusion is not None:
            rows = np.asarray(self.mood_confusion, dtype=float)
            if rows.shape != (len(MOODS), len(MOODS)) or np.any(rows < 0) or \
                    not np.allclose(rows.sum(axis=1), 1.0, atol=1e-6):
                raise ValueError(f"mood_confusion must be {len(MOODS)} rows of {len(MOODS)} "
                                 f"probabilities (true mood -> mood read, in the order "
                                 f"{', '.join(MOODS)}) that each sum to 1, got {self.mood_confusion}")


#: A 3-mood confusion matrix of the order of published FER-2013 results for the
#: mini-Xception model (about 66 % accuracy over its 7 classes, Arriaga et al. 2017), with
#: happy/surprise read as positive, angry/disgust/fear/sad as negative: rows are the true
#: mood, columns the mood read, in MOODS order (positive, neutral, negative); mean accuracy
#: 0.66. Happy faces are read best, negative ones are often taken for neutral.
FER2013_CONFUSION: tuple[tuple[float, ...], ...] = (
    (0.82, 0.12, 0.06),
    (0.10, 0.62, 0.28),
    (0.07, 0.39, 0.54),
)


class PeopleSensor:
    """Turns the people on the robot's floor into PersonObservations in ``base_link``.

    A person is seen when inside the field of view and range, not hidden by a wall or by
    another person, and not randomly missed. The mood comes with the observation only when
    the face is visible: the person faces the robot and is within ``face_range``; otherwise
    ``mood`` is None, so the fusion (a person without a face is neutral, the last mood seen
    persists) runs in the loop as with the camera.

    Args:
        spec: reach and noise.
        rng: the sensor's random generator.
    """

    def __init__(self, spec: PeopleSensorSpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        # The confusion matrix's cumulative rows and, per mood read, what the reading says of
        # the true mood (Bayes, equal priors): fixed with the spec, so worked out once here
        # rather than for every face in every frame.
        self._cumulative: list[np.ndarray] = []
        self._posterior: list[dict[str, float]] = []
        if spec.mood_confusion is not None:
            confusion = np.asarray(spec.mood_confusion)
            self._cumulative = [np.cumsum(confusion[k]) for k in range(len(MOODS))]
            for read in range(len(MOODS)):
                column = confusion[:, read] / confusion[:, read].sum()
                self._posterior.append({m: float(column[k]) for k, m in enumerate(MOODS)})

    def can_see(self, plan: FloorPlan, pose: tuple[float, float, float],
                people: list[SimPerson]) -> np.ndarray:
        """Whether each person is where the sensor could see them: in its view and range, in
        line of sight, not hidden by someone closer (the random misses not counted)."""
        spec = self.spec
        if not people:
            return np.zeros(0, dtype=bool)
        rx, ry, ryaw = pose
        px = np.array([p.x for p in people])
        py = np.array([p.y for p in people])
        radius = np.array([p.radius for p in people])
        dx, dy = px - rx, py - ry
        dist = np.hypot(dx, dy)
        rel = (np.arctan2(dy, dx) - ryaw + math.pi) % (2.0 * math.pi) - math.pi
        visible = (np.abs(rel) <= 0.5 * spec.fov) & (dist >= spec.range_min) & (dist <= spec.range_max)
        if visible.any():
            idx = np.nonzero(visible)[0]
            visible[idx] &= plan.line_of_sight(rx, ry, px[idx], py[idx])
        if len(people) > 1 and visible.any():
            visible &= ~self._hidden_by_others(rx, ry, px, py, radius, dist)
        return visible

    def observe(self, plan: FloorPlan, pose: tuple[float, float, float],
                people: list[SimPerson], stamp: float,
                frame: str = "base_link") -> list[PersonObservation]:
        """Observations of ``people`` (already filtered to the robot's floor) from ``pose``."""
        spec = self.spec
        n = len(people)
        if n == 0:
            return []
        rx, ry, ryaw = pose
        px = np.array([p.x for p in people])
        py = np.array([p.y for p in people])
        radius = np.array([p.radius for p in people])
        dx, dy = px - rx, py - ry
        dist = np.hypot(dx, dy)
        bearing = np.arctan2(dy, dx)
        rel = (bearing - ryaw + math.pi) % (2.0 * math.pi) - math.pi
        visible = (np.abs(rel) <= 0.5 * spec.fov) & (dist >= spec.range_min) & (dist <= spec.range_max)
        # Draw the noise for everyone every frame so the random stream does not depend on
        # who happens to be visible.
        miss = self.rng.random(n) < spec.miss_rate
        noise = self.rng.normal(0.0, spec.position_noise, (n, 2)) if spec.position_noise > 0 else np.zeros((n, 2))
        mood_draw = self.rng.random(n)
        wrong_mood = self.rng.integers(0, len(MOODS) - 1, n)
        if visible.any():
            idx = np.nonzero(visible)[0]
            visible[idx] &= plan.line_of_sight(rx, ry, px[idx], py[idx])
        if n > 1 and visible.any():
            visible &= ~self._hidden_by_others(rx, ry, px, py, radius, dist)
        visible &= ~miss
        cos_yaw, sin_yaw = math.cos(ryaw), math.sin(ryaw)
        out: list[PersonObservation] = []
        seen = np.flatnonzero(visible).tolist()
        if not seen:
            return out
        # Plain floats (the same values; indexing numpy scalars costs more per person).
        dx, dy, dist, noise = dx.tolist(), dy.tolist(), dist.tolist(), noise.tolist()
        for i in seen:
            person = people[i]
            # The face is visible when the person looks towards the robot.
            to_robot = math.atan2(-dy[i], -dx[i])
            facing = abs((person.yaw - to_robot + math.pi) % (2.0 * math.pi) - math.pi) <= spec.face_angle
            face = facing and dist[i] <= spec.face_range
            mood = None
            probabilities = None
            if face and spec.mood_confusion is not None:
                row = self._cumulative[MOODS.index(person.mood)]
                read = int(min(np.searchsorted(row, mood_draw[i], side="right"), len(MOODS) - 1))
                mood = MOODS[read]
                probabilities = dict(self._posterior[read])
            elif face:
                if mood_draw[i] < spec.mood_accuracy:
                    mood = person.mood
                else:
                    others = [m for m in MOODS if m != person.mood]
                    mood = others[int(wrong_mood[i])]
                rest = (1.0 - spec.mood_accuracy) / (len(MOODS) - 1) if spec.mood_accuracy < 1.0 else 0.0
                probabilities = {m: (spec.mood_accuracy if m == mood else rest) for m in MOODS}
            mx, my = dx[i] + noise[i][0], dy[i] + noise[i][1]
            bx = cos_yaw * mx + sin_yaw * my
            by = -sin_yaw * mx + cos_yaw * my
            confidence = float(max(0.3, 1.0 - 0.08 * dist[i]))
            out.append(PersonObservation(position=(float(bx), float(by), spec.torso_height),
                                         frame=frame, stamp=stamp, confidence=confidence,
                                         mood=mood, mood_probabilities=probabilities,
                                         facing_robot=face))
        return out

    @staticmethod
    def _hidden_by_others(rx: float, ry: float, px: np.ndarray, py: np.ndarray,
                          radius: np.ndarray, dist: np.ndarray) -> np.ndarray:
        """Whether someone closer stands on the line of sight to each person's centre.

        Occluders count with 60% of their radius: a partly hidden person is still detected.
        """
        return _hidden(float(rx), float(ry), px, py, radius * 0.6, dist - radius)


@njit(cache=True)
def _hidden(rx: float, ry: float, px: np.ndarray, py: np.ndarray, occluder_radius: np.ndarray,
            visible_until: np.ndarray) -> np.ndarray:  # pragma: no cover
    n = len(px)
    out = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        dx = px[i] - rx
        dy = py[i] - ry
        norm = np.sqrt(dx * dx + dy * dy)
        if norm == 0.0:
            continue
        dx /= norm
        dy /= norm
        for j in range(n):
            if j == i:
                continue
            ox = px[j] - rx
            oy = py[j] - ry
            along = ox * dx + oy * dy
            if along <= 0.0:
                continue
            half_chord2 = occluder_radius[j] ** 2 - (ox * ox + oy * oy - along * along)
            if half_chord2 >= 0.0 and along - np.sqrt(half_chord2) < visible_until[i]:
                out[i] = True
                break
    return out
