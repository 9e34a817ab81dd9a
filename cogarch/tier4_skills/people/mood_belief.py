"""A person's mood as a belief over frames: a discrete Bayes filter with gates and hysteresis.

One face reading is weak evidence: the network is wrong on about a third of FER2013 faces,
more on small, blurred or turned faces, and it gives some mood even to noise. So a track keeps
the probability of each of the paper's moods and folds in every reading that passes the gates
(face big enough, face detector sure enough, model sure enough). The mood the robot acts on
changes only when another mood becomes clearly more probable (hysteresis), so one misread
frame cannot resize a person's zone. The paper's rules stay: a person whose face was never
read is neutral, and the last mood persists while the face is not seen (no reading, no update).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from cogarch.observations import MOODS

#: Keys of ``PersonObservation.extra`` the camera pipeline fills for the gates: the face
#: box's side in pixels and the face detector's confidence in [0, 1].
FACE_SIZE_KEY = "face_size_px"
FACE_SCORE_KEY = "face_score"

#: The mood of a person whose face has not been read yet (the paper's default).
UNREAD_MOOD = "neutral"


@dataclass(frozen=True)
class MoodGates:
    """Which readings count as evidence.

    Attributes:
        min_face_px: smallest face side (pixels); the network reads 64 x 64 faces and was
            trained on 48 x 48 ones, so a face much smaller says little.
        min_face_score: lowest face detector confidence.
        min_model_confidence: lowest probability of the reading's most probable mood (a noise
            image reads "happy 0.56": not a reading).
    """

    min_face_px: float = 40.0
    min_face_score: float = 0.3
    min_model_confidence: float = 0.6

    def passes(self, probabilities: Mapping[str, float], face_size: float | None,
               face_score: float | None) -> bool:
        """Whether a reading is evidence (a gate whose input is unknown lets it through)."""
        if face_size is not None and face_size < self.min_face_px:
            return False
        if face_score is not None and face_score < self.min_face_score:
            return False
        return max(probabilities.values(), default=0.0) >= self.min_model_confidence


@dataclass
class MoodBelief:
    """The belief about one person's mood.

    Attributes:
        probabilities: probability of each mood in MOODS (uniform until a reading counts).
        mood: the mood acted on: ``UNREAD_MOOD`` until a reading counts, then changed only by
            the hysteresis rule of :class:`MoodFilter`.
        readings: readings folded in so far (those that passed the gates).
        rejected: readings the gates turned away.
        updated_at: time of the last reading folded in, or None.
    """

    probabilities: dict[str, float] = field(
        default_factory=lambda: {m: 1.0 / len(MOODS) for m in MOODS})
    mood: str = UNREAD_MOOD
    readings: int = 0
    rejected: int = 0
    updated_at: float | None = None

    @property
    def observed(self) -> bool:
        """Whether any reading has counted (else the mood is the default, not seen)."""
        return self.readings > 0

    @property
    def confidence(self) -> float:
        """Probability of the mood acted on (0 while no reading has counted)."""
        return self.probabilities[self.mood] if self.observed else 0.0


class MoodFilter:
    """Folds mood readings into a :class:`MoodBelief`.

    Each reading is taken as soft evidence: its likelihood for mood m is
    ``(1 - blur) * p_m + blur / 3``, where ``p_m`` is the reading's probability of m and
    ``blur`` how often the network is plainly wrong, so a reading of 0.9 moves the odds by
    about 3 and never to certainty. Before each reading the belief drifts towards uniform by
    ``drift`` (moods do change), which bounds how sure it gets and so how long a real change
    takes to be believed. The mood acted on switches to another mood when that mood's
    probability reaches ``adopt`` and exceeds the current one's by ``margin``.

    With the defaults, a steady mood read right four frames in five never flips, and a real
    change read in consecutive frames is adopted after 4 frames (0.4 s at 10 Hz); a first
    reading of a person is adopted after 1-2 frames (one sure reading, e.g. the simulator's,
    is enough; two frames of a 0.9 camera reading).

    Args:
        gates: which readings count.
        blur: share of a reading not trusted, in [0, 1).
        drift: per-reading mixing towards uniform, in [0, 1).
        adopt: probability a mood needs to be acted on, in (1/3, 1].
        margin: lead over the current mood needed to switch, >= 0.

    Raises:
        ValueError: a parameter out of range.
    """

    def __init__(self, gates: MoodGates = MoodGates(), *, blur: float = 0.5,
                 drift: float = 0.05, adopt: float = 0.65, margin: float = 0.2) -> None:
        if not (0 <= blur < 1 and 0 <= drift < 1 and 1 / len(MOODS) < adopt <= 1
                and margin >= 0):
            raise ValueError(f"MoodFilter: need 0 <= blur < 1, 0 <= drift < 1, "
                             f"1/3 < adopt <= 1, margin >= 0 (got {blur}, {drift}, {adopt}, "
                             f"{margin})")
        self.gates = gates
        self.blur = blur
        self.drift = drift
        self.adopt = adopt
        self.margin = margin

    def update(self, belief: MoodBelief, probabilities: Mapping[str, float], stamp: float,
               face_size: float | None = None, face_score: float | None = None) -> bool:
        """Fold one reading into ``belief`` (in place); whether it passed the gates.

        Raises:
            ValueError: ``probabilities`` names a mood not in MOODS.
        """
        unknown = [m for m in probabilities if m not in MOODS]
        if unknown:
            raise ValueError(f"mood '{unknown[0]}' is not one of {MOODS}")
        reading = {m: float(probabilities.get(m, 0.0)) for m in MOODS}
        total = sum(reading.values())
        if total <= 0:
            belief.rejected += 1
            return False
        reading = {m: p / total for m, p in reading.items()}
        if not self.gates.passes(reading, face_size, face_score):
            belief.rejected += 1
            return False
        uniform = 1.0 / len(MOODS)
        posterior = {}
        for m in MOODS:
            prior = (1 - self.drift) * belief.probabilities[m] + self.drift * uniform
            posterior[m] = prior * ((1 - self.blur) * reading[m] + self.blur * uniform)
        norm = sum(posterior.values())
        belief.probabilities = {m: p / norm for m, p in posterior.items()}
        belief.readings += 1
        belief.updated_at = stamp
        best = max(MOODS, key=lambda m: belief.probabilities[m])
        if best != belief.mood and belief.probabilities[best] >= self.adopt \
                and belief.probabilities[best] - belief.probabilities[belief.mood] >= self.margin:
            belief.mood = best
        return True
