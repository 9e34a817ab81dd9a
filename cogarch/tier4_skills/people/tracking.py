"""People tracking: gives each person seen a stable id, a velocity and the last mood seen."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from cogarch.tier4_skills.people.field_of_view import SensorView
from cogarch.observations import MOODS, PersonObservation
from cogarch.tier4_skills.people.mood_belief import (FACE_SCORE_KEY, FACE_SIZE_KEY, MoodBelief,
                                                     MoodFilter)

if TYPE_CHECKING:
    from cogarch.knowledge_graph.graph import KnowledgeGraph

#: The mood of a person whose face has not been seen yet (the paper's default).
DEFAULT_MOOD = "neutral"


@dataclass
class PersonTrack:
    """One tracked person, in the map frame.

    Attributes:
        id: stable identity (``person_1``, ``person_2``, ...); never reused.
        position: (x, y, z) estimated at ``last_seen`` (metres, map frame).
        velocity: (vx, vy) in m/s (map frame), a constant-velocity estimate.
        heading: yaw (rad): walking direction when moving, else towards the robot when the
            face was seen, else the last heading.
        mood: the mood acted on, from the belief (``DEFAULT_MOOD`` until a face reading
            counts; then it changes only when the belief clearly moves, and persists while
            the face is not seen).
        mood_probabilities: the belief's probability per mood; None until a reading counts.
        mood_confidence: the belief's probability of ``mood`` (0 until a reading counts).
        mood_seen_at: time of the last reading that counted, or None.
        mood_belief: the whole belief (readings counted and rejected...).
        confidence: detector score of the last associated observation.
        first_seen: time of the first observation.
        last_seen: time of the last associated observation.
        hits: number of observations associated so far.
        frame: the frame of ``position`` and ``velocity``.
        missed: seconds since ``last_seen`` during which the person should have been seen
            (predicted inside the sensor's view, not hidden) and was not.
        velocity_hold: seconds unseen during which ``velocity`` is extrapolated unchanged.
        velocity_decay: time constant (s) of the velocity's exponential decay to zero after
            ``velocity_hold``; None keeps it constant forever.
        still_speed: a track no faster than this (m/s) counts as a standing person: unseen,
            it is extrapolated for ``velocity_hold`` at most and then stays put, since its
            velocity is mostly the sensor's noise (0 extrapolates every track alike).
    """

    id: str
    position: tuple[float, float, float]
    velocity: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    mood: str = DEFAULT_MOOD
    mood_probabilities: dict[str, float] | None = None
    mood_seen_at: float | None = None
    mood_confidence: float = 0.0
    confidence: float = 1.0
    first_seen: float = 0.0
    last_seen: float = 0.0
    hits: int = 1
    frame: str = "map"
    missed: float = 0.0
    velocity_hold: float = math.inf
    velocity_decay: float | None = None
    still_speed: float = 0.0
    mood_belief: MoodBelief = field(default_factory=MoodBelief)

    def predicted(self, stamp: float) -> tuple[float, float, float]:
        """The position at ``stamp``: constant velocity, then a velocity decaying to zero.

        A person unseen for long has most likely stopped or turned; decaying the velocity
        bounds how far the prediction drifts (``speed * (velocity_hold + velocity_decay)`` at
        most), so a remembered person is not carried through walls or out of the room. A
        standing person (``still_speed``) is not carried at all beyond ``velocity_hold``: a
        noise velocity of 0.17 m/s carried on for the hold and the decay moved a standing
        person 0.26 m while the robot looked away (experiment 2, seed 9), more than the social
        layer's 0.25 m edge margin.
        """
        dt = max(0.0, stamp - self.last_seen)
        travel = min(dt, self.velocity_hold)
        if dt > self.velocity_hold and self.speed <= self.still_speed:
            pass  # standing: stays where the hold left them
        elif dt > self.velocity_hold and self.velocity_decay is not None:
            tau = self.velocity_decay
            travel += tau * (1.0 - math.exp(-(dt - self.velocity_hold) / tau))
        elif dt > self.velocity_hold:
            travel = dt
        return (self.position[0] + self.velocity[0] * travel,
                self.position[1] + self.velocity[1] * travel,
                self.position[2])

    def velocity_at(self, stamp: float) -> tuple[float, float]:
        """The velocity (m/s, map frame) expected at ``stamp``, decayed while unseen."""
        factor = self._decay(stamp)
        return (self.velocity[0] * factor, self.velocity[1] * factor)

    def _decay(self, stamp: float) -> float:
        dt = max(0.0, stamp - self.last_seen)
        if dt <= self.velocity_hold:
            return 1.0
        if self.speed <= self.still_speed:
            return 0.0
        if self.velocity_decay is None:
            return 1.0
        return math.exp(-(dt - self.velocity_hold) / self.velocity_decay)

    @property
    def speed(self) -> float:
        """Speed (m/s) of the last estimate (see ``velocity_at`` for the decayed one)."""
        return math.hypot(*self.velocity)


class PeopleTracker:
    """Associates people observations with tracks frame after frame.

    Each frame's observations are matched to the tracks' predictions by gated global nearest
    neighbour (closest pairs first, each track and observation used once); unmatched
    observations start new tracks. Positions and velocities follow an alpha-beta filter, which
    is the constant-velocity Kalman filter at steady state without its bookkeeping. A new track
    starts at rest: a velocity from two noisy sightings would make a standing person seem to
    walk, while the filter reaches a walker's speed within about a second at 10 Hz.

    A track is forgotten only when the person should have been seen and was not. With a
    ``view`` and the sensor's pose given to :meth:`update`, a frame counts as a miss only for a
    track predicted inside the view (and not behind somebody seen in that frame); a track
    missed that way for ``timeout`` seconds is dropped. A track out of view is kept, up to
    ``out_of_view_timeout`` seconds after it was last seen (``walker_out_of_view_timeout``
    for someone who was walking): a robot turning away from a person
    (the head camera sees 58 degrees) must not forget them, or the planner cuts back towards
    them, sees them again and turns away. While unseen a track's velocity is held for
    ``velocity_hold`` seconds and then decays to zero, and the association gate stops
    widening at ``max_gate``, so a remembered person neither drifts away nor takes over
    somebody else (with their mood) who passes where they were. Without a view every track
    is taken to be in view, and the tracker drops anyone unseen for ``timeout`` seconds.

    Args:
        timeout: seconds a track may go unseen while it should be visible before it is dropped.
        out_of_view_timeout: seconds after which a track is dropped even if it was out of view
            the whole time (it is ``timeout`` when this is smaller).
        walker_out_of_view_timeout: the same for a person who was walking when last seen
            (speed above ``walking_speed``): where they went is not known for long, and a
            remembered walker's zone would block the robot away from the real one.
        view: the people sensor's field of view and range; None counts every miss.
        gate_distance: largest distance (m) between a prediction and an observation that can
            be the same person, right after the track was seen.
        gate_growth: how fast (m/s) the gate widens while a track goes unseen, since a person
            may turn or stop while out of view.
        max_gate: the widest the gate gets (m), however long the track was unseen.
        alpha: position gain in (0, 1]; 1 trusts the observation fully.
        beta: velocity gain in [0, 1]. The defaults (0.5, 0.1) keep a still person's speed
            estimate under 0.1 m/s with 5 cm position noise at 10 Hz.
        velocity_hold: seconds unseen during which a track keeps its velocity (a walker missed
            for a frame or two walks on).
        velocity_decay: time constant (s) with which the velocity then decays to zero.
        occlusion_radius: a track counts as hidden (not missed) when the line of sight to it
            passes within this distance (m) of a person seen closer in the same frame; 0
            disables the check.
        walking_speed: speed (m/s) above which the heading follows the velocity; a track no
            faster is a standing person, not extrapolated beyond ``velocity_hold`` while unseen.
        max_speed: speeds estimated above this (m/s) are clipped: people do not run indoors,
            and a mis-association must not fling a track across the map.
        map_frame: the frame tracks live in.
        mood_filter: how face readings become each track's mood belief (gates, hysteresis).

    Raises:
        ValueError: a parameter is out of range.
    """

    def __init__(self, *, timeout: float = 2.0, out_of_view_timeout: float = 30.0,
                 walker_out_of_view_timeout: float = 4.0, view: SensorView | None = None, gate_distance: float = 1.0,
                 gate_growth: float = 0.5, max_gate: float = 1.5, alpha: float = 0.5,
                 beta: float = 0.1, velocity_hold: float = 0.5, velocity_decay: float = 1.0,
                 occlusion_radius: float = 0.3, walking_speed: float = 0.2,
                 max_speed: float = 2.5, map_frame: str = "map",
                 mood_filter: MoodFilter | None = None) -> None:
        values = {"timeout": timeout, "out_of_view_timeout": out_of_view_timeout,
                  "walker_out_of_view_timeout": walker_out_of_view_timeout,
                  "gate_distance": gate_distance, "gate_growth": gate_growth,
                  "max_gate": max_gate, "alpha": alpha, "beta": beta,
                  "velocity_hold": velocity_hold, "velocity_decay": velocity_decay,
                  "occlusion_radius": occlusion_radius, "walking_speed": walking_speed,
                  "max_speed": max_speed}
        checks = {"timeout": timeout > 0, "out_of_view_timeout": out_of_view_timeout > 0,
                  "walker_out_of_view_timeout": walker_out_of_view_timeout > 0,
                  "gate_distance": gate_distance > 0, "gate_growth": gate_growth >= 0,
                  "max_gate": max_gate >= gate_distance, "alpha": 0 < alpha <= 1,
                  "beta": 0 <= beta <= 1, "velocity_hold": velocity_hold >= 0,
                  "velocity_decay": velocity_decay > 0, "occlusion_radius": occlusion_radius >= 0,
                  "walking_speed": walking_speed >= 0, "max_speed": max_speed > 0}
        bad = [name for name, ok in checks.items() if not ok]
        if bad:
            given = ", ".join(f"{k}={values[k]}" for k in bad)
            raise ValueError(f"PeopleTracker: invalid {', '.join(bad)} ({given}; timeouts, "
                             f"velocity_decay and max_speed must be > 0, max_gate >= "
                             f"gate_distance > 0, 0 < alpha <= 1, 0 <= beta <= 1, the rest >= 0)")
        if view is not None and not isinstance(view, SensorView):
            raise ValueError(f"PeopleTracker: view must be a SensorView, got {view!r}")
        self.timeout = timeout
        self.out_of_view_timeout = max(out_of_view_timeout, timeout)
        self.walker_out_of_view_timeout = max(walker_out_of_view_timeout, timeout)
        self.view = view
        self.gate_distance = gate_distance
        self.gate_growth = gate_growth
        self.max_gate = max_gate
        self.alpha = alpha
        self.beta = beta
        self.velocity_hold = velocity_hold
        self.velocity_decay = velocity_decay
        self.occlusion_radius = occlusion_radius
        self.walking_speed = walking_speed
        self.max_speed = max_speed
        self.map_frame = map_frame
        self.mood_filter = mood_filter if mood_filter is not None else MoodFilter()
        self._tracks: dict[str, PersonTrack] = {}
        self._next_id = 1
        self._last_update: float | None = None
        self.dropped: list[str] = []  # ids dropped by the last update

    # ----------------------------------------------------------------------------- access
    @property
    def tracks(self) -> list[PersonTrack]:
        """Live tracks, oldest first."""
        return list(self._tracks.values())

    def track(self, track_id: str) -> PersonTrack:
        return self._tracks[track_id]

    def reset(self) -> None:
        """Forget every track (ids keep counting, so an old id never names someone new)."""
        self._tracks.clear()
        self._last_update = None
        self.dropped = []

    def forget_out_of_view(self, stamp: float,
                           sensor_pose: Sequence[float] | None) -> list[str]:
        """Drop every track the sensor does not see the place of now; returns their ids.

        For when the remembered people cannot be where they were, e.g. the robot changed
        floor: those in view are confirmed or missed by the next frames as usual.
        """
        gone = [t.id for t in self._tracks.values()
                if not self.should_see(t, stamp, sensor_pose)]
        for track_id in gone:
            del self._tracks[track_id]
        return gone

    def gate(self, track: PersonTrack, stamp: float) -> float:
        """The association gate (m) of ``track`` at ``stamp``."""
        unseen = max(0.0, stamp - track.last_seen)
        return min(self.max_gate, self.gate_distance + self.gate_growth * unseen)

    def should_see(self, track: PersonTrack, stamp: float,
                   sensor_pose: Sequence[float] | None,
                   seen: Sequence[Sequence[float]] = ()) -> bool:
        """Whether ``track`` would be detected at ``stamp`` if it were where it is predicted.

        Args:
            track: a live track.
            stamp: the frame time.
            sensor_pose: (x, y, yaw) of the sensor in the map; None when unknown.
            seen: map positions of the people detected in this frame (who may hide others).

        Returns:
            True without a view or a sensor pose (nothing tells that the person was out of
            view), else whether the prediction is inside the view and not hidden.
        """
        if self.view is None or sensor_pose is None:
            return True
        point = track.predicted(stamp)
        if not self.view.contains(sensor_pose, point):
            return False
        return not self._hidden(sensor_pose, point, seen)

    def _hidden(self, sensor_pose: Sequence[float], point: Sequence[float],
                seen: Sequence[Sequence[float]]) -> bool:
        if self.occlusion_radius <= 0:
            return False
        sx, sy = sensor_pose[0], sensor_pose[1]
        dx, dy = point[0] - sx, point[1] - sy
        distance = math.hypot(dx, dy)
        if distance == 0:
            return False
        ux, uy = dx / distance, dy / distance
        for other in seen:
            ox, oy = other[0] - sx, other[1] - sy
            along = ox * ux + oy * uy
            # Somebody nearer the sensor, and not the person themself.
            if 0 < along < distance - self.occlusion_radius \
                    and abs(ox * uy - oy * ux) <= self.occlusion_radius:
                return True
        return False

    # ----------------------------------------------------------------------------- update
    def update(self, observations: Iterable[PersonObservation], stamp: float,
               graph: KnowledgeGraph | None = None,
               viewer: Sequence[float] | None = None,
               sensor_pose: Sequence[float] | None = None) -> list[PersonTrack]:
        """Fold one frame of observations into the tracks.

        Args:
            observations: people seen in this frame; those not in the map frame are
                transformed with ``graph``.
            stamp: the frame time.
            graph: the knowledge graph whose transform arcs place other frames in the map.
            viewer: (x, y) of the robot in the map, so that a still person whose face is
                seen is known to face it.
            sensor_pose: (x, y, yaw) of the people sensor (``view.frame``) in the map, so
                that only tracks it should have seen count a miss. When None and the tracker
                has a view and a graph, it is looked up in the graph; if that fails every
                unseen track counts a miss.

        Returns:
            the live tracks after the update.

        Raises:
            ValueError: an observation is in another frame and no graph was given.
            GraphError: the graph cannot place an observation's frame in the map.
        """
        # One lookup of each observation frame's transform per frame of observations (the
        # graph does not change during an update): the same transform for every person seen.
        transforms: dict[str, Any] = {}
        observed = [self._in_map(obs, graph, transforms) for obs in observations]
        if sensor_pose is None and self.view is not None and graph is not None:
            sensor_pose = self._sensor_pose(graph)
        matches = self._associate(observed, stamp)
        matched_obs = set()
        matched_tracks = set()
        for track_id, index in matches:
            self._correct(self._tracks[track_id], observed[index], viewer)
            matched_obs.add(index)
            matched_tracks.add(track_id)
        seen = [obs.position for obs in observed]
        self.dropped = []
        for track in list(self._tracks.values()):
            if track.id in matched_tracks:
                continue
            since = track.last_seen if self._last_update is None \
                else max(track.last_seen, self._last_update)
            if stamp > since and self.should_see(track, stamp, sensor_pose, seen):
                track.missed += stamp - since
            memory = self.walker_out_of_view_timeout if track.speed > self.walking_speed \
                else self.out_of_view_timeout
            if track.missed > self.timeout or stamp - track.last_seen > memory:
                self.dropped.append(track.id)
                del self._tracks[track.id]
        for index, obs in enumerate(observed):
            if index not in matched_obs:
                self._start(obs, viewer)
        self._last_update = stamp if self._last_update is None else max(self._last_update, stamp)
        return self.tracks

    def _sensor_pose(self, graph: KnowledgeGraph) -> tuple[float, float, float] | None:
        from cogarch.knowledge_graph.graph import GraphError

        assert self.view is not None
        try:
            x, y, yaw = graph.pose2d(self.view.frame, self.map_frame)
        except GraphError:
            return None
        return (x, y, yaw)

    def _in_map(self, obs: PersonObservation, graph: KnowledgeGraph | None,
                transforms: dict[str, Any] | None = None) -> PersonObservation:
        if obs.frame == self.map_frame:
            return obs
        if graph is None:
            raise ValueError(f"observation in frame '{obs.frame}' but the tracker works in "
                             f"'{self.map_frame}' and was given no graph to transform it")
        transform = transforms.get(obs.frame) if transforms is not None else None
        if transform is None:
            transform = graph.lookup_transform(self.map_frame, obs.frame)
            if transforms is not None:
                transforms[obs.frame] = transform
        point = transform.apply(obs.position)
        return replace(obs, position=(float(point[0]), float(point[1]), float(point[2])),
                       frame=self.map_frame)

    def _associate(self, observed: list[PersonObservation],
                   stamp: float) -> list[tuple[str, int]]:
        candidates: list[tuple[float, int, str, int]] = []
        for order, track in enumerate(self._tracks.values()):
            px, py, _ = track.predicted(stamp)
            gate = self.gate(track, stamp)
            for index, obs in enumerate(observed):
                distance = math.hypot(obs.position[0] - px, obs.position[1] - py)
                if distance <= gate:
                    # order and index break ties so the result never depends on hashing.
                    candidates.append((distance, order, track.id, index))
        candidates.sort()
        used_tracks: set[str] = set()
        used_obs: set[int] = set()
        matches = []
        for _, _, track_id, index in candidates:
            if track_id in used_tracks or index in used_obs:
                continue
            used_tracks.add(track_id)
            used_obs.add(index)
            matches.append((track_id, index))
        return matches

    def _start(self, obs: PersonObservation, viewer: Sequence[float] | None) -> None:
        track = PersonTrack(id=f"person_{self._next_id}", position=_xyz(obs.position),
                            confidence=float(obs.confidence), first_seen=obs.stamp,
                            last_seen=obs.stamp, frame=self.map_frame,
                            velocity_hold=self.velocity_hold, velocity_decay=self.velocity_decay,
                            still_speed=self.walking_speed)
        self._next_id += 1
        self._take_mood(track, obs)
        self._update_heading(track, obs, viewer)
        self._tracks[track.id] = track

    def _correct(self, track: PersonTrack, obs: PersonObservation,
                 viewer: Sequence[float] | None) -> None:
        dt = obs.stamp - track.last_seen
        if dt <= 0:
            # Two observations of one instant (e.g. two sensors): average, keep the velocity.
            x, y, z = track.position
            ox, oy, oz = obs.position
            track.position = ((x + ox) / 2, (y + oy) / 2, (z + oz) / 2)
        else:
            px, py, pz = track.predicted(obs.stamp)
            rx, ry = obs.position[0] - px, obs.position[1] - py
            # The velocity the prediction ended with (decayed if the track was long unseen).
            ux, uy = track.velocity_at(obs.stamp)
            vx = ux + self.beta * rx / dt
            vy = uy + self.beta * ry / dt
            speed = math.hypot(vx, vy)
            if speed > self.max_speed:
                vx, vy = vx * self.max_speed / speed, vy * self.max_speed / speed
            track.velocity = (vx, vy)
            track.position = (px + self.alpha * rx, py + self.alpha * ry,
                              pz + self.alpha * (obs.position[2] - pz))
            track.last_seen = obs.stamp
        track.missed = 0.0
        track.confidence = float(obs.confidence)
        track.hits += 1
        self._take_mood(track, obs)
        self._update_heading(track, obs, viewer)

    def _take_mood(self, track: PersonTrack, obs: PersonObservation) -> None:
        if obs.mood is None:
            return  # no face this frame: the belief (and the mood acted on) persists
        if obs.mood not in MOODS:
            raise ValueError(f"observation mood '{obs.mood}' is not one of {MOODS}")
        reading = obs.mood_probabilities if obs.mood_probabilities is not None \
            else {m: 1.0 if m == obs.mood else 0.0 for m in MOODS}
        size, score = obs.extra.get(FACE_SIZE_KEY), obs.extra.get(FACE_SCORE_KEY)
        belief = track.mood_belief
        if not self.mood_filter.update(belief, reading, obs.stamp,
                                       face_size=None if size is None else float(size),
                                       face_score=None if score is None else float(score)):
            return
        track.mood = belief.mood
        track.mood_probabilities = dict(belief.probabilities)
        track.mood_confidence = belief.confidence
        track.mood_seen_at = obs.stamp

    def _update_heading(self, track: PersonTrack, obs: PersonObservation,
                        viewer: Sequence[float] | None) -> None:
        if track.speed > self.walking_speed:
            track.heading = math.atan2(track.velocity[1], track.velocity[0])
        elif obs.facing_robot and viewer is not None:
            track.heading = math.atan2(viewer[1] - track.position[1],
                                       viewer[0] - track.position[0])


def _xyz(position: Sequence[float]) -> tuple[float, float, float]:
    if len(position) == 2:
        return float(position[0]), float(position[1]), 0.0
    return float(position[0]), float(position[1]), float(position[2])
