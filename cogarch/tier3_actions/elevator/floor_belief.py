"""Which floor the cab is at, decided from several sources that may be wrong.

People are sometimes wrong about the floor (they lost count, they misread the display), so
one answer is not enough to get out, nor to stay in: a wrong "this is your floor" puts the
robot out on the wrong floor, a wrong "not yours" carries it past its floor. The belief
weighs every source of this stop:

- what people say: the floor named, weighted by how sure the understanding is; a reply
  that it is not the robot's floor ("the next one") counts against the target;
- floors the stops rule out: the cab has moved since the last stop judged, so it is not at
  the floor of that stop (nor, at the first stop, at the floor the robot boarded on); an
  answer naming one of them counts for little;
- the ride clock: how long the doors stayed shut since the last stop whose floor the robot
  knows gives the floors travelled (the cab's timing is known, as the map is), so the floor
  up or down from there; it cannot tell up from down, nor an idle cab from a moving one
  beyond a time that fits no whole number of floors;
- the cab's own announcements ("Floor three."), when the robot hears any: a source as good
  as a person's confident answer, never wrong about the floor but possibly misheard.

It decides once two sources agree and none disagrees, or once nobody else is left to ask
and the one answer is confident (even one the stops make unlikely: doors may open again
where the cab was); when sources disagree it asks again.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: Weight of a confident source; a decision needs ``AGREEING`` of them.
ONE_SOURCE = 0.75
AGREEING = 1.5
#: Weight of the ride clock when the floor it counts from was decided from people's answers.
RIDE_FROM_ANSWERS = 0.6
#: Weight left to an answer that names a floor the stops rule out.
IMPLAUSIBLE = 0.3


@dataclass
class FloorBelief:
    """The sources heard at one stop, and the decision they support.

    Args:
        target: the robot's floor.
        ruled_out: floors the cab cannot be at (the previous stop; the boarding floor).
    """

    target: int
    ruled_out: frozenset[int] = frozenset()
    votes: dict[str, tuple[int | None, float]] = field(default_factory=dict)

    def hear(self, source: str, floor: int | None, confidence: float) -> None:
        """One source's latest word: ``floor`` named (None: "not your floor").

        A "not your floor" from a source that named another floor before agrees with what
        it said and keeps that floor (asked again, someone who said "ground floor" says
        "not yours yet"): the vaguer word must not take the floor away, which the ride
        clock of the next stop counts from."""
        weight = confidence * (IMPLAUSIBLE if floor in self.ruled_out else 1.0)
        before = self.votes.get(source)
        if floor is None and before is not None and before[0] is not None \
                and before[0] != self.target:
            self.votes[source] = (before[0], max(before[1], weight))
            return
        self.votes[source] = (floor, weight)

    def ride(self, floors: set[int], from_boarding: bool) -> None:
        """How far the cab went since the last stop of known floor: it is at one of
        ``floors`` (the floor before plus or minus the floors travelled). A source as good as
        one confident person when the floor before was the boarding floor (certain), a
        little less when people said it."""
        weight = ONE_SOURCE if from_boarding else RIDE_FROM_ANSWERS
        if len(floors) == 1:
            self.votes["ride"] = (next(iter(floors)), weight)
        elif floors and self.target not in floors:
            self.votes["ride"] = (None, weight)

    def support(self) -> tuple[float, float, int | None]:
        """(weight for the target, weight against it, the other floor most named)."""
        for_target, against = 0.0, 0.0
        others: dict[int, float] = {}
        for floor, weight in self.votes.values():
            if floor == self.target:
                for_target += weight
            else:
                against += weight
                if floor is not None:
                    others[floor] = others.get(floor, 0.0) + weight
        other = max(others, key=lambda f: others[f]) if others else None
        return for_target, against, other

    def decision(self, nobody_else: bool) -> str:
        """``"target"`` (this is the robot's floor), ``"other"`` (it is not), ``"ask"``
        (ask someone else: too little, or sources disagree) or ``"wait"`` (nothing yet).

        Args:
            nobody_else: there is no one else to ask (one source must do).
        """
        if not self.votes:
            return "wait"
        yes, no, _ = self.support()
        if yes >= ONE_SOURCE and no >= ONE_SOURCE:
            # Disagreement: the side ahead by one more confident source wins, else ask more.
            if yes >= no + ONE_SOURCE:
                return "target"
            if no >= yes + ONE_SOURCE:
                return "other"
            return "ask"
        if yes >= AGREEING or (nobody_else and yes >= ONE_SOURCE):
            return "target"
        if no >= AGREEING or (nobody_else and no >= ONE_SOURCE):
            return "other"
        if nobody_else:
            # Nobody left to ask: a confident answer the stops make unlikely (the cab may
            # have opened again where it was) is still the best there is.
            least = IMPLAUSIBLE * ONE_SOURCE
            if yes > no and yes >= least:
                return "target"
            if no > yes and no >= least:
                return "other"
        return "ask"
